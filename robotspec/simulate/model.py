"""The compiled equations a simulation steps: forward dynamics, energy and the Lagrangian's gradient.

One state kernel (robotspec.compile.native) of (q, qd, tau) gives qdd by LTDL of D
(robotspec.dynamics.forward.ltdl_program), the pivots of D, D itself and the potential
V(q) (gravity and springs, robotspec.dynamics.forward.potential_program), so the energy
E = 1/2 qd^T D qd + V of every step costs no second evaluation. The variational
integrator adds a kernel of (q, v): dL/dq of L = 1/2 v^T D(q) v - V(q) by forward-mode
differentiation of the same program (robotspec.compile.straightline.with_partials), and D.
Damping and friction are evaluated here in floats from the joint frames (the same
Friction.force as the recursions) to book the work they dissipate.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
import sympy

from robotspec.compile.native import ScalarKernel, cached_scalar
from robotspec.compile.straightline import Program, with_partials
from robotspec.dynamics.forward import PIVOT_TOLERANCE, check_pivots, ltdl_program, potential_program, torque_symbols
from robotspec.dynamics.joint_frames import joint_frames, velocity_symbols
from robotspec.dynamics.programs import dynamics_program
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import Friction, RobotSpec


def _float(value) -> float:
    try:
        return float(value)
    except TypeError:
        raise RobotspecError(f"no numeric value for {', '.join(sorted(s.name for s in as_sympy(value).free_symbols))}; "
                             "give each a value (--set NAME=VALUE)") from None


@dataclass(frozen=True)
class Dissipation:
    """Damping and friction in floats: B (joint rates = B qd), per joint b_j and Friction."""

    B: np.ndarray
    damping: np.ndarray
    friction: tuple

    @cached_property
    def present(self) -> bool:
        return bool(self.damping.any()) or any(f is not None for f in self.friction)

    def forces(self, qd: np.ndarray) -> np.ndarray:
        """B^T (b_j rate_j + friction_j(rate_j)): the generalized dissipative force (left-hand side)."""
        rates = self.B @ qd
        joint = self.damping * rates
        for j, friction in enumerate(self.friction):
            if friction is not None:
                joint[j] += friction.force(float(rates[j]), lambda x: float((x > 0) - (x < 0)), math.tanh)
        return self.B.T @ joint


def _dissipation(spec: RobotSpec, values: Mapping) -> Dissipation:
    """The damping and friction of the joint frames in floats (none without any in the spec: the joint
    frames are not derived then)."""
    n = spec.n
    if all((link.damping is None or as_sympy(link.damping).xreplace(dict(values)) == 0) and link.friction is None
           for link in spec.links):
        return Dissipation(np.zeros((0, n)), np.zeros(0), ())
    frames = joint_frames(spec, values)
    return Dissipation(
        np.array([[_float(r) for r in f.rates] for f in frames], dtype=float).reshape(len(frames), n),
        np.array([_float(f.damping) for f in frames]),
        tuple(None if f.friction is None else Friction(*(None if x is None else _float(x) for x in
              (f.friction.viscous, f.friction.coulomb, f.friction.offset, f.friction.smooth)))
              for f in frames))


class SimulationModel:
    """The kernels of one spec with every parameter known (``values``); ``key`` names the spec and the
    values (for the kernel cache)."""

    def __init__(self, spec: RobotSpec, values: Mapping, native: bool = True):
        self.spec, self.values, self.native = spec, dict(values), native
        n = spec.n
        self.n = n
        qd, tau = velocity_symbols(spec), torque_symbols(spec)
        self.key = json.dumps([spec.content_hash, sorted((str(k), sympy.srepr(v)) for k, v in self.values.items())])

        def dynamics():
            program = ltdl_program(spec, values, also=("g",))
            potential = potential_program(spec, values)
            self._program = Program(program.assignments + potential.assignments,
                                    {**program.outputs, **potential.outputs})
            return self._program, ["fd", "pivots", "M", "V"], (*spec.coordinates, *qd, *tau), values

        def gravity():
            program = self._program if hasattr(self, "_program") else ltdl_program(spec, values, also=("g",))
            return program, ["g"], spec.coordinates, values
        self.state = cached_scalar(self.key + " state", dynamics, native)
        self.gravity_kernel = cached_scalar(self.key + " gravity", gravity, native)
        slices = self.state.offsets()
        self._fd, self._pivots, self._M = slices["fd"], slices["pivots"], slices["M"]
        self._V, self._size = slices["V"].start, slices["V"].stop
        self._pivot_floor = 0.0  # set from D at the start (set_scale); a pivot at or below it is D singular
        self.dissipation = _dissipation(spec, values)

    def evaluate(self, q, qd, tau, where: Callable[[], str]):
        """(qdd, D, V) at one state; a located RobotspecError (``where()`` says when) when D is not
        positive definite there or the state is not finite."""
        try:
            out = self.state(np.concatenate([q, qd, tau]))
        except (ZeroDivisionError, OverflowError, ValueError):
            out = np.full(self._size, np.nan)
        if not out[self._pivots].min() > self._pivot_floor or not np.isfinite(out[self._fd]).all():
            self._fail(out, where())
        return out[self._fd], out[self._M].reshape(self.n, self.n), float(out[self._V])

    def _fail(self, out, where: str):
        D = out[self._M].reshape(self.n, self.n)
        diagonal = np.nan_to_num(np.diag(D), nan=0.0)
        check_pivots(self.spec, np.nan_to_num(out[self._pivots], nan=0.0), diagonal, where)
        raise RobotspecError(f"the state is not finite {where}: the integration diverged; reduce --dt")

    def set_scale(self, q) -> None:
        """The pivot floor PIVOT_TOLERANCE max(1, max |D_ii(q)|) from D at ``q`` (the start)."""
        out = self.state(np.concatenate([q, np.zeros(2 * self.n)]))
        diagonal = np.nan_to_num(np.diag(out[self._M].reshape(self.n, self.n)), nan=0.0)
        self._pivot_floor = PIVOT_TOLERANCE * max(1.0, float(np.max(np.abs(diagonal))))

    @property
    def pivot_floor(self) -> float:
        """A pivot of D at or below this is D singular (set_scale)."""
        return self._pivot_floor

    def gravity(self, q) -> np.ndarray:
        return self.gravity_kernel(q)

    @cached_property
    def lagrangian(self) -> ScalarKernel:
        """(dL/dq, D) of (q, v), L = 1/2 v^T D(q) v - V(q) (the symplectic integrators')."""
        return cached_scalar(self.key + " lagrangian", self._lagrangian_program, self.native)

    def _lagrangian_program(self):
        spec, values = self.spec, self.values
        v = velocity_symbols(spec)
        mass = dynamics_program(spec, values, ("M",))
        potential = potential_program(spec, values)
        D = mass.outputs["M"]
        kinetic = sum((v[i] * D[i, j] * v[j] for i in range(self.n) for j in range(self.n)), sympy.Integer(0)) / 2
        program = Program(mass.assignments + potential.assignments,
                          {"L": sympy.ImmutableMatrix([[kinetic - potential.outputs["V"][0, 0]]]), "M": D})
        extended, partials = with_partials(program, "L", spec.coordinates, "dl")
        program = replace(extended, outputs={"dLdq": sympy.ImmutableMatrix([p[0, 0] for p in partials]), "M": D})
        return program, ["dLdq", "M"], (*spec.coordinates, *v), values
