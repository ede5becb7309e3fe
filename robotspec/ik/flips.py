"""Flips: which two-branch steps of a closed form are a sign change of everything that follows.

A step a cos q + b sin q = 0 (e = 0) has the roots (cos q, sin q) and (-cos q,
-sin q), q and q + pi; a step a d^2 + e = 0 has d and -d. When every later formula maps
to plus or minus itself under that flip (checked on the formulas, term by term: each
monomial's sign under cos q, sin q -> -cos q, -sin q), the later joints of the minus
branch are those of the plus branch transformed, without trigonometry: cos and sin of
a later angle each keep or change sign, giving q, q + pi, -q or pi - q (the PUMA's
wrist flip q4 + pi, -q5, q6 + pi), a prismatic value d or -d. Such a sign is never an
axis of the generated program (robotspec.ik.program_lines), only of its output.
"""

from __future__ import annotations

import sympy

from robotspec.ik.steps import ClosedForm, Definition, Step
from robotspec.spec.expr import as_sympy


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


def branch_flips(form: ClosedForm, angles: set) -> dict:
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


def item_exprs(items):
    """The expressions of closed-form items (definitions' values, steps' options and coefficients)."""
    for item in items:
        exprs = item.exprs if isinstance(item, Definition) else \
            [e for option in item.options for e in option] + list(item.coefficients)
        yield from (as_sympy(e) for e in exprs)


def _atoms(form: ClosedForm, position: int) -> set:
    """The symbols outside cos and sin and the cos and sin atoms of the items after ``position``."""
    out: set = set()
    for e in item_exprs(form.order[position + 1:]):
        trig = e.atoms(sympy.cos, sympy.sin)
        out |= trig | e.xreplace({a: sympy.Dummy() for a in trig}).free_symbols
    return out
