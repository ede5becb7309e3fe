"""Views of identification: ``robotspec regressor``, ``identify`` and ``excite`` (text, LaTeX, Markdown, JSON).

Symbolic entries of Y and Yb are the reduced trigonometric polynomials of
robotspec.identify.identification.symbolic_outputs printed in product form by
robotspec.algebra.compact (text with the c1/s23 abbreviations and a legend; JSON
strings that parse back with the spec's names plus q1_dot, q1_ddot and the
parameter names of beta). With a configuration they are numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy

from robotspec import __version__
from robotspec.spec.expr import as_sympy
from robotspec.algebra.canonical import expression_text, json_value, round_float
from robotspec.algebra.compact import AngleNames, Trig, compact, to_latex, to_text
from robotspec.identify.identification import Regression, symbolic_outputs
from robotspec.identify.regressor import PARALLEL_AXIS
from robotspec.render.common import Abbreviations, TextReport, header_lines, to_json

EQUATION = "tau = Y(q, qd, qdd) beta = Yb(q, qd, qdd) beta_b"
BETA = ("beta per link i: XX_i XY_i XZ_i YY_i YZ_i ZZ_i MX_i MY_i MZ_i M_i about the origin of link i's frame "
        "(Khalil's standard parameters), then the joint's Ia_i (rotor inertia r^2 Jm), fv_i (viscous: damping b "
        "plus friction viscous), fc_i (Coulomb), f0_i (offset) where the spec has them; springs are not in Y")
BASE = ("base parameters: the columns of Khalil's joint-frame parameters left after regrouping "
        "(Gautier & Khalil 1990), each written as its formula in beta")
NUMERIC_BASE = ("base parameters (numeric robot): the independent columns of Y stacked over random samples, "
                "by QR in beta's order (Gautier 1991), each written as its combination of beta")
NUMERIC_ONLY = "numeric robot: Y is evaluated in floats, not derived symbolically; give --at (--qd, --qdd) for numbers"


@dataclass(frozen=True)
class View:
    """How to show a regression: symbolic, or numbers at (at, qd, qdd) with the parameters' ``values``."""

    at: dict | None = None
    qd: dict | None = None
    qdd: dict | None = None
    values: dict | None = None
    overrides: dict | None = None
    numbers: dict | None = None
    """{"Y", "Yb"} already evaluated at (at, qd, qdd): a closed chain's, whose rows are the actuated ones."""
    mode: str | None = None
    """A closed chain's assembly mode: the configuration whose mode the base parameters were sampled in."""


def closed_lines(result, view: View) -> list[str]:
    """What a closed chain's regressor is (robotspec.identify.closed), for the intro; [] for a tree."""
    loops = result.spec.loops
    if loops is None:
        return []
    names = ", ".join(q.name for q in loops.actuated)
    return [f"closed chain: tau_a = S^T tau_tree = Y_a beta, Y_a = S^T Y_tree with S = d q / d q_a through the "
            f"loops; the rows of Y and Yb are the actuated coordinates' forces ({names})",
            f"base parameters sampled in the assembly mode of {view.mode}; with --at, Y at the assembly of that "
            "mode nearest it (every coordinate printed under 'at')"]


class _Printer:
    """Reduced polynomials (symengine) of one algebra as text or LaTeX."""

    def __init__(self, spec, algebra, latex: bool = False, abbreviations: Abbreviations | None = None):
        self.spec, self.algebra, self.latex, self.abbreviations = spec, algebra, latex, abbreviations
        self.names = AngleNames(tuple(a.c.name for a in algebra.angles), tuple(a.s.name for a in algebra.angles))
        self.dotted = {}
        for q in spec.coordinates:
            self.dotted[f"{q.name}_dot"] = rf"\dot{{{sympy.latex(q)}}}"
            self.dotted[f"{q.name}_ddot"] = rf"\ddot{{{sympy.latex(q)}}}"

    def __call__(self, expr) -> str:
        tree = compact(expr, self.names, (), self.algebra.inexact)
        return to_latex(tree, self.atom) if self.latex else to_text(tree, self.atom)

    def atom(self, base) -> str:
        if isinstance(base, Trig):
            argument = sympy.Add(*[k * angle.value for k, angle in zip(base.k, self.algebra.angles) if k])
            function = (sympy.cos if base.kind == "cos" else sympy.sin)(argument, evaluate=False)
            if self.abbreviations is not None:
                short = self.abbreviations(function)
                if short.is_Symbol:
                    return short.name
            return sympy.latex(function) if self.latex else expression_text(function)
        if not self.latex:
            return base
        return self.dotted.get(base) or sympy.latex(sympy.Symbol(base))


