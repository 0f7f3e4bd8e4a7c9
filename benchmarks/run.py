"""Benchmark runner: ``python benchmarks/run.py [PREFIX]``.

Every module ``benchmarks/bench_*.py`` defines ``BENCHMARKS``: a dict mapping a stable benchmark name
(e.g. ``"dynamics.rk4_3mass"``) to a function that returns ``(value, unit)``. Only names starting with
PREFIX run. Each result is printed as one line ``BENCH <name> <value> <unit>``.

Benchmarks measure the package as installed: with its Python bytecode cached (pip compiles it at install; an
editable checkout writes it on first import). A shell with ``PYTHONDONTWRITEBYTECODE`` set would make every
fresh process compile the package's modules from source again (≈ 0.15–0.35 s of each start-up), so the
runner clears that setting for itself and every process it starts; each benchmark's unmeasured first run
writes the bytecode.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
sys.dont_write_bytecode = False

HERE = Path(__file__).resolve().parent


def discover() -> dict:
    found = {}
    for path in sorted(HERE.glob("bench_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        found.update(module.BENCHMARKS)
    return found


def machine_speed() -> float:
    """Seconds a pure-Python loop of 10⁷ additions takes now: the development machine's speed drifts by up to
    2.3× with other tenants' load (0.46 s in its fast windows, 1.0–1.2 s in its slowest), and every benchmark
    with it; printed (on stderr) before and after the benchmarks so that their numbers can be read against it."""
    import time

    start = time.perf_counter()
    total = 0
    for i in range(10**7):
        total += i
    return time.perf_counter() - start


def main(argv: list[str]) -> int:
    prefix = argv[0] if argv else ""
    benchmarks = {k: v for k, v in discover().items() if k.startswith(prefix)}
    if not benchmarks:
        print(f"no benchmark name starts with {prefix!r}", file=sys.stderr)
        return 2
    print(f"# machine speed before: 10^7 Python additions in {machine_speed():.2f} s", file=sys.stderr, flush=True)
    for name, function in benchmarks.items():
        value, unit = function()
        print(f"BENCH {name} {value:.6g} {unit}", flush=True)
    print(f"# machine speed after: 10^7 Python additions in {machine_speed():.2f} s", file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
