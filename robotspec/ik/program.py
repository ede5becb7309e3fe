"""Generated inverse kinematics: a closed form (robotspec.ik.closed_form) as NumPy or C99.

Branches as axes. The closed form's two-branch steps (a sign sigma_i = +1, -1 each)
are the axes of the program: every value is computed once for each sign combination
it depends on, and for no other. A value that depends on no sign (the wrist centre,
an elbow angle that does not depend on the shoulder's branch) is computed once, one
that depends on sigma_1 and sigma_3 four times. NumPy holds such a value as one array
of shape (2 or 1 per sign, ..., N), the sign axes first and the batch last, so each
operation runs once over every branch at once by broadcasting; C unrolls it into one
variable per sign combination (``x_01``: sigma_i = +1 for the 0, -1 for the 1, in the
order of the signs the value depends on).

Flips. A step a cos q + b sin q = 0 (e = 0) has the roots (cos q, sin q) and (-cos q,
-sin q), q and q + pi; a step a d^2 + e = 0 has d and -d. When every later formula maps
to plus or minus itself under that flip (checked on the formulas, term by term: each
monomial's sign under cos q, sin q -> -cos q, -sin q), the later joints of the minus
branch are those of the plus branch transformed, without trigonometry: cos and sin of
a later angle each keep or change sign, giving q, q + pi, -q or pi - q (the PUMA's
wrist flip q4 + pi, -q5, q6 + pi), a prismatic value d or -d. Such a sign is never an
axis of the computation, only of the output.

Each step is printed from robotspec.ik.closed_form's data:

- pair: the kept pairs (S_i, C_i, D_i) combined, (cos q, sin q) = (sum C_i D_i,
  sum S_i D_i)/n, n the length of that vector, q = atan2(sin q, cos q). At a consistent
  pose C_i = D_i cos q and S_i = D_i sin q (Cramer), so the sums are (sum D_i^2)(cos q,
  sin q): each pair's atan2(S D, C D) weighted by D^2, exact, with no selection, and a
  pair that degenerates there (D_i = 0) weighs nothing. Where n = 0 (every pair
  degenerate) cos q = 1, sin q = 0;
- single: q = atan2(b, a) + sigma atan2(r, e), r = sqrt(max(a^2 + b^2 - e^2, 0)), written
  without trigonometry as cos q = (a e - sigma b r)/(a^2 + b^2), sin q =
  (b e + sigma a r)/(a^2 + b^2) (the angle-sum formulas), q = atan2(sin q, cos q); the
  branch is valid where a^2 + b^2 - e^2 >= -TOLERANCE (a^2 + b^2 + e^2); where
  a = b = 0 the joint is free and q = 0 (pi on a flip's minus branch);
- linear: d = -(sum e_i a_i)/(sum a_i^2) over the kept equations a_i d + e_i = 0 (each
  one's -e_i/a_i weighted by a_i^2, likewise);
- quadratic: d = (-b + sigma sqrt(max(b^2 - 4 a e, 0)))/(2a), valid likewise.

cos q and sin q of a solved angle are those of its step, not recomputed. Angles are
returned in (-pi, pi] (atan2's -pi moved to pi). The input T is the world pose of the
end effector, tool included; base^-1 T tool^-1 is formed first. A solution is valid
where its square roots' arguments are >= 0 (within TOLERANCE) and its values are
finite. Every expression of the closed form goes through
robotspec.compile.straightline.ExpressionPrinter, the printer of every generated
function, collected on the values that depend on no sign (so that products over
several branches come last), with one sympy CSE pass per step; written here are only
the glue lines: the clamped square roots, atan2, the guards and the validity flags.
NumPy works through the batch in blocks of CHUNK poses, each block's branches in one
buffer (reused from block to block) then copied into the (N, k, n) result, and releases
each array after its last use (``del``), so that the memory of one is that of the next:
fresh memory, not arithmetic, was most of the time (bench/README.md).
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass, field

import sympy

from robotspec import __version__
from robotspec.compile.escape import c_comment, c_identifier, python_text
from robotspec.compile.straightline import ExpressionPrinter
from robotspec.kinematics.model import angle_coordinates
from robotspec.ik.closed_form import ClosedForm, Definition, Step
from robotspec.spec.expr import as_sympy

TOLERANCE = 1e-10
"""A discriminant counts as >= 0 down to -TOLERANCE times the squared size of its terms."""
CHUNK = 4096
"""NumPy: poses per block, so that a block's arrays stay small and in the cache (bench/bench_ik.py)."""