def _numbers(result: Regression, view: View) -> dict:
    """{"Y": (n, p), "Yb": (n, b)} at the view's configuration."""
    if view.numbers is not None:
        return view.numbers
    n = result.spec.n
    row = np.zeros(3 * n)
    for k, q in enumerate(result.spec.coordinates):
        for block, given in enumerate((view.at, view.qd, view.qdd)):
            if given is not None:
                row[block * n + k] = float(as_sympy(given[q]).xreplace(view.values or {}))
    out = result.kernel(view.values or {})(row)
    return {name: out[name][0] for name in ("Y", "Yb")}


def _value(expr):
    """A JSON number, or None when the value is symbolic."""
    expr = as_sympy(expr)
    return json_value(expr) if expr.is_number else None


def regressor_document(result: Regression, view: View) -> dict:
    """The JSON document of ``robotspec regressor`` (docs/output.md)."""
    spec = result.spec
    document = {
        "robotspec": 1, "version": __version__, "command": "regressor", "robot": spec.name,
        "coordinates": list(spec.coordinate_names),
        "velocities": [f"{c}_dot" for c in spec.coordinate_names],
        "accelerations": [f"{c}_ddot" for c in spec.coordinate_names],
        "parameters": [{"name": p.name, "link": p.link, "kind": p.kind, "value": _value(p.value)}
                       for p in result.standard],
        "base_parameters": [{"name": p.name, "definition": expression_text(p.definition), "value": _value(p.value)}
                            for p in result.base.parameters],
        "checks": _checks_json(result),
    }
    if view.at is not None:
        numbers = _numbers(result, view)
        document.update({name: [[round_float(float(x)) for x in row] for row in numbers[name]]
                         for name in ("Y", "Yb")})
        for key, given in (("at", view.at), ("qd", view.qd), ("qdd", view.qdd)):
            if given is not None:
                document[key] = {s.name: json_value(v) for s, v in given.items()}
    elif result.numeric:
        document.update({"Y": None, "Yb": None})
    else:
        algebra, outputs = symbolic_outputs(result)
        printer = _Printer(spec, algebra)
        document.update({name: [[json_value(as_sympy(x)) if not x.free_symbols else printer(x) for x in row]
                                for row in outputs[name]] for name in ("Y", "Yb")})
    document["route"] = "numeric" if result.numeric else "symbolic"
    if spec.loops is not None:
        document["actuated"] = [q.name for q in spec.loops.actuated]
        document["mode"] = view.mode
    if view.overrides:
        document["set"] = {name: json_value(value) for name, value in sorted(view.overrides.items())}
    return document


def _checks_json(result: Regression) -> dict:
    c = result.check
    return {"samples": c.samples, "rank": {"value": c.rank, "expected": c.count, "ok": c.rank_ok},
            "equal": {"max_relative_error": _power_of_ten(c.error), "ok": c.equal_ok},
            "sampled": list(c.sampled), "unresolved": list(result.base.unresolved)}


def _power_of_ten(error: float) -> float:
    """The smallest power of ten >= ``error`` (1e-16 at least): stable across machines' last bits."""
    return 10.0 ** max(-16, math.ceil(math.log10(error))) if error > 0 else 1e-16


def check_lines(result: Regression) -> list[str]:
    c = result.check
    sampled = f" (symbolic parameters drawn from [0.5, 1.5]: {', '.join(c.sampled)})" if c.sampled else ""
    lines = [f"[{'ok' if c.rank_ok else 'FAILED'}] numeric rank of Y stacked over {c.samples} random samples "
             f"= {c.rank}; base parameters: {c.count}{sampled}",
             f"[{'ok' if c.equal_ok else 'FAILED'}] Yb beta_b = Y beta at the same samples for random beta: largest "
             f"relative difference at most {_power_of_ten(c.error):g}"]
    if result.base.unresolved:
        lines.append(f"[FAILED] columns left dependent (no symbolic regrouping found): "
                     f"{', '.join(result.base.unresolved)}")
    return lines


