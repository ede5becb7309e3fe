"""Forward dynamics qdd = D(q)^-1 (tau - bias(q, qd)), two ways, as straight-line programs.

The equations are robotspec.dynamics.newton_euler's: D qdd + C qd + g + damping +
friction + springs = tau, with ``bias`` = everything but D qdd (its ``"bias"`` output). D^-1 is
never formed:

- **LTDL** (Featherstone, "Rigid Body Dynamics Algorithms", sec. 6.5, tables 6.3 and 6.4):
  the generated D (composite rigid bodies) is factored as D = L^T diag(d) L, L unit lower
  triangular, eliminating from the last coordinate to the first along a parent array
  lambda; D_ij != 0 (i > j) only for j an ancestor of i, so a tree's branches cost nothing
  (:func:`elimination_parents` derives lambda from D's structural zeros, fill included);
  then L^T y = tau - bias, y /= d, L qdd = y.
- **ABA**, the articulated-body algorithm (Featherstone sec. 7.3, table 7.1), O(n), on the
  same joint frames and customized arithmetic as the rnea route, in spatial vectors
  [angular; linear] at each joint frame's origin, joint axis z: velocities and bias
  accelerations outward (v_j = X_j v_p + S qd_j, c_j = v_j x S qd_j), articulated
  inertias inward (U = I^A S, d_j = S^T U + r^2 Jm, u_j = tau_j - S^T p^A - damping -
  friction, I^a = I^A - U U^T / d_j, p^a = p^A + I^a c_j + U u_j / d_j carried to the
  parent as X^T I^a X and X^T p^a), accelerations outward (a_j = X_j a_p + c_j,
  qdd_j = (u_j - U^T a_j) / d_j, a_j += S qdd_j), gravity as the base's acceleration.
  The joints are the coordinates' images theta = B q (B constant); ABA needs B square and
  invertible: joint torques B^-T (tau - springs), qdd = B^-1 theta_dd.

Both give the pivots d_k: D is positive definite exactly when every pivot is positive, so a
pivot <= 0 names the link whose inertia makes D singular (:func:`check_pivots`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import sympy

from robotspec.compile.straightline import Program
from robotspec.dynamics.joint_frames import JointFrame, base_gravity, joint_frames, parents_first, velocity_symbols
from robotspec.dynamics.newton_euler import (JointRotation, Symbolic, add, cross, friction_force, gravity_potential,
                                             group_base_parameters, spring_forces, spring_potential)
from robotspec.dynamics.programs import dynamics_program
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec

PIVOT_TOLERANCE = 1e-12
"""A pivot d_k at or below this times the largest |D_ii| (or 1) is taken as D singular."""


def torque_symbols(spec: RobotSpec) -> tuple[sympy.Symbol, ...]:
    """The symbols of tau in coordinate order: tau[q1] (brackets keep them apart from spec names)."""
    return tuple(sympy.Symbol(f"tau[{c.name}]") for c in spec.coordinates)


# ----------------------------------------------------------------------------
# LTDL


def elimination_parents(pattern: Sequence[Sequence[bool]]) -> tuple[int, ...]:
    """lambda(k) (-1 for none) with every structural nonzero D_kj, j < k, on k's ancestor chain.

    Eliminating k (from the last) couples all its lower neighbours (fill); lambda(k) is the
    largest of them. For a tree whose coordinates follow the links (parents first) this is
    the tree itself; a coupled coordinate's fill makes the chain longer, never wrong.
    """
    n = len(pattern)
    lower = [{j for j in range(k) if pattern[k][j] or pattern[j][k]} for k in range(n)]
    parents = [-1] * n
    for k in reversed(range(n)):
        if lower[k]:
            parent = max(lower[k])
            parents[k] = parent
            lower[parent] |= lower[k] - {parent}
    return tuple(parents)


class ZeroPivot(Exception):
    """A pivot that is identically zero (``position``: the coordinate's or the frame's place)."""

    def __init__(self, position: int):
        super().__init__(position)
        self.position = position


def _inverse(b, pivot, position: int):
    if pivot == 0:
        raise ZeroPivot(position)
    return b.let(1 / pivot)


def ltdl(b, H: Sequence[Sequence], parents: Sequence[int]) -> list[list]:
    """Featherstone's LTDL (table 6.3): H = L^T diag(d) L in place, through builder ``b``.

    Returns a matrix whose strictly lower entries on each ancestor chain are L's and whose
    diagonal is d (the pivots). Raises ZeroPivot for a pivot that is identically 0.
    """
    n = len(H)
    F = [[H[i][j] for j in range(n)] for i in range(n)]
    for k in reversed(range(n)):
        inverse = _inverse(b, F[k][k], k) if parents[k] >= 0 else None
        i = parents[k]
        while i >= 0:
            a = b.let(F[k][i] * inverse)
            j = i
            while j >= 0:
                F[i][j] = b.let(F[i][j] - a * F[k][j])
                j = parents[j]
            F[k][i] = a
            i = parents[i]
    return F


def ltdl_solve(b, F: Sequence[Sequence], parents: Sequence[int], rhs: Sequence) -> list:
    """x = H^-1 rhs from :func:`ltdl`'s factors (Featherstone table 6.4: L^T, then d, then L)."""
    n = len(F)
    x = list(rhs)
    for i in reversed(range(n)):
        j = parents[i]
        while j >= 0:
            x[j] = b.let(x[j] - F[i][j] * x[i])
            j = parents[j]
    x = [b.let(x[i] * _inverse(b, F[i][i], i)) for i in range(n)]
    for i in range(n):
        j = parents[i]
        while j >= 0:
            x[i] = b.let(x[i] - F[i][j] * x[j])
            j = parents[j]
    return x


