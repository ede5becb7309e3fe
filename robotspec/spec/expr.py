"""Safe expression text -> sympy, by a whitelist walk of Python's ``ast``.

A spec is untrusted input, so nothing here calls ``eval``, ``sympify`` or
``parse_expr`` on user text. The grammar (spec-format.md, "Rules"):

    expr := number | pi | deg | NAME | expr (+ - * / **) expr | -expr | +expr
          | FUNC(expr, ...) | (expr)
    FUNC := sin cos tan asin acos atan atan2 sqrt exp log

``deg`` is pi/180. Integers and ratios of integers stay exact (``pi/2`` is
pi/2); a decimal literal becomes a sympy Float. Exponents must be numbers of
modest size so that ``9**9**9`` is refused before anything is computed.

The work an expression can cause is bounded before anything expensive runs:
its text is ASCII (Python folds ``ℓ1`` into ``l1``, ``ﬁ`` into ``fi``), its
syntax tree at most MAX_DEPTH deep, and its expanded form (the number of terms
``(a + b)**n`` becomes, :func:`expanded_terms`) at most MAX_TERMS. Values are
checked by :func:`numeric_value`, a float evaluation bottom-up with every
intermediate bounded by MAX_MAGNITUDE, so ``exp(exp(exp(100)))`` or
``((l**64)**64)**64`` stop at the first part that is too large instead of
running an arbitrary-precision evaluation.
"""

from __future__ import annotations

import ast
import difflib
import keyword
import math
import re
from collections.abc import Mapping

import sympy

FUNCTIONS: Mapping[str, tuple[object, int]] = {
    "sin": (sympy.sin, 1),
    "cos": (sympy.cos, 1),
    "tan": (sympy.tan, 1),
    "asin": (sympy.asin, 1),
    "acos": (sympy.acos, 1),
    "atan": (sympy.atan, 1),
    "atan2": (sympy.atan2, 2),
    "sqrt": (sympy.sqrt, 1),
    "exp": (sympy.exp, 1),
    "log": (sympy.log, 1),
}
CONSTANTS: Mapping[str, sympy.Expr] = {"pi": sympy.pi, "deg": sympy.pi / 180}
RESERVED = frozenset(FUNCTIONS) | frozenset(CONSTANTS)

MAX_TEXT = 2000          # characters in one expression
MAX_EXPONENT = 64        # |n| in x**n
MAX_INTEGER_DIGITS = 60  # digits of an integer literal
MAX_DEPTH = 32           # nesting of the syntax tree (operators, calls, parentheses)
MAX_TERMS = 100          # terms of the fully expanded expression (expanded_terms), any text read back
SPEC_MAX_TERMS = 24      # the same for a spec's own expressions, which every derivation multiplies out
MAX_MAGNITUDE = 1e50     # |value| of any number or computed part
DECIMAL = re.compile(r"(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")  # a number literal: decimal only


def name_problem(name) -> str | None:
    """Why ``name`` cannot name a parameter or coordinate, or None when it can.

    A name is an ASCII identifier (Python folds ``ℓ1`` into ``l1`` and ``ﬁ``
    into ``fi`` when it reads an expression, so other letters would alias),
    not a Python keyword (it could not be written in an expression), not a
    function or constant of the grammar, and not starting with ``_`` (kept
    for generated code).
    """
    if not isinstance(name, str) or not name:
        return "is not a name"
    foreign = next((char for char in name if not char.isascii()), None)
    if foreign is not None:
        return f"has the non-ASCII character '{foreign}' (U+{ord(foreign):04X}); expected ASCII letters, digits and _"
    if not name.isidentifier():
        return "is not an identifier (letters, digits and _, not starting with a digit)"
    if keyword.iskeyword(name):
        return "is a Python keyword"
    if name in RESERVED:
        return "is the name of a function or constant (" + ", ".join(sorted(RESERVED)) + ")"
    if name.startswith("_"):
        return "starts with '_' (reserved for generated code)"
    return None


def as_sympy(value) -> sympy.Basic:
    """A sympy object from a number or a sympy/symengine object; never parses text.

    The derivation modules convert their own values with this instead of
    sympy.sympify, so a string can never be read as an expression except by
    :func:`parse_expression`.
    """
    return sympy.sympify(value, strict=True)


