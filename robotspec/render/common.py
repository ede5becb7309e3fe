"""Views of derived results: text (rich on a terminal), LaTeX, Markdown, JSON.

Each ``render_*`` takes a frozen result and a format name and returns either a
string (latex, markdown, json) or a :class:`rich.text.Text` (text), whose
``.plain`` is what a pipe or file receives. All output is deterministic.

Text and LaTeX offer the textbook abbreviations of Spong: c1 = cos(q1),
s23 = sin(q2 + q3), where the digits are the coordinates' positions; a legend
lists those used.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterable

import sympy
from rich.text import Text

from robotspec import __version__
from robotspec.algebra.canonical import expression_text, json_matrix, json_value, json_vector
from robotspec.kinematics.forward import ForwardKinematics
from robotspec.spec.loader import RobotSpec

FORMATS = ("text", "latex", "markdown", "json")
CONVENTION_TEXT = {
    "standard": "standard DH (Spong): A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)",
    "modified": "modified DH (Craig): A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)",
    "general": "general joints (URDF): A_i = Origin(xyz, rpy) Rot(axis, q_i) or Origin Trans(q_i axis)",
}
GRID_WIDTH = 100


# ----------------------------------------------------------------------------
# abbreviations


class Abbreviations:
    """Replaces cos/sin of sums of coordinates by c<digits>/s<digits> symbols."""

    def __init__(self, spec: RobotSpec, latex: bool = False):
        self.spec = spec
        self.latex = latex
        self.used: dict[str, sympy.Expr] = {}
        self._index = {c: i + 1 for i, c in enumerate(spec.coordinates)}

    def _label(self, arg: sympy.Expr) -> str | None:
        terms = sympy.Add.make_args(sympy.expand(arg))
        indices = []
        for term in terms:
            if term not in self._index:
                return None
            indices.append(self._index[term])
        if len(set(indices)) != len(indices):
            return None
        indices.sort()
        joiner = "" if len(self.spec.coordinates) < 10 else ","
        return joiner.join(str(i) for i in indices)

    def __call__(self, expr: sympy.Expr) -> sympy.Expr:
        replacements = {}
        for function, letter in ((sympy.cos, "c"), (sympy.sin, "s")):
            for atom in expr.atoms(function):
                label = self._label(atom.args[0])
                if label is None:
                    continue
                name = f"{letter}_{{{label}}}" if self.latex else f"{letter}{label}"
                replacements[atom] = sympy.Symbol(name)
                self.used[name] = atom
        return expr.xreplace(replacements) if replacements else expr

    def legend(self) -> list[tuple[str, sympy.Expr]]:
        def key(item):
            name, _ = item
            return (name[0], len(name), name)
        return sorted(self.used.items(), key=key)


# ----------------------------------------------------------------------------
# text


def matrix_lines(name: str, matrix, show, first: int = 0) -> list[str]:
    """A matrix as an aligned grid, or one entry per line when too wide, each named as ``diff`` names it:
    ``H_0^3[0,3]`` (rows and columns from ``first``: 0, or 1 for dynamics' D[1,2], robotspec.ci.compare)."""
    cells = [[show(matrix[r, c]) for c in range(matrix.shape[1])] for r in range(matrix.shape[0])]
    widths = [max(len(cells[r][c]) for r in range(len(cells))) for c in range(len(cells[0]))]
    if sum(widths) + 3 * len(widths) + 4 <= GRID_WIDTH:
        lines = [f"{name} ="]
        for row in cells:
            lines.append("  [ " + "   ".join(cell.rjust(width) for cell, width in zip(row, widths)) + " ]")
        return lines
    lines = [f"{name} (entries [row, col], from {first}):"]
    for r, row in enumerate(cells):
        for c, cell in enumerate(row):
            lines.append(f"  {name}[{r + first},{c + first}] = {cell}")
    return lines


def vector_lines(name: str, entries, show) -> list[str]:
    """A vector (fk's position P_0) on one line, or one entry per line when too wide, each named as ``diff``
    names it: ``P_0[0]``, from 0."""
    cells = [show(entry) for entry in entries]
    if sum(len(cell) for cell in cells) + 3 * len(cells) + 4 <= GRID_WIDTH:
        return [f"{name} = [ " + "   ".join(cells) + " ]"]
    return [f"{name} (entries [i], from 0):", *(f"  {name}[{i}] = {cell}" for i, cell in enumerate(cells))]


class TextReport:
    """Builds a rich Text of headings, matrices and notes, with plain fallback."""

    def __init__(self, spec: RobotSpec, abbreviate: bool = True):
        self.text = Text()
        self.abbreviations = Abbreviations(spec) if abbreviate else None

    def show(self, expr) -> str:
        if self.abbreviations is not None:
            expr = self.abbreviations(expr)
        return expression_text(expr)

    def heading(self, line: str) -> None:
        self.text.append(line + "\n", style="bold cyan")

    def line(self, line: str = "", style: str | None = None) -> None:
        self.text.append(line + "\n", style=style)

    def matrix(self, name: str, matrix) -> None:
        self.block(matrix_lines(name, matrix, self.show))

    def vector(self, name: str, entries) -> None:
        self.block(vector_lines(name, entries, self.show))

    def block(self, lines: list[str]) -> None:
        """A matrix's or vector's lines: the first (its name) bold."""
        self.text.append(lines[0] + "\n", style="bold")
        for line in lines[1:]:
            self.line(line)

    def finish(self) -> Text:
        if self.abbreviations is not None and self.abbreviations.used:
            self.line()
            self.heading("legend")
            for name, atom in self.abbreviations.legend():
                self.line(f"  {name} = {expression_text(atom)}")
        return self.text


def header_lines(spec: RobotSpec) -> list[str]:
    return [f"robot: {spec.name}  ({spec.path})",
            f"convention: {CONVENTION_TEXT[spec.convention]}",
            f"coordinates: {', '.join(spec.coordinate_names)}"]


def at_line(at) -> str:
    return "at: " + ", ".join(f"{symbol} = {expression_text(value)}" for symbol, value in at.items())


# ----------------------------------------------------------------------------
# fk


def transform_name(spec: RobotSpec, index: int) -> str:
    return f"H_{spec.links[index - 1].parent}^{index}"


def _link_name(spec: RobotSpec, index: int) -> str:
    return "base" if index == 0 else spec.links[index - 1].name


def fk_document(fk: ForwardKinematics, at=None, overrides=None) -> dict:
    """The JSON document of ``robotspec fk`` (docs/output.md)."""
    spec = fk.spec
    n = spec.end_effector
    document = {
        "robotspec": 1,
        "version": __version__,
        "command": "fk",
        "robot": spec.name,
        "convention": spec.convention,
        "coordinates": list(spec.coordinate_names),
        "transforms": [
            {"name": transform_name(spec, link.index), "parent": _link_name(spec, link.parent),
             "child": link.name, "matrix": json_matrix(fk.transforms[link.index - 1])}
            for link in spec.links],
        "frames": [{"name": f"H_0^{link.index}", "link": link.name, "matrix": json_matrix(fk.frames[link.index - 1])}
                   for link in spec.links],
        "end_effector": {"name": f"H_0^{n}", "link": spec.links[n - 1].name, "matrix": json_matrix(fk.end_effector),
                         "position": json_vector(fk.position), "rotation": json_matrix(fk.rotation)},
    }
    if at is not None:
        document["at"] = {symbol.name: json_value(value) for symbol, value in at.items()}
    if overrides:
        document["set"] = {name: json_value(value) for name, value in sorted(overrides.items())}
    if spec.base != sympy.eye(4):
        document["base"] = json_matrix(spec.base)
    if spec.tool != sympy.eye(4):
        document["tool"] = json_matrix(spec.tool)
    return document


def to_json(document: dict) -> str:
    """Canonical JSON: sorted keys, two-space indent, trailing newline."""
    return json.dumps(document, indent=2, sort_keys=True, ensure_ascii=False) + "\n"


def _fk_text(fk: ForwardKinematics, at, abbreviate: bool) -> Text:
    spec = fk.spec
    report = TextReport(spec, abbreviate)
    for line in header_lines(spec):
        report.line(line)
    if at is not None:
        report.line(at_line(at))
    report.line()
    report.heading("link transforms (each link relative to its parent)")
    for link in spec.links:
        report.matrix(transform_name(spec, link.index), fk.transforms[link.index - 1])
    if spec.base != sympy.eye(4):
        report.matrix("base", spec.base)
    if spec.tool != sympy.eye(4):
        report.matrix("tool", spec.tool)
    report.line()
    n = spec.end_effector
    report.heading(f"end effector: link {spec.links[n - 1].name}" + (" with tool" if spec.tool != sympy.eye(4) else ""))
    report.matrix(f"H_0^{n}", fk.end_effector)
    report.vector("P_0", list(fk.position))
    report.matrix(f"R_0^{n}", fk.rotation)
    if len(spec.links) > 1:
        report.line()
        report.heading("frames H_0^i")
        for link in spec.links[:-1]:
            report.matrix(f"H_0^{link.index}", fk.frames[link.index - 1])
    return report.finish()


_LATEX_SPECIAL = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "#": r"\#", "_": r"\_",
                  "^": r"\^{}", "~": r"\~{}", "{": r"\{", "}": r"\}"}


