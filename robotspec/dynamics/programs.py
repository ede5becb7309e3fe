"""The dynamics as straight-line programs: tau(q, qd, qdd), g(q) and M(q) for codegen.

:func:`dynamics_program` runs the customized recursions of robotspec.dynamics.newton_euler
on symbolic joint frames (robotspec.dynamics.joint_frames), with the inertial parameters
first regrouped into base parameters (Khalil & Dombre sec. 14.5) and, per output, those
without effect dropped (:func:`drop_ineffective`); :func:`plain_program` is the baseline,
Craig's plain Newton-Euler as expression trees and one CSE pass.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence, Mapping
from dataclasses import replace

import sympy

from robotspec.compile.straightline import Program
from robotspec.dynamics.joint_frames import (JointFrame, acceleration_symbols, base_gravity, fixed_entries,
                                             joint_frames, numeric_geometry, velocity_symbols)
from robotspec.dynamics.newton_euler import (Numeric, Symbolic, craig_rnea, crba, generalized_forces,
                                             generalized_matrix, group_base_parameters, rnea, spring_forces)
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec

OUTPUTS = ("tau", "g", "M")


def drop_ineffective(frames: Sequence[JointFrame], gravity, coordinates, evaluate, samples: int = 3,
                     seed: int = 7) -> tuple[JointFrame, ...]:
    """Zero every inertial parameter whose regressor column of ``evaluate`` vanishes.

    The dynamics are linear in the parameters: with one parameter 1 and the
    others 0 (and motor inertia and damping left out), ``evaluate(Numeric,
    frames, gravity, qd, qdd)`` is its column. A
    column that is zero (|x| < 1e-10) at ``samples`` random configurations,
    rates and geometry values is identically zero (a nonzero trigonometric
    polynomial vanishes only on a set of measure zero).
    """
    rng = random.Random(seed)
    free = set().union(*(as_sympy(e).free_symbols for f in frames for e in
                         (f.alpha, f.a, f.theta, f.d, *f.rates, f.motor, f.damping, *fixed_entries(f))),
                       *(as_sympy(g).free_symbols for g in gravity))
    draws = []
    for _ in range(samples):
        point = {s: rng.uniform(0.3, 1.3) for s in sorted(free, key=str)}
        point.update({q: rng.uniform(-math.pi, math.pi) for q in coordinates})
        qd = [rng.uniform(-1, 1) for _ in coordinates]
        qdd = [rng.uniform(-1, 1) for _ in coordinates]
        draws.append((point, qd, qdd))
    effective = {f.index: [False] * 10 for f in frames}
    for point, qd, qdd in draws:
        numeric = [replace(numeric_geometry(f, point), motor=0.0, damping=0.0) for f in frames]
        g = [float(as_sympy(x).subs(point)) for x in gravity]
        for f in frames:
            for k in range(10):
                if effective[f.index][k] or f.body[k] == 0:
                    continue
                unit = [replace(x, body=tuple(float(x.index == f.index and i == k) for i in range(10)))
                        for x in numeric]
                column = evaluate(Numeric, unit, g, qd, qdd)
                values = [x for row in column for x in (row if isinstance(row, list) else [row])]
                effective[f.index][k] = max(abs(x) for x in values) > 1e-10
    return tuple(replace(f, body=tuple(e if effective[f.index][k] else sympy.Integer(0)
                                       for k, e in enumerate(f.body))) for f in frames)


# ----------------------------------------------------------------------------
# programs


def dynamics_program(spec: RobotSpec, values: Mapping | None = None, outputs: Sequence[str] = OUTPUTS,
                     base_parameters: bool = True, prefix: str = "t") -> Program:
    """tau(q, qd, qdd), g(q) and M(q) by the customized recursions, as one straight-line Program.

    ``values`` ({symbol: value}) is substituted first (baked parameters); the
    symbols left are the coordinates, velocity_symbols, acceleration_symbols and
    the spec's parameters. Besides OUTPUTS, ``"bias"`` is tau at qdd = 0 (C qd + g + damping,
    friction and springs: what forward dynamics subtracts). ``base_parameters`` regroups the inertial parameters
    first and drops, per output, those without effect on it.
    """
    frames = joint_frames(spec, values)
    gravity = base_gravity(spec, values)
    n = spec.n
    qd, qdd = velocity_symbols(spec), acceleration_symbols(spec)
    zeros = [0] * n
    routes = {
        "tau": lambda b, fr, g: rnea(b, fr, g, qd, qdd),
        "g": lambda b, fr, g: rnea(b, fr, g, zeros, zeros),
        "M": lambda b, fr, g: crba(b, fr),
        "bias": lambda b, fr, g: rnea(b, fr, g, qd, zeros),
    }
    numeric_routes = {
        "tau": lambda b, fr, g, v, a: rnea(b, fr, g, v, a),
        "g": lambda b, fr, g, v, a: rnea(b, fr, g, [0.0] * n, [0.0] * n),
        "M": lambda b, fr, g, v, a: crba(b, fr),
        "bias": lambda b, fr, g, v, a: rnea(b, fr, g, v, [0.0] * n),
    }
    grouped = group_base_parameters(frames) if base_parameters else frames
    springs = spring_forces(spec, frames, values) if {"tau", "bias"} & set(outputs) else None
    b = Symbolic(prefix)
    result = {}
    for name in outputs:
        if name not in routes:
            raise RobotspecError(f"unknown dynamics output '{name}'; expected one of {', '.join(OUTPUTS)}")
        used = drop_ineffective(grouped, gravity, spec.coordinates, numeric_routes[name]) if base_parameters \
            else grouped
        joint_space = routes[name](b, used, gravity)
        if name == "M":
            M = generalized_matrix(b, frames, joint_space)
            result[name] = sympy.ImmutableMatrix(M)
        else:
            forces = generalized_forces(b, frames, joint_space)
            if name in ("tau", "bias"):
                forces = [b.let(x + s) for x, s in zip(forces, springs)]
            result[name] = sympy.ImmutableMatrix(forces)
    return Program(tuple(b.assignments), result)


def plain_program(spec: RobotSpec, values: Mapping | None = None, outputs: Sequence[str] = OUTPUTS) -> Program:
    """The baseline: Craig's plain Newton-Euler as expression trees, then one sympy CSE pass.

    tau = NE(q, qd, qdd); g = NE(q, 0, 0); column k of M = NE(q, 0, e_k) without gravity.
    """
    frames = joint_frames(spec, values)
    gravity = base_gravity(spec, values)
    n = spec.n
    qd, qdd = velocity_symbols(spec), acceleration_symbols(spec)
    b = Symbolic(name_all=False)
    zeros = [0] * n
    springs = spring_forces(spec, frames, values)
    entries = {}
    for name in outputs:
        if name == "tau":
            entries[name] = [x + s for x, s in zip(generalized_forces(b, frames, craig_rnea(b, frames, gravity, qd, qdd)),
                                                   springs)]
        elif name == "g":
            entries[name] = generalized_forces(b, frames, craig_rnea(b, frames, gravity, zeros, zeros))
        elif name == "M":
            columns = [generalized_forces(b, frames, craig_rnea(b, frames, [0, 0, 0], zeros,
                                                          [int(i == k) for i in range(n)])) for k in range(n)]
            entries[name] = [columns[c][r] for r in range(n) for c in range(n)]
        else:
            raise RobotspecError(f"unknown dynamics output '{name}'; expected one of {', '.join(OUTPUTS)}")
    flat = [e for name in outputs for e in entries[name]]
    replacements, reduced = sympy.cse(flat, symbols=sympy.numbered_symbols("p"), optimizations=None)
    result, at = {}, 0
    for name in outputs:
        size = len(entries[name])
        shape = (n, n) if name == "M" else (n, 1)
        result[name] = sympy.ImmutableMatrix(*shape, reduced[at:at + size])
        at += size
    return Program(tuple(replacements), result)
