"""Views of the ``jacobian`` and ``singular`` results: text, LaTeX, Markdown, JSON.

Same rules as robotspec.render.common: text is a rich Text whose ``.plain`` a pipe
receives, with Spong's abbreviations (c1 = cos q1, s23 = sin(q2 + q3)) and a
legend; JSON is canonical (sorted keys, numbers to 12 significant digits,
expressions as strings that parse back with robotspec.spec.expr).
"""

from __future__ import annotations

import math

import sympy

from robotspec.spec.expr import as_sympy
from robotspec import __version__
from robotspec.algebra.canonical import expression_text, json_matrix, json_value, json_vector
from robotspec.singular.jacobian import JacobianResult, Measures
from robotspec.singular.naming import ROW_WORDS
from robotspec.render.common import (CONVENTION_TEXT, Abbreviations, TextReport, at_line, header_lines, latex_matrix,
                                     latex_sections, markdown_sections, to_json)
from robotspec.singular.results import Example, SingularityAnalysis, Singularity
from robotspec.kinematics.structure import ROWS

METHOD_TEXT = {
    "decoupled": "kinematic decoupling at the wrist centre: det J = det J11 det J22",
    "determinant": "the determinant of the square task block of J",
    "minors": "the maximal minors of the task rows (Cauchy-Binet: det(J J^T) is the sum of their squares)",
}


def _values(mapping) -> dict:
    return {symbol.name if hasattr(symbol, "name") else str(symbol): json_value(value)
            for symbol, value in mapping.items()}


def _base_document(spec, command: str) -> dict:
    return {"robotspec": 1, "version": __version__, "command": command, "robot": spec.name,
            "convention": spec.convention, "coordinates": list(spec.coordinate_names)}


def _point_document(point, position=None) -> dict:
    document = {"kind": point.kind, "name": point.name, "link": point.body, "frame": point.anchor,
                "offset": json_vector(point.offset)}
    if position is not None:
        document["position"] = json_vector(position)
    return document


# ----------------------------------------------------------------------------
# jacobian


def jacobian_document(result: JacobianResult, measures: Measures | None = None) -> dict:
    """The JSON document of ``robotspec jacobian`` (docs/output.md)."""
    spec = result.spec
    document = _base_document(spec, "jacobian")
    document.update({"rows": list(ROWS), "columns": list(spec.coordinate_names),
                     "point": _point_document(result.point, result.position),
                     "jacobian": json_matrix(result.matrix)})
    if result.at is not None:
        document["at"] = _values(result.at)
    if result.overrides:
        document["set"] = {name: json_value(value) for name, value in sorted(result.overrides.items())}
    if measures is not None:
        document["measures"] = _measures_document(measures)
    return document


def _number(value: float):
    return json_value(value) if math.isfinite(value) else "inf"


def _measures_document(measures: Measures) -> dict:
    return {"task_rows": list(measures.task_rows), "singular_values": [_number(s) for s in measures.singular_values],
            "manipulability": _number(measures.manipulability), "condition_number": _number(measures.condition_number),
            "smallest_singular_value": _number(measures.smallest_singular_value)}


def _measure_lines(measures: Measures) -> list[str]:
    rows = ", ".join(ROW_WORDS[r] for r in measures.task_rows)
    values = ", ".join(expression_text(sympy.Float(s, 12)) for s in measures.singular_values)
    condition = "inf (singular)" if not math.isfinite(measures.condition_number) else \
        expression_text(sympy.Float(measures.condition_number, 12))
    return [f"task rows: {rows}",
            f"singular values: {values}",
            f"manipulability (Yoshikawa, sqrt det(J J^T)): {expression_text(sympy.Float(measures.manipulability, 12))}",
            f"condition number: {condition}",
            f"smallest singular value: {expression_text(sympy.Float(measures.smallest_singular_value, 12))}"]