def latex_text(line: str) -> str:
    """Escape LaTeX's special characters outside $...$ math."""
    parts = line.split("$")
    for k in range(0, len(parts), 2):
        parts[k] = re.sub(r"[\\&%#_^~{}]", lambda m: _LATEX_SPECIAL[m.group()], parts[k])
    return "$".join(parts)


def latex_sections(title: str, settings: str, sections, legend) -> str:
    """A sectioned report as LaTeX: a comment header, one paragraph per (heading, lines), the legend."""
    lines = [f"% robotspec {__version__}: {title}", f"% {settings}"]
    for heading, body in sections:
        lines.append(f"\\paragraph{{{heading.capitalize()}}}")
        lines += [f"{latex_text(line)}\\\\" for line in body]
    if legend:
        lines.append("where " + ", ".join(legend) + ".")
    return "\n".join(lines) + "\n"


def markdown_sections(title: str, spec: RobotSpec, settings: str, sections, legend) -> str:
    """A sectioned report as Markdown: a title, convention and parameters, one list per section, the legend.

    Lines of a section that start with a space become sub-items of the line before.
    """
    lines = [f"# {title}", "", f"- convention: {CONVENTION_TEXT[spec.convention]}", f"- parameters: {settings}"]
    for heading, body in sections:
        lines += ["", f"## {heading.capitalize()}", ""]
        lines += [f"  - {line.strip()}" if line.startswith(" ") else f"- {line}" for line in body]
    if legend:
        lines += ["", "Legend: " + ", ".join(legend)]
    return "\n".join(lines) + "\n"


