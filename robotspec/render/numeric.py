"""Views of the equations of motion at a configuration computed numerically (text, LaTeX, Markdown, JSON).

The result (robotspec.compile.pointwise.NumericDynamics) holds floats; the document has
the keys of ``robotspec dynamics --at`` on the exact route (docs/output.md), with
numbers where that one has numbers and, without --qd or --qdd, C and tau as linear
expressions in the velocities q1_dot, ... and accelerations q1_ddot, .... The
potential V is not evaluated on this route (``potential`` is null); --exact derives it.
Numbers are written with 12 significant digits (robotspec.algebra.canonical).
"""

from __future__ import annotations

from robotspec import __version__
from robotspec.algebra.canonical import round_float
from robotspec.algebra.canonical import json_value
from robotspec.render.common import CONVENTION_TEXT, TextReport, matrix_lines, to_json
from robotspec.render.dynamics import EQUATION, View, christoffel_name, notes, text_header, vector_view
from robotspec.spec.expr import as_sympy

FORM = "numbers: every value known, computed numerically (Newton-Euler and composite-rigid-body recursions)"


def number_text(value: float) -> str:
    """A float as the canonical printer writes it: 12 significant digits, no trailing .0."""
    text = repr(round_float(value))
    return text[:-2] if text.endswith(".0") else text


def _linear(constant: float | None, coefficients, names) -> str:
    """sum coefficient*name (+ constant) as text; '0' when empty."""
    parts = [number_text(c) + "*" + name if c != 1 else name for c, name in zip(coefficients, names) if c != 0]
    if constant is not None and constant != 0:
        parts.append(number_text(constant))
    text = " + ".join(parts).replace("+ -", "- ")
    return text or "0"


class _Entries:
    """The printed entries (strings) and the JSON values of one result."""

    def __init__(self, result, view: View, json: bool):
        spec, n = result.spec, result.spec.n
        show = round_float if json else number_text
        velocities = [f"{q.name}_dot" for q in spec.coordinates]
        accelerations = [f"{q.name}_ddot" for q in spec.coordinates]
        self.D = [[show(x) for x in row] for row in result.D.tolist()]
        self.motor = None if result.motor_inertia is None else \
            [[show(x) for x in row] for row in result.motor_inertia.tolist()]
        self.christoffel = [(i + 1, j + 1, k + 1, show(v)) for i, j, k, v in result.nonzero_christoffel()]
        self.gravity = [show(x) for x in result.gravity.tolist()]
        self.terms = {name: [show(x) for x in vector.tolist()] for name, vector in result.terms.items()}
        if result.C is not None:
            self.C = [[show(x) for x in row] for row in result.C.tolist()]
        else:  # C_kj = sum_i c_ijk qd_i
            c = result.christoffel
            self.C = [[_linear(None, (c[:, j, k] + 0.0).tolist(), velocities) for j in range(n)] for k in range(n)]
        if result.tau is not None:
            self.tau = [show(x) for x in result.tau.tolist()]
        else:
            self.tau = [self._tau_text(result, k, velocities, accelerations) for k in range(n)]

    @staticmethod
    def _tau_text(result, k: int, velocities, accelerations) -> str:
        """tau_k = sum_j D_kj qdd_j + sum_ij c_ijk qd_i qd_j + g_k (+ terms), with what is known."""
        n = result.spec.n
        coefficients, names = [], []
        if result.C is None:
            c = result.christoffel
            for i in range(n):
                for j in range(i, n):
                    weight = c[i, j, k] if i == j else c[i, j, k] + c[j, i, k]
                    coefficients.append(float(weight))
                    names.append(f"{velocities[i]}**2" if i == j else f"{velocities[i]}*{velocities[j]}")
            constant = float(result.gravity[k])
        else:
            constant = float((result.C @ result.qd)[k] + result.gravity[k])
        constant += sum(float(vector[k]) for vector in result.terms.values())
        return _linear(constant, result.D[k].tolist() + coefficients, accelerations + names)


def numeric_dynamics_document(result, view: View) -> dict:
    """The JSON document of ``robotspec dynamics --at`` on the numeric route."""
    spec = result.spec
    entries = _Entries(result, view, json=True)
    document = {
        "robotspec": 1, "version": __version__, "command": "dynamics", "robot": spec.name,
        "convention": spec.convention, "coordinates": list(spec.coordinate_names),
        "velocities": [f"{q.name}_dot" for q in spec.coordinates],
        "accelerations": [f"{q.name}_ddot" for q in spec.coordinates],
        "D": entries.D, "C": entries.C, "g": entries.gravity,
        "christoffel": [{"i": i, "j": j, "k": k, "value": value} for i, j, k, value in entries.christoffel],
        "potential": None, "terms": entries.terms, "tau": entries.tau, "notes": notes(result), "form": FORM,
    }
    if entries.motor is not None:
        document["motor_inertia"] = entries.motor
    for key, vector in (("at", view.at), ("qd", view.qd), ("qdd", view.qdd)):
        if vector is not None:
            document[key] = {symbol.name: json_value(as_sympy(value)) for symbol, value in vector.items()}
    if view.overrides:
        document["set"] = {name: json_value(value) for name, value in sorted(view.overrides.items())}
    return document


