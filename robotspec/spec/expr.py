"""Safe expression text -> sympy, by a whitelist walk of Python's ``ast``.

A spec is untrusted input, so nothing here calls ``eval``, ``sympify`` or
``parse_expr`` on user text. The grammar (spec-format.md, "Rules"):

    expr := number | pi | deg | NAME | expr (+ - * / **) expr | -expr | +expr
          | FUNC(expr, ...) | (expr)
    FUNC := sin cos tan asin acos atan atan2 sqrt exp log

``deg`` is pi/180. Integers and ratios of integers stay exact (``pi/2`` is
pi/2); a decimal literal becomes a sympy Float. Exponents must be numbers of
modest size so that ``9**9**9`` is refused before anything is computed.
"""

from __future__ import annotations

import ast
import difflib
import math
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


def parse_expression(text: str | int | float, names: Mapping[str, sympy.Symbol]) -> sympy.Expr:
    """Parse ``text`` into a sympy expression whose free names are all in ``names``.

    >>> q1 = sympy.Symbol("q1")
    >>> parse_expression("q1 + pi/2", {"q1": q1})
    q1 + pi/2
    >>> parse_expression("90*deg", {})
    pi/2
    """
    return _finite_real(_parse(text, names), text)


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
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"cannot parse '{text}': {exc.msg}", max((exc.offset or 1) - 1, 0)) from None
    except (RecursionError, MemoryError, ValueError):
        raise ExpressionError(f"cannot parse '{text}': nested too deeply") from None
    try:
        return _Walker(names).visit(tree.body)
    except RecursionError:
        raise ExpressionError(f"cannot parse '{text}': nested too deeply") from None


class _Walker:
    """Turns a whitelisted AST into sympy; any other node is an ExpressionError."""

    def __init__(self, names: Mapping[str, sympy.Symbol]):
        self.names = names

    def visit(self, node: ast.AST) -> sympy.Expr:
        method = getattr(self, "visit_" + type(node).__name__, None)
        if method is None:
            raise ExpressionError(f"{_describe(node)} is not allowed in an expression; "
                                  "expected numbers, names, + - * / ** and "
                                  + ", ".join(FUNCTIONS), getattr(node, "col_offset", 0))
        return method(node)

    def visit_Constant(self, node: ast.Constant) -> sympy.Expr:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ExpressionError(f"{_describe(node)} is not allowed in an expression; expected a number",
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


def _finite_real(result: sympy.Expr, text) -> sympy.Expr:
    """``result`` unless one of its constant parts is infinite, undefined or complex
    (``log(0)``, ``-.inf``, ``1e308*10``, ``asin(2)``, ``sqrt(-1)``)."""
    walk = sympy.preorder_traversal(result)
    for part in walk:
        if not part.is_number:
            continue
        walk.skip()
        value = part.evalf()
        if value.has(sympy.zoo, sympy.nan) or not value.is_real or not math.isfinite(float(value)):
            raise ExpressionError(f"'{text}' is not a finite real value")
    return result


def _power(base: sympy.Expr, exponent: sympy.Expr, node: ast.BinOp) -> sympy.Expr:
    """x**n with n a rational number no larger than MAX_EXPONENT in size."""
    if not exponent.is_Rational:
        raise ExpressionError("an exponent must be a number (such as 2 or 1/2)", node.right.col_offset)
    if abs(exponent) > MAX_EXPONENT or exponent.q > MAX_EXPONENT:
        raise ExpressionError(f"exponent {exponent} is too large; expected at most {MAX_EXPONENT}",
                              node.right.col_offset)
    if base.is_Rational and abs(base.p) > 10**MAX_INTEGER_DIGITS:
        raise ExpressionError("power of a very large number", node.col_offset)
    return base**exponent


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