class ExpressionError(ValueError):
    """Why an expression was refused; ``col`` is a 0-based offset into the text."""

    def __init__(self, message: str, col: int = 0):
        super().__init__(message)
        self.col = col


_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
}


def parse_expression(text: str | int | float, names: Mapping[str, sympy.Symbol],
                     max_terms: int = MAX_TERMS) -> sympy.Expr:
    """Parse ``text`` into a sympy expression whose free names are all in ``names``.

    >>> q1 = sympy.Symbol("q1")
    >>> parse_expression("q1 + pi/2", {"q1": q1})
    q1 + pi/2
    >>> parse_expression("90*deg", {})
    pi/2
    """
    result = _parse(text, names)
    terms = expanded_terms(result, max_terms)
    if terms > max_terms:
        raise ExpressionError(f"'{text}' expands to more than {max_terms} terms; "
                              "expected a smaller expression (write the sum out, or use a parameter)")
    try:
        numeric_value(result)
    except ExpressionError as exc:
        raise ExpressionError(f"'{text}' is not a finite real value: {exc}") from None
    return result


def _parse(text: str | int | float, names: Mapping[str, sympy.Symbol]) -> sympy.Expr:
    if isinstance(text, bool):
        raise ExpressionError("expected an expression, found a boolean")
    if isinstance(text, int):
        return sympy.Integer(text)
    if isinstance(text, float):
        return sympy.Float(text)
    if not isinstance(text, str):
        raise ExpressionError(f"expected an expression, found {type(text).__name__}")
    if len(text) > MAX_TEXT:
        raise ExpressionError(f"expression longer than {MAX_TEXT} characters")
    if not text.strip():
        raise ExpressionError("empty expression")
    foreign = next((i for i, char in enumerate(text) if not char.isascii()), None)
    if foreign is not None:
        raise ExpressionError(f"'{text}' has the non-ASCII character '{text[foreign]}' (U+{ord(text[foreign]):04X}); "
                              "expected ASCII names, numbers and operators", foreign)
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"cannot parse '{text}': {exc.msg}", max((exc.offset or 1) - 1, 0)) from None
    except (RecursionError, MemoryError, ValueError):
        raise ExpressionError(f"cannot parse '{text}': nested too deeply") from None
    try:
        return _Walker(names, text.strip()).visit(tree.body)
    except RecursionError:
        raise ExpressionError(f"cannot parse '{text}': nested too deeply") from None