class _Grid:
    def __init__(self, rows):
        self.rows = rows
        self.shape = (len(rows), len(rows[0]) if rows else 0)

    def __getitem__(self, index):
        return self.rows[index[0]][index[1]]


def _text(result, view: View):
    spec, n = result.spec, result.spec.n
    entries = _Entries(result, view, json=False)
    report = TextReport(spec, abbreviate=False)
    text_header(report, spec, bool(result.terms), notes(result), view, FORM)
    blocks = [("inertia matrix D(q)", "D", entries.D)]
    if entries.motor is not None:
        blocks.append(("of which motor rotor inertia r^2 Jm", "D_motor", entries.motor))
    for title, name, rows in blocks:
        report.line()
        report.heading(title)
        for line in matrix_lines(name, _Grid(rows), str, first=1):
            report.line(line)
    report.line()
    report.heading("Christoffel symbols c_ijk = 1/2 (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k), nonzero, i <= j "
                   "(c_jik = c_ijk)")
    if not entries.christoffel:
        report.line("  all zero")
    report.text.append("".join(f"  {christoffel_name(i, j, k, n)}"
                               + ("" if i == j else " = " + christoffel_name(j, i, k, n)) + f" = {value}\n"
                               for i, j, k, value in entries.christoffel))
    report.line()
    report.heading("Coriolis and centrifugal matrix C, C_kj = sum_i c_ijk qd_i")
    for line in matrix_lines("C", _Grid(entries.C), str, first=1):
        report.line(line)
    report.line()
    report.heading("potential energy V")
    report.line("  not evaluated on the numeric route (give --exact to derive it)")
    sections = [("gravity vector g_k = dV_gravity/dq_k", [f"g{k} = {v}" for k, v in enumerate(entries.gravity, 1)])]
    if entries.terms:
        sections.append(("extra generalized forces (left-hand side)",
                         [f"{name}[{k}] = {v}" for name, vector in entries.terms.items() for k, v in enumerate(vector, 1)]))
    sections.append(("equations of motion, written out", [f"tau{k} = {v}" for k, v in enumerate(entries.tau, 1)]))
    for title, lines in sections:
        report.line()
        report.heading(title)
        for line in lines:
            report.line("  " + line)
    return report.finish()


def _latex_rows(rows) -> str:
    return "\\begin{bmatrix}\n" + " \\\\\n".join(" & ".join(row) for row in rows) + "\n\\end{bmatrix}"


def _blocks(result, view: View) -> list[tuple[str, str]]:
    entries = _Entries(result, view, json=False)
    blocks = [("Inertia matrix", f"D(q) = {_latex_rows(entries.D)}")]
    if entries.motor is not None:
        blocks.append(("Motor rotor inertia (included in D)", f"D_{{motor}} = {_latex_rows(entries.motor)}"))
    if result.C is not None:
        blocks.append(("Coriolis and centrifugal matrix", f"C(q, \\dot{{q}}) = {_latex_rows(entries.C)}"))
    blocks.append(("Gravity vector", f"g(q) = {_latex_rows([[x] for x in entries.gravity])}"))
    if result.tau is not None:
        blocks.append(("Generalized forces", f"\\tau = {_latex_rows([[x] for x in entries.tau])}"))
    return blocks


def render_numeric_dynamics(result, fmt: str, view: View):
    """``robotspec dynamics --at`` on the numeric route in ``fmt``: a str, or a rich Text for ``text``.

    LaTeX and Markdown show D, C (with --qd), g and tau (with --qd and --qdd) as matrices of numbers.
    """
    spec = result.spec
    if fmt == "json":
        return to_json(numeric_dynamics_document(result, view))
    if fmt == "text":
        return _text(result, view)
    at = [f"{label}: {vector_view(vector)}" for label, vector in (("at", view.at), ("qd", view.qd), ("qdd", view.qdd))
          if vector is not None]
    if fmt == "latex":
        lines = [f"% robotspec {__version__}: equations of motion of {spec.name}, {CONVENTION_TEXT[spec.convention]}",
                 f"% {EQUATION}", f"% {FORM}"] + [f"% {line}" for line in notes(result) + at]
        lines += [f"% {title}\n\\[\n{body}\n\\]" for title, body in _blocks(result, view)]
        return "\n".join(lines) + "\n"
    lines = [f"# Equations of motion of {spec.name}", "", f"- convention: {CONVENTION_TEXT[spec.convention]}",
             f"- {FORM}"] + [f"- {line}" for line in notes(result) + at] + [""]
    for title, body in _blocks(result, view):
        lines += [f"## {title}", "", "$$", body, "$$", ""]
    return "\n".join(lines).rstrip() + "\n"