@dataclass(frozen=True)
class IKProgram:
    """The generated ik's shape: k solutions of n coordinates, and whether angles wrap."""

    solutions: int
    coordinates: tuple[str, ...]
    angles: tuple[bool, ...]


# ----------------------------------------------------------------------------
# flips: which two-branch steps are a sign change of what follows


def _parity(expr, parity: dict) -> int | None:
    """+1 or -1 when every term of ``expr`` changes sign alike under ``parity`` ({atom: -1}),
    0 for zero, None when the terms disagree (or a flipped atom sits inside another function)."""
    expr = sympy.expand(as_sympy(expr))
    if expr == 0:
        return 0
    found = None
    for term in sympy.Add.make_args(expr):
        sign = 1
        for factor in sympy.Mul.make_args(term):
            base, exponent = factor.as_base_exp()
            if base in parity:
                if not exponent.is_Integer:
                    return None
                sign *= parity[base] ** int(exponent)
            elif any(a in parity for a in base.atoms(sympy.Symbol, sympy.cos, sympy.sin)) or \
                    any(a in parity for a in exponent.atoms(sympy.Symbol, sympy.cos, sympy.sin)):
                return None
        if found is None:
            found = sign
        elif found != sign:
            return None
    return found


def _agree(*constraints) -> int | None:
    """The one sign the nonzero constraints name (1 with none); None when they disagree."""
    values = {c for c in constraints if c != 0}
    if None in values or len(values) > 1:
        return None
    return values.pop() if values else 1


def _item_parity(item, parity: dict, angles: set) -> dict | None:
    """The parities of what ``item`` defines, given those of its inputs; None when not a flip."""
    if isinstance(item, Definition):
        out = {}
        for symbol, expr in zip(item.symbols, item.exprs):
            p = _parity(expr, parity)
            if p is None:
                return None
            out[symbol] = p or 1
        return out
    x = item.coordinate
    if item.kind == "pair":
        cos, sin = [], []
        for s, c, d in item.options:
            ps, pc, pd = (_parity(e, parity) for e in (s, c, d))
            if None in (ps, pc, pd):
                return None
            cos.append(pd * pc)
            sin.append(pd * ps)
        cos, sin = _agree(*cos), _agree(*sin)
    elif item.kind == "single":
        pa, pb, pe = (_parity(e, parity) for e in item.coefficients)
        if None in (pa, pb, pe):
            return None
        cos = _agree(pa * pe, pb)   # cos q = (a e - sigma b r)/(a^2 + b^2)
        sin = _agree(pb * pe, pa)   # sin q = (b e + sigma a r)/(a^2 + b^2)
    elif item.kind == "linear":
        value = _agree(*(None if None in (pa, pe) else pa * pe
                         for pa, pe in ((_parity(a, parity), _parity(e, parity)) for a, e in item.options)))
        return None if value is None else {x: value}
    else:
        pa, pb, pe = (_parity(e, parity) for e in item.coefficients)
        if None in (pa, pb, pe) or _agree(pa * pe, 1) is None or _agree(pb, 1) is None:
            return None  # the discriminant b^2 - 4 a e must stay, the branches must not swap
        return {x: pa or 1}
    if cos is None or sin is None:
        return None
    out = {sympy.cos(x): cos, sympy.sin(x): sin}
    if x in angles and (cos, sin) != (1, 1):
        out[x] = None  # the angle itself (outside cos and sin) is no sign change
    return out


def _flips(form: ClosedForm, angles: set) -> dict:
    """{sign index: {coordinate: its parity (cos, sin) or (sign,)}} for the two-branch steps
    whose minus branch is a flip of the plus branch through every later item (module docstring)."""
    flips = {}
    steps = [(position, item) for position, item in enumerate(form.order) if isinstance(item, Step)]
    for index, (position, item) in enumerate((p, i) for p, i in steps if i.sign is not None):
        x = item.coordinate
        if item.kind == "single" and sympy.expand(item.coefficients[2]) == 0:
            parity = {sympy.cos(x): -1, sympy.sin(x): -1, x: None}
        elif item.kind == "quadratic" and sympy.expand(item.coefficients[1]) == 0:
            parity = {x: -1}
        else:
            continue
        for later in form.order[position + 1:]:
            found = _item_parity(later, {k: v for k, v in parity.items() if v is not None}, angles)
            if found is None:
                break
            parity.update(found)
        else:
            if not any(v is None for k, v in parity.items() if k in _atoms(form, position)):
                flips[index] = {step.coordinate: (parity[sympy.cos(step.coordinate)], parity[sympy.sin(step.coordinate)])
                                if step.coordinate in angles else (parity[step.coordinate],)
                                for p, step in steps if p >= position}
    return flips