def ltdl_program(spec: RobotSpec, values: Mapping | None = None, also: Sequence[str] = ()) -> Program:
    """Outputs ``fd`` (qdd), ``pivots`` (d), ``M`` (D) and ``bias`` of q, velocity_symbols,
    torque_symbols: D and the bias from the customized recursions, then LTDL. ``also`` names
    further outputs of the same recursions (``"g"``), derived in the same pass. Intermediates are
    named fdr<k> and fdl<k> (fda<k> in :func:`aba_program`, pv<k> in :func:`potential_program`), apart
    from every other program's, so that programs can be merged."""
    program = dynamics_program(spec, values, ("M", "bias", *also), prefix="fdr")
    D, bias = program.outputs["M"], program.outputs["bias"]
    n = spec.n
    parents = elimination_parents([[D[i, j] != 0 for j in range(n)] for i in range(n)])
    b = Symbolic("fdl")
    tau = torque_symbols(spec)
    try:
        factors = ltdl(b, [[D[i, j] for j in range(n)] for i in range(n)], parents)
        qdd = ltdl_solve(b, factors, parents, [b.let(t - h) for t, h in zip(tau, bias)])
    except ZeroPivot as zero:
        raise RobotspecError(_zero_pivot_text(spec, pivot_link(spec, zero.position))) from None
    return Program(program.assignments + tuple(b.assignments),
                   {**program.outputs, "fd": sympy.ImmutableMatrix(qdd),
                    "pivots": sympy.ImmutableMatrix([factors[k][k] for k in range(n)])})


# ----------------------------------------------------------------------------
# ABA


class _Spatial:
    """One joint frame's spatial transform X from its parent, through builder ``b``."""

    def __init__(self, b, frame: JointFrame):
        self.b = b
        self.joint = JointRotation(b, frame)
        self.P = self.joint.origin()

    def motion_to_child(self, m) -> list:
        """X m: w' = R^T w, v' = R^T (v - P x w) (the velocity at the child's origin)."""
        b = self.b
        w, v = m[:3], m[3:]
        return self.joint.to_child(w) + self.joint.to_child(add(b, v, cross(b, w, self.P)))

    def force_to_parent(self, f) -> list:
        """X^T f: f_p = R f, n_p = R n + P x R f."""
        b = self.b
        force = self.joint.to_parent(f[3:])
        return add(b, self.joint.to_parent(f[:3]), cross(b, self.P, force)) + force


def _motion_cross(b, m, n) -> list:
    """m x n of motion vectors: [w x w'; w x v' + v x w']."""
    return cross(b, m[:3], n[:3]) + add(b, cross(b, m[:3], n[3:]), cross(b, m[3:], n[:3]))


def _force_cross(b, m, f) -> list:
    """m x* f, a motion vector on a force: [w x n + v x f; w x f]."""
    return add(b, cross(b, m[:3], f[:3]), cross(b, m[3:], f[3:])) + cross(b, m[:3], f[3:])


def spatial_inertia(body) -> list[list]:
    """[[J, S(MS)], [S(MS)^T, M 1]] about the frame origin from Khalil's ten parameters
    (force = I [w; v]: n = J w + MS x v, f = M v - MS x w)."""
    XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M = body
    return [[XX, XY, XZ, 0, -MZ, MY],
            [XY, YY, YZ, MZ, 0, -MX],
            [XZ, YZ, ZZ, -MY, MX, 0],
            [0, MZ, -MY, M, 0, 0],
            [-MZ, 0, MX, 0, M, 0],
            [MY, -MX, 0, 0, 0, M]]


def _spatial_product(b, A, x) -> list:
    """A x for a 6 x 6 A (exact zeros fold)."""
    return [b.let(sum(A[r][k] * x[k] for k in range(6))) for r in range(6)]


