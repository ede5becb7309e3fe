"""Derivation time of the regressor and the base parameters, beside the equations of motion of the same robot.

    python bench/bench_regressor.py

For each robot, best of three warm runs (sympy's cache cleared before each): the
standard parameters and base parameters (robotspec.identify.base_parameters), the
straight-line program of Y and Yb (robotspec.identify.regressor), the numeric checks,
and as the in-run baseline the Euler-Lagrange derivation of D, the Christoffel symbols
and g (robotspec.dynamics.lagrange.equations_of_motion). Then the evaluation of Yb over a
batch of 10,000 samples (compiled NumPy) against Pinocchio's computeJointTorqueRegressor
called per sample, when Pinocchio is installed.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from sympy.core.cache import clear_cache

from robotspec import load_spec
from robotspec.identify.base_parameters import base_parameters
from robotspec.identify.identification import regression
from robotspec.dynamics.lagrange import equations_of_motion
from robotspec.identify.regressor import regressor_program, standard_parameters

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = ("puma560-symbolic.yaml", "puma560.yaml", "stanford.yaml", "panda.yaml")


def best(function, repeat=3):
    times = []
    for _ in range(repeat):
        clear_cache()
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return min(times), value


def main() -> None:
    print("| robot | p | b | base parameters s | Y, Yb program s | whole regression (with checks) s "
          "| baseline: D, c_ijk, g s |")
    print("|---|---|---|---|---|---|---|")
    for name in ROBOTS:
        spec = load_spec(ROOT / "specs" / name)
        standard = standard_parameters(spec)
        t_base, base = best(lambda: base_parameters(spec, standard))
        t_program, _ = best(lambda: regressor_program(spec, standard, None, base))
        t_all, _ = best(lambda: regression(spec), repeat=1)
        t_eom, _ = best(lambda: equations_of_motion(spec))
        print(f"| {name} | {len(standard)} | {len(base)} | {t_base:.2f} | {t_program:.2f} | {t_all:.2f} | "
              f"{t_eom:.2f} |")
    spec = load_spec(ROOT / "specs" / "puma560.yaml")
    result = regression(spec, drives=False)
    kernel = result.kernel(spec.parameter_values(), ("Yb",))
    rng = np.random.default_rng(0)
    rows = rng.uniform(-2, 2, (10000, 18))
    start = time.perf_counter()
    kernel(rows)
    batch = (time.perf_counter() - start) / len(rows)
    print(f"\nYb of puma560 (rigid, b = {len(result.base)}): {batch * 1e6:.2f} us per sample over a batch of 10,000")
    try:
        import pinocchio as pin
    except ImportError:
        print("Pinocchio not installed: no peer figure")
        return
    model = pin.buildSampleModelManipulator()
    data = model.createData()
    q, v, a = pin.randomConfiguration(model), np.zeros(model.nv), np.zeros(model.nv)
    start = time.perf_counter()
    for _ in range(10000):
        pin.computeJointTorqueRegressor(model, data, q, v, a)
    print(f"Pinocchio computeJointTorqueRegressor (sample 6-joint manipulator, 10 x 6 columns): "
          f"{(time.perf_counter() - start) / 10000 * 1e6:.2f} us per call")


if __name__ == "__main__":
    main()