def _exprs(items):
    """The expressions of closed-form items (definitions' values, steps' options and coefficients)."""
    for item in items:
        exprs = item.exprs if isinstance(item, Definition) else \
            [e for option in item.options for e in option] + list(item.coefficients)
        yield from (as_sympy(e) for e in exprs)


def _atoms(form: ClosedForm, position: int) -> set:
    """The symbols outside cos and sin and the cos and sin atoms of the items after ``position``."""
    out: set = set()
    for e in _exprs(form.order[position + 1:]):
        trig = e.atoms(sympy.cos, sympy.sin)
        out |= trig | e.xreplace({a: sympy.Dummy() for a in trig}).free_symbols
    return out


# ----------------------------------------------------------------------------
# the program: lines over sign axes


@dataclass
class _Line:
    """``target`` = ``expr`` (stand-in symbols) over the sign axes ``axes`` (set by
    _Builder.add); ``glue`` a kind printed per language (root, angle, guard, valid) with
    its ``extra`` data."""

    target: str
    expr: sympy.Expr | None = None
    glue: str | None = None
    extra: dict = field(default_factory=dict)
    axes: frozenset = frozenset()


@dataclass
class _Program:
    lines: list[_Line] = field(default_factory=list)
    axes: dict = field(default_factory=dict)        # name -> frozenset of sign indices
    varying: set = field(default_factory=set)       # names that depend on T (arrays in NumPy)


