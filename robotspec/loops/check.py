"""The checks of a closed chain that need its kinematics, and the structure they find.

A spec with loops is checked once its parameters have numbers (the spec's, ``--set``, or
generic ones in [0.3, 1.3] for the symbolic ones, robotspec.kinematics.structure):

- the loops close: Gauss-Newton over every coordinate from each named configuration and
  seeded starts reaches |h| <= 1e-12 at a true assembly; otherwise a located error at the
  loop joint whose equations stay farthest from zero;
- mobility: at a generic assembled configuration (robotspec.loops.assembly.generic_point) the
  rank r of J = dh/dq gives M = n - r; the count of actuated coordinates must equal M, and
  J_p (the independent rows, passive columns) must be regular there. The error prints M,
  the rank, and the Grubler-Kutzbach counts (robotspec.spec.loops.grubler_kutzbach).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.compile.pointwise import sympy_values
from robotspec.kinematics.structure import generic_parameters, numeric_rank
from robotspec.loops.assembly import SEEDED_STARTS, close_all, generic_point, independent_rows, seeded_starts
from robotspec.loops.constraints import LoopKernel, loop_kernel
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import RobotSpec
from robotspec.spec.loops import grubler_kutzbach, located


@dataclass(frozen=True)
class LoopStructure:
    """What the checks found: the kernel, the independent rows, the mobility and a generic assembly.

    ``generic`` is an assembled configuration in general position; ``rows`` index the
    equations kept (J[rows] has full rank r there); ``generic_parameters`` names the
    parameters given generic values because they had none.
    """

    spec: RobotSpec
    values: Mapping
    kernel: LoopKernel
    rows: tuple[int, ...]
    mobility: int
    grubler_kutzbach: tuple[int, int | None]
    generic: np.ndarray
    generic_parameters: tuple[str, ...]

    @property
    def rank(self) -> int:
        return len(self.rows)


def named_configurations(spec: RobotSpec, values: Mapping) -> list[np.ndarray]:
    """The spec's configurations as float vectors (values written with parameters take theirs)."""
    numbers = sympy_values(values)
    return [np.array([float(sympy.N(sympy.sympify(x).xreplace(numbers), 17)) for x in q])
            for q in spec.configurations.values()]


def loop_values(spec: RobotSpec, values: Mapping) -> tuple[dict, tuple[str, ...]]:
    """Numbers for every parameter: ``values``', else the spec's, else generic (named in the second item)."""
    given = {symbol: value for symbol, value in values.items() if symbol not in set(spec.coordinates)
             and not sympy.sympify(value).free_symbols}
    numbers = generic_parameters(spec, np.random.default_rng(0), given)
    generic = tuple(p.name for p in spec.parameters if p.symbol not in given and p.value is None)
    return numbers, generic


def check_loops(spec: RobotSpec, values: Mapping | None = None, with_gamma: bool = False) -> LoopStructure:
    """The closure and mobility checks (module docstring); SpecError with located diagnostics on failure."""
    loops = spec.loops
    numbers, generic_names = loop_values(spec, values or {})
    kernel = loop_kernel(spec, numbers, with_gamma)
    n = spec.n
    named = named_configurations(spec, numbers)
    attempts = close_all(kernel, np.array(named + seeded_starts(kernel, named, SEEDED_STARTS)), range(n))
    closed = next((a for a in attempts if a.closed and kernel.assembled(a.q)), None)
    best = min(attempts, key=lambda a: a.residual)
    gk = grubler_kutzbach(n, loops)
    if closed is None:
        h = np.abs(kernel.residual(best.q))
        worst = kernel.equations.rows[int(np.argmax(h))]
        joint = next(j for j in loops.joints if j.name == worst.joint)
        note = f" (generic values for {', '.join(generic_names)})" if generic_names else ""
        raise SpecError([located(spec.path, joint.place, f"loop joint '{joint.name}' cannot close: from "
                                 f"{len(named) + SEEDED_STARTS} starts the loop equations stay at |h| >= "
                                 f"{best.residual:.3g} ({worst} farthest from 0){note}; expected link lengths "
                                 "and frames that can meet")])
    q = generic_point(kernel, closed.q)
    J = kernel.jacobian(q)
    rows = independent_rows(J)
    mobility = n - len(rows)
    actuated = loops.actuated
    if len(actuated) != mobility:
        spatial, planar = gk
        counts = f"Grubler-Kutzbach gives M = {n} - {loops.constrained} = {spatial} in space"
        if planar is not None:
            counts += f", {planar} in the plane"
        raise SpecError([located(spec.path, loops.actuated_place,
                                 f"loops actuated: {len(actuated)} coordinate{'s' if len(actuated) != 1 else ''} "
                                 f"({', '.join(a.name for a in actuated) or 'none'}); the chain has mobility "
                                 f"M = n - rank J = {n} - {len(rows)} = {mobility} by the rank of the constraint "
                                 f"Jacobian at a generic assembled configuration ({counts}); expected "
                                 f"{mobility} actuated coordinate{'s' if mobility != 1 else ''}")])
    passive = kernel.equations.passive
    Jp = J[np.ix_(rows, passive)]
    if passive and numeric_rank(Jp, float(np.linalg.svd(J[list(rows)], compute_uv=False)[0])) < len(passive):
        raise SpecError([located(spec.path, loops.actuated_place,
                                 f"loops actuated: {', '.join(a.name for a in actuated)} do not fix the other "
                                 f"coordinates: J_p has rank {numeric_rank(Jp)} < {len(passive)} at a generic "
                                 "assembled configuration; expected actuated coordinates that together drive "
                                 "the chain")])
    return LoopStructure(spec, numbers, kernel, rows, mobility, gk, q, generic_names)
