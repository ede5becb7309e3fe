"""Views of the equations of motion (``robotspec dynamics``): text, LaTeX, Markdown, JSON.

Entries are printed from the reduced polynomials by robotspec.algebra.compact, in the
product form or, when the spec has parallel joint axes and that makes D
shorter, in the Fourier form in their angles (:func:`choose_fourier`). C and
tau are written out from the printed D, Christoffel symbols and g
(C_kj = sum_i c_ijk qd_i, tau_k = sum_j D_kj qdd_j + sum_ij c_ijk qd_i qd_j +
g_k + terms), so every string parses back with robotspec.spec.expr. Text uses the
c1/s23 abbreviations of robotspec.render.common with a legend.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from robotspec.spec.expr import as_sympy
from robotspec import __version__
from robotspec.algebra.canonical import expression_text, json_value, round_float
from robotspec.algebra.compact import AngleNames, Trig, compact, terms_count, to_latex, to_text
from robotspec.dynamics.lagrange import EquationsOfMotion
from robotspec.dynamics.checks import Coupling, Definiteness, configuration_values, evaluate
from robotspec.kinematics.forward import parallel_to_previous
from robotspec.render.common import CONVENTION_TEXT, Abbreviations, TextReport, header_lines, matrix_lines, to_json

EQUATION = "D(q) qdd + C(q, qd) qd + g(q) = tau"
EQUATION_LATEX = r"D(q) \ddot{q} + C(q, \dot{q}) \dot{q} + g(q) = \tau"


# ----------------------------------------------------------------------------
# printing entries


def choose_fourier(eom: EquationsOfMotion) -> tuple:
    """Angle indices to print in Fourier form: those of parallel joints, unless that gives D and g more terms."""
    spec, algebra = eom.spec, eom.algebra
    grouped = set()
    for link in spec.links:
        if link.parent and link.joint == "revolute" and parallel_to_previous(spec, link):
            parent = spec.links[link.parent - 1]
            if parent.joint == "revolute":
                grouped.update(link.theta.free_symbols | parent.theta.free_symbols)
    chosen = tuple(i for i, angle in enumerate(algebra.angles)
                   if angle.value in grouped and any(rate != 0 for rate in angle.rates))
    if not chosen:
        return ()
    names = angle_names(eom)
    entries = [x for k, row in enumerate(eom.D) for x in row[k:]] + list(eom.gravity)
    return chosen if terms_count(entries, names, chosen) <= terms_count(entries, names, ()) else ()


def angle_names(eom: EquationsOfMotion) -> AngleNames:
    angles = eom.algebra.angles
    return AngleNames(tuple(a.c.name for a in angles), tuple(a.s.name for a in angles))


class Printer:
    """Prints reduced polynomials of one EquationsOfMotion as text or LaTeX."""

    def __init__(self, eom: EquationsOfMotion, fourier: tuple = (), latex: bool = False,
                 abbreviations: Abbreviations | None = None):
        self.eom = eom
        self.fourier = fourier
        self.latex = latex
        self.abbreviations = abbreviations
        self.names = angle_names(eom)
        self._atoms: dict = {}
        self._factors: dict = {}
        self._sums: dict = {}
        self._texts: dict = {}
        self._dotted = {}
        for q, v, a in zip(eom.spec.coordinates, eom.velocities, eom.accelerations):
            self._dotted[v.name] = (q, r"\dot")
            self._dotted[a.name] = (q, r"\ddot")

    def __call__(self, expr) -> str:
        text = self._texts.get(expr)
        if text is None:
            tree = compact(expr, self.names, self.fourier, self.eom.algebra.inexact)
            text = to_latex(tree, self.atom) if self.latex else to_text(tree, self.atom, self._factors)
            self._texts[expr] = text
            self._sums[text] = len(tree.terms) > 1
        return text

    def is_sum(self, text: str) -> bool:
        """True when printed ``text`` is a sum (needs parentheses as a factor)."""
        known = self._sums.get(text)
        return _is_sum(text) if known is None else known

    def atom(self, base) -> str:
        text = self._atoms.get(base)
        if text is None:
            text = self._atoms[base] = self._trig(base) if isinstance(base, Trig) else self._name(base)
        return text

    def _trig(self, trig: Trig) -> str:
        angles = self.eom.algebra.angles
        argument = sympy.Add(*[k * angle.value for k, angle in zip(trig.k, angles) if k])
        function = (sympy.cos if trig.kind == "cos" else sympy.sin)(argument, evaluate=False)
        if self.abbreviations is not None:
            short = self.abbreviations(function)
            if short.is_Symbol:
                return short.name
        return sympy.latex(function) if self.latex else expression_text(function)

    def _name(self, name: str) -> str:
        if not self.latex:
            return name
        if name in self._dotted:
            coordinate, accent = self._dotted[name]
            return f"{accent}{{{sympy.latex(coordinate)}}}"
        return sympy.latex(sympy.Symbol(name))

    def json(self, expr):
        """A JSON number when ``expr`` is a number, else its text."""
        if not expr.free_symbols:
            value = as_sympy(expr)
            return json_value(sympy.Float(float(value)) if self.eom.algebra.inexact and not value.is_Integer else value)
        return self(expr)


def _is_sum(text: str) -> bool:
    """True when printed ``text`` has a + or - outside parentheses and braces (after its first character)."""
    depth = 0
    for index, char in enumerate(text):
        if char in "({[":
            depth += 1
        elif char in ")}]":
            depth -= 1
        elif char in "+-" and depth == 0 and index > 0 and text[index - 1] == " ":
            return True
    return False


def _wrapped(text: str, latex: bool, is_sum=_is_sum) -> str:
    """``text`` in parentheses when it is a sum."""
    if is_sum(text):
        return rf"\left({text}\right)" if latex else f"({text})"
    return text


def _product(text: str, factors: list[str], latex: bool, is_sum=_is_sum) -> str:
    """A printed expression times factors: (a + b)*x, -a*b*x, x."""
    joiner = " " if latex else "*"
    if text in ("1", "-1"):
        return ("-" if text == "-1" else "") + joiner.join(factors)
    return joiner.join([_wrapped(text, latex, is_sum)] + factors)


def _join(parts: list[str]) -> str:
    """A sum of printed parts, ' + -x' written ' - x'."""
    parts = [p for p in parts if p != "0"]
    if not parts:
        return "0"
    result = parts[0]
    for part in parts[1:]:
        result += f" - {part[1:]}" if part.startswith("-") else f" + {part}"
    return result


# ----------------------------------------------------------------------------
# the rendered entries


@dataclass(frozen=True)
class Rendered:
    """Every printed entry of one view (strings, or JSON values with ``json``)."""

    D: list
    motor: list | None
    christoffel: list  # (i, j, k, printed), 1-based, sorted by k, i, j
    C: list
    gravity: list
    potential: object
    terms: dict
    tau: list


def rendered(eom: EquationsOfMotion, printer: Printer, json: bool = False, at=None, qd=None, qdd=None,
             decimals: bool = False) -> Rendered:
    """The printed entries; with ``at`` (and ``qd``, ``qdd``) evaluated there, numbers as
    decimals with ``decimals`` (robotspec.render.numbers)."""
    n = eom.n
    show = printer.json if json else printer
    if at is not None:
        if decimals:
            from robotspec.render.numbers import decimal_printer
            show = decimal_printer(json, printer.latex)
        return _rendered_at(eom, show, at, qd or {}, qdd or {}, decimals)
    latex = printer.latex
    velocity = [printer.atom(v.name) for v in eom.velocities]
    acceleration = [printer.atom(a.name) for a in eom.accelerations]
    D = [[show(x) for x in row] for row in eom.D]
    printed = {key: printer(value) for key, value in eom.christoffel.items()}
    christoffel = [(i + 1, j + 1, k + 1, show(eom.christoffel[i, j, k]) if json else printed[i, j, k])
                   for i, j, k in sorted(printed, key=lambda key: (key[2], key[0], key[1]))]
    is_sum = printer.is_sum
    C = [[_join([_product(printed[min(i, j), max(i, j), k], [velocity[i]], latex, is_sum) for i in range(n)
                 if (min(i, j), max(i, j), k) in printed]) for j in range(n)] for k in range(n)]
    gravity = [show(x) for x in eom.gravity]
    terms = {name: [show(x) for x in vector] for name, vector in eom.terms.items()}
    tau = []
    for k in range(n):
        parts = [_product(printer(eom.D[k][j]), [acceleration[j]], latex, is_sum)
                 for j in range(n) if eom.D[k][j] != 0]
        for (i, j, kk), text in sorted(printed.items()):
            if kk == k:
                factors = [velocity[i], velocity[j]] if i != j else [velocity[i] + ("^{2}" if latex else "**2")]
                parts.append(_product(text, factors, latex, is_sum) if i == j
                             else _double(text, factors, latex, is_sum))
        parts.append(printer(eom.gravity[k]) if eom.gravity[k] != 0 else "0")
        parts += [printer(vector[k]) for vector in eom.terms.values() if vector[k] != 0]
        tau.append(_join(parts))
    if json:
        C = [[_json_text(x) for x in row] for row in C]
        tau = [_json_text(x) for x in tau]
    motor = [[show(x) for x in row] for row in eom.motor_inertia] if eom.motor_inertia is not None else None
    return Rendered(D, motor, christoffel, C, gravity, show(eom.potential), terms, tau)


def _double(text: str, factors: list[str], latex: bool, is_sum) -> str:
    """2 times a printed expression times factors (c_ijk + c_jik for i != j)."""
    joiner = " " if latex else "*"
    if is_sum(text):
        return joiner.join(["2", _wrapped(text, latex, is_sum)] + factors)
    sign, body = ("-", text[1:]) if text.startswith("-") else ("", text)
    return sign + joiner.join(["2", body] + factors)


def _json_text(text: str):
    return 0 if text == "0" else text


def _rendered_at(eom: EquationsOfMotion, show, at, qd, qdd, decimals: bool = False) -> Rendered:
    import symengine as se

    n = eom.n
    values = configuration_values(eom, at)
    values.update({se.Symbol(f"{k.name}_dot"): se.sympify(as_sympy(v).xreplace(eom.values)) for k, v in qd.items()})
    values.update({se.Symbol(f"{k.name}_ddot"): se.sympify(as_sympy(v).xreplace(eom.values))
                   for k, v in qdd.items()})
    if decimals:  # numbers as floats before the products, so that each monomial gets one coefficient
        values = {key: se.RealDouble(float(value)) if value.is_number else value for key, value in values.items()}

    def at_point(expr):
        return evaluate(expr, values)

    D = [[at_point(x) for x in row] for row in eom.D]
    christoffel = {key: at_point(value) for key, value in eom.christoffel.items()}
    velocities = [at_point(v) for v in eom.velocities]
    accelerations = [at_point(a) for a in eom.accelerations]
    C = [[se.expand(sum((christoffel.get((min(i, j), max(i, j), k), 0) * velocities[i] for i in range(n)),
                        se.Integer(0))) for j in range(n)] for k in range(n)]
    gravity = [at_point(x) for x in eom.gravity]
    terms = {name: [at_point(x) for x in vector] for name, vector in eom.terms.items()}
    tau = [se.expand(sum((D[k][j] * accelerations[j] + C[k][j] * velocities[j] for j in range(n)), gravity[k])
                     + sum((vector[k] for vector in terms.values()), se.Integer(0))) for k in range(n)]
    motor = [[show(at_point(x)) for x in row] for row in eom.motor_inertia] if eom.motor_inertia is not None else None
    return Rendered([[show(x) for x in row] for row in D], motor,
                    [(i + 1, j + 1, k + 1, show(christoffel[i, j, k]))
                     for i, j, k in sorted(christoffel, key=lambda key: (key[2], key[0], key[1]))],
                    [[show(x) for x in row] for row in C], [show(x) for x in gravity],
                    show(at_point(eom.potential)), {name: [show(x) for x in v] for name, v in terms.items()},
                    [show(x) for x in tau])


# ----------------------------------------------------------------------------
# notes shared by the formats


def _joint_coordinates(eom: EquationsOfMotion) -> bool:
    """True when coordinate k is joint k's own displacement (theta_k or d_k minus its value at q = 0)."""
    spec = eom.spec
    if len(spec.links) != spec.n:
        return False
    zero = {q: 0 for q in spec.coordinates}
    return all(sympy.expand(link.joint_value - link.joint_value.xreplace(zero) - q) == 0
               for link, q in zip(spec.links, spec.coordinates))


