"""Questions at a configuration with every value known, answered with numbers.

A configuration whose coordinates and parameters all have values asks for
numbers, and the exact route (products of symbolic 4 x 4 matrices, the
Euler-Lagrange polynomials) grows steeply with the chain. This module answers
the same questions from the same definitions, evaluated numerically:

- kinematics from the kinematic model's link transforms
  (robotspec.kinematics.model.link_transform: DH rows and general joints) with the
  parameters' values substituted: every A_i and its partial derivatives
  dA_i/dq_k are compiled into one kernel (robotspec.codegen.numeric, the straight-line
  programs of codegen), evaluated at q, and composed along the link tree in floats,
  H_0^i = base H_0^parent(i) A_i, with the forward-mode chain rule
  dH_0^i/dq_k = dH_0^parent/dq_k A_i + H_0^parent dA_i/dq_k;
- the geometric Jacobian (world frame) by its definition: J_v = dp/dq for the
  point p, and the angular rows from [omega]_x = Rdot R^T, i.e. column k is
  the axial vector of (dR/dq_k) R^T of the body's frame (Spong eqs. 4.27, 4.64);
  so any joint whose link transform the kinematics module builds works;
- the dynamics by the Newton-Euler and composite-rigid-body recursions of
  robotspec.dynamics.newton_euler run on dual numbers (value and gradient in q): D and
  dD/dq in one pass, then the Christoffel symbols c_ijk = 1/2 (dD_kj/dq_i +
  dD_ki/dq_j - dD_ij/dq_k) (Spong eq. 7.61), C_kj = sum_i c_ijk qd_i, g from the
  recursion with qd = qdd = 0, tau from the recursion itself.

Results are floats; the commands print them through the same renderers as the
exact results.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.codegen.numeric import Kernel, compile_kernel
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec

STEP = 1e-30
"""The complex step h (q + i h e_k): its error is O(h^2) relative, far below rounding."""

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


def _coordinates_vector(spec: RobotSpec, at: Mapping) -> np.ndarray:
    """The coordinates' values in order; values written with parameters (12*inch) take theirs."""
    numbers = _sympy_values({s: v for s, v in at.items() if s not in set(spec.coordinates)})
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

    ``kernel`` gives A<i> (4 x 4) for every link, ``base`` and ``tool``; the
    partials dA_i/dq_k come from evaluating it at q + i h e_k (complex step),
    or, when a transform holds atan2 of the coordinates (not analytic in numpy),
    from compiled symbolic partials dA<i>_<k> (``symbolic_partials``).
    """

    spec: RobotSpec
    kernel: Kernel
    depends: tuple[tuple[int, ...], ...]
    symbolic_partials: bool


def chain_kernel(spec: RobotSpec, values: Mapping) -> ChainKernel:
    """Compile every link transform (robotspec.kinematics.model.link_transform)."""
    from robotspec.kinematics.model import link_transform

    coordinates = list(spec.coordinates)
    values = _sympy_values({symbol: value for symbol, value in values.items() if symbol not in set(coordinates)})
    matrices: dict[str, sympy.Matrix] = {"base": sympy.Matrix(spec.base).xreplace(values),
                                         "tool": sympy.Matrix(spec.tool).xreplace(values)}
    depends = []
    for link in spec.links:
        A = sympy.Matrix(link_transform(spec, link, values))
        matrices[f"A{link.index}"] = A
        moving = A.free_symbols
        depends.append(tuple(k for k, q in enumerate(coordinates) if q in moving))
    symbolic = any(atan.has(*coordinates) for A in list(matrices.values()) for atan in A.atoms(sympy.atan2))
    if symbolic:
        for link, moving in zip(spec.links, depends):
            for k in moving:
                matrices[f"dA{link.index}_{k}"] = matrices[f"A{link.index}"].applyfunc(
                    lambda entry, q=coordinates[k]: entry.diff(q))
    return ChainKernel(spec, compile_kernel(matrices, coordinates, values), tuple(depends), symbolic)


@dataclass(frozen=True)
class ChainState:
    """Every link transform, frame and frame partial at a batch of configurations.

    ``transforms[i-1]`` and ``frames[i-1]`` are (N, 4, 4): A_i and H_0^i (base
    included); ``partials[i-1]`` is (N, n, 4, 4): dH_0^i/dq_k; ``end_effector``
    and ``end_partials`` the same for H_0^n times the tool.
    """

    transforms: tuple[np.ndarray, ...]
    frames: tuple[np.ndarray, ...]
    partials: tuple[np.ndarray, ...]
    base: np.ndarray
    end_effector: np.ndarray
    end_partials: np.ndarray

    def frame(self, index: int) -> np.ndarray:
        """H_0^index; index 0 is the base."""
        return self.base if index == 0 else self.frames[index - 1]


def chain_state(chain: ChainKernel, q) -> ChainState:
    """Frames and their partials at the configurations ``q`` ((N, n) or (n,))."""
    spec = chain.spec
    q = np.atleast_2d(np.asarray(q, dtype=float))
    N, n = q.shape[0], spec.n
    if chain.symbolic_partials:
        out = chain.kernel(q)

        def partial(link, k):
            return out[f"dA{link.index}_{k}"]
    else:  # rows q, then q + i h e_k for every k, per configuration
        stepped = q[:, None, :] + 1j * STEP * np.eye(n)[None]
        rows = np.concatenate([q[:, None, :].astype(complex), stepped], axis=1).reshape(N * (n + 1), n)
        raw = chain.kernel(rows)
        out = {name: value.reshape(N, n + 1, *value.shape[1:])[:, 0].real for name, value in raw.items()}

        def partial(link, k):
            return raw[f"A{link.index}"].reshape(N, n + 1, 4, 4)[:, k + 1].imag / STEP
    base = out["base"]
    frames: dict[int, np.ndarray] = {0: base}
    partials: dict[int, np.ndarray] = {0: np.zeros((N, n, 4, 4))}
    for link in spec.links:  # parents come before children in a spec's link order
        A = out[f"A{link.index}"]
        dA = np.zeros((N, n, 4, 4))
        for k in chain.depends[link.index - 1]:
            dA[:, k] = partial(link, k)
        parent, dparent = frames[link.parent], partials[link.parent]
        frames[link.index] = parent @ A
        partials[link.index] = dparent @ A[:, None] + parent[:, None] @ dA
    tool = out["tool"]
    end = spec.end_effector
    return ChainState(tuple(out[f"A{link.index}"] for link in spec.links),
                      tuple(frames[link.index] for link in spec.links),
                      tuple(partials[link.index] for link in spec.links),
                      base, frames[end] @ tool, partials[end] @ tool[:, None])


def point_jacobian_at(chain: ChainKernel, state: ChainState, anchor: int, body: int, offset) -> tuple:
    """(p (N, 3), J (N, 6, n)): the point ``offset`` of frame ``anchor``, the angular velocity of ``body``.

    J_v[:, k] = dH_anchor/dq_k [offset; 1]; J_w[:, k] = axial((dR_body/dq_k) R_body^T).
    """
    point = np.append(np.asarray(offset, dtype=float), 1.0)
    H, dH = state.frame(anchor), _partial(state, anchor)
    R, dR = state.frame(body)[:, :3, :3], _partial(state, body)[:, :, :3, :3]
    position = (H @ point)[:, :3]
    linear = (dH @ point)[:, :, :3]                       # (N, n, 3)
    W = dR @ np.swapaxes(R, -1, -2)[:, None]               # (N, n, 3, 3), skew
    angular = np.stack([(W[..., 2, 1] - W[..., 1, 2]) / 2, (W[..., 0, 2] - W[..., 2, 0]) / 2,
                        (W[..., 1, 0] - W[..., 0, 1]) / 2], axis=-1)
    return position, np.swapaxes(np.concatenate([linear, angular], axis=-1), -1, -2)


def _partial(state: ChainState, index: int) -> np.ndarray:
    if index == 0:
        N, n = state.partials[0].shape[:2] if state.partials else (state.base.shape[0], 0)
        return np.zeros((N, n, 4, 4))
    return state.partials[index - 1]


def numeric_offset(offset: Sequence, values: Mapping) -> list[float]:
    """A reference point's offset (expressions of the parameters) as floats."""
    values = _sympy_values(values)
    return [float(sympy.N(as_sympy(x).xreplace(values), 17)) for x in offset]