class _Builder:
    """The lines of the closed form's program, in evaluation order (module docstring)."""

    def __init__(self, form: ClosedForm, base: sympy.Matrix, tool: sympy.Matrix):
        self.form = form
        self.base = base
        self.tool = tool
        self.counter = itertools.count()
        self.angles = _angles(form)
        self.coordinates = list(form.spec.coordinates)
        self.flips = _flips(form, self.angles)
        self.program = _Program()
        self.signs = [sympy.Symbol(f"_sigma{i}") for i in range(len(form.signs))]
        for i, sigma in enumerate(self.signs):
            self.program.axes[sigma.name] = frozenset() if i in self.flips else frozenset({i})

    def name(self, stem: str) -> str:
        return f"{stem}{next(self.counter)}"

    def axes_of(self, expr) -> tuple[frozenset, bool]:
        axes, varying = frozenset(), False
        for symbol in as_sympy(expr).free_symbols:
            axes |= self.program.axes.get(symbol.name, frozenset())
            varying |= symbol.name in self.program.varying
        return axes, varying

    def add(self, line: _Line, operands=()) -> sympy.Symbol:
        """Append ``line``; its axes and whether it varies from its expression and ``operands``."""
        axes, varying = self.axes_of(line.expr if line.expr is not None else 0)
        for operand in operands:
            more, moving = self.axes_of(operand)
            axes, varying = axes | more, varying or moving
        line.axes = axes
        self.program.lines.append(line)
        self.program.axes[line.target] = axes
        if varying:
            self.program.varying.add(line.target)
        return sympy.Symbol(line.target)

    def values(self, exprs, env: dict) -> list:
        """``exprs`` (symbols renamed by ``env``) as atoms: numbers and names kept, the rest
        assigned to new names, common subexpressions shared (one sympy CSE pass)."""
        exprs = [self.grouped(as_sympy(e).xreplace(env)) for e in exprs]
        replacements, reduced = sympy.cse(exprs, symbols=sympy.numbered_symbols("_cse"), optimizations=None)
        renamed: dict = {}
        for symbol, sub in replacements:
            renamed[symbol] = self.add(_Line(self.name("t"), sub.xreplace(renamed)))
        out = []
        for expr in reduced:
            expr = expr.xreplace(renamed)
            out.append(expr if expr.is_Atom else self.add(_Line(self.name("t"), expr)))
        return out

    def grouped(self, expr):
        """``expr`` collected on the symbols that depend on no sign, each coefficient's common
        factors taken out (sympy.factor_terms): the products over several branches come last."""
        expr = sympy.expand(expr)
        data = sorted((s for s in expr.free_symbols if not self.program.axes.get(s.name)), key=sympy.default_sort_key)
        if not data or not expr.is_Add:
            return self.factored(expr)
        collected = sympy.collect(expr, data, evaluate=False)
        return sympy.Add(*(self.factored(sympy.factor_terms(coefficient)) * key for key, coefficient in collected.items()))

    def factored(self, expr):
        """A sum with its most frequent factor taken out, recursively (a greedy Horner scheme;
        ties to the factor over more branches): x (sum of the terms with x, divided by x) + the rest."""
        if not expr.is_Add:
            return expr
        terms = sympy.Add.make_args(expr)
        counts: dict = {}
        for term in terms:
            for factor in sympy.Mul.make_args(term):
                base, exponent = factor.as_base_exp()
                if base.is_Symbol and exponent.is_Integer and exponent > 0:
                    counts[base] = counts.get(base, 0) + 1
        if not counts or max(counts.values()) < 2:
            return expr
        x = max(counts, key=lambda b: (counts[b], len(self.program.axes.get(b.name, ())), b.name))
        inside = [t for t in terms if any(f.as_base_exp()[0] == x for f in sympy.Mul.make_args(t))]
        rest = [t for t in terms if t not in inside]
        return x * self.factored(sympy.Add(*(t / x for t in inside))) + self.factored(sympy.Add(*rest))

    def used_after(self, index: int) -> set:
        """The symbols and the cos and sin atoms of the items after ``index`` of the order."""
        out: set = set()
        for e in _exprs(self.form.order[index + 1:]):
            out |= e.free_symbols | e.atoms(sympy.cos, sympy.sin)
        return out

    def inputs(self, env: dict) -> None:
        """T' = base^-1 T tool^-1 entries named for the target's symbols."""
        form = self.form
        t = sympy.Matrix(4, 4, lambda r, c: sympy.Symbol(f"_T{r}{c}") if r < 3 else (1 if r == c else 0))
        for r in range(3):
            for c in range(4):
                self.program.varying.add(f"_T{r}{c}")
        pose = (_inverse(self.base) * t * _inverse(self.tool)).applyfunc(sympy.expand)
        used = self.used_after(-1)
        if form.point is not None:
            point = pose * sympy.Matrix([*form.point, 1])
            pairs = [(s, e) for s, e in zip(form.target, point[:3]) if s in used]
        else:
            pairs = [(form.target[r, c], pose[r, c]) for r in range(3) for c in range(4) if form.target[r, c] in used]
        for (symbol, _), value in zip(pairs, self.values([e for _, e in pairs], {})):
            env[symbol] = value

    def build(self) -> tuple[dict, list]:
        """Run the order; ({coordinate: (value, cos q, sin q or None)}, the validity flag: a symbol or True)."""
        env: dict = {}
        self.inputs(env)
        solved: dict = {}
        valid = sympy.true
        sign = -1
        for index, item in enumerate(self.form.order):
            if isinstance(item, Definition):
                used = self.used_after(index)
                kept = [(s, e) for s, e in zip(item.symbols, item.exprs) if s in used]
                for (symbol, _), value in zip(kept, self.values([e for _, e in kept], env)):
                    env[symbol] = value
                continue
            if item.sign is not None:
                sign += 1
            sigma = (sympy.Integer(1) if sign in self.flips else self.signs[sign]) if item.sign is not None else None
            value, cos, sin, valid = getattr(self, item.kind)(item, env, sigma, valid)
            solved[item.coordinate] = (value, cos, sin)
            env[item.coordinate] = value
            if cos is not None:
                env[sympy.cos(item.coordinate)] = cos
                env[sympy.sin(item.coordinate)] = sin
            elif item.coordinate in self.angles:
                for function in (sympy.cos, sympy.sin):
                    if function(item.coordinate) in self.used_after(index):
                        env[function(item.coordinate)] = self.add(_Line(self.name("t"), function(value)))
        return solved, valid

    def angle(self, sin, cos) -> sympy.Symbol:
        return self.add(_Line(self.name("q"), None, "angle", {"sin": sin, "cos": cos}), (sin, cos))

    def guard(self, value, condition, otherwise) -> sympy.Symbol:
        """value, or ``otherwise`` (a number or a sign) where ``condition`` <= 0."""
        return self.add(_Line(self.name("c"), value, "guard", {"condition": condition,
                                                              "otherwise": as_sympy(otherwise)}),
                        (condition, otherwise))

    def root(self, disc) -> sympy.Symbol:
        return self.add(_Line(self.name("r"), disc, "root"))

    def validity(self, valid, disc, terms) -> sympy.Symbol:
        """valid and disc >= -TOLERANCE (sum of the squared terms)."""
        scale = sum((t * t for t in terms), sympy.Integer(0))
        operands = [disc, scale] + ([valid] if valid is not sympy.true else [])
        return self.add(_Line(self.name("v"), None, "valid", {"previous": valid, "disc": disc, "scale": scale}),
                        operands)

    def pair(self, step: Step, env, sigma, valid):
        """(cos q, sin q) = (sum C D, sum S D)/n over the options, n the length (module docstring)."""
        flat = self.values([x for s, c, d in step.options for x in (d, s, c)], env)
        options = [flat[i:i + 3] for i in range(0, len(flat), 3)]
        s = self.add(_Line(self.name("sn"), sympy.Add(*(s * d for d, s, _ in options))))
        c = self.add(_Line(self.name("cs"), sympy.Add(*(c * d for d, _, c in options))))
        norm = self.add(_Line(self.name("n"), sympy.sqrt(s * s + c * c)))
        cos = self.guard(c / norm, norm, 1)
        sin = self.guard(s / norm, norm, 0)
        return self.angle(sin, cos), cos, sin, valid

    def single(self, step: Step, env, sigma, valid):
        a, b, e = self.values(step.coefficients, env)
        disc = self.add(_Line(self.name("disc"), a * a + b * b - e * e))
        valid = self.validity(valid, disc, [a, b, e])
        root = self.root(disc)
        size = self.add(_Line(self.name("den"), a * a + b * b))
        # where a = b = 0 the joint is free: q = 0; a flip's minus branch (e = 0): (-1, 0), q = pi
        free = sigma if sympy.expand(step.coefficients[2]) == 0 else 1
        cos = self.guard((a * e - sigma * b * root) / size, size, free)
        sin = self.guard((b * e + sigma * a * root) / size, size, 0)
        return self.angle(sin, cos), cos, sin, valid

    def linear(self, step: Step, env, sigma, valid):
        """d = -(sum e a)/(sum a^2) over the options (module docstring)."""
        flat = self.values([x for a, e in step.options for x in (a, e)], env)
        options = [flat[i:i + 2] for i in range(0, len(flat), 2)]
        value = -sympy.Add(*(e * a for a, e in options)) / sympy.Add(*(a * a for a, _ in options))
        return self.add(_Line(self.name("q"), value)), None, None, valid

    def quadratic(self, step: Step, env, sigma, valid):
        a, b, e = self.values(step.coefficients, env)
        disc = self.add(_Line(self.name("disc"), b * b - 4 * a * e))
        valid = self.validity(valid, disc, [b, 2 * a, 2 * e])
        root = self.root(disc)
        return self.add(_Line(self.name("q"), (-b + sigma * root) / (2 * a))), None, None, valid