def notes(eom: EquationsOfMotion) -> list[str]:
    spec = eom.spec
    names = ", ".join(spec.coordinate_names)
    if _joint_coordinates(eom):
        lines = [f"tau is the generalized force conjugate to the coordinates ({names}): "
                 "here the torque (revolute) or force (prismatic) at each joint"]
    else:
        lines = [f"tau is the generalized force conjugate to the coordinates ({names}), "
                 "defined by its virtual work tau . delta q; it is not a set of joint torques"]
    if eom.motor_inertia is not None:
        motors = ", ".join(link.name for link in spec.links if link.motor is not None)
        lines.append(f"D includes the motors' rotor inertia r^2 Jm (joints {motors})")
    if eom.terms:
        lines.append("the extra terms stand on the left: D qdd + C qd + g + " + " + ".join(eom.terms) + " = tau")
    return lines


def coupling_text(coupling: Coupling, show) -> str:
    """What makes D_kj vanish, its conditions printed by ``show``."""
    if coupling.vanishes:
        return "vanishes identically"
    conditions = " and ".join(f"{show(lhs)} = {show(rhs)}" for lhs, rhs in coupling.conditions)
    if coupling.contradictory:
        return f"vanishes for no parameter values (its conditions contradict one another: {conditions})"
    if not coupling.possible:
        return "vanishes for no parameter values (a coefficient is a nonzero number)"
    return f"vanishes exactly when {conditions}"