class _Walker:
    """Turns a whitelisted AST into sympy; any other node is an ExpressionError."""

    def __init__(self, names: Mapping[str, sympy.Symbol], text: str):
        self.names = names
        self.text = text
        self.depth = 0

    def visit(self, node: ast.AST) -> sympy.Expr:
        method = getattr(self, "visit_" + type(node).__name__, None)
        if method is None:
            raise ExpressionError(f"{_describe(node)} is not allowed in an expression; "
                                  "expected numbers, names, + - * / ** and "
                                  + ", ".join(FUNCTIONS), getattr(node, "col_offset", 0))
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise ExpressionError(f"nested more than {MAX_DEPTH} levels deep", getattr(node, "col_offset", 0))
        try:
            return method(node)
        finally:
            self.depth -= 1

    def visit_Constant(self, node: ast.Constant) -> sympy.Expr:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ExpressionError(f"{_describe(node)} is not allowed in an expression; expected a number",
                                  node.col_offset)
        literal = ast.get_source_segment(self.text, node) or ""
        if not DECIMAL.fullmatch(literal):
            raise ExpressionError(f"'{literal}' is not a decimal number; numbers are written in decimal "
                                  "(digits, a point, an exponent: 16, 0.5, 1e-3), not as 0x10, 0b1, 0o7 or 1_000",
                                  node.col_offset)
        if isinstance(value, int):
            if len(str(abs(value))) > MAX_INTEGER_DIGITS:
                raise ExpressionError(f"integer literal longer than {MAX_INTEGER_DIGITS} digits", node.col_offset)
            return sympy.Integer(value)
        return sympy.Float(value)

    def visit_Name(self, node: ast.Name) -> sympy.Expr:
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        if node.id in self.names:
            return self.names[node.id]
        if node.id in FUNCTIONS:
            raise ExpressionError(f"function '{node.id}' used without arguments", node.col_offset)
        close = difflib.get_close_matches(node.id, list(self.names) + list(CONSTANTS), n=3, cutoff=0.5)
        hint = f"; did you mean {_or_list(close)}?" if close else "; declare it under 'parameters'"
        raise ExpressionError(f"undeclared name '{node.id}'{hint}", node.col_offset)

    def visit_UnaryOp(self, node: ast.UnaryOp) -> sympy.Expr:
        operand = self.visit(node.operand)
        if isinstance(node.op, ast.USub):
            return -operand
        if isinstance(node.op, ast.UAdd):
            return operand
        raise ExpressionError(f"operator {_describe(node.op)} is not allowed; expected + or -", node.col_offset)

    def visit_BinOp(self, node: ast.BinOp) -> sympy.Expr:
        left = self.visit(node.left)
        right = self.visit(node.right)
        if isinstance(node.op, ast.Pow):
            return _power(left, right, node)
        combine = _BINARY.get(type(node.op))
        if combine is None:
            raise ExpressionError(f"operator {_describe(node.op)} is not allowed; expected + - * / **",
                                  node.col_offset)
        if isinstance(node.op, ast.Div) and right == 0:
            raise ExpressionError("division by zero", node.col_offset)
        return combine(left, right)

    def visit_Call(self, node: ast.Call) -> sympy.Expr:
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            raise ExpressionError(f"calling {_describe(node.func)} is not allowed; expected one of "
                                  + ", ".join(FUNCTIONS), node.col_offset)
        function, arity = FUNCTIONS[node.func.id]
        if node.keywords or len(node.args) != arity or any(isinstance(a, ast.Starred) for a in node.args):
            raise ExpressionError(f"{node.func.id} takes {arity} argument{'s' if arity > 1 else ''}",
                                  node.col_offset)
        return function(*(self.visit(arg) for arg in node.args))


def numeric_value(expr: sympy.Basic, values: Mapping[sympy.Symbol, sympy.Basic] | None = None) -> float | None:
    """The float value of ``expr`` with ``values`` put in, or None while symbols remain.

    Evaluated bottom-up in IEEE doubles (what generated code and the numeric
    kernels compute in), each part checked as it is computed: every part that
    is constant (once ``values`` are in) must be finite, real and at most
    MAX_MAGNITUDE in size, or an :class:`ExpressionError` names it
    (``log(0)``, ``asin(2)``, ``1/(l - 1)`` at l = 1, ``exp(exp(100))``). The
    work is linear in the size of the tree: nothing is evaluated to arbitrary
    precision and no tower is ever built.
    """
    return _Evaluator(values or {}).value(expr)


