"""The reproduction report as Markdown and as a self-contained HTML page (relative links only)."""

from __future__ import annotations

import datetime
import html
from pathlib import Path

PART_TITLES = {
    "fig2": "Fig. 2 — density variation along a sun-synchronous orbit",
    "fig3": "Fig. 3 — wind pattern (a) and sideslip angle (b)",
    "fig4": "Fig. 4 — Sentman drag coefficient of a sphere",
    "fig5": "Fig. 5 — 1-DOF study: shifting range and attitude error vs mass fraction",
    "fig6": "Fig. 6 — 1-DOF study: shifting range and attitude error vs CoM–CoP distance",
    "fig7": "Fig. 7 — 3-DOF detumbling: stabilisation time",
    "fig8": "Fig. 8 — the 3U Shift-Mass Sat as modelled",
    "fig9": "Fig. 9 — Shift-Mass Sat detumbling with the LQR",
    "size": "Vehicle size — the 1-DOF study for 5–25 cm spheres (new: named in the paper, not plotted)",
}
SUBSTITUTIONS = (
    ("HWM93 (Fig. 3a) and HWM07 (Fig. 3b, and the truth wind of every simulation)",
     "HWM14 (Drob et al. 2015), the successor release, shipped with shiftmass and verified against the official "
     "check values; HWM93/HWM07 coefficients are not distributed"),
    ("the paper's unspecified epoch", "2024-06-21 (June solstice) 00:00 UTC at the ascending node"),
    ("the Shift-Mass Sat's mass budget and CoM (not given)", "host 2.435 kg and CoM offset (+0.5, −0.3) mm, chosen "
                                                            "to give the paper's 1.82 mm authority and mass bias"),
)
VERDICT_STYLE = {"reproduced": "#1b7f3b", "partly": "#b8860b", "differs": "#b22222", "failed": "#7f0000",
                 "new": "#1f4e9c"}


def _when() -> str:
    return datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")


def _pngs(part) -> list[str]:
    return [name for name in part.files if name.endswith(".png")]


def _data_file(png: str) -> str:
    return png[:-4] + ".nc"