def latex_matrix(matrix, abbreviations: Abbreviations | None) -> str:
    rows = []
    for r in range(matrix.shape[0]):
        entries = []
        for c in range(matrix.shape[1]):
            entry = matrix[r, c]
            if abbreviations is not None:
                entry = abbreviations(entry)
            entries.append(sympy.latex(entry))
        rows.append(" & ".join(entries))
    return "\\begin{bmatrix}\n" + " \\\\\n".join(rows) + "\n\\end{bmatrix}"


def latex_name(name: str) -> str:
    """H_0^3 -> H_{0}^{3}; P_0 -> P_{0}; R_0^6 -> R_{0}^{6}."""
    return re.sub(r"_(\w+)", r"_{\1}", re.sub(r"\^(\w+)", r"^{\1}", name))


def _fk_blocks(fk: ForwardKinematics) -> list[tuple[str, sympy.ImmutableMatrix]]:
    spec = fk.spec
    n = spec.end_effector
    blocks = [(transform_name(spec, link.index), fk.transforms[link.index - 1]) for link in spec.links]
    blocks += [(f"H_0^{n}", fk.end_effector), ("P_0", fk.position), (f"R_0^{n}", fk.rotation)]
    return blocks


def _legend_latex(abbreviations: Abbreviations) -> list[str]:
    return [f"{name} = {sympy.latex(atom)}" for name, atom in abbreviations.legend()]


def _fk_latex(fk: ForwardKinematics, at, abbreviate: bool) -> str:
    spec = fk.spec
    abbreviations = Abbreviations(spec, latex=True) if abbreviate else None
    lines = [f"% robotspec {__version__}: forward kinematics of {spec.name}, {CONVENTION_TEXT[spec.convention]}"]
    if at is not None:
        lines.append("% " + at_line(at))
    for name, matrix in _fk_blocks(fk):
        lines.append(f"\\[\n{latex_name(name)} = {latex_matrix(matrix, abbreviations)}\n\\]")
    if abbreviations is not None and abbreviations.used:
        lines.append("where $" + "$, $".join(_legend_latex(abbreviations)) + "$.")
    return "\n".join(lines) + "\n"


