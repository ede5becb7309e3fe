"""dynamics --at of a robot with joint friction on the numeric route (the conformance matrix: xarm7's
`<dynamics friction>` sent `dynamics --at` to the symbolic route, which stopped at its budget on a
7-axis arm). The friction term is checked by hand (fv v + fc sign(v) + f0, fc tanh(v / eps)), the
rest of tau against Pinocchio's rnea (which has no friction), everything against the exact route."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

FRICTION_ARM = """\
<?xml version="1.0"?>
<robot name="friction-arm">
  <link name="base"/>
  <link name="upper"><inertial><origin xyz="0.2 0 0"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.05" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="lower"><inertial><origin xyz="0.15 0.02 0"/><mass value="0.8"/>
    <inertia ixx="0.005" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.3" rpy="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="2"/>
    <dynamics damping="0.7" friction="0.25"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="lower"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 0.6 0.8"/><limit lower="-2" upper="2" effort="10" velocity="2"/>
    <dynamics friction="0.5"/></joint>
</robot>
"""

# every friction coefficient, a smooth Coulomb term, on a DH arm with values
FRICTION_DH = """\
robotspec: 1
name: friction-dh
convention: standard
links:
  - {joint: revolute, theta: q1, a: 0.4, alpha: pi/2, d: 0.2, mass: 2, com: [-0.2, 0, 0],
     inertia: {ixx: 0.01, iyy: 0.03, izz: 0.03}, friction: {viscous: 0.3, coulomb: 0.2, offset: 0.05}}
  - {joint: revolute, theta: q2, a: 0.3, alpha: 0, d: 0, mass: 1, com: [-0.15, 0, 0],
     inertia: {ixx: 0.005, iyy: 0.01, izz: 0.01}, friction: {coulomb: 0.4, smooth: 0.1}}
"""

AT, QD, QDD = [0.3, -0.4], [0.5, -1.2], [0.1, 0.2]


def dynamics(cli, path, *extra):
    result = cli("dynamics", path, "--at", ",".join(map(str, AT)), "--qd", ",".join(map(str, QD)),
                 "--qdd", ",".join(map(str, QDD)), "-f", "json", *extra)
    assert result.status == 0, result
    return json.loads(result.stdout)


def vector(document, key):
    return np.array(document[key], dtype=float).reshape(-1)


@pytest.mark.parametrize("name, text, friction", [
    ("arm.urdf", FRICTION_ARM, [0.25 * math.copysign(1, QD[0]), 0.5 * math.copysign(1, QD[1])]),
    ("arm.yaml", FRICTION_DH, [0.3 * QD[0] + 0.2 * math.copysign(1, QD[0]) + 0.05, 0.4 * math.tanh(QD[1] / 0.1)]),
])
def test_dynamics_at_a_state_with_friction_is_numeric(cli, tmp_path, name, text, friction):
    path = tmp_path / name
    path.write_text(text)
    numeric, exact = dynamics(cli, path), dynamics(cli, path, "--exact")
    assert numeric["potential"] is None, "the numeric route (no potential) answers, not the symbolic one"
    assert exact["potential"] is not None
    np.testing.assert_allclose(vector(numeric["terms"], "friction"), friction, atol=1e-12)
    assert set(numeric["terms"]) == set(exact["terms"])
    for key in numeric["terms"]:
        np.testing.assert_allclose(vector(numeric["terms"], key), vector(exact["terms"], key), atol=1e-10)
    for key in ("D", "g", "tau"):
        np.testing.assert_allclose(vector(numeric, key), vector(exact, key), atol=1e-10)


def test_friction_arm_tau_without_its_terms_is_pinocchios(cli, tmp_path):
    from urdf_support import PinocchioRobot
    path = tmp_path / "arm.urdf"
    path.write_text(FRICTION_ARM)
    document = dynamics(cli, path)
    extra = sum(vector(document["terms"], key) for key in document["terms"])
    np.testing.assert_allclose(extra, [0.7 * QD[0] + 0.25, -0.5], atol=1e-12)   # damping b v + fc sign(v)
    names = ("shoulder", "elbow")
    _, _, _, tau = PinocchioRobot(path).compute(dict(zip(names, AT)), dict(zip(names, QD)), dict(zip(names, QDD)))
    np.testing.assert_allclose(vector(document, "tau") - extra, tau, atol=1e-9)
