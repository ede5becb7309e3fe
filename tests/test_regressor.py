"""The regressor, the base parameters and friction, checked against models that do not use robotspec.

- Y beta equals the torques of tests/reference.py's numeric Newton-Euler (plus motor inertia and
  friction written out by hand) for robots typed in here;
- the number of base parameters of the shipped robots equals the numeric rank of Pinocchio's
  computeJointTorqueRegressor stacked over random samples (models built from DH rows typed here);
- friction: the equations of motion and codegen's tau against the hand formula.
"""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np
import pytest

import reference as ref
from robotspec.spec.loader import load_spec, loads_spec

ROOT = Path(__file__).resolve().parent.parent
SPECS = ROOT / "specs"
PI = math.pi


def _regression(spec, drives=True, values=None):
    from robotspec.identify.identification import regression
    return regression(spec, values, drives=drives)


@functools.lru_cache(maxsize=None)
def _shipped(name, drives=True):
    return _regression(load_spec(SPECS / name), drives)


def _Y(result, values, q, qd, qdd, name="Y"):
    return result.kernel(values)(np.concatenate([q, qd, qdd]))[name][0]


# ----------------------------------------------------------------------------
# Y beta against the reference Newton-Euler

PUMA_TYPED = [  # Corke's mdl_puma560: a, alpha, d, mass, com, diag(inertia) about the COM
    (0, PI / 2, 0, 0.0, (0, 0, 0), (0, 0.35, 0)),
    (0.4318, 0, 0, 17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539)),
    (0.0203, -PI / 2, 0.15005, 4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.086, 0.0125)),
    (0, PI / 2, 0.4318, 0.82, (0, 0.019, 0), (1.8e-3, 1.3e-3, 1.8e-3)),
    (0, -PI / 2, 0, 0.34, (0, 0, 0), (0.3e-3, 0.4e-3, 0.3e-3)),
    (0, 0, 0, 0.09, (0, 0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3)),
]
PUMA_MOTORS = [(200e-6, -62.6111), (200e-6, 107.815), (200e-6, -53.7063), (33e-6, 76.0364), (33e-6, 71.923),
               (33e-6, 76.686)]


def _spec_beta(result, values):
    return np.array([float(p.value.xreplace(values)) for p in result.standard])


def test_puma_regressor_times_beta_is_the_reference_torque():
    spec = load_spec(SPECS / "puma560.yaml")
    result = _shipped("puma560.yaml")
    values = spec.parameter_values()
    beta = _spec_beta(result, values)
    robot = ref.SerialRobot([ref.SerialLink("R", a=a, alpha=alpha, d=d, mass=m, com=c, inertia=np.diag(i))
                             for a, alpha, d, m, c, i in PUMA_TYPED])
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-2, 2, (3, 6))
        expected = ref.rnea(robot, q, qd, qdd) + np.array([r * r * j for j, r in PUMA_MOTORS]) * qdd
        assert np.allclose(_Y(result, values, q, qd, qdd) @ beta, expected, rtol=1e-12, atol=1e-10)


MODIFIED_RPR = """
robotspec: 1
name: rpr-friction
convention: modified
parameters: {L: 0.7, e: 0.05}
links:
  - joint: revolute
    alpha: 0
    mass: 3.0
    com: [0.1, 0.05, 0.2]
    inertia: {ixx: 0.05, iyy: 0.06, izz: 0.04, ixy: 0.001, ixz: 0.002, iyz: 0.003}
    damping: 0.4
    friction: {viscous: 0.1, coulomb: 0.8, offset: -0.2}
  - joint: prismatic
    a: 0.3
    alpha: -pi/2
    theta: 0.2
    d: q2 + 0.1
    mass: 2.0
    com: [0.02, -0.03, 0.1]
    inertia: {ixx: 0.02, iyy: 0.025, izz: 0.01, ixy: -0.002}
    friction: {coulomb: 1.5, smooth: e}
    motor: {inertia: 1e-4, gear_ratio: 20}
  - joint: revolute
    a: 0.1
    alpha: pi/2
    d: L
    mass: 1.0
    com: [0.05, 0.0, -0.04]
    inertia: {ixx: 0.004, iyy: 0.005, izz: 0.003, iyz: 0.0005}
    friction: {offset: 0.3}
"""