def aba(b, frames: Sequence[JointFrame], gravity, qd, joint_torques) -> tuple[list, list]:
    """(joint accelerations, pivots d_j) in frame order by the articulated-body algorithm (module docstring).

    ``qd`` are the coordinates' rates (each frame's joint rate is its rates . qd), ``joint_torques``
    one per frame.
    """
    order = parents_first(frames)
    rate = {f.index: b.let(sum(r * v for r, v in zip(f.rates, qd))) for f in frames}
    torque = {f.index: t for f, t in zip(frames, joint_torques)}
    spatial = {f.index: _Spatial(b, f) for f in order}
    axis = {f.index: 5 if f.prismatic else 2 for f in frames}
    v, c, IA, pA = {0: [0] * 6}, {}, {}, {}
    for f in order:
        j, s = f.index, axis[f.index]
        v[j] = spatial[j].motion_to_child(v[f.parent])
        v[j][s] = b.let(v[j][s] + rate[j])
        joint_velocity = [rate[j] if k == s else 0 for k in range(6)]
        c[j] = _motion_cross(b, v[j], joint_velocity)
        IA[j] = spatial_inertia(f.body)
        pA[j] = _force_cross(b, v[j], _spatial_product(b, IA[j], v[j]))
    U, inverse, u, pivots = {}, {}, {}, {}
    for f in reversed(order):
        j, s, p = f.index, axis[f.index], f.parent
        U[j] = [IA[j][r][s] for r in range(6)]
        pivots[j] = b.let(U[j][s] + f.motor)
        inverse[j] = _inverse(b, pivots[j], j)
        u[j] = b.let(torque[j] - pA[j][s] - f.damping * rate[j] - friction_force(b, f, rate[j]))
        if not p:
            continue
        scaled = [b.let(x * inverse[j]) for x in U[j]]
        Ia = [[0] * 6 for _ in range(6)]
        for r in range(6):
            for k in range(r, 6):
                Ia[r][k] = Ia[k][r] = b.let(IA[j][r][k] - U[j][r] * scaled[k])
        pa = [b.let(pA[j][r] + sum(Ia[r][k] * c[j][k] for k in range(6)) + scaled[r] * u[j]) for r in range(6)]
        columns = [spatial[j].force_to_parent(_spatial_product(b, Ia, spatial[j].motion_to_child(
            [int(r == k) for r in range(6)]))) for k in range(6)]
        for r in range(6):
            for k in range(r, 6):
                IA[p][r][k] = IA[p][k][r] = b.let(IA[p][r][k] + columns[k][r])
        carried = spatial[j].force_to_parent(pa)
        pA[p] = [b.let(x + y) for x, y in zip(pA[p], carried)]
    a = {0: [0, 0, 0] + [b.let(-g) for g in gravity]}
    accelerations = {}
    for f in order:
        j, s = f.index, axis[f.index]
        a[j] = [b.let(x + y) for x, y in zip(spatial[j].motion_to_child(a[f.parent]), c[j])]
        accelerations[j] = b.let((u[j] - sum(U[j][r] * a[j][r] for r in range(6))) * inverse[j])
        a[j][s] = b.let(a[j][s] + accelerations[j])
    return [accelerations[f.index] for f in frames], [pivots[f.index] for f in frames]


def _frame_link(spec: RobotSpec, frames: Sequence[JointFrame], index: int):
    """The link of joint frame ``index``: a massless frame of an earlier moving factor belongs to the
    link whose frame follows it."""
    while index > len(spec.links):
        index = next(f.index for f in frames if f.parent == index)
    return spec.links[index - 1]


def aba_refusal(spec: RobotSpec, frames: Sequence[JointFrame]) -> str | None:
    """Why ABA does not apply to ``spec`` (a located sentence), or None."""
    B = sympy.Matrix([list(f.rates) for f in frames])
    if B.shape[0] != spec.n:
        driven: dict[int, int] = {}
        for f in frames:
            link = _frame_link(spec, frames, f.index)
            for k, rate in enumerate(f.rates):
                if rate != 0 and k in driven and driven[k] != link.index:
                    return (f"link {link.index} ({link.name}): its joint moves with {spec.coordinates[k].name} as "
                            f"link {driven[k]}'s does ({B.shape[0]} joints for {spec.n} coordinates); the "
                            "articulated-body algorithm needs one joint per coordinate (fd by LTDL of D applies)")
                if rate != 0:
                    driven.setdefault(k, link.index)
        return (f"{B.shape[0]} joints for {spec.n} coordinates; the articulated-body algorithm needs one joint "
                "per coordinate (fd by LTDL of D applies)")
    if B.det() == 0:
        return ("the joints' map from the coordinates (theta = B q) is singular; the articulated-body algorithm needs "
                "one independent joint per coordinate (fd by LTDL of D applies)")
    return None


