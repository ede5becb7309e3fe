"""The loader against the robots typed in tests/robot_data.py from their sources.

Every spec of specs/ (and the serial ones of tests/data/) is loaded by robotspec and
its parsed values, with the typed sample values for the symbolic parameters,
compared entry by entry with the typed data: DH rows (the joint's offset and its
coordinate map), parents, joint types, masses, centres of mass, inertia matrices
(each of the nine entries, so a transposed or misplaced product of inertia shows),
motors, springs, gravity, base, tool and end effector. A loader bug (inertia
assembly, the base's rpy, the COM) fails here, not silently in both sides of a
comparison.
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest
import sympy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import robot_data  # noqa: E402

from robotspec import load_spec  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def spec_file(name):
    for folder in ("specs", os.path.join("tests", "data")):
        path = os.path.join(ROOT, folder, f"{name}.yaml")
        if os.path.exists(path):
            return path
    raise FileNotFoundError(name)


def test_every_shipped_spec_is_typed():
    shipped = sorted(name[:-5] for name in os.listdir(os.path.join(ROOT, "specs")) if name.endswith(".yaml"))
    assert robot_data.SHIPPED == shipped


def number(expr, values):
    return float(sympy.sympify(expr).xreplace(values))


@pytest.mark.parametrize("name", sorted(robot_data.BUILDERS))
def test_parsed_spec_equals_the_typed_data(name):
    spec = load_spec(spec_file(name))
    symbolic = {p.name for p in spec.parameters if p.value is None}
    assert symbolic == set(robot_data.SAMPLES[name]), "the spec's symbolic parameters are the typed samples'"
    values = spec.parameter_values(robot_data.SAMPLES[name])
    typed = robot_data.robot(name)
    assert spec.name == typed.name
    assert list(spec.coordinate_names) == list(typed.coordinates)
    assert spec.convention == typed.convention
    assert len(spec.links) == len(typed.links)
    zero = {q: 0 for q in spec.coordinates}
    close = dict(rtol=0, atol=1e-12)
    for parsed, expected in zip(spec.links, typed.links):
        where = f"{name} link {parsed.index}"
        body = expected.body
        assert parsed.joint == {"R": "revolute", "P": "prismatic"}[body.joint], where
        assert parsed.parent == expected.parent, where
        if expected.name:
            assert parsed.name == expected.name, where
        own = parsed.theta if parsed.joint == "revolute" else parsed.d
        other = parsed.d if parsed.joint == "revolute" else parsed.theta
        for entry in (parsed.a, parsed.alpha, other):
            assert not entry.free_symbols & set(spec.coordinates), f"{where}: only the joint's own entry moves"
        drive = [number(sympy.diff(own, q).xreplace(values), values) for q in spec.coordinates]
        np.testing.assert_allclose(drive, expected.drive, err_msg=f"{where} coordinate map", **close)
        offset = number(own.xreplace(zero), values)
        other_value = number(other, values)
        typed_own, typed_other = (body.theta, body.d) if body.joint == "R" else (body.d, body.theta)
        np.testing.assert_allclose([number(parsed.a, values), number(parsed.alpha, values), offset, other_value],
                                   [body.a, body.alpha, typed_own, typed_other], err_msg=f"{where} a, alpha, offset",
                                   **close)
        np.testing.assert_allclose(number(parsed.mass, values), body.mass, err_msg=f"{where} mass", **close)
        np.testing.assert_allclose([number(c, values) for c in parsed.com], body.com, err_msg=f"{where} com", **close)
        np.testing.assert_allclose(np.array(parsed.inertia.xreplace(values), dtype=float), body.inertia,
                                   err_msg=f"{where} inertia", **close)
        motor = number(parsed.motor.gear_ratio**2 * parsed.motor.inertia, values) if parsed.motor else 0.0
        np.testing.assert_allclose(motor, expected.motor, rtol=1e-12, atol=0, err_msg=f"{where} motor")
        damping = number(parsed.damping, values) if parsed.damping is not None else 0.0
        assert damping == pytest.approx(expected.damping, abs=1e-12), where
        spring = (number(parsed.spring.k, values), number(parsed.spring.rest, values)) if parsed.spring else None
        assert spring == (pytest.approx(expected.spring) if expected.spring else None), where
    np.testing.assert_allclose([number(g, values) for g in spec.gravity], typed.gravity, **close)
    np.testing.assert_allclose(np.array(spec.base.xreplace(values), dtype=float), typed.base, **close)
    np.testing.assert_allclose(np.array(spec.tool.xreplace(values), dtype=float), typed.tool, **close)
    assert spec.end_effector == typed.end_effector
    assert len(spec.springs) == len(typed.springs)
    for parsed, expected in zip(spec.springs, typed.springs):
        assert parsed.link == expected.link and parsed.name == expected.name
        np.testing.assert_allclose([number(x, values) for x in (*parsed.point, *parsed.anchor, parsed.k)],
                                   [*expected.point, *expected.anchor, expected.k], **close)


def test_the_comparison_sees_a_wrong_entry(monkeypatch):
    """A typed robot with one product of inertia moved fails the comparison (the test can fail)."""
    original = robot_data.BUILDERS["panda"]

    def moved():
        robot = original()
        I = robot.links[2].body.inertia
        I[0, 1], I[0, 2] = I[0, 2], I[0, 1]
        I[1, 0], I[2, 0] = I[0, 1], I[0, 2]
        return robot

    monkeypatch.setitem(robot_data.BUILDERS, "panda", moved)
    with pytest.raises(AssertionError, match="link 3 inertia"):
        test_parsed_spec_equals_the_typed_data("panda")


def test_base_and_tool_rpy_are_parsed_as_urdf_does(write_spec):
    """No shipped spec has a base, so a spec here: base and tool {xyz, rpy} against their matrices
    written out by hand from URDF's definition (roll about x, then pitch about y, then yaw about z, all
    about fixed axes: R = Rz(yaw) Ry(pitch) Rx(roll)). Roll = pitch = 90 deg: x -> -z, y -> x, z -> -y;
    roll = yaw = 90 deg: x -> y, y -> z, z -> x."""
    spec = load_spec(write_spec("""
        robotspec: 1
        convention: standard
        base: {xyz: [1, 2, 3], rpy: [pi/2, pi/2, 0]}
        tool: {xyz: [0.1, 0, 0], rpy: [pi/2, 0, pi/2]}
        links:
          - {joint: R, a: 1}
    """))
    base = [[0, 1, 0, 1], [0, 0, -1, 2], [-1, 0, 0, 3], [0, 0, 0, 1]]
    tool = [[0, 0, 1, 0.1], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]]
    np.testing.assert_allclose(np.array(spec.base, dtype=float), base, atol=1e-15)
    np.testing.assert_allclose(np.array(spec.tool, dtype=float), tool, atol=1e-15)


def test_puma560_corrected_inertias_keep_the_published_dynamics():
    """specs/puma560.yaml moves 0.01 kg m^2 from link 1's waist moment to link 3's two moments normal to
    joint 3, so that link 3's moments are a rigid body's; D(q) and tau must be those of Corke's published
    moments (robot_data.PUMA_PUBLISHED_INERTIA), by tests/reference.py's Newton-Euler on both sets."""
    import reference as ref

    typed = robot_data.robot("puma560")

    def serial(moments):
        return ref.SerialRobot([ref.SerialLink("R", a=item.body.a, alpha=item.body.alpha, d=item.body.d,
                                               mass=item.body.mass, com=item.body.com, inertia=np.diag(m))
                                for item, m in zip(typed.links, moments)])

    corrected = [np.diag(item.body.inertia) for item in typed.links]
    published = serial(robot_data.PUMA_PUBLISHED_INERTIA)
    ours = serial(corrected)
    a, b, c = sorted(robot_data.PUMA_PUBLISHED_INERTIA[2])
    assert a + b < c  # why: the published link 3 is no rigid body
    for moments in corrected[1:]:
        a, b, c = sorted(moments)
        assert a + b >= c - 1e-15
    rng = np.random.default_rng(7)
    for _ in range(6):
        q, qd, qdd = rng.uniform(-2, 2, (3, 6))
        np.testing.assert_allclose(ref.mass_matrix(ours, q), ref.mass_matrix(published, q), rtol=0, atol=1e-13)
        np.testing.assert_allclose(ref.rnea(ours, q, qd, qdd), ref.rnea(published, q, qd, qdd), rtol=0, atol=1e-12)
