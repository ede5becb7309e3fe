"""The identification methods side by side, the spec's own parameters on the data, fits per file.

Each method gives base-parameter estimates (robotspec.identify.fit: ``ols``, ``wls``;
robotspec.identify.physical: ``physical``) and standard parameters beta behind them
(D beta = the estimate): the physical fit's own, else the standard parameters nearest
the spec's values (least change, :func:`~robotspec.identify.physical.standard_from_base`;
0 stands for a parameter the spec leaves symbolic).
A set is physically consistent when every link's pseudo-inertia has its smallest
eigenvalue >= -1e-9 and the rotor inertias and viscous and Coulomb coefficients are
>= -1e-9 of the largest |beta|.

``irls`` (robotspec.identify.robust: Huber weights, per-joint MAD scale) and ``iv``
(robotspec.identify.instrumental: IDIM-IV, instruments from simulating the estimate
along the data) revisit the samples once per iteration (a
robotspec.identify.passes.Passes); a method that cannot answer on the data raises
robotspec.identify.fit.Declined with the reason, which --compare lists.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from robotspec.identify.fit import Accumulator, Declined, Fit, joint_residuals, least_squares, stacked_factor
from robotspec.identify.identification import Regression, definition_matrix, spec_base_values
from robotspec.identify.instrumental import instrumental
from robotspec.identify.passes import Passes
from robotspec.identify.robust import irls
from robotspec.identify.physical import NONNEGATIVE, Bounds, physical_fit, smallest_eigenvalues, standard_from_base
from robotspec.spec.errors import RobotspecError
from robotspec.spec.expr import as_sympy

METHODS = ("ols", "wls", "irls", "iv", "physical")
CONSISTENT = 1e-9


@dataclass(frozen=True)
class Identified:
    """One method's result: the fit, the standard parameters behind it and how physical they are."""

    fit: Fit
    beta: np.ndarray
    eigenvalues: Mapping[int, float]  # per link, of beta's pseudo-inertia
    negative_drives: tuple[str, ...]  # Ia, fv, fc parameters below zero
    unconstrained_eigenvalues: Mapping[int, float]  # per link, of the least-squares fit's beta
    iterations: int | None = None  # passes over the data of irls and iv

    @property
    def physical(self) -> bool:
        return not self.negative_drives and all(value >= -CONSISTENT for value in self.eigenvalues.values())

    def warnings(self, result: Regression) -> list[str]:
        links = {link.index: link.name for link in result.spec.links}
        out = [f"link {link} ({links.get(link, '')}): pseudo-inertia not positive semidefinite (smallest "
               f"eigenvalue {value:.3g}): no rigid body has these parameters"
               for link, value in self.eigenvalues.items() if value < -CONSISTENT]
        out += [f"{name} < 0: not physical" for name in self.negative_drives]
        return out


def _negative(result: Regression, beta: np.ndarray) -> tuple[str, ...]:
    top = max(float(np.max(np.abs(beta), initial=0.0)), 1e-300)
    return tuple(p.name for p, value in zip(result.standard, beta)
                 if p.kind in NONNEGATIVE and value < -CONSISTENT * top)


def prior_beta(result: Regression, values: Mapping) -> np.ndarray:
    """The spec's beta where its parameters have values, 0 where they are symbols (nothing to be near)."""
    out = []
    for p in result.standard:
        value = as_sympy(p.value).xreplace(values)
        out.append(float(value) if value.is_number else 0.0)
    return np.array(out)


def fit(result: Regression, acc: Accumulator, values: Mapping, method: str = "wls",
        bounds: Mapping[int, Bounds] | None = None, path: str = "", data: Passes | None = None) -> Identified:
    """Fit with ``method`` (module docstring); ``data`` replays the samples stacked in ``acc`` (irls, iv)."""
    if method not in METHODS:
        raise RobotspecError(f"--method '{method}' is not known; expected one of {', '.join(METHODS)}")
    names = [p.name for p in result.base.parameters]
    D = definition_matrix(result, values)
    prior = prior_beta(result, values)
    iterations = None
    if method in result.declined_methods:
        raise Declined(result.declined_methods[method])
    if method in ("irls", "iv") and data is None:
        raise Declined(f"--method {method} revisits the samples; none were given to replay")
    if method == "irls":
        unconstrained, iterations = irls(names, acc, data, path)
    elif method == "iv":
        unconstrained, iterations = instrumental(names, acc, data, path)
    else:
        unconstrained = least_squares(names, acc, "wls" if method == "physical" else method, path)
    nearest = standard_from_base(D, unconstrained.estimate, prior)
    raw = smallest_eigenvalues(nearest, result.standard)
    if method == "physical":
        solution = stacked_factor(acc, unconstrained.weights)
        found = physical_fit(names, acc, solution, D, result.standard, prior, bounds)
        beta, the_fit = found.beta, found.fit
    else:
        beta, the_fit = nearest, unconstrained
    return Identified(the_fit, beta, smallest_eigenvalues(beta, result.standard), _negative(result, beta), raw,
                      iterations)