def _fk_markdown(fk: ForwardKinematics, at, abbreviate: bool) -> str:
    spec = fk.spec
    abbreviations = Abbreviations(spec, latex=True) if abbreviate else None
    lines = [f"# Forward kinematics of {spec.name}", "",
             f"- convention: {CONVENTION_TEXT[spec.convention]}",
             f"- coordinates: {', '.join(f'`{c}`' for c in spec.coordinate_names)}"]
    if at is not None:
        lines.append(f"- {at_line(at)}")
    lines.append("")
    for name, matrix in _fk_blocks(fk):
        lines += [f"## ${latex_name(name)}$", "", "$$", latex_matrix(matrix, abbreviations), "$$", ""]
    if abbreviations is not None and abbreviations.used:
        lines.append("Legend: " + ", ".join(f"${item}$" for item in _legend_latex(abbreviations)))
    return "\n".join(lines).rstrip() + "\n"


def render_fk(fk: ForwardKinematics, fmt: str, at=None, overrides=None, abbreviate: bool = True):
    """``robotspec fk`` in ``fmt``: a str, or a rich Text for ``text``."""
    if fmt == "json":
        return to_json(fk_document(fk, at, overrides))
    if fmt == "latex":
        return _fk_latex(fk, at, abbreviate)
    if fmt == "markdown":
        return _fk_markdown(fk, at, abbreviate)
    return _fk_text(fk, at, abbreviate)


# ----------------------------------------------------------------------------
# info / validate


def _dh_columns(spec: RobotSpec) -> tuple[list[str], list[list[str]]]:
    if spec.convention == "standard":
        head = ["i", "joint", "a_i", "alpha_i", "d_i", "theta_i", "parent"]
    else:
        head = ["i", "joint", "a_{i-1}", "alpha_{i-1}", "d_i", "theta_i", "parent"]
    rows = [[str(link.index), "R" if link.joint == "revolute" else "P", expression_text(link.a),
             expression_text(link.alpha), expression_text(link.d), expression_text(link.theta),
             _link_name(spec, link.parent)] if link.origin is None else
            [str(link.index), "R" if link.joint == "revolute" else "P", "-", "-", "-",
             f"general joint, value {expression_text(link.joint_value)}", _link_name(spec, link.parent)]
            for link in spec.links]
    return head, rows


def info_document(spec: RobotSpec) -> dict:
    head, rows = _dh_columns(spec)
    return {
        "robotspec": 1, "version": __version__, "command": "info", "robot": spec.name,
        "convention": spec.convention, "coordinates": list(spec.coordinate_names),
        "dh": [dict(zip(["index", "joint", "a", "alpha", "d", "theta", "parent"], row)) for row in rows],
        "links": [{"name": link.name, "joint": link.joint, "mass": json_value(link.mass),
                   "com": json_vector(link.com), "inertia": json_matrix(link.inertia),
                   "limits": json_vector(link.limits) if link.limits else None,
                   "velocity_limit": None if link.velocity_limit is None else json_value(link.velocity_limit),
                   "effort_limit": None if link.effort_limit is None else json_value(link.effort_limit)}
                  for link in spec.links],
        "parameters": {p.name: (json_value(p.value) if p.value is not None else None) for p in spec.parameters},
        "configurations": {name: json_vector(values) for name, values in sorted(spec.configurations.items())},
        "gravity": json_vector(spec.gravity),
        "end_effector": spec.links[spec.end_effector - 1].name,
        "content_hash": spec.content_hash,
        **({"conversion": list(spec.conversion)} if spec.conversion else {}),
    }


def _table_lines(head: list[str], rows: Iterable[list[str]]) -> list[str]:
    rows = list(rows)
    widths = [max(len(x) for x in column) for column in zip(head, *rows)]
    def fmt(row):
        return "  ".join(cell.ljust(width) for cell, width in zip(row, widths)).rstrip()
    return [fmt(head), "  ".join("-" * w for w in widths)] + [fmt(row) for row in rows]