def _sympy_values(values: Mapping) -> dict:
    """{symbol: sympy number}: floats as 17-digit Floats, expressions (pi/2) kept exact."""
    return {symbol: sympy.Float(v, 17) if isinstance(v, float) else as_sympy(v) for symbol, v in values.items()}


# ----------------------------------------------------------------------------
# dynamics


class ComplexStep:
    """The builder interface of robotspec.dynamics.newton_euler (let, cos, sin, is_number) on numpy arrays.

    Each number is an array over the coordinates k: its value at q + i h e_k
    (complex-step differentiation, Squire & Trapp 1998), so that Re is the value
    and Im / h the derivative by q_k, exact to rounding for the analytic
    operations of the recursions (no difference quotient, no cancellation).
    """

    let = staticmethod(lambda x: x)
    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    is_number = staticmethod(lambda x: True)


class Floats:
    """The builder interface of robotspec.dynamics.newton_euler on plain floats."""

    let = staticmethod(lambda x: x)
    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    is_number = staticmethod(lambda x: True)


@dataclass(frozen=True)
class NumericDynamics:
    """D qdd + C qd + g + sum(terms) = tau at one configuration, in floats.

    ``christoffel[i, j, k]`` is c_ijk (0-based; rounding noise set to 0);
    ``C`` is None without velocities, ``tau`` None without velocities and
    accelerations; ``motor_inertia`` the motors' part of D (None without motors);
    ``terms`` holds ``damping`` when a joint has damping (with velocities); ``qd`` the velocities.
    """

    spec: RobotSpec
    D: np.ndarray
    motor_inertia: np.ndarray | None
    christoffel: np.ndarray

    def nonzero_christoffel(self) -> list[tuple[int, int, int, float]]:
        """(i, j, k, c_ijk) for i <= j and c_ijk != 0, 0-based, ordered by k, i, j."""
        k, i, j = np.nonzero(np.transpose(self.christoffel, (2, 0, 1)))
        keep = i <= j
        k, i, j = k[keep], i[keep], j[keep]
        return list(zip(i.tolist(), j.tolist(), k.tolist(), self.christoffel[i, j, k].tolist()))
    C: np.ndarray | None
    gravity: np.ndarray
    terms: Mapping[str, np.ndarray]
    tau: np.ndarray | None
    qd: np.ndarray | None


