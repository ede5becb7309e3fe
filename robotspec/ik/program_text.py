"""The generated inverse kinematics' lines (robotspec.ik.program_lines) printed as NumPy or C.

NumPy holds a value as one array of shape (2 or 1 per sign, ..., N), the sign axes
first and the batch last, so each operation runs once over every branch at once by
broadcasting; C unrolls it into one variable per sign combination (``x_01``: sigma_i =
+1 for the 0, -1 for the 1, in the order of the signs the value depends on). A flipped
branch's joints (robotspec.ik.flips) are the plus branch's transformed: q + pi =
q - copysign(pi, q), -q, pi - q = copysign(pi, q) - q, or -d. Angles are returned in
(-pi, pi] (atan2's -pi moved to pi). A solution is valid where its square roots'
arguments are >= 0 (within TOLERANCE) and its values are finite.

Every expression goes through robotspec.compile.straightline.ExpressionPrinter, the
printer of every generated function; written here are only the glue lines (GLUE). The
NumPy lines release each array after its last use (``del``), so that the memory of one
is that of the next: fresh memory, not arithmetic, was most of the time (bench/README.md).
"""

from __future__ import annotations

import itertools
import re

import sympy

from robotspec.compile.straightline import ExpressionPrinter
from robotspec.ik.program_lines import Line, LineBuilder
from robotspec.spec.expr import as_sympy

TOLERANCE = 1e-10
"""A discriminant counts as >= 0 down to -TOLERANCE times the squared size of its terms."""

GLUE = {"root": ("np.sqrt(np.maximum({e}, 0.0))", "sqrt(fmax({e}, 0.0))"),
        "angle": ("np.arctan2({sin}, {cos})", "wrap_angle(atan2({sin}, {cos}))"),
        "guard": ("np.where({condition} <= 0.0, {otherwise}, {e})", "({condition} <= 0.0) ? {otherwise} : {e}"),
        "valid": ("{previous} & ({disc} >= -%r*({scale}))" % TOLERANCE,
                  "{previous} && ({disc} >= -%r*({scale}))" % TOLERANCE)}
"""The glue lines, (NumPy, C): a clamped square root, atan2 into (-pi, pi], a guarded value, a validity flag."""


def _right(line: Line, text, lang: str) -> str:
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


class ProgramPrinter:
    """The lines of a :class:`LineBuilder` as NumPy (numpy_lines) or C (c_lines) (module docstring)."""

    def __init__(self, builder: LineBuilder):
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

    def numpy_statements(self, line: Line, text) -> list[str]:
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
