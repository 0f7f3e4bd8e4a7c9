"""Hostile inputs and environments, table-driven: every case must end with its exit code (2 for a user error,
0 where the input is odd but valid or a campaign is repaired), one message naming the key, path or address,
no Python traceback, nothing written outside the output root, no process left behind, and an existing campaign
unchanged (or repaired).

Most cases run in-process through ``shiftmass.cli.main.main`` (fast); the ones that need their own process
(a file-size limit) run the CLI in a subprocess. Read-only and tiny folders are real file systems (tmpfs
mounts) where this process may mount them, else a read-only folder by permissions (not for root).
"""

from __future__ import annotations

import hashlib
import os
import resource
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from campaign_support import REPO, descendants, quick_scenario, shiftmass_command, wait_until, alive
from shiftmass.cli.main import main
from shiftmass.simulation.campaign import load_campaign, run_campaign

QUICK = REPO / "examples" / "quick_sphere.toml"
PACKAGED_HWM14 = REPO / "src" / "shiftmass" / "data" / "hwm14"


# ------------------------------------------------------------------------------------------ environments
def _mount_tmpfs(folder: Path, options: str) -> bool:
    folder.mkdir(parents=True, exist_ok=True)
    if shutil.which("mount") is None:
        return False
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(folder)], capture_output=True)
    return done.returncode == 0


@pytest.fixture
def mounts():
    """Mount helper: ``mounts(folder, options)`` → True when mounted; everything is unmounted at the end."""
    mounted: list[Path] = []

    def mount(folder: Path, options: str) -> bool:
        if _mount_tmpfs(folder, options):
            mounted.append(folder)
            return True
        return False

    yield mount
    for folder in reversed(mounted):
        subprocess.run(["umount", "-l", str(folder)], capture_output=True)


def readonly_folder(tmp: Path, mount) -> Path:
    """A folder nobody may write into: a read-only tmpfs, or (not as root) a folder without write permission."""
    folder = tmp / "readonly"
    if mount(folder, "ro,size=64k"):
        return folder
    if os.geteuid() != 0:
        folder.chmod(0o555)
        return folder
    pytest.skip("cannot make a read-only folder here: root without permission to mount a tmpfs")


def tiny_folder(tmp: Path, mount, size: str = "48k") -> Path:
    """A folder on a file system with only ``size`` of space."""
    folder = tmp / "tiny"
    if mount(folder, f"size={size}"):
        return folder
    pytest.skip("cannot make a small file system here: no permission to mount a tmpfs")


@pytest.fixture(scope="module")
def finished_campaign(tmp_path_factory):
    """A complete 4-sample campaign of the quick scenario (2 batches) and its results in memory."""
    scenario = quick_scenario(samples=4, batch_size=2)
    out = run_campaign(scenario, tmp_path_factory.mktemp("hostile") / "campaign", "serial", progress=False)
    return out, load_campaign(out, lazy=False)


# ----------------------------------------------------------------------------------------------- cases
@dataclass
class Setup:
    """What a case runs: CLI arguments, where it may write (``root``, relative to the case folder; None:
    nowhere), files that must stay unchanged, an optional subprocess limit on the file size."""

    argv: list[str]
    root: str | None = None
    keep: list[Path] = field(default_factory=list)
    env: dict = field(default_factory=dict)
    file_size_limit: int | None = None
    check: object = None  # callable(tmp) run after the case (extra assertions)


@dataclass
class Case:
    name: str
    build: object  # callable(tmp: Path, mount, campaign) -> Setup
    code: int
    fragments: tuple[str, ...]


def scenario_file(tmp: Path, replacements: dict[str, str] | None = None, extra: str = "", name: str = "s.toml",
                  raw: bytes | None = None) -> Path:
    """The quick scenario with lines replaced (``{"samples = 4": "samples = 7"}``) or extra text appended."""
    path = tmp / name
    if raw is not None:
        path.write_bytes(raw)
        return path
    text = QUICK.read_text(encoding="utf-8")
    for old, new in (replacements or {}).items():
        assert old in text, old
        text = text.replace(old, new)
    path.write_text(text + extra, encoding="utf-8")
    return path


def copy_campaign(campaign, tmp: Path) -> Path:
    out = tmp / "campaign"
    shutil.copytree(campaign[0], out)
    return out