GLUE = {"root": ("np.sqrt(np.maximum({e}, 0.0))", "sqrt(fmax({e}, 0.0))"),
        "angle": ("np.arctan2({sin}, {cos})", "wrap_angle(atan2({sin}, {cos}))"),
        "guard": ("np.where({condition} <= 0.0, {otherwise}, {e})", "({condition} <= 0.0) ? {otherwise} : {e}"),
        "valid": ("{previous} & ({disc} >= -%r*({scale}))" % TOLERANCE,
                  "{previous} && ({disc} >= -%r*({scale}))" % TOLERANCE)}
"""The glue lines, (NumPy, C): a clamped square root, atan2 into (-pi, pi], a guarded value, a validity flag."""


def _right(line: _Line, text, lang: str) -> str:
    """The right-hand side of ``line`` in ``lang``, ``text`` printing its expressions."""
    values = {key: ("True" if lang == "numpy" else "1") if value is sympy.true else text(value)
              for key, value in line.extra.items()}
    if line.expr is not None:
        values["e"] = text(line.expr)
    return values["e"] if line.glue is None else GLUE[line.glue][lang == "c"].format(**values)


def _flipped(parity: tuple[int, ...], value: str, lang: str) -> str | None:
    """A flipped joint value without trigonometry (module docstring), None when unchanged:
    ``parity`` (cos, sin)'s signs of an angle, q + pi = q - copysign(pi, q), -q or pi - q =
    copysign(pi, q) - q, each in [-pi, pi] and then wrapped; (sign,) of a prismatic value: -d."""
    if all(p > 0 for p in parity):
        return None
    if len(parity) == 1 or parity == (1, -1):
        return f"-{value}"
    copysign = "np.copysign(np.pi, " if lang == "numpy" else "copysign(3.141592653589793, "
    return f"{value} - {copysign}{value})" if parity == (-1, -1) else f"{copysign}{value}) - {value}"


