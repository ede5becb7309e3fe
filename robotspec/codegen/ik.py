"""Generated inverse kinematics: a closed form (robotspec.ik.closed_form) as NumPy or C99.

The program follows the closed form's order of evaluation along a tree of branches:
a two-branch step (a sign sigma = +1, -1) splits the remaining program in two, so
that what comes before it is computed once. Each step is printed as
robotspec.ik.closed_form documents it:

- pair: for each kept pair (S, C, D); the one with the largest |D| gives
  (cos q, sin q) = sign(D) (C, S)/sqrt(S^2 + C^2) (Cramer's C/D, S/D normalized),
  q = atan2(sin q, cos q);
- single: q = atan2(b, a) + sigma atan2(r, e), r = sqrt(max(a^2 + b^2 - e^2, 0)), written
  without trigonometry as cos q = (a e - sigma b r)/(a^2 + b^2), sin q =
  (b e + sigma a r)/(a^2 + b^2) (the angle-sum formulas), q = atan2(sin q, cos q); the
  branch is valid where a^2 + b^2 - e^2 >= -TOLERANCE (a^2 + b^2 + e^2); where
  a = b = 0 the joint is free and q = 0;
- linear: d = -e/a with the largest |a| of the kept equations;
- quadratic: d = (-b + sigma sqrt(max(b^2 - 4 a e, 0)))/(2a), valid likewise.

cos q and sin q of a solved angle are those of its step, not recomputed. Angles are
returned in (-pi, pi] (atan2's -pi moved to pi). The input T is the
world pose of the end effector, tool included; base^-1 T tool^-1 is formed first.
Every expression of the closed form goes through
robotspec.codegen.straightline.ExpressionPrinter, the printer of every generated
function; written here are only the glue lines: the selections (np.where / if), the
clamped square roots, a step's cos, sin and atan2, and the validity flags.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import sympy

from robotspec import __version__
from robotspec.codegen.escape import c_comment, c_identifier, python_text
from robotspec.codegen.straightline import ExpressionPrinter
from robotspec.kinematics.model import angle_coordinates
from robotspec.ik.closed_form import ClosedForm, Definition, Step

TOLERANCE = 1e-10
"""A discriminant counts as >= 0 down to -TOLERANCE times the squared size of its terms."""


@dataclass(frozen=True)
class IKProgram:
    """The generated ik's shape: k solutions of n coordinates, and whether angles wrap."""

    solutions: int
    coordinates: tuple[str, ...]
    angles: tuple[bool, ...]