def render_info(spec: RobotSpec, fmt: str):
    document = info_document(spec)
    head, rows = _dh_columns(spec)
    if fmt == "json":
        return to_json(document)
    if fmt in ("markdown", "latex"):
        if fmt == "latex":
            body = " \\\\\n".join(" & ".join(f"${cell}$" if i > 1 else cell for i, cell in enumerate(row))
                                   for row in rows)
            return ("\\begin{tabular}{" + "c" * len(head) + "}\n" + " & ".join(f"${h}$" for h in head)
                    + " \\\\\n\\hline\n" + body + "\n\\end{tabular}\n")
        table = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        table += ["| " + " | ".join(f"`{cell}`" for cell in row) + " |" for row in rows]
        return f"# {spec.name}\n\n{CONVENTION_TEXT[spec.convention]}\n\n" + "\n".join(table) + "\n"
    report = TextReport(spec, abbreviate=False)
    for line in header_lines(spec):
        report.line(line)
    if spec.description:
        report.line(f"description: {spec.description}")
    if spec.source:
        report.line(f"source: {spec.source}")
    if spec.conversion:
        report.line()
        report.heading("read from URDF")
        for note in spec.conversion:
            report.line(f"  {note}")
    report.line()
    report.heading("DH table")
    for line in _table_lines(head, rows):
        report.line("  " + line)
    report.line()
    report.heading("parameters")
    for p in spec.parameters:
        report.line(f"  {p.name} = {expression_text(p.value) if p.value is not None else '(symbolic)'}")
    if spec.configurations:
        report.line()
        report.heading("configurations")
        for name, values in sorted(spec.configurations.items()):
            report.line(f"  {name}: [{', '.join(expression_text(v) for v in values)}]")
    return report.finish()


# ----------------------------------------------------------------------------
# diff


def _cell(value) -> str:
    return "(none)" if value is None else (value if isinstance(value, str) else json.dumps(value))


def _unchanged_line(result) -> str:
    counts = result.unchanged
    total = sum(counts.values())
    parts = [f"{counts[key]} {label}" for key, label in (
        ("identical", "identical"), ("exact", "equal by exact algebra"),
        ("numeric", "equal numerically at seeded random points")) if counts.get(key)]
    return f"unchanged: {total}" + (f" ({', '.join(parts)})" if parts else "")


def diff_document(result) -> dict:
    def rows(changes):
        return [{"file": c.file, "name": c.name, "old": c.old, "new": c.new} for c in changes]
    return {"robotspec": 1, "version": __version__, "command": "diff", "old": result.old, "new": result.new,
            "same": result.same, "changed": rows(result.changed), "added": rows(result.added),
            "removed": rows(result.removed), "unchanged": dict(result.unchanged)}


def render_diff(result, fmt: str):
    """``robotspec diff``: text, Markdown (a pull-request comment), JSON, or LaTeX (as Markdown)."""
    if fmt == "json":
        return to_json(diff_document(result))
    sections = (("changed", result.changed), ("added", result.added), ("removed", result.removed))
    if fmt in ("markdown", "latex"):
        verdict = "no derived equation changed" if result.same else (
            f"{len(result.changed)} changed, {len(result.added)} added, {len(result.removed)} removed")
        lines = [f"### robotspec diff: {verdict}", "", f"`{result.old}` → `{result.new}`", ""]
        for title, changes in sections:
            if not changes:
                continue
            lines += [f"#### {title} ({len(changes)})", "", "| file | entry | old | new |", "|---|---|---|---|"]
            lines += [f"| {c.file} | `{c.name}` | `{_cell(c.old)}` | `{_cell(c.new)}` |" for c in changes]
            lines.append("")
        lines.append(_unchanged_line(result))
        return "\n".join(lines) + "\n"
    text = Text()
    text.append(f"robotspec diff {result.old} {result.new}\n", style="bold")
    for title, changes in sections:
        if not changes:
            continue
        text.append(f"{title} ({len(changes)}):\n", style="bold yellow" if title == "changed" else "bold")
        for c in changes:
            text.append(f"  {c.file}  {c.name}\n", style="bold")
            if c.old is not None:
                text.append(f"    - {_cell(c.old)}\n", style="red")
            if c.new is not None:
                text.append(f"    + {_cell(c.new)}\n", style="green")
    text.append(("same" if result.same else "different") + "; " + _unchanged_line(result) + "\n")
    return text
