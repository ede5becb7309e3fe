"""Closed chains: the commands on specs/loops/ beside baselines measured in the same run.

1. The commands as a user runs them (fresh interpreter, CPU time user + system of the
   child, best of 2): `singular` and `dynamics --at --qd --qdd` of the five-bar and the
   Delta, `fk` and `ik` of the Delta, `singular` of the Stewart-Gough platform (by the legs'
   lines, robotspec.loops.lines). Baseline: the same questions of Spong's five-bar as a
   tree (specs/five-bar.yaml, the parallelogram written in absolute angles), which skips
   the loop entirely.
2. The assembly search in process: the Delta's assembly modes from every start, batched
   (robotspec.loops.assembly.close_all, one kernel pass per iteration over all starts)
   beside the same Gauss-Newton run start by start (close_all on one row at a time).

    python bench/bench_loops.py
"""

from __future__ import annotations

import pathlib
import resource
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

FIVE_BAR = dict(l1=0.4, l2=0.25, l3=0.4, l4=0.25, lc1=0.2, lc2=0.125, lc3=0.2, lc4=0.1, m1=1.2, m2=0.8, m3=1.1,
                m4=0.6, I1=0.016, I2=0.0042, I3=0.015, I4=0.0031)   # specs/loops/five-bar.yaml's values
COMMANDS = [
    ("five-bar (tree, baseline): singular", ["singular", "specs/five-bar.yaml"]),
    ("five-bar (tree, baseline): dynamics --at", ["dynamics", "specs/five-bar.yaml", "--at", "square", "--qd", "0.5,-0.2",
                                                  "--qdd", "1,2", *[part for k, v in FIVE_BAR.items()
                                                                    for part in ("--set", f"{k}={v}")]]),
    ("five-bar (closed): singular", ["singular", "specs/loops/five-bar.yaml"]),
    ("five-bar (closed): dynamics --at", ["dynamics", "specs/loops/five-bar.yaml", "--at", "square", "--qd", "0.5,-0.2",
                                          "--qdd", "1,2"]),
    ("delta: fk --at home", ["fk", "specs/loops/delta.yaml", "--at", "home"]),
    ("delta: ik --xyz", ["ik", "specs/loops/delta.yaml", "--xyz", "0.1,-0.05,-0.7"]),
    ("delta: singular", ["singular", "specs/loops/delta.yaml"]),
    ("delta: dynamics --at", ["dynamics", "specs/loops/delta.yaml", "--at", "home", "--qd", "1,-0.5,0.3",
                              "--qdd", "2,-1,4"]),
    ("stewart-gough: singular", ["singular", "specs/loops/stewart-gough.yaml"]),
]


def child_seconds(arguments: list[str]) -> float:
    """CPU seconds (user + system) of ``python -m robotspec ARGUMENTS`` in a fresh interpreter."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, "-m", "robotspec", *arguments], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def assembly_figures() -> None:
    import numpy as np

    from robotspec.loops.assembly import SEEDED_STARTS, close_all, seeded_starts
    from robotspec.loops.check import check_loops, named_configurations
    from robotspec.spec.loader import load_spec
    structure = check_loops(load_spec(ROOT / "specs" / "loops" / "delta.yaml"))
    kernel = structure.kernel
    named = named_configurations(structure.spec, structure.values)
    starts = np.array(named + seeded_starts(kernel, named, SEEDED_STARTS))
    starts[:, list(kernel.equations.actuated)] = named[0][list(kernel.equations.actuated)]
    passive = kernel.equations.passive
    t = time.process_time()
    batched = close_all(kernel, starts, passive)
    batched_time = time.process_time() - t
    t = time.process_time()
    one_by_one = [close_all(kernel, start[None, :], passive)[0] for start in starts]
    single_time = time.process_time() - t
    closed = sum(c.closed for c in batched), sum(c.closed for c in one_by_one)
    print(f"{'delta assembly search, ' + str(len(starts)) + ' starts':48s} {single_time:8.2f} s one by one   "
          f"{batched_time:8.2f} s batched   (closed: {closed[1]} / {closed[0]})")


def main() -> None:
    print(f"{'command (CPU s, best of 2)':48s} {'seconds':>8s}")
    for label, arguments in COMMANDS:
        print(f"{label:48s} {min(child_seconds(arguments) for _ in range(2)):8.2f}", flush=True)
    assembly_figures()


if __name__ == "__main__":
    main()