def render_jacobian(result: JacobianResult, fmt: str, measures: Measures | None = None, abbreviate: bool = True):
    """``robotspec jacobian`` in ``fmt``: a str, or a rich Text for ``text``."""
    spec = result.spec
    if fmt == "json":
        return to_json(jacobian_document(result, measures))
    title = f"geometric Jacobian of {spec.name} at the {result.point.name} (rows [v; omega], world frame)"
    if fmt in ("latex", "markdown"):
        abbreviations = Abbreviations(spec, latex=True) if abbreviate else None
        body = latex_matrix(result.matrix, abbreviations)
        at = [at_line(result.at)] if result.at is not None else []
        extra = _measure_lines(measures) if measures is not None else []
        legend = [f"{name} = {sympy.latex(atom)}" for name, atom in abbreviations.legend()] if abbreviations else []
        if fmt == "latex":
            lines = [f"% robotspec {__version__}: {title}"] + [f"% {line}" for line in at + extra]
            lines.append(f"\\[\nJ = {body}\n\\]")
            if legend:
                lines.append("where $" + "$, $".join(legend) + "$.")
            return "\n".join(lines) + "\n"
        lines = [f"# Jacobian of {spec.name}", "", f"- {title}",
                 f"- columns: {', '.join(f'`{c}`' for c in spec.coordinate_names)}"]
        lines += [f"- {line}" for line in at + extra]
        lines += ["", "$$", f"J = {body}", "$$"]
        if legend:
            lines += ["", "Legend: " + ", ".join(f"${item}$" for item in legend)]
        return "\n".join(lines) + "\n"
    report = TextReport(spec, abbreviate)
    for line in header_lines(spec):
        report.line(line)
    if result.at is not None:
        report.line(at_line(result.at))
    report.line(f"point: {result.point.name}; rows vx vy vz wx wy wz (world frame), columns "
                f"{' '.join(spec.coordinate_names)}")
    report.line()
    report.matrix("J", result.matrix)
    report.vector("p", list(result.position))
    if measures is not None:
        report.line()
        report.heading("measures")
        for line in _measure_lines(measures):
            report.line("  " + line)
    return report.finish()


# ----------------------------------------------------------------------------
# singular


def _example_document(example: Example, generic_rank: int) -> dict:
    return {"example": _values(example.configuration), "rank": example.rank, "generic_rank": generic_rank,
            "nearby": _values(example.nearby), "nearby_rank": example.nearby_rank}


def _solutions(singularity: Singularity):
    if singularity.solutions is None:
        return None
    return [{q.name: json_value(v) for q, v in solution.items()} for solution in singularity.solutions]


def _singularity_document(singularity: Singularity) -> dict:
    verified = None
    if singularity.examples:
        verified = _example_document(singularity.examples[0], singularity.generic_rank)
        verified["examples"] = [_example_document(e, singularity.generic_rank) for e in singularity.examples]
        verified["passed"] = singularity.verified
    return {"kind": singularity.kind, "name": singularity.name,
            "factor": json_value(singularity.factor) if singularity.factor is not None else None,
            "equations": [json_value(e) for e in singularity.equations],
            "variable": singularity.variable.name if singularity.variable is not None else None,
            "solutions": _solutions(singularity), "meaning": singularity.meaning, "verified": verified}


