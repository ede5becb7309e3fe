"""``robotspec ik``: the closed form (or why there is none) and the solutions for a target,
as text, LaTeX, Markdown or JSON (docs/output.md, "ik").

Numbers in text, Markdown and LaTeX are the project's: 12 significant digits
(robotspec.render.numeric.number_text), rounding noise below 1e-13 of the largest
entry (at least 1) of the target matrix, or of a solution's joint values, shown as 0
(robotspec.compile.pointwise.cleaned). JSON keeps the floats (12 significant digits,
docs/output.md).
"""

from __future__ import annotations

import numpy as np
import sympy
from rich.text import Text

from robotspec import __version__
from robotspec.algebra.canonical import expression_text, json_value, round_float
from robotspec.compile.pointwise import cleaned
from robotspec.ik.branches import WORDS, branch_name
from robotspec.ik.steps import ClosedForm, Definition, Step
from robotspec.ik.solve import SEEDS
from robotspec.render.common import (CONVENTION_TEXT, Abbreviations, header_lines, latex_sections, markdown_sections,
                                     to_json)
from robotspec.render.numeric import number_text
from robotspec.spec.expr import as_sympy

REASONS = {
    "redundant": "the arm has more joints ({n}) than task directions ({dof}): the solutions form families, "
                 "with no finite list to write",
    "stuck": "after {solved} every remaining equation of the chain involves two or more of {left} "
             "(no spherical wrist, no three parallel axes to decouple them)",
    "structure": "the end effector's chain is not a serial chain of all the coordinates",
    "algebra": "some link entries are not polynomials in sines and cosines of the coordinates "
               "(a constant angle whose cosine is not algebraic, or a symbolic twist)",
}
METHODS = {
    "decoupled": "kinematic decoupling at the spherical wrist: the wrist centre, the arm's position "
                 "problem, then the wrist's rotation (Euler angles of the wrist axes)",
    "wrist": "the rotation of a spherical wrist (Euler angles of its axes)",
    "chain": "the chain's equations (A_1..A_i)^-1 T' (A_j+1..A_n)^-1 = A_i+1..A_j, one unknown at a time",
}
DEFINITIONS = {"wrist_centre": "wrist centre w = T' c6 (the point the wrist joints do not move)",
               "wrist_rotation": "rotation left to the wrist M = (R_0^3)^T R'"}


def _plain(form: ClosedForm) -> dict:
    """Dummy symbols (target entries, definitions) under their plain names."""
    out = {}
    for entry in form.target:
        if isinstance(entry, sympy.Dummy):
            out[entry] = sympy.Symbol(entry.name)
    for item in form.order:
        if isinstance(item, Definition):
            for s in item.symbols:
                out[s] = sympy.Symbol(s.name)
    return out


def reason_text(form: ClosedForm) -> str:
    solved = [step.coordinate.name for step in form.steps]
    return REASONS[form.reason].format(
        n=form.spec.n, dof=len(form.task), left=", ".join(q.name for q in form.unsolved),
        solved="solving " + ", ".join(solved) if solved else "writing the equations")


class _Show:
    """Expressions in one format (text with abbreviations, LaTeX, Markdown)."""

    def __init__(self, form: ClosedForm, fmt: str, abbreviate: bool):
        self.fmt = fmt
        self.plain = _plain(form)
        self.abbreviations = Abbreviations(form.spec, latex=fmt == "latex") if abbreviate and fmt != "markdown" \
            else None

    def __call__(self, expr) -> str:
        expr = as_sympy(expr).xreplace(self.plain)
        if self.abbreviations is not None:
            expr = self.abbreviations(expr)
        if self.fmt == "latex":
            return f"${sympy.latex(expr)}$"
        text = expression_text(expr)
        return f"`{text}`" if self.fmt == "markdown" else text

    def name(self, text: str) -> str:
        return f"`{text}`" if self.fmt == "markdown" else (f"${text}$" if self.fmt == "latex" else text)


