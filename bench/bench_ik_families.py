"""Time of ``Solver.solve`` (``robotspec ik --target``) at singular poses, where each
solution that is one of a family is tested, traced and represented once, beside the
same arm at a generic pose (the baseline: the closed form, fk checks, no family).

Poses (the fk of these configurations): the PUMA 560 at q5 = 0 (a straight family,
q4 + q6), the UR5 at q5 = 0 (curved families, q2 + q3 + q4 + q6), each against the
same configuration with q5 = 0.5. CPU time (time.process_time), best of 5.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from robotspec.ik.solve import Solver  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402

CASES = [("puma560", [0.4, 0.9, -1.2, 0.7, 0.0, -0.2]), ("ur5", [0.3, -1.2, 1.1, -0.7, 0.0, 0.4]),
         ("ur5", [0.3, -1.2, 0.05, -0.7, 0.0, 0.4])]


def best_of(run, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        start = time.process_time()
        run()
        times.append(time.process_time() - start)
    return min(times)


def main() -> None:
    print("| robot | configuration | singular: ms | families | generic (q5 = 0.5): ms |")
    print("|---|---|---|---|---|")
    for name, q in CASES:
        solver = Solver(load_spec(ROOT / "specs" / f"{name}.yaml"))
        singular = solver.poses(np.array(q))[0]
        generic = solver.poses(np.array([*q[:4], 0.5, q[5]]))[0]
        families = sum(1 for s in solver.solve(singular).solutions if s.free)
        print(f"| {name} | {q} | {best_of(lambda: solver.solve(singular)) * 1e3:.1f} | {families} | "
              f"{best_of(lambda: solver.solve(generic)) * 1e3:.1f} |")


if __name__ == "__main__":
    main()