def check_lines(checks: dict) -> list[str]:
    lines = []
    if "symmetric" in checks:
        lines.append("D symmetric: " + ("proved (every D_kj - D_jk reduces to 0)" if checks["symmetric"]
                                        else "FAILED"))
    if "skew" in checks:
        lines.append("Ddot - 2C skew-symmetric: " + ("proved (every entry of N + N^T reduces to 0, "
                                                      "N = Ddot - 2C)" if checks["skew"] else "FAILED"))
    definiteness: Definiteness | None = checks.get("definite")
    if definiteness is not None:
        if definiteness.skipped:
            lines.append(f"D positive definite: not checked: {definiteness.skipped}")
        else:
            verdict = "yes" if definiteness.positive else "NO"
            lines.append(f"D positive definite at {definiteness.configurations} sampled configurations: {verdict} "
                         f"(smallest eigenvalue {definiteness.minimum:.6g})")
            if definiteness.sampled:
                lines.append("  with sampled values for the symbolic parameters: "
                             + ", ".join(f"{k} = {expression_text(as_sympy(v))}"
                                         for k, v in definiteness.sampled.items()))
    return lines


def _checks_json(checks: dict) -> dict:
    result = {}
    if "symmetric" in checks:
        result["D_symmetric"] = checks["symmetric"]
    if "skew" in checks:
        result["skew_symmetric"] = checks["skew"]
    definiteness: Definiteness | None = checks.get("definite")
    if definiteness is not None:
        result["positive_definite"] = {
            "configurations": definiteness.configurations,
            "positive": definiteness.positive,
            "min_eigenvalue": None if definiteness.minimum is None else round_float(definiteness.minimum),
            "sampled_parameters": {k: json_value(as_sympy(v)) for k, v in definiteness.sampled.items()},
            "skipped": definiteness.skipped,
        }
    return result


