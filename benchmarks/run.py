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


def machine_speed() -> str:
    """The development machine's speed now, which drifts by 2× and more with other tenants' load, and every
    benchmark with it: a pure-Python loop of 10⁷ additions (CPU-bound; 0.2–1.2 s seen) and the best of three
    fresh processes importing numba (start-up-bound, like the cold-run benchmarks: 0.27–0.55 s seen; the two do
    not drift together). Printed (on stderr) before and after the benchmarks so their numbers can be read
    against it."""
    import subprocess
    import time

    start = time.perf_counter()
    total = 0
    for i in range(10**7):
        total += i
    loop = time.perf_counter() - start
    starts = []
    for _ in range(3):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import numba"], check=False)
        starts.append(time.perf_counter() - start)
    return f"10^7 Python additions {loop:.2f} s, fresh 'import numba' {min(starts):.2f} s"


def main(argv: list[str]) -> int:
    prefix = argv[0] if argv else ""
    benchmarks = {k: v for k, v in discover().items() if k.startswith(prefix)}
    if not benchmarks:
        print(f"no benchmark name starts with {prefix!r}", file=sys.stderr)
        return 2
    print(f"# machine speed before: {machine_speed()}", file=sys.stderr, flush=True)
    for name, function in benchmarks.items():
        value, unit = function()
        print(f"BENCH {name} {value:.6g} {unit}", flush=True)
    print(f"# machine speed after: {machine_speed()}", file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
