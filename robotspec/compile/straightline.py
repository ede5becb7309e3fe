"""Straight-line programs: named assignments, then output matrices; their optimization.

A :class:`Program` is what the code generators print: assignments
``x_k = expression`` in execution order, then named output matrices whose
entries are expressions of the inputs and the assigned symbols.
:func:`optimize` prepares one for printing (parameter hoisting, one CSE pass).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.compile.opcount import OpCount, count_expr


@dataclass(frozen=True)
class Program:
    """Assignments in execution order, then output matrices over inputs and assigned symbols."""

    assignments: tuple[tuple[sympy.Symbol, sympy.Expr], ...]
    outputs: Mapping[str, sympy.ImmutableMatrix]

    def live(self, names: Iterable[str] | None = None) -> tuple[tuple[sympy.Symbol, sympy.Expr], ...]:
        """The assignments that the outputs ``names`` (default: all) depend on, in order."""
        names = list(self.outputs) if names is None else list(names)
        needed: set[sympy.Symbol] = set()
        for name in names:
            for entry in self.outputs[name]:
                needed |= entry.free_symbols
        kept = []
        for symbol, expr in reversed(self.assignments):
            if symbol in needed:
                kept.append((symbol, expr))
                needed |= expr.free_symbols
        return tuple(reversed(kept))

    def count(self, names: Iterable[str] | None = None) -> OpCount:
        """Operations of the live assignments and the output entries of ``names``."""
        names = list(self.outputs) if names is None else list(names)
        total = sum((count_expr(expr) for _, expr in self.live(names)), OpCount())
        for name in names:
            total = total + sum((count_expr(entry) for entry in self.outputs[name]), OpCount())
        return total


def program_from_matrices(matrices: Mapping[str, sympy.Matrix], prefix: str) -> Program:
    """A Program for any {name: sympy matrix}, by one sympy CSE pass over all entries."""
    names = list(matrices)
    flat = [e for name in names for e in sympy.ImmutableMatrix(matrices[name])]
    replacements, reduced = sympy.cse(flat, symbols=sympy.numbered_symbols(prefix), optimizations=None)
    outputs, at = {}, 0
    for name in names:
        rows, cols = sympy.ImmutableMatrix(matrices[name]).shape
        outputs[name] = sympy.ImmutableMatrix(rows, cols, reduced[at:at + rows * cols])
        at += rows * cols
    return Program(tuple(replacements), outputs)


def optimize(program: Program, inputs: set) -> Program:
    """Parameter hoisting, then one CSE pass over everything; names x<k> and k<k>.

    1. Every subexpression free of the inputs (q, qd, qdd) is moved into the
       parameter block: in a sum or product the input-free terms or factors are
       combined into one block symbol.
    2. sympy's CSE over all remaining right-hand sides and output entries shares
       the products and sums they have in common.
    3. Single-symbol assignments are propagated; the block comes first, then the
       per-configuration lines, each renamed in order.
    """
    hoister = _Hoister(inputs)
    rewritten = []
    for symbol, expr in program.assignments:
        if expr.free_symbols & hoister.varying:
            rewritten.append((symbol, hoister.hoist(expr)))
            hoister.varying.add(symbol)
        else:
            hoister.fixed.append((symbol, expr))
    outputs = {name: matrix.applyfunc(hoister.hoist) for name, matrix in program.outputs.items()}
    body, outputs = _cse(rewritten, outputs)
    alias: dict = {}
    fixed = _propagate(hoister.fixed, alias)
    body = _propagate(body, alias)
    return _rename(fixed, body, {name: m.xreplace(alias) for name, m in outputs.items()})


class _Hoister:
    def __init__(self, inputs):
        self.varying = set(inputs)
        self.fixed: list[tuple[sympy.Symbol, sympy.Expr]] = []
        self._names: dict[sympy.Expr, sympy.Symbol] = {}

    def block(self, expr):
        """A block symbol for an input-free expression (atoms and constants stay as they are)."""
        if expr.is_Atom or (-expr).is_Atom or expr.is_number:
            return expr
        if expr in self._names:
            return self._names[expr]
        symbol = sympy.Symbol(f"h{len(self._names)}")
        self._names[expr] = symbol
        self.fixed.append((symbol, expr))
        return symbol

    def hoist(self, expr):
        if expr.is_Atom:
            return expr
        if not expr.free_symbols & self.varying:
            return self.block(expr)
        if expr.is_Add or expr.is_Mul:
            fixed = [a for a in expr.args if not a.free_symbols & self.varying]
            moving = [self.hoist(a) for a in expr.args if a.free_symbols & self.varying]
            if expr.is_Mul:
                if any(not a.is_Number for a in fixed):
                    fixed = [self.block(expr.func(*fixed))]
            elif fixed:
                fixed = [self.block(expr.func(*fixed))]
            return expr.func(*fixed, *moving)
        return expr.func(*(self.hoist(a) for a in expr.args))


def _cse(assignments, outputs):
    names = list(outputs)
    flat = [e for _, e in assignments] + [e for name in names for e in outputs[name]]
    replacements, reduced = sympy.cse(flat, symbols=sympy.numbered_symbols("c"), optimizations=None, order="none")
    # replacements are computed from the program's own symbols, so each goes right before its first use
    body = _interleave(replacements, [(s, e) for (s, _), e in zip(assignments, reduced)])
    at, new_outputs = len(assignments), {}
    for name in names:
        rows, cols = outputs[name].shape
        new_outputs[name] = sympy.ImmutableMatrix(rows, cols, reduced[at:at + rows * cols])
        at += rows * cols
    return body, new_outputs


def _interleave(replacements, assignments):
    """Each CSE replacement right before the first line that uses it; the rest (used by outputs) last."""
    pending = list(replacements)
    lines, known = [], set()
    for symbol, expr in assignments:
        _emit_needed(expr.free_symbols, pending, lines, known)
        lines.append((symbol, expr))
        known.add(symbol)
    return lines + pending


def _emit_needed(needed, pending, lines, known):
    for symbol, expr in list(pending):
        if symbol in needed and symbol not in known:
            _emit_needed(expr.free_symbols, pending, lines, known)
            lines.append((symbol, expr))
            known.add(symbol)
            pending.remove((symbol, expr))


def _propagate(lines, alias):
    """Drop lines that assign a lone (possibly negated) symbol or number, inlining them via ``alias``."""
    kept = []
    for symbol, expr in lines:
        expr = expr.xreplace(alias)
        if expr.is_Atom or (-expr).is_Atom:
            alias[symbol] = expr
        else:
            kept.append((symbol, expr))
    return kept


def _rename(fixed, body, outputs) -> Program:
    live = Program(tuple(fixed) + tuple(body), outputs).live()
    fixed_symbols = {s for s, _ in fixed}
    mapping, lines, counters = {}, [], {"k": 0, "x": 0}
    for symbol, expr in live:
        kind = "k" if symbol in fixed_symbols else "x"
        mapping[symbol] = sympy.Symbol(f"{kind}{counters[kind]}")
        counters[kind] += 1
        lines.append((mapping[symbol], expr.xreplace(mapping)))
    return Program(tuple(lines), {name: m.xreplace(mapping) for name, m in outputs.items()})


def with_partials(program: Program, name: str, variables, prefix: str) -> tuple[Program, list]:
    """The program extended by forward-mode differentiation, and d(output)/d(v) for each v.

    Each assignment s = e(t, ...) gains s_v = sum_t de/dt t_v (the chain rule; t_v is 1 for
    v itself, 0 for another input, and zero derivatives are never written), placed right
    after s. Returns (program, [matrix of d outputs[name] / d v for v in variables]).
    """
    variables = list(variables)
    assigned = {symbol for symbol, _ in program.assignments}
    partial: list[dict] = [{} for _ in variables]
    counter = iter(range(10**9))

    def derivative(expr, j):
        total = sympy.Integer(0)
        for t in expr.free_symbols:
            rate = sympy.Integer(1) if t == variables[j] else partial[j].get(t, 0) if t in assigned else 0
            if rate != 0:
                total += sympy.diff(expr, t) * rate
        return total

    lines = []
    for symbol, expr in program.assignments:
        lines.append((symbol, expr))
        for j in range(len(variables)):
            value = derivative(expr, j)
            if value != 0:
                derived = sympy.Symbol(f"{prefix}{next(counter)}")
                partial[j][symbol] = derived
                lines.append((derived, value))
    matrices = [program.outputs[name].applyfunc(lambda e, j=j: derivative(e, j)) for j in range(len(variables))]
    return Program(tuple(lines), dict(program.outputs)), matrices


def coriolis_from_mass_matrix(program: Program, coordinates, velocities, prefix: str = "d") -> Program:
    """Add output "C" = C(q, qd) from the program's output "M" (Spong eq. 7.64).

    With A_kj = sum_i dM_ki/dq_j qd_i and Mdot = sum_j dM/dq_j qd_j, the Christoffel
    form C_kj = sum_i c_ijk qd_i, c_ijk = 1/2 (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k),
    is C = (Mdot + A - A^T) / 2 (M symmetric), so Mdot - 2C = A^T - A is skew.
    """
    extended, partials = with_partials(program, "M", coordinates, prefix)
    n = len(coordinates)
    qd = sympy.Matrix(velocities)
    mdot = sum((partials[j] * velocities[j] for j in range(n)), sympy.zeros(n, n))
    a = sympy.Matrix.hstack(*(partials[j] * qd for j in range(n)))
    coriolis = ((mdot + a - a.T) / 2).applyfunc(sympy.expand)
    return Program(extended.assignments, {**extended.outputs, "C": sympy.ImmutableMatrix(coriolis)})


# ----------------------------------------------------------------------------
# printing

_FUNCTIONS = {"sin": "sin", "cos": "cos", "tan": "tan", "asin": "asin", "acos": "acos", "atan": "atan",
              "atan2": "atan2", "exp": "exp", "log": "log", "tanh": "tanh"}
_MODULE = {"numpy": "np.", "python": "math.", "c": ""}


class ExpressionPrinter:
    """Expression text in one language; operations exactly as robotspec.compile.opcount counts them."""

    def __init__(self, lang: str, names: Mapping[sympy.Symbol, str]):
        self.lang = lang
        self.names = names
        self.module = _MODULE[lang]

    def __call__(self, e) -> str:
        if e.is_Symbol:
            return self.names[e]
        if e.is_number:
            return self.literal(e)
        if e.is_Add:
            terms = e.as_ordered_terms()
            text = self(terms[0])
            for term in terms[1:]:
                if term.could_extract_minus_sign():
                    text += " - " + self(-term)
                else:
                    text += " + " + self(term)
            return text
        if e.is_Mul:
            return self.product(e)
        if e.is_Pow:
            return self.power(e)
        name = type(e).__name__
        if name == "sign":
            return self.sign(e.args[0])
        if name == "Abs":
            return f"{ {'numpy': 'np.abs', 'python': 'math.fabs', 'c': 'fabs'}[self.lang]}({self(e.args[0])})"
        if name not in _FUNCTIONS:
            raise RobotspecError(f"cannot generate code for the function {name}")
        return f"{self.module}{_FUNCTIONS[name]}({', '.join(self(a) for a in e.args)})"

    def sign(self, x) -> str:
        """sign(x): -1, 0 or 1 (Coulomb friction)."""
        if self.lang == "numpy":
            return f"np.sign({self(x)})"
        text = self.factor(x)
        zero = "0.0" if self.lang == "c" else "0"
        return f"(({text} > {zero}) - ({text} < {zero}))" if self.lang == "c" else f"float(({text} > 0) - ({text} < 0))"

    def literal(self, e) -> str:
        value = float(e)
        if value.is_integer() and abs(value) < 2**53:
            text = f"{int(value)}.0" if self.lang == "c" else str(int(value))
        else:
            text = repr(value)
        return text

    def factor(self, e) -> str:
        """``e`` as an operand of * or /: parenthesized when a sum or negative."""
        text = self(e)
        if e.is_Add or text.startswith("-"):
            return f"({text})"
        return text

    def product(self, e) -> str:
        coefficient, factors = e.as_coeff_mul()
        sign = "-" if coefficient < 0 else ""
        coefficient = abs(coefficient)
        numerator, denominator = [], []
        for f in factors:
            if f.is_Pow and f.exp.is_Integer and f.exp < 0:
                denominator += [f.base] * int(-f.exp)
            else:
                numerator.append(f)
        parts = ([self.literal(coefficient)] if coefficient != 1 else []) + [self.factor(f) for f in numerator]
        text = "*".join(parts) if parts else ("1.0" if self.lang == "c" else "1")
        if denominator:
            below = "*".join(self.factor(f) for f in denominator)
            text += "/" + (f"({below})" if len(denominator) > 1 else below)
        return sign + text

    def power(self, e) -> str:
        base, exponent = e.args
        if exponent.is_Integer:
            repeated = "*".join([self.factor(base)] * abs(int(exponent)))
            if exponent > 0:
                return repeated
            one = "1.0" if self.lang == "c" else "1"
            return f"{one}/({repeated})" if abs(int(exponent)) > 1 else f"{one}/{repeated}"
        if exponent == sympy.Rational(1, 2):
            return f"{self.module}sqrt({self(base)})"
        if exponent == sympy.Rational(-1, 2):
            one = "1.0" if self.lang == "c" else "1"
            return f"{one}/{self.module}sqrt({self(base)})"
        if self.lang == "c":
            return f"pow({self(base)}, {self(exponent)})"
        return f"{self.factor(base)}**{self.factor(exponent)}"