class _Writer:
    """Lines of one language for the branch tree of a closed form."""

    def __init__(self, form: ClosedForm, lang: str, base: sympy.Matrix, tool: sympy.Matrix):
        self.form = form
        self.lang = lang
        self.numpy = lang == "numpy"
        self.lines: list[str] = []
        self.counter = itertools.count()
        self.coordinates = list(form.spec.coordinates)
        self.angles = [q in _angles(form) for q in self.coordinates]
        self.branches = form.branch_signs()
        self.base = base
        self.tool = tool
        self.mutable: set = set()

    def name(self, stem: str) -> str:
        return f"{stem}{next(self.counter)}"

    def assign(self, indent: str, expr: sympy.Expr, env: dict, stem: str = "t") -> str:
        """Print ``expr`` (symbols renamed by ``env``) into a new variable; its name."""
        return self.assign_many(indent, [expr], env, stem)[0]

    def assign_many(self, indent: str, exprs, env: dict, stem: str = "t") -> list[str]:
        """Print ``exprs`` into new variables, common subexpressions shared (one sympy CSE pass)."""
        exprs = [sympy.sympify(e).xreplace(env["subs"]) for e in exprs]
        replacements, reduced = sympy.cse(exprs, symbols=sympy.numbered_symbols("_cse"), optimizations=None)
        names = dict(env["names"])
        for symbol, sub in replacements:
            local = self.name("t")
            names[symbol] = local
            self.line(indent, local, ExpressionPrinter(self.lang, names)(sub))
        targets = []
        for expr in reduced:
            targets.append(self.name(stem))
            self.line(indent, targets[-1], ExpressionPrinter(self.lang, names)(expr))
        return targets

    def line(self, indent: str, target: str, text: str) -> None:
        if self.numpy:
            self.lines.append(f"{indent}{target} = {text}")
        elif target in self.mutable:
            self.lines.append(f"{indent}{target} = {text};")
        else:
            self.lines.append(f"{indent}const double {target} = {text};")

    def known(self, env: dict, symbol: sympy.Symbol, name: str, angle: bool, indent: str, index: int = -1,
              trig: tuple[str, str] | None = None) -> dict:
        """``env`` with ``symbol`` named; an angle's cos and sin: ``trig`` (their names, computed
        by the step) or computed here, where the items after ``index`` use them."""
        env = {"subs": dict(env["subs"]), "names": dict(env["names"])}
        stand_in = sympy.Symbol(name)
        env["names"][stand_in] = name
        env["subs"][symbol] = stand_in
        if trig is not None:
            for function, local in zip((sympy.cos, sympy.sin), trig):
                local_symbol = sympy.Symbol(local)
                env["names"][local_symbol] = local
                env["subs"][function(symbol)] = local_symbol
        elif angle:
            module = "np." if self.numpy else ""
            later = self.trig_after(index)
            for function in (sympy.cos, sympy.sin):
                if function(symbol) not in later:
                    continue
                local = self.name("c" if function is sympy.cos else "s")
                self.line(indent, local, f"{module}{function.__name__}({name})")
                local_symbol = sympy.Symbol(local)
                env["names"][local_symbol] = local
                env["subs"][function(symbol)] = local_symbol
        return env

    def _exprs_after(self, index: int):
        for item in self.form.order[index + 1:]:
            exprs = item.exprs if isinstance(item, Definition) else \
                [e for option in item.options for e in option] + list(item.coefficients)
            yield from (sympy.sympify(e) for e in exprs)

    def trig_after(self, index: int) -> set:
        """The cos and sin atoms of the items after ``index`` of the order."""
        return set().union(*(e.atoms(sympy.cos, sympy.sin) for e in self._exprs_after(index)))

    def used_after(self, index: int) -> set:
        """The symbols the items after ``index`` of the order use."""
        return set().union(*(e.free_symbols for e in self._exprs_after(index)))

    def select(self, indent: str, chosen: list[str], options: list[list[str]]) -> None:
        """chosen = the option with the largest |first entry| (a determinant or a coefficient)."""
        first = options[0]
        if self.numpy:
            for target, value in zip(chosen, first):
                self.line(indent, target, value)
            for option in options[1:]:
                mask = self.name("m")
                self.line(indent, mask, f"np.abs({option[0]}) > np.abs({chosen[0]})")
                for target, value in zip(chosen[::-1], option[::-1]):
                    self.line(indent, target, f"np.where({mask}, {value}, {target})")
        else:
            for target, value in zip(chosen, first):
                self.lines.append(f"{indent}double {target} = {value};")
            for option in options[1:]:
                assignments = " ".join(f"{t} = {v};" for t, v in zip(chosen, option))
                self.lines.append(f"{indent}if (fabs({option[0]}) > fabs({chosen[0]})) {{ {assignments} }}")

    def guarded(self, indent: str, target: str, value: str, condition: str, otherwise: str) -> None:
        """target = value where condition holds, else otherwise (np.where / ?:)."""
        if self.numpy:
            self.line(indent, target, f"np.where({condition}, {value}, {otherwise})")
        else:
            self.line(indent, target, f"({condition}) ? {value} : {otherwise}")

    def clamp_sqrt(self, indent: str, disc: str) -> str:
        root = self.name("r")
        self.line(indent, root, f"np.sqrt(np.maximum({disc}, 0.0))" if self.numpy else f"sqrt(fmax({disc}, 0.0))")
        return root

    def validity(self, indent: str, disc: str, terms: list[str], valid: str) -> str:
        scale = " + ".join(f"{t}*{t}" for t in terms)
        out = self.name("v")
        if self.numpy:
            self.line(indent, out, f"{valid} & ({disc} >= -{TOLERANCE!r}*({scale}))")
        else:
            self.lines.append(f"{indent}const int {out} = {valid} && ({disc} >= -{TOLERANCE!r}*({scale}));")
        return out

    def emit(self, index: int, path: tuple[int, ...], env: dict, valid: str, values: dict, indent: str) -> None:
        order = self.form.order
        if index == len(order):
            self.leaf(path, values, valid, indent)
            return
        item = order[index]
        if isinstance(item, Definition):
            used = self.used_after(index)
            kept = [(s, e) for s, e in zip(item.symbols, item.exprs) if s in used]
            names = self.assign_many(indent, [e for _, e in kept], env, "w")
            for (symbol, _), name in zip(kept, names):
                env = self.known(env, symbol, name, False, indent)
            self.emit(index + 1, path, env, valid, values, indent)
            return
        step: Step = item
        angle = step.coordinate in _angles(self.form)
        if step.kind == "pair":
            flat = self.assign_many(indent, [x for s, c, d in step.options for x in (d, s, c)], env)
            options = [flat[i:i + 3] for i in range(0, len(flat), 3)]
            chosen = [self.name("d"), self.name("sn"), self.name("cs")]
            self.mutable.update(chosen)
            self.select(indent, chosen, options)
            d, s, c = chosen
            norm, cosine, sine = self.name("n"), self.name("c"), self.name("s")
            root = "np.sqrt" if self.numpy else "sqrt"
            self.line(indent, norm, f"{root}({s}*{s} + {c}*{c})")
            scale = self.name("k")
            self.guarded(indent, scale, f"1.0/{norm}", f"{d} >= 0.0", f"-1.0/{norm}")
            self.guarded(indent, cosine, f"{c}*{scale}", f"{norm} > 0.0", "1.0")
            self.guarded(indent, sine, f"{s}*{scale}", f"{norm} > 0.0", "0.0")
            value = self.name("q")
            self.line(indent, value, f"{'np.' if self.numpy else ''}atan2({sine}, {cosine})")
            self.emit(index + 1, path, self.known(env, step.coordinate, value, angle, indent, index, (cosine, sine)),
                      valid, {**values, step.coordinate: value}, indent)
            return
        if step.kind == "linear":
            flat = self.assign_many(indent, [x for a, e in step.options for x in (a, e)], env)
            options = [flat[i:i + 2] for i in range(0, len(flat), 2)]
            chosen = [self.name("a"), self.name("e")]
            self.mutable.update(chosen)
            self.select(indent, chosen, options)
            value = self.name("q")
            self.line(indent, value, f"-{chosen[1]}/{chosen[0]}")
            self.emit(index + 1, path, self.known(env, step.coordinate, value, angle, indent, index), valid,
                      {**values, step.coordinate: value}, indent)
            return
        a, b, e = self.assign_many(indent, list(step.coefficients), env)
        if step.kind == "single":
            disc = self.name("disc")
            self.line(indent, disc, f"{a}*{a} + {b}*{b} - {e}*{e}")
            ok = self.validity(indent, disc, [a, b, e], valid)
            root = self.clamp_sqrt(indent, disc)
            module = "np." if self.numpy else ""
            size = self.name("den")
            self.line(indent, size, f"{a}*{a} + {b}*{b}")
            for sign in (1, -1):
                plus, minus = ("+", "-") if sign > 0 else ("-", "+")
                cosine, sine = self.name("c"), self.name("s")
                self.guarded(indent, cosine, f"({a}*{e} {minus} {b}*{root})/{size}", f"{size} > 0.0", "1.0")
                self.guarded(indent, sine, f"({b}*{e} {plus} {a}*{root})/{size}", f"{size} > 0.0", "0.0")
                value = self.name("q")
                self.line(indent, value, f"{module}atan2({sine}, {cosine})")
                self.emit(index + 1, path + (sign,),
                          self.known(env, step.coordinate, value, angle, indent, index, (cosine, sine)), ok,
                          {**values, step.coordinate: value}, indent)
            return
        disc = self.name("disc")
        self.line(indent, disc, f"{b}*{b} - 4.0*{a}*{e}")
        ok = self.validity(indent, disc, [b, f"2.0*{a}", f"2.0*{e}"], valid)
        root = self.clamp_sqrt(indent, disc)
        for sign in (1, -1):
            value = self.name("q")
            self.line(indent, value, f"(-{b} {'+' if sign > 0 else '-'} {root})/(2.0*{a})")
            self.emit(index + 1, path + (sign,), self.known(env, step.coordinate, value, angle, indent, index), ok,
                      {**values, step.coordinate: value}, indent)

    def leaf(self, path, values, valid, indent) -> None:
        k = self.branches.index(path)
        n = len(self.coordinates)
        for j, q in enumerate(self.coordinates):
            value = values[q]
            if self.angles[j]:
                value = f"_wrap({value})"  # atan2's -pi to pi
            if self.numpy:
                self.lines.append(f"{indent}q[:, {k}, {j}] = {value}")
            else:
                self.lines.append(f"{indent}q[{k * n + j}] = {value};")
        if self.numpy:
            self.lines.append(f"{indent}valid[:, {k}] = {valid} & np.all(np.isfinite(q[:, {k}]), axis=-1)")
        else:
            check = " && ".join(f"isfinite(q[{k * n + j}])" for j in range(n))
            self.lines.append(f"{indent}valid[{k}] = {valid} && {check};")
            self.lines.append(f"{indent}found += valid[{k}];")

    def inputs(self, indent: str) -> dict:
        """T' = base^-1 T tool^-1 entries named for the target's symbols."""
        form = self.form
        t = sympy.Matrix(4, 4, lambda r, c: sympy.Symbol(f"T{r}{c}") if r < 3 else (1 if r == c else 0))
        names = {t[r, c]: (f"Tc[{r}, {c}]" if self.numpy else f"T[{4 * r + c}]") for r in range(3) for c in range(4)}
        pose = (_inverse(self.base) * t * _inverse(self.tool)).applyfunc(sympy.expand)
        env = {"subs": {}, "names": names}
        used = self.used_after(-1)
        if form.point is not None:
            point = pose * sympy.Matrix([*form.point, 1])
            for symbol, expr in zip(form.target, point[:3]):
                if symbol in used:
                    env = self.known(env, symbol, self.assign(indent, expr, env, "p"), False, indent)
        else:
            for r in range(3):
                for c in range(4):
                    if form.target[r, c] in used:
                        env = self.known(env, form.target[r, c], self.assign(indent, pose[r, c], env, "p"), False,
                                         indent)
        return env