def _rpr_reference():
    def inertia(xx, yy, zz, xy=0.0, xz=0.0, yz=0.0):
        return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    return ref.SerialRobot([
        ref.SerialLink("R", a=0, alpha=0, d=0, mass=3.0, com=(0.1, 0.05, 0.2),
                       inertia=inertia(0.05, 0.06, 0.04, 0.001, 0.002, 0.003)),
        ref.SerialLink("P", a=0.3, alpha=-PI / 2, theta=0.2, d=0.1, mass=2.0, com=(0.02, -0.03, 0.1),
                       inertia=inertia(0.02, 0.025, 0.01, -0.002)),
        ref.SerialLink("R", a=0.1, alpha=PI / 2, d=0.7, mass=1.0, com=(0.05, 0.0, -0.04),
                       inertia=inertia(0.004, 0.005, 0.003, yz=0.0005)),
    ], convention="modified")


def _rpr_drives(qd, qdd):
    """Friction and motor by hand: (0.4 + 0.1) qd1 + 0.8 sign(qd1) - 0.2; 400e-4 qdd2 + 1.5 tanh(qd2/0.05); 0.3."""
    return np.array([0.5 * qd[0] + 0.8 * np.sign(qd[0]) - 0.2,
                     400 * 1e-4 * qdd[1] + 1.5 * np.tanh(qd[1] / 0.05),
                     0.3])


def test_modified_dh_prismatic_friction_regressor_against_reference():
    spec = loads_spec(MODIFIED_RPR, "rpr.yaml")
    result = _regression(spec)
    names = [p.name for p in result.standard]
    assert names[10:14] == ["fv1", "fc1", "f0_1", "XX2"]
    assert {"Ia2", "fc2", "f0_3"} <= set(names) and "fv2" not in names
    values = spec.parameter_values()
    beta = _spec_beta(result, values)
    assert beta[names.index("fv1")] == pytest.approx(0.5)  # damping and viscous friction summed
    robot = _rpr_reference()
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, 3))
        expected = ref.rnea(robot, q, qd, qdd) + _rpr_drives(qd, qdd)
        Y = _Y(result, values, q, qd, qdd)
        assert np.allclose(Y @ beta, expected, rtol=1e-12, atol=1e-10)
        b = np.array([float(p.value.xreplace(values)) for p in result.base.parameters])
        assert np.allclose(_Y(result, values, q, qd, qdd, "Yb") @ b, expected, rtol=1e-10, atol=1e-10)
    assert result.check.ok


def test_friction_in_equations_of_motion_and_generated_tau(tmp_path):
    from robotspec.codegen.generate import code_model, render
    from robotspec.dynamics.lagrange import equations_of_motion
    from robotspec.dynamics.checks import numeric
    spec = loads_spec(MODIFIED_RPR, "rpr.yaml")
    eom = equations_of_motion(spec, spec.parameter_values())
    assert list(eom.terms) == ["damping", "friction"]
    f = numeric(eom)
    source = render(code_model(spec, ("tau",)), "numpy")["source"]
    namespace = {}
    exec(compile(source, "generated", "exec"), namespace)  # code generated from the spec typed above
    robot = _rpr_reference()
    rng = np.random.default_rng(9)
    for _ in range(4):
        q, qd, qdd = rng.uniform(-1.5, 1.5, (3, 3))
        expected = ref.rnea(robot, q, qd, qdd) + _rpr_drives(qd, qdd)
        assert np.allclose(f(q, qd, qdd)[4], expected, rtol=1e-10, atol=1e-10)
        assert np.allclose(namespace["tau"](q, qd, qdd), expected, rtol=1e-10, atol=1e-10)


def test_friction_spec_errors(tmp_path):
    from robotspec.spec.errors import SpecError
    base = "robotspec: 1\nconvention: standard\nlinks:\n  - joint: R\n    friction: {friction}\n"
    for text, message in [("{smooth: 0.1, viscous: 1}", "'smooth' needs 'coulomb'"),
                          ("{coulomb: 1, smooth: -1}", "expected a velocity > 0"),
                          ("{}", "at least one of viscous, coulomb, offset"),
                          ("{stiction: 1}", "unknown key 'stiction'")]:
        with pytest.raises(SpecError) as error:
            loads_spec(base.replace("{friction}", text), "f.yaml")
        assert message in str(error.value)
        assert "f.yaml:5:" in str(error.value)


