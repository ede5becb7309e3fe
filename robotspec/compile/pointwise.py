"""Questions at a configuration with every value known, answered with numbers.

A configuration whose coordinates and parameters all have values asks for
numbers, and the exact route (products of symbolic 4 x 4 matrices, the
Euler-Lagrange polynomials) grows steeply with the chain. This module answers
the same questions from the same definitions, evaluated numerically:

- kinematics from the kinematic model's link transforms
  (robotspec.kinematics.model.link_transform: DH rows and general joints) with the
  parameters' values substituted: every A_i, and every moving factor's screw site
  (robotspec.kinematics.model.ScrewSite: its rates d value/d q_k, local axis and point),
  compiled into one kernel (robotspec.compile.numeric, the straight-line programs of
  robotspec.compile), evaluated at q, and composed along the link tree in floats,
  H_0^i = base H_0^parent(i) A_i;
- the geometric Jacobian by the exact route's own formula (Spong eq. 4.64 over the
  factors): column k = sum over the chain's screws of [w x (p - o); w] d value/d q_k
  (robotspec.kinematics.model.twist_column), here on arrays over a batch;
- the dynamics in floats are robotspec.dynamics.numeric's, on these values.

Results are floats; the commands print them through the same renderers as the
exact results.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
import sympy

from robotspec.compile.numeric import Kernel, compile_kernel
from robotspec.kinematics.model import ScrewSite, factor_sites, link_transform, twist_column
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec

ZERO_TOLERANCE = 1e-13
"""Entries below this, relative to the largest entry of their matrix (at least 1), are rounding noise."""


# ----------------------------------------------------------------------------
# values


def known_values(spec: RobotSpec, values: Mapping, at: Mapping | None = None, dynamics: bool = False) -> dict | None:
    """{symbol: float} for the parameters in ``values`` and the coordinates in ``at``, or None
    when some symbol of the spec's rows, base and tool (with ``dynamics`` also of the gravity,
    masses, centres of mass, inertias, motors and damping) has no value."""
    numbers: dict = {}
    for symbol, value in values.items():
        value = as_sympy(value)
        if value.free_symbols:
            return None
        numbers[symbol] = value
    if at is not None:
        for symbol, value in at.items():
            value = as_sympy(value).xreplace(numbers)
            if value.free_symbols:
                return None
            numbers[symbol] = value
    entries = [*spec.base, *spec.tool]
    for link in spec.links:
        entries += [link.a, link.alpha, link.d, link.theta]
        entries += [*link.origin] if link.origin is not None else []
        entries += [*link.axis, link.value] if link.axis is not None else []
        if dynamics:
            entries += [link.mass, *link.com, *link.inertia, link.damping or 0]
            entries += [link.motor.inertia, link.motor.gear_ratio] if link.motor else []
    entries += list(spec.gravity) if dynamics else []
    free = set().union(*(as_sympy(entry).free_symbols for entry in entries))
    needed = set(spec.coordinates) if at is not None else set()
    if (free - set(spec.coordinates)) - set(numbers) or needed - set(numbers):
        return None
    return {symbol: float(sympy.N(value, 17)) for symbol, value in numbers.items()}


def coordinates_vector(spec: RobotSpec, at: Mapping) -> np.ndarray:
    """The coordinates' values in order; values written with parameters (12*inch) take theirs."""
    numbers = sympy_values({s: v for s, v in at.items() if s not in set(spec.coordinates)})
    return np.array([float(sympy.N(as_sympy(at[q]).xreplace(numbers), 17)) for q in spec.coordinates], dtype=float)


def cleaned(array: np.ndarray) -> np.ndarray:
    """``array`` with entries below ZERO_TOLERANCE (relative, per last two axes) set to 0 and -0 to 0."""
    array = np.array(array, dtype=float)
    scale = np.maximum(1.0, np.max(np.abs(array), axis=(-2, -1), keepdims=True)) if array.ndim >= 2 \
        else max(1.0, float(np.max(np.abs(array), initial=0.0)))
    array[np.abs(array) <= ZERO_TOLERANCE * scale] = 0.0
    return array + 0.0


# ----------------------------------------------------------------------------
# kinematics


@dataclass(frozen=True)
class ChainKernel:
    """The compiled link transforms of a spec with numbers for its parameters.

    ``kernel`` gives A<i> (4 x 4) for every link, ``base`` and ``tool``, and for every
    moving factor's :class:`robotspec.kinematics.model.ScrewSite` (``sites[i-1]`` for link
    i) its rates r<i>_<m> (1 x n) and, where the site needs them, its local axis u<i>_<m>
    and point t<i>_<m> (3 x 1); those free of the coordinates (most: a DH theta = q + offset
    has the rates e_k) are numbers in ``constants`` (1, rows, cols) instead.
    """

    spec: RobotSpec
    kernel: Kernel
    sites: tuple[tuple[ScrewSite, ...], ...]
    constants: Mapping[str, np.ndarray]


