"""Simulating closed chains (robotspec.loops.forward) against what it did not compute.

The closed five-bar in Spong's parallelogram mode has the dynamics of specs/five-bar.yaml (the
parallelogram written as a tree in absolute angles): its actuated trajectory must be that spec's,
integrated by robotspec.simulate (another integrator, other kernels), to 1e-9. The loops stay
closed to 1e-12 along the run and the energy of a passive run is conserved to RK4's error.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from conftest import ROOT
from robotspec.loops.check import check_loops, named_configurations
from robotspec.loops.forward import ClosedModel, simulate_closed
from robotspec.simulate.model import SimulationModel
from robotspec.simulate.run import simulate
from robotspec.spec.loader import load_spec


def test_closed_five_bar_moves_as_spongs_parallelogram():
    closed = check_loops(load_spec(ROOT / "specs" / "loops" / "five-bar.yaml"), with_gamma=True)
    q0 = named_configurations(closed.spec, closed.values)[0]     # home: the parallelogram mode
    q0[0] += 0.3
    q0[2], q0[3] = q0[0] - q0[1], q0[1] - q0[0]                   # q3 = q1 - q2, q4 = q2 - q1 (Spong's assembly)
    rates = np.array([0.5, -1.0])
    run = simulate_closed(ClosedModel(closed), q0, rates, 0.1, 1e-3)
    tree = load_spec(ROOT / "specs" / "five-bar.yaml")
    numbers = closed.spec.parameter_values()
    values = {tree.symbol(p.name): numbers[closed.spec.symbol(p.name)] for p in tree.parameters}
    reference = simulate(SimulationModel(tree, values), q0[:2], rates, 0.1, 1e-3)
    assert np.max(np.abs(reference.q - run.q[:, :2])) <= 1e-9
    assert np.max(np.abs(reference.qd - run.qd_a)) <= 1e-8
    assert run.closure <= 1e-12 and run.velocity_closure <= 1e-12
    assert run.drift <= 1e-8 * abs(run.energy[0])


def test_simulate_command_on_a_closed_chain():
    command = [sys.executable, "-m", "robotspec", "simulate", str(ROOT / "specs" / "loops" / "four-bar.yaml"),
               "--duration", "0.05", "--torque", "gravity", "-f", "json"]
    done = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["stabilisation"] == "projection" and summary["steps"] == 50
    assert summary["closure"] <= 1e-12
    start = dict(zip(["q1", "q2", "q3"], [np.pi / 3, -0.587983672154, 1.31298822814]))   # the spec's 'open'
    for name, value in start.items():      # gravity compensation holds the linkage where it started
        assert abs(summary["final"]["q"][name] - value) <= 1e-9
    refused = subprocess.run(command[:5] + ["--csv", "out.csv"], capture_output=True, text=True, timeout=300)
    assert refused.returncode == 2 and "--csv not available" in refused.stderr and "Traceback" not in refused.stderr