# ----------------------------------------------------------------------------
# base parameters


def test_symbolic_puma_has_36_base_parameters_with_khalils_regrouping():
    spec = load_spec(SPECS / "puma560-symbolic.yaml")
    result = _regression(spec)
    assert len(result.base) == 36 and result.check.ok and result.check.rank == 36
    definitions = {p.name: str(p.definition) for p in result.base.parameters}
    # link 6: XXR6 = XX6 - YY6 (rule for a revolute joint), link 1 only ZZR1
    assert definitions["XXR6"] == "XX6 - YY6"
    assert not any(name.endswith("1") and name != "ZZR1" for name in definitions)
    assert definitions["ZZR5"] == "YY5 + YY6"


def test_corke_puma_rigid_has_36_and_motors_add_their_columns():
    assert len(_shipped("puma560.yaml", False).base) == 36
    with_motors = _shipped("puma560.yaml")
    names = [p.name for p in with_motors.base.parameters]
    assert "Ia1" not in names and "ZZR1" in names  # Ia1 has ZZR1's column: regrouped
    zz = next(p for p in with_motors.base.parameters if p.name == "ZZR1")
    assert "Ia1" in str(zz.definition)
    assert with_motors.check.ok


def _pinocchio_model(convention, rows):
    """rows: (joint 'R'|'P', a, alpha, d, theta[, parent]) with constants; the joint's own value adds to theta
    or d; parent is a 1-based row index (default the previous row, 0 the base)."""
    pin = pytest.importorskip("pinocchio")
    model = pin.Model()

    def rot(axis, angle):
        c, s = math.cos(angle), math.sin(angle)
        if axis == "x":
            return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    def se3(R=np.eye(3), p=(0, 0, 0)):
        return pin.SE3(np.asarray(R, dtype=float), np.asarray(p, dtype=float))

    after = {0: se3()}  # row -> fixed transform from its joint frame to its link frame (the base: identity)
    indices = {0: 0}
    for i, (joint, a, alpha, d, theta, *parent) in enumerate(rows, 1):
        parent = parent[0] if parent else i - 1
        placement = after[parent]
        if convention == "modified":
            placement = placement * se3(rot("x", alpha)) * se3(p=(a, 0, 0))
        if joint == "R" and theta:
            placement = placement * se3(rot("z", theta))
        if joint == "P" and d:
            placement = placement * se3(p=(0, 0, d))
        kind = pin.JointModelRZ() if joint == "R" else pin.JointModelPZ()
        indices[i] = model.addJoint(indices[parent], kind, placement, f"j{i}")
        model.appendBodyToJoint(indices[i], pin.Inertia.Random(), pin.SE3.Identity())
        own = se3(rot("z", theta)) if joint == "P" else se3(p=(0, 0, d))
        after[i] = own * se3(p=(a, 0, 0)) * se3(rot("x", alpha)) if convention == "standard" else own
    return pin, model


def _pinocchio_rank(convention, rows, gravity=(0, 0, -9.81), samples=40, seed=1):
    pin, model = _pinocchio_model(convention, rows)
    model.gravity = pin.Motion(np.array(gravity, dtype=float), np.zeros(3))
    data = model.createData()
    rng = np.random.default_rng(seed)
    stack = []
    for _ in range(samples):
        q, v, a = rng.uniform(-PI, PI, model.nq), rng.uniform(-1, 1, model.nv), rng.uniform(-1, 1, model.nv)
        stack.append(np.array(pin.computeJointTorqueRegressor(model, data, q, v, a)))
    from robotspec.identify.base_parameters import numeric_rank
    return numeric_rank(np.vstack(stack))


