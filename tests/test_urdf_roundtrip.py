"""spec -> URDF -> spec: the written URDF read back (as DH rows, convert --dh) gives the same robot.

For every shipped serial spec (symbolic parameters given seeded values with
--set), the end-effector pose, the geometric Jacobian, M and tau (damping,
motors, joint and point springs and gravity included) of the spec read back from its URDF equal
the original's to 1e-12 at random configurations; Pinocchio and yourdfpy load
every written URDF, and Pinocchio's M and end-effector pose agree with the spec's.
Read back as general joints instead, every spec (trees and the general-joint specs of
tests/data too) gives the same fk, J, M and tau.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy

from conftest import ALL_SPECS
from robotspec.kinematics.forward import geometric_jacobian
from robotspec.convert.dh import dh_document
from robotspec.convert.urdf_writer import unresolved, write_urdf
from robotspec.dynamics.joint_frames import acceleration_symbols, velocity_symbols
from robotspec.dynamics.programs import dynamics_program
from robotspec.kinematics.forward import forward_kinematics
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import load_spec, loads_spec
from robotspec.spec.urdf import read_urdf
from urdf_support import PinocchioRobot, evaluate_program

TOL = 1e-12


def serial(spec) -> bool:
    return all(link.parent == link.index - 1 for link in spec.links)


def overrides_for(spec):
    """Seeded positive values for the parameters without one."""
    return {name: sympy.Float(0.3 + 0.1 * k) for k, name in enumerate(unresolved(spec))}


def numbers(spec, program, fk_values, q, qd, qdd):
    at = {**fk_values, **{c: sympy.Float(v) for c, v in zip(spec.coordinates, q)}}
    fk = forward_kinematics(spec, at)
    point = {**dict(zip(spec.coordinates, q)), **dict(zip(velocity_symbols(spec), qd)),
             **dict(zip(acceleration_symbols(spec), qdd))}
    out = evaluate_program(program, point)
    return (np.array(fk.end_effector.evalf(), dtype=float), np.array(geometric_jacobian(fk, simplify=False).evalf(), dtype=float),
            out["M"], out["tau"].ravel())


SERIAL = [path for path in ALL_SPECS if serial(load_spec(path))]


@pytest.mark.parametrize("path", SERIAL, ids=lambda p: p.stem)
def test_spec_to_urdf_to_spec_is_the_same_robot(path, tmp_path):
    spec = load_spec(path)
    overrides = overrides_for(spec)
    text = write_urdf(spec, overrides)
    urdf = tmp_path / f"{path.stem}.urdf"
    urdf.write_text(text)
    robot = read_urdf(text, str(urdf))
    back = loads_spec(dh_document(robot, spec.convention, "tool0").text, str(urdf))
    assert [c.name for c in back.coordinates] == [c.name for c in spec.coordinates]
    values = spec.parameter_values(overrides)
    back_values = back.parameter_values()
    program = dynamics_program(spec, values, base_parameters=False)
    back_program = dynamics_program(back, back_values, base_parameters=False)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, qd, qdd = (rng.uniform(-1.2, 1.2, spec.n) for _ in range(3))
        ours = numbers(spec, program, values, q, qd, qdd)
        theirs = numbers(back, back_program, back_values, q, qd, qdd)
        for a, b in zip(ours, theirs):
            assert np.allclose(a, b, atol=TOL, rtol=0), (a, b)


@pytest.mark.parametrize("path", SERIAL, ids=lambda p: p.stem)
def test_written_urdf_loads_in_pinocchio_and_yourdfpy(path, tmp_path):
    import yourdfpy
    spec = load_spec(path)
    overrides = overrides_for(spec)
    urdf = tmp_path / f"{path.stem}.urdf"
    urdf.write_text(write_urdf(spec, overrides))
    model = yourdfpy.URDF.load(str(urdf), load_meshes=False, build_scene_graph=True)
    assert "tool0" in model.link_map
    oracle = PinocchioRobot(urdf)
    values = spec.parameter_values(overrides)
    coupled = any(len([q for q in spec.coordinates if sympy.diff(link.joint_value, q) != 0]) > 1
                  for link in spec.links)
    q = np.random.default_rng(5).uniform(-1, 1, spec.n)
    displacement = {c.name: v for c, v in zip(spec.coordinates, q)}
    for name in oracle.model.names[1:]:
        if name not in displacement:           # a mimic joint: multiplier * leader
            link, coordinate = name.split("__")
            owner = spec.link_named(link)
            displacement[name] = float(sympy.diff(owner.joint_value, spec.symbol(coordinate))) * displacement[coordinate]
    frames, M, _, _ = oracle.compute(displacement)
    at = {**values, **{c: sympy.Float(v) for c, v in zip(spec.coordinates, q)}}
    ee = np.array(forward_kinematics(spec, at).end_effector.evalf(), dtype=float)
    assert np.allclose(frames["tool0"], ee, atol=1e-12)
    if not coupled and not any(link.motor for link in spec.links):   # Pinocchio knows no rotor inertia
        program = dynamics_program(spec, values, base_parameters=False, outputs=("M",))
        ours = evaluate_program(program, dict(zip(spec.coordinates, q)))["M"]
        index = [oracle.velocity_index(c.name) for c in spec.coordinates]
        assert np.allclose(ours, M[np.ix_(index, index)], atol=1e-12)


def test_symbolic_parameters_are_named_or_set():
    spec = load_spec([p for p in ALL_SPECS if p.stem == "planar-2r"][0])
    with pytest.raises(RobotspecError, match=r"no value for I1, I2, g, l1, l2, lc1, lc2, m1, m2; .*--set"):
        write_urdf(spec)


# -- through general joints: every shipped spec (trees too), and every URDF in tests/data/urdf ------------------

DATA = Path(__file__).parent / "data"
NOT_URDF = {"coupled": "its alpha moves with u", "general-tree": "its alpha moves with q2",
            "moving-origin": "its origin moves with q1, q3"}   # a coordinate in alpha or in an origin
GENERAL = ALL_SPECS + sorted(p for p in DATA.glob("*.yaml") if p.stem not in NOT_URDF)   # general joints


@pytest.mark.parametrize("stem", sorted(NOT_URDF))
def test_a_coordinate_outside_the_joint_axis_is_refused_with_its_line(stem, cli, tmp_path):
    result = cli("convert", DATA / f"{stem}.yaml", "-o", tmp_path / "out.urdf")
    assert result.status == 2 and NOT_URDF[stem] in result.stderr and "Traceback" not in result.stderr, result
    assert f"{DATA / stem}.yaml:" in result.stderr and not (tmp_path / "out.urdf").exists()


@pytest.mark.parametrize("path", GENERAL, ids=lambda p: p.stem)
def test_spec_to_urdf_to_general_spec_is_the_same_robot(path):
    """fk, J, M and tau (Newton-Euler/CRBA programs; damping, motors, springs, gravity) for every
    shipped spec, trees included, read back from its URDF as general joints."""
    from robotspec.spec.urdf import loads_urdf
    spec = load_spec(path)
    overrides = overrides_for(spec)
    back = loads_urdf(write_urdf(spec, overrides), f"{path.stem}.urdf", tip="tool0")
    assert [c.name for c in back.coordinates] == [c.name for c in spec.coordinates]
    values, back_values = spec.parameter_values(overrides), back.parameter_values()
    program = dynamics_program(spec, values, base_parameters=False)
    back_program = dynamics_program(back, back_values, base_parameters=False)
    rng = np.random.default_rng(4)
    for _ in range(2):
        q, qd, qdd = (rng.uniform(-1.2, 1.2, spec.n) for _ in range(3))
        for a, b in zip(numbers(spec, program, values, q, qd, qdd),
                        numbers(back, back_program, back_values, q, qd, qdd)):
            assert np.allclose(a, b, atol=TOL * max(1.0, np.abs(a).max()), rtol=0), (a, b)   # 1e-12 of the scale


@pytest.mark.parametrize("name", ["ur5.urdf", "panda.urdf", "double_pendulum.urdf", "double_pendulum_continuous.urdf"])
def test_urdf_to_spec_to_urdf_is_the_same_robot(name, tmp_path):
    """Pinocchio on the written URDF and on the original: every link frame, M, g, rnea at the same joints."""
    from urdf_support import URDFS
    original = PinocchioRobot(URDFS / name)
    spec = load_spec(URDFS / name)
    written = tmp_path / name
    written.write_text(write_urdf(spec))
    again = PinocchioRobot(written)
    rng = np.random.default_rng(9)
    for _ in range(2):
        q = dict(zip(spec.coordinate_names, rng.uniform(-1, 1, spec.n)))
        qd = dict(zip(spec.coordinate_names, rng.uniform(-1, 1, spec.n)))
        displacement = {n: q.get(n, q.get(_leader(original, n), 0.0)) for n in original.model.names[1:]}
        rates = {n: qd.get(n, qd.get(_leader(original, n), 0.0)) for n in original.model.names[1:]}
        frames, M, g, tau = original.compute(displacement, rates)
        names = again.model.names[1:]
        frames2, M2, g2, tau2 = again.compute({n: displacement.get(n, displacement[n.split("__")[-1]]) for n in names},
                                              {n: rates.get(n, rates[n.split("__")[-1]]) for n in names})
        for link in spec.links:
            assert np.allclose(frames[link.name], frames2[link.name], atol=TOL), link.name
        order = [again.velocity_index(n) for n in original.model.names[1:] if n in names]
        keep = [original.velocity_index(n) for n in original.model.names[1:] if n in names]
        assert np.allclose(M[np.ix_(keep, keep)], M2[np.ix_(order, order)], atol=TOL)
        assert np.allclose(g[keep], g2[order], atol=TOL)
        assert np.allclose(tau[keep], tau2[order], atol=TOL)


def _leader(oracle, joint):
    """The Panda's finger_joint2 mimics finger_joint1 (multiplier 1): the same displacement."""
    return {"panda_finger_joint2": "panda_finger_joint1"}.get(joint, joint)
