"""Closed-form fk/ik of the shipped closed chains beside Gauss-Newton, in the same run.

For each spec and question: the closed form's derivation time, its solve time, the modes it
finds; Gauss-Newton's time and modes; and whether the two agree (every mode of one within 1e-9 of
one of the other, angles modulo 2 pi). The Stewart-Gough ik is also checked against the typed
leg lengths d_i = |P_i - B_i| (tests/test_loops_closed_form.py's configuration).

    PYTHONPATH=. python bench/bench_loops_closed_form.py [spec ...]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from robotspec.loops.check import check_loops  # noqa: E402
from robotspec.loops.kinematics import _PLANS, closed_fk, closed_ik  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402


def same(a, b) -> bool:
    def wrap(x):
        return (x + np.pi) % (2 * np.pi) - np.pi
    return len(a) == len(b) and all(any(np.max(np.abs(wrap(x.q - y.q))) <= 1e-9 for y in b) for x in a)


def timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - start


def main(names):
    for name in names:
        structure = check_loops(load_spec(ROOT / "specs" / "loops" / f"{name}.yaml"))
        q = structure.generic
        actuated = q[list(structure.kernel.equations.actuated)]
        target = structure.kernel.end_effector(q)[0]
        for kind, call, given in (("fk", closed_fk, actuated), ("ik", closed_ik, target)):
            _PLANS.clear()
            first, derive = timed(call, structure, given)
            again, solve = timed(call, structure, given)
            general, newton = timed(call, structure, given, method="Gauss-Newton")
            print(f"{name:14s} {kind}: {first.method:12s} first call {derive:7.2f} s, again {solve:6.3f} s, "
                  f"{len(again.modes)} modes; Gauss-Newton {newton:6.2f} s, {len(general.modes)} modes; "
                  f"agree: {same(again.modes, general.modes)}")
        if name == "stewart-gough":
            from test_loops_closed_form import stewart_configuration
            q, R, B, P = stewart_configuration(np.array([0.02, -0.01, 0.82]), (0.05, -0.04, 0.1))
            target = np.eye(4)
            target[:3, :3], target[:3, 3] = R, q[18:21]
            result = closed_ik(structure, target)
            lengths = [np.linalg.norm(p - b) for p, b in zip(P, B)]
            print(f"{name:14s} ik at the typed pose: {len(result.modes)} mode(s), |d - |P - B||_max = "
                  f"{max(np.max(np.abs(m.q[[2, 5, 8, 11, 14, 17]] - lengths)) for m in result.modes):.1e}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["four-bar", "five-bar", "delta", "3-rrr", "stewart-gough"])
