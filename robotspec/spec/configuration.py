"""Configurations and parameter overrides written on the command line.

A configuration is ``q1=0.3,q2=pi/4`` (name=value pairs, every coordinate),
``0.3, pi/4`` (positional, in coordinate order) or the name of one of the
spec's ``configurations``. Values are safe expressions (robotspec.spec.expr) in the
spec's parameters, so ``90*deg`` and ``pi/2`` work.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable, Mapping, Sequence

import sympy

from robotspec.spec.errors import Diagnostic, RobotspecError, SpecError
from robotspec.spec.expr import (CONSTANTS, MAX_MAGNITUDE, SPEC_MAX_TERMS, ExpressionError, magnitude_bound,
                                  numeric_value, parse_expression)
from robotspec.spec.loader_sections import check_finite
from robotspec.spec.model import RobotSpec
from robotspec.spec.yaml_nodes import known_number


DECIMAL_INTEGER = re.compile(r"[-+]?[0-9]{1,30}")
DECIMAL_NUMBER = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]{1,3})?")
MAX_SEED = 2**63 - 1


def decimal_integer(text: str) -> int:
    """An integer option's text: decimal digits only (not 0x10, 0b1, 1_000, which Python's int() reads)."""
    if not DECIMAL_INTEGER.fullmatch(text.strip()):
        raise ValueError(f"'{text}' is not a decimal integer; numbers are decimal (16, not 0x10, 0b1 or 1_000)")
    return int(text)


def decimal_number(text: str) -> float:
    """A number option's text: a finite decimal (not 0x10, 1_000, inf or nan, which Python's float() reads)."""
    if not DECIMAL_NUMBER.fullmatch(text.strip()) or not math.isfinite(float(text)):
        raise ValueError(f"'{text}' is not a finite decimal number (such as 0.5 or 1e-3; not inf, nan, 0x10 or 1_000)")
    return float(text)


def check_seed(seed: int, option: str = "--seed") -> int:
    """A seed of numpy's generators: an integer in [0, 2^63 - 1] (numpy refuses negative ones)."""
    if not 0 <= seed <= MAX_SEED:
        raise RobotspecError(f"{option} {seed}: expected a seed in [0, 2^63 - 1]")
    return seed


def _parameter_names(spec: RobotSpec) -> dict[str, sympy.Symbol]:
    return {p.name: p.symbol for p in spec.parameters}


def parse_value(spec: RobotSpec, text: str, what: str,
                overrides: Mapping[str, sympy.Expr] | None = None) -> sympy.Expr:
    """One safe expression in the spec's parameters (``pi/2``, ``90*deg``, ``l1``).

    It must be finite and real once the parameters' values (after ``overrides``)
    are put in: ``--at q1=1/(l - 1)`` with l = 1 is refused here.
    """
    try:
        value = parse_expression(text, _parameter_names(spec), SPEC_MAX_TERMS)
        numeric_value(value, spec.parameter_values(overrides))
    except ExpressionError as exc:
        raise RobotspecError(f"{what}: {exc}") from None
    return value


def parse_vector(spec: RobotSpec, text: str, what: str = "--at",
                 overrides: Mapping[str, sympy.Expr] | None = None,
                 coordinates: Sequence[sympy.Symbol] | None = None,
                 kind: str = "a coordinate") -> dict[sympy.Symbol, sympy.Expr]:
    """{coordinate: value} from pairs, a positional list or a configuration name.

    ``coordinates``: the ones accepted (default every coordinate of the spec, in its
    order; a closed chain's actuated ones), each given exactly once; ``kind`` what a
    message calls one ("an actuated coordinate"); a named configuration gives its
    entries of those. For a whole configuration (``--at``), every expression of the
    spec must stay finite there with the parameters' values (after ``overrides``): a
    SpecError names the expression's place otherwise. ``--qd`` and ``--qdd`` values,
    and a subset's, only need to be finite themselves.
    """
    accepted = tuple(spec.coordinates if coordinates is None else coordinates)
    values = _parse_vector(spec, text, what, overrides, accepted, kind)
    if what == "--at" and accepted == tuple(spec.coordinates):
        where = f"at --at {text.strip()}" + (f" {_sets(overrides)}" if overrides else "")
        check_finite(spec, {**spec.parameter_values(overrides), **values}, where)
    return values


def _parse_vector(spec, text, what, overrides, accepted, kind) -> dict[sympy.Symbol, sympy.Expr]:
    text = text.strip()
    if text in spec.configurations:
        row = dict(zip(spec.coordinates, spec.configurations[text]))
        return {c: row[c] for c in accepted}
    parts = [part.strip() for part in text.split(",") if part.strip()]
    names = [c.name for c in accepted]
    if parts and all("=" in part for part in parts):
        result = {}
        for part in parts:
            name, _, value = part.partition("=")
            name = name.strip()
            if name not in names:
                close = difflib.get_close_matches(name, names, n=2)
                hint = f" (did you mean {' or '.join(close)}?)" if close else ""
                raise RobotspecError(f"{what}: '{name}' is not {kind}{hint}; expected one of {', '.join(names)}")
            if accepted[names.index(name)] in result:
                raise RobotspecError(f"{what}: {name} is given twice; expected each once")
            result[accepted[names.index(name)]] = parse_value(spec, value, f"{what} {name}", overrides)
        missing = [c.name for c in accepted if c not in result]
        if missing:
            raise RobotspecError(f"{what}: no value for {', '.join(missing)}; expected all of {', '.join(names)}")
        return result
    if any("=" in part for part in parts):
        raise RobotspecError(f"{what}: mix of name=value and positional values; use one form")
    known = ", ".join(spec.configurations) or "none"
    if len(parts) == 1 and parts[0].isidentifier() and parts[0] not in {**_parameter_names(spec), **CONSTANTS}:
        raise RobotspecError(f"{what}: '{text}' is not a named configuration (the spec has: {known}); expected one "
                             f"of those or {len(names)} value{'s' if len(names) != 1 else ''} ({', '.join(names)})")
    if len(parts) != len(names):
        raise RobotspecError(f"{what}: '{text}' has {len(parts)} values; expected {len(names)} "
                             f"({', '.join(names)}) or a named configuration (the spec has: {known})")
    return {c: parse_value(spec, part, f"{what} {c.name}", overrides) for c, part in zip(accepted, parts)}