def damage(out: Path, how: str) -> Path:
    """Damage batch 1 of a campaign: truncate, delete or flip one bit in the middle."""
    batch = out / "batches" / "batch-000001.nc"
    data = batch.read_bytes()
    if how == "truncate":
        batch.write_bytes(data[: len(data) // 2])
    elif how == "delete":
        batch.unlink()
    else:
        middle = len(data) // 2
        batch.write_bytes(data[:middle] + bytes([data[middle] ^ 0x10]) + data[middle + 1:])
    return batch


def run_args(path, *more) -> list[str]:
    return ["run", str(path), *more, "--executor", "serial", "--quiet"]


CASES = [
    # --- the scenario file itself
    Case("missing-scenario", lambda t, m, c: Setup(["check", str(t / "nothere.toml")]), 2, ("nothere.toml",)),
    Case("directory-as-scenario-check", lambda t, m, c: Setup(["check", str(t)]), 2, ("is a directory",)),
    Case("directory-as-scenario-run", lambda t, m, c: Setup(run_args(t, "--out", str(t / "o"))), 2,
         ("is a directory",)),
    Case("binary-scenario", lambda t, m, c: Setup(["check", str(scenario_file(t, raw=bytes(range(128, 256)) * 4))]),
         2, ("s.toml", "not a UTF-8 text file")),
    Case("latin1-scenario", lambda t, m, c: Setup(["check", str(scenario_file(
        t, raw=QUICK.read_text().replace('description = "', 'description = "caf\u00e9 ').encode("latin-1")))]),
         2, ("s.toml", "not a UTF-8 text file")),
    Case("nul-in-scenario", lambda t, m, c: Setup(["check", str(scenario_file(t, raw=b"[scenario]\0name = 'x'\n"))]),
         2, ("s.toml", "NUL")),
    Case("utf8-bom-is-accepted", lambda t, m, c: Setup(["check", str(scenario_file(
        t, raw=b"\xef\xbb\xbf" + QUICK.read_bytes()))]), 0, ()),
    Case("not-toml", lambda t, m, c: Setup(["check", str(scenario_file(t, raw=b"[scenario\nname = 1\n"))]), 2,
         ("s.toml", "not valid TOML")),
    Case("empty-file", lambda t, m, c: Setup(["check", str(scenario_file(t, raw=b""))]), 2,
         ("missing required section",)),
    # --- values and resource bounds
    Case("samples-beyond-int64", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {"samples = 4": "samples = 99999999999999999999"}))]), 2, ("campaign.samples", "[1, 1000000000000]")),
    Case("samples-negative", lambda t, m, c: Setup(["check", str(scenario_file(t, {"samples = 4": "samples = -5"}))]),
         2, ("campaign.samples", "[1, 1000000000000]")),
    Case("duration-orbits-huge", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {"duration_orbits = 1.0": "duration_orbits = 1e9"}))]), 2, ("orbit.duration_orbits", "100000")),
    Case("duration-seconds-huge", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {"duration_orbits = 1.0": "duration_s = 1e300"}))]), 2, ("orbit.duration_s", "1e+09")),
    Case("dt-tiny-check", lambda t, m, c: Setup(["check", str(scenario_file(t, {"dt_s = 1.0": "dt_s = 1e-9"}))]), 2,
         ("integrator.dt_s", "steps per sample", "estimate")),
    Case("dt-tiny-run", lambda t, m, c: Setup(run_args(scenario_file(t, {"dt_s = 1.0": "dt_s = 1e-9"}), "--out",
                                                       str(t / "o"))), 2, ("integrator.dt_s", "steps per sample")),
    Case("trillion-samples-check", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {"samples = 4": "samples = 1000000000000"}))]), 2, ("campaign.samples", "PiB")),
    Case("trillion-samples-run", lambda t, m, c: Setup(run_args(scenario_file(t), "--samples", "1000000000000",
                                                                "--out", str(t / "o"))), 2, ("campaign.samples",)),
    Case("memory-blow-up", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {"duration_orbits = 1.0": "duration_orbits = 90000.0", "samples = 4": "samples = 1000000",
            "batch_size = 2": "batch_size = 1000000"}))]), 2, ("memory", "campaign.batch_size")),
    Case("inline-table-all-problems", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {"cd = { distribution = \"normal\", mean = 2.2, std = 0.22 }":
            "cd = { distribution = \"normal\", mean = \"x\", std = -1, sd = 3 }"}))]), 2,
         ("3 problems", "dispersions.cd.mean", "dispersions.cd.std", "dispersions.cd.sd")),
    # --- scenario names and output paths
    Case("name-escapes-root", lambda t, m, c: Setup(run_args(scenario_file(
        t, {'name = "quick_sphere"': 'name = "../../evil"'}))), 2, ("scenario.name", "../../evil")),
    Case("name-absolute", lambda t, m, c: Setup(run_args(scenario_file(
        t, {'name = "quick_sphere"': f'name = "{t / "abs"}"'}))), 2, ("scenario.name",)),
    Case("name-with-space", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {'name = "quick_sphere"': 'name = "my run"'}))]), 2, ("scenario.name", "safe file name")),
    Case("name-dot-dot", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {'name = "quick_sphere"': 'name = ".."'}))]), 2, ("scenario.name",)),
    Case("name-not-text", lambda t, m, c: Setup(["check", str(scenario_file(
        t, {'name = "quick_sphere"': 'name = 42'}))]), 2, ("scenario.name",)),
    Case("out-is-a-file", lambda t, m, c: Setup(run_args(scenario_file(t), "--out", str(t / "s.toml")),
                                                keep=[t / "s.toml"]), 2, ("--out", "is a file")),
    Case("out-below-a-file", lambda t, m, c: Setup(run_args(scenario_file(t), "--out", str(t / "s.toml" / "x"))), 2,
         ("--out", "s.toml")),
    Case("out-read-only-run", lambda t, m, c: Setup(run_args(scenario_file(t), "--out",
                                                             str(readonly_folder(t, m) / "x"))), 2,
         ("--out", "readonly")),
    Case("out-read-only-sweep", lambda t, m, c: Setup(["sweep", str(scenario_file(t)), "--set",
                                                       "controller.damping=0.5,0.7", "--executor", "serial", "--out",
                                                       str(readonly_folder(t, m) / "x")]), 2, ("--out", "readonly")),
    Case("out-read-only-figure", lambda t, m, c: Setup(["figure", "fig2", "--quick", "--out",
                                                        str(readonly_folder(t, m))]), 2, ("--out", "readonly")),
    Case("data-install-read-only", lambda t, m, c: Setup(
        ["data", "install", "hwm14", "--from", str(PACKAGED_HWM14)],
        env={"SHIFTMASS_DATA_DIR": str(readonly_folder(t, m) / "data")}), 2, ("readonly", "hwm14")),
    Case("disk-too-small-for-the-estimate", lambda t, m, c: Setup(run_args(scenario_file(t), "--out",
                                                                           str(tiny_folder(t, m) / "o")),
                                                                  root="tiny"), 2, ("free at", "tiny")),
    Case("file-size-limit-during-write", lambda t, m, c: Setup(run_args(scenario_file(t), "--out", str(t / "o")),
                                                               root="o", file_size_limit=16 << 10), 2,
         ("batch-00000", "file-size limit")),
    Case("figure-would-replace", lambda t, m, c: Setup(
        ["figure", "fig2", "--quick", "--out", str(_with_file(t / "fig", "fig2_density.png"))],
        keep=[t / "fig" / "fig2_density.png"]), 2, ("fig2_density.png", "--overwrite")),
    Case("figure-out-is-a-file", lambda t, m, c: Setup(["figure", "fig2", "--quick", "--out",
                                                        str(_with_file(t, "f.png") / "f.png")]), 2,
         ("--out", "is a file")),
    # --- data
    Case("data-from-file", lambda t, m, c: Setup(["data", "install", "hwm14", "--from", str(scenario_file(t))],
                                                 env={"SHIFTMASS_DATA_DIR": str(t / "data")}), 2, ("s.toml", "file")),
    Case("data-from-missing", lambda t, m, c: Setup(["data", "install", "hwm14", "--from", str(t / "none")],
                                                    env={"SHIFTMASS_DATA_DIR": str(t / "data")}), 2, ("none",)),
    Case("data-from-corrupt", lambda t, m, c: Setup(["data", "install", "hwm14", "--from", str(_corrupt_hwm14(t))],
                                                    env={"SHIFTMASS_DATA_DIR": str(t / "data")}), 2,
         ("hwm123114.bin",)),
    # --- command-line options and services
    Case("samples-option-zero", lambda t, m, c: Setup(run_args(scenario_file(t), "--samples", "0")), 2,
         ("--samples",)),
    Case("workers-negative", lambda t, m, c: Setup(["run", str(scenario_file(t)), "--workers", "-1"]), 2,
         ("--workers",)),
    Case("scheduler-closed-port", lambda t, m, c: Setup(["run", str(scenario_file(t)), "--out", str(t / "o"),
                                                         "--executor", "dask", "--scheduler", "tcp://127.0.0.1:1",
                                                         "--quiet"]), 2, ("tcp://127.0.0.1:1", "Dask scheduler")),
    Case("scheduler-bad-address", lambda t, m, c: Setup(["run", str(scenario_file(t)), "--out", str(t / "o"),
                                                         "--executor", "dask", "--scheduler", "tcp://127.0.0.1",
                                                         "--quiet"]), 2, ("tcp://127.0.0.1", "HOST:PORT")),
    Case("scheduler-without-dask", lambda t, m, c: Setup(["run", str(scenario_file(t)), "--out", str(t / "o"),
                                                          "--scheduler", "tcp://127.0.0.1:1"]), 2, ("--scheduler",)),
    Case("sweep-bad-set", lambda t, m, c: Setup(["sweep", str(scenario_file(t)), "--set", "controller.damping",
                                                 "--out", str(t / "o")]), 2, ("controller.damping",)),
    Case("sweep-unknown-key", lambda t, m, c: Setup(["sweep", str(scenario_file(t)), "--set", "host.radius=1,2",
                                                     "--out", str(t / "o")]), 2, ("host.radius",)),
    Case("tour-dt-overflow", lambda t, m, c: Setup(["tour", "--dt", "100"]), 2, ("--dt", "100")),
    Case("tour-dt-nan", lambda t, m, c: Setup(["tour", "--dt", "nan"]), 2, ("--dt",)),
    Case("tour-duration-negative", lambda t, m, c: Setup(["tour", "--duration", "-5"]), 2, ("--duration",)),
    # --- existing campaigns: refused unchanged, damaged ones named, repaired on resume
    Case("summary-missing-folder", lambda t, m, c: Setup(["summary", str(t / "nothing")]), 2, ("nothing",)),
    Case("summary-not-a-campaign", lambda t, m, c: Setup(["summary", str(t)]), 2, ("not a campaign directory",)),
    Case("summary-truncated-batch", lambda t, m, c: _summary_of_damaged(t, c, "truncate"), 2,
         ("batch-000001.nc", "truncated", "shiftmass run", "--out")),
    Case("summary-deleted-batch", lambda t, m, c: _summary_of_damaged(t, c, "delete"), 2,
         ("batch-000001.nc", "missing", "shiftmass run")),
    Case("summary-bit-flip", lambda t, m, c: _summary_of_damaged(t, c, "flip"), 2,
         ("batch-000001.nc", "sha256", "shiftmass run")),
    Case("summary-garbled-manifest", lambda t, m, c: _garbled_manifest(t, c), 2, ("campaign.json", "damaged")),
    Case("run-over-another-campaign", lambda t, m, c: _other_campaign(t, c), 2, ("holds a different campaign",
                                                                               "--overwrite")),
    Case("resume-repairs-truncated-batch", lambda t, m, c: _resume_damaged(t, c, "truncate"), 0, ()),
    Case("resume-repairs-bit-flip", lambda t, m, c: _resume_damaged(t, c, "flip"), 0, ()),
]


