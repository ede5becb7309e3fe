"""Identification of the base parameters from measured torques: tau = Yb(q, qd, qdd) beta_b + noise.

:func:`regression` derives everything ``robotspec regressor`` shows: the standard
parameters, the symbolic regressor Y and base regressor Yb (one straight-line
program, robotspec.identify.regressor), the base parameters
(robotspec.identify.base_parameters) and their numeric checks.

:func:`accumulate_files` feeds data files through Yb into the chunked
least-squares accumulator of robotspec.identify.fit; :func:`definition_matrix`
gives beta_b = D beta, which the physically consistent fit
(robotspec.identify.physical) constrains in the standard parameters.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import symengine as se
import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec
from robotspec.algebra.trig import TrigAlgebra
from robotspec.compile.numeric import compile_program
from robotspec.compile.straightline import Program
from robotspec.identify.base_parameters import (BaseCheck, BaseParameter, BaseParameters, base_parameters, check,
                                                numeric_rank)
from robotspec.dynamics.joint_frames import acceleration_symbols, fixed_entries, joint_frames, velocity_symbols
from robotspec.identify.regressor import StandardParameter, parameter_name, regressor_program, standard_parameters
from robotspec.identify.data import read_chunks
from robotspec.identify.fit import Accumulator, accumulate
from robotspec.identify.passes import Passes
from robotspec.identify.sampled import NumericBase, SampledRegressor, numeric_base, random_rows
from robotspec.spec.expr import as_sympy

SAMPLED_ROWS = 5000
"""Data rows the numeric route evaluates by the recursion over arrays before it compiles Y's straight-line
program: for a 7-axis arm (talos' left arm) the compilation costs 0.8 s, the recursion 0.11 ms a row
and the compiled program 0.016 ms (bench/bench_identify.py)."""


@dataclass(frozen=True)
class Regression:
    """The regressor of one spec: beta, the base parameters, Y and Yb as one program, the checks.

    ``values`` were substituted before deriving (``--set``, or all with ``--numeric``).
    """

    spec: RobotSpec
    values: Mapping
    standard: tuple[StandardParameter, ...]
    base: BaseParameters
    program: Program | None  # None on the numeric route
    check: BaseCheck
    sampled: SampledRegressor | None = None  # the numeric route's Y and Yb
    compiled: dict = field(default_factory=dict, compare=False, repr=False)  # the numeric route's compiled Y

    @property
    def inputs(self) -> tuple[sympy.Symbol, ...]:
        return (*self.spec.coordinates, *velocity_symbols(self.spec), *acceleration_symbols(self.spec))

    @property
    def numeric(self) -> bool:
        return self.sampled is not None

    @property
    def equations(self) -> int:
        """Equations per sample: one per coordinate (a closed chain's regression has one per actuated one)."""
        return self.spec.n

    @property
    def equation_names(self) -> tuple[str, ...]:
        return tuple(self.spec.coordinate_names)

    @property
    def declined_methods(self) -> dict[str, str]:
        """{method: why it does not answer for this regression}: none for a tree."""
        return {}

    def chunks(self, path: str):
        """The samples of the data file ``path`` (robotspec.identify.data.read_chunks)."""
        return read_chunks(path, self.spec)

    def kernel(self, values: Mapping, names: Sequence[str] = ("Y", "Yb")):
        """Y and Yb as one vectorized function of the rows [q, qd, qdd] (``values`` for the parameters):
        {name: (N, n, columns)}. On the numeric route the sampled regressor (its values are fixed)."""
        if self.sampled is not None:
            return self._numeric_kernel(names)
        return compile_program(self.program, list(names), self.inputs, values)


    def _numeric_kernel(self, names: Sequence[str]):
        """The numeric route's Y on many samples: robotspec.identify.sampled's recursion over arrays for the
        first SAMPLED_ROWS rows, then the straight-line program of robotspec.identify.regressor with every
        value substituted, compiled once (about seven times faster per sample, but its compilation costs
        as much as some thousands of rows of the recursion); Yb its base columns. Yb alone (the fits)
        compiles only the base columns and the lines they need."""
        base = list(self.sampled.base)
        only_base = tuple(names) == ("Yb",)
        key = "Yb" if only_base else "Y"
        seen = [0]

        def compiled():
            if key not in self.compiled:
                if "program" not in self.compiled:
                    self.compiled["program"] = regressor_program(self.spec, self.standard, self.values)
                program = self.compiled["program"]
                Y = program.outputs["Y"]
                outputs = {"Yb": Y[:, base]} if only_base else {"Y": Y}
                self.compiled[key] = compile_program(Program(program.assignments, outputs), [key], self.inputs, {})
            return self.compiled[key]

        def evaluate(rows):
            rows = np.asarray(rows, dtype=float)
            if key not in self.compiled and seen[0] + len(rows) <= SAMPLED_ROWS:
                seen[0] += len(rows)
                out = self.sampled(rows, names)
                return {name: out[name] for name in names}
            kernel = compiled()
            with np.errstate(over="ignore", invalid="ignore"):  # too large inputs give inf/nan, refused by the caller
                out = kernel(rows)
            if only_base:
                return out
            Y = out["Y"]
            result = {"Y": Y} if "Y" in names else {}
            if "Yb" in names:
                result["Yb"] = Y[:, :, base]
            return result
        return evaluate


def numeric_robot(spec: RobotSpec) -> bool:
    """True for a robot given in numbers (a URDF's): every parameter has a value and none appears in the
    geometry, the bodies or the drives (gravity's g may), so the symbolic regrouping has nothing to keep."""
    if any(p.value is None for p in spec.parameters):
        return False
    used = set()
    for f in joint_frames(spec):
        for e in (f.alpha, f.a, f.theta, f.d, *f.rates, *fixed_entries(f), *f.body, f.motor, f.damping):
            used |= as_sympy(e).free_symbols
        if f.friction is not None:
            used |= set().union(*(as_sympy(x).free_symbols for x in
                                  (f.friction.viscous, f.friction.coulomb, f.friction.offset, f.friction.smooth)
                                  if x is not None))
    return not (used - set(spec.coordinates))


def valued_standard(spec: RobotSpec, values: Mapping, drives: bool = True) -> tuple[StandardParameter, ...]:
    """beta (robotspec.identify.regressor.standard_parameters) with ``values`` substituted in its values."""
    standard = standard_parameters(spec, drives)
    if values:
        standard = tuple(StandardParameter(p.name, p.symbol, p.link, p.kind, sympy.expand(p.value.xreplace(values)))
                         for p in standard)
    return standard


def regression(spec: RobotSpec, values: Mapping | None = None, drives: bool = True, seed: int = 0,
               numeric: bool = False) -> Regression:
    """Derive beta, the base parameters, Y and Yb and check them (module docstrings).

    ``drives`` False leaves out the motors' and friction parameters (the links'
    inertial parameters only). ``numeric`` (``values`` giving every parameter a
    number) takes the numeric route of robotspec.identify.sampled: Y in floats,
    the base parameters from its numeric rank, no symbolic regrouping.
    """
    values = dict(values or {})
    standard = valued_standard(spec, values, drives)
    if numeric:
        return numeric_regression(spec, values, standard, seed)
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


def numeric_regression(spec: RobotSpec, values: Mapping, standard: Sequence[StandardParameter],
                       seed: int = 0) -> Regression:
    """The numeric route: robotspec.identify.sampled's regressor and base parameters, checked at fresh samples."""
    sampled = SampledRegressor.of(spec, standard, values)
    found = numeric_base(sampled, seed)
    sampled = replace(sampled, base=found.independent)
    base = numeric_base_parameters(spec, standard, found)
    rng = np.random.default_rng(seed + 1)
    samples = found.samples
    out = sampled(random_rows(spec, samples, rng))
    check_result = sampled_check(out["Y"].reshape(samples * spec.n, -1), out["Yb"].reshape(samples * spec.n, -1),
                                 found, rng)
    return Regression(spec, values, tuple(standard), base, None, check_result, sampled)


def numeric_base_parameters(spec: RobotSpec, standard: Sequence[StandardParameter], found: NumericBase) -> BaseParameters:
    """The base parameters of the numeric route: each independent column's parameter plus K's combination of the
    dependent ones (beta_b = beta_1 + K beta_2, robotspec.identify.sampled), renamed KIND R i when regrouped."""
    parameters, names = [], {p.name for p in standard} | {p.name for p in spec.parameters}
    beta_values = {p.symbol: p.value for p in standard}
    for row, j in enumerate(found.independent):
        own = standard[j]
        definition = own.symbol + sympy.Add(*(_coefficient(k) * standard[m].symbol
                                              for k, m in zip(found.K[row], found.dependent) if k != 0))
        name = own.name
        if definition != own.symbol:
            name = parameter_name(f"{own.kind}R", own.link)
            while name in names:
                name += "o"
        names.add(name)
        parameters.append(BaseParameter(name, sympy.Symbol(name, real=True), own.link, own.kind, definition,
                                        sympy.expand(definition.xreplace(beta_values))))
    return BaseParameters(tuple(standard), tuple(parameters), ())


def sampled_check(Y: np.ndarray, Yb: np.ndarray, found: NumericBase, rng: np.random.Generator) -> BaseCheck:
    """The numeric route's checks on a fresh stack Y, Yb: rank Y = b, and Yb beta_b = Y beta for a random beta
    (largest difference relative to max(1, |Y beta|))."""
    beta = rng.uniform(-1, 1, Y.shape[1])
    beta_b = beta[list(found.independent)] + (found.K @ beta[list(found.dependent)] if found.dependent else 0)
    full = Y @ beta
    error = float(np.max(np.abs(Yb @ beta_b - full), initial=0.0) / max(1.0, float(np.max(np.abs(full), initial=0.0))))
    return BaseCheck(found.samples, numeric_rank(Y), len(found.independent), error, ())


def _coefficient(k: float) -> sympy.Expr:
    """A regrouping coefficient as printed: an integer when within 1e-9 of one, else 12 significant digits."""
    nearest = round(k)
    if abs(k - nearest) <= 1e-9 * max(1.0, abs(k)):
        return sympy.Integer(nearest)
    return sympy.Float(float(f"{k:.12g}"), 15)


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
# the data through the regressor


def definition_matrix(result: Regression, values: Mapping) -> np.ndarray:
    """D (b x p) with beta_b = D beta: each base parameter's definition, linear in beta, at ``values``."""
    index = {p.symbol: k for k, p in enumerate(result.standard)}
    D = np.zeros((len(result.base), len(result.standard)))
    for i, parameter in enumerate(result.base.parameters):
        expr = sympy.expand(as_sympy(parameter.definition).xreplace(values))
        for term in sympy.Add.make_args(expr):
            found = [f for f in sympy.Mul.make_args(term) if f in index]
            if len(found) != 1:
                raise RobotspecError(f"base parameter {parameter.name}: {parameter.definition} is not linear in beta")
            rest = sympy.Mul(*[f for f in sympy.Mul.make_args(term) if f not in index])
            if not rest.is_number:
                raise RobotspecError(f"base parameter {parameter.name} needs a value for "
                                     f"{', '.join(sorted(s.name for s in rest.free_symbols))} (give it with --set)")
            D[i, index[found[0]]] += float(rest)
    return D


def accumulate_files(result: Regression, paths: Sequence[str], values: Mapping) -> Accumulator:
    """Every file's samples through Yb into one accumulator (robotspec.identify.fit), a chunk at a time.

    A new accumulator takes the Gram route; when it is not precise on these data (noise-free torques, an
    ill-conditioned W: Accumulator.precise) the files are read and stacked again by QR."""
    kernel = result.kernel(values, ("Yb",))

    def stack(route):
        acc = Accumulator(result.equations, len(result.base), route)
        for path in paths:
            acc = accumulate(kernel, result.chunks(path), len(result.base), result.equations, acc)
        return acc
    stacked = stack("gram")
    if stacked.count and not stacked.precise():
        stacked = stack("qr")
    if stacked.count == 0:
        raise RobotspecError(f"{', '.join(paths)}: no data rows")
    return stacked


def data_passes(result: Regression, paths: Sequence[str], values: Mapping) -> Passes:
    """The files' samples replayed pass after pass with their Yb (robotspec.identify.passes), for irls and iv."""
    def chunks():
        for path in paths:
            yield from result.chunks(path)
    return Passes(result.kernel(values, ("Yb",)), chunks)


def spec_base_values(result: Regression, values: Mapping) -> np.ndarray:
    """beta_b at the spec's own parameters (an error names a parameter without a value)."""
    out = []
    for p in result.base.parameters:
        value = as_sympy(p.value).xreplace(values)
        if not value.is_number:
            raise RobotspecError(f"the spec's parameters need values for {p.name}: "
                                 f"{', '.join(sorted(s.name for s in value.free_symbols))} (give them with --set)")
        out.append(float(value))
    return np.array(out)


def predictions(result: Regression, paths: Sequence[str], values: Mapping,
                estimate: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(measured, predicted Yb estimate, time or None) over every sample of the files, in memory (a recording's data)."""
    kernel = result.kernel(values, ("Yb",))
    measured, predicted, times = [], [], []
    for path in paths:
        for chunk in result.chunks(path):
            measured.append(chunk.tau)
            predicted.append(kernel(chunk.rows())["Yb"] @ estimate)
            times.append(chunk.time)
    time = np.concatenate(times) if len(paths) == 1 and times and all(t is not None for t in times) else None
    return np.vstack(measured), np.vstack(predicted), time
