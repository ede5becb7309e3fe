"""Sweeps of large URDF trees (issue 18): the pointwise kernels beside the symbolic derivation, same run.

For each robot (default example-robot-data's alex_nub_hands, 19 joints, and allegro_right_hand,
16): CPU seconds to build the sweep's kernels, robotspec.compile.kinematics.PointwiseKernel
(link transforms composed in floats) and robotspec.dynamics.numeric.NumericGravity, and to
evaluate them on 3 and 1,000 samples; then the whole `robotspec sweep --samples 3` command,
start-up included; and the baseline, the symbolic route these robots took before (the frames and
Jacobian derived and compiled, robotspec.compile.kinematics._matrices + compile_kernel; g from the
symbolic Euler-Lagrange equations), each in a subprocess stopped at --baseline-limit CPU seconds
(default 60; "> LIMIT" when it did not end). The largest difference between the two routes' frames
and Jacobians, and g, is printed where both ended.

    python bench/bench_large_tree.py [--baseline-limit SECONDS] [--only NAME]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from example_robots import ROBOTS  # noqa: E402

from robotspec import load_spec  # noqa: E402
from robotspec.compile.kinematics import compile_kinematics  # noqa: E402
from robotspec.spec.configuration import substitution  # noqa: E402
from robotspec.sweep import compile_gravity, evaluate, sample_sweep  # noqa: E402

TREES = {
    "alex_nub_hands": "alex_description/urdf/alex_nub_hands.urdf",
    "allegro_right_hand": "allegro_hand_description/urdf/allegro_right_hand.urdf",
}

BASELINE = r"""
import sys, numpy as np
from robotspec import load_spec
from robotspec.compile import kinematics
from robotspec.spec.configuration import substitution
spec = load_spec(sys.argv[1])
values = substitution(spec, {}, numeric=True)
q = np.load(sys.argv[2])
if sys.argv[4] == "kinematics":
    out = kinematics.compile_kernel(kinematics._matrices(spec, values), spec.coordinates, values)(q)
    np.savez(sys.argv[3], frames=np.stack([out[f"frame{i}"] for i in range(1, len(spec.links) + 1)], 1),
             jacobian=out["jacobian"])
else:  # the symbolic g of the Euler-Lagrange equations, as robotspec.sweep.compile_gravity derived it before
    import sympy
    from robotspec.dynamics.lagrange import equations_of_motion
    eom = equations_of_motion(spec, values)
    g = sympy.Matrix([eom.to_sympy(entry) for entry in eom.gravity])
    np.savez(sys.argv[3], gravity=kinematics.compile_kernel({"g": g}, spec.coordinates, values)(q)["g"][:, :, 0])
"""


def cpu() -> float:
    return time.process_time()


def child_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def baseline(path: pathlib.Path, q: np.ndarray, limit: float, tmp: pathlib.Path, part: str):
    """(CPU seconds or None past the limit, its arrays or None) of the symbolic route's ``part``
    (kinematics: frames and J; gravity: g)."""
    np.save(tmp / "q.npy", q)
    before = child_cpu()
    limit_cpu = f"import resource; resource.setrlimit(resource.RLIMIT_CPU, ({int(limit)}, {int(limit) + 5}))\n"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    result = subprocess.run([sys.executable, "-c", limit_cpu + BASELINE, str(path), str(tmp / "q.npy"),
                             str(tmp / "out.npz"), part], env=env, capture_output=True, text=True)
    spent = child_cpu() - before
    if result.returncode != 0:
        return None, None
    return spent, dict(np.load(tmp / "out.npz"))


def command(path: pathlib.Path, tmp: pathlib.Path) -> float:
    before = child_cpu()
    subprocess.run([sys.executable, "-m", "robotspec", "sweep", str(path), "--samples", "3", "-q",
                    "-o", str(tmp / "sweep.rrd")], env={**os.environ, "PYTHONPATH": str(ROOT)}, check=True,
                   capture_output=True)
    return child_cpu() - before


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--baseline-limit", type=float, default=60.0)
    parser.add_argument("--only", default=None)
    args = parser.parse_args()
    print(f"machine: {os.uname().machine}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    for name, relative in TREES.items():
        if args.only and name != args.only:
            continue
        path = ROBOTS / relative
        spec = load_spec(path)
        values = substitution(spec, {}, numeric=True)
        start = cpu()
        kinematics, gravity = compile_kinematics(spec, values), compile_gravity(spec, values)
        built = cpu() - start
        figures = []
        for samples in (3, 1000):
            configurations = sample_sweep(spec, values, samples, seed=1)
            start = cpu()
            evaluate(spec, kinematics, configurations, gravity)
            figures.append(cpu() - start)
        with tempfile.TemporaryDirectory() as directory:
            tmp = pathlib.Path(directory)
            whole = command(path, tmp)
            q = sample_sweep(spec, values, 3, seed=1).q
            pointwise = evaluate(spec, kinematics, sample_sweep(spec, values, 3, seed=1), gravity)
            symbolic = {part: baseline(path, q, args.baseline_limit, tmp, part) for part in ("kinematics", "gravity")
                        if part == "kinematics" or gravity is not None}
        print(f"\n{name}: {spec.n} joints, {len(spec.links)} links; kernels "
              f"{type(kinematics.kernel).__name__}, {type(gravity).__name__ if gravity else 'no gravity'}")
        print(f"  build the kernels                 {built:8.2f} s CPU")
        print(f"  evaluate 3 / 1,000 samples        {figures[0]:8.3f} / {figures[1]:.2f} s CPU "
              f"(frames, J, its measures, g)")
        print(f"  robotspec sweep --samples 3       {whole:8.2f} s CPU (start-up included)")
        for part, (spent, arrays) in symbolic.items():
            label = f"baseline: symbolic {'frames and J' if part == 'kinematics' else 'g'}"
            if spent is None:
                print(f"  {label:33s} > {args.baseline_limit:g} s CPU (stopped)")
                continue
            names = ("frames", "jacobian") if part == "kinematics" else ("gravity",)
            error = max(float(np.abs(getattr(pointwise, name) - arrays[name]).max()) for name in names)
            print(f"  {label:33s} {spent:8.2f} s CPU; largest difference {error:.1e}")

if __name__ == "__main__":
    main()