def _with_file(folder: Path, name: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_bytes(b"mine")
    return folder


def _corrupt_hwm14(tmp: Path) -> Path:
    source = tmp / "hwm14"
    shutil.copytree(PACKAGED_HWM14, source)
    target = source / "hwm123114.bin"
    data = bytearray(target.read_bytes())
    data[100] ^= 0xFF
    target.write_bytes(bytes(data))
    return source


def _summary_of_damaged(tmp: Path, campaign, how: str) -> Setup:
    out = copy_campaign(campaign, tmp)
    damage(out, how)
    return Setup(["summary", str(out)], keep=sorted(out.rglob("*")))


def _garbled_manifest(tmp: Path, campaign) -> Setup:
    out = copy_campaign(campaign, tmp)
    (out / "campaign.json").write_bytes(b"{\x87 not json")
    return Setup(["summary", str(out)], keep=sorted(out.rglob("*")))


def _other_campaign(tmp: Path, campaign) -> Setup:
    out = copy_campaign(campaign, tmp)
    path = scenario_file(tmp, {"samples = 4": "samples = 4\nseed = 99"})
    return Setup(run_args(path, "--out", str(out)), keep=sorted(out.rglob("*")))


def _resume_damaged(tmp: Path, campaign, how: str) -> Setup:
    out = copy_campaign(campaign, tmp)
    damage(out, how)

    def repaired(_tmp):
        from campaign_support import assert_bit_identical

        assert_bit_identical(campaign[1], load_campaign(out, lazy=False))
        assert main(["summary", str(out), "--json"]) == 0

    return Setup(run_args(out / "scenario.toml", "--out", str(out)), root="campaign", check=repaired)


def test_the_table_is_large_and_distinct():
    assert len(CASES) >= 40
    assert len({case.name for case in CASES}) == len(CASES)


def snapshot(folder: Path) -> dict[str, str]:
    """Every path below ``folder`` with a digest of its content (folders: "dir")."""
    found = {}
    for path in folder.rglob("*"):
        try:
            found[str(path.relative_to(folder))] = "dir" if path.is_dir() else hashlib.sha256(path.read_bytes()).hexdigest()
        except OSError:
            found[str(path.relative_to(folder))] = "unreadable"
    return found


def process_tree() -> set[int]:
    """Live descendants of this process, except the multiprocessing helpers kept for the whole session."""
    keep = set()
    for pid in descendants(os.getpid()):
        try:
            command = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ")
        except OSError:
            continue
        if b"resource_tracker import main" in command or (b"forkserver import main" in command
                                                           and not descendants(pid)):
            continue
        if alive(pid):
            keep.add(pid)
    return keep


@pytest.mark.parametrize("case", CASES, ids=[case.name for case in CASES])
def test_hostile_input_fails_cleanly(case, tmp_path, capsys, monkeypatch, mounts, finished_campaign):
    work = tmp_path / "case"
    work.mkdir()
    setup = case.build(work, mounts, finished_campaign)
    monkeypatch.chdir(work)
    for name, value in setup.env.items():
        monkeypatch.setenv(name, value)
    kept = {path: path.read_bytes() for path in setup.keep if path.is_file()}
    outside_before = snapshot(tmp_path)
    neighbours_before = sorted(p.name for p in tmp_path.parent.iterdir())
    processes_before = process_tree()

    if setup.file_size_limit is None:
        try:
            code = main(setup.argv)
        except SystemExit as stop:  # argparse
            code = stop.code
        captured = capsys.readouterr()
        err = captured.err
    else:
        limit = setup.file_size_limit

        def limit_file_size():
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

        done = subprocess.run(shiftmass_command(*setup.argv), cwd=work, capture_output=True, text=True, timeout=600,
                              preexec_fn=limit_file_size, env={**os.environ, **setup.env})
        code, err = done.returncode, done.stderr

    assert code == case.code, err
    assert "Traceback" not in err, err
    if case.code != 0:
        assert err.count("error:") == 1, err  # one message
        for fragment in case.fragments:
            assert fragment in err, (fragment, err)
    # nothing written outside the output root (nor beside the test's folder)
    allowed = None if setup.root is None else f"case/{setup.root}"
    changed = {path for path, digest in snapshot(tmp_path).items() if outside_before.get(path) != digest}
    changed |= {path for path in outside_before if not (tmp_path / path).exists()}
    stray = sorted(path for path in changed if allowed is None or not (path == allowed or path.startswith(allowed + "/")))
    assert not stray, stray
    assert sorted(p.name for p in tmp_path.parent.iterdir()) == neighbours_before
    for path, content in kept.items():
        assert path.read_bytes() == content, f"{path} changed"
    assert wait_until(lambda: process_tree() <= processes_before, timeout=10), "processes left behind"
    if setup.check is not None:
        setup.check(work)
