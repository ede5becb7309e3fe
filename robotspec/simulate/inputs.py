"""Torque inputs tau(t, q, qd): passive, gravity compensation, expressions, joint-space PD.

- ``zero``: tau = 0 (the passive robot);
- ``gravity``: tau = g(q), the gravity forces dV_gravity/dq (springs, damping and
  friction act);
- expressions ``'EXPR,...'``: one per coordinate, of ``t`` (seconds), the coordinates
  ``q1``.., their rates ``q1_dot``.. and the spec's parameters, read by the spec's strict
  expression reader (robotspec.spec.expr: nothing in them runs code) and compiled
  (robotspec.compile.native);
- PD: tau = g(q) + KP (q* - q) - KD qd toward the configuration q* (gravity compensated).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.compile.native import ScalarKernel, compile_scalar
from robotspec.compile.straightline import Program
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import ExpressionError, parse_expression
from robotspec.spec.loader import RobotSpec

TIME = sympy.Symbol("t")
MAX_EXPRESSION_TEXT = 10_000
"""The longest --torque text read (a bound on the work input can cause)."""


@dataclass(frozen=True)
class TorqueInput:
    """``law(t, q, qd) -> tau``; ``description`` says what it is (for the summary), ``kind`` one of
    zero, gravity, expressions, pd."""

    kind: str
    description: str
    law: Callable[[float, np.ndarray, np.ndarray], np.ndarray]
    kernel: ScalarKernel | None = None
    """The compiled expressions of (t, q, qd) (kind expressions), for the C loop."""
    gains: tuple[float, float] | None = None
    """(KP, KD) of kind pd."""
    target: np.ndarray | None = None
    """q* of kind pd."""


def rate_name(name: str) -> str:
    """The name of a coordinate's rate in --torque expressions and CSV columns: q1_dot."""
    return f"{name}_dot"


def zero_input(n: int) -> TorqueInput:
    zeros = np.zeros(n)
    return TorqueInput("zero", "zero (passive)", lambda t, q, qd: zeros)


def gravity_input(gravity: Callable) -> TorqueInput:
    return TorqueInput("gravity", "gravity compensation tau = g(q)", lambda t, q, qd: gravity(q))


def pd_input(gravity: Callable, kp: float, kd: float, target: np.ndarray, target_name: str) -> TorqueInput:
    target = np.asarray(target, dtype=float)
    return TorqueInput("pd", f"PD to {target_name}: tau = g(q) + {kp:g} (q* - q) - {kd:g} qd",
                       lambda t, q, qd: gravity(q) + kp * (target - q) - kd * qd, gains=(kp, kd), target=target)


def expression_input(spec: RobotSpec, values: Mapping, text: str, native: bool = True) -> TorqueInput:
    """The --torque 'EXPR,...' law; a RobotspecError naming the expression and its column otherwise."""
    if len(text) > MAX_EXPRESSION_TEXT:
        raise RobotspecError(f"--torque: the text is longer than {MAX_EXPRESSION_TEXT} characters")
    names = {p.name: p.symbol for p in spec.parameters}
    names.update({c.name: c for c in spec.coordinates})
    rates = tuple(sympy.Symbol(rate_name(c.name)) for c in spec.coordinates)
    names.update({rate_name(c.name): r for c, r in zip(spec.coordinates, rates)})
    if "t" in names:
        raise RobotspecError("--torque: the spec has a coordinate or parameter named t, and t is the time here; "
                             "rename it to use torque expressions")
    names["t"] = TIME
    parts = _split(text)
    if len(parts) != spec.n:
        raise RobotspecError(f"--torque: {len(parts)} expression{'s' if len(parts) != 1 else ''} for "
                             f"{spec.n} coordinates ({', '.join(spec.coordinate_names)}); give one per coordinate, "
                             "separated by commas, or zero / gravity")
    expressions = []
    for k, (column, part) in enumerate(parts):
        try:
            expressions.append(parse_expression(part, names))
        except ExpressionError as exc:
            column += len(part) - len(part.lstrip()) + 1
            raise RobotspecError(f"--torque: column {column} (expression {k + 1}, '{part.strip()}'): "
                                 f"{str(exc).split('; declare it')[0]}; the names are t, "
                                 f"{', '.join(spec.coordinate_names)}, "
                                 f"{', '.join(rate_name(c) for c in spec.coordinate_names)} and the spec's "
                                 "parameters") from None
    program = Program((), {"tau": sympy.ImmutableMatrix(expressions)})
    kernel = compile_scalar(program, ["tau"], (TIME, *spec.coordinates, *rates), values, native)
    return TorqueInput("expressions", "tau = (" + ", ".join(part.strip() for _, part in parts) + ")",
                       lambda t, q, qd: kernel(np.concatenate([[t], q, qd])), kernel=kernel)


def _split(text: str) -> list[tuple[int, str]]:
    """Top-level comma-separated parts with their starting columns (commas inside parentheses stay)."""
    parts, depth, start = [], 0, 0
    for i, character in enumerate(text):
        if character == "(":
            depth += 1
        elif character == ")":
            depth -= 1
        elif character == "," and depth == 0:
            parts.append((start, text[start:i]))
            start = i + 1
    parts.append((start, text[start:]))
    return parts


def parse_gains(text: str) -> tuple[float, float]:
    """--pd KP,KD: two finite non-negative numbers."""
    parts = [p.strip() for p in text.split(",")]
    try:
        gains = [float(p) for p in parts]
    except ValueError:
        gains = []
    if len(gains) != 2 or not all(np.isfinite(g) and g >= 0 for g in gains):
        raise RobotspecError(f"--pd '{text}': expected KP,KD, two finite non-negative numbers (e.g. --pd 100,20)")
    return gains[0], gains[1]

