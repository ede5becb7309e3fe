"""The equations of motion at a configuration with every value known, in floats.

The Newton-Euler and composite-rigid-body recursions of
robotspec.dynamics.newton_euler run on complex-step numbers (value and gradient in
q): D and dD/dq in one pass, then the Christoffel symbols c_ijk = 1/2 (dD_kj/dq_i +
dD_ki/dq_j - dD_ij/dq_k) (Spong eq. 7.61), C_kj = sum_i c_ijk qd_i, g from the
recursion with qd = qdd = 0, tau from the recursion itself.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.compile.pointwise import (ZERO_TOLERANCE, chain_kernel, chain_state, cleaned, coordinates_vector,
                                        numeric_offset, point_jacobian_at, sympy_values)
from robotspec.dynamics.joint_frames import base_gravity, joint_frames, numeric_geometry
from robotspec.dynamics.newton_euler import crba, friction_force, rnea
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec
from robotspec.spec.model import Friction

STEP = 1e-30
"""The complex step h (q + i h e_k): its error is O(h^2) relative, far below rounding."""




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
    """The builder interface of robotspec.dynamics.newton_euler on plain floats (``sign`` and ``tanh``
    for joint friction: sign(0) = 0, as sympy's)."""

    let = staticmethod(lambda x: x)
    cos = staticmethod(math.cos)
    sin = staticmethod(math.sin)
    sign = staticmethod(lambda x: float(np.sign(x)))
    tanh = staticmethod(math.tanh)
    is_number = staticmethod(lambda x: True)


@dataclass(frozen=True)
class NumericDynamics:
    """D qdd + C qd + g + sum(terms) = tau at one configuration, in floats.

    ``christoffel[i, j, k]`` is c_ijk (0-based; rounding noise set to 0);
    ``C`` is None without velocities, ``tau`` None without velocities and
    accelerations; ``motor_inertia`` the motors' part of D (None without motors);
    ``terms`` holds ``damping`` when a joint has damping and ``friction`` when one has friction (with
    velocities: B^T f(B qd), f_j the joint's fv v + fc sign(v) + f0, robotspec.spec.model.Friction);
    ``qd`` the velocities.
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


def has_springs(spec: RobotSpec) -> bool:
    """Whether the spec has springs (a potential besides gravity's)."""
    return bool(spec.springs) or any(link.spring is not None for link in spec.links)


def numeric_dynamics_supported(spec: RobotSpec) -> str | None:
    """Why the numeric route does not answer, or None: springs (their terms come from the
    potential) are left to the exact route."""
    return "springs" if has_springs(spec) else None


def numeric_dynamics(spec: RobotSpec, values: Mapping, at: Mapping, qd: Mapping | None = None,
                     qdd: Mapping | None = None) -> NumericDynamics:
    """The equations of motion at ``at`` (every value known) by the recursions on dual numbers.

    Raises RobotspecError (from robotspec.dynamics.joint_frames.joint_frames) when a joint
    value is not affine in the coordinates or a fixed DH entry moves.
    """
    n = spec.n
    exact = {symbol: value for symbol, value in sympy_values(values).items() if symbol not in set(spec.coordinates)}
    frames = joint_frames(spec)
    q = coordinates_vector(spec, {**values, **at})
    point = {**exact, **sympy_values(dict(zip(spec.coordinates, q)))}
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
    still = [replace(frame, motor=0.0, damping=0.0, friction=None) for frame in frames]
    g = B.T @ np.array(rnea(Floats, still, gravity, zero, zero), dtype=float)
    C = tau = rates = None
    terms: dict[str, np.ndarray] = {}
    if qd is not None:
        rates = coordinates_vector(spec, {**values, **qd})
        C = np.einsum("ijk,i->kj", c, rates)  # C_kj = sum_i c_ijk qd_i
        dampings = np.array([frame.damping for frame in frames])
        if dampings.any():
            terms["damping"] = B.T @ (dampings * (B @ rates))
        if any(frame.friction is not None for frame in frames):
            terms["friction"] = B.T @ np.array([friction_force(Floats, frame, rate)
                                                for frame, rate in zip(frames, B @ rates)], dtype=float)
        if qdd is not None:
            accelerations = coordinates_vector(spec, {**values, **qdd})
            # rnea takes the coordinates' rates (each frame's joint rate is its rates . qd)
            tau = B.T @ np.array(rnea(Floats, frames, gravity, list(rates), list(accelerations)), dtype=float)
    return NumericDynamics(spec, cleaned(D), None if motor is None else cleaned(motor), c,
                           None if C is None else cleaned(C), cleaned(g),
                           {name: cleaned(vector) for name, vector in terms.items()},
                           None if tau is None else cleaned(tau), rates)


class NumericGravity:
    """g(q) = dV/dq = -sum_i m_i J_v(c_i)^T g0 over a batch of configurations, V = -sum_i m_i g0 . r_ci
    (Spong eq. 7.54, g0 the gravity in the world frame) and J_v(c_i) the linear rows of the geometric
    Jacobian of link i's centre of mass, on the pointwise kinematics (robotspec.compile.pointwise:
    link transforms composed in floats, Spong eq. 4.64 over the screws). A compiled kernel's call:
    ``gravity(q)`` for q (N, n) gives ``{"g": (N, n, 1)}``; ``inputs`` the coordinates, ``shapes``
    {"g": (n, 1)}. Every value of the kinematics, masses, centres of mass and gravity must be known;
    springs (their potential) are not in it.
    """

    def __init__(self, spec: RobotSpec, values: Mapping):
        self.spec, self.chain = spec, chain_kernel(spec, values)
        self.gravity = np.array(numeric_offset(spec.gravity, values))
        self.bodies = tuple((link.index, mass, numeric_offset(link.com, values)) for link in spec.links
                            for mass in numeric_offset([link.mass], values) if mass != 0)
        self.inputs, self.shapes = tuple(spec.coordinates), {"g": (spec.n, 1)}

    def __call__(self, q) -> dict[str, np.ndarray]:
        state = chain_state(self.chain, q)
        g = np.zeros((len(state.base), self.spec.n))
        for index, mass, com in self.bodies:
            _, jacobian = point_jacobian_at(self.chain, state, index, index, com)
            g -= mass * np.einsum("brk,r->bk", jacobian[:, :3, :], self.gravity)
        return {"g": g[:, :, None]}


def _numeric_frame(frame, point: Mapping):
    """A joint frame with every entry a float at the coordinates ``point``
    (robotspec.dynamics.joint_frames.numeric_geometry, then the inertial entries and friction)."""
    def number(e):
        return float(sympy.N(as_sympy(e).xreplace(point), 17))

    friction = frame.friction
    if friction is not None:
        friction = Friction(*(None if x is None else number(x) for x in
                              (friction.viscous, friction.coulomb, friction.offset, friction.smooth)))
    return replace(numeric_geometry(frame, point), body=tuple(number(e) for e in frame.body),
                   motor=number(frame.motor), damping=number(frame.damping), friction=friction)


def _stepped(frame, rates: np.ndarray):
    """The frame with its joint value an array over k: value + i h d(value)/dq_k."""
    value = frame.joint_value + 1j * STEP * rates
    return replace(frame, theta=value) if not frame.prismatic else replace(frame, d=value)