def evaluate(result: Regression, acc: Accumulator, values: Mapping) -> np.ndarray:
    """The residual RMS per joint of the spec's own parameters on the data (no fit)."""
    x = spec_base_values(result, values) / (acc.scale or 1.0)
    return np.sqrt(joint_residuals(acc, x) / max(acc.count, 1)) * (acc.scale or 1.0)


@dataclass(frozen=True)
class Comparison:
    """Every available method on the same data; ``declined`` {method: reason}."""

    rows: tuple[tuple[str, Identified], ...]
    declined: Mapping[str, str]


def compare(result: Regression, acc: Accumulator, values: Mapping, bounds=None, path: str = "",
            data: Passes | None = None) -> Comparison:
    """Every method of METHODS on the same data; one that declines is listed with its reason."""
    rows, declined = [], {}
    for method in METHODS:
        try:
            rows.append((method, fit(result, acc, values, method, bounds, path, data)))
        except Declined as reason:
            declined[method] = str(reason)
    return Comparison(tuple(rows), declined)


def max_relative_std(the_fit: Fit) -> float:
    finite = the_fit.relative_std[np.isfinite(the_fit.relative_std)]
    return float(finite.max()) if finite.size else math.inf


OUTLIER_SIGMA = 3.0
_OUTLIER_Z = 2.7822  # the one-sided normal quantile of the two-sided 3-sigma tail (p = 0.0027)


def chi2_quantile(dof: int, z: float = _OUTLIER_Z) -> float:
    """The chi-square quantile with ``dof`` degrees of freedom at the normal quantile z
    (Wilson and Hilferty 1931: (chi2 / k)^(1/3) is nearly normal, mean 1 - 2/(9k), variance 2/(9k))."""
    k = max(dof, 1)
    return k * (1 - 2 / (9 * k) + z * math.sqrt(2 / (9 * k))) ** 3


@dataclass(frozen=True)
class PerFile:
    """A fit per file, the pooled fit of all files, and how far each file is from the others.

    File f against a pool P of other files: d = x_f - x_P with covariance C = C_f + C_P,
    z_i = d_i / sqrt(C_ii) per parameter and the Mahalanobis distance d^T C^-1 d,
    chi-square with b degrees of freedom when the files come from one robot; beyond
    the chi-square's 3-sigma quantile (p = 0.0027, :func:`chi2_quantile`) the file is an
    outlier. The pool is found by a backward search (Hadi and Simonoff 1993 in spirit):
    each file is tested against all the others still kept, the farthest dropped while
    it is an outlier; a kept file is then compared with the other kept files, a dropped
    one with all the kept files, so one outlying robot does not make the rest look
    outlying as it would against the pool of all.
    """

    paths: tuple[str, ...]
    fits: tuple[Fit, ...]
    pooled: Fit
    z: np.ndarray  # (files, b)
    distance: np.ndarray  # (files,)
    threshold: float

    @property
    def outliers(self) -> list[bool]:
        return [bool(d > self.threshold) for d in self.distance]


def _against(names, method, own: Fit, accumulators: Sequence[Accumulator]) -> tuple[np.ndarray, float]:
    pool = accumulators[0]
    for acc in accumulators[1:]:
        pool = pool.merged(acc)
    others = least_squares(names, pool, method)
    d = own.estimate - others.estimate
    C = own.covariance_factor @ own.covariance_factor.T + others.covariance_factor @ others.covariance_factor.T
    diagonal = np.diag(C)
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(diagonal > 0, d / np.sqrt(diagonal), 0.0)
    return z, float(d @ np.linalg.lstsq(C, d, rcond=1e-12)[0])


def per_file(names: Sequence[str], accumulators: Sequence[Accumulator], paths: Sequence[str], method: str) -> PerFile:
    """Fit each file's accumulator alone and all pooled (``ols`` or ``wls``); distances as in :class:`PerFile`."""
    if method not in ("ols", "wls"):
        raise RobotspecError("--per-file fits by least squares: --method ols or wls")
    if len(accumulators) < 2:
        raise RobotspecError("--per-file compares files: give at least two")
    fits = tuple(least_squares(names, acc, method, path) for acc, path in zip(accumulators, paths))
    pooled_acc = accumulators[0]
    for acc in accumulators[1:]:
        pooled_acc = pooled_acc.merged(acc)
    pooled = least_squares(names, pooled_acc, method, ", ".join(paths))
    threshold = chi2_quantile(len(names))
    kept = list(range(len(fits)))
    while len(kept) > 2:
        distances = {k: _against(names, method, fits[k], [accumulators[i] for i in kept if i != k])[1] for k in kept}
        worst = max(distances, key=distances.get)
        if distances[worst] <= threshold:
            break
        kept.remove(worst)
    z, distance = [], []
    for k, own in enumerate(fits):
        pool = [accumulators[i] for i in kept if i != k]
        zk, dk = _against(names, method, own, pool)
        z.append(zk)
        distance.append(dk)
    return PerFile(tuple(paths), fits, pooled, np.array(z), np.array(distance), threshold)
