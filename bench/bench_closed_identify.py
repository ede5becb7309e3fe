"""Identification of closed chains: excite --simulate then identify, in process, beside a tree's in the same run.

    python bench/bench_closed_identify.py [--samples 100] [--iterations 20] [--noise 0.01]

For each closed chain of specs/loops (the five-bar, the four-bar, the 3-RRR, the Delta) and, as the baseline,
the tree specs/five-bar.yaml (Spong's parallelogram, the same links): the regression's seconds (base parameters
sampled in one assembly mode), excite's (the Fourier series with the passive coordinates tracked in that mode),
the simulated torques' (the closed chain's inverse dynamics tau_a = S^T tau_tree), identify's (wls and physical)
and, noise-free, the largest error of the wls estimate relative to the largest true base parameter; with
--noise SIGMA (relative to the largest |tau|) the largest |error| / std. CPU seconds (process time), after
a warm-up run of the baseline (the imports); a closed chain's regression column includes compiling its
inverse dynamics.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from robotspec.cli.closed_identification import (actuated_path, closed_identification, closed_torques,  # noqa: E402
                                                 excite_limits)
from robotspec.identify import methods  # noqa: E402
from robotspec.identify.excitation import excite, joint_limits, simulate, write_csv  # noqa: E402
from robotspec.identify.identification import accumulate_files, regression, spec_base_values  # noqa: E402
from robotspec.spec.configuration import substitution  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402


def clock():
    return time.process_time()


def run(name, samples, iterations, noise, folder):
    robot = load_spec(ROOT / "specs" / name)
    figures = {}
    start = clock()
    if robot.loops is None:
        closed = load_spec(ROOT / "specs" / "loops" / name)      # the tree takes the closed chain's numbers
        numbers = {p.name: p.value for p in closed.parameters}
        values = substitution(robot, {p.name: numbers[p.name] for p in robot.parameters}, numeric=True)
        result, path = regression(robot, values, drives=False, numeric=True), None
        limits = joint_limits(robot, values, 1.0, 2.0)
        torques = None
    else:
        closed = closed_identification(robot, {}, rigid=True, seed=0)
        result, values = closed.result, closed.structure.values
        limits, path, torques = excite_limits(closed, values, 1.0, 2.0), actuated_path(closed), closed_torques(closed)
    figures["regression"] = clock() - start
    start = clock()
    found = excite(result, values, limits, 10.0, 5, samples, iterations=iterations, seed=0, path=path).optimized
    figures["excite"] = clock() - start
    start = clock()
    tau = simulate(result, values, found.rows(), 0.0, 0, torques)
    figures["torques"] = clock() - start
    truth = spec_base_values(result, values)
    rows = {}
    for sigma in (0.0, noise):
        data = str(Path(folder) / f"{Path(name).stem}-{sigma}.csv")
        noisy = tau + np.random.default_rng(1).normal(0, sigma * float(np.max(np.abs(tau))), tau.shape) if sigma else tau
        write_csv(data, robot, found, noisy, list(result.equation_names))
        start = clock()
        acc = accumulate_files(result, [data], values)
        wls = methods.fit(result, acc, values, "wls").fit
        physical = methods.fit(result, acc, values, "physical")
        figures[f"identify {sigma:g}"] = clock() - start
        rows[sigma] = (wls, physical.physical)
    wls, consistent = rows[0.0]
    error = float(np.max(np.abs(wls.estimate - truth)) / max(1.0, float(np.max(np.abs(truth)))))
    sigmas = float(np.max(np.abs(rows[noise][0].estimate - truth) / rows[noise][0].std))
    return robot, len(result.base), found.condition, figures, error, sigmas, consistent


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--samples", type=int, default=100)
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--noise", type=float, default=0.01)
    options = parser.parse_args()
    print(f"{options.samples} samples, {options.iterations} descent steps, noise {options.noise:g} of max |tau|; "
          "CPU seconds")
    print(f"{'spec':32} {'b':>3} {'cond':>8} {'regression':>10} {'excite':>7} {'torques':>7} {'identify':>8} "
          f"{'error (0)':>10} {'max |e|/std':>11} physical")
    with tempfile.TemporaryDirectory() as folder:
        run("five-bar.yaml", options.samples, 0, options.noise, folder)   # warm-up: the imports (clarabel, ...)
        for name in ("five-bar.yaml", "loops/five-bar.yaml", "loops/four-bar.yaml", "loops/3-rrr.yaml",
                     "loops/delta.yaml"):
            robot, b, condition, figures, error, sigmas, consistent = run(name, options.samples, options.iterations,
                                                                           options.noise, folder)
            label = name + ("  (tree baseline)" if robot.loops is None else "")
            print(f"{label:32} {b:3d} {condition:8.4g} {figures['regression']:10.2f} {figures['excite']:7.2f} "
                  f"{figures['torques']:7.3f} {figures['identify 0']:8.2f} {error:10.2e} {sigmas:11.2f} "
                  f"{'yes' if consistent else 'no'}")


if __name__ == "__main__":
    main()
