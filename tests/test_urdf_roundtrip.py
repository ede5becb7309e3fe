"""spec -> URDF -> spec: the written URDF read back (as DH rows, convert --dh) gives the same robot.

For every shipped serial spec (symbolic parameters given seeded values with
--set), the end-effector pose, the geometric Jacobian, M and tau (damping,
motors and joint springs included) of the spec read back from its URDF equal
the original's to 1e-12 at random configurations; Pinocchio and yourdfpy load
every written URDF, and Pinocchio's M and end-effector pose agree with the spec's.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy

from conftest import ALL_SPECS
from robotspec.codegen.generate import frame_jacobian
from robotspec.convert.dh import dh_document
from robotspec.convert.urdf_writer import unresolved, write_urdf
from robotspec.dynamics.newton_euler import acceleration_symbols, dynamics_program, velocity_symbols
from robotspec.kinematics.forward import forward_kinematics
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import load_spec, loads_spec
from robotspec.spec.urdf import read_urdf
from urdf_support import PinocchioRobot, evaluate_program

TOL = 1e-12


def serial(spec) -> bool:
    return all(link.parent == link.index - 1 for link in spec.links)


def overrides_for(spec):
    """Seeded positive values for the parameters without one; point springs (not written yet) at k = 0."""
    names = unresolved(spec)
    values = {name: sympy.Float(0.3 + 0.1 * k) for k, name in enumerate(names)}
    for spring in spec.springs:
        for symbol in sympy.sympify(spring.k).free_symbols:
            values[symbol.name] = sympy.Integer(0)
    return values


def numbers(spec, program, fk_values, q, qd, qdd):
    at = {**fk_values, **{c: sympy.Float(v) for c, v in zip(spec.coordinates, q)}}
    fk = forward_kinematics(spec, at)
    point = {**dict(zip(spec.coordinates, q)), **dict(zip(velocity_symbols(spec), qd)),
             **dict(zip(acceleration_symbols(spec), qdd))}
    out = evaluate_program(program, point)
    return (np.array(fk.end_effector.evalf(), dtype=float), np.array(frame_jacobian(fk).evalf(), dtype=float),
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