def _entries(name, rows, columns, show) -> list[str]:
    lines = []
    for k, row in enumerate(rows):
        for column, x in zip(columns, row):
            if x != 0:
                lines.append(f"{name}[{k + 1}, {column}] = {show(x)}")
    return lines or [f"{name} = 0"]


def _number(x) -> str:
    return f"{round_float(float(x)):.6g}"


def render_regressor(result: Regression, fmt: str, view: View, abbreviate: bool = True):
    if fmt == "json":
        return to_json(regressor_document(result, view))
    spec = result.spec
    latex = fmt == "latex"
    p_names = [p.name for p in result.standard]
    b_names = [p.name for p in result.base.parameters]
    if view.at is not None:
        numbers = _numbers(result, view)
        y = _entries("Y", numbers["Y"], p_names, _number)
        yb = _entries("Yb", numbers["Yb"], b_names, _number)
        abbreviations = None
    elif result.numeric:
        y = yb = [NUMERIC_ONLY]
        abbreviations = None
    else:
        algebra, outputs = symbolic_outputs(result)
        abbreviations = Abbreviations(spec, latex) if abbreviate and fmt != "markdown" else None
        printer = _Printer(spec, algebra, latex, abbreviations)
        y = _entries("Y", outputs["Y"], p_names, printer)
        yb = _entries("Yb", outputs["Yb"], b_names, printer)
    standard = [f"{p.name} = {expression_text(p.value)}" for p in result.standard]
    base = [f"{p.name} = {expression_text(p.definition)}" + ("" if _value(p.value) is None or
                                                              p.definition == p.value else
                                                              f"  (= {_number(p.value)})")
            for p in result.base.parameters]
    sections = [("standard parameters beta (p = %d), values from the spec" % len(p_names), standard),
                ("Y, nonzero entries [row, parameter]", y),
                ("base parameters beta_b (b = %d)" % len(b_names), base),
                ("Yb, nonzero entries [row, base parameter]", yb),
                ("checks", check_lines(result))]
    intro = [EQUATION, BETA, "parallel axes: " + PARALLEL_AXIS, NUMERIC_BASE if result.numeric else BASE,
             *closed_lines(result, view)]
    if view.at is not None:
        intro.append("at: " + "; ".join(", ".join(f"{s.name}{suffix} = {expression_text(v)}" for s, v in given.items())
                                        for given, suffix in ((view.at, ""), (view.qd, "_dot"), (view.qdd, "_ddot"))
                                        if given))
    if fmt == "markdown":
        out = [f"# Regressor of {spec.name}", "", *(f"- {line}" for line in intro), ""]
        for title, lines in sections:
            out += [f"## {title}", "", *(f"- `{line}`" for line in lines), ""]
        return "\n".join(out)
    if latex:
        out = [f"% robotspec {__version__}: regressor of {spec.name}", *(f"% {line}" for line in intro),
               r"\begin{align*}"]
        latex_sections = [(sections[0][0], [(p.name, sympy.latex(p.value)) for p in result.standard]),
                          (sections[1][0], [tuple(line.split(" = ", 1)) for line in y]),
                          (sections[2][0], [(p.name, sympy.latex(p.definition)) for p in result.base.parameters]),
                          (sections[3][0], [tuple(line.split(" = ", 1)) for line in yb])]
        for title, pairs in latex_sections:
            out.append(rf"&\text{{{title.replace('_', chr(92) + '_')}}} \\")
            out += [rf"{_latex_left(left)} &= {right} \\" for left, right in pairs]
        out.append(r"\end{align*}")
        out += [f"% {line}" for line in check_lines(result)]
        return "\n".join(out) + "\n"
    report = TextReport(spec, abbreviate=False)
    report.abbreviations = abbreviations
    for line in header_lines(spec):
        report.line(line)
    report.line()
    for line in intro:
        report.line(line)
    for title, lines in sections:
        report.line()
        report.heading(title)
        for line in lines:
            style = "red" if line.startswith("[FAILED]") else "green" if line.startswith("[ok]") else None
            report.line("  " + line, style=style)
    return report.finish()


def _latex_left(name: str) -> str:
    if "[" in name:
        head, _, rest = name.partition("[")
        return f"{head}_{{{rest.rstrip(']').replace(' ', '')}}}"
    return sympy.latex(sympy.Symbol(name))


# ----------------------------------------------------------------------------
# identify


def _json_number(x):
    return None if x is None or not math.isfinite(float(x)) else round_float(float(x))