class _Evaluator:
    """Float evaluation of a sympy tree with a check at every node (numeric_value)."""

    FUNCTIONS = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin, "acos": math.acos,
                 "atan": math.atan, "exp": math.exp, "log": math.log, "Abs": abs,
                 "atan2": math.atan2, "sign": lambda x: math.copysign(1.0, x) if x else 0.0}

    def __init__(self, values: Mapping[sympy.Symbol, sympy.Basic]):
        self.values = values
        self.cache: dict[sympy.Basic, float | None] = {}

    def value(self, expr) -> float | None:
        if expr in self.cache:
            return self.cache[expr]
        result = self.cache[expr] = self._checked(expr, self._compute(expr))
        return result

    def _checked(self, expr, result):
        if result is None:
            return None
        if isinstance(result, complex) or not math.isfinite(result):
            raise ExpressionError(f"{_short(expr)} is {'complex' if isinstance(result, complex) else 'not finite'}")
        if abs(result) > MAX_MAGNITUDE:
            raise ExpressionError(f"{_short(expr)} is larger than {MAX_MAGNITUDE:g} in magnitude")
        return result

    def _compute(self, expr):
        if expr.is_Symbol:
            return self.value(as_sympy(self.values[expr])) if expr in self.values else None
        if expr in (sympy.zoo, sympy.oo, -sympy.oo, sympy.nan):
            raise ExpressionError(f"{_short(expr)} is not finite (a division by zero or an infinite value)")
        if expr is sympy.I:
            raise ExpressionError(f"{_short(expr)} is complex")
        if expr.is_Rational:
            return self._float(expr.p) / self._float(expr.q) if expr.q != 1 else self._float(expr.p)
        if expr.is_Float or expr.is_NumberSymbol:
            return float(expr)
        args = [self.value(arg) for arg in expr.args]  # every part is checked, even beside a symbol
        if any(a is None for a in args):
            return None
        function = self.FUNCTIONS.get(type(expr).__name__)
        if expr.is_Pow and args[0] == 0 and args[1] < 0:
            raise ExpressionError(f"{_short(expr)} divides by zero")
        if function is None and not (expr.is_Add or expr.is_Mul or expr.is_Pow):
            raise ExpressionError(f"{_short(expr)} cannot be evaluated")
        try:
            if expr.is_Add:
                return math.fsum(args)
            if expr.is_Mul:
                return math.prod(args)
            if expr.is_Pow:
                return math.pow(*args)
            return function(*args)
        except OverflowError:
            raise ExpressionError(f"{_short(expr)} is larger than {MAX_MAGNITUDE:g} in magnitude") from None
        except ValueError:
            raise ExpressionError(f"{_short(expr)} is undefined or complex (outside its function's domain)") from None
        except ZeroDivisionError:
            raise ExpressionError(f"{_short(expr)} divides by zero") from None

    @staticmethod
    def _float(integer: int) -> float:
        if abs(integer) > MAX_MAGNITUDE:
            raise ExpressionError(f"{_short(sympy.Integer(integer))} is larger than {MAX_MAGNITUDE:g} in magnitude")
        return float(integer)


def magnitude_bound(expr: sympy.Basic, bounds: Mapping[sympy.Symbol, float],
                    values: Mapping[sympy.Symbol, sympy.Basic] | None = None) -> float:
    """An upper bound of |expr| when each symbol s has |s| <= bounds[s] (others take ``values``).

    Interval reasoning on the tree, no expansion: |a + b| <= |a| + |b|,
    |a b| <= |a| |b|, |x^n| <= |x|^n, |sin|, |cos| <= 1, |atan| <= pi/2,
    |exp(x)| <= exp(|x|). A part without the bounded symbols counts its value
    (numeric_value). math.inf when the bound overflows or cannot be given.
    """
    def bound(e) -> float:
        if not e.free_symbols & bounds.keys():
            value = numeric_value(e, values)
            return math.inf if value is None else abs(value)
        try:
            if e.is_Symbol:
                return bounds[e]
            if e.is_Add:
                return math.fsum(bound(a) for a in e.args)
            if e.is_Mul:
                return math.prod(bound(a) for a in e.args)
            if e.is_Pow and e.exp.is_Integer and e.exp >= 0:
                return math.pow(bound(e.base), int(e.exp))
            name = type(e).__name__
            if name in ("sin", "cos"):
                return 1.0
            if name == "atan":
                return math.pi / 2
            if name == "exp":
                return math.exp(bound(e.args[0]))
        except OverflowError:
            return math.inf
        return math.inf

    return bound(expr)


SMOOTH_FUNCTIONS = frozenset({"sin", "cos", "atan", "exp"})


def unsmooth_part(expr: sympy.Basic, symbols: frozenset) -> sympy.Basic | None:
    """The first part of ``expr`` that is not smooth on all of R^n in ``symbols``, or None.

    The coordinates may enter a DH row through + - *, whole powers and sin,
    cos, atan, exp only: a division by them, a root (``sqrt(q1)``), ``log``,
    ``tan``, ``asin``, ``acos``, ``atan2`` or ``Abs`` of them is undefined or
    has an infinite derivative somewhere, where the Jacobian and the equations
    of motion would be infinite.
    """
    for part in sympy.preorder_traversal(expr):
        if not part.free_symbols & symbols:
            continue
        if part.is_Pow:
            if not (part.exp.is_Integer and part.exp >= 0) and part.base.free_symbols & symbols:
                return part
        elif part.is_Function and type(part).__name__ not in SMOOTH_FUNCTIONS:
            return part
    return None


