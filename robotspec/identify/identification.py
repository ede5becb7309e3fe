"""Identification of the base parameters from measured torques: tau = Yb(q, qd, qdd) beta_b + noise.

:func:`regression` derives everything ``robotspec regressor`` shows: the standard
parameters, the symbolic regressor Y and base regressor Yb (one straight-line
program, robotspec.identify.regressor), the base parameters
(robotspec.identify.base_parameters) and their numeric checks.

:func:`identify` stacks Yb over the samples of a DATA.csv (:func:`read_samples`)
into W (N n x b) and solves, as in Gautier, "Dynamic identification of robots
with power model", ICRA 1997, and Khalil & Dombre sec. 12.4:

- ordinary least squares: beta_b = argmin |W beta_b - tau|, residual variance
  sigma^2 = |r|^2 / (N n - b), covariance sigma^2 (W^T W)^-1;
- weighted least squares (the default): each joint j's equations are first solved
  alone (W_j, tau_j), giving its residual variance sigma_j^2 = |r_j|^2 / (N - rank W_j);
  its rows are divided by sigma_j and the weighted problem solved as above
  (when some sigma_j is 0, noise-free data, the ordinary solution is kept).

The standard deviation of each estimate is the square root of the covariance's
diagonal, its relative deviation 100 std / |estimate| %; the condition number is
that of W (weighted W for the weighted fit), and each joint's residual RMS is
sqrt(mean r_j^2) of the unweighted residual.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import symengine as se
import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec
from robotspec.algebra.trig import TrigAlgebra
from robotspec.compile.numeric import Kernel, compile_program
from robotspec.compile.straightline import Program
from robotspec.identify.base_parameters import BaseCheck, BaseParameters, base_parameters, check
from robotspec.dynamics.joint_frames import acceleration_symbols, velocity_symbols
from robotspec.identify.regressor import StandardParameter, regressor_program, standard_parameters

METHODS = ("wls", "ols")


@dataclass(frozen=True)
class Regression:
    """The regressor of one spec: beta, the base parameters, Y and Yb as one program, the checks.

    ``values`` were substituted before deriving (``--set``, or all with ``--numeric``).
    """

    spec: RobotSpec
    values: Mapping
    standard: tuple[StandardParameter, ...]
    base: BaseParameters
    program: Program
    check: BaseCheck

    @property
    def inputs(self) -> tuple[sympy.Symbol, ...]:
        return (*self.spec.coordinates, *velocity_symbols(self.spec), *acceleration_symbols(self.spec))

    def kernel(self, values: Mapping, names: Sequence[str] = ("Y", "Yb")) -> Kernel:
        """Y and Yb as one vectorized function of the rows [q, qd, qdd] (``values`` for the parameters)."""
        return compile_program(self.program, list(names), self.inputs, values)


def regression(spec: RobotSpec, values: Mapping | None = None, drives: bool = True, seed: int = 0) -> Regression:
    """Derive beta, the base parameters, Y and Yb and check them (module docstrings).

    ``drives`` False leaves out the motors' and friction parameters (the links'
    inertial parameters only).
    """
    values = dict(values or {})
    standard = standard_parameters(spec, drives)
    if values:
        standard = tuple(StandardParameter(p.name, p.symbol, p.link, p.kind, sympy.expand(p.value.xreplace(values)))
                         for p in standard)
    base = base_parameters(spec, standard, values, seed)
    program = regressor_program(spec, standard, values, base)
    known = {p.symbol: p.value for p in spec.parameters if p.value is not None}
    known.update(values)
    used = set().union(*(e.free_symbols for _, e in program.assignments),
                       *(e.free_symbols for m in program.outputs.values() for e in m))
    inputs = (*spec.coordinates, *velocity_symbols(spec), *acceleration_symbols(spec))
    free = sorted(used - {s for s, _ in program.assignments} - set(inputs) - set(known), key=str)
    kernel = compile_program(program, ["Y", "Yb"], [*inputs, *free], known)
    return Regression(spec, values, standard, base, program, check(spec, base, kernel, known, seed))


def symbolic_outputs(result: Regression) -> tuple[TrigAlgebra, dict]:
    """(algebra, {"Y": rows, "Yb": rows}) with every entry a reduced trigonometric polynomial.

    The program's intermediates are substituted in order (robotspec.algebra.trig),
    velocities and accelerations renamed q1_dot, q1_ddot as in the equations of motion.
    """
    spec = result.spec
    algebra = TrigAlgebra(spec.coordinates)
    values = {}
    for q, v, a in zip(spec.coordinates, velocity_symbols(spec), acceleration_symbols(spec)):
        values[se.Symbol(v.name)] = se.Symbol(f"{q.name}_dot")
        values[se.Symbol(a.name)] = se.Symbol(f"{q.name}_ddot")

    def inline(expr):
        converted = algebra.convert(expr)
        return algebra.reduce(converted.xreplace({s: values[s] for s in converted.free_symbols if s in values}))

    for symbol, expr in result.program.assignments:
        values[se.Symbol(symbol.name)] = inline(expr)
    return algebra, {name: [[inline(x) for x in row] for row in matrix.tolist()]
                     for name, matrix in result.program.outputs.items()}


# ----------------------------------------------------------------------------
# data


@dataclass(frozen=True)
class Samples:
    """Measured samples: (N, n) arrays of q, qd, qdd and tau (None when the file has no torques)."""

    path: str
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray | None
    time: np.ndarray | None

    @property
    def count(self) -> int:
        return len(self.q)

    def rows(self) -> np.ndarray:
        return np.hstack([self.q, self.qd, self.qdd])


def sample_columns(spec: RobotSpec) -> tuple[list[str], list[str], list[str], list[str]]:
    """The column names of DATA.csv: q1 ..., q1_dot ..., q1_ddot ..., tau_q1 ..."""
    names = spec.coordinate_names
    return (list(names), [f"{c}_dot" for c in names], [f"{c}_ddot" for c in names], [f"tau_{c}" for c in names])


def read_samples(path: str, spec: RobotSpec, need_tau: bool = True) -> Samples:
    """Read DATA.csv; errors name the file, row (1-based, the header is row 1) and column.

    Columns are found by name (extra ones, such as ``t``, are allowed); every cell
    of a needed column must be a finite number.
    """
    try:
        with open(path, newline="", encoding="utf-8") as handle:
            rows = list(csv.reader(handle))
    except (OSError, UnicodeDecodeError) as exc:
        raise RobotspecError(f"cannot read {path}: {getattr(exc, 'strerror', None) or exc}") from None
    except csv.Error as exc:
        raise RobotspecError(f"{path}: not a CSV file: {exc}") from None
    if not rows:
        raise RobotspecError(f"{path}: empty file; expected a header row with {', '.join(sample_columns(spec)[0])}, ...")
    header = [cell.strip() for cell in rows[0]]
    q, qd, qdd, tau = sample_columns(spec)
    wanted = q + qd + qdd + (tau if need_tau else [])
    missing = [name for name in wanted if name not in header]
    if missing:
        raise RobotspecError(f"{path}: row 1: missing column{'s' if len(missing) > 1 else ''} "
                             f"{', '.join(missing)}; expected columns {', '.join(wanted)}")
    duplicated = sorted({name for name in header if header.count(name) > 1 and name in wanted})
    if duplicated:
        raise RobotspecError(f"{path}: row 1: column {duplicated[0]} appears twice")
    index = {name: header.index(name) for name in wanted + (["t"] if "t" in header else [])}
    data = {name: [] for name in index}
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        for name, column in index.items():
            cell = row[column].strip() if column < len(row) else ""
            try:
                value = float(cell)
            except ValueError:
                what = "is empty" if not cell else f"is {cell!r}"
                raise RobotspecError(f"{path}: row {number}, column {column + 1} ({name}) {what}; expected a "
                                     "number") from None
            if not math.isfinite(value):
                raise RobotspecError(f"{path}: row {number}, column {column + 1} ({name}) is {cell}; expected a "
                                     "finite number")
            data[name].append(value)

    def array(names):
        return np.array([data[name] for name in names], dtype=float).T.reshape(-1, len(names))

    return Samples(path, array(q), array(qd), array(qdd), array(tau) if need_tau else None,
                   np.array(data["t"]) if "t" in data else None)


# ----------------------------------------------------------------------------
# the fit


@dataclass(frozen=True)
class Fit:
    """Estimated base parameters with their deviations, and the fit's quality."""

    method: str
    names: tuple[str, ...]
    estimate: np.ndarray
    std: np.ndarray
    relative_std: np.ndarray  # %, inf where the estimate is 0
    condition_number: float
    residual_rms: np.ndarray  # per joint
    measured: np.ndarray  # (N, n)
    predicted: np.ndarray  # (N, n)
    samples: int
    weights: np.ndarray | None  # 1 / sigma_j of the weighted fit


