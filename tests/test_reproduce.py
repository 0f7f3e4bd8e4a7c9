"""``shiftmass reproduce --quick``: the report has every figure, a verdict per claim, relative links only, and
its numbers come from the data files."""

from __future__ import annotations

import json
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import urlparse

import matplotlib.image as mpimg
import numpy as np
import pytest
import xarray as xr

from shiftmass.cli.main import main
from shiftmass.reports.claims import VERDICTS, assess
from shiftmass.reports.render import markdown
from shiftmass.reports.reproduce import PARTS, reproduce

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


class _ReportParser(HTMLParser):
    """Collects links, images and the cells of the claims table."""

    def __init__(self):
        super().__init__()
        self.links: list[str] = []
        self.images: list[str] = []
        self.rows: list[list[str]] = []
        self._row: list[str] | None = None
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "a" and "href" in attrs:
            self.links.append(attrs["href"])
        if tag == "img":
            self.images.append(attrs["src"])
        if tag == "tr" and attrs.get("class") == "claim":
            self._row = []
        if tag == "td" and self._row is not None:
            self._cell = []

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)

    def handle_endtag(self, tag):
        if tag == "td" and self._row is not None and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None
        if tag == "tr" and self._row is not None:
            self.rows.append(self._row)
            self._row = None


@pytest.fixture(scope="module")
def quick_reproduction(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduction")
    assert main(["reproduce", "--quick", "--out", str(out), "--quiet"]) == 0
    return out


def test_quick_report_has_every_figure_and_a_verdict_per_claim(quick_reproduction):
    out = quick_reproduction
    parser = _ReportParser()
    parser.feed((out / "report.html").read_text(encoding="utf-8"))
    for reference in parser.links + parser.images:
        parsed = urlparse(reference)
        assert not parsed.scheme and not parsed.netloc and not reference.startswith("/"), reference
        if not reference.startswith("#"):
            assert (out / reference).is_file(), reference
    pngs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert sorted(Path(src).name for src in parser.images) == pngs
    assert len(pngs) >= len(PARTS) + 1  # Fig. 3 has two panels in two files
    for src in parser.images:
        raw = (out / src).read_bytes()
        assert raw[:8] == PNG_SIGNATURE
        image = mpimg.imread(out / src)
        assert image.shape[0] > 200 and image.shape[1] > 200 and np.ptp(image) > 0.5
    assert len(parser.rows) >= len(PARTS)
    figures = {row[0] for row in parser.rows}
    assert all(any(f.startswith(name) for f in figures) for name in PARTS), figures
    for row in parser.rows:
        assert len(row) == 5 and row[3] in VERDICTS and row[3] != "failed", row
        assert row[1] and row[2] and row[4]
    md = (out / "report.md").read_text(encoding="utf-8")
    assert md.count("| **") == len(parser.rows)
    for png in pngs:
        assert f"(figures/{png})" in md


def test_report_numbers_are_read_from_the_data_files(quick_reproduction, tmp_path):
    figures = tmp_path / "figures"
    shutil.copytree(quick_reproduction / "figures", figures)
    before = assess("fig8", figures)
    path = figures / "fig8_cubesat_model.nc"
    with xr.open_dataset(path, engine="h5netcdf") as data:
        changed = data.load()
    changed["control_authority"] = changed.control_authority * 1.5
    path.unlink()
    changed.to_netcdf(path, engine="h5netcdf")
    after = assess("fig8", figures)
    assert before[0].verdict == "reproduced" and "1.82, 1.82, 1.82 mm" in before[0].result
    assert after[0].verdict == "differs" and "2.73, 2.73, 2.73 mm" in after[0].result
    path.unlink()
    missing = assess("fig8", figures)
    assert missing[0].verdict == "failed" and "fig8_cubesat_model.nc" in missing[0].result


def test_a_failed_part_is_shown_as_failed(tmp_path, monkeypatch):
    from shiftmass.analyses import fig8_cubesat_model

    def broken(out_dir, quick=False):
        raise RuntimeError("deliberately broken analysis")

    monkeypatch.setattr(fig8_cubesat_model, "run", broken)
    result = reproduce(tmp_path, quick=True, workers=1, parts=("fig8",))
    assert result.parts[0].status == "failed" and "deliberately broken" in result.parts[0].error
    assert [c.verdict for c in result.claims] == ["failed"]
    assert "deliberately broken" in (tmp_path / "logs" / "fig8.log").read_text()
    assert "**failed**" in markdown(result) and "failed" in (tmp_path / "report.html").read_text()


def test_reproduce_refuses_to_replace_a_report(quick_reproduction, capsys):
    assert main(["reproduce", "--quick", "--out", str(quick_reproduction), "--quiet"]) == 2
    assert "--overwrite" in capsys.readouterr().err


def test_report_renders_in_headless_chromium_without_broken_images(quick_reproduction, tmp_path):
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        pytest.skip("headless Chromium is not installed (apt-get install chromium); the HTML parser test above "
                    "still checks every image")
    page = quick_reproduction / "report_check.html"
    probe = ("<script>window.addEventListener('load', () => { const broken = [...document.images].filter("
             "i => !i.complete || i.naturalWidth === 0).length; document.body.setAttribute('data-broken', broken);"
             " document.body.setAttribute('data-images', document.images.length); });</script>")
    page.write_text((quick_reproduction / "report.html").read_text().replace("</body>", probe + "</body>"))
    result = subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=10000", "--dump-dom",
         page.as_uri()], capture_output=True, text=True, timeout=120)
    page.unlink()
    assert 'data-broken="0"' in result.stdout, result.stderr[-2000:]
    assert 'data-images="0"' not in result.stdout


def test_parts_option_runs_the_named_parts_and_rejects_unknown_ones(tmp_path, capsys):
    assert main(["reproduce", "--parts", "fig8,fig99", "--out", str(tmp_path / "bad"), "--quiet"]) == 2
    error = capsys.readouterr().err
    assert "--parts" in error and "'fig99'" in error and "savings" in error
    out = tmp_path / "one"
    assert main(["reproduce", "--quick", "--parts", "fig8", "--out", str(out), "--quiet"]) == 0
    summary = json.loads((out / "reproduction.json").read_text(encoding="utf-8"))
    assert [part["name"] for part in summary["parts"]] == ["fig8"]
    assert sorted(p.name for p in (out / "figures").glob("*.png")) == ["fig8_cubesat_model.png"]