def _step_lines(step: Step, index: int, show: _Show) -> list[str]:
    q = step.coordinate.name
    source = ", ".join(step.equations[:2] if step.kind in ("single", "quadratic") else step.equations)
    lines = []
    if step.kind == "pair":
        s, c, d = step.options[0]
        lines.append(f"{index}. {q} from two equations a cos {q} + b sin {q} = e ({source})")
        lines.append(f"     {q} = atan2(S D, C D)   S = {show(s)},  C = {show(c)},  D = {show(d)}")
        if len(step.options) > 1:
            lines.append(f"     {len(step.options) - 1} more such pair(s), all combined weighted by D^2: "
                         + "; ".join(f"D = {show(o[2])}" for o in step.options[1:]))
        lines.append("     degenerates where every D = 0" if step.degenerate else "     never degenerates (D is constant)")
    elif step.kind == "single":
        a, b, e = step.coefficients
        plus, minus = WORDS.get(step.role, ("+", "-"))
        lines.append(f"{index}. {q} from a cos {q} + b sin {q} = e ({source})")
        lines.append(f"     a = {show(a)},  b = {show(b)},  e = {show(e)}")
        lines.append(f"     {q} = atan2(b, a) +/- atan2(sqrt(a^2 + b^2 - e^2), e)   "
                     f"[{step.role} {plus}: +, {step.role} {minus}: -]")
        lines.append(f"     real where a^2 + b^2 >= e^2 (the two branches meet where equal); "
                     f"{q} is free where a = b = 0")
    elif step.kind == "linear":
        a, e = step.options[0]
        lines.append(f"{index}. {q} from a {q} + e = 0 ({source})")
        lines.append(f"     {q} = -e/a   a = {show(a)},  e = {show(e)}")
        if len(step.options) > 1:
            lines.append(f"     {len(step.options) - 1} more such equation(s), all combined weighted by a^2")
    else:
        a, b, e = step.coefficients
        plus, minus = WORDS.get(step.role, ("+", "-"))
        lines.append(f"{index}. {q} from a {q}^2 + b {q} + e = 0 ({source})")
        lines.append(f"     a = {show(a)},  b = {show(b)},  e = {show(e)}")
        lines.append(f"     {q} = (-b +/- sqrt(b^2 - 4 a e))/(2 a)   [{step.role} {plus}: +, {step.role} {minus}: -]")
        lines.append("     real where b^2 >= 4 a e")
    return lines


GENERAL_REASONS = {
    "joints": "it needs six revolute or prismatic joints, each driven by its own coordinate",
    "rank": "its equations are singular for this geometry in every ordering of the loop (special axes)",
    "values": "it needs every length valued (--set NAME=VALUE)",
}


def fallback_lines(general: str | None, srs: bool = False) -> list[str]:
    """What ``ik --target`` does without a closed form: ``general`` "elimination", or why not (a code of
    GENERAL_REASONS), or None (not a 6-DOF task); ``srs``: a 7-joint SRS arm (``--swivel``)."""
    if general == "elimination":
        return ["all solutions by elimination instead (robotspec.ik.elimination): Raghavan and Roth's 14 "
                "equations, two joints eliminated, the eliminant in a third a 24 x 24 eigenvalue problem (Manocha "
                "and Canny: at most 16 real roots), two more from its eigenvectors, the other three back-substituted, "
                "each root polished by Newton steps on the actual geometry and kept when fk reproduces the pose to "
                "1e-10 (give a target: --target, --target-of or --xyz)"]
    lines = []
    if general is not None and general.startswith("free:"):
        name = general.split(":", 1)[1]
        lines.append(f"with one joint held (--free JOINT=VALUE[,...], or --free JOINT --samples N), the other six by "
                     f"elimination: every solution at each held value; by default {name}, the last joint whose "
                     "holding leaves six joints the elimination solves (--near CONFIG lists first the solution "
                     "reached from CONFIG)")
    elif general is not None:
        lines.append(f"no elimination either: {GENERAL_REASONS[general]}" if not srs else
                     f"holding one joint (--free) leaves six the elimination cannot solve: {GENERAL_REASONS[general]}")
    if srs:
        lines.append("an SRS arm (axes 1-3 meet in the shoulder, 5-7 in the wrist, axis 4 meets axis 3): its free "
                     "parameter by default is the arm angle, not a joint: --swivel PSI[,...] lists every solution (up "
                     "to 8: elbow, shoulder, wrist) at each arm angle PSI, the elbow's angle about the shoulder-wrist "
                     "line from the plane through that line and the base axis (robotspec.ik.swivel)")
    return lines + ["numeric instead: damped least squares from the spec's configurations and "
                    f"{SEEDS} seeded random ones within the limits (give a target: --target, "
                    "--target-of or --xyz)"]