def _inverse(h: sympy.Matrix) -> sympy.Matrix:
    r = h[:3, :3].T
    return sympy.Matrix(sympy.BlockMatrix([[r, -r * h[:3, 3]], [sympy.zeros(1, 3), sympy.ones(1, 1)]]))


def _angles(form: ClosedForm) -> set:
    return angle_coordinates(form.spec)


def _shape(form: ClosedForm) -> IKProgram:
    coordinates = form.spec.coordinates
    return IKProgram(form.solutions, tuple(q.name for q in coordinates), tuple(q in _angles(form) for q in coordinates))


def numpy_source(form: ClosedForm, base, tool, header: bool = True) -> str:
    """The NumPy module text of ``ik(T)`` (module docstring); ``header``: the docstring."""
    writer = _Writer(form, "numpy", sympy.Matrix(base), sympy.Matrix(tool))
    shape = _shape(form)
    k, n = shape.solutions, len(shape.coordinates)
    body = "    "
    writer.lines = []
    env = writer.inputs(body)
    writer.emit(0, (), env, "ok", {}, body)
    out = []
    if header:
        out += ['"""' + _doc(form, "numpy") + '"""', ""]
    out += ["import numpy as np", "", f"COORDINATES = {shape.coordinates!r}", f"SOLUTIONS = {k}",
            f"BRANCHES = {tuple(_branch_names(form))!r}", "", "",
            "def _wrap(q):", '    """atan2\'s [-pi, pi] into (-pi, pi]."""', "    return np.where(q <= -np.pi, q + 2.0*np.pi, q)", "",
            "",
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
            "    Tc = np.ascontiguousarray(np.moveaxis(T, 0, -1))",
            f"    q = np.full((T.shape[0], {k}, {n}), np.nan)",
            f"    valid = np.zeros((T.shape[0], {k}), dtype=bool)",
            "    ok = np.ones(T.shape[0], dtype=bool)",
            "    with np.errstate(invalid='ignore', divide='ignore'):"]
    out += ["    " + line for line in writer.lines]
    out += ["    if single:", "        return q[0], valid[0]", "    return q, valid", ""]
    return "\n".join(out)