def aba_program(spec: RobotSpec, values: Mapping | None = None) -> Program:
    """Outputs ``fd`` (qdd) and ``pivots`` of q, velocity_symbols, torque_symbols by ABA.

    Raises RobotspecError (:func:`aba_refusal`) when the joints are not one per coordinate.
    """
    frames = joint_frames(spec, values)
    refusal = aba_refusal(spec, frames)
    if refusal:
        raise RobotspecError(refusal)
    gravity = base_gravity(spec, values)
    B = sympy.Matrix([list(f.rates) for f in frames])
    springs = spring_forces(spec, frames, values)
    b = Symbolic("fda")
    identity = B == sympy.eye(spec.n)
    B_inverse = sympy.eye(spec.n) if identity else B.inv()
    tau = [b.let(t - s) for t, s in zip(torque_symbols(spec), springs)]
    joint_torques = tau if identity else [b.let(sum(B_inverse[k, j] * tau[k] for k in range(spec.n)))
                                          for j in range(spec.n)]   # B^-T
    grouped = group_base_parameters(frames)
    try:
        theta_dd, pivots = aba(b, grouped, gravity, velocity_symbols(spec), joint_torques)
    except ZeroPivot as zero:
        raise RobotspecError(_zero_pivot_text(spec, _frame_link(spec, frames, zero.position))) from None
    qdd = theta_dd if identity else [b.let(sum(B_inverse[k, j] * theta_dd[j] for j in range(spec.n)))
                                     for k in range(spec.n)]
    return Program(tuple(b.assignments), {"fd": sympy.ImmutableMatrix(qdd), "pivots": sympy.ImmutableMatrix(pivots)})


# ----------------------------------------------------------------------------
# energy and checks


def potential_program(spec: RobotSpec, values: Mapping | None = None) -> Program:
    """Output ``V`` (1 x 1): gravity's potential plus the springs' (newton_euler.gravity_potential,
    newton_euler.spring_potential) of q; g + spring forces = dV/dq."""
    frames = joint_frames(spec, values)
    b = Symbolic("pv")
    gravity = gravity_potential(b, frames, base_gravity(spec, values))
    springs = spring_potential(spec, frames, values)
    return Program(tuple(b.assignments), {"V": sympy.ImmutableMatrix([[gravity + springs]])})


def dissipation_program(spec: RobotSpec, values: Mapping | None = None) -> Program:
    """Output ``dissipation`` (n x 1) of the rates qd: the generalized damping and friction force
    B^T (b_j rate_j + friction_j(rate_j)), rate_j = rates_j . qd (newton_euler.friction_force, the
    recursions' terms, left-hand side), whose power qd . F a simulation books as dissipated."""
    frames = joint_frames(spec, values)
    qd = velocity_symbols(spec)
    b = Symbolic("dsp")
    force = [sympy.Integer(0)] * spec.n
    for f in frames:
        rate = b.let(sum((r * v for r, v in zip(f.rates, qd)), sympy.Integer(0)))
        joint = b.let(f.damping * rate + friction_force(b, f, rate))
        for i, r in enumerate(f.rates):
            force[i] += r * joint
    return Program(tuple(b.assignments), {"dissipation": sympy.ImmutableMatrix(spec.n, 1, force)})


def _zero_pivot_text(spec: RobotSpec, link) -> str:
    return (f"link {link.index} ({link.name}): the inertia matrix D is singular for every q (no mass or inertia "
            "moves with its joint); forward dynamics needs D positive definite: give the link (or those it carries) "
            "a mass and inertia, or a motor inertia")


def pivot_link(spec: RobotSpec, k: int):
    """The link whose joint moves coordinate k (the first such link)."""
    coordinate = spec.coordinates[k]
    return next((link for link in spec.links if link.joint_value.has(coordinate)), spec.links[min(k, spec.n - 1)])


def check_pivots(spec: RobotSpec, pivots: np.ndarray, D_diagonal: np.ndarray | None, where: str) -> None:
    """A located RobotspecError when a pivot is not positive (D singular or indefinite), naming the link."""
    scale = max(1.0, float(np.max(np.abs(D_diagonal)))) if D_diagonal is not None and len(D_diagonal) else 1.0
    bad = [k for k, d in enumerate(pivots) if not d > PIVOT_TOLERANCE * scale]
    if bad:
        k = bad[0]
        link = pivot_link(spec, k)
        raise RobotspecError(f"link {link.index} ({link.name}): the inertia matrix D is not positive definite {where} "
                             f"(pivot {pivots[k]:.6g} for {spec.coordinates[k].name}); check the link's mass and "
                             "inertia (and those of the links it carries)")
