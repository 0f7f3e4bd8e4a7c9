"""Signals during a campaign: SIGINT, SIGTERM and SIGHUP end it cleanly (exit 130 / 143 / 129, the committed
batches kept and intact, a resume hint, no traceback), Ctrl-C twice never hangs, and no worker survives its
parent, SIGKILL included."""

from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path

import pytest

from campaign_support import alive, descendants, quick_scenario, shiftmass_command, wait_until, write_scenario
from shiftmass.simulation.storage import CampaignStore

LONG_SAMPLE = {"orbit.duration_s": 1.0e5, "integrator.dt_s": 1.0e-3}
"""One sample of 10⁸ RK4 steps (minutes of compute): a signal always arrives inside it."""


def start(tmp_path: Path, executor: str, samples: int = 1, batch_size: int = 1, **overrides):
    scenario = quick_scenario(samples=samples, batch_size=batch_size, **overrides)
    path = write_scenario(scenario, tmp_path)
    out = tmp_path / "campaign"
    workers = [] if executor == "serial" else ["--workers", "1"]
    errors = (tmp_path / "stderr.txt").open("w")
    process = subprocess.Popen(shiftmass_command("run", str(path), "--out", str(out), "--executor", executor,
                                                 *workers), stdout=subprocess.DEVNULL, stderr=errors)
    return process, out, tmp_path / "stderr.txt"


def running_sample(process, out: Path, executor: str, timeout: float = 240.0) -> set[int]:
    """Wait until the campaign directory exists and (processes) a worker runs; returns the process tree."""
    tree: set[int] = set()

    def started() -> bool:
        tree.update(descendants(process.pid))
        ready = (out / "campaign.json").is_file() and (executor == "serial" or len(tree) >= 2)
        return ready or process.poll() is not None

    assert wait_until(started, timeout=timeout, period=0.05)
    time.sleep(1.0)  # inside the compiled loop by now
    tree.update(descendants(process.pid))
    return tree


@pytest.mark.parametrize("executor, name, code", [
    ("processes", "SIGINT", 130), ("processes", "SIGTERM", 143), ("processes", "SIGHUP", 129),
    ("serial", "SIGINT", 130), ("serial", "SIGTERM", 143),
])
def test_signal_inside_one_long_sample_ends_cleanly_within_a_second(tmp_path, executor, name, code):
    process, out, errors = start(tmp_path, executor, **LONG_SAMPLE)
    tree = running_sample(process, out, executor)
    assert process.poll() is None, errors.read_text()
    sent = time.monotonic()
    process.send_signal(getattr(signal, name))
    process.wait(timeout=60)
    latency = time.monotonic() - sent
    stderr = errors.read_text()
    assert process.returncode == code, stderr
    assert latency < 5.0, latency  # ≤ 1 s on an idle machine (BENCH cli.interrupt_latency); slack for load
    assert "Traceback" not in stderr and f"interrupted ({name})" in stderr and "run the same command" in stderr
    assert "0 of 1 samples are kept" in stderr
    assert wait_until(lambda: not any(alive(pid) for pid in tree), timeout=10), "processes left behind"
    assert CampaignStore(out).completed_batches() == []


def test_committed_batches_survive_sigterm_and_ctrl_c_twice_does_not_hang(tmp_path):
    process, out, errors = start(tmp_path, "processes", samples=6, batch_size=1, **{"orbit.duration_orbits": 20.0})
    store = CampaignStore(out)
    tree: set[int] = set()

    def committed() -> bool:
        tree.update(descendants(process.pid))
        return bool(store.completed_batches()) or process.poll() is not None

    assert wait_until(committed, timeout=240, period=0.05)
    process.send_signal(signal.SIGINT)
    process.send_signal(signal.SIGINT)  # twice, at once
    process.wait(timeout=30)
    stderr = errors.read_text()
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr
    assert wait_until(lambda: not any(alive(pid) for pid in tree), timeout=10), "processes left behind"
    kept = store.completed_batches()
    assert kept and store.verified_batches() == kept  # committed batches intact


def test_no_worker_survives_sigkill_of_its_parent(tmp_path):
    process, out, errors = start(tmp_path, "processes", **LONG_SAMPLE)
    tree = running_sample(process, out, "processes")
    assert len(tree) >= 2, tree  # forkserver and worker (+ resource tracker)
    process.kill()
    process.wait(timeout=30)
    assert wait_until(lambda: not any(alive(pid) for pid in tree), timeout=10), \
        [pid for pid in tree if alive(pid)]