def _document(result: Regression, mode: str, samples: int) -> dict:
    document = {"robotspec": 1, "version": __version__, "command": "identify", "robot": result.spec.name,
                "coordinates": list(result.spec.coordinate_names), "mode": mode, "samples": samples,
                "route": "numeric" if result.numeric else "symbolic"}
    if result.spec.loops is not None:
        document["actuated"] = list(result.equation_names)
    return document


def _link_names(result: Regression) -> dict:
    return {link.index: link.name for link in result.spec.links}


def identify_document(result: Regression, identified) -> dict:
    """The JSON document of ``robotspec identify`` (docs/output.md)."""
    fit = identified.fit
    number = _json_number
    names = _link_names(result)
    document = _document(result, "fit", fit.samples)
    document.update({
        "method": fit.method,
        "base_parameters": [{"name": name, "definition": expression_text(p.definition), "estimate": number(e),
                             "std": number(s), "relative_std": number(r)}
                            for name, p, e, s, r in zip(fit.names, result.base.parameters, fit.estimate, fit.std,
                                                        fit.relative_std)],
        "condition_number": number(fit.condition_number),
        "residual_rms": [number(x) for x in fit.residual_rms],
        "standard_parameters": [{"name": p.name, "link": p.link, "kind": p.kind, "estimate": number(x)}
                                for p, x in zip(result.standard, identified.beta)],
        "physical": identified.physical,
        "pseudo_inertia": [{"link": link, "name": names.get(link, ""),
                            "smallest_eigenvalue": number(identified.eigenvalues[link]),
                            "unconstrained_smallest_eigenvalue": number(identified.unconstrained_eigenvalues[link])}
                           for link in sorted(identified.eigenvalues)],
        "warnings": identified.warnings(result),
    })
    if identified.iterations is not None:
        document["iterations"] = identified.iterations
    return document


METHOD_NAMES = {"wls": "weighted least squares (Gautier: weights 1/sigma_j from each joint's residual)",
                "ols": "ordinary least squares",
                "irls": "iteratively reweighted least squares (Huber weights, c = 1.345, per-joint scale 1.4826 MAD)",
                "iv": "IDIM-IV (Janot, Vandanjon and Gautier 2014: instruments from simulating the estimate with the "
                      "measured torques)",
                "physical": "physically consistent least squares (every link's pseudo-inertia PSD, "
                            "drives >= 0; an SDP solved by Clarabel)"}


def _table(head, rows) -> list[str]:
    widths = [max(len(head[i]), *(len(r[i]) for r in rows)) for i in range(len(head))]

    def line(cells):
        return "  " + "  ".join(c.ljust(widths[0]) if i == 0 else c.rjust(widths[i]) for i, c in enumerate(cells))
    return [line(head), *(line(r) for r in rows)]


def _plain(result: Regression, sections) -> str:
    report = TextReport(result.spec, abbreviate=False)
    for line in header_lines(result.spec):
        report.line(line)
    for title, lines in sections:
        report.line()
        if title:
            report.heading(title)
        for line in lines:
            report.line(line)
    return report.finish()


def _markdown_table(head, rows) -> list[str]:
    return ["| " + " | ".join(head) + " |", "|" + "---|" + "---:|" * (len(head) - 1),
            *("| " + " | ".join(r) + " |" for r in rows)]


