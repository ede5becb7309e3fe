"""General joints in the spec format (docs/spec-format.md, "General joints"): loading, errors, exactness."""

from __future__ import annotations

import pytest
import sympy

from robotspec.kinematics.forward import forward_kinematics
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import loads_spec

HEAD = "robotspec: 1\nlinks:\n"


def errors(text):
    with pytest.raises(SpecError) as caught:
        loads_spec(text, "arm.yaml")
    return [(d.line, d.col, d.message) for d in caught.value.diagnostics]


def test_axis_is_normalized_exactly_and_rotations_stay_exact():
    spec = loads_spec(HEAD + "  - {joint: revolute, origin: {xyz: [0, 0, 1], rpy: [pi/2, 0, 0]}, axis: [1, 1, 0]}\n")
    link = spec.links[0]
    assert link.axis == (sympy.sqrt(2) / 2, sympy.sqrt(2) / 2, 0)
    assert spec.convention == "general"
    H = forward_kinematics(spec).end_effector.subs(spec.coordinates[0], 0)
    assert H == sympy.Matrix([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 1], [0, 0, 0, 1]])


def test_rpy_decimal_near_a_right_angle_is_snapped_with_a_warning():
    spec = loads_spec(HEAD + "  - {joint: revolute, origin: {rpy: [0, 1.5707963267949, 0]}, axis: [0, 0, 1]}\n")
    assert spec.links[0].origin[:3, :3] == sympy.Matrix([[0, 0, 1], [0, 1, 0], [-1, 0, 0]])
    assert any("pi/2" in w.message and "rpy[1]" in w.message for w in spec.warnings)


def test_zero_axis_is_a_located_error():
    found = errors(HEAD + "  - {joint: revolute, axis: [0, 0, 0]}\n")
    assert any(line == 3 and "axis is the zero vector" in message for line, _, message in found)


def test_dh_entries_and_general_keys_do_not_mix():
    found = errors("robotspec: 1\nconvention: standard\nlinks:\n  - {joint: revolute, axis: [0, 0, 1], a: 1}\n")
    assert any("'a' is a DH entry" in message for _, _, message in found)


def test_convention_is_required_only_with_a_dh_row():
    found = errors(HEAD + "  - {joint: revolute, axis: [0, 0, 1]}\n  - {joint: revolute, a: 1}\n")
    assert any("missing required key 'convention'" in message for _, _, message in found)


def test_rotation_must_be_a_rotation():
    found = errors(HEAD + "  - {joint: prismatic, axis: [0, 0, 1], origin: {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 2]]}}\n")
    assert any("is not a rotation" in message for _, _, message in found)


def test_value_needs_coordinates():
    found = errors(HEAD + "  - {joint: revolute, axis: [0, 0, 1], value: 2*q1}\n")
    assert any("'value' needs 'coordinates'" in message for _, _, message in found)
    spec = loads_spec("robotspec: 1\ncoordinates: [u]\nlinks:\n  - {joint: revolute, axis: [0, 0, 1], value: 2*u}\n")
    assert spec.links[0].joint_value == 2 * spec.coordinates[0]


def test_an_origin_may_move_with_the_coordinates():
    """xyz and rpy entries of the coordinates: the origin's factors are screw motions, the link
    transform is Trans(xyz) Rz Ry Rx with them (typed here), and J counts their rates."""
    import numpy as np
    from robotspec.kinematics.forward import geometric_jacobian
    spec = loads_spec(HEAD.replace("links:", "coordinates: [u, v]\nlinks:") +
                      "  - {joint: revolute, origin: {xyz: [u/2, 0, 0], rpy: [0, 0, v]}, axis: [0, 0, 1], value: u}\n")
    u, v = spec.coordinates
    assert spec.links[0].moving_origin == ((u / 2, 0, 0), (0, 0, v))
    fk = forward_kinematics(spec)
    c, s = sympy.cos(u + v), sympy.sin(u + v)
    assert sympy.simplify(fk.end_effector - sympy.Matrix([[c, -s, 0, u / 2], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])) \
        == sympy.zeros(4)
    J = np.array(geometric_jacobian(fk).subs({u: 0.3, v: -0.2}).evalf(), dtype=float)
    assert np.allclose(J, [[0.5, 0], [0, 0], [0, 0], [0, 0], [0, 0], [1, 1]])   # x = u/2; the angle u + v


def test_a_moving_origin_beside_a_rotation_matrix_is_an_error():
    text = HEAD.replace("links:", "coordinates: [u]\nlinks:") + \
        "  - {joint: revolute, origin: {xyz: [u, 0, 0], rotation: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, " \
        "axis: [0, 0, 1], value: u}\n"
    assert any("xyz moves with the coordinates beside a rotation matrix" in m for _, _, m in errors(text))
