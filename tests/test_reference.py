"""Self-tests of tests/reference.py against facts that do not depend on its code.

Checks: closed-form DH matrices (Spong / Craig), the planar 2R closed-form
dynamics of Spong et al. (Ch. 7, "two-link planar elbow manipulator") in both
DH conventions, standard <-> modified DH equivalence for random 6-axis robots,
energy identities (K = qd'M qd/2, g = dP/dq, dE/dt = qd'tau, Christoffel
symbols from finite differences of M), Jacobians vs finite differences of
fkine, M symmetric positive definite, base-frame invariance, the Corke
PUMA 560 pose at q = 0, and Pinocchio on random chains and trees (the tree and
coordinate-map Robot included).
"""
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference as ref  # noqa: E402


# --------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------
def random_inertia(rng, scale=1.0):
    """Physically valid inertia tensor: that of a random cloud of point masses."""
    I = np.zeros((3, 3))
    for _ in range(5):
        m = rng.uniform(0.1, 1.0)
        r = rng.normal(size=3) * scale
        I += m * ((r @ r) * np.eye(3) - np.outer(r, r))
    return I


def random_robot(rng, convention, joints="RRPRPR", base=None):
    links = []
    for j in joints:
        links.append(ref.SerialLink(
            joint=j,
            a=rng.uniform(-0.5, 0.5),
            alpha=rng.uniform(-np.pi, np.pi),
            d=rng.uniform(-0.5, 0.5),
            theta=rng.uniform(-np.pi, np.pi),
            mass=rng.uniform(0.5, 3.0),
            com=rng.uniform(-0.3, 0.3, size=3),
            inertia=random_inertia(rng, 0.2),
        ))
    tool = ref.transl(*rng.uniform(-0.2, 0.2, 3)) @ ref.rotz(rng.uniform(-3, 3)) @ ref.rotx(rng.uniform(-3, 3))
    kw = {} if base is None else {"base": base}
    return ref.SerialRobot(links, convention=convention, gravity=rng.normal(size=3) * 5, tool=tool, **kw)


def standard_to_modified(rob):
    """Same physical robot in Craig's modified DH.

    A_std_1...A_std_n = Rz Tz [Tx(a1)Rx(al1) Rz Tz] ... Tx(an)Rx(aln), and
    Tx, Rx commute, so modified link i gets (a_{i-1}, alpha_{i-1}) of the
    standard description and the tool absorbs Tx(a_n)Rx(alpha_n).  Standard
    frame i = modified frame i * T_i with T_i = Tx(a_i)Rx(alpha_i), hence
    com_mod = T_i com_std and I_mod = Rx(alpha_i) I_std Rx(alpha_i)^T.
    """
    links = []
    prev_a, prev_alpha = 0.0, 0.0
    for L in rob.links:
        T = ref.transl(L.a, 0, 0) @ ref.rotx(L.alpha)
        R = T[:3, :3]
        links.append(ref.SerialLink(
            joint=L.joint, a=prev_a, alpha=prev_alpha, d=L.d, theta=L.theta, mass=L.mass,
            com=R @ L.com + T[:3, 3], inertia=R @ L.inertia @ R.T))
        prev_a, prev_alpha = L.a, L.alpha
    tool = ref.transl(prev_a, 0, 0) @ ref.rotx(prev_alpha) @ rob.tool
    return ref.SerialRobot(links, convention="modified", gravity=rob.gravity, base=rob.base, tool=tool)


def num_grad(f, x, h=1e-6):
    x = np.asarray(x, float)
    out = []
    for j in range(len(x)):
        e = np.zeros_like(x)
        e[j] = h
        out.append((np.asarray(f(x + e)) - np.asarray(f(x - e))) / (2 * h))
    return np.array(out)  # shape (n, ...) : derivative wrt x_j in row j


@pytest.fixture(params=[0, 1, 2])
def rng(request):
    return np.random.default_rng(1234 + request.param)