SHIPPED = {  # DH rows (joint, a, alpha, d, theta) typed from each spec's source; generic numbers for symbols
    "planar-2r.yaml": ("standard", [("R", 1.0, 0, 0, 0), ("R", 0.7, 0, 0, 0)], (0, -9.81, 0)),
    "cartesian-ppp.yaml": ("standard", [("P", 0, PI / 2, 0.5, PI / 2), ("P", 0, -PI / 2, 0, PI / 2),
                                         ("P", 0, 0, 0, 0)]),
    "cylindrical.yaml": ("standard", [("R", 0, 0, 0.8, 0), ("P", 0, -PI / 2, 0, 0), ("P", 0, 0, 0, 0)]),
    "scara-alpha.yaml": ("standard", [("R", 0.4, 0, 0, 0), ("R", 0.3, PI, 0, 0), ("P", 0, 0, 0, 0),
                                      ("R", 0, 0, 0.1, 0)]),
    "stanford.yaml": ("standard", [("R", 0, -PI / 2, 0.412, 0), ("R", 0, PI / 2, 0.154, 0),
                                   ("P", 0, 0, 0, -PI / 2), ("R", 0, -PI / 2, 0, 0), ("R", 0, PI / 2, 0, 0),
                                   ("R", 0, 0, 0.263, 0)]),
    "puma560.yaml": ("standard", [("R", a, alpha, d, 0) for a, alpha, d, *_ in PUMA_TYPED]),
    "ur5.yaml": ("standard", [("R", 0, PI / 2, 0.089159, 0), ("R", -0.425, 0, 0, 0), ("R", -0.39225, 0, 0, 0),
                              ("R", 0, PI / 2, 0.10915, 0), ("R", 0, -PI / 2, 0.09465, 0),
                              ("R", 0, 0, 0.0823, 0)]),
    "panda.yaml": ("modified", [("R", 0, 0, 0.333, 0), ("R", 0, -PI / 2, 0, 0), ("R", 0, PI / 2, 0.316, 0),
                                ("R", 0.0825, PI / 2, 0, 0), ("R", -0.0825, -PI / 2, 0.384, 0),
                                ("R", 0, PI / 2, 0, 0), ("R", 0.088, PI / 2, 0, 0)]),
}


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_base_parameter_count_is_pinocchios_regressor_rank(name):
    convention, rows, *gravity = SHIPPED[name]
    expected = _pinocchio_rank(convention, rows, *gravity)
    result = _shipped(name, False)
    assert len(result.base) == expected
    assert result.check.ok


def test_pinocchio_model_matches_the_reference_kinematics():
    """The typed Pinocchio chain is the DH chain: its last joint's position against tests/reference.py."""
    pin, model = _pinocchio_model("standard", SHIPPED["stanford.yaml"][1])
    data = model.createData()
    robot = ref.SerialRobot([ref.SerialLink(j, a=a, alpha=al, d=d, theta=t) for j, a, al, d, t in
                             SHIPPED["stanford.yaml"][1]])
    q = np.array([0.3, -0.4, 0.5, 0.2, -0.7, 0.9])
    pin.forwardKinematics(model, data, q)
    axes = ref.joint_axes(robot, q)
    for k, (joint, *_) in enumerate(SHIPPED["stanford.yaml"][1]):
        z, origin = axes[k]
        moved = origin + (q[k] * z if joint == "P" else 0)  # Pinocchio's frame of a prismatic joint slides
        assert np.allclose(data.oMi[k + 1].translation, moved, atol=1e-12)
        assert np.allclose(data.oMi[k + 1].rotation[:, 2], axes[k][0], atol=1e-12)


# ----------------------------------------------------------------------------
# the command


def test_regressor_json_document(cli):
    out = cli("regressor", SPECS / "planar-2r.yaml", "--format", "json").stdout
    document = json.loads(out)
    assert set(document) >= {"parameters", "Y", "base_parameters", "Yb", "checks"}
    assert len(document["parameters"]) == 20 and len(document["Y"]) == 2 and len(document["Y"][0]) == 20
    assert [p["name"] for p in document["base_parameters"]] == ["ZZR1", "MXR1", "MY1", "ZZR2", "MXR2", "MY2"]
    assert document["Yb"][1][0] == 0 and document["Yb"][0][0] == "q1_ddot"
    assert document["checks"]["rank"]["ok"] and document["checks"]["equal"]["ok"]
    zz = document["base_parameters"][0]
    assert zz["definition"] == "M1*l1**2 + M2*l1**2 + 2*MX1*l1 + ZZ1" and zz["value"] is None


