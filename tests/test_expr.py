"""The safe expression parser: exact where the user wrote exact, nothing else runs."""

import pytest
import sympy

from robotspec.spec.expr import ExpressionError, parse_expression

q1, l1 = sympy.symbols("q1 l1", real=True)
NAMES = {"q1": q1, "l1": l1}


@pytest.mark.parametrize("text, expected", [
    ("pi/2", sympy.pi / 2),
    ("90*deg", sympy.pi / 2),
    ("-90*deg", -sympy.pi / 2),
    ("sqrt(2)/2", sympy.sqrt(2) / 2),
    ("q1 + pi/2", q1 + sympy.pi / 2),
    ("l1**2 - 2*l1", l1**2 - 2 * l1),
    ("atan2(1, 1)", sympy.pi / 4),
    ("cos(pi/2)", 0),
    ("exp(0) + log(1)", 1),
    (3, 3),
    ("(q1)", q1),
])
def test_exact_values(text, expected):
    assert parse_expression(text, NAMES) == expected


def test_decimal_becomes_float():
    value = parse_expression("0.4318", NAMES)
    assert value.is_Float and float(value) == 0.4318


@pytest.mark.parametrize("text, fragment", [
    ("__import__('os').system('echo hacked')", "not allowed"),
    ("().__class__", "attribute access"),
    ("q1.real", "attribute access"),
    ("open('x')", "not allowed"),
    ("lambda: 1", "lambda"),
    ("[1][0]", "subscript"),
    ("'text'", "string"),
    ("q1 if q1 else 0", "if-expression"),
    ("q1 ^ 2", "use **"),
    ("9**9**9", "too large"),
    ("2**q1", "exponent must be a number"),
    ("sin(q1, q1)", "takes 1 argument"),
    ("sin(x=q1)", "takes 1 argument"),
    ("sin", "without arguments"),
    ("q1 +", "cannot parse"),
    ("", "empty"),
    ("qq1", "did you mean 'q1'"),
    ("1/0", "division by zero"),
    ("log(0)", "not a finite real value"),
    ("asin(2)", "not a finite real value"),
    ("sqrt(-1) * q1", "not a finite real value"),
    ("1e308*10", "not a finite real value"),
    (float("-inf"), "not a finite real value"),
    (float("nan"), "not a finite real value"),
])
def test_refused(text, fragment):
    with pytest.raises(ExpressionError) as info:
        parse_expression(text, NAMES)
    assert fragment in str(info.value)


def test_refusals_run_no_code(tmp_path, monkeypatch):
    marker = tmp_path / "ran"
    monkeypatch.chdir(tmp_path)
    for text in (f"__import__('os').system('touch {marker}')", "9**9**9", "(8**64)**64**64",
                 "(" * 5000 + "1" + ")" * 5000):
        with pytest.raises(ExpressionError):
            parse_expression(text, NAMES)
    assert not marker.exists()


def test_error_column_points_at_the_name():
    with pytest.raises(ExpressionError) as info:
        parse_expression("q1 + bogus", NAMES)
    assert info.value.col == 5


def test_internal_conversion_never_parses_text():
    """as_sympy, used by the derivation modules, converts objects and refuses strings."""
    from robotspec.spec.expr import as_sympy
    assert as_sympy(3) == 3 and as_sympy(q1 + 1) == q1 + 1
    with pytest.raises(sympy.SympifyError):
        as_sympy("__import__('os').system('true')")
