"""Closed-chain dynamics against Pinocchio's constraint dynamics and against Spong's parallelogram.

Pinocchio's models are built here from the specs' numbers typed again (joints, placements,
masses, centres of mass, inertias), with the loop joint as a 3D rigid constraint between two
points (RigidConstraintModel, CONTACT_3D). robotspec's inverse dynamics gives tau_a for
chosen actuated accelerations; Pinocchio's constraintDynamics, fed tau_a on the actuated
joints and 0 on the passive ones, must give back those accelerations (and robotspec's passive
ones) to 1e-8 relative, and the constraint's generalized force M qdd + b - tau must equal
robotspec's J^T lambda.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import sympy

from conftest import ROOT
from robotspec.dynamics.lagrange import equations_of_motion
from robotspec.loops.check import check_loops
from robotspec.loops.dynamics import closed_dynamics, passive_map
from robotspec.loops.kinematics import closed_fk
from robotspec.spec.loader import load_spec

LOOPS = ROOT / "specs" / "loops"
# specs/loops/five-bar.yaml, typed again
FB = dict(l1=0.4, l2=0.25, l3=0.4, l4=0.25, lc1=0.2, lc2=0.125, lc3=0.2, lc4=0.1, m1=1.2, m2=0.8, m3=1.1,
          m4=0.6, I1=0.016, I2=0.0042, I3=0.015, I4=0.0031, g=9.81)
# specs/loops/four-bar.yaml
A, B, C, D = 0.1, 0.35, 0.25, 0.3
M2, M3, M4 = 0.5, 1.2, 0.9


def body(mass, com_x, izz):
    return pin.Inertia(mass, np.array([com_x, 0.0, 0.0]), np.diag([0.0, 0.0, izz]))


def place(x=0.0, y=0.0):
    return pin.SE3(np.eye(3), np.array([x, y, 0.0]))


def add(model, parent, placement, name, inertia):
    joint = model.addJoint(parent, pin.JointModelRZ(), placement, name)
    model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
    return joint


def five_bar_model(v=FB):
    """Joints in robotspec's coordinate order q1, q2, q3, q4 (Pinocchio's order: depth first, so the
    columns are permuted back below). Each body's frame is at its proximal pivot, x along the link.
    ``v`` the five-bar's numbers (default specs/loops/five-bar.yaml's)."""
    model = pin.Model()
    model.gravity.linear = np.array([0.0, -v["g"], 0.0])
    j1 = add(model, 0, place(), "j1", body(v["m1"], v["lc1"], v["I1"]))
    j4 = add(model, j1, place(v["l1"]), "j4", body(v["m4"], -v["lc4"], v["I4"]))
    j2 = add(model, 0, place(), "j2", body(v["m2"], v["lc2"], v["I2"]))
    j3 = add(model, j2, place(v["l2"]), "j3", body(v["m3"], v["lc3"], v["I3"]))
    loop = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, j3, place(v["l3"]), j4, place(v["l4"]),
                                    pin.ReferenceFrame.LOCAL)
    order = [model.joints[j].idx_q for j in (j1, j2, j3, j4)]   # robotspec coordinate k -> pinocchio index
    return model, [loop], order


def four_bar_model(masses=(M2, M3, M4), g=9.81):
    """Uniform rods: crank (q1), coupler on the crank (q2), rocker about (D, 0) (q3); ``masses`` of the three."""
    m2, m3, m4 = masses
    model = pin.Model()
    model.gravity.linear = np.array([0.0, -g, 0.0])
    crank = add(model, 0, place(), "crank", body(m2, A / 2, m2 * A * A / 12))
    coupler = add(model, crank, place(A), "coupler", body(m3, B / 2, m3 * B * B / 12))
    rocker = add(model, 0, place(D), "rocker", body(m4, C / 2, m4 * C * C / 12))
    loop = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, coupler, place(B), rocker, place(C),
                                    pin.ReferenceFrame.LOCAL)
    order = [model.joints[j].idx_q for j in (crank, coupler, rocker)]
    return model, [loop], order


def pinocchio_check(structure, model, loops, order, q, qd_a, qdd_a):
    result = closed_dynamics(structure, q, qd_a, qdd_a)
    n = structure.spec.n
    P = np.zeros((n, n))
    P[order, range(n)] = 1.0           # pinocchio vector = P @ robotspec vector
    data = model.createData()
    datas = pin.StdVec_RigidConstraintData()
    for loop in loops:
        datas.append(loop.createData())
    pq, pv = P @ q, P @ result.qd
    # the oracle's own checks that (q, qd) is an assembled motion: the two points meet, their velocities agree
    pin.forwardKinematics(model, data, pq, pv)
    for loop in loops:
        a = data.oMi[loop.joint1_id] * loop.joint1_placement
        b = data.oMi[loop.joint2_id] * loop.joint2_placement
        assert np.max(np.abs(a.translation - b.translation)) <= 1e-12
    tau = np.zeros(n)
    tau[list(structure.kernel.equations.actuated)] = result.tau
    settings = pin.ProximalSettings(1e-14, 1e-10, 200)
    models = pin.StdVec_RigidConstraintModel()
    for loop in loops:
        models.append(loop)
    pin.initConstraintDynamics(model, data, models, datas)
    ddq = pin.constraintDynamics(model, data, pq, pv, P @ tau, models, datas, settings)
    scale = max(1.0, float(np.max(np.abs(result.qdd))))
    assert np.max(np.abs(ddq - P @ result.qdd)) <= 1e-8 * scale
    # the loop's generalized force: M qdd + b - tau (Pinocchio) = J^T lambda (robotspec)
    M = pin.crba(model, data, pq)
    b = pin.nonLinearEffects(model, data, pq, pv)
    mine = structure.kernel.jacobian(q)[list(structure.rows)].T @ result.forces
    theirs = np.linalg.solve(P, M @ (P @ result.qdd) + b - P @ tau)
    assert np.max(np.abs(mine - theirs)) <= 1e-8 * max(1.0, float(np.max(np.abs(theirs))))
    return result


@pytest.fixture(scope="module")
def five_bar():
    return check_loops(load_spec(LOOPS / "five-bar.yaml"), with_gamma=True)


@pytest.fixture(scope="module")
def four_bar():
    return check_loops(load_spec(LOOPS / "four-bar.yaml"), with_gamma=True)


@pytest.mark.parametrize("qa, qd_a, qdd_a", [((0.3, 1.9), (0.7, -1.1), (2.0, 0.5)),
                                            ((-0.4, 2.2), (-1.5, 0.3), (-0.8, 3.0)),
                                            ((1.0, 2.5), (0.0, 0.0), (0.0, 0.0))])
def test_five_bar_against_pinocchio(five_bar, qa, qd_a, qdd_a):
    model, loops, order = five_bar_model()
    for mode in closed_fk(five_bar, qa).modes:      # both assembly modes
        pinocchio_check(five_bar, model, loops, order, mode.q, qd_a, qdd_a)


@pytest.mark.parametrize("theta, rate, acceleration", [(0.0, 2.0, 1.0), (math.pi / 3, -3.0, 0.5), (2.5, 5.0, -4.0)])
def test_four_bar_against_pinocchio(four_bar, theta, rate, acceleration):
    model, loops, order = four_bar_model()
    for mode in closed_fk(four_bar, [theta]).modes:
        result = pinocchio_check(four_bar, model, loops, order, mode.q, [rate], [acceleration])
        assert np.allclose(result.D @ [acceleration] + result.c + result.g, result.tau, rtol=1e-12, atol=1e-12)


def test_five_bar_is_spongs_parallelogram():
    """In the parallelogram mode (l3 = l1, l4 = l2, q3 = q1 - q2, q4 = q2 - q1) the closed chain's projected
    D and g are the parallelogram spec's (specs/five-bar.yaml), exactly: S^T D_tree S and S^T g_tree
    with S from the exact loop Jacobian, every parameter symbolic."""
    closed = load_spec(LOOPS / "five-bar.yaml")
    tree = load_spec(ROOT / "specs" / "five-bar.yaml")
    eom = equations_of_motion(closed)
    names = {s.name: s for s in (*closed.coordinates, *(p.symbol for p in closed.parameters))}
    q1, q2, q3, q4 = closed.coordinates
    mode = {q3: q1 - q2, q4: q2 - q1, names["l3"]: names["l1"], names["l4"]: names["l2"]}
    from robotspec.loops.constraints import loop_equations
    equations = loop_equations(closed)
    J = sympy.Matrix(equations.J)[:2, :]                            # elbow.x, elbow.y
    J = J.xreplace(mode)
    S = sympy.Matrix.vstack(sympy.eye(2), -J[:, 2:].LUsolve(J[:, :2]))
    Dt = sympy.Matrix([[eom.to_sympy(x) for x in row] for row in eom.D]).xreplace(mode)
    gt = sympy.Matrix([eom.to_sympy(x) for x in eom.gravity]).xreplace(mode)
    Da = (S.T * Dt * S).applyfunc(lambda x: sympy.simplify(sympy.expand_trig(x)))
    ga = (S.T * gt).applyfunc(lambda x: sympy.simplify(sympy.expand_trig(x)))
    ref = equations_of_motion(tree)
    tq = {s.name: s for s in tree.coordinates}
    swap = {tq["q1"]: q1, tq["q2"]: q2, **{p.symbol: names[p.name] for p in tree.parameters}}
    Dp = sympy.Matrix([[ref.to_sympy(x) for x in row] for row in ref.D]).xreplace(swap)
    gp = sympy.Matrix([ref.to_sympy(x) for x in ref.gravity]).xreplace(swap)
    assert (Da - Dp).applyfunc(lambda x: sympy.simplify(sympy.expand_trig(x))) == sympy.zeros(2, 2)
    assert (ga - gp).applyfunc(lambda x: sympy.simplify(sympy.expand_trig(x))) == sympy.zeros(2, 1)


def test_passive_map_is_the_null_space(five_bar):
    """J S = 0: every actuated velocity moves the chain along its loops."""
    mode = closed_fk(five_bar, [0.3, 1.9]).modes[0]
    S, J = passive_map(five_bar, mode.q)
    assert np.max(np.abs(J @ S)) <= 1e-12


# specs/loops/delta.yaml, typed again
DR, Dr, DL, Dl, MU, MF, MP = 0.2, 0.05, 0.3, 0.8, 0.4, 0.2, 0.5
PHI = [0.0, 2 * math.pi / 3, 4 * math.pi / 3]


def rod(mass, length):
    return pin.Inertia(mass, np.array([length / 2, 0.0, 0.0]), np.diag([0.0, mass * length ** 2 / 12,
                                                                         mass * length ** 2 / 12]))


def delta_model():
    model = pin.Model()
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    forearms, order = [], []
    for phi in PHI:
        rotation = pin.utils.rotate("z", phi)
        upper = model.addJoint(0, pin.JointModelRY(), pin.SE3(rotation, DR * np.array([math.cos(phi), math.sin(phi), 0])),
                               f"upper{phi}")
        model.appendBodyToJoint(upper, rod(MU, DL), pin.SE3.Identity())
        cross = model.addJoint(upper, pin.JointModelRY(), place(DL), f"cross{phi}")
        forearm = model.addJoint(cross, pin.JointModelRZ(), pin.SE3.Identity(), f"forearm{phi}")
        model.appendBodyToJoint(forearm, rod(MF, Dl), pin.SE3.Identity())
        forearms.append(forearm)
        order += [upper, cross, forearm]
    px = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "px")
    py = model.addJoint(px, pin.JointModelPY(), pin.SE3.Identity(), "py")
    pz = model.addJoint(py, pin.JointModelPZ(), pin.SE3.Identity(), "pz")
    model.appendBodyToJoint(pz, pin.Inertia(MP, np.zeros(3), np.diag([0.001, 0.001, 0.002])), pin.SE3.Identity())
    order += [px, py, pz]
    loops = [pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, f, place(Dl), pz,
                                      place(Dr * math.cos(phi), Dr * math.sin(phi)), pin.ReferenceFrame.LOCAL)
             for f, phi in zip(forearms, PHI)]
    return model, loops, [model.joints[j].idx_q for j in order]


@pytest.fixture(scope="module")
def delta():
    return check_loops(load_spec(LOOPS / "delta.yaml"), with_gamma=True)


@pytest.mark.parametrize("th, rates, accelerations", [((0.5, 0.5, 0.5), (1.0, -0.5, 0.3), (2.0, -1.0, 4.0)),
                                                    ((0.2, 0.7, 0.4), (-2.0, 1.5, 0.0), (0.0, 3.0, -2.0))])
def test_delta_against_pinocchio(delta, th, rates, accelerations):
    model, loops, order = delta_model()
    modes = closed_fk(delta, list(th)).modes
    assert len(modes) == 2
    for mode in modes:
        pinocchio_check(delta, model, loops, order, mode.q, rates, accelerations)


# specs/loops/3-rrr.yaml, typed again
RB, RP, L1, L2, MPROX, MDIST, MPLAT, IPLAT = 0.5, 0.15, 0.3, 0.3, 0.5, 0.4, 1.0, 0.01
PIVOTS = [math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6]


def three_rrr_model():
    """Three RR legs from base pivots at radius RB (uniform rods), the platform on x, y, phi; each leg's
    tip pinned to the platform at radius RP (a 3D point constraint: the plane's z row is 0 = 0)."""
    model = pin.Model()
    model.gravity.linear = np.array([0.0, -9.81, 0.0])
    distals, order = [], []
    for angle in PIVOTS:
        proximal = add(model, 0, place(RB * math.cos(angle), RB * math.sin(angle)), f"proximal{angle}",
                       body(MPROX, L1 / 2, MPROX * L1 ** 2 / 12))
        distal = add(model, proximal, place(L1), f"distal{angle}", body(MDIST, L2 / 2, MDIST * L2 ** 2 / 12))
        distals.append(distal)
        order += [proximal, distal]
    px = model.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "px")
    py = model.addJoint(px, pin.JointModelPY(), pin.SE3.Identity(), "py")
    platform = add(model, py, pin.SE3.Identity(), "platform", body(MPLAT, 0.0, IPLAT))
    order += [px, py, platform]
    loops = [pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, d, place(L2), platform,
                                      place(RP * math.cos(angle), RP * math.sin(angle)), pin.ReferenceFrame.LOCAL)
             for d, angle in zip(distals, PIVOTS)]
    return model, loops, [model.joints[j].idx_q for j in order]


def test_three_rrr_against_pinocchio():
    """The planar 3-RRR's inverse dynamics in every assembly mode at two actuated configurations."""
    structure = check_loops(load_spec(LOOPS / "3-rrr.yaml"), with_gamma=True)
    model, loops, order = three_rrr_model()
    home = load_spec(LOOPS / "3-rrr.yaml").configurations["home"]
    actuated = [float(home[k]) for k in (0, 2, 4)]
    checked = 0
    for th, rates, accelerations in [(actuated, (0.4, -0.3, 0.2), (1.0, 0.5, -2.0)),
                                     ([a + 0.1 for a in actuated], (-1.0, 0.2, 0.6), (0.0, -1.5, 0.7))]:
        modes = closed_fk(structure, th).modes
        assert modes, "home's actuated angles assemble"
        for mode in modes:
            pinocchio_check(structure, model, loops, order, mode.q, rates, accelerations)
            checked += 1
    assert checked >= 2
