"""The regressor of a closed chain in its actuated coordinates: tau_a = S^T Y_tree(q, qd, qdd) beta.

The tree's generalized forces are linear in its standard parameters, tau_tree = Y_tree beta
(robotspec.identify.sampled, in floats). Along the loops qd = S qd_a with S = d q / d q_a
(robotspec.loops.dynamics: S = [I; -J_p^{-1} J_a]), and the projection that removes the loop
forces is tau_a = S^T tau_tree (S^T J^T = 0), so

    tau_a = Y_a beta,   Y_a(q, qd, qdd) = S(q)^T Y_tree(q, qd, qdd),

at assembled states q with qd = S qd_a, qdd = S qdd_a + s. The base parameters of the closed
chain are the independent columns of Y_a stacked over random assembled states (the QR rank
reveal of robotspec.identify.sampled.stacked_base); the loops usually regroup more than the
tree does (the tree's passive columns now share rows).

The states are data given by the caller (``draw(count, rng) -> (rows (N, 3n), S (N, n, m))``,
robotspec.loops.dynamics.random_states), so this module needs nothing of the loops. For identification
the caller gives two more functions: ``maps(rows) -> S`` at assembled rows (robotspec.loops.trajectory.
passive_maps), which makes :meth:`ClosedRegression.kernel` the drop-in of Regression.kernel (rows of every
coordinate, rows of the equations the actuated ones), and ``reader(path)`` the data file's samples with every
coordinate (the actuated ones read, the passive ones tracked in the assembly mode: robotspec.loops.trajectory)
and the actuated coordinates' torques.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from robotspec.identify.base_parameters import BaseCheck, BaseParameters
from robotspec.identify.data import Samples
from robotspec.identify.identification import numeric_base_parameters, sampled_check, valued_standard
from robotspec.identify.regressor import StandardParameter
from robotspec.identify.sampled import SampledRegressor, sample_count, stacked_base
from robotspec.spec.loader import RobotSpec

StateDraw = Callable[[int, np.random.Generator], tuple[np.ndarray, np.ndarray]]
"""draw(count, rng) -> (rows [q, qd, qdd] (count, 3n) on the loops, S (count, n, m))."""
PassiveMaps = Callable[[np.ndarray], np.ndarray]
"""maps(rows (N, 3n) on the loops) -> S (N, n, m)."""
Reader = Callable[[str], Iterable[Samples]]
"""reader(path) -> the file's chunks: q, qd, qdd of every coordinate (N, n), tau of the actuated ones (N, m)."""
IV_DECLINED = ("a closed chain's simulation needs the loops solved at every step of the integration; IDIM-IV "
               "simulates the base-parameter model of a tree")


@dataclass(frozen=True)
class ClosedRegression:
    """beta, the closed chain's base parameters and their checks; :meth:`at` evaluates Y_a and Yb_a."""

    spec: RobotSpec
    values: Mapping
    standard: tuple[StandardParameter, ...]
    base: BaseParameters
    check: BaseCheck
    sampled: SampledRegressor  # the tree's, with the closed chain's base columns
    maps: PassiveMaps | None = None
    reader: Reader | None = None
    numeric = True

    @property
    def equations(self) -> int:
        """Equations per sample: the actuated coordinates' forces."""
        return len(self.spec.loops.actuated)

    @property
    def declined_methods(self) -> dict[str, str]:
        """{method: why it does not answer}: IDIM-IV (robotspec.identify.instrumental simulates a tree's model)."""
        return {"iv": IV_DECLINED}

    @property
    def equation_names(self) -> tuple[str, ...]:
        """The rows of Y_a: the actuated coordinates."""
        return tuple(q.name for q in self.spec.loops.actuated)

    def chunks(self, path: str) -> Iterable[Samples]:
        """The data file's samples through ``reader`` (module docstring)."""
        if self.reader is None:
            raise ValueError("a closed regression without a reader reads no data")
        return self.reader(path)

    def kernel(self, values: Mapping | None = None, names: Sequence[str] = ("Y", "Yb")):
        """Regression.kernel's drop-in: rows [q, qd, qdd] of every coordinate on the loops -> {name: (N, m, .)}
        (``values`` are the regression's own, fixed)."""
        if self.maps is None:
            raise ValueError("a closed regression without maps evaluates only at given S (at)")

        def evaluate(rows):
            rows = np.atleast_2d(np.asarray(rows, dtype=float))
            out = self.at(rows, self.maps(rows))
            return {name: out[name] for name in names}
        return evaluate

    def at(self, rows: np.ndarray, S: np.ndarray) -> dict[str, np.ndarray]:
        """{"Y": (N, m, p), "Yb": (N, m, b)} at assembled rows [q, qd, qdd] (N, 3n) with their S (N, n, m)."""
        tree = self.sampled.slot_columns(rows) @ self.sampled.carry
        Y = np.einsum("kna,knp->kap", np.asarray(S, dtype=float).reshape(len(tree), self.spec.n, -1), tree)
        return {"Y": Y, "Yb": Y[:, :, list(self.sampled.base or ())]}


def closed_regression(spec: RobotSpec, values: Mapping, draw: StateDraw, drives: bool = True,
                      seed: int = 0, maps: PassiveMaps | None = None, reader: Reader | None = None) -> ClosedRegression:
    """Y_a's base parameters from random assembled states of ``draw``, checked at fresh ones (module docstring).

    ``values`` gives every parameter a number (the numeric route: the loops are solved in numbers); ``maps`` and
    ``reader`` (module docstring) are kept for identification."""
    standard = valued_standard(spec, values, drives)
    sampled = SampledRegressor.of(spec, standard, values)
    rng = np.random.default_rng(seed)
    probe = ClosedRegression(spec, values, standard, BaseParameters(standard, (), ()), None, sampled, maps, reader)
    m = len(spec.loops.actuated)
    samples = sample_count(len(standard), m)
    rows, S = draw(samples, rng)
    found = stacked_base(probe.at(rows, S)["Y"].reshape(samples * m, -1), samples)
    regression = replace(probe, sampled=replace(sampled, base=found.independent),
                         base=numeric_base_parameters(spec, standard, found))
    check_rng = np.random.default_rng(seed + 1)
    out = regression.at(*draw(samples, check_rng))
    check = sampled_check(out["Y"].reshape(samples * m, -1), out["Yb"].reshape(samples * m, -1), found, check_rng)
    return replace(regression, check=check)
