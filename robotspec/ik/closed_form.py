"""Closed-form inverse kinematics: the joint values that reach a pose, one joint at a time.

The target T' is the pose of frame n in frame 0 (T' = base^-1 T tool^-1, T the world
pose with the tool); forward kinematics says A_1 ... A_n = T'. The equations
(robotspec.ik.equations): every split of the chain into (A_1 ... A_i)^-1 T'
(A_j+1 ... A_n)^-1 = A_i+1 ... A_j (Paul's method; Spong sec. 3.3, Craig sec. 4.7), as
polynomials in the cosines and sines of the angles reduced modulo c^2 + s^2 = 1. The
search (robotspec.ik.search): repeatedly, a joint variable from equations in which it is
the only unknown (two equations in one angle by Cramer's rule, one a c + b s = e with two
branches, a linear or quadratic prismatic equation). The result is data
(robotspec.ik.steps); where a solution is a family, robotspec.ik.families says along what.

Kinematic decoupling (Spong sec. 3.3). For a 6R arm whose last three axes are proved
to meet in one point (robotspec.kinematics.structure.spherical_wrist), the wrist centre w
(constant in frame 3 and in frame 6) is T' applied to its frame-6 coordinates; the
search solves H_0^3(q1, q2, q3) c = w for the arm joints (up to four solutions), then
R_3^6(q4, q5, q6) = (R_0^3)^T R' for the wrist (two: the Euler angles of the wrist axes).
Other arms (the UR family's three parallel axes, planar, SCARA, cartesian, cylindrical,
spherical) go through the search on the whole chain, with the equations of their task
directions only (x, y for a planar 2R; robotspec.compile.kinematics.task_rows, the rule of
``robotspec singular``). Where the search finds no equation to take, there is no closed
form: :class:`ClosedForm` ``found`` is False with the reason as data.

Derivation layers return frozen data: branch roles and reasons are codes that
robotspec.render.ik turns into sentences.
"""

from __future__ import annotations

import random
from collections.abc import Mapping

import sympy

from robotspec.algebra.factoring import TrigRing
from robotspec.ik.equations import chain_product, numeric_matrix, point_equations, split_equations
from robotspec.ik.families import chain_families, wrist_families
from robotspec.ik.search import Search
from robotspec.ik.steps import ClosedForm, Definition, target_symbols
from robotspec.kinematics.model import angle_coordinates, link_transform
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import Link, RobotSpec
from robotspec.spec.transforms import inverse_transform

SEED = 20240601
"""The seed of the consistent sample points the search tests its coefficients at."""


def _roles(spec: RobotSpec, wrist: tuple[sympy.Symbol, ...]) -> dict:
    """Branch role of each coordinate: the first joint "shoulder", wrist joints (a spherical
    wrist's, or the last three of a 6-axis arm) "wrist", other revolute joints "elbow",
    prismatic ones "reach"."""
    roles = {}
    for k, link in enumerate(spec.chain(spec.end_effector)):
        variable = link.joint_value
        for q in spec.coordinates:
            if not variable.has(q) or q in roles:
                continue
            if link.joint == "prismatic":
                roles[q] = "reach"
            elif q in wrist:
                roles[q] = "wrist"
            elif k == 0:
                roles[q] = "shoulder"
            else:
                roles[q] = "elbow"
    return roles


def _ring(spec: RobotSpec, exprs) -> TrigRing:
    angles = angle_coordinates(spec)
    revolute = tuple(q for q in spec.coordinates if q in angles)
    return TrigRing.of(*exprs, angles=revolute)


def _samples(spec: RobotSpec, transforms, count: int = 2) -> list[dict]:
    """Consistent numeric points: seeded generic coordinates (angles in (-3, 3), prismatic
    values in (0.3, 1.3)), parameters left symbolic given values in (0.3, 1.3)."""
    rng = random.Random(SEED)
    free = set().union(*(e.free_symbols for t in transforms for e in t)) - set(spec.coordinates)
    samples = []
    for _ in range(count):
        point = {}
        for link in spec.links:
            for q in spec.coordinates:
                if link.joint_value.has(q) and q not in point:
                    point[q] = rng.uniform(-3, 3) if link.joint == "revolute" else rng.uniform(0.3, 1.3)
        for q in spec.coordinates:
            point.setdefault(q, rng.uniform(-3, 3))
        for symbol in sorted(free, key=sympy.default_sort_key):
            point[symbol] = rng.uniform(0.3, 1.3)
        samples.append(point)
    return samples


def derive(spec: RobotSpec, task: tuple[str, ...], values: Mapping | None = None) -> ClosedForm:
    """The closed-form inverse kinematics of ``spec`` for the task directions ``task``
    (names of robotspec.kinematics.structure.ROWS), ``values`` substituted first.

    ``spec`` must already be exact (robotspec.kinematics.structure.exact_spec). Entries
    that are not polynomials in sines and cosines of the coordinates (a constant angle
    whose cosine is not algebraic, a symbolic twist) give no closed form, reason "algebra".
    """
    try:
        return _derive(spec, task, values)
    except (ValueError, sympy.PolynomialError, sympy.polys.polyerrors.CoercionFailed):
        return ClosedForm(spec, "chain", task, target_symbols("r", 4), None, (), False, "algebra",
                          tuple(spec.coordinates), dict(values or {}))


