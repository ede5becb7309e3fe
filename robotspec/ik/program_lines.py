"""The generated inverse kinematics as lines over sign axes, in evaluation order.

Branches as axes. The closed form's two-branch steps (a sign sigma_i = +1, -1 each)
are the axes of the program: every value is computed once for each sign combination
it depends on, and for no other. A value that depends on no sign (the wrist centre,
an elbow angle that does not depend on the shoulder's branch) is computed once, one
that depends on sigma_1 and sigma_3 four times. A flip's sign (robotspec.ik.flips) is
no axis: the program computes the plus branch and the printer transforms it.

Each step becomes lines from robotspec.ik.steps' data:

- pair: the kept pairs (S_i, C_i, D_i) combined, (cos q, sin q) = (sum C_i D_i,
  sum S_i D_i)/n, n the length of that vector, q = atan2(sin q, cos q). At a consistent
  pose C_i = D_i cos q and S_i = D_i sin q (Cramer), so the sums are (sum D_i^2)(cos q,
  sin q): each pair's atan2(S D, C D) weighted by D^2, exact, with no selection, and a
  pair that degenerates there (D_i = 0) weighs nothing. Where n = 0 (every pair
  degenerate) cos q = 1, sin q = 0;
- single: q = atan2(b, a) + sigma atan2(r, e), r = sqrt(max(a^2 + b^2 - e^2, 0)), written
  without trigonometry as cos q = (a e - sigma b r)/(a^2 + b^2), sin q =
  (b e + sigma a r)/(a^2 + b^2) (the angle-sum formulas), q = atan2(sin q, cos q); the
  branch is valid where a^2 + b^2 - e^2 >= -TOLERANCE (a^2 + b^2 + e^2)
  (robotspec.ik.program_text); where a = b = 0 the joint is free and q = 0 (pi on a
  flip's minus branch);
- linear: d = -(sum e_i a_i)/(sum a_i^2) over the kept equations a_i d + e_i = 0 (each
  one's -e_i/a_i weighted by a_i^2, likewise);
- quadratic: d = (-b + sigma sqrt(max(b^2 - 4 a e, 0)))/(2a), valid likewise.

cos q and sin q of a solved angle are those of its step, not recomputed. The input T is
the world pose of the end effector, tool included; base^-1 T tool^-1 is formed first.
The expressions are collected on the values that depend on no sign (so that products
over several branches come last), with one sympy CSE pass per step; the glue (the
clamped square roots, atan2, the guards and the validity flags) is lines of its own
kind, printed per language by robotspec.ik.program_text.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import sympy

from robotspec.ik.flips import branch_flips, item_exprs
from robotspec.ik.steps import ClosedForm, Definition, Step
from robotspec.kinematics.model import angle_coordinates
from robotspec.spec.expr import as_sympy
from robotspec.spec.transforms import inverse_transform


@dataclass
class Line:
    """``target`` = ``expr`` (stand-in symbols) over the sign axes ``axes`` (set by
    LineBuilder.add); ``glue`` a kind printed per language (root, angle, guard, valid) with
    its ``extra`` data."""

    target: str
    expr: sympy.Expr | None = None
    glue: str | None = None
    extra: dict = field(default_factory=dict)
    axes: frozenset = frozenset()


@dataclass
class Program:
    """The lines in evaluation order, the sign axes of every name, and the names that vary with T."""

    lines: list[Line] = field(default_factory=list)
    axes: dict = field(default_factory=dict)        # name -> frozenset of sign indices
    varying: set = field(default_factory=set)       # names that depend on T (arrays in NumPy)


class LineBuilder:
    """The lines of the closed form's program, in evaluation order (module docstring)."""

    def __init__(self, form: ClosedForm, base: sympy.Matrix, tool: sympy.Matrix):
        self.form = form
        self.base = base
        self.tool = tool
        self.counter = itertools.count()
        self.angles = angle_coordinates(form.spec)
        self.coordinates = list(form.spec.coordinates)
        self.flips = branch_flips(form, self.angles)
        self.program = Program()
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

    def add(self, line: Line, operands=()) -> sympy.Symbol:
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
            renamed[symbol] = self.add(Line(self.name("t"), sub.xreplace(renamed)))
        out = []
        for expr in reduced:
            expr = expr.xreplace(renamed)
            out.append(expr if expr.is_Atom else self.add(Line(self.name("t"), expr)))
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
        for e in item_exprs(self.form.order[index + 1:]):
            out |= e.free_symbols | e.atoms(sympy.cos, sympy.sin)
        return out

    def inputs(self, env: dict) -> None:
        """T' = base^-1 T tool^-1 entries named for the target's symbols."""
        form = self.form
        t = sympy.Matrix(4, 4, lambda r, c: sympy.Symbol(f"_T{r}{c}") if r < 3 else (1 if r == c else 0))
        for r in range(3):
            for c in range(4):
                self.program.varying.add(f"_T{r}{c}")
        pose = (inverse_transform(self.base) * t * inverse_transform(self.tool)).applyfunc(sympy.expand)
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
                        env[function(item.coordinate)] = self.add(Line(self.name("t"), function(value)))
        return solved, valid

    def angle(self, sin, cos) -> sympy.Symbol:
        return self.add(Line(self.name("q"), None, "angle", {"sin": sin, "cos": cos}), (sin, cos))

    def guard(self, value, condition, otherwise) -> sympy.Symbol:
        """value, or ``otherwise`` (a number or a sign) where ``condition`` <= 0."""
        return self.add(Line(self.name("c"), value, "guard", {"condition": condition,
                                                              "otherwise": as_sympy(otherwise)}),
                        (condition, otherwise))

    def root(self, disc) -> sympy.Symbol:
        return self.add(Line(self.name("r"), disc, "root"))

    def validity(self, valid, disc, terms) -> sympy.Symbol:
        """valid and disc >= -TOLERANCE (sum of the squared terms)."""
        scale = sum((t * t for t in terms), sympy.Integer(0))
        operands = [disc, scale] + ([valid] if valid is not sympy.true else [])
        return self.add(Line(self.name("v"), None, "valid", {"previous": valid, "disc": disc, "scale": scale}),
                        operands)

    def pair(self, step: Step, env, sigma, valid):
        """(cos q, sin q) = (sum C D, sum S D)/n over the options, n the length (module docstring)."""
        flat = self.values([x for s, c, d in step.options for x in (d, s, c)], env)
        options = [flat[i:i + 3] for i in range(0, len(flat), 3)]
        s = self.add(Line(self.name("sn"), sympy.Add(*(s * d for d, s, _ in options))))
        c = self.add(Line(self.name("cs"), sympy.Add(*(c * d for d, _, c in options))))
        norm = self.add(Line(self.name("n"), sympy.sqrt(s * s + c * c)))
        cos = self.guard(c / norm, norm, 1)
        sin = self.guard(s / norm, norm, 0)
        return self.angle(sin, cos), cos, sin, valid

    def single(self, step: Step, env, sigma, valid):
        a, b, e = self.values(step.coefficients, env)
        disc = self.add(Line(self.name("disc"), a * a + b * b - e * e))
        valid = self.validity(valid, disc, [a, b, e])
        root = self.root(disc)
        size = self.add(Line(self.name("den"), a * a + b * b))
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
        return self.add(Line(self.name("q"), value)), None, None, valid

    def quadratic(self, step: Step, env, sigma, valid):
        a, b, e = self.values(step.coefficients, env)
        disc = self.add(Line(self.name("disc"), b * b - 4 * a * e))
        valid = self.validity(valid, disc, [b, 2 * a, 2 * e])
        root = self.root(disc)
        return self.add(Line(self.name("q"), (-b + sigma * root) / (2 * a))), None, None, valid
