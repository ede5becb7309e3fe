"""``codegen --what fd``: the generated NumPy, Python and C forward dynamics against Pinocchio's aba.

The route kept is the one with fewer operations, and --stats prints both routes' counts
(each the route's own program, optimized alone, as the kept one is).
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import pin_model  # noqa: E402
import robot_data  # noqa: E402
from test_codegen import CC, CLibrary, numpy_module, python_module  # noqa: E402
from test_forward_dynamics import close, pinocchio_qdd, states  # noqa: E402

from robotspec import load_spec  # noqa: E402
from robotspec.codegen.generate import code_model  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.parametrize("name", ["puma560", "belt-2r"])
def test_generated_fd_equals_pinocchio(name, tmp_path):
    spec = load_spec(os.path.join(ROOT, "specs", f"{name}.yaml"))
    model = code_model(spec, ("fd",), "baked", robot_data.SAMPLES[name])
    assert model.function("fd").arguments == ("q", "qd", "tau")
    routes = model.routes["fd"]
    kept = next(iter(routes))
    assert routes[kept] == min(c for c in routes.values() if c is not None)
    assert model.counts("fd")[0].total <= routes[kept]
    robot = robot_data.robot(name)
    pinocchio = pin_model.PinRobot(robot)
    n = spec.n
    rows = states(n, seed=11)
    expected = np.array([pinocchio_qdd(robot, pinocchio, r[:n], r[n:2 * n], r[2 * n:]) for r in rows])
    batch = numpy_module(model).fd(rows[:, :n], rows[:, n:2 * n], rows[:, 2 * n:])
    close(batch, expected, f"{name} NumPy fd", 1e-9)
    python = python_module(model)
    close([python.fd(r[:n], r[n:2 * n], r[2 * n:]) for r in rows], expected, f"{name} Python fd", 1e-9)
    if CC is not None:
        library = CLibrary(model, tmp_path)
        close([library("fd", r[:n], r[n:2 * n], r[2 * n:]) for r in rows], expected, f"{name} C fd", 1e-9)


def test_fd_beside_the_other_functions(tmp_path):
    """fd generated with M and tau in one model (shared subexpressions, no clash of intermediates)."""
    spec = load_spec(os.path.join(ROOT, "specs", "puma560.yaml"))
    model = code_model(spec, ("M", "tau", "fd"))
    robot = robot_data.robot("puma560")
    pinocchio = pin_model.PinRobot(robot)
    module = numpy_module(model)
    for r in states(6, count=2, seed=12):
        q, qd, tau = r[:6], r[6:12], r[12:]
        close(module.fd(q, qd, tau), pinocchio_qdd(robot, pinocchio, q, qd, tau), "fd beside M, tau", 1e-9)
        close(module.M(q), pinocchio.M(q), "M beside fd", 1e-9)
        close(module.tau(q, qd, qd), pinocchio.rnea(q, qd, qd), "tau beside fd", 1e-9)


def test_fd_stats_print_both_routes(cli):
    result = cli("codegen", os.path.join(ROOT, "specs", "puma560.yaml"), "--what", "fd", "--stats", "-f", "json")
    assert result.status == 0, result
    stats = json.loads(result.stdout)["fd"]
    assert set(stats["routes"]) == {"ltdl", "aba"} and all(v > 0 for v in stats["routes"].values())
    text = cli("codegen", os.path.join(ROOT, "specs", "puma560.yaml"), "--what", "fd", "--stats")
    assert "LTDL of M" in text.stdout and "articulated-body algorithm" in text.stdout and "kept:" in text.stdout
    # a mimic joint: ABA does not apply, and says so
    text = cli("codegen", os.path.join(ROOT, "tests", "data", "urdf", "panda.urdf"), "--what", "fd", "--stats")
    assert text.status == 0 and "articulated-body algorithm does not apply" in text.stdout, text
