"""The kinematics of a spec compiled once, parameters substituted: frames, end effector, Jacobian.

:func:`compile_kinematics` derives the frames H_0^i, the end effector (tool included)
and the geometric Jacobian [J_v; J_omega] (Spong eq. 4.64) symbolically once, with the
parameters' values substituted, and compiles them into one vectorized kernel
(robotspec.compile.numeric). Sweeps, the numeric inverse kinematics and simulation
recordings evaluate it over batches of configurations.

A spec of more than POINTWISE_LINKS links with every value known is not derived symbolically
(the symbolic frames of a 19-joint tree take minutes): its kernel is :class:`PointwiseKernel`,
the same outputs from the compiled link transforms composed in floats (robotspec.compile.pointwise).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec.algebra.canonical import round_float
from robotspec.compile.native import ScalarKernel, cached_scalar, compiler
from robotspec.compile.numeric import Kernel, compile_kernel
from robotspec.compile.pointwise import chain_kernel, chain_state, known_values, numeric_offset, point_jacobian_at
from robotspec.compile.straightline import optimize, program_from_matrices
from robotspec.kinematics.forward import forward_kinematics, geometric_jacobian
from robotspec.kinematics.structure import ROWS, task_rows as task_row_names
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec

POINTWISE_LINKS = 8
"""Above this many links, with every value known, the kinematics are evaluated pointwise
(:class:`PointwiseKernel`) rather than derived symbolically."""
GENERIC_POINTS = 3
"""Random configurations at which the task Jacobian's rows are chosen by rank."""


def number_text(value: float) -> str:
    """A canonical number for descriptions: 12 significant digits, no -0."""
    return repr(round_float(float(value)))


def number_value(expr, values: Mapping, what: str) -> float:
    """float(expr) with ``values`` substituted; ``expr`` is a number or a sympy expression."""
    if not isinstance(expr, sympy.Basic):
        return float(expr)
    value = expr.xreplace(dict(values))
    if not value.is_number:
        names = ", ".join(sorted(s.name for s in value.free_symbols))
        raise RobotspecError(f"{what}: no numeric value for {names}; give it with --set NAME=VALUE")
    return float(value)


@dataclass(frozen=True)
class KinematicsKernel:
    """The compiled frames, end effector and Jacobian of a spec, parameters substituted.

    ``kernel`` outputs ``frame1``..``frameL`` (H_0^i), ``end_effector`` (tool
    included) and ``jacobian`` (6 x n); ``base`` is the fixed base transform;
    ``task_rows`` the rows of J forming the task Jacobian; ``parameters`` the
    values used, as canonical text; ``up_axis`` (axis, sign) points against
    gravity when gravity lies along a base axis, else None.
    """

    kernel: Kernel | RowKernel | PointwiseKernel
    base: np.ndarray
    parents: tuple[int, ...]
    has_tool: bool
    task_rows: tuple[int, ...]
    parameters: tuple[tuple[str, str], ...]
    up_axis: tuple[int, int] | None


def task_rows(kernel: Kernel, n: int) -> tuple[int, ...]:
    """The rows of J (0..5 = vx, vy, vz, wx, wy, wz) that make the task Jacobian J_t.

    The rule of robotspec.kinematics.structure.task_rows (linear rows if they reach the generic
    rank, else angular, else all six, linear first), applied to J at seeded random
    configurations: x, y for the planar 2R, x, y, z, wz for a SCARA, all six for a 6-axis arm.
    """
    jacobians = kernel(np.random.default_rng(0).uniform(-np.pi, np.pi, (GENERIC_POINTS, n)))["jacobian"]
    return tuple(ROWS.index(name) for name in task_row_names(list(jacobians)))


class RowKernel:
    """A :class:`Kernel`'s call, ``{name: (N, rows, cols)}``, by a compiled C kernel called row by row
    (robotspec.compile.native.ScalarKernel)."""

    def __init__(self, scalar: ScalarKernel):
        self.scalar, self.inputs, self.shapes = scalar, scalar.inputs, scalar.shapes

    def __call__(self, values) -> dict[str, np.ndarray]:
        batch = np.atleast_2d(np.asarray(values, dtype=float))
        flat = np.array([self.scalar(row) for row in batch]).reshape(len(batch), -1)
        return {name: flat[:, part].reshape(len(batch), *self.shapes[name])
                for name, part in self.scalar.offsets().items()}