def test_regressor_numbers_at_a_configuration(cli):
    out = cli("regressor", SPECS / "puma560.yaml", "--at", "nominal", "--qd", "0.1,0.2,0.3,0.4,0.5,0.6",
               "--qdd", "1,0,0,0,0,0", "-f", "json").stdout
    document = json.loads(out)
    spec = load_spec(SPECS / "puma560.yaml")
    beta = [p["value"] for p in document["parameters"]]
    robot = ref.SerialRobot([ref.SerialLink("R", a=a, alpha=alpha, d=d, mass=m, com=c, inertia=np.diag(i))
                             for a, alpha, d, m, c, i in PUMA_TYPED])
    q = np.array([0, PI / 4, -PI, 0, PI / 4, 0])
    qd = np.array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    qdd = np.array([1.0, 0, 0, 0, 0, 0])
    expected = ref.rnea(robot, q, qd, qdd) + np.array([r * r * j for j, r in PUMA_MOTORS]) * qdd
    assert np.allclose(np.array(document["Y"]) @ np.array(beta), expected, atol=1e-8)
    assert spec.n == len(document["Yb"])


def test_regressor_views_and_errors(cli):
    for fmt in ("text", "latex", "markdown"):
        result = cli("regressor", SPECS / "planar-2r.yaml", "-f", fmt)
        assert result.status == 0 and "ZZR1" in result.stdout and "[ok]" in result.stdout
    bad = cli("regressor", SPECS / "planar-2r.yaml", "--qd", "1,2")
    assert bad.status == 2 and "need --at" in bad.stderr


def test_generated_regressors_against_the_reference(cli, tmp_path):
    """codegen --what Y,Yb: NumPy batch Y beta is the reference torque; Yb beta_b too; C compiles."""
    target = tmp_path / "puma_regressor.py"
    assert cli("codegen", SPECS / "puma560.yaml", "--what", "Y,Yb", "-o", target).status == 0
    namespace = {}
    exec(compile(target.read_text(), str(target), "exec"), namespace)  # generated code, read back
    result = _shipped("puma560.yaml")
    values = load_spec(SPECS / "puma560.yaml").parameter_values()
    beta = _spec_beta(result, values)
    beta_b = np.array([float(p.value.xreplace(values)) for p in result.base.parameters])
    robot = ref.SerialRobot([ref.SerialLink("R", a=a, alpha=alpha, d=d, mass=m, com=c, inertia=np.diag(i))
                             for a, alpha, d, m, c, i in PUMA_TYPED])
    rng = np.random.default_rng(4)
    q, qd, qdd = rng.uniform(-2, 2, (3, 5, 6))
    Y, Yb = namespace["Y"](q, qd, qdd), namespace["Yb"](q, qd, qdd)
    assert Y.shape == (5, 6, len(beta)) and Yb.shape == (5, 6, len(beta_b))
    for k in range(5):
        expected = ref.rnea(robot, q[k], qd[k], qdd[k]) + np.array([r * r * j for j, r in PUMA_MOTORS]) * qdd[k]
        assert np.allclose(Y[k] @ beta, expected, atol=1e-9)
        assert np.allclose(Yb[k] @ beta_b, expected, atol=1e-9)
    stats = json.loads(cli("codegen", SPECS / "puma560.yaml", "--what", "Y,Yb", "--stats", "-f", "json").stdout)
    assert set(stats) == {"Y", "Yb"} and stats["Yb"]["total"] < stats["Y"]["total"]


TREE = """
robotspec: 1
name: two-arms
convention: standard
links:
  - {name: torso, joint: R, d: 0.4, alpha: pi/2}
  - {name: left, joint: R, parent: torso, a: 0.3, d: 0.1}
  - {name: left2, joint: R, a: 0.25}
  - {name: right, joint: P, parent: torso, theta: pi/2, alpha: -pi/2}
  - {name: right2, joint: R, a: 0.2, alpha: pi/2}
"""


def test_tree_base_parameters_against_pinocchio():
    rows = [("R", 0, PI / 2, 0.4, 0), ("R", 0.3, 0, 0.1, 0, 1), ("R", 0.25, 0, 0, 0, 2),
            ("P", 0, -PI / 2, 0, PI / 2, 1), ("R", 0.2, PI / 2, 0, 0, 4)]
    result = _regression(loads_spec(TREE, "tree.yaml"), drives=False)
    assert len(result.base) == _pinocchio_rank("standard", rows)
    assert result.check.ok