def derivation_sections(form: ClosedForm, show: _Show, general: str | None = None,
                        srs: bool = False) -> list[tuple[str, list[str]]]:
    spec = form.spec
    sections = []
    task = ", ".join(form.task)
    if not form.found:
        sections.append(("method", [f"no closed form found, because {reason_text(form)}",
                                    *fallback_lines(general, srs)]))
        return sections
    target = ("T' = base^-1 T tool^-1 = [r11 r12 r13 px; r21 r22 r23 py; r31 r32 r33 pz; 0 0 0 1]"
              if form.point is None else
              f"p = base^-1 p_target, the point {', '.join(expression_text(x) for x in form.point)} of frame "
              f"{spec.end_effector}")
    sections.append(("method", [METHODS[form.method], f"task directions: {task}", f"target: {target}",
                                f"{form.solutions} solution(s) (branches), evaluated in this order:"]))
    lines = []
    index = 1
    for item in form.order:
        if isinstance(item, Definition):
            lines.append(f"{index}. {DEFINITIONS[item.kind]}")
            lines += [f"     {s.name} = {show(e)}" for s, e in zip(item.symbols, item.exprs)]
        else:
            lines += _step_lines(item, index, show)
        index += 1
    sections.append(("evaluation", lines))
    sections.append(("branches", [f"{k}: {branch_name(form, signs)}" for k, signs in enumerate(form.branch_signs())]))
    if form.families and form.method == "chain":
        sections.append(("degenerate poses (robotspec singular)",
                         [f"at {q.name} = {show(value)} the pose no longer fixes the joints one by one: only "
                          f"{show(combo)} is fixed by the orientation (ik --target gives one solution per "
                          "family, the family traced and named)" for q, value, combo in form.families]))
    elif form.families:
        sections.append(("degenerate poses (wrist singularity, robotspec singular)",
                         [f"at {q.name} = {show(value)} the first and last wrist axes line up: only "
                          f"{show(combo)} is fixed by the pose (one solution per family is given, its first "
                          "free joint set to 0)" for q, value, combo in form.families]))
    return sections


def reach_lines(reach) -> list[str]:
    """What a five-axis arm reaches (robotspec.ik.reach.FiveAxis), in words."""
    base, roll = reach.names[0], reach.names[4]
    return [f"reaches: a five-axis arm reaches a pose only when its roll axis ({roll}) lies in the arm's plane "
            f"through the base axis ({base}), i.e. meets it or is parallel to it: a five-dimensional set of poses "
            "(the position and two of the three orientation angles); a target off it is solved at the orientation "
            "nearest the target's that the arm reaches at the target's position (the least rotation about the "
            "target point), and ik --target says how far off it was"]


def reached_lines(reached) -> list[str]:
    """A five-axis arm's target off the poses it reaches (robotspec.ik.solution.Reached), in words."""
    base, roll = reached.names
    return [f"not reachable as given: the target's roll axis ({roll}) is {reached.offset:.6g} m from the arm's "
            f"plane through the base axis ({base}); solved at the nearest orientation the arm reaches at the "
            f"target's position, the target's turned by {reached.angle:.6g} rad about the target point (residuals "
            "are to that pose)"]


