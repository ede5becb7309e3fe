"""Long chains: questions at a configuration, the numeric route against the exact route, same run.

For serial chains of N = 12, 30 and 60 revolute links with numeric values
(tests/chains.py: twists 0, +-pi/2, decimal lengths, masses and inertias), the
whole command as a user runs it (start-up included, output to a file), best of
REPEAT runs:

- ``fk --at Q``, ``jacobian --at Q --measures``, ``dynamics --at Q --qd Q --qdd Q``:
  the numeric route (robotspec.compile.pointwise: compiled link transforms and screw
  sites, J by the screw formula, Newton-Euler/CRBA in floats);
- the same with ``--exact`` (the symbolic route: exact products, differentiation,
  Euler-Lagrange polynomials, then substitution), stopped after EXACT_LIMIT s; run for
  N = 12 only (the longer chains take longer still).

    python bench/bench_chain.py [--quick]      (--quick: N = 12 and 60 only)
"""

from __future__ import annotations

import pathlib
import resource
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from chains import chain_yaml, configuration  # noqa: E402

REPEAT = 2
EXACT_LIMIT = 60.0
COMMANDS = {
    "fk": lambda q: ["fk", "--at", q],
    "jacobian --measures": lambda q: ["jacobian", "--at", q, "--measures"],
    "dynamics --qd --qdd": lambda q: ["dynamics", "--at", q, "--qd", q, "--qdd", q],
}


def seconds(arguments: list[str], limit: float | None = None, repeat: int = REPEAT) -> str:
    """'wall / cpu': the best wall time of ``robotspec ARGUMENTS -o FILE`` in a fresh interpreter
    and that run's CPU time (user + system; steadier than wall time on a loaded machine), or '> limit'."""
    best = None
    with tempfile.TemporaryDirectory() as directory:
        for _ in range(repeat):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            try:
                subprocess.run([sys.executable, "-m", "robotspec", *arguments, "-o", f"{directory}/out"],
                               check=True, capture_output=True, cwd=ROOT, timeout=limit)
            except subprocess.TimeoutExpired:
                return f"> {limit:.0f} (stopped)"
            elapsed = time.perf_counter() - start
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
            if best is None or elapsed < best[0]:
                best = (elapsed, cpu)
    return f"{best[0]:.2f} / {best[1]:.2f}"


def main() -> None:
    quick = "--quick" in sys.argv
    sizes = (12, 60) if quick else (12, 30, 60)
    import os
    import platform
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
          f"load average {os.getloadavg()[0]:.1f} at the start")
    print(f"{'chain':<8} {'command':<22} {'numeric route s (wall / cpu)':>30} {'exact route (--exact) s':>26}")
    with tempfile.TemporaryDirectory() as directory:
        for n in sizes:
            path = pathlib.Path(directory) / f"chain{n}.yaml"
            path.write_text(chain_yaml(n))
            q = ",".join(str(x) for x in configuration(n))
            for label, build in COMMANDS.items():
                arguments = [build(q)[0], str(path), *build(q)[1:]]
                numeric = seconds(arguments)
                exact = seconds(arguments + ["--exact"], EXACT_LIMIT, repeat=1) if n == 12 else "(not run)"
                print(f"{n:<8} {label:<22} {numeric:>30} {exact:>26}", flush=True)


if __name__ == "__main__":
    main()