def christoffel_name(i: int, j: int, k: int, n: int, latex: bool = False) -> str:
    digits = f"{i}{j}{k}" if n < 10 else f"{i},{j},{k}"
    return f"c_{{{digits}}}" if latex else f"c{digits}"


# ----------------------------------------------------------------------------
# documents


@dataclass(frozen=True)
class View:
    """What to show: a configuration (and velocities, accelerations), overrides, checks, couplings."""

    at: dict | None = None
    qd: dict | None = None
    qdd: dict | None = None
    overrides: dict | None = None
    checks: dict | None = None
    couplings: list | None = None
    fourier: tuple = ()
    decimals: bool = False


def dynamics_document(eom: EquationsOfMotion, view: View) -> dict:
    """The JSON document of ``robotspec dynamics``."""
    spec = eom.spec
    entries = rendered(eom, Printer(eom, view.fourier), json=True, at=view.at, qd=view.qd, qdd=view.qdd,
                       decimals=view.decimals)
    document = {
        "robotspec": 1, "version": __version__, "command": "dynamics", "robot": spec.name,
        "convention": spec.convention,
        "coordinates": list(spec.coordinate_names),
        "velocities": [v.name for v in eom.velocities],
        "accelerations": [a.name for a in eom.accelerations],
        "D": entries.D, "C": entries.C, "g": entries.gravity,
        "christoffel": [{"i": i, "j": j, "k": k, "value": value} for i, j, k, value in entries.christoffel],
        "potential": entries.potential, "terms": entries.terms, "tau": entries.tau,
        "notes": notes(eom),
        "form": _form_name(eom, view.fourier),
    }
    if entries.motor is not None:
        document["motor_inertia"] = entries.motor
    if eom.barycentric and view.at is None:
        plain = Printer(eom, view.fourier)
        document["barycentric"] = {str(symbol): plain(value) for symbol, value in eom.barycentric.items()}
    for key, vector in (("at", view.at), ("qd", view.qd), ("qdd", view.qdd)):
        if vector is not None:
            document[key] = {symbol.name: json_value(as_sympy(value)) for symbol, value in vector.items()}
    if view.overrides:
        document["set"] = {name: json_value(value) for name, value in sorted(view.overrides.items())}
    if view.couplings is not None:
        plain = Printer(eom, view.fourier)
        document["couplings"] = [
            {"entry": [c.k + 1, c.j + 1], "vanishes": c.vanishes, "possible": c.possible,
             "conditions": [f"{plain(lhs)} = {plain(rhs)}" for lhs, rhs in c.conditions]}
            for c in view.couplings]
    if view.checks:
        document["checks"] = _checks_json(view.checks)
    return document