def render_identify(result: Regression, identified, fmt: str):
    document = identify_document(result, identified)
    if fmt == "json":
        return to_json(document)
    fit = identified.fit
    head = ["parameter", "estimate", "std", "relative std %"]
    rows = [[p["name"], _cell(p["estimate"]), _cell(p["std"]), _cell(p["relative_std"], 3)]
            for p in document["base_parameters"]]
    summary = [f"{fit.samples} samples x {len(fit.residual_rms)} joints, {len(rows)} base parameters; "
               f"{METHOD_NAMES[fit.method]}"
               + ("" if identified.iterations is None else f", {identified.iterations} passes over the data"),
               f"condition number of the stacked regressor: {_cell(fit.condition_number, 4)}",
               "residual RMS per joint: " + ", ".join(f"{c} {_cell(x, 4)}" for c, x in
                                                     zip(result.equation_names, fit.residual_rms)),
               "physically consistent: " + ("yes" if identified.physical else "no")]
    links = [[str(p["link"]), p["name"], _cell(p["smallest_eigenvalue"], 4),
              _cell(p["unconstrained_smallest_eigenvalue"], 4)] for p in document["pseudo_inertia"]]
    link_head = ["link", "name", "smallest eigenvalue of J", "unconstrained fit's"]
    standard = [[p["name"], _cell(p["estimate"])] for p in document["standard_parameters"]]
    if fmt == "latex":
        body = " \\\\\n".join(" & ".join(f"${sympy.latex(sympy.Symbol(r[0]))}$" if i == 0 else r[i]
                                        for i in range(4)) for r in rows)
        return ("% " + "\n% ".join(summary) + "\n\\begin{tabular}{lrrr}\n" + " & ".join(head)
                + " \\\\\n\\hline\n" + body + "\n\\end{tabular}\n")
    if fmt == "markdown":
        return "\n".join([f"# Identified base parameters of {result.spec.name}", "",
                          *(f"- {s}" for s in summary), "", *_markdown_table(head, rows), "",
                          "## pseudo-inertia per link", "", *_markdown_table(link_head, links), "",
                          "## standard parameters", "", *_markdown_table(["parameter", "estimate"], standard)]) + "\n"
    sections = [("", summary), ("base parameters", _table(head, rows))]
    if links:
        sections.append(("pseudo-inertia per link (>= 0: a rigid body has these parameters)",
                         _table(link_head, links)))
    sections.append(("standard parameters (reproducing the base parameters"
                     + ("" if fit.method == "physical" else "; the nearest the spec's values") + ")",
                     _table(["parameter", "estimate"], standard)))
    if document["warnings"]:
        sections.append(("warnings", [f"  {w}" for w in document["warnings"]]))
    return _plain(result, sections)


def render_evaluate(result: Regression, rms, samples: int, fmt: str):
    document = _document(result, "evaluate", samples)
    document["residual_rms"] = [_json_number(x) for x in rms]
    if fmt == "json":
        return to_json(document)
    lines = [f"the spec's own parameters on {samples} samples (no fit)",
             "residual RMS per joint: " + ", ".join(f"{c} {_cell(x, 4)}" for c, x in
                                                   zip(result.equation_names, rms))]
    if fmt in ("markdown", "latex"):
        mark = "- " if fmt == "markdown" else "% "
        return "\n".join(mark + line for line in lines) + "\n"
    return _plain(result, [("", lines)])


def render_compare(result: Regression, comparison, fmt: str):
    from robotspec.identify.methods import max_relative_std
    samples = comparison.rows[0][1].fit.samples if comparison.rows else 0
    document = _document(result, "compare", samples)
    document["methods"] = [{"method": method, "residual_rms": [_json_number(x) for x in found.fit.residual_rms],
                            "condition_number": _json_number(found.fit.condition_number),
                            "max_relative_std": _json_number(max_relative_std(found.fit)),
                            "physical": found.physical} for method, found in comparison.rows]
    document["declined"] = [{"method": m, "reason": r} for m, r in comparison.declined.items()]
    if fmt == "json":
        return to_json(document)
    head = ["method", "residual RMS (all joints)", "condition number", "max relative std %", "physical"]
    rows = []
    for method, found in comparison.rows:
        total = float(np.sqrt(np.mean(np.asarray(found.fit.residual_rms) ** 2)))
        rows.append([method, _cell(total, 6), _cell(found.fit.condition_number, 4),
                     _cell(max_relative_std(found.fit), 3), "yes" if found.physical else "no"])
    declined = [f"{m}: declined: {r}" for m, r in comparison.declined.items()]
    if fmt in ("markdown", "latex"):
        if fmt == "latex":
            return "\n".join("% " + "  ".join(r) for r in [head, *rows]) + "\n" + "\n".join(f"% {d}" for d in declined) + "\n"
        return "\n".join([*_markdown_table(head, rows), "", *(f"- {d}" for d in declined)]) + "\n"
    return _plain(result, [("methods on the same data", _table(head, rows)), ("", [f"  {d}" for d in declined])])