def _compose(parities) -> tuple[int, ...]:
    parities = list(parities)
    if not parities:
        return ()
    return tuple(int(sympy.prod(p[k] for p in parities)) for k in range(len(parities[0])))


class _Names(dict):
    """Printer names: the overrides given, every other symbol by its own name."""

    def __missing__(self, key):
        return key.name


class _Printer:
    """The lines of a :class:`_Builder` as NumPy (numpy_lines) or C (c_lines) (module docstring)."""

    def __init__(self, builder: _Builder):
        self.builder = builder
        self.program = builder.program
        self.signs = len(builder.signs)

    # -- NumPy: one array per value, the sign axes first, the batch last
    def numpy_names(self) -> _Names:
        names = _Names({sympy.Symbol(f"_T{r}{c}"): f"Tc[{r}, {c}]" for r in range(3) for c in range(4)})
        for i, sigma in enumerate(self.builder.signs):
            names[sigma] = f"_SIGN{i}"
        return names

    def numpy_lines(self, solved, valid) -> list[str]:
        names = self.numpy_names()
        text = ExpressionPrinter("numpy", names)
        out = []
        for line in self.program.lines:
            out += self.numpy_statements(line, text)
        out += self.numpy_leaves(solved, valid, text)
        return _released(out, set(self.program.axes))

    def numpy_statements(self, line: _Line, text) -> list[str]:
        """One line as NumPy; a guard or an angle of an array fixed in place (np.copyto)."""
        target, varying = line.target, line.target in self.program.varying
        if line.glue == "guard" and varying and not line.expr.is_Atom:
            return [f"{target} = {text(line.expr)}", f"np.copyto({target}, {text(line.extra['otherwise'])}, "
                                                     f"where={text(line.extra['condition'])} <= 0.0)"]
        out = [f"{target} = {_right(line, text, 'numpy')}"]
        if line.glue == "angle":  # atan2's -pi to pi
            out.append(f"np.copyto({target}, np.pi, where={target} <= -np.pi)" if varying else
                       f"{target} = np.where({target} <= -np.pi, np.pi, {target})")
        return out

    def numpy_leaves(self, solved, valid, text) -> list[str]:
        builder = self.builder
        flips = builder.flips
        out = []
        for combination in itertools.product((0, 1), repeat=len(flips)):
            minus = dict(zip(sorted(flips), combination))
            index = [f"{minus[i]}:{minus[i] + 1}" if i in flips else ":" for i in range(self.signs)]
            for j, x in enumerate(builder.coordinates):
                value = text(solved[x][0])
                parity = _compose(flips[i][x] for i, bit in minus.items() if bit and x in flips[i])
                target = f"Q[{', '.join(index + [str(j)])}]"
                flipped = _flipped(parity, value, "numpy")
                out.append(f"{target} = {value if flipped is None else flipped}")
                if flipped is not None and len(parity) == 2:
                    out.append(f"np.copyto({target}, np.pi, where={target} <= -np.pi)")
            out.append(f"V[{', '.join(index) or '...'}] = {'True' if valid is sympy.true else text(valid)}")
        return out

    # -- C: one variable per sign combination
    def copies(self, axes: frozenset):
        order = sorted(axes)
        for bits in itertools.product((0, 1), repeat=len(order)):
            yield dict(zip(order, bits))

    def c_names(self, assignment: dict) -> tuple[_Names, dict]:
        names = _Names({sympy.Symbol(f"_T{r}{c}"): f"T[{4 * r + c}]" for r in range(3) for c in range(4)})
        signs = {sigma: sympy.Integer(-1 if assignment.get(i) else 1) for i, sigma in enumerate(self.builder.signs)}
        return names, signs

    def c_name(self, name: str, assignment: dict) -> str:
        axes = self.program.axes.get(name)
        if not axes:
            return name
        return name + "_" + "".join(str(assignment[i]) for i in sorted(axes))

    def c_text(self, expr, assignment: dict) -> str:
        expr = as_sympy(expr)
        names, signs = self.c_names(assignment)
        expr = expr.xreplace(signs)
        for symbol in expr.free_symbols:
            if symbol.name in self.program.axes:
                names[symbol] = self.c_name(symbol.name, assignment)
        return ExpressionPrinter("c", names)(expr)

    def c_lines(self, solved, valid) -> list[str]:
        out = []
        for line in self.program.lines:
            for assignment in self.copies(line.axes):
                target = self.c_name(line.target, assignment)
                kind = "int" if line.glue == "valid" else "double"
                out.append(f"const {kind} {target} = {_right(line, lambda e, a=assignment: self.c_text(e, a), 'c')};")
        out += self.c_leaves(solved, valid)
        return out

    def c_leaves(self, solved, valid) -> list[str]:
        builder = self.builder
        flips = builder.flips
        n = len(builder.coordinates)
        out = []
        for k, signs in enumerate(builder.form.branch_signs()):
            assignment = {i: int(s < 0) for i, s in enumerate(signs)}
            for j, x in enumerate(builder.coordinates):
                value = self.c_text(solved[x][0], assignment)
                parity = _compose(flips[i][x] for i in flips if assignment[i] and x in flips[i])
                flipped = _flipped(parity, value, "c")
                if flipped is not None:
                    value = f"wrap_angle({flipped})" if len(parity) == 2 else flipped
                out.append(f"q[{k * n + j}] = {value};")
            check = " && ".join(f"isfinite(q[{k * n + j}])" for j in range(n))
            flag = "1" if valid is sympy.true else self.c_text(valid, assignment)
            out.append(f"valid[{k}] = {flag} && {check};")
            out.append(f"found += valid[{k}];")
        return out