def chain_kernel(spec: RobotSpec, values: Mapping) -> ChainKernel:
    """Compile every link transform (robotspec.kinematics.model.link_transform) and screw site."""
    coordinates = list(spec.coordinates)
    values = sympy_values({symbol: value for symbol, value in values.items() if symbol not in set(coordinates)})
    matrices: dict[str, sympy.Matrix] = {"base": sympy.Matrix(spec.base).xreplace(values),
                                         "tool": sympy.Matrix(spec.tool).xreplace(values)}
    sites, constants = [], {}

    def put(name, matrix):
        if matrix.free_symbols & set(coordinates):
            matrices[name] = matrix
        else:
            constants[name] = np.array(sympy.N(matrix, 17).tolist(), dtype=float)[None]
    for link in spec.links:
        matrices[f"A{link.index}"] = sympy.Matrix(link_transform(spec, link, values))
        sites.append(factor_sites(spec, link))
        for m, site in enumerate(sites[-1]):
            put(f"r{link.index}_{m}", sympy.Matrix([site.rates]).xreplace(values))
            if site.column is None:
                put(f"u{link.index}_{m}", sympy.Matrix(site.local_axis).xreplace(values))
                put(f"t{link.index}_{m}", sympy.Matrix(site.local_point).xreplace(values))
    return ChainKernel(spec, compile_kernel(matrices, coordinates, values), tuple(sites),
                       MappingProxyType(constants))


@dataclass(frozen=True)
class ChainState:
    """Every link transform and frame at a batch of configurations, and the screw sites' numbers.

    ``transforms[i-1]`` and ``frames[i-1]`` are (N, 4, 4): A_i and H_0^i (base
    included); ``end_effector`` is H_0^n times the tool; ``sites`` holds the
    kernel's r/u/t arrays.
    """

    transforms: tuple[np.ndarray, ...]
    frames: tuple[np.ndarray, ...]
    base: np.ndarray
    end_effector: np.ndarray
    sites: Mapping[str, np.ndarray]

    def frame(self, index: int) -> np.ndarray:
        """H_0^index; index 0 is the base."""
        return self.base if index == 0 else self.frames[index - 1]


def chain_state(chain: ChainKernel, q) -> ChainState:
    """Frames at the configurations ``q`` ((N, n) or (n,))."""
    spec = chain.spec
    q = np.atleast_2d(np.asarray(q, dtype=float))
    out = chain.kernel(q)
    frames: dict[int, np.ndarray] = {0: out["base"]}
    for link in spec.links:  # parents come before children in a spec's link order
        frames[link.index] = frames[link.parent] @ out[f"A{link.index}"]
    sites = {**chain.constants, **{name: value for name, value in out.items() if name[0] in "rut"}}
    return ChainState(tuple(out[f"A{link.index}"] for link in spec.links),
                      tuple(frames[link.index] for link in spec.links),
                      out["base"], frames[spec.end_effector] @ out["tool"], MappingProxyType(sites))


def point_jacobian_at(chain: ChainKernel, state: ChainState, anchor: int, body: int, offset) -> tuple:
    """(p (N, 3), J (N, 6, n)): the point ``offset`` of frame ``anchor`` and the geometric Jacobian of
    p moving with link ``body``: column k = sum over the screws of ``body``'s chain of
    robotspec.kinematics.model.twist_column times d value/d q_k (the exact route's formula, here on
    arrays over the batch)."""
    point = np.append(np.asarray(offset, dtype=float), 1.0)
    position = (state.frame(anchor) @ point)[:, :3]
    p = [position[:, r] for r in range(3)]
    J = np.zeros((position.shape[0], 6, chain.spec.n))
    for link in chain.spec.chain(body):
        for m, site in enumerate(chain.sites[link.index - 1]):
            h = state.frame(site.frame)
            local = () if site.column is not None else \
                tuple(state.sites[f"{key}{link.index}_{m}"][:, :, 0].T for key in "ut")
            axis, origin = site.line(lambda r, c, h=h: h[:, r, c], *local)
            column = np.stack(np.broadcast_arrays(*twist_column(site.kind, axis, origin, p)), axis=-1)   # (N, 6)
            rates = state.sites[f"r{link.index}_{m}"][:, 0, :]                                   # (N or 1, n)
            J += column[:, :, None] * rates[:, None, :]
    return position, J


def numeric_offset(offset: Sequence, values: Mapping) -> list[float]:
    """A reference point's offset (expressions of the parameters) as floats."""
    values = sympy_values(values)
    return [float(sympy.N(as_sympy(x).xreplace(values), 17)) for x in offset]


def sympy_values(values: Mapping) -> dict:
    """{symbol: sympy number}: floats as 17-digit Floats, expressions (pi/2) kept exact."""
    return {symbol: sympy.Float(v, 17) if isinstance(v, float) else as_sympy(v) for symbol, v in values.items()}


# ----------------------------------------------------------------------------
# results in the exact routes' shapes


def float_matrix(array: np.ndarray) -> sympy.ImmutableMatrix:
    """A float array as a sympy matrix of Floats (rounding noise cleaned), for the renderers."""
    array = cleaned(np.atleast_2d(array))
    return sympy.ImmutableMatrix(array.shape[0], array.shape[1],
                                 [sympy.Integer(0) if x == 0 else sympy.Float(x, 17) for x in array.ravel().tolist()])


def forward_kinematics_at(spec: RobotSpec, values: Mapping, at: Mapping):
    """robotspec.kinematics.forward.ForwardKinematics at ``at`` in floats (every value known)."""
    from robotspec.kinematics.forward import ForwardKinematics

    chain = chain_kernel(spec, values)
    state = chain_state(chain, coordinates_vector(spec, {**values, **at}))
    return ForwardKinematics(spec, tuple(float_matrix(A[0]) for A in state.transforms),
                             tuple(float_matrix(H[0]) for H in state.frames), float_matrix(state.end_effector[0]))