def _derive(spec: RobotSpec, task: tuple[str, ...], values: Mapping | None = None) -> ClosedForm:
    from robotspec.kinematics.structure import spherical_wrist

    values = dict(values or {})
    chain = spec.chain(spec.end_effector)
    coordinates = list(spec.coordinates)
    dof = len(task)

    def transforms_of(links: tuple[Link, ...]):
        return [sympy.Matrix(link_transform(spec, link, values)) for link in links]

    def result(method, order, found, reason, unsolved, target, point=None, families=()) -> ClosedForm:
        return ClosedForm(spec, method, task, target, point, tuple(order), found, reason, tuple(unsolved), values,
                          tuple(families))

    if len(chain) != spec.n or any(link.parent != k for k, link in enumerate(chain)):
        return result("chain", [], False, "structure", coordinates, target_symbols("r", 4))
    if spec.n > dof:
        return result("chain", [], False, "redundant", coordinates, target_symbols("r", 4))
    wrist = spherical_wrist(spec)
    last = tuple(q for q in spec.coordinates if any(link.joint_value.has(q) for link in chain[-3:]))
    roles = _roles(spec, wrist.coordinates if wrist.spherical else last if spec.n == 6 else ())
    angular = any(t.startswith("w") for t in task)
    linear = any(t.startswith("v") for t in task)
    transforms = transforms_of(chain)
    samples = _samples(spec, transforms)
    if wrist.spherical and spec.n == 6 and dof == 6:
        return _decoupled(spec, values, wrist, roles, transforms_of, result, samples)
    poses = [numeric_matrix(chain_product(transforms, 0, len(transforms)), s) for s in samples]
    if linear and not angular:
        target = sympy.ImmutableMatrix([sympy.Dummy(name, real=True) for name in ("px", "py", "pz")])
        point = tuple(spec.tool[:3, 3].subs(values)) if values else tuple(spec.tool[:3, 3])
        points = [{**s, **dict(zip(target, numeric_matrix(pose * sympy.Matrix([*point, 1]), s)[:3]))}
                  for s, pose in zip(samples, poses)]
        search = Search(spec, _ring(spec, [e for t in transforms for e in t] + list(point) + list(target)), points)
        equations = point_equations(search, transforms, point, tuple(target), 0)
        steps, left = search.run(equations, coordinates, "position", roles)
        return result("chain", steps, not left, "stuck" if left else None, left, target, point)
    target = target_symbols("r", 4)
    points = [{**s, **{target[r, c]: pose[r, c] for r in range(3) for c in range(4)}}
              for s, pose in zip(samples, poses)]
    search = Search(spec, _ring(spec, [e for t in transforms for e in t] + list(target)), points)
    method = "wrist" if wrist.spherical and spec.n == 3 else "chain"
    equations = split_equations(search, transforms, sympy.Matrix(target), "H", 0, angular, linear)
    steps, left = search.run(equations, coordinates, "orientation" if not linear else "pose", roles)
    families = chain_families(transforms, steps, target, samples) if not left and angular else ()
    return result(method, steps, not left, "stuck" if left else None, left, target, families=families)


def _decoupled(spec, values, wrist, roles, transforms_of, result, samples) -> ClosedForm:
    """Spherical wrist: wrist centre, the arm's position problem, then the wrist's rotation."""
    chain = spec.chain(spec.end_effector)
    arm, hand = chain[:3], chain[3:]
    target = target_symbols("r", 4)
    arm_t, hand_t = transforms_of(arm), transforms_of(hand)
    c3 = sympy.Matrix([*[as_sympy(v).subs(values) for v in wrist.center], 1])
    # the centre in frame 6: constant (it lies on all three wrist axes), so read it at q = 0
    zero = {q: 0 for q in wrist.coordinates}
    c6 = (inverse_transform(chain_product(hand_t, 0, 3).subs(zero)) * c3).applyfunc(sympy.nsimplify)
    w_symbols = tuple(sympy.Dummy(name, real=True) for name in ("wx", "wy", "wz"))
    w_exprs = tuple(sympy.expand((sympy.Matrix(target) * c6)[r]) for r in range(3))
    arm_q = [q for q in spec.coordinates if q not in wrist.coordinates]
    hand_q = list(wrist.coordinates)
    order: list = [Definition("wrist_centre", w_symbols, w_exprs)]
    r03 = chain_product(arm_t, 0, 3)
    m_symbols = target_symbols("m", 3)
    m_exprs = (r03[:3, :3].T * sympy.Matrix(target)[:3, :3]).applyfunc(sympy.expand)
    points, wrist_points = [], []
    for s in samples:
        pose = numeric_matrix(chain_product(arm_t + hand_t, 0, 6), s)
        centre = numeric_matrix(r03 * c3, s)
        rotation = numeric_matrix(r03[:3, :3].T * pose[:3, :3], s)
        points.append({**s, **dict(zip(w_symbols, centre[:3]))})
        wrist_points.append({**s, **{m_symbols[r, c]: rotation[r, c] for r in range(3) for c in range(3)}})
    search = Search(spec, _ring(spec, [e for t in arm_t for e in t] + list(c3) + list(w_symbols)), points)
    equations = point_equations(search, arm_t, tuple(c3[:3]), w_symbols, 0)
    steps, left = search.run(equations, arm_q, "position", roles)
    order += steps
    if left:
        return result("decoupled", order, False, "stuck", left + hand_q, target)
    order.append(Definition("wrist_rotation", tuple(m_symbols), tuple(m_exprs)))
    m4 = sympy.Matrix(sympy.BlockMatrix([[m_symbols, sympy.zeros(3, 1)], [sympy.zeros(1, 3), sympy.ones(1, 1)]]))
    search = Search(spec, _ring(spec, [e for t in hand_t for e in t] + list(m_symbols)), wrist_points)
    equations = split_equations(search, hand_t, m4, "R", 3, True, False)
    steps, left = search.run(equations, hand_q, "orientation", roles)
    order += steps
    return result("decoupled", order, not left, "stuck" if left else None, left, target,
                  families=wrist_families(hand_t, hand_q))