def c_source(form: ClosedForm, base, tool, prefix: str | None = None, header_name: str | None = None) -> dict[str, str]:
    """{"header": ..., "source": ...} of ``int <prefix>_ik(const double T[16], double q[k*n], int valid[k])``
    (``prefix`` default: the robot's name made a C identifier); without ``header_name`` one
    self-contained source."""
    writer = _Writer(form, "c", sympy.Matrix(base), sympy.Matrix(tool))
    shape = _shape(form)
    k, n = shape.solutions, len(shape.coordinates)
    prefix = c_identifier(form.spec.name) if prefix is None else prefix
    writer.lines = []
    env = writer.inputs("    ")
    writer.emit(0, (), env, "1", {}, "    ")
    signature = f"int {prefix}_ik(const double T[16], double q[{k * n}], int valid[{k}])"
    doc = ["/*", *(f" * {line}".rstrip() for line in _doc(form, "c").splitlines()), " */"]
    header = [*doc, f"#ifndef {prefix.upper()}_IK_H", f"#define {prefix.upper()}_IK_H", "",
              f"#define {prefix.upper()}_IK_SOLUTIONS {k}", f"#define {prefix.upper()}_IK_COORDINATES {n}", "",
              f"{signature};", "", f"#endif /* {prefix.upper()}_IK_H */", ""]
    source = ["#include <math.h>", *([f'#include "{header_name}"'] if header_name else []), "",
              "static double wrap_angle(double q)  /* atan2's [-pi, pi] into (-pi, pi] */", "{",
              "    const double pi = 3.141592653589793;", "    return q <= -pi ? q + 2.0*pi : q;", "}",
              "", signature, "{", "    int found = 0;"]
    source += [line.replace("_wrap(", "wrap_angle(").replace("atan2(", "atan2(") for line in writer.lines]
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
