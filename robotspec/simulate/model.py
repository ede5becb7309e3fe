"""The compiled equations a simulation steps: forward dynamics, energy and the Lagrangian's gradient.

One state kernel (robotspec.compile.native) of (q, qd, tau) gives qdd by LTDL of D
(robotspec.dynamics.forward.ltdl_program), the pivots of D, D itself and the potential
V(q) (gravity and springs, robotspec.dynamics.forward.potential_program), so the energy
E = 1/2 qd^T D qd + V of every step costs no second evaluation. The variational
integrator adds a kernel of (q, v): dL/dq of L = 1/2 v^T D(q) v - V(q) by forward-mode
differentiation of the same program (robotspec.compile.straightline.with_partials), and D.
Both kernels also give the damping and friction force at their rates
(robotspec.dynamics.forward.dissipation_program: the recursions' terms), to book the work
they dissipate.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from functools import cached_property

import numpy as np
import sympy

from robotspec.compile.native import ScalarKernel, cached_scalar
from robotspec.compile.straightline import Program, with_partials
from robotspec.dynamics.forward import (PIVOT_TOLERANCE, check_pivots, dissipation_program, ltdl_program,
                                        potential_program, torque_symbols)
from robotspec.dynamics.joint_frames import velocity_symbols
from robotspec.dynamics.programs import dynamics_program
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec


def dissipative(spec: RobotSpec, values: Mapping) -> bool:
    """Some joint has damping (not zero with ``values``) or friction."""
    return any((link.damping is not None and as_sympy(link.damping).xreplace(dict(values)) != 0)
               or link.friction is not None for link in spec.links)


class SimulationModel:
    """The kernels of one spec with every parameter known (``values``); ``key`` names the spec and the
    values (for the kernel cache)."""

    def __init__(self, spec: RobotSpec, values: Mapping, native: bool = True):
        self.spec, self.values, self.native = spec, dict(values), native
        n = spec.n
        self.n = n
        qd, tau = velocity_symbols(spec), torque_symbols(spec)
        self.key = json.dumps([spec.content_hash, sorted((str(k), sympy.srepr(v)) for k, v in self.values.items())])

        self.dissipative = dissipative(spec, values)
        extra = ["dissipation"] if self.dissipative else []

        def dynamics():
            program = ltdl_program(spec, values, also=("g",))
            parts = [program, potential_program(spec, values)]
            if self.dissipative:
                parts.append(dissipation_program(spec, values))
            self._program = Program(sum((p.assignments for p in parts), ()),
                                    {k: v for p in parts for k, v in p.outputs.items()})
            return self._program, ["fd", "pivots", "M", "V", *extra], (*spec.coordinates, *qd, *tau), values

        self.state = cached_scalar(self.key + " state", dynamics, native)
        slices = self.state.offsets()
        self._fd, self._pivots, self._M = slices["fd"], slices["pivots"], slices["M"]
        self._V, self._size = slices["V"].start, sum(r * c for r, c in self.state.shapes.values())
        self._dissipation = slices.get("dissipation")
        self._pivot_floor = 0.0  # set from D at the start (set_scale); a pivot at or below it is D singular

    def evaluate(self, q, qd, tau, where: Callable[[], str]):
        """(qdd, D, V, the damping and friction force at qd) at one state; a located RobotspecError
        (``where()`` says when) when D is not positive definite there or the state is not finite."""
        try:
            out = self.state(np.concatenate([q, qd, tau]))
        except (ZeroDivisionError, OverflowError, ValueError):
            out = np.full(self._size, np.nan)
        if not out[self._pivots].min() > self._pivot_floor or not np.isfinite(out[self._fd]).all():
            self._fail(out, where())
        lost = out[self._dissipation] if self._dissipation is not None else np.zeros(self.n)
        return out[self._fd], out[self._M].reshape(self.n, self.n), float(out[self._V]), lost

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

    @cached_property
    def gravity_kernel(self) -> ScalarKernel:
        """g(q) (the gravity and PD inputs'), compiled when first asked for."""
        def gravity():
            spec, values = self.spec, self.values
            program = self._program if hasattr(self, "_program") else ltdl_program(spec, values, also=("g",))
            return program, ["g"], spec.coordinates, values
        return cached_scalar(self.key + " gravity", gravity, self.native)

    def gravity(self, q) -> np.ndarray:
        return self.gravity_kernel(q)

    @cached_property
    def lagrangian(self) -> ScalarKernel:
        """(dL/dq, D, and with damping or friction their force at v) of (q, v), L = 1/2 v^T D(q) v - V(q)
        (the symplectic integrators')."""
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
        outputs = {"dLdq": sympy.ImmutableMatrix([p[0, 0] for p in partials]), "M": D}
        assignments = extended.assignments
        if self.dissipative:
            dissipation = dissipation_program(spec, values)
            assignments += dissipation.assignments
            outputs.update(dissipation.outputs)
        return Program(assignments, outputs), list(outputs), (*spec.coordinates, *v), values