def derivation_document(form: ClosedForm, general: str | None = None, reach=None) -> dict:
    plain = _plain(form)

    def value(expr):
        return json_value(as_sympy(expr).xreplace(plain))

    steps = []
    order = []
    for item in form.order:
        if isinstance(item, Definition):
            order.append({"definition": item.kind,
                          "values": {s.name: value(e) for s, e in zip(item.symbols, item.exprs)}})
            continue
        entry = {"coordinate": item.coordinate.name, "kind": item.kind, "subproblem": item.subproblem,
                 "equations": list(item.equations), "branches": None, "role": item.role}
        if item.kind == "pair":
            entry["options"] = [{"S": value(s), "C": value(c), "D": value(d)} for s, c, d in item.options]
        elif item.kind == "linear":
            entry["options"] = [{"a": value(a), "e": value(e)} for a, e in item.options]
        else:
            entry["coefficients"] = dict(zip("abe", (value(x) for x in item.coefficients)))
            entry["branches"] = list(WORDS.get(item.role, ("+", "-")))
        order.append(entry)
        steps.append(item.coordinate.name)
    return {"robotspec": 1, "version": __version__, "command": "ik",
            "robot": form.spec.name, "coordinates": list(form.spec.coordinate_names),
            "method": "closed form" if form.found else "elimination" if general == "elimination" else "numeric",
            "structure": form.method if form.found else None, "task": list(form.task),
            "reason": reason_text(form) if not form.found else None,
            "order": order, "solutions_count": form.solutions if form.found else None,
            "branches": [branch_name(form, s) for s in form.branch_signs()] if form.found else [],
            "families": [{"at": {q.name: value(v)}, "fixed": value(c)} for q, v, c in form.families],
            "reach": None if reach is None else {"base_joint": reach.names[0], "roll_joint": reach.names[4]}}


def _number(x: float) -> float:
    return round_float(x) if x != 0 else 0.0


def solutions_document(result, form: ClosedForm | None) -> dict:
    return {"robotspec": 1, "version": __version__, "command": "ik",
            "robot": form.spec.name if form is not None else None,
            "coordinates": list(result.coordinates), "method": result.method,
            "target": [list(row) for row in result.target],
            "reachable": result.reachable,
            "distance": None if result.distance is None else
            {"position": result.distance[0], "orientation": result.distance[1]},
            "reason": reason_text(form) if form is not None and not form.found else None,
            "reached": None if result.reached is None else
            {"offset": result.reached.offset, "angle": result.reached.angle, "pose": [list(r) for r in result.reached.pose],
             "base_joint": result.reached.names[0], "roll_joint": result.reached.names[1]},
            "solutions": [{"q": {c: _number(v) for c, v in zip(result.coordinates, s.q)}, "branch": s.branch, "residual": s.residual,
                           "residual_position": s.position, "residual_orientation": s.orientation,
                           "within_limits": s.within_limits, "free": list(s.free), "fixed": s.fixed}
                          for s in result.solutions]}


def _solution_lines(result, form: ClosedForm | None) -> list[str]:
    lines = [f"method: {result.method}" + ("" if form is None or form.found else
                                           f" (no closed form found, because {reason_text(form)})")]
    if result.reached is not None:
        lines += reached_lines(result.reached)
    if not result.solutions:
        p, o = result.distance
        lines.append(f"out of reach: the nearest pose found is {p:.6g} m" + ("" if o is None else f" and {o:.6g} rad")
                     + " away")
        return lines
    names = list(result.coordinates)
    if result.method == "swivel":
        lines.append("a redundant SRS arm: the solutions form a one-parameter family; listed are every solution at "
                     "each arm angle psi (the elbow's angle about the shoulder-wrist line from the plane through "
                     "that line and the base axis)")
    elif result.method.endswith(" held"):
        lines.append("a redundant arm: the solutions form a one-parameter family; listed are every solution with "
                     f"{result.method.split(', ')[1].split()[0]} held at each value")
    elif form is not None and form.reason == "redundant":
        lines.append("a redundant arm: the solutions form families, not a list; these are points damped least "
                     "squares reached (--free JOINT lists every solution at held values, --near CONFIG the one "
                     "reached from CONFIG)")
    lines.append(f"{len(result.solutions)} solution(s); angles in rad, (-pi, pi]")
    for k, s in enumerate(result.solutions):
        values = ", ".join(f"{n} = {number_text(v)}" for n, v in zip(names, cleaned(s.q)))
        flag = "within limits" if s.within_limits else "OUT OF LIMITS"
        residual = f"residual {s.position:.1e} m" + ("" if s.orientation is None else f", {s.orientation:.1e} rad")
        lines.append(f"{k + 1}. [{s.branch}] {values}")
        lines.append(f"     {residual}; {flag}" + (f"; singular: {family_text(s.free, s.fixed)}" if s.free else ""))
    return lines