def _form_name(eom: EquationsOfMotion, fourier: tuple) -> str:
    if not fourier:
        return "product of cos and sin of single angles"
    names = ", ".join(expression_text(eom.algebra.angles[i].value) for i in fourier)
    moving = sum(1 for angle in eom.algebra.angles if any(rate != 0 for rate in angle.rates))
    others = ", products of cos and sin in the other angles" if moving > len(fourier) else ""
    return f"cosines and sines of integer combinations of {names} (parallel joint axes){others}"


def vector_view(values) -> str:
    """``q1 = 0.3, q2 = pi/4``: a configuration, rate or acceleration as the header lines print it."""
    return ", ".join(f"{symbol} = {expression_text(as_sympy(value))}" for symbol, value in values.items())


def text_header(report: TextReport, spec, terms: bool, note_lines, view: View, form: str) -> None:
    """The text view's first lines: the robot, the equation, the notes, --at/--qd/--qdd/--set and the form."""
    for line in header_lines(spec):
        report.line(line)
    report.line(f"equations of motion: {EQUATION}" + ("  (plus the extra terms below)" if terms else ""))
    for line in note_lines:
        report.line(line)
    for label, vector in (("at", view.at), ("qd", view.qd), ("qdd", view.qdd)):
        if vector is not None:
            report.line(f"{label}: {vector_view(vector)}")
    if view.overrides:
        report.line("set: " + ", ".join(f"{k} = {expression_text(v)}" for k, v in sorted(view.overrides.items())))
    report.line(f"printed form: {form}")