def _released(lines: list[str], names: set) -> list[str]:
    """``lines`` with ``del`` after the last use of each of ``names``: an array's memory is
    reused by the next one instead of every temporary of the batch staying alive to the end."""
    last = {}
    for i, line in enumerate(lines):
        for token in re.findall(r"[A-Za-z_]\w*", line):
            if token in names:
                last[token] = i
    out = []
    for i, line in enumerate(lines):
        out.append(line)
        dead = sorted((name for name, at in last.items() if at == i), key=lambda x: (len(x), x))
        if dead:
            out.append(f"del {', '.join(dead)}")
    return out


def _inverse(h: sympy.Matrix) -> sympy.Matrix:
    r = h[:3, :3].T
    return sympy.Matrix(sympy.BlockMatrix([[r, -r * h[:3, 3]], [sympy.zeros(1, 3), sympy.ones(1, 1)]]))


def _angles(form: ClosedForm) -> set:
    return angle_coordinates(form.spec)


def _shape(form: ClosedForm) -> IKProgram:
    coordinates = form.spec.coordinates
    return IKProgram(form.solutions, tuple(q.name for q in coordinates), tuple(q in _angles(form) for q in coordinates))


def _sign_constants(m: int) -> list[str]:
    """_SIGN<i>: sigma_i = (+1, -1) along axis i of the arrays (the batch axis last)."""
    return [f"_SIGN{i} = np.array([1.0, -1.0]).reshape({(1,) * i + (2,) + (1,) * (m - i)!r})" for i in range(m)]