def singular_document(analysis: SingularityAnalysis) -> dict:
    """The JSON document of ``robotspec singular`` (docs/output.md)."""
    spec, wrist = analysis.spec, analysis.wrist
    document = _base_document(spec, "singular")
    document.update({
        "numeric": analysis.numeric,
        "wrist": {"spherical": wrist.spherical, "joints": [spec.links[i - 1].name for i in wrist.links],
                  "coordinates": [q.name for q in wrist.coordinates], "axes": list(wrist.axes),
                  "center": ({"frame": wrist.anchor, "position": json_vector(wrist.center)}
                             if wrist.center is not None else None),
                  "reason": wrist.reason},
        "point": _point_document(analysis.point),
        "frame": "world" if analysis.frame is None else analysis.frame,
        "method": analysis.method,
        "generic_rank": analysis.generic_rank,
        "task_rows": list(analysis.task_rows),
        "determinant": json_value(analysis.determinant) if analysis.determinant is not None else None,
        "blocks": ({name: json_value(expr) for name, expr in analysis.blocks.items()}
                   if analysis.blocks is not None else None),
        "minors": [{"columns": [q.name for q in columns], "minor": json_value(minor)}
                   for columns, minor in analysis.minors],
        "parameter_factors": [{"factor": json_value(p.factor), "condition": p.condition}
                              for p in analysis.parameter_factors],
        "singularities": [_singularity_document(s) for s in analysis.singularities],
        "checks": [_check_document(c) for c in analysis.checks],
        "check_parameters": _values(analysis.check_values),
        "notes": list(analysis.notes),
    })
    if analysis.overrides:
        document["set"] = {name: json_value(value) for name, value in sorted(analysis.overrides.items())}
    return document


def _check_document(check) -> dict:
    """A check; a numeric one with the largest difference it found (the detail gives the bound)."""
    document = {"name": check.name, "passed": check.passed, "detail": check.detail}
    if check.difference is not None:
        document["largest_difference"] = _number(check.difference)
    return document


class _Writer:
    """Shared walk of a SingularityAnalysis for the text, LaTeX and Markdown views."""

    def __init__(self, analysis: SingularityAnalysis, fmt: str, abbreviate: bool):
        self.analysis, self.fmt = analysis, fmt
        self.abbreviations = Abbreviations(analysis.spec, latex=fmt != "text") if abbreviate else None

    def math(self, expr) -> str:
        if self.abbreviations is not None:
            expr = self.abbreviations(expr)
        if self.fmt == "text":
            return expression_text(expr)
        return sympy.latex(expr)

    def inline(self, expr) -> str:
        return self.math(expr) if self.fmt == "text" else f"${self.math(expr)}$"

    def solution_text(self, solution) -> str:
        return ", ".join(f"{self.inline(sympy.Eq(q, v, evaluate=False))}" if self.fmt != "text"
                         else f"{q} = {self.math(v)}" for q, v in solution.items())

    def example_text(self, example: Example, generic_rank: int) -> str:
        here = ", ".join(f"{q} = {expression_text(_short(v))}" for q, v in example.configuration.items())
        moved = ", ".join(f"{q} = {expression_text(_short(v))}" for q, v in example.nearby.items()
                          if v != example.configuration[q])
        status = "ok" if example.rank < generic_rank == example.nearby_rank else "FAILED"
        return (f"[{status}] rank {example.rank} (generic {generic_rank}) at {here}; "
                f"rank {example.nearby_rank} nearby at {moved or 'the same point'}")

    def sections(self) -> list[tuple[str, list[str]]]:
        """(heading, lines) pairs, each line already in the format's math notation."""
        a, spec = self.analysis, self.analysis.spec
        wrist = a.wrist
        sections = []
        lines = [f"{'yes' if wrist.spherical else 'no'}: {wrist.reason}"]
        if wrist.spherical:
            names = ", ".join(f"{spec.links[i - 1].name} ({wrist.axes[k]})" for k, i in enumerate(wrist.links))
            lines.insert(0, f"joints {names}")
        sections.append(("spherical wrist", lines))
        frame = "the world frame" if a.frame is None else f"frame {a.frame} (a rotation of the world frame: " \
                                                          "same rank, determinant and minors)"
        rows = ", ".join(ROW_WORDS[r] for r in a.task_rows)
        sections.append(("method", [f"reference point: {a.point.name}; J expressed in {frame}",
                                    f"generic rank {a.generic_rank}; task rows {rows}",
                                    METHOD_TEXT[a.method]]))
        det_lines = []
        if a.blocks is not None:
            det_lines.append(f"det J11 (arm) = {self.inline(a.blocks['arm'])}")
            det_lines.append(f"det J22 (wrist) = {self.inline(a.blocks['wrist'])}")
        if a.determinant is not None:
            det_lines.append(f"det J = {self.inline(a.determinant)}")
        for columns, minor in a.minors:
            names = " ".join(q.name for q in columns)
            det_lines.append(f"minor of columns {names} = {self.inline(minor)}")
        sections.append(("determinant" if a.method != "minors" else "minors", det_lines))
        if a.parameter_factors:
            sections.append(("parameter factors (set aside)",
                             [f"{self.inline(p.factor)}: nonzero unless {p.condition}" for p in a.parameter_factors]))
        conditions = []
        for k, s in enumerate(a.singularities, 1):
            equations = " and ".join(self.inline(sympy.Eq(e, 0, evaluate=False)) if self.fmt != "text"
                                     else f"{self.math(e)} = 0" for e in s.equations)
            conditions.append(f"{k}. {s.name} ({s.kind}): {equations}")
            if s.solutions is not None:
                conditions.append("   solutions: " + "; ".join(self.solution_text(x) for x in s.solutions))
            else:
                conditions.append("   no closed-form solution: the condition is the equation above")
            conditions.append(f"   meaning: {s.meaning}")
            for example in s.examples:
                conditions.append(f"   {self.example_text(example, s.generic_rank)}")
            if not s.examples:
                conditions.append("   not verified: no configuration on it was found")
        sections.append(("singularities", conditions or ["none"]))
        if a.checks:
            sections.append(("checks", [f"[{'ok' if c.passed else 'FAILED'}] {c.name}: {c.detail}" for c in a.checks]))
        if a.check_values:
            values = ", ".join(f"{p} = {expression_text(v)}" for p, v in a.check_values.items())
            sections.append(("numbers used for the checks", [values]))
        if a.notes:
            sections.append(("notes", list(a.notes)))
        return sections

    def legend(self) -> list[str]:
        if self.abbreviations is None:
            return []
        if self.fmt == "text":
            return [f"{name} = {expression_text(atom)}" for name, atom in self.abbreviations.legend()]
        return [f"${name} = {sympy.latex(atom)}$" for name, atom in self.abbreviations.legend()]


