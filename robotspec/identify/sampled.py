"""The regressor of a numeric robot in floats, and its base parameters from the numeric rank.

Y(q, qd, qdd) at N samples at once: the Newton-Euler recursion of
robotspec.dynamics.newton_euler (:func:`~robotspec.dynamics.newton_euler.rnea`) run
on numpy arrays, every kinematic quantity an array over the samples (N, 1) and
every body entry a one-hot row over the joint-frame slots (1, S) (ten per joint
frame, then each joint's Ia, fv, fc, f0), so that one pass gives the columns of
all slots, tau_joint (N, S) per joint; the generalized forces are B^T tau as in
the recursion. A standard parameter's column is then sum_k Y_slot[:, k] T[k, m]
with T the carry of the link's own frame into its joint frame
(robotspec.identify.regressor.spec_frame_bodies, numbers here).

Base parameters (Gautier, "Numerical calculation of the base inertial parameters
of robots", J. Robotic Systems 8(4), 1991; Khalil & Dombre sec. 14.5.4): W, Y
stacked over random samples, columns scaled to unit norm; the QR decomposition
W = Q R in the parameters' order marks column j independent when |R_jj| > 1e-8
max |R_kk| (columns of norm below 1e-10 of the largest are zero: parameters
without effect). With W_1 the independent columns and W_2 = W_1 K the others,
tau = W_1 (beta_1 + K beta_2): the base parameters are beta_b = beta_1 + K beta_2
and Yb is Y's independent columns.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.compile.numeric import compile_kernel
from robotspec.dynamics.joint_frames import INERTIAL_NAMES, base_gravity, fixed_entries, joint_frames
from robotspec.dynamics.newton_euler import generalized_forces, rnea
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec
from robotspec.identify.regressor import DRIVE_NAMES, StandardParameter, spec_frame_bodies

CHUNK = 4096
"""Samples evaluated together: memory about CHUNK x slots x 8 bytes per intermediate."""
ZERO_COLUMN = 1e-10
INDEPENDENT = 1e-8


class Samples1D(np.ndarray):
    """An array over samples or slots whose ``x == 0`` (the recursions' zero test) is true when all entries are 0."""

    def __eq__(self, other):
        return bool(np.all(np.asarray(self) == other))

    __hash__ = None


class Arrays:
    """The builder interface of robotspec.dynamics.newton_euler on numpy arrays (broadcasting)."""

    let = staticmethod(lambda x: x)
    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    sign = staticmethod(np.sign)
    tanh = staticmethod(np.tanh)
    is_number = staticmethod(lambda x: True)


def _number(x) -> float:
    value = as_sympy(x)
    if not value.is_number:
        raise RobotspecError(f"the numeric regressor needs every parameter's value; {value} has none "
                             "(give it with --set NAME=VALUE)")
    return float(value)


@dataclass(frozen=True)
class SampledRegressor:
    """Y (and the columns ``base`` of it, Yb) at sample rows [q, qd, qdd], in floats (module docstring)."""

    spec: RobotSpec
    standard: tuple[StandardParameter, ...]
    frames: tuple
    geometry: object  # Kernel of the frames' alpha, a, theta, d and fixed entries over the coordinates
    gravity: tuple[float, ...]
    slots: tuple[tuple[int, str], ...]
    carry: np.ndarray  # (S, p): standard parameters to slots
    base: tuple[int, ...] | None = None

    @classmethod
    def of(cls, spec: RobotSpec, standard: Sequence[StandardParameter], values: Mapping) -> "SampledRegressor":
        frames = joint_frames(spec, values)
        entries = [e for f in frames for e in (f.alpha, f.a, f.theta, f.d, *fixed_entries(f))]
        geometry = compile_kernel({"entries": sympy.Matrix([[as_sympy(e) for e in entries] or [0]])},
                                  list(spec.coordinates), values)
        gravity = tuple(_number(g) for g in base_gravity(spec, values))
        numeric = []
        for f in frames:
            friction = f.friction
            if friction is not None and friction.smooth is not None:
                friction = replace(friction, smooth=_number(friction.smooth))
            numeric.append(replace(f, rates=tuple(_number(r) for r in f.rates), friction=friction))
        present = {(p.link, p.kind) for p in standard if p.kind in DRIVE_NAMES}
        slots = [(f.index, kind) for f in frames for kind in INERTIAL_NAMES]
        slots += [(f.index, kind) for f in frames for kind in DRIVE_NAMES if (f.index, kind) in present]
        where = {slot: k for k, slot in enumerate(slots)}
        carry = np.zeros((len(slots), len(standard)))
        bodies = spec_frame_bodies(spec, standard, values, frames)
        for m, p in enumerate(standard):
            if p.kind in DRIVE_NAMES:
                carry[where[p.link, p.kind], m] = 1.0
                continue
            for k, kind in enumerate(INERTIAL_NAMES):
                coefficient = bodies[p.link][k].coefficient(p.symbol)
                if coefficient != 0:
                    carry[where[p.link, kind], m] = _number(coefficient)
        return cls(spec, tuple(standard), tuple(numeric), geometry, gravity, tuple(slots), carry)

    def slot_columns(self, rows: np.ndarray) -> np.ndarray:
        """(N, n, S): the generalized forces of each slot at the rows [q, qd, qdd] (N, 3n)."""
        n = self.spec.n
        rows = np.asarray(rows, dtype=float).reshape(-1, 3 * n)
        out = np.empty((len(rows), n, len(self.slots)))
        with np.errstate(over="ignore", invalid="ignore"):  # too large inputs give inf/nan, refused by the caller
            for start in range(0, len(rows), CHUNK):
                out[start:start + CHUNK] = self._chunk(rows[start:start + CHUNK])
        return out

    def _chunk(self, rows: np.ndarray) -> np.ndarray:
        n, count, S = self.spec.n, len(rows), len(self.slots)
        values = self.geometry(rows[:, :n])["entries"].reshape(count, -1)
        qd = [rows[:, n + k:n + k + 1].view(Samples1D) for k in range(n)]
        qdd = [rows[:, 2 * n + k:2 * n + k + 1].view(Samples1D) for k in range(n)]
        unit = np.eye(S)
        where = {slot: k for k, slot in enumerate(self.slots)}

        def one_hot(slot):
            k = where.get(slot)
            return 0 if k is None else unit[k][None, :].view(Samples1D)

        frames, at = [], 0
        for f in self.frames:
            alpha, a, theta, d = (values[:, at + i:at + i + 1].view(Samples1D) for i in range(4))
            at += 4
            fixed = None
            if f.fixed is not None:
                block = values[:, at:at + 12]
                fixed = (tuple(tuple(block[:, 3 * r + c:3 * r + c + 1].view(Samples1D) for c in range(3))
                               for r in range(3)), tuple(block[:, 9 + r:10 + r].view(Samples1D) for r in range(3)))
                at += 12
            frames.append(replace(f, alpha=alpha, a=a, theta=theta, d=d, fixed=fixed,
                                  body=tuple(one_hot((f.index, kind)) for kind in INERTIAL_NAMES),
                                  motor=one_hot((f.index, "Ia")), damping=one_hot((f.index, "fv")), friction=None))
        forces = rnea(Arrays, frames, self.gravity, qd, qdd)
        forces = [np.broadcast_to(np.asarray(x, dtype=float), (count, S)).copy() for x in forces]
        for j, f in enumerate(self.frames):
            for kind, basis_name in (("fc", "coulomb"), ("f0", "offset")):
                k = where.get((f.index, kind))
                if k is None:
                    continue
                rate = sum(r * v for r, v in zip(f.rates, (np.asarray(x)[:, 0] for x in qd)))
                basis = f.friction.basis(rate, np.sign, np.tanh)
                forces[j][:, k] = basis[basis_name]
        generalized = generalized_forces(Arrays, self.frames, forces)
        return np.stack([np.broadcast_to(np.asarray(x, dtype=float), (count, S)) for x in generalized], axis=1)

    def __call__(self, rows: np.ndarray, names: Sequence[str] = ("Y", "Yb")) -> dict[str, np.ndarray]:
        """{"Y": (N, n, p), "Yb": (N, n, b)} for the ``names`` asked (Yb once the base columns are known)."""
        slots = self.slot_columns(rows)
        out = {}
        if "Y" in names:
            out["Y"] = slots @ self.carry
        if "Yb" in names and self.base is not None:
            out["Yb"] = slots @ self.carry[:, list(self.base)]
        return out


@dataclass(frozen=True)
class NumericBase:
    """The independent columns of Y (in beta's order) and K with W_dependent = W_independent K."""

    independent: tuple[int, ...]
    dependent: tuple[int, ...]
    zero: tuple[int, ...]
    K: np.ndarray  # (len(independent), len(dependent))
    samples: int


def random_rows(spec: RobotSpec, count: int, rng: np.random.Generator) -> np.ndarray:
    """Rows [q, qd, qdd]: q uniform in [-pi, pi], rates and accelerations in [-1, 1]."""
    n = spec.n
    return np.hstack([rng.uniform(-math.pi, math.pi, (count, n)), rng.uniform(-1, 1, (count, 2 * n))])


def numeric_base(regressor: SampledRegressor, seed: int = 0) -> NumericBase:
    """The base parameters from the rank of Y stacked over random samples (module docstring)."""
    spec, p = regressor.spec, len(regressor.standard)
    rng = np.random.default_rng(seed)
    samples = sample_count(p, spec.n)
    return stacked_base(regressor(random_rows(spec, samples, rng))["Y"].reshape(samples * spec.n, p), samples)


def sample_count(parameters: int, rows: int) -> int:
    """Samples stacked for the rank: max(10, ceil(3 p / rows per sample) + 10)."""
    return max(10, math.ceil(3 * parameters / max(rows, 1)) + 10)


def stacked_base(W: np.ndarray, samples: int) -> NumericBase:
    """The base columns of the stack W (module docstring: unit-norm columns, QR in beta's order)."""
    p = W.shape[1]
    norms = np.linalg.norm(W, axis=0)
    scale = max(float(norms.max(initial=0.0)), 1e-300)
    nonzero = [j for j in range(p) if norms[j] > ZERO_COLUMN * scale]
    zero = tuple(j for j in range(p) if j not in nonzero)
    if not nonzero:
        return NumericBase((), (), zero, np.zeros((0, 0)), samples)
    scaled = W[:, nonzero] / norms[nonzero]
    R = np.linalg.qr(scaled, mode="r")
    diagonal = np.abs(np.diag(R))
    keep = diagonal > INDEPENDENT * float(diagonal.max())
    independent = tuple(j for j, k in zip(nonzero, keep) if k)
    dependent = tuple(j for j, k in zip(nonzero, keep) if not k)
    K = np.zeros((len(independent), len(dependent)))
    if dependent:
        K, *_ = np.linalg.lstsq(W[:, list(independent)], W[:, list(dependent)], rcond=None)
        K[np.abs(K) < 1e-12 * max(1.0, float(np.abs(K).max()))] = 0.0
    return NumericBase(independent, dependent, zero, K, samples)
