"""Command-line benchmarks: answering ``check`` for a huge campaign, and how fast a campaign stops on Ctrl-C.

- ``cli.check_large``: wall time (s) of ``shiftmass check`` — a new process, imports included — of the shipped
  ``examples/quick_sphere.toml`` with ``campaign.samples = 10¹²``: the scenario is validated and its resource
  estimate made (and the campaign refused: it cannot fit) without building any model. Best of 3 runs
  (other load on a shared machine only lengthens a run). Target ≤ 1.5 s.
- ``cli.interrupt_latency``: time (s) from SIGINT to the exit of ``shiftmass run`` while it computes a single
  sample of 10⁸ RK4 steps (duration 10⁵ s at dt = 1 ms) on one worker process; the signal is sent 3 s after
  the worker started, so it lands inside the compiled loop. The campaign process stops the worker, keeps the
  committed batches (none here) and exits 130. Best of 2. Target ≤ 1 s.
"""

from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "quick_sphere.toml"


def _command(*arguments: str) -> list[str]:
    return [sys.executable, "-m", "shiftmass.cli.main", *arguments]


def _scenario(folder: Path, replacements: dict[str, str]) -> Path:
    text = EXAMPLE.read_text(encoding="utf-8")
    for old, new in replacements.items():
        if old not in text:
            raise RuntimeError(f"{EXAMPLE} no longer holds {old!r}; update the benchmark")
        text = text.replace(old, new)
    path = folder / "scenario.toml"
    path.write_text(text, encoding="utf-8")
    return path


def check_large() -> tuple[float, str]:
    with tempfile.TemporaryDirectory() as folder:
        path = _scenario(Path(folder), {"samples = 4": "samples = 1000000000000"})
        best = float("inf")
        for _ in range(3):
            start = time.perf_counter()
            done = subprocess.run(_command("check", str(path)), cwd=folder, capture_output=True, text=True)
            best = min(best, time.perf_counter() - start)
            if done.returncode != 2 or "campaign.samples" not in done.stderr:
                raise RuntimeError(f"check did not refuse the 10^12-sample campaign: {done.stderr}")
    return best, "s"


def _children(pid: int) -> list[int]:
    try:
        return [child.pid for child in psutil.Process(pid).children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def interrupt_latency() -> tuple[float, str]:
    best = float("inf")
    for _ in range(2):
        with tempfile.TemporaryDirectory() as folder:
            path = _scenario(Path(folder), {"duration_orbits = 1.0": "duration_s = 1.0e5", "dt_s = 1.0": "dt_s = 1e-3",
                                            "samples = 4": "samples = 1"})
            process = subprocess.Popen(_command("run", str(path), "--out", str(Path(folder) / "out"), "--workers", "1",
                                                "--quiet"), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            deadline = time.monotonic() + 300
            while len(_children(process.pid)) < 2 and time.monotonic() < deadline and process.poll() is None:
                time.sleep(0.05)
            time.sleep(3.0)
            if process.poll() is not None:
                raise RuntimeError(f"the run ended before the signal: {process.stderr.read().decode()}")
            sent = time.perf_counter()
            process.send_signal(signal.SIGINT)
            process.wait(timeout=60)
            best = min(best, time.perf_counter() - sent)
            if process.returncode != 130:
                raise RuntimeError(f"exit {process.returncode} after SIGINT: {process.stderr.read().decode()}")
    return best, "s"


BENCHMARKS = {"cli.check_large": check_large, "cli.interrupt_latency": interrupt_latency}