def family_text(free, fixed) -> str:
    """A solution that is one of a family (robotspec.ik.family_tracing.FamilyTracing.family), in words."""
    if len(free) == 2:
        return f"only {fixed} is fixed ({', '.join(free)} free)" if fixed else f"{', '.join(free)} free together"
    return (f"one of a family along which {', '.join(free)} move together"
            + (f", {fixed} fixed" if fixed else "") + " (this one: the nearest the zero configuration)")


def geometry_lines(geometry) -> list[str]:
    """Nearly special consecutive axes (robotspec.ik.elimination.near_special), in words."""
    from robotspec.ik.elimination import EXACT
    lines = []
    for i, j, kind, value in geometry:
        unit = "rad from parallel" if kind == "parallel" else "m from meeting"
        lines.append(f"geometry: the axes of joints {i} and {j} are nearly {kind} ({value:.3g} {unit}; exactly "
                     f"{kind} would be within {EXACT:g}): solved as they are, not as the nominal arm")
    return lines


def render_ik(form: ClosedForm | None, fmt: str, result=None, abbreviate: bool = True, settings: str = "",
              general: str | None = None, geometry=(), reach=None, srs: bool = False):
    """``robotspec ik`` in ``fmt``: the derivation (no target) or the solutions (a target); ``general``: the
    method without a closed form (:func:`fallback_lines`), ``geometry`` its nearly special axes, ``reach`` a
    five-axis arm's reachable poses (:func:`reach_lines`), ``srs`` a 7-joint SRS arm (``--swivel``)."""
    if fmt == "json":
        return to_json(solutions_document(result, form) if result is not None
                       else derivation_document(form, general, reach))
    spec = form.spec
    if result is not None:
        sections = [("target", [" ".join(number_text(x) for x in row) for row in cleaned(result.target)]),
                    ("solutions", geometry_lines(geometry) + _solution_lines(result, form))]
        show = None
    else:
        show = _Show(form, fmt, abbreviate)
        sections = derivation_sections(form, show, general, srs)
        if geometry:
            sections[0][1].extend(geometry_lines(geometry))
        if reach is not None:
            sections[0][1].extend(reach_lines(reach))
    legend = []
    if show is not None and show.abbreviations is not None:
        legend = [f"{name} = {expression_text(expr)}" for name, expr in show.abbreviations.legend()]
    if fmt == "latex":
        return latex_sections(f"inverse kinematics of {spec.name}, {CONVENTION_TEXT[spec.convention]}", settings,
                              sections, legend)
    if fmt == "markdown":
        return markdown_sections(f"Inverse kinematics of {spec.name}", spec, settings, sections, ())
    text = Text()
    for line in header_lines(spec):
        text.append(line + "\n")
    if settings:
        text.append(f"parameters: {settings}\n")
    for heading, body in sections:
        text.append("\n" + heading + "\n", style="bold")
        for line in body:
            text.append("  " + line + "\n")
    if legend:
        text.append("\nwhere " + ", ".join(legend) + "\n")
    return text


def line_event_text(kind: str, step: int, t: float, where) -> str:
    """A ``sweep --line`` event (robotspec.ik.line.LinePath.events) as a sentence: what, at which step, where."""
    what = ("crosses a singularity (the branch's solution jumps)" if kind == "singularity"
            else "leaves the workspace on its branch; the sweep stops there")
    return (f"the line {what} at step {step} (t = {t:.4g}, target position "
            f"[{', '.join(number_text(x) for x in cleaned(np.array(where)))}])")