def numpy_source(form: ClosedForm, base, tool, header: bool = True) -> str:
    """The NumPy module text of ``ik(T)`` (module docstring); ``header``: the docstring."""
    builder = _Builder(form, sympy.Matrix(base), sympy.Matrix(tool))
    solved, valid = builder.build()
    shape = _shape(form)
    k, n, m = shape.solutions, len(shape.coordinates), len(form.signs)
    body = _Printer(builder).numpy_lines(solved, valid)
    out = []
    if header:
        out += ['"""' + _doc(form, "numpy") + '"""', ""]
    out += ["import numpy as np", "", f"COORDINATES = {shape.coordinates!r}", f"SOLUTIONS = {k}",
            f"BRANCHES = {tuple(_branch_names(form))!r}", *_sign_constants(m), "", "",
            f"CHUNK = {CHUNK}", "", "",
            "def ik(T):",
            '    """Every closed-form solution reaching the pose T ((4, 4) or (N, 4, 4), world frame, tool included).',
            "",
            f"    Returns (q, valid): q of shape ({k}, {n}) or (N, {k}, {n}), solution i the branch BRANCHES[i]; valid",
            f"    ({k},) or (N, {k}), False where a square root's argument is negative (out of reach).",
            '    """',
            "    T = np.asarray(T, dtype=float)",
            "    single = T.ndim == 2",
            "    if T.shape[-2:] != (4, 4) or T.ndim not in (2, 3):",
            "        raise ValueError(f'expected T of shape (4, 4) or (N, 4, 4); got {T.shape}')",
            "    T = T.reshape(-1, 4, 4)",
            "    N = T.shape[0]",
            "    Tc = np.ascontiguousarray(np.moveaxis(T, 0, -1))",
            f"    q = np.empty((N, {k}, {n}))",
            f"    valid = np.empty((N, {k}), dtype=bool)",
            f"    Q = np.empty({(2,) * m!r} + ({n}, min(N, CHUNK)))",
            f"    V = np.empty({(2,) * m!r} + (min(N, CHUNK),), dtype=bool)",
            "    for start in range(0, N, CHUNK):",
            "        size = min(CHUNK, N - start)",
            "        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):",
            "            _block(Tc[..., start:start + size], Q[..., :size], V[..., :size])",
            "        V[..., :size] &= np.isfinite(Q[..., :size]).all(axis=-2)",
            f"        q[start:start + size] = np.moveaxis(Q[..., :size].reshape({k}, {n}, size), -1, 0)",
            f"        valid[start:start + size] = V[..., :size].reshape({k}, size).T",
            "    if single:", "        return q[0], valid[0]", "    return q, valid", "", "",
            "def _block(Tc, Q, V):",
            '    """Q[..., j, :] = coordinate j of every branch, V its validity, for the poses Tc[r, c, :]."""']
    out += ["    " + line for line in body]
    out.append("")
    return "\n".join(out)


def c_source(form: ClosedForm, base, tool, prefix: str | None = None, header_name: str | None = None) -> dict[str, str]:
    """{"header": ..., "source": ...} of ``int <prefix>_ik(const double T[16], double q[k*n], int valid[k])``
    (``prefix`` default: the robot's name made a C identifier); without ``header_name`` one
    self-contained source."""
    builder = _Builder(form, sympy.Matrix(base), sympy.Matrix(tool))
    solved, valid = builder.build()
    shape = _shape(form)
    k, n = shape.solutions, len(shape.coordinates)
    prefix = c_identifier(form.spec.name) if prefix is None else prefix
    body = _Printer(builder).c_lines(solved, valid)
    signature = f"int {prefix}_ik(const double T[16], double q[{k * n}], int valid[{k}])"
    doc = ["/*", *(f" * {line}".rstrip() for line in _doc(form, "c").splitlines()), " */"]
    header = [*doc, f"#ifndef {prefix.upper()}_IK_H", f"#define {prefix.upper()}_IK_H", "",
              f"#define {prefix.upper()}_IK_SOLUTIONS {k}", f"#define {prefix.upper()}_IK_COORDINATES {n}", "",
              f"{signature};", "", f"#endif /* {prefix.upper()}_IK_H */", ""]
    source = ["#include <math.h>", *([f'#include "{header_name}"'] if header_name else []), "",
              "static double wrap_angle(double q)  /* atan2's [-pi, pi] into (-pi, pi] */", "{",
              "    const double pi = 3.141592653589793;", "    return q <= -pi ? q + 2.0*pi : q;", "}",
              "", signature, "{", "    int found = 0;"]
    source += ["    " + line for line in body]
    source += ["    return found;", "}", ""]
    if header_name is None:
        return {"source": "\n".join(header) + "\n" + "\n".join(source)}
    return {"header": "\n".join(header), "source": "\n".join(source)}


def _branch_names(form: ClosedForm) -> list[str]:
    from robotspec.ik.branches import branch_name
    return [branch_name(form, signs) for signs in form.branch_signs()]


def _doc(form: ClosedForm, lang: str) -> str:
    spec = form.spec
    name = (python_text if lang == "numpy" else c_comment)(spec.name)
    shape = _shape(form)
    lines = [f"{name}: closed-form inverse kinematics ik(T), generated by robotspec {__version__}.",
             "Do not edit: regenerate with `robotspec codegen --what ik`.",
             "",
             f"Coordinates: {', '.join(shape.coordinates)}; {shape.solutions} solutions (branches):"]
    lines += [f"  {i}: {b}" for i, b in enumerate(_branch_names(form))]
    lines += ["T: the end effector's pose in the world frame (tool included), 4 x 4"
              + (" row-major." if lang == "c" else "."),
              "Angles in (-pi, pi] rad; lengths in the spec's units. A solution is not valid where its",
              "formulas have no real value (the pose is out of reach on that branch)."]
    return "\n".join(lines) + "\n"
