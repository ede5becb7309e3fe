"""The integrators' C loop (robotspec/simulate/native_loop.c) against run.py's Python loop: the same
steps, the same numbers to rounding, the same located errors; friction falls back to Python."""

from __future__ import annotations

import os
import shutil
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(__file__))
import robot_data  # noqa: E402
from test_simulate import PENDULUM, model  # noqa: E402

from robotspec import load_spec  # noqa: E402
from robotspec.simulate import native_loop  # noqa: E402
from robotspec.simulate.inputs import expression_input, gravity_input, pd_input, zero_input  # noqa: E402
from robotspec.simulate.model import SimulationModel  # noqa: E402
from robotspec.simulate.run import simulate  # noqa: E402
from robotspec.spec.errors import RobotspecError  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
pytestmark = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc): the loop runs in Python")
PLANAR = (os.path.join(ROOT, "specs", "planar-2r.yaml"), tuple(sorted(robot_data.SAMPLES["planar-2r"].items())))


def same_run(a, b):
    for name in ("t", "q", "qd", "qdd", "tau", "kinetic", "potential", "work_in", "dissipated"):
        expected = getattr(a, name)
        scale = max(1.0, float(np.max(np.abs(expected))))
        np.testing.assert_allclose(getattr(b, name), expected, rtol=0, atol=1e-10 * scale, err_msg=name)


@pytest.mark.parametrize("integrator", ["rk4", "semi-implicit", "variational"])
def test_the_c_loop_takes_the_python_loops_steps(integrator):
    """The damped double pendulum (URDF damping 0.05) under a time-varying input."""
    sim = model(os.path.join(ROOT, "tests", "data", "urdf", "double_pendulum.urdf"))
    law = expression_input(sim.spec, sim.values, "0.5*sin(2*t), -0.2*joint2_dot + 0.1")
    assert native_loop.applies(sim, law, integrator)
    python = simulate(sim, [0.4, -0.3], [0.5, 0.0], 0.5, 1e-3, integrator, law, compiled_loop=False)
    compiled = simulate(sim, [0.4, -0.3], [0.5, 0.0], 0.5, 1e-3, integrator, law)
    same_run(python, compiled)
    assert compiled.dissipated[-1] > 1e-4 and abs(compiled.work_in[-1]) > 1e-4


def test_the_c_loop_takes_every_input():
    sim = model(*PLANAR)
    target = np.array([0.5, -0.4])
    for law in (zero_input(2), gravity_input(sim.gravity), pd_input(sim.gravity, 30.0, 5.0, target, "x")):
        assert native_loop.applies(sim, law, "rk4")
        same_run(simulate(sim, [0.3, 0.2], [0.0, 1.0], 0.3, 1e-3, "rk4", law, compiled_loop=False),
                 simulate(sim, [0.3, 0.2], [0.0, 1.0], 0.3, 1e-3, "rk4", law))


@pytest.mark.parametrize("integrator", ["rk4", "variational"])
def test_the_c_loop_fails_where_the_python_loop_does(integrator):
    """A step far too long for the motion: the same located error from both loops."""
    sim = model(*PLANAR)
    messages = []
    for compiled in (False, True):
        with pytest.raises(RobotspecError, match="at step") as error:
            simulate(sim, [0.3, 0.2], [40.0, -60.0], 200.0, 0.2, integrator, compiled_loop=compiled)
        messages.append(str(error.value))
    assert messages[0] == messages[1]


@pytest.mark.parametrize("integrator", ["rk4", "variational"])
def test_joint_friction_in_the_c_loop(write_spec, integrator):
    """Viscous and smoothed Coulomb friction (fv v + fc tanh(v / eps)) on a pendulum: the C loop takes the
    Python loop's steps, the dissipated work is the integral of the friction power typed here, and
    E - W_in + W_diss stays put."""
    spec = load_spec(write_spec(PENDULUM.replace("com: [0, 0, 0]", "com: [0, 0, 0]\n        friction: "
                                                 "{viscous: 0.1, coulomb: 0.05, smooth: 0.01}")))
    sim = SimulationModel(spec, spec.parameter_values())
    assert native_loop.applies(sim, zero_input(1), integrator)
    python = simulate(sim, [0.3], [0.0], 1.0, 1e-3, integrator, compiled_loop=False)
    compiled = simulate(sim, [0.3], [0.0], 1.0, 1e-3, integrator)
    same_run(python, compiled)
    rate = compiled.qd[:, 0]
    power = (0.1 * rate + 0.05 * np.tanh(rate / 0.01)) * rate
    trapezoid = float(np.sum((power[1:] + power[:-1]) / 2) * 1e-3)
    assert compiled.dissipated[-1] == pytest.approx(trapezoid, rel=1e-3) and trapezoid > 1e-2
    assert np.max(compiled.drift) < (1e-8 if integrator == "rk4" else 1e-4)


def test_the_recordings_cached_kinematics_equal_the_numpy_kernels(tmp_path, monkeypatch):
    """compile_kinematics with a cache key (one C kernel, the recording's) against the NumPy kernel
    (checked against Pinocchio in tests/test_pinocchio.py), at random configurations."""
    from robotspec.compile.kinematics import compile_kinematics
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    spec = load_spec(os.path.join(ROOT, "specs", "cylindrical.yaml"))
    values = spec.parameter_values(robot_data.SAMPLES.get("cylindrical", {}))
    q = np.random.default_rng(2).uniform(-3, 3, (5, spec.n))
    expected = compile_kinematics(spec, values).kernel(q)
    for _ in range(2):   # derived and compiled, then loaded from the cache
        cached = compile_kinematics(spec, values, "cylindrical test")
        out = cached.kernel(q)
        assert sorted(out) == sorted(expected)
        for name in expected:
            np.testing.assert_allclose(out[name], expected[name], rtol=0, atol=1e-12, err_msg=name)
    assert cached.task_rows == compile_kinematics(spec, values).task_rows
