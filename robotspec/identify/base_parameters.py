"""Base (minimal) parameters: the regrouping of the standard parameters beta into beta_b, tau = Yb beta_b.

Gautier & Khalil, "Direct calculation of minimum set of inertial parameters of
serial robots", IEEE Trans. Robotics and Automation 6(3), 1990; Khalil & Dombre,
"Modeling, Identification and Control of Robots", sec. 14.5. Two steps, each a
rule that keeps tau unchanged:

1. Regrouping (newton_euler.group_base_parameters, the one home of the rules):
   for a revolute joint j, YY_j, MZ_j and M_j move into the parent
   (XXR_j = XX_j - YY_j, ZZR_{j-1} = ZZ_{j-1} + YY_j + ..., MXR_{j-1} = MX_{j-1} + a_j M_j, ...);
   for a prismatic joint the whole inertia tensor does. The parameters are those
   of the joint frames (Khalil's), each a formula in the spec-frame parameters.
2. Parameters without effect and remaining linear relations: the regressor
   columns of the parameters left (Khalil's joint-frame slots and the drive
   parameters) are evaluated together, by the Newton-Euler recursion on floats with
   each body entry a vector over the candidates, and stacked over random samples
   (random geometry too). A column that vanishes identically (the first links'
   parameters about axes that do not move, those gravity cannot see, parallel
   axes' XX, XY, ...: programs.drop_ineffective's test, here on all columns at
   once) is dropped; a column that is a combination of earlier ones (the particular
   cases of parallel and orthogonal consecutive axes and of gravity's direction that
   step 1 leaves, and the drive parameters: Ia_1 and ZZR_1 share one column when
   joint 1 is revolute) is removed and its parameter added to them with the
   coefficients of the combination. A coefficient must be the same number at three
   independent geometry draws, or such a number times one of the spec's parameters,
   a product or a ratio of two, or an inverse (g, a2, a2*d3, l1/l3); otherwise the
   column stays, is listed as unresolved, and :func:`check` reports the rank deficit.

:func:`check` then tests the result numerically, at the spec's values (random
values for symbolic parameters): the numeric rank of Y stacked over random
samples equals the number of base parameters, and Yb beta_b = Y beta for random
beta.
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.compile.numeric import compile_kernel
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec
from robotspec.dynamics.joint_frames import INERTIAL_NAMES, base_gravity, fixed_entries, joint_frames
from robotspec.dynamics.newton_euler import Numeric, generalized_forces, group_base_parameters, rnea
from robotspec.identify.regressor import DRIVE_NAMES, StandardParameter, parameter_name, spec_frame_bodies



@dataclass(frozen=True)
class BaseParameter:
    """One base parameter: the column of joint-frame slot (link, kind), or of a drive parameter.

    ``definition`` is its formula in the standard parameters' symbols and the
    spec's parameters; ``value`` the same at the spec's values of beta.
    """

    name: str
    symbol: sympy.Symbol
    link: int
    kind: str
    definition: sympy.Expr
    value: sympy.Expr


@dataclass(frozen=True)
class BaseParameters:
    standard: tuple[StandardParameter, ...]
    parameters: tuple[BaseParameter, ...]
    unresolved: tuple[str, ...]  # columns left dependent (no symbolic coefficient found)

    def __len__(self) -> int:
        return len(self.parameters)


# ----------------------------------------------------------------------------
# numeric columns of candidates (Newton-Euler on floats)


def _draw(rng: random.Random, free: Sequence[sympy.Symbol]) -> dict:
    return {s: rng.uniform(0.3, 1.3) for s in free}


class _Columns(np.ndarray):
    """One value per candidate column; ``x == 0`` (the recursions' zero test) is true when all are 0."""

    def __eq__(self, other):
        return bool(np.all(np.asarray(self) == other))

    __hash__ = None


class _Sampler:
    """All candidate columns at once: Newton-Euler on floats with each body entry a vector over the candidates.

    Candidate c is a one-hot body slot, motor inertia or damping coefficient
    (robotspec.dynamics.newton_euler.rnea on the Numeric builder, vectorized);
    Coulomb and offset columns are the friction basis on the joint.
    """

    def __init__(self, spec, frames, gravity, candidates, free):
        self.spec, self.frames, self.candidates = spec, frames, candidates
        self.inputs = [*free, *spec.coordinates]
        entries = [e for f in frames for e in (f.alpha, f.a, f.theta, f.d, *f.rates, *fixed_entries(f))]
        entries += list(gravity)
        entries += [f.friction.smooth if f.friction is not None and f.friction.smooth is not None else 1
                    for f in frames]
        self.kernel = compile_kernel({"entries": sympy.Matrix([[as_sympy(e) for e in entries]])}, self.inputs)
        c = len(candidates)
        self.bodies, self.motors, self.dampings = {}, {}, {}
        for f in frames:
            self.bodies[f.index] = [np.zeros(c).view(_Columns) for _ in range(10)]
            self.motors[f.index] = np.zeros(c).view(_Columns)
            self.dampings[f.index] = np.zeros(c).view(_Columns)
        for k, (link, kind) in enumerate(candidates):
            if kind in INERTIAL_NAMES:
                self.bodies[link][INERTIAL_NAMES.index(kind)][k] = 1.0
            elif kind == "Ia":
                self.motors[link][k] = 1.0
            elif kind == "fv":
                self.dampings[link][k] = 1.0

    def columns(self, point: Mapping, q, qd, qdd) -> np.ndarray:
        arguments = [float(point[s]) for s in self.inputs[:len(self.inputs) - len(q)]] + [float(x) for x in q]
        values = self.kernel(np.array(arguments))["entries"].reshape(-1).tolist()
        n = len(self.frames[0].rates) if self.frames else 0
        numeric, at = [], 0
        for f in self.frames:
            alpha, a, theta, d, *rates = values[at:at + 4 + n]
            at += 4 + n
            fixed = None
            if f.fixed is not None:
                fixed = (tuple(tuple(values[at + 3 * r:at + 3 * r + 3]) for r in range(3)), tuple(values[at + 9:at + 12]))
                at += 12
            numeric.append(replace(f, alpha=alpha, a=a, theta=theta, d=d, rates=tuple(rates), fixed=fixed,
                                   body=tuple(self.bodies[f.index]), motor=self.motors[f.index],
                                   damping=self.dampings[f.index], friction=None))
        gravity = values[at:at + 3]
        smooth = values[at + 3:]
        forces = rnea(Numeric, numeric, gravity, qd, qdd)
        forces = [np.asarray(x, dtype=float) * np.ones(len(self.candidates)) for x in forces]
        for k, (link, kind) in enumerate(self.candidates):
            if kind in ("fc", "f0"):
                j = next(i for i, f in enumerate(self.frames) if f.index == link)
                rate = sum(r * v for r, v in zip(numeric[j].rates, qd))
                basis = self.frames[j].friction.basis(rate, Numeric.sign, Numeric.tanh,
                                                      lambda _x, value=smooth[j]: value)
                forces[j][k] = basis["coulomb" if kind == "fc" else "offset"]
        stacked = np.array(forces)
        return np.array(generalized_forces(Numeric, numeric, list(stacked)))

    def stack(self, point: Mapping, rng: random.Random, count: int) -> np.ndarray:
        rows = []
        n = self.spec.n
        for _ in range(count):
            q = [rng.uniform(-math.pi, math.pi) for _ in range(n)]
            qd = [rng.uniform(-1, 1) for _ in range(n)]
            qdd = [rng.uniform(-1, 1) for _ in range(n)]
            rows.append(self.columns(point, q, qd, qdd))
        return np.vstack(rows)


def _dependency(W: np.ndarray, kept: list[int], j: int, scale: float) -> np.ndarray | None:
    """Coefficients x with W[:, kept] x = W[:, j], or None when column j is independent of them.

    A column below 1e-10 of ``scale`` (the largest column norm) is zero: x = 0.
    """
    target = W[:, j]
    norm = np.linalg.norm(target)
    if norm <= 1e-10 * scale:
        return np.zeros(len(kept))
    if not kept:
        return None
    x, *_ = np.linalg.lstsq(W[:, kept], target, rcond=None)
    residual = np.linalg.norm(W[:, kept] @ x - target)
    return x if residual <= 1e-7 * norm else None


def _symbolic_coefficient(values: Sequence[float], points: Sequence[Mapping], monomials) -> sympy.Expr | None:
    """A number, or a number times one monomial in the spec's parameters, equal to ``values`` at ``points``."""
    for monomial in monomials:
        ratios = [v / float(monomial.subs(p)) for v, p in zip(values, points)]
        if max(abs(r - ratios[0]) for r in ratios) <= 1e-7 * max(1.0, abs(ratios[0])):
            number = sympy.nsimplify(ratios[0], rational=True, tolerance=1e-9 * max(1.0, abs(ratios[0])))
            if abs(float(number) - ratios[0]) <= 1e-8 * max(1.0, abs(ratios[0])):
                return number * monomial
            return sympy.Float(ratios[0], 15) * monomial
    return None


def base_parameters(spec: RobotSpec, standard: Sequence[StandardParameter], values: Mapping | None = None,
                    seed: int = 0) -> BaseParameters:
    """The base parameters of ``spec`` for the standard parameters ``standard`` (module docstring).

    ``values`` ({symbol: value}, e.g. --set) is substituted into the geometry
    first; the formulas keep the other parameters as symbols.
    """
    values = dict(values or {})
    frames = joint_frames(spec, values)
    gravity = base_gravity(spec, values)
    bodies = spec_frame_bodies(spec, standard, values)
    symbolic = [replace(f, body=tuple(form.expression() for form in bodies[f.index]) if f.index in bodies
                        else (sympy.Integer(0),) * 10) for f in frames]
    grouped = group_base_parameters(symbolic)
    drives = {(p.link, p.kind): p for p in standard if p.kind in DRIVE_NAMES}
    candidates, formulas = [], []
    for f in grouped:
        for kind, formula in zip(INERTIAL_NAMES, f.body):
            if formula != 0:
                candidates.append((f.index, kind))
                formulas.append(sympy.expand(formula))
        for kind in DRIVE_NAMES:
            if (f.index, kind) in drives:
                candidates.append((f.index, kind))
                formulas.append(drives[f.index, kind].symbol)
    beta = {p.symbol for p in standard}
    free = sorted(set().union(*(as_sympy(e).free_symbols for f in frames for e in
                                (f.alpha, f.a, f.theta, f.d, *f.rates, *fixed_entries(f))),
                              *(as_sympy(g).free_symbols for g in gravity),
                              *(as_sympy(f.friction.smooth).free_symbols for f in frames
                                if f.friction is not None and f.friction.smooth is not None))
                  - set(spec.coordinates) - beta, key=str)
    rng = random.Random(seed)
    count = max(4, math.ceil(2.5 * len(candidates) / max(spec.n, 1)) + 2)
    points = [_draw(rng, free) for _ in range(3)]
    sampler = _Sampler(spec, frames, gravity, candidates, free)
    stacks, scales = [], []

    def stack(k):
        """The columns at geometry draw k, computed when first needed (draws 1 and 2 only for a relation)."""
        while len(stacks) <= k:
            W = sampler.stack(points[len(stacks)], rng, count)
            stacks.append(W)
            scales.append(max(float(np.max(np.linalg.norm(W, axis=0))), 1e-300) if W.size else 1.0)
        return stacks[k], scales[k]
    monomials = [sympy.Integer(1), *free, *(a * b for a, b in itertools.combinations_with_replacement(free, 2)),
                 *(1 / a for a in free), *(a / b for a, b in itertools.permutations(free, 2))]
    kept, unresolved = [], []
    for j in range(len(candidates)):
        found = [_dependency(*stack(0)[:1], kept, j, stack(0)[1])]
        if found[0] is not None:
            found += [_dependency(*stack(k)[:1], kept, j, stack(k)[1]) for k in (1, 2)]
        if any(x is None for x in found):
            kept.append(j)
            continue
        coefficients = []
        for position in range(len(kept)):
            column = [x[position] for x in found]
            if max(abs(v) for v in column) < 1e-9:
                continue
            coefficient = _symbolic_coefficient(column, points, monomials)
            if coefficient is None:
                break
            coefficients.append((kept[position], coefficient))
        else:
            for k, coefficient in coefficients:
                formulas[k] = sympy.expand(formulas[k] + coefficient * formulas[j])
            continue
        kept.append(j)
        unresolved.append(parameter_name(*reversed(candidates[j])))
    spec_values = {p.symbol: p.value for p in standard}
    result, names = [], {p.name for p in standard} | {p.name for p in spec.parameters}
    by_kind = {(p.link, p.kind): p for p in standard}
    for j in kept:
        link, kind = candidates[j]
        own = by_kind.get((link, kind))
        formula = formulas[j]
        if own is not None and formula == own.symbol:
            name = own.name
        else:
            name = parameter_name(f"{kind}R", link)
            while name in names:
                name += "o"
        names.add(name)
        result.append(BaseParameter(name, sympy.Symbol(name, real=True), link, kind, formula,
                                    sympy.expand(formula.xreplace(spec_values))))
    return BaseParameters(tuple(standard), tuple(result), tuple(unresolved))


# ----------------------------------------------------------------------------
# the numeric checks


@dataclass(frozen=True)
class BaseCheck:
    """The numeric checks of a base-parameter set (module docstring).

    ``rank`` is the numeric rank of Y stacked over ``samples`` random samples
    (columns scaled to unit norm, singular values below 1e-9 of the largest
    counted as zero, columns below 1e-10 of the largest left out as zero); ``error`` the largest |Yb beta_b - Y beta| relative to |Y beta|
    over the same samples, for random beta; ``sampled`` the parameters that had no
    value and were drawn from [0.5, 1.5].
    """

    samples: int
    rank: int
    count: int
    error: float
    sampled: tuple[str, ...]

    @property
    def rank_ok(self) -> bool:
        return self.rank == self.count

    @property
    def equal_ok(self) -> bool:
        return self.error <= 1e-9

    @property
    def ok(self) -> bool:
        return self.rank_ok and self.equal_ok


def numeric_rank(W: np.ndarray) -> int:
    """The rank of W with its columns scaled to unit norm, relative tolerance 1e-9."""
    norms = np.linalg.norm(W, axis=0)
    present = norms > 1e-10 * max(float(norms.max(initial=0.0)), 1e-300)
    scaled = W[:, present] / norms[present]
    if scaled.size == 0:
        return 0
    singular = np.linalg.svd(scaled, compute_uv=False)
    return int(np.sum(singular > 1e-9 * singular[0]))


def check(spec: RobotSpec, base: BaseParameters, kernel, values: Mapping, seed: int = 0) -> BaseCheck:
    """Rank and equality checks with ``kernel`` (Y and Yb compiled over q, qd, qdd and the free parameters).

    ``kernel.inputs`` are the coordinates, velocities, accelerations, then the
    parameters without a value in ``values``, which are drawn at random.
    """
    rng = np.random.default_rng(seed)
    n = spec.n
    extra = kernel.inputs[3 * n:]
    samples = max(6, math.ceil(3 * len(base.standard) / max(n, 1)))
    drawn = rng.uniform(0.5, 1.5, len(extra))
    rows = np.hstack([rng.uniform(-math.pi, math.pi, (samples, n)), rng.uniform(-1, 1, (samples, 2 * n)),
                      np.tile(drawn, (samples, 1))])
    out = kernel(rows)
    Y = out["Y"].reshape(samples * n, -1)
    Yb = out["Yb"].reshape(samples * n, -1)
    point = {**{s: float(as_sympy(v)) for s, v in values.items() if as_sympy(v).is_number},
             **dict(zip(extra, drawn))}
    beta = {p.symbol: rng.uniform(-1, 1) for p in base.standard}
    beta_b = np.array([float(as_sympy(p.definition).xreplace({**beta, **point})) for p in base.parameters])
    full = Y @ np.array([beta[p.symbol] for p in base.standard])
    error = float(np.max(np.abs(Yb @ beta_b - full)) / max(1.0, float(np.max(np.abs(full)))))
    return BaseCheck(samples, numeric_rank(Y), len(base.parameters), error, tuple(s.name for s in extra))