# --------------------------------------------------------------------------
# DH matrices
# --------------------------------------------------------------------------
def test_dh_standard_closed_form(rng):
    for _ in range(5):
        a, al, d, th = rng.uniform(-2, 2, 4)
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        # Spong et al., Ch. 3: the A_i matrix
        A = np.array([[ct, -st * ca, st * sa, a * ct],
                      [st, ct * ca, -ct * sa, a * st],
                      [0, sa, ca, d],
                      [0, 0, 0, 1]])
        np.testing.assert_allclose(ref.dh_standard(a, al, d, th), A, atol=1e-14)


def test_dh_modified_closed_form(rng):
    for _ in range(5):
        a, al, d, th = rng.uniform(-2, 2, 4)
        ct, st, ca, sa = np.cos(th), np.sin(th), np.cos(al), np.sin(al)
        # Craig eq. (3.6)
        A = np.array([[ct, -st, 0, a],
                      [st * ca, ct * ca, -sa, -sa * d],
                      [st * sa, ct * sa, ca, ca * d],
                      [0, 0, 0, 1]])
        np.testing.assert_allclose(ref.dh_modified(a, al, d, th), A, atol=1e-14)


# --------------------------------------------------------------------------
# Planar 2R elbow (Spong et al., Ch. 7) in both conventions
# --------------------------------------------------------------------------
def planar_2r(rng, convention):
    l1, l2 = rng.uniform(0.3, 1.5, 2)
    lc1, lc2 = l1 * rng.uniform(0.1, 0.9), l2 * rng.uniform(0.1, 0.9)
    m1, m2 = rng.uniform(0.5, 5.0, 2)
    In1, In2 = random_inertia(rng, 0.2), random_inertia(rng, 0.2)
    z1, z2 = rng.uniform(-0.2, 0.2, 2)  # out-of-plane COM offsets must not matter
    g0 = rng.uniform(5, 15)
    if convention == "standard":
        links = [ref.SerialLink("R", a=l1, mass=m1, com=(lc1 - l1, 0, z1), inertia=In1),
                 ref.SerialLink("R", a=l2, mass=m2, com=(lc2 - l2, 0, z2), inertia=In2)]
        tool = np.eye(4)
    else:
        links = [ref.SerialLink("R", a=0.0, mass=m1, com=(lc1, 0, z1), inertia=In1),
                 ref.SerialLink("R", a=l1, mass=m2, com=(lc2, 0, z2), inertia=In2)]
        tool = ref.transl(l2, 0, 0)
    rob = ref.SerialRobot(links, convention=convention, gravity=(0, -g0, 0), tool=tool)
    par = dict(l1=l1, l2=l2, lc1=lc1, lc2=lc2, m1=m1, m2=m2, I1=In1[2, 2], I2=In2[2, 2], g=g0)
    return rob, par


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_planar_2r_closed_form(rng, convention):
    rob, p = planar_2r(rng, convention)
    l1, l2, lc1, lc2, m1, m2, I1, I2, g = (p[k] for k in "l1 l2 lc1 lc2 m1 m2 I1 I2 g".split())
    for _ in range(5):
        q = rng.uniform(-np.pi, np.pi, 2)
        qd = rng.normal(size=2) * 2
        qdd = rng.normal(size=2) * 2
        c1, s2, c2, c12, s12 = np.cos(q[0]), np.sin(q[1]), np.cos(q[1]), np.cos(q.sum()), np.sin(q.sum())
        s1 = np.sin(q[0])

        np.testing.assert_allclose(ref.fkine(rob, q)[:3, 3], [l1 * c1 + l2 * c12, l1 * s1 + l2 * s12, 0], atol=1e-12)

        d11 = m1 * lc1 ** 2 + m2 * (l1 ** 2 + lc2 ** 2 + 2 * l1 * lc2 * c2) + I1 + I2
        d12 = m2 * (lc2 ** 2 + l1 * lc2 * c2) + I2
        d22 = m2 * lc2 ** 2 + I2
        D = np.array([[d11, d12], [d12, d22]])
        h = -m2 * l1 * lc2 * s2  # c121 = c211 = c221 = h, c112 = -h
        Cqd = np.array([2 * h * qd[0] * qd[1] + h * qd[1] ** 2, -h * qd[0] ** 2])
        gv = np.array([(m1 * lc1 + m2 * l1) * g * c1 + m2 * lc2 * g * c12, m2 * lc2 * g * c12])

        np.testing.assert_allclose(ref.mass_matrix(rob, q), D, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(ref.coriolis_vector(rob, q, qd), Cqd, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(ref.gravity_vector(rob, q), gv, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(ref.rnea(rob, q, qd, qdd), D @ qdd + Cqd + gv, rtol=1e-10, atol=1e-12)
        assert np.isclose(ref.kinetic_energy(rob, q, qd), 0.5 * qd @ D @ qd, rtol=1e-12)
        P = g * (m1 * lc1 * s1 + m2 * (l1 * s1 + lc2 * s12))
        assert np.isclose(ref.potential_energy(rob, q), P, rtol=1e-12, atol=1e-12)


def test_single_prismatic_and_rp_cart():
    m = 2.5
    rob = ref.SerialRobot([ref.SerialLink("P", mass=m, com=(0.1, 0.2, 0.3), inertia=np.diag([1, 2, 3.0]))])
    assert np.isclose(ref.rnea(rob, [0.7], [1.3], [-0.4])[0], m * (-0.4 + 9.81))
    assert np.isclose(ref.potential_energy(rob, [0.7]), m * 9.81 * (0.7 + 0.3))
    # 1 revolute about z (vertical) carrying a point mass at radius r: tau = m r^2 qdd, no gravity torque
    r = 0.8
    rob = ref.SerialRobot([ref.SerialLink("R", a=r, mass=m)])
    assert np.isclose(ref.rnea(rob, [0.3], [2.0], [1.5])[0], m * r ** 2 * 1.5)


# --------------------------------------------------------------------------
# Random 6-axis robots
# --------------------------------------------------------------------------
@pytest.fixture(params=["standard", "modified"])
def robot6(request, rng):
    base = ref.transl(*rng.uniform(-1, 1, 3)) @ ref.rotz(rng.uniform(-3, 3)) @ ref.rotx(rng.uniform(-3, 3))
    return random_robot(rng, request.param, base=base), rng


def test_standard_equals_modified(rng):
    std = random_robot(rng, "standard")
    mod = standard_to_modified(std)
    for _ in range(3):
        q, qd, qdd = rng.normal(size=(3, 6))
        Hs, Hm = ref.fkine_all(std, q), ref.fkine_all(mod, q)
        for i, L in enumerate(std.links):
            np.testing.assert_allclose(Hm[i] @ ref.transl(L.a, 0, 0) @ ref.rotx(L.alpha), Hs[i], atol=1e-12)
        np.testing.assert_allclose(ref.fkine(mod, q), ref.fkine(std, q), atol=1e-12)
        np.testing.assert_allclose(ref.jacobian_geometric(mod, q), ref.jacobian_geometric(std, q), atol=1e-12)
        for a, b in zip(ref.com_positions(mod, q), ref.com_positions(std, q)):
            np.testing.assert_allclose(a, b, atol=1e-12)
        np.testing.assert_allclose(ref.rnea(mod, q, qd, qdd), ref.rnea(std, q, qd, qdd), rtol=1e-10, atol=1e-10)
        assert np.isclose(ref.kinetic_energy(mod, q, qd), ref.kinetic_energy(std, q, qd), rtol=1e-12)
        assert np.isclose(ref.potential_energy(mod, q), ref.potential_energy(std, q), rtol=1e-12, atol=1e-12)


def test_mass_matrix_spd_and_kinetic_energy(robot6):
    rob, rng = robot6
    for _ in range(3):
        q, qd = rng.normal(size=(2, 6))
        M = ref.mass_matrix(rob, q)
        np.testing.assert_allclose(M, M.T, atol=1e-10)
        assert np.linalg.eigvalsh(M).min() > 1e-8
        assert np.isclose(0.5 * qd @ M @ qd, ref.kinetic_energy(rob, q, qd), rtol=1e-10)


def test_mass_matrix_jacobian_formula(robot6):
    """D(q) = sum_i m_i Jv_i^T Jv_i + Jw_i^T R_i I_i R_i^T Jw_i (Spong Ch. 7)."""
    rob, rng = robot6
    q = rng.normal(size=6)
    D = np.zeros((6, 6))
    for i, (H, L) in enumerate(zip(ref.fkine_all(rob, q), rob.links)):
        R = H[:3, :3]
        J = ref.jacobian_geometric(rob, q, point=H[:3, 3] + R @ L.com, link=i + 1)
        D += L.mass * J[:3].T @ J[:3] + J[3:].T @ R @ L.inertia @ R.T @ J[3:]
    np.testing.assert_allclose(ref.mass_matrix(rob, q), D, rtol=1e-10, atol=1e-10)


def test_gravity_is_gradient_of_potential(robot6):
    rob, rng = robot6
    q = rng.normal(size=6)
    gnum = num_grad(lambda x: ref.potential_energy(rob, x), q)
    np.testing.assert_allclose(ref.gravity_vector(rob, q), gnum, rtol=1e-6, atol=1e-7)


def test_rnea_decomposition(robot6):
    rob, rng = robot6
    q, qd, qdd = rng.normal(size=(3, 6))
    tau = ref.rnea(rob, q, qd, qdd)
    np.testing.assert_allclose(
        tau, ref.mass_matrix(rob, q) @ qdd + ref.coriolis_vector(rob, q, qd) + ref.gravity_vector(rob, q),
        rtol=1e-10, atol=1e-10)


def test_power_balance(robot6):
    """dE/dt = qd . tau along q(t) = q0 + qd0 t + qdd0 t^2/2, E = K + P."""
    rob, rng = robot6
    for _ in range(3):
        q0, qd0, qdd0 = rng.normal(size=(3, 6))

        def E(t):
            return (ref.kinetic_energy(rob, q0 + qd0 * t + 0.5 * qdd0 * t ** 2, qd0 + qdd0 * t)
                    + ref.potential_energy(rob, q0 + qd0 * t + 0.5 * qdd0 * t ** 2))

        h = 1e-5
        dE = (E(h) - E(-h)) / (2 * h)
        power = qd0 @ ref.rnea(rob, q0, qd0, qdd0)
        assert np.isclose(dE, power, rtol=1e-6, atol=1e-6), (dE, power)


def test_coriolis_from_christoffel(robot6):
    """C(q,qd)qd_k = sum_ij (dM_kj/dq_i - 1/2 dM_ij/dq_k) qd_i qd_j (Spong Ch. 7)."""
    rob, rng = robot6
    q, qd = rng.normal(size=(2, 6))
    dM = num_grad(lambda x: ref.mass_matrix(rob, x), q)  # dM[i] = dM/dq_i
    c = np.einsum("ikj,i,j->k", dM, qd, qd) - 0.5 * np.einsum("kij,i,j->k", dM, qd, qd)
    np.testing.assert_allclose(ref.coriolis_vector(rob, q, qd), c, rtol=1e-6, atol=1e-7)


def test_jacobian_vs_finite_differences(robot6):
    rob, rng = robot6
    q = rng.normal(size=6)
    J = ref.jacobian_geometric(rob, q)
    Jv = num_grad(lambda x: ref.fkine(rob, x)[:3, 3], q).T
    R0 = ref.fkine(rob, q)[:3, :3]
    h = 1e-6
    Jw = np.zeros((3, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        dR = (ref.fkine(rob, q + e)[:3, :3] - ref.fkine(rob, q - e)[:3, :3]) / (2 * h)
        S = dR @ R0.T
        np.testing.assert_allclose(S, -S.T, atol=1e-7)
        Jw[:, j] = ref.vex(S)
    np.testing.assert_allclose(J[:3], Jv, atol=1e-7)
    np.testing.assert_allclose(J[3:], Jw, atol=1e-7)


def test_link_jacobian_at_com(robot6):
    rob, rng = robot6
    q = rng.normal(size=6)
    cs = ref.com_positions(rob, q)
    dc = num_grad(lambda x: np.array(ref.com_positions(rob, x)), q)  # (j, link, 3)
    for i in range(6):
        J = ref.jacobian_geometric(rob, q, point=cs[i], link=i + 1)
        np.testing.assert_allclose(J[:3], dc[:, i, :].T, atol=1e-7)
        assert np.all(J[:, i + 1:] == 0)


def test_base_frame_invariance(rng):
    """Rotating/translating the base by T while rotating gravity with it leaves tau unchanged."""
    rob = random_robot(rng, "standard")
    T = ref.transl(*rng.uniform(-1, 1, 3)) @ ref.rotz(rng.uniform(-3, 3)) @ ref.rotx(rng.uniform(-3, 3))
    moved = ref.SerialRobot(rob.links, "standard", gravity=T[:3, :3] @ rob.gravity, base=T, tool=rob.tool)
    q, qd, qdd = rng.normal(size=(3, 6))
    np.testing.assert_allclose(ref.rnea(moved, q, qd, qdd), ref.rnea(rob, q, qd, qdd), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(ref.fkine(moved, q), T @ ref.fkine(rob, q), atol=1e-12)
    assert np.isclose(ref.kinetic_energy(moved, q, qd), ref.kinetic_energy(rob, q, qd))


# --------------------------------------------------------------------------
# PUMA 560 (Corke's standard-DH model)
# --------------------------------------------------------------------------
def puma560():
    a = [0, 0.4318, 0.0203, 0, 0, 0]
    d = [0, 0, 0.15005, 0.4318, 0, 0]
    alpha = [np.pi / 2, 0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0]
    return ref.SerialRobot([ref.SerialLink("R", a=a[i], alpha=alpha[i], d=d[i]) for i in range(6)])


def test_puma560_fkine_zero():
    T = ref.fkine(puma560(), np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [0.4521, -0.15005, 0.4318], atol=1e-9)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-12)


# --------------------------------------------------------------------------
# Cross-check with Pinocchio (the test extra installs it: nothing is skipped)
# --------------------------------------------------------------------------
def as_tree(rob, parents=None, B=None):
    """A reference.Robot of a SerialRobot's links, with other ``parents`` (1-based) and coordinate map B."""
    n = rob.n
    parents = list(range(n)) if parents is None else parents
    B = np.eye(n) if B is None else B
    links = [ref.TreeLink(L, parent, B[i]) for i, (L, parent) in enumerate(zip(rob.links, parents))]
    return ref.Robot("random", [f"q{i}" for i in range(1, n + 1)], links, convention=rob.convention,
                     gravity=rob.gravity, base=rob.base, tool=rob.tool)


@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_reference_equals_pinocchio_on_random_robots(rng, convention):
    """Random RRPRPR chains with base and tool, and random trees with a coupled coordinate map:
    frames, J, M, C qd, g and rnea of the reference against Pinocchio (tests/pin_model.py)."""
    import pin_model

    base = ref.transl(*rng.uniform(-1, 1, 3)) @ ref.rotz(rng.uniform(-3, 3)) @ ref.rotx(rng.uniform(-3, 3))
    serial = random_robot(rng, convention, base=base)
    chain = as_tree(serial)
    tree = as_tree(serial, parents=[0, 1, 1, 0, 4, 3], B=np.eye(6) + np.triu(rng.normal(size=(6, 6)), 1))
    for robot in (chain, tree):
        pinocchio = pin_model.PinRobot(robot)
        for _ in range(2):
            q, qd, qdd = rng.normal(size=(3, 6))
            for mine, theirs in zip(robot.frames(q), pinocchio.frames(q)):
                np.testing.assert_allclose(mine, theirs, atol=1e-12)
            np.testing.assert_allclose(robot.fk(q), pinocchio.fk(q), atol=1e-12)
            np.testing.assert_allclose(robot.jacobian(q), pinocchio.jacobian(q), atol=1e-10)
            np.testing.assert_allclose(robot.M(q), pinocchio.M(q), rtol=1e-10, atol=1e-10)
            np.testing.assert_allclose(robot.cqd(q, qd), pinocchio.cqd(q, qd), rtol=1e-10, atol=1e-10)
            np.testing.assert_allclose(robot.g(q), pinocchio.g(q), rtol=1e-10, atol=1e-10)
            np.testing.assert_allclose(robot.tau(q, qd, qdd), pinocchio.rnea(q, qd, qdd), rtol=1e-10, atol=1e-10)
    # the chain as a Robot is the SerialRobot
    q = rng.normal(size=6)
    np.testing.assert_allclose(chain.fk(q), ref.fkine(serial, q), atol=1e-12)
    np.testing.assert_allclose(chain.tau(q, q, q), ref.rnea(serial, q, q, q), rtol=1e-12, atol=1e-12)