def stacked(kernel: Kernel, rows: np.ndarray, name: str = "Yb") -> np.ndarray:
    """(N, n, b) regressor values at the sample rows."""
    return kernel(rows)[name]


def condition_number(W: np.ndarray) -> float:
    """The 2-norm condition number of W, sqrt(lambda_max / lambda_min) of W^T W (inf when rank deficient).

    The small b x b eigenvalue problem instead of an SVD of the tall W: the same
    number (to about 1e-8 relative for condition numbers below 1e4), far cheaper.
    """
    eigenvalues = np.linalg.eigvalsh(np.einsum("ij,ik->jk", W, W))  # no threaded BLAS: the machine may be shared
    if eigenvalues[-1] <= 0 or eigenvalues[0] <= 1e-24 * eigenvalues[-1]:
        return math.inf
    return float(math.sqrt(eigenvalues[-1] / eigenvalues[0]))


def _least_squares(W: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(estimate, covariance) of W x = y with the residual variance |r|^2 / (rows - cols)."""
    estimate, *_ = np.linalg.lstsq(W, y, rcond=None)
    residual = y - W @ estimate
    dof = max(W.shape[0] - W.shape[1], 1)
    variance = float(residual @ residual) / dof
    covariance = variance * np.linalg.inv(W.T @ W)
    return estimate, covariance


def identify(result: Regression, samples: Samples, values: Mapping, method: str = "wls") -> Fit:
    """Fit the base parameters to ``samples`` (module docstring); ``values`` give the geometry's numbers."""
    if method not in METHODS:
        raise RobotspecError(f"--method '{method}' is not known; expected one of {', '.join(METHODS)}")
    if samples.tau is None:
        raise RobotspecError(f"{samples.path}: no torques; expected tau_ columns")
    spec, b = result.spec, len(result.base)
    n = spec.n
    if samples.count < max(b, 2) or samples.count * n <= b:
        raise RobotspecError(f"{samples.path}: {samples.count} data rows for {b} base "
                             f"parameters; expected at least {max(b, 2)} rows")
    Yb = stacked(result.kernel(values, ("Yb",)), samples.rows())
    W = Yb.reshape(samples.count * n, b)
    tau = samples.tau.reshape(-1)
    if condition_number(W) == math.inf:
        raise RobotspecError(f"{samples.path}: the samples do not excite every base parameter (the stacked "
                             "regressor is rank deficient); use a richer trajectory (robotspec excite)")
    estimate, covariance = _least_squares(W, tau)
    weights = None
    conditioned = W
    if method == "wls":
        sigmas = []
        for j in range(n):
            Wj, yj = Yb[:, j, :], samples.tau[:, j]
            xj, *_ = np.linalg.lstsq(Wj, yj, rcond=None)
            rank = np.linalg.matrix_rank(Wj) if Wj.size else 0
            rj = yj - Wj @ xj
            sigmas.append(math.sqrt(float(rj @ rj) / max(samples.count - rank, 1)))
        scale = max(float(np.max(np.abs(tau))), 1e-300)
        if min(sigmas) > 1e-12 * scale:
            weights = 1 / np.array(sigmas)
            row_weights = np.tile(weights, samples.count)
            conditioned = W * row_weights[:, None]
            estimate, covariance = _least_squares(conditioned, tau * row_weights)
    std = np.sqrt(np.maximum(np.diag(covariance), 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        relative = np.where(estimate != 0, 100 * std / np.abs(estimate), math.inf)
    predicted = (W @ estimate).reshape(samples.count, n)
    residual = samples.tau - predicted
    rms = np.sqrt(np.mean(residual ** 2, axis=0))
    return Fit(method, tuple(p.name for p in result.base.parameters), estimate, std, relative,
               condition_number(conditioned), rms, samples.tau, predicted, samples.count, weights)