def parse_overrides(spec: RobotSpec, assignments: Iterable[str]) -> dict[str, sympy.Expr]:
    """{parameter name: value} from ``--set NAME=VALUE`` options."""
    result = {}
    params = [p.name for p in spec.parameters]
    for assignment in assignments:
        name, sep, value = assignment.partition("=")
        name = name.strip()
        if not sep:
            raise RobotspecError(f"--set '{assignment}': expected NAME=VALUE")
        if name not in params:
            close = difflib.get_close_matches(name, params, n=3)
            hint = f" (did you mean {' or '.join(close)}?)" if close else ""
            raise RobotspecError(f"--set: '{name}' is not a parameter{hint}; expected one of {', '.join(params)}")
        if name in result:
            raise RobotspecError(f"--set: {name} is given twice; expected each parameter once")
        parsed = parse_value(spec, value, f"--set {name}")
        if not parsed.is_number:
            raise RobotspecError(f"--set {name}: '{value}' is not a number")
        result[name] = parsed
    if result:
        check_finite(spec, spec.parameter_values(result), _sets(result))
    return result


def check_range(spec: RobotSpec, values: Mapping[sympy.Symbol, sympy.Expr], q) -> None:
    """Every expression of the spec stays within MAX_MAGNITUDE over the configurations ``q`` (N, n).

    For a sweep: one bound per expression over the box |q_i| <= max |q[:, i]|
    (magnitude_bound), not one evaluation per step; a SpecError names the
    expression's place otherwise (``d: exp(q1)`` swept to q1 = 800).
    """
    import numpy as np
    reach = np.max(np.abs(np.asarray(q, dtype=float)), axis=0) if len(q) else np.zeros(spec.n)
    bounds = {c: float(r) for c, r in zip(spec.coordinates, reach)}
    for located in spec.expressions:
        if not located.expr.free_symbols & bounds.keys():
            continue
        if magnitude_bound(located.expr, bounds, values) > MAX_MAGNITUDE:
            reaches = ", ".join(f"|{c}| <= {bounds[c]:g}" for c in spec.coordinates
                                if c in located.expr.free_symbols)
            raise SpecError([Diagnostic(spec.path, located.position.line, located.position.col,
                                        f"{located.what}: '{located.text}' can exceed {MAX_MAGNITUDE:g} in magnitude "
                                        f"over the sweep ({reaches}); expected a sweep within a smaller range")])


def coordinate_limits(spec: RobotSpec, values: Mapping, required: bool = True) -> list[tuple[float, float] | None]:
    """[lo, hi] of each coordinate, in coordinate order: the ``limits`` of the links whose joint variable
    it is (``RobotSpec.coordinate_joints``: any declared order of the coordinates, links without one,
    coupled joints), their intersection when several links share it; None without any. A bound that
    needs a parameter without a value raises a RobotspecError naming it, or with ``required=False``
    leaves that coordinate's limits None."""
    result = []
    for q, joints in zip(spec.coordinates, spec.coordinate_joints):
        bounds = []
        for link in joints:
            if link.limits is None:
                continue
            pair = [known_number(bound, values) for bound in link.limits]
            if None in pair:
                if required:
                    names = sorted({s.name for bound in link.limits for s in bound.xreplace(dict(values)).free_symbols})
                    raise RobotspecError(f"link {link.index} ({link.name}) limits of {q.name}: no numeric value for "
                                         f"{', '.join(names)}; give it with --set NAME=VALUE")
                bounds = None
                break
            bounds.append(pair)
        if not bounds:
            result.append(None)
            continue
        lo, hi = max(lo for lo, _ in bounds), min(hi for _, hi in bounds)
        if lo > hi:
            raise RobotspecError(f"{q.name}: the limits of links {', '.join(str(link.index) for link in joints)} "
                                 "have no value in common")
        result.append((lo, hi))
    return result


def _sets(overrides: Mapping[str, sympy.Expr]) -> str:
    return "with " + " ".join(f"--set {name}={value}" for name, value in overrides.items())


def substitution(spec: RobotSpec, overrides: Mapping[str, sympy.Expr] | None = None,
                 numeric: bool = False) -> dict[sympy.Symbol, sympy.Expr]:
    """{symbol: value} for ``--set`` overrides, plus every valued parameter when ``numeric``."""
    if numeric:
        return spec.parameter_values(overrides)
    return {spec.symbol(name): value for name, value in (overrides or {}).items()}
