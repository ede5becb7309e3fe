"""Equations of motion: robotspec's derivation against the plain textbook sympy route, same run.

Figures:

- derivation time in-process (D, every Christoffel symbol, C and g; best of 3) of
  robotspec.equations_of_motion, and of the in-repo baseline: the textbook route in
  plain sympy (frames by DH products, COM Jacobians, D = sum m Jv^T Jv + Jw^T R I R^T Jw,
  c_ijk = 1/2 (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k), C, g = dV/dq; no simplification);
- size: sympy count_ops of the printed D (all n^2 entries, parsed back from the
  printed text; plus the printed definitions of the barycentric parameters when
  there are any) against the baseline's D, and, for the 3-axis elbow arm, against
  what sympy.simplify of the baseline's D reaches in a 120 s budget;
- the whole ``robotspec dynamics SPEC`` command, start-up and output included
  (wall time of a subprocess, best of 3).

    python bench/bench_dynamics.py            # all of it (about a minute)
    python bench/bench_dynamics.py --quick    # no simplify, no baseline for Panda
"""

from __future__ import annotations

import pathlib
import signal
import subprocess
import sys
import time

import sympy

from robotspec import equations_of_motion, load_spec
from robotspec.kinematics.forward import link_transform
from robotspec.render.dynamics import Printer, choose_fourier

ROOT = pathlib.Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
ELBOW = ROOT / "bench" / "elbow-3r.yaml"
SIMPLIFY_BUDGET = 120.0


def best_of(function, repeat=3):
    best, value = float("inf"), None
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - start)
    return best, value


# ----------------------------------------------------------------------------
# the baseline


def textbook(spec):
    """Plain sympy, no simplification: (D, Christoffel symbols, C, g) by the textbook formulas."""
    q = sympy.Matrix(spec.coordinates)
    n = spec.n
    frames = []
    for link in spec.links:
        parent = spec.base if link.parent == 0 else frames[link.parent - 1]
        frames.append(parent * link_transform(spec, link))
    D = sympy.zeros(n, n)
    V = 0
    gravity = sympy.Matrix(spec.gravity)
    for link, frame in zip(spec.links, frames):
        R, origin = frame[:3, :3], frame[:3, 3]
        rc = origin + R * sympy.Matrix(link.com)
        Jv = rc.jacobian(q)
        Jw = sympy.zeros(3, n)
        for joint in spec.chain(link.index):
            if joint.joint != "revolute":
                continue
            axis_frame = joint.parent if spec.convention == "standard" else joint.index
            axis = (spec.base if axis_frame == 0 else frames[axis_frame - 1])[:3, 2]
            for k in range(n):
                Jw[:, k] += axis * sympy.diff(joint.theta, q[k])
        D += link.mass * Jv.T * Jv + Jw.T * R * link.inertia * R.T * Jw
        V -= link.mass * (gravity.T * rc)[0]
    christoffel = {(i, j, k): (sympy.diff(D[k, j], q[i]) + sympy.diff(D[k, i], q[j]) - sympy.diff(D[i, j], q[k])) / 2
                   for k in range(n) for i in range(n) for j in range(i, n)}
    qd = sympy.symbols(f"qd1:{n + 1}")
    C = sympy.Matrix(n, n, lambda k, j: sum(christoffel[min(i, j), max(i, j), k] * qd[i] for i in range(n)))
    g = [sympy.diff(V, qk) for qk in q]
    return D, christoffel, C, g


def ops(entries) -> int:
    return sum(sympy.count_ops(entry) for entry in entries)


class _Timeout(Exception):
    pass


def simplified_ops(D, budget: float) -> tuple[int, float, int]:
    """count_ops of D after sympy.simplify of each distinct entry within ``budget`` seconds.

    Entries whose simplify does not finish in their share of the budget keep their
    unsimplified form. Returns (ops, seconds, entries that timed out).
    """
    def alarm(*_):
        raise _Timeout()

    signal.signal(signal.SIGALRM, alarm)
    n = D.shape[0]
    pairs = [(k, j) for k in range(n) for j in range(k, n)]
    result = sympy.Matrix(D)
    start, timeouts = time.perf_counter(), 0
    for index, (k, j) in enumerate(pairs):
        share = max(0.01, (budget - (time.perf_counter() - start)) / (len(pairs) - index))
        signal.setitimer(signal.ITIMER_REAL, share)
        try:
            result[k, j] = result[j, k] = sympy.simplify(D[k, j])
        except _Timeout:
            timeouts += 1
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
    return ops(result), time.perf_counter() - start, timeouts


# ----------------------------------------------------------------------------
# robotspec


def derive(spec):
    eom = equations_of_motion(spec)
    eom.C  # noqa: B018  (C is derived on first use)
    return eom


def printed_ops(eom) -> tuple[int, int]:
    """(count_ops of the printed D, of the printed barycentric definitions)."""
    printer = Printer(eom, choose_fourier(eom))
    names = {str(s): sympy.Symbol(str(s)) for s in eom.barycentric}
    D = [sympy.sympify(printer(x), locals=names) for row in eom.D for x in row]
    definitions = [sympy.sympify(printer(value), locals=names) for value in eom.barycentric.values()]
    return ops(D), ops(definitions)


def command_time(spec_path) -> float:
    def run():
        subprocess.run([sys.executable, "-m", "robotspec", "dynamics", str(spec_path)], cwd=ROOT,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return best_of(run)[0]


def main() -> None:
    quick = "--quick" in sys.argv[1:]
    robots = [("elbow-3r (bench)", ELBOW), ("puma560-symbolic", SPECS / "puma560-symbolic.yaml"),
              ("puma560", SPECS / "puma560.yaml"), ("panda", SPECS / "panda.yaml")]
    print("derivation of D, all Christoffel symbols, C and g, in-process (seconds, best of 3 / one baseline run)")
    print(f"{'robot':<18} {'robotspec s':>11} {'baseline s':>10} | {'printed D ops':>13} {'+ defs':>6} "
          f"| {'baseline D ops':>14} | {'command s':>9}")
    elbow_baseline = None
    for name, path in robots:
        spec = load_spec(str(path))
        ours, eom = best_of(lambda: derive(spec))
        d_ops, def_ops = printed_ops(eom)
        if quick and name == "panda":
            baseline_text, baseline_ops = "(skipped)", ""
        else:
            start = time.perf_counter()
            D, *_ = textbook(spec)
            baseline_text = f"{time.perf_counter() - start:.2f}"
            baseline_ops = ops(D)
            if path == ELBOW:
                elbow_baseline = D
        command = command_time(path) if path != ELBOW else None
        print(f"{name:<18} {ours:>11.3f} {baseline_text:>10} | {d_ops:>13} {def_ops:>6} | {baseline_ops:>14} | "
              + (f"{command:>9.2f}" if command is not None else f"{'':>9}"))
    if not quick and elbow_baseline is not None:
        simplified, seconds, timeouts = simplified_ops(elbow_baseline, SIMPLIFY_BUDGET)
        print(f"\nelbow-3r: sympy.simplify of the baseline's D, {SIMPLIFY_BUDGET:.0f} s budget: {simplified} ops "
              f"in {seconds:.1f} s ({timeouts} entries timed out)")


if __name__ == "__main__":
    main()