class PointwiseKernel:
    """A :class:`Kernel`'s call, ``{name: (N, rows, cols)}`` with outputs frame1..frameL, end_effector
    and jacobian, from the compiled link transforms composed in floats along the tree
    (robotspec.compile.pointwise.chain_state: H_0^i = H_0^parent(i) A_i) and the end effector's
    Jacobian by Spong eq. 4.64 over the screws (robotspec.compile.pointwise.point_jacobian_at) at the
    end-effector origin, tool included: the symbolic kernel's numbers without deriving its entries."""

    def __init__(self, spec: RobotSpec, values: Mapping):
        self.spec, self.chain = spec, chain_kernel(spec, values)
        self.tool_offset = numeric_offset(spec.tool[:3, 3], values)
        self.inputs = tuple(spec.coordinates)
        self.shapes = {**{f"frame{i}": (4, 4) for i in range(1, len(spec.links) + 1)},
                       "end_effector": (4, 4), "jacobian": (6, spec.n)}

    def __call__(self, values) -> dict[str, np.ndarray]:
        state = chain_state(self.chain, values)
        anchor = self.spec.end_effector
        _, jacobian = point_jacobian_at(self.chain, state, anchor, anchor, self.tool_offset)
        return {**{f"frame{i}": frame for i, frame in enumerate(state.frames, 1)},
                "end_effector": state.end_effector, "jacobian": jacobian}


def _matrices(spec: RobotSpec, values: Mapping) -> dict[str, sympy.Matrix]:
    fk = forward_kinematics(spec, values)
    matrices = {f"frame{i}": frame for i, frame in enumerate(fk.frames, 1)}
    matrices["end_effector"] = fk.end_effector
    matrices["jacobian"] = geometric_jacobian(fk, simplify=False)  # shares the frames' subexpressions
    return matrices


def compile_kinematics(spec: RobotSpec, values: Mapping, cache_key: str | None = None) -> KinematicsKernel:
    """Derive H_0^i, the end effector and J with ``values`` (parameters) substituted; compile them.

    With ``cache_key`` (naming the spec and the values) and a C compiler, they are one C kernel kept
    in the kernel cache (robotspec.compile.native.cached_scalar), so a second run neither derives
    nor compiles them; else one vectorized NumPy kernel. A spec of more than POINTWISE_LINKS links
    with every value known gets a :class:`PointwiseKernel` instead (nothing derived symbolically).
    """
    if len(spec.links) > POINTWISE_LINKS and known_values(spec, values) is not None:
        kernel = PointwiseKernel(spec, values)
    elif cache_key is not None and compiler() is not None:
        def build():
            matrices = {name: sympy.Matrix(m).xreplace(dict(values)) for name, m in _matrices(spec, values).items()}
            program = optimize(program_from_matrices(matrices, "e"), set(spec.coordinates))
            return program, list(matrices), spec.coordinates, values
        scalar = cached_scalar(cache_key + " kinematics", build)
        kernel = RowKernel(scalar) if scalar.native else compile_kernel(_matrices(spec, values), spec.coordinates,
                                                                        values)
    else:
        kernel = compile_kernel(_matrices(spec, values), spec.coordinates, values)
    base = compile_kernel({"base": spec.base}, (), values)(np.zeros((1, 0)))["base"][0]
    parameters = tuple((p.name, number_text(number_value(values[p.symbol], values, p.name)))
                       for p in spec.parameters if p.symbol in values)
    return KinematicsKernel(kernel, base, tuple(link.parent for link in spec.links),
                            spec.tool != sympy.eye(4), task_rows(kernel, spec.n), parameters,
                            _up_axis(spec, values))


def _up_axis(spec: RobotSpec, values: Mapping) -> tuple[int, int] | None:
    gravity = [g.xreplace(dict(values)) for g in spec.gravity]
    if not all(g.is_number for g in gravity):
        return None
    nonzero = [k for k, g in enumerate(gravity) if g != 0]
    if len(nonzero) != 1:
        return None
    return nonzero[0], -1 if gravity[nonzero[0]] > 0 else 1