def _text(eom: EquationsOfMotion, view: View, abbreviate: bool):
    spec, n = eom.spec, eom.n
    report = TextReport(spec, abbreviate)
    printer = Printer(eom, view.fourier, abbreviations=report.abbreviations)
    entries = rendered(eom, printer, at=view.at, qd=view.qd, qdd=view.qdd, decimals=view.decimals)
    text_header(report, spec, bool(eom.terms), notes(eom), view, _form_name(eom, view.fourier))
    if eom.barycentric and view.at is None:
        _section(report, "barycentric parameters (m c and the inertia at the link's frame origin, frame axes)",
                 [f"{symbol} = {printer(value)}" for symbol, value in eom.barycentric.items()])
    report.line()
    report.heading("inertia matrix D(q)")
    _text_matrix(report, "D", entries.D)
    if entries.motor is not None:
        report.line("of which motor rotor inertia r^2 Jm:")
        _text_matrix(report, "D_motor", entries.motor)
    report.line()
    report.heading("Christoffel symbols c_ijk = 1/2 (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k), nonzero, i <= j "
                   "(c_jik = c_ijk)")
    if not entries.christoffel:
        report.line("  all zero")
    for i, j, k, value in entries.christoffel:
        names = christoffel_name(i, j, k, n) + ("" if i == j else " = " + christoffel_name(j, i, k, n))
        report.line(f"  {names} = {value}")
    report.line()
    report.heading("Coriolis and centrifugal matrix C, C_kj = sum_i c_ijk qd_i")
    _text_matrix(report, "C", entries.C)
    _section(report, "potential energy V (gravity" + (" and springs)" if eom.terms else ")"),
             [f"V = {entries.potential}"])
    _section(report, "gravity vector g_k = dV_gravity/dq_k", [f"g{k} = {v}" for k, v in enumerate(entries.gravity, 1)])
    if entries.terms:
        _section(report, "extra generalized forces (left-hand side)",
                 [f"{name}[{k}] = {v}" for name, vector in entries.terms.items() for k, v in enumerate(vector, 1)])
    _section(report, "equations of motion, written out", [f"tau{k} = {v}" for k, v in enumerate(entries.tau, 1)])
    if view.couplings:
        _section(report, "inertial coupling: off-diagonal entries of D",
                 [f"D{c.k + 1}{c.j + 1}: {coupling_text(c, printer)}" for c in view.couplings])
    if view.checks:
        _section(report, "checks", check_lines(view.checks))
    return report.finish()


def _section(report: TextReport, title: str, lines: list[str]) -> None:
    report.line()
    report.heading(title)
    for line in lines:
        report.line("  " + line)


class _Cells:
    """A grid of printed strings with the .shape/[r, c] interface render's matrix layout reads."""

    def __init__(self, rows):
        self.rows = rows
        self.shape = (len(rows), len(rows[0]) if rows else 0)

    def __getitem__(self, index):
        r, c = index
        return self.rows[r][c]


def _text_matrix(report: TextReport, name: str, rows) -> None:
    """D or C, its entries from 1 as diff names them (D[1,2])."""
    report.block(matrix_lines(name, _Cells(rows), str, first=1))


def _latex_matrix(rows) -> str:
    return "\\begin{bmatrix}\n" + " \\\\\n".join(" & ".join(row) for row in rows) + "\n\\end{bmatrix}"


def _latex_blocks(eom: EquationsOfMotion, view: View, abbreviations: Abbreviations | None) -> list[tuple[str, str]]:
    """(title, LaTeX display) pairs shared by the LaTeX and Markdown views."""
    n = eom.n
    printer = Printer(eom, view.fourier, latex=True, abbreviations=abbreviations)
    entries = rendered(eom, printer, at=view.at, qd=view.qd, qdd=view.qdd, decimals=view.decimals)
    blocks = []
    if eom.barycentric and view.at is None:
        lines = [f"{printer.atom(str(symbol))} &= {printer(value)}" for symbol, value in eom.barycentric.items()]
        blocks.append(("Barycentric parameters (m c and the inertia at the frame origin)",
                       "\\begin{aligned}\n" + " \\\\\n".join(lines) + "\n\\end{aligned}"))
    blocks.append(("Inertia matrix", f"D(q) = {_latex_matrix(entries.D)}"))
    if entries.motor is not None:
        blocks.append(("Motor rotor inertia (included in D)", f"D_{{motor}} = {_latex_matrix(entries.motor)}"))
    if entries.christoffel:
        lines = []
        for i, j, k, value in entries.christoffel:
            names = christoffel_name(i, j, k, n, True) + ("" if i == j else " = " + christoffel_name(j, i, k, n, True))
            lines.append(f"{names} &= {value}")
        blocks.append(("Christoffel symbols (nonzero)", "\\begin{aligned}\n" + " \\\\\n".join(lines)
                       + "\n\\end{aligned}"))
    blocks.append(("Coriolis and centrifugal matrix", f"C(q, \\dot{{q}}) = {_latex_matrix(entries.C)}"))
    blocks.append(("Potential energy", f"V = {entries.potential}"))
    blocks.append(("Gravity vector", f"g(q) = {_latex_matrix([[x] for x in entries.gravity])}"))
    for name, vector in entries.terms.items():
        label = "\\mathrm{" + name.replace("_", "\\_") + "}"
        blocks.append((f"Extra term {name} (left-hand side)", f"{label} = {_latex_matrix([[x] for x in vector])}"))
    lines = [f"\\tau_{{{k}}} &= {value}" for k, value in enumerate(entries.tau, 1)]
    blocks.append(("Equations of motion", "\\begin{aligned}\n" + " \\\\\n".join(lines) + "\n\\end{aligned}"))
    return blocks


