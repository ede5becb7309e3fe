"""What a singularity analysis finds, as frozen data (robotspec.render.singular words it)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import sympy

from robotspec.kinematics.structure import ReferencePoint, SphericalWrist
from robotspec.spec.loader import RobotSpec


@dataclass(frozen=True)
class Example:
    """A configuration on a condition, its rank, and a nearby one with the generic rank."""

    configuration: Mapping[sympy.Symbol, sympy.Expr]
    rank: int
    nearby: Mapping[sympy.Symbol, sympy.Expr]
    nearby_rank: int


@dataclass(frozen=True)
class Singularity:
    """One condition: ``equations`` (all = 0) hold; solved as ``solutions`` when closed-form."""

    kind: str
    name: str
    factor: sympy.Expr | None
    equations: tuple[sympy.Expr, ...]
    variable: sympy.Symbol | None
    solutions: tuple[Mapping[sympy.Symbol, sympy.Expr], ...] | None
    meaning: str
    examples: tuple[Example, ...]
    generic_rank: int

    @property
    def verified(self) -> bool:
        return bool(self.examples) and all(e.rank < self.generic_rank == e.nearby_rank for e in self.examples)


@dataclass(frozen=True)
class ParameterFactor:
    """A factor in parameters only: nonzero unless ``condition``."""

    factor: sympy.Expr
    condition: str


@dataclass(frozen=True)
class Check:
    """A consistency check the analysis ran: what, passed or not, details, and for a
    numeric comparison the largest difference found (the detail states only the bound
    it met, CHECK_TOLERANCE, so that it does not change with rounding)."""

    name: str
    passed: bool
    detail: str
    difference: float | None = None


@dataclass(frozen=True)
class SingularityAnalysis:
    """The frozen result of :func:`singularities`."""

    spec: RobotSpec
    overrides: Mapping[str, sympy.Expr]
    numeric: bool
    wrist: SphericalWrist
    point: ReferencePoint
    frame: int | None
    generic_rank: int
    task_rows: tuple[str, ...]
    method: str
    determinant: sympy.Expr | None
    blocks: Mapping[str, sympy.Expr] | None
    minors: tuple[tuple[tuple[sympy.Symbol, ...], sympy.Expr], ...]
    parameter_factors: tuple[ParameterFactor, ...]
    singularities: tuple[Singularity, ...]
    checks: tuple[Check, ...]
    check_values: Mapping[sympy.Symbol, sympy.Expr]
    notes: tuple[str, ...]

    @property
    def decoupled(self) -> bool:
        return self.blocks is not None