def expanded_terms(expr: sympy.Basic, limit: int = MAX_TERMS) -> int:
    """How many terms ``expr`` has once fully expanded, capped just above ``limit``.

    A sum has the sum of its parts' counts, a product their product, and a
    power of a sum with t terms to a whole exponent n the multinomial count
    C(t + n - 1, n) (``(a+b+c+d+e+f)**64``: 10,939,383 terms). Inside a
    function the argument is counted on its own (``sin(x + y)`` is one term).
    Computed from the tree without expanding anything.
    """
    cap = limit + 1

    def count(e) -> int:
        if e.is_Add:
            return min(cap, sum(count(a) for a in e.args))
        if e.is_Mul:
            return min(cap, math.prod(count(a) for a in e.args))
        if e.is_Pow:
            base = count(e.base)
            n = e.exp
            if n.is_Integer and base > 1:
                return min(cap, math.comb(base + abs(int(n)) - 1, abs(int(n))))
            return base
        if e.args and not e.is_Atom:
            if max(count(a) for a in e.args) >= cap:
                return cap
        return 1

    return count(expr)


def _short(expr) -> str:
    """``expr`` as text for a message, at most 60 characters."""
    if expr.is_Rational and max(abs(expr.p), expr.q) > 10**20:
        return f"a number of about {int(max(abs(expr.p), expr.q).bit_length() * math.log10(2)) + 1} digits"
    text = sympy.sstr(expr)
    return text if len(text) <= 60 else text[:57] + "..."


def _power(base: sympy.Expr, exponent: sympy.Expr, node: ast.BinOp) -> sympy.Expr:
    """x**n with n a rational number no larger than MAX_EXPONENT in size."""
    if not exponent.is_Rational:
        raise ExpressionError("an exponent must be a number (such as 2 or 1/2)", node.right.col_offset)
    if abs(exponent) > MAX_EXPONENT or exponent.q > MAX_EXPONENT:
        raise ExpressionError(f"exponent {exponent} is too large; expected at most {MAX_EXPONENT}",
                              node.right.col_offset)
    if base.is_Rational and abs(base.p) > 10**MAX_INTEGER_DIGITS:
        raise ExpressionError("power of a very large number", node.col_offset)
    result = base**exponent
    for power in sympy.preorder_traversal(result):
        if power.is_Pow and power.exp.is_Rational and (abs(power.exp) > MAX_EXPONENT or power.exp.q > MAX_EXPONENT):
            raise ExpressionError(f"powers of powers make the exponent {power.exp}; expected at most {MAX_EXPONENT}",
                                  node.col_offset)
    return result


def _describe(node: ast.AST) -> str:
    descriptions = {
        ast.Attribute: "attribute access", ast.Subscript: "subscript", ast.Lambda: "lambda",
        ast.Call: "a call", ast.Compare: "comparison", ast.BoolOp: "'and'/'or'",
        ast.IfExp: "if-expression", ast.List: "a list", ast.Tuple: "a tuple", ast.Dict: "a dict",
        ast.Set: "a set", ast.JoinedStr: "a string", ast.Mod: "'%'", ast.FloorDiv: "'//'",
        ast.MatMult: "'@'", ast.BitXor: "'^' (use ** for powers)", ast.BitAnd: "'&'", ast.BitOr: "'|'",
        ast.LShift: "'<<'", ast.RShift: "'>>'", ast.Invert: "'~'", ast.Not: "'not'",
        ast.NamedExpr: "':='", ast.ListComp: "a comprehension", ast.GeneratorExp: "a generator",
        ast.Starred: "'*' unpacking", ast.Await: "await", ast.Yield: "yield",
    }
    if isinstance(node, ast.Constant):
        return "a string" if isinstance(node.value, str) else f"the literal {node.value!r}"
    if isinstance(node, ast.Name):
        return f"'{node.id}'"
    if isinstance(node, ast.Attribute):
        return "attribute access"
    return descriptions.get(type(node), type(node).__name__)


def _or_list(items: list[str]) -> str:
    quoted = [f"'{item}'" for item in items]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]
