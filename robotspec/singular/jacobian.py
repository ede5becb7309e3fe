"""The geometric Jacobian at a chosen reference point, and how well conditioned it is.

:func:`point_jacobian` gives J = [J_v; J_omega] (6 x n, world frame, columns in
coordinate order; Spong eq. 4.64) for the end effector, the wrist centre of a
spherical wrist, or the origin of a link's frame (robotspec.kinematics.forward: omega
through the coordinates, v the derivative of the point's position).

:func:`jacobian_measures` gives, on the task rows (robotspec.kinematics.structure.task_rows), the
singular values sigma_1 >= ... >= sigma_m of J_t, Yoshikawa's manipulability
w = sqrt(det(J_t J_t^T)) = sigma_1 ... sigma_m (Yoshikawa 1985), the condition
number sigma_1 / sigma_m and the smallest singular value sigma_m, the distance
(in the 2-norm) from J_t to the nearest rank-deficient matrix.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np
import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.kinematics.forward import compact, forward_kinematics, geometric_jacobian
from robotspec.kinematics.structure import ROWS, SEED, ReferencePoint, generic_configuration, end_effector_point, exact_spec, link_point, spherical_wrist, task_rows
from robotspec.spec.loader import RobotSpec
from robotspec.spec.expr import as_sympy


@dataclass(frozen=True)
class JacobianResult:
    """J (6 x n, world frame) at ``point``; ``position`` is the point in world coordinates."""

    spec: RobotSpec
    point: ReferencePoint
    position: sympy.ImmutableMatrix
    matrix: sympy.ImmutableMatrix
    at: Mapping[sympy.Symbol, sympy.Expr] | None
    overrides: Mapping[str, sympy.Expr]


@dataclass(frozen=True)
class Measures:
    """Conditioning of J on its task rows at one configuration."""

    task_rows: tuple[str, ...]
    singular_values: tuple[float, ...]
    manipulability: float
    condition_number: float
    smallest_singular_value: float


def reference_point(spec: RobotSpec, name: str, values: Mapping | None = None) -> ReferencePoint:
    """``wrist`` (the centre of a spherical wrist), ``end_effector`` or a link's name."""
    if name == "end_effector":
        return end_effector_point(spec)
    if name == "wrist":
        work, _, constants = exact_spec(spec, values)
        wrist = spherical_wrist(work)
        if not wrist.spherical:
            raise RobotspecError(f"--point wrist: {spec.name} has no spherical wrist: {wrist.reason}")
        return replace(wrist.point(spec), offset=tuple(c.xreplace(constants) for c in wrist.center))
    return link_point(spec, name)


def point_jacobian(spec: RobotSpec, point: str = "end_effector", values: Mapping | None = None,
             at: Mapping | None = None, overrides: Mapping | None = None) -> JacobianResult:
    """J at ``point`` with ``values`` ({symbol: value}, parameters) substituted, then ``at``
    (coordinates), after the differentiation."""
    values = dict(values or {})
    where = reference_point(spec, point, values)
    fk = forward_kinematics(spec, values)
    offset = sympy.Matrix([*where.offset, 1]).subs(values) if values else sympy.Matrix([*where.offset, 1])
    position = (fk.frame(where.anchor) * offset)[:3, 0].applyfunc(compact)
    matrix = geometric_jacobian(fk, where.body, sympy.ImmutableMatrix(position))
    if at:
        position, matrix = position.subs(at), matrix.subs(at)
    return JacobianResult(spec, where, sympy.ImmutableMatrix(position), sympy.ImmutableMatrix(matrix),
                          MappingProxyType(dict(at)) if at is not None else None, MappingProxyType(dict(overrides or {})))


def numeric_point_jacobian(spec: RobotSpec, point: str, values: Mapping, at: Mapping,
                           overrides: Mapping | None = None) -> JacobianResult:
    """J at ``point`` and ``at`` in floats (every value known; robotspec.compile.pointwise):
    the same result as :func:`point_jacobian`, from the link transforms evaluated numerically."""
    from robotspec.compile.pointwise import chain_kernel, float_matrix

    where = reference_point(spec, point, values)
    chain = chain_kernel(spec, values)
    position, matrix = _evaluate(chain, where, values, [_coordinates(spec, values, at)])
    return JacobianResult(spec, where, float_matrix(position[0][:, None]), float_matrix(matrix[0]),
                          MappingProxyType(dict(at)), MappingProxyType(dict(overrides or {})))


def _coordinates(spec: RobotSpec, values: Mapping, at: Mapping) -> list[float]:
    numbers = {symbol: as_sympy(value) for symbol, value in values.items()}
    return [float(sympy.N(as_sympy(at[q]).xreplace(numbers), 17)) for q in spec.coordinates]


def _evaluate(chain, where: ReferencePoint, values: Mapping, configurations) -> tuple[np.ndarray, np.ndarray]:
    from robotspec.compile.pointwise import chain_state, numeric_offset, point_jacobian_at

    state = chain_state(chain, np.array(configurations, dtype=float))
    return point_jacobian_at(chain, state, where.anchor, where.body, numeric_offset(where.offset, values))


def jacobian_measures(spec: RobotSpec, point: str, values: Mapping, at: Mapping) -> Measures:
    """Yoshikawa manipulability, condition number and smallest singular value on the task rows.

    ``values`` must give every parameter a number. The task rows are those the
    Jacobian spans at generic configurations (robotspec.kinematics.structure.task_rows);
    J is evaluated numerically (robotspec.compile.pointwise).
    """
    from robotspec.compile.pointwise import chain_kernel, known_values

    if known_values(spec, values, at) is None:
        free = set().union(*(as_sympy(e).free_symbols for link in spec.links
                             for e in (link.a, link.alpha, link.d, link.theta)), spec.base.free_symbols,
                           spec.tool.free_symbols) - set(spec.coordinates) - set(values)
        names = ", ".join(sorted(str(s) for s in free)) or "the configuration"
        raise RobotspecError(f"--measures needs numbers; {names} have no value (give --set NAME=VALUE or --numeric)")
    where = reference_point(spec, point, values)
    chain = chain_kernel(spec, values)
    rng = np.random.default_rng(SEED)
    generic = [[float(v) for v in generic_configuration(spec, rng).values()] for _ in range(3)]
    _, matrices = _evaluate(chain, where, values, generic + [_coordinates(spec, values, at)])
    rows = task_rows(list(matrices[:3]))
    here = matrices[3][[ROWS.index(r) for r in rows], :]
    sigma = np.linalg.svd(here, compute_uv=False)
    smallest = float(sigma[-1]) if sigma.size else 0.0
    largest = float(sigma[0]) if sigma.size else 0.0
    condition = largest / smallest if smallest > 0 else float("inf")
    return Measures(rows, tuple(float(s) for s in sigma), float(np.prod(sigma)), condition, smallest)