def render_per_file(result: Regression, found, fmt: str):
    document = _document(result, "per_file", found.pooled.samples)
    number = _json_number
    document["pooled"] = [{"name": n, "estimate": number(e), "std": number(s)}
                          for n, e, s in zip(found.pooled.names, found.pooled.estimate, found.pooled.std)]
    document["threshold"] = number(found.threshold)
    document["files"] = [{"path": path, "samples": f.samples,
                          "estimates": [number(x) for x in f.estimate], "std": [number(x) for x in f.std],
                          "z": [number(x) for x in z], "distance": number(distance), "outlier": outlier,
                          "beyond_3_sigma": [n for n, v in zip(f.names, z) if abs(v) > 3]}
                         for path, f, z, distance, outlier in zip(found.paths, found.fits, found.z, found.distance,
                                                                  found.outliers)]
    if fmt == "json":
        return to_json(document)
    head = ["file", "samples", "distance", "outlier", "parameters beyond 3 sigma"]
    rows = [[path, str(f.samples), _cell(distance, 4), "yes" if outlier else "no",
             ", ".join(n for n, v in zip(f.names, z) if abs(v) > 3) or "-"]
            for path, f, z, distance, outlier in zip(found.paths, found.fits, found.z, found.distance,
                                                     found.outliers)]
    if fmt in ("markdown", "latex"):
        if fmt == "latex":
            return "\n".join("% " + "  ".join(r) for r in [head, *rows]) + "\n"
        return "\n".join(_markdown_table(head, rows)) + "\n"
    title = (f"{len(rows)} files, each fitted alone: distance d^T C^-1 d from the other files kept (chi-square, "
             f"{len(found.pooled.names)} degrees of freedom; outlier past {found.threshold:.4g}, the 3-sigma tail)")
    return _plain(result, [(title, _table(head, rows))])


def spec_bounds(spec) -> dict:
    """{link: robotspec.identify.physical.Bounds} from the spec's mass_bounds and com_box (numbers)."""
    from robotspec.identify.physical import Bounds
    values = spec.parameter_values()
    out = {}
    for link in spec.links:
        if link.mass_bounds is None and link.com_box is None:
            continue

        def number(x):
            return float(as_sympy(x).xreplace(values))
        mass = None if link.mass_bounds is None else tuple(number(x) for x in link.mass_bounds)
        com = None if link.com_box is None else tuple(tuple(number(x) for x in corner) for corner in link.com_box)
        out[link.index] = Bounds(mass, com)
    return out


def _cell(value, digits: int = 6) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "inf"
    return f"{value:.{digits}g}"


# ----------------------------------------------------------------------------
# excite


def excite_document(result: Regression, excitation, path: str | None, mode: str | None = None) -> dict:
    """The JSON summary of ``robotspec excite`` (docs/output.md); ``mode`` a closed chain's assembly mode."""
    best, first = excitation.optimized, excitation.random
    document = {
        "robotspec": 1, "version": __version__, "command": "excite", "robot": result.spec.name,
        "condition_number": round_float(best.condition) if math.isfinite(best.condition) else None,
        "random_condition_number": round_float(first.condition) if math.isfinite(first.condition) else None,
        "period": best.period, "harmonics": excitation.harmonics, "samples": len(best.time),
        "evaluations": excitation.evaluations, "output": path,
        "a": [[round_float(x) for x in row] for row in best.a], "b": [[round_float(x) for x in row] for row in best.b],
        "q0": [round_float(x) for x in best.q0],
    }
    if result.spec.loops is not None:
        document.update({"actuated": list(result.equation_names), "mode": mode})
    return document


def render_excite(result: Regression, excitation, fmt: str, path: str | None, mode: str | None = None):
    document = excite_document(result, excitation, path, mode)
    if fmt == "json":
        return to_json(document)
    lines = [f"Fourier trajectory (Swevers): period {document['period']:g} s, {document['harmonics']} harmonics, "
             f"{document['samples']} samples, {len(result.base)} base parameters",
             f"condition number of the stacked base regressor: {_cell(excitation.optimized.condition, 4)} "
             f"(a random trajectory of the same form: {_cell(excitation.random.condition, 4)}; "
             f"{document['evaluations']} trajectories tried)"]
    if result.spec.loops is not None:
        lines.append(f"closed chain: the series drives {', '.join(document['actuated'])} about the assembly mode of "
                     f"{mode}; the passive coordinates follow in that mode (every coordinate written, tau of the "
                     "actuated ones)")
    if path:
        lines.append(f"wrote {path}")
    if fmt == "markdown":
        return "\n".join(f"- {line}" for line in lines) + "\n"
    if fmt == "latex":
        return "\n".join(f"% {line}" for line in lines) + "\n"
    report = TextReport(result.spec, abbreviate=False)
    for line in lines:
        report.line(line)
    return report.finish()