def markdown(reproduction) -> str:
    counts = reproduction.verdict_counts()
    lines = [
        "# shiftmass reproduction of Virgili-Llop, Polat & Romano",
        "",
        f"*Using shifting masses to reject aerodynamic perturbations and to maintain a stable attitude in very low "
        f"Earth orbit* — reproduced {_when()} by `{reproduction.command}`.",
        "",
        f"- mode: {'quick (coarse grids, few samples: a smoke test, not the paper)' if reproduction.quick else 'full (the paper’s sample counts)'}; "
        f"uncertainty profile: `{reproduction.profile}`; worker processes: {reproduction.workers}",
        f"- wall time: {reproduction.seconds:.1f} s; git revision: `{reproduction.revision}`",
        "- verdicts: " + ", ".join(f"{n} {v}" for v, n in counts.items() if n),
        "- software: " + ", ".join(f"{k} {v}" for k, v in reproduction.versions.items()),
        "",
        "## Claims",
        "",
        "| figure | the paper's claim | our result | verdict | reason |",
        "|---|---|---|---|---|",
    ]
    for claim in reproduction.claims:
        lines.append(f"| {claim.figure} | {_cell(claim.claim)} | {_cell(claim.result)} | **{claim.verdict}** | "
                     f"{_cell(claim.reason)} |")
    lines += ["", "## Model substitutions and choices the paper leaves open", ""]
    lines += [f"- {paper}: {ours}" for paper, ours in SUBSTITUTIONS]
    for part in reproduction.parts:
        lines += ["", f"## {PART_TITLES.get(part.name, part.name)}", "",
                  f"status: **{part.status}**, wall time {part.seconds:.1f} s"]
        if part.status != "ok":
            lines += ["", f"The part failed: `{part.error}` (traceback: [logs/{part.name}.log](logs/{part.name}.log))."]
            continue
        for png in _pngs(part):
            stem = png[:-4]
            lines += ["", f"![{stem}](figures/{png})", "",
                      f"data: [figures/{_data_file(png)}](figures/{_data_file(png)})"]
            caption = part.captions.get(stem, "")
            if caption:
                lines += [""] + [f"> {line}" for line in caption.split("\n")]
    lines.append("")
    return "\n".join(lines)


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def page(reproduction) -> str:
    counts = reproduction.verdict_counts()
    e = html.escape
    out = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>shiftmass reproduction report</title>",
        "<style>body{font-family:sans-serif;max-width:1200px;margin:2em auto;line-height:1.4}"
        "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:4px 8px;vertical-align:top;font-size:90%}"
        "th{background:#eee}img{max-width:100%;border:1px solid #ddd}.caption{font-size:90%;color:#333;"
        "border-left:3px solid #ccc;padding-left:8px;white-space:pre-wrap}</style>",
        "</head><body>",
        "<h1>shiftmass reproduction of Virgili-Llop, Polat &amp; Romano</h1>",
        f"<p><em>Using shifting masses to reject aerodynamic perturbations and to maintain a stable attitude in very "
        f"low Earth orbit</em> — reproduced {e(_when())} by <code>{e(reproduction.command)}</code>.</p>",
        "<ul>",
        f"<li>mode: {'quick (coarse grids, few samples: a smoke test, not the paper)' if reproduction.quick else 'full (the paper’s sample counts)'}; "
        f"uncertainty profile: <code>{e(reproduction.profile)}</code>; worker processes: {reproduction.workers}</li>",
        f"<li>wall time: {reproduction.seconds:.1f} s; git revision: <code>{e(reproduction.revision)}</code></li>",
        "<li>verdicts: " + e(", ".join(f"{n} {v}" for v, n in counts.items() if n)) + "</li>",
        "<li>software: " + e(", ".join(f"{k} {v}" for k, v in reproduction.versions.items())) + "</li>",
        "</ul>",
        '<h2 id="claims">Claims</h2>',
        '<table class="claims"><tr><th>figure</th><th>the paper\'s claim</th><th>our result</th><th>verdict</th>'
        "<th>reason</th></tr>",
    ]
    for claim in reproduction.claims:
        colour = VERDICT_STYLE.get(claim.verdict, "black")
        out.append(f'<tr class="claim"><td><a href="#{e(claim.figure[:4])}">{e(claim.figure)}</a></td>'
                   f"<td>{e(claim.claim)}</td><td>{e(claim.result)}</td>"
                   f'<td class="verdict" style="color:{colour};font-weight:bold">{e(claim.verdict)}</td>'
                   f"<td>{e(claim.reason)}</td></tr>")
    out += ["</table>", "<h2>Model substitutions and choices the paper leaves open</h2>", "<ul>"]
    out += [f"<li>{e(paper)}: {e(ours)}</li>" for paper, ours in SUBSTITUTIONS]
    out.append("</ul>")
    for part in reproduction.parts:
        out += [f'<h2 id="{e(part.name)}">{e(PART_TITLES.get(part.name, part.name))}</h2>',
                f"<p>status: <strong>{e(part.status)}</strong>, wall time {part.seconds:.1f} s</p>"]
        if part.status != "ok":
            out.append(f'<p>The part failed: <code>{e(part.error)}</code> (traceback: '
                       f'<a href="logs/{e(part.name)}.log">logs/{e(part.name)}.log</a>).</p>')
            continue
        for png in _pngs(part):
            stem = png[:-4]
            out += [f'<figure><img src="figures/{e(png)}" alt="{e(stem)}">',
                    f'<figcaption><a href="figures/{e(_data_file(png))}">data: figures/{e(_data_file(png))}</a>'
                    "</figcaption></figure>"]
            caption = part.captions.get(stem, "")
            if caption:
                out.append(f'<p class="caption">{e(caption)}</p>')
    out += ["</body></html>", ""]
    return "\n".join(out)


def write_reports(out: Path, reproduction) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``; return both paths."""
    out = Path(out)
    md, htm = out / "report.md", out / "report.html"
    md.write_text(markdown(reproduction), encoding="utf-8")
    htm.write_text(page(reproduction), encoding="utf-8")
    return md, htm