def numeric_dynamics_supported(spec: RobotSpec) -> str | None:
    """Why the numeric route does not answer, or None: springs (their terms come from the
    potential) and friction (a named term of its own) are left to the exact route."""
    if spec.springs or any(link.spring is not None for link in spec.links):
        return "springs"
    if any(getattr(link, "friction", None) is not None for link in spec.links):
        return "friction"
    return None


def numeric_dynamics(spec: RobotSpec, values: Mapping, at: Mapping, qd: Mapping | None = None,
                     qdd: Mapping | None = None) -> NumericDynamics:
    """The equations of motion at ``at`` (every value known) by the recursions on dual numbers.

    Raises RobotspecError (from robotspec.dynamics.newton_euler.joint_frames) when a joint
    value is not affine in the coordinates or a fixed DH entry moves.
    """
    from robotspec.dynamics.newton_euler import base_gravity, crba, joint_frames, rnea

    n = spec.n
    exact = {symbol: value for symbol, value in _sympy_values(values).items() if symbol not in set(spec.coordinates)}
    frames = joint_frames(spec)
    q = _coordinates_vector(spec, {**values, **at})
    point = {**exact, **_sympy_values(dict(zip(spec.coordinates, q)))}
    frames = [_numeric_frame(frame, point) for frame in frames]
    gravity = [float(x) for x in base_gravity(spec, exact)]
    B = np.array([frame.rates for frame in frames])  # joint rates = B qd
    stepped = [_stepped(frame, B[index]) for index, frame in enumerate(frames)]
    joint_M = crba(ComplexStep, stepped)
    full = np.array([[np.broadcast_to(np.asarray(x, dtype=complex), (n,)) for x in row] for row in joint_M])
    D = B.T @ full[:, :, 0].real @ B
    dD = np.tensordot(np.tensordot(B, full.imag / STEP, axes=([0], [0])), B, axes=([1], [0]))
    dD = np.transpose(dD, (0, 2, 1))  # dD[r, l, i] = dD_rl/dq_i
    motors = np.array([frame.motor for frame in frames])
    motor = B.T @ np.diag(motors) @ B if motors.any() else None
    # c[i, j, k] = 1/2 (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k), dD[r, l, i] = dD_rl/dq_i
    c = 0.5 * (np.transpose(dD, (2, 1, 0)) + np.transpose(dD, (1, 2, 0)) - dD)
    tolerance = ZERO_TOLERANCE * max(1.0, float(np.max(np.abs(dD), initial=0.0)))
    c[np.abs(c) <= tolerance] = 0.0
    c = c + 0.0
    zero = [0.0] * len(frames)
    still = [replace(frame, motor=0.0, damping=0.0) for frame in frames]
    g = B.T @ np.array(rnea(Floats, still, gravity, zero, zero), dtype=float)
    C = tau = rates = None
    terms: dict[str, np.ndarray] = {}
    if qd is not None:
        rates = _coordinates_vector(spec, {**values, **qd})
        C = np.einsum("ijk,i->kj", c, rates)  # C_kj = sum_i c_ijk qd_i
        dampings = np.array([frame.damping for frame in frames])
        if dampings.any():
            terms["damping"] = B.T @ (dampings * (B @ rates))
        if qdd is not None:
            accelerations = _coordinates_vector(spec, {**values, **qdd})
            joint_qd, joint_qdd = list(B @ rates), list(B @ accelerations)
            tau = B.T @ np.array(rnea(Floats, frames, gravity, joint_qd, joint_qdd), dtype=float)
    return NumericDynamics(spec, cleaned(D), None if motor is None else cleaned(motor), c,
                           None if C is None else cleaned(C), cleaned(g),
                           {name: cleaned(vector) for name, vector in terms.items()},
                           None if tau is None else cleaned(tau), rates)


def _numeric_frame(frame, point: Mapping):
    """A joint frame with every entry a float at the coordinates ``point``."""
    def number(e):
        return float(sympy.N(as_sympy(e).xreplace(point), 17))

    return replace(frame, alpha=number(frame.alpha), a=number(frame.a), theta=number(frame.theta),
                   d=number(frame.d), rates=tuple(number(r) for r in frame.rates),
                   body=tuple(number(e) for e in frame.body), motor=number(frame.motor),
                   damping=number(frame.damping))


def _stepped(frame, rates: np.ndarray):
    """The frame with its joint value an array over k: value + i h d(value)/dq_k."""
    value = frame.joint_value + 1j * STEP * rates
    return replace(frame, theta=value) if not frame.prismatic else replace(frame, d=value)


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
    state = chain_state(chain, _coordinates_vector(spec, {**values, **at}))
    return ForwardKinematics(spec, tuple(float_matrix(A[0]) for A in state.transforms),
                             tuple(float_matrix(H[0]) for H in state.frames), float_matrix(state.end_effector[0]))