def _short(value):
    """A float to 6 significant digits (exact values stay)."""
    value = as_sympy(value)
    return sympy.Float(float(f"{float(value):.6g}")) if value.is_Float else value


def _settings(analysis: SingularityAnalysis) -> str:
    if analysis.numeric:
        text = "the spec's parameter values"
    else:
        text = "symbolic parameters (--numeric uses the spec's values)"
    if analysis.overrides:
        text += "; --set " + ", ".join(f"{k} = {expression_text(v)}" for k, v in sorted(analysis.overrides.items()))
    return text


def render_singular(analysis: SingularityAnalysis, fmt: str, abbreviate: bool = True):
    """``robotspec singular`` in ``fmt``: a str, or a rich Text for ``text``."""
    spec = analysis.spec
    if fmt == "json":
        return to_json(singular_document(analysis))
    writer = _Writer(analysis, fmt, abbreviate)
    sections = writer.sections()
    if fmt == "latex":
        return latex_sections(f"singularities of {spec.name}, {CONVENTION_TEXT[spec.convention]}",
                              _settings(analysis), sections, writer.legend())
    if fmt == "markdown":
        return markdown_sections(f"Singularities of {spec.name}", spec, _settings(analysis), sections, writer.legend())
    report = TextReport(spec, abbreviate=False)
    report.abbreviations = writer.abbreviations
    for line in header_lines(spec):
        report.line(line)
    report.line(f"parameters: {_settings(analysis)}")
    for heading, body in sections:
        report.line()
        report.heading(heading)
        for line in body:
            report.line("  " + line)
    return report.finish() if writer.abbreviations is not None else report.text