def _latex(eom: EquationsOfMotion, view: View, abbreviate: bool) -> str:
    spec = eom.spec
    abbreviations = Abbreviations(spec, latex=True) if abbreviate else None
    lines = [f"% robotspec {__version__}: equations of motion of {spec.name}, "
             f"{CONVENTION_TEXT[spec.convention]}", f"% {EQUATION}"]
    lines += [f"% {note}" for note in notes(eom)]
    for label, vector in (("at", view.at), ("qd", view.qd), ("qdd", view.qdd)):
        if vector is not None:
            lines.append(f"% {label}: {vector_view(vector)}")
    for title, body in _latex_blocks(eom, view, abbreviations):
        lines.append(f"% {title}\n\\[\n{body}\n\\]")
    if view.couplings:
        plain = Printer(eom, view.fourier)
        lines += [f"% D{c.k + 1}{c.j + 1}: {coupling_text(c, plain)}" for c in view.couplings]
    if view.checks:
        lines += [f"% {line}" for line in check_lines(view.checks)]
    if abbreviations is not None and abbreviations.used:
        lines.append("where $" + "$, $".join(f"{name} = {sympy.latex(atom)}" for name, atom in abbreviations.legend())
                     + "$.")
    return "\n".join(lines) + "\n"


def _markdown(eom: EquationsOfMotion, view: View, abbreviate: bool) -> str:
    spec = eom.spec
    abbreviations = Abbreviations(spec, latex=True) if abbreviate else None
    lines = [f"# Equations of motion of {spec.name}", "",
             f"- convention: {CONVENTION_TEXT[spec.convention]}",
             f"- coordinates: {', '.join(f'`{c}`' for c in spec.coordinate_names)}",
             "- $" + EQUATION_LATEX + "$"]
    lines += [f"- {note}" for note in notes(eom)]
    for label, vector in (("at", view.at), ("qd", view.qd), ("qdd", view.qdd)):
        if vector is not None:
            lines.append(f"- {label}: {vector_view(vector)}")
    lines.append("")
    for title, body in _latex_blocks(eom, view, abbreviations):
        lines += [f"## {title}", "", "$$", body, "$$", ""]
    if view.couplings:
        lines += ["## Inertial coupling", ""]
        plain = Printer(eom, view.fourier)
        lines += [f"- $D_{{{c.k + 1}{c.j + 1}}}$ {coupling_text(c, plain)}" for c in view.couplings]
        lines.append("")
    if view.checks:
        lines += ["## Checks", ""] + [f"- {line}" for line in check_lines(view.checks)] + [""]
    if abbreviations is not None and abbreviations.used:
        lines.append("Legend: " + ", ".join(f"${name} = {sympy.latex(atom)}$" for name, atom in abbreviations.legend()))
    return "\n".join(lines).rstrip() + "\n"


def render_dynamics(eom: EquationsOfMotion, fmt: str, view: View, abbreviate: bool = True):
    """``robotspec dynamics`` in ``fmt``: a str, or a rich Text for ``text``."""
    if fmt == "json":
        return to_json(dynamics_document(eom, view))
    if fmt == "latex":
        return _latex(eom, view, abbreviate)
    if fmt == "markdown":
        return _markdown(eom, view, abbreviate)
    return _text(eom, view, abbreviate)
