"""Views of closed-chain results (robotspec.loops): fk and ik modes, singularities, dynamics.

Text, Markdown and LaTeX carry the same lines (Markdown in a fenced block, LaTeX in a
verbatim environment); JSON holds the numbers (docs/output.md, "Closed chains").
"""

from __future__ import annotations

import numpy as np
import sympy
from rich.text import Text

from robotspec.loops.singular import LINES
from robotspec.render.common import to_json
from robotspec.render.numeric import number_text


def _vector(values) -> str:
    return "[" + ", ".join(number_text(float(x)) for x in values) + "]"


def _wrap(lines: list[str], fmt: str, title: str):
    body = "\n".join(lines) + "\n"
    if fmt == "markdown":
        return f"# {title}\n\n```\n{body}```\n"
    if fmt == "latex":
        return f"% {title}\n\\begin{{verbatim}}\n{body}\\end{{verbatim}}\n"
    return Text(body)


def structure_lines(structure) -> list[str]:
    spec = structure.spec
    loops = spec.loops
    spatial, planar = structure.grubler_kutzbach
    gk = f"Grubler-Kutzbach M = {spatial} in space" + (f", {planar} in the plane" if planar is not None else "")
    lines = [f"{spec.name}: closed chain, {len(loops.joints)} loop joint{'s' if len(loops.joints) != 1 else ''} "
             f"({', '.join(f'{j.name} {j.joint}' for j in loops.joints)})",
             f"mobility {structure.mobility} (n - rank J = {spec.n} - {structure.rank}; {gk})",
             f"actuated {', '.join(q.name for q in loops.actuated)}; passive "
             + ", ".join(spec.coordinates[i].name for i in structure.kernel.equations.passive),
             "independent loop equations: " + ", ".join(str(structure.kernel.equations.rows[r])
                                                        for r in structure.rows)]
    if structure.generic_parameters:
        lines.append("generic values for " + ", ".join(structure.generic_parameters) + " (no value in the spec)")
    return lines


def structure_document(structure) -> dict:
    spec = structure.spec
    spatial, planar = structure.grubler_kutzbach
    return {"loop_joints": [{"name": j.name, "joint": j.joint, "link": spec.links[j.link - 1].name,
                             "to": "base" if j.to == 0 else spec.links[j.to - 1].name} for j in spec.loops.joints],
            "mobility": structure.mobility, "rank": structure.rank,
            "grubler_kutzbach": {"spatial": spatial, "planar": planar},
            "actuated": [q.name for q in spec.loops.actuated],
            "passive": [spec.coordinates[i].name for i in structure.kernel.equations.passive],
            "equations": [str(structure.kernel.equations.rows[r]) for r in structure.rows],
            "generic_parameters": list(structure.generic_parameters)}


def render_closed_kinematics(result, fmt: str):
    """fk: the assembly modes for given actuated coordinates; ik: the working modes for a target pose."""
    spec = result.structure.spec
    names = spec.coordinate_names
    if fmt == "json":
        return to_json({"command": result.kind, **structure_document(result.structure),
                        "given": [float(x) for x in np.ravel(result.given)], "starts": result.starts,
                        "task_rows": list(result.task_rows), "outside_limits": result.outside_limits,
                        "method": result.method, "route": list(result.route),
                        "modes": [{"q": dict(zip(names, (float(x) for x in m.q))), "residual": m.residual,
                                   "det_Jp": m.det_passive, "pose": m.pose.tolist()} for m in result.modes]})
    lines = structure_lines(result.structure)
    actuated = [spec.coordinates[i].name for i in result.structure.kernel.equations.actuated]
    closed_form = result.method == "closed form"
    if result.kind == "fk":
        given = ", ".join(f"{name} = {number_text(float(x))}" for name, x in zip(actuated, result.given))
        how = (f"in closed form, {result.starts} branches through every step, each checked" if closed_form else
               f"Gauss-Newton on the passive coordinates from {result.starts} starts: the named configurations "
               "and seeded ones; no closed form for this chain")
        lines.append(f"assembly modes at {given}: {len(result.modes)} found ({how})")
    else:
        how = (f"in closed form, {result.starts} branches through every step, each checked" if closed_form else
               f"Gauss-Newton on every coordinate from {result.starts} starts; no closed form for this chain")
        lines.append(f"target position {_vector(result.given[:3, 3])} (task rows {', '.join(result.task_rows)}): "
                     f"{len(result.modes)} working mode{'s' if len(result.modes) != 1 else ''} found ({how})")
    lines += [f"  route: {step}" for step in result.route]
    for k, mode in enumerate(result.modes, 1):
        lines.append(f"mode {k}: " + ", ".join(f"{name} = {number_text(float(x))}" for name, x in zip(names, mode.q)))
        lines.append(f"  loop closure |h| = {mode.residual:.1e}, det J_p = {number_text(mode.det_passive)}")
        lines.append(f"  end effector P_0 = {_vector(mode.pose[:3, 3])}")
    if result.outside_limits:
        lines.append(f"left out: {result.outside_limits} more found with a joint beyond the spec's limits")
    if not result.modes:
        lines.append("no assembly closes here: the actuated values lie outside the workspace" if result.kind == "fk"
                     else "no configuration reaches the target: it lies outside the workspace")
    return _wrap(lines, fmt, f"{result.kind} of {spec.name} (closed chain)")


def validate_line(path: str, structure) -> str:
    spec = structure.spec
    return (f"{path}: ok ({spec.name}: {len(spec.links)} links, closed chain with {len(spec.loops.joints)} loop "
            f"joint{'s' if len(spec.loops.joints) != 1 else ''}, mobility {structure.mobility}, "
            f"{len(spec.warnings)} warning{'s' if len(spec.warnings) != 1 else ''})")


def _matrix_lines(name: str, matrix) -> list[str]:
    rows = [[number_text(float(x)) for x in row] for row in np.atleast_2d(matrix)]
    width = max((len(x) for row in rows for x in row), default=1)
    pad = " " * (len(name) + 3)
    return [(f"{name} = " if k == 0 else pad) + "[ " + "  ".join(x.rjust(width) for x in row) + " ]"
            for k, row in enumerate(rows)]


def render_closed_dynamics(result, fmt: str):
    """D_a qdd_a + c_a + g_a = tau_a at one assembly, the map S and the loop forces."""
    structure = result.structure
    spec = structure.spec
    names = spec.coordinate_names
    actuated = [names[i] for i in structure.kernel.equations.actuated]
    rows = [str(structure.kernel.equations.rows[r]) for r in structure.rows]
    if fmt == "json":
        def listed(x):
            return None if x is None else np.asarray(x, dtype=float).tolist()
        return to_json({"command": "dynamics", **structure_document(structure),
                        "q": dict(zip(names, (float(x) for x in result.q))),
                        "qd": dict(zip(names, (float(x) for x in result.qd))),
                        "qdd": None if result.qdd is None else dict(zip(names, (float(x) for x in result.qdd))),
                        "S": listed(result.S), "D": listed(result.D), "c": listed(result.c), "g": listed(result.g),
                        "tau": listed(result.tau),
                        "loop_forces": None if result.forces is None else dict(zip(rows, result.forces.tolist()))})
    lines = structure_lines(structure)
    lines.append("at " + ", ".join(f"{n} = {number_text(float(x))}" for n, x in zip(names, result.q))
                 + " (the passive coordinates solved from the loops)")
    lines.append("")
    lines.append("equations of motion in the actuated coordinates: D_a qdd_a + c_a + g_a = tau_a")
    lines.append("  D_a = S^T D S, c_a = S^T (D s + C qd), g_a = S^T g, qd = S qd_a, qdd = S qdd_a + s")
    lines += ["  " + line for line in _matrix_lines("S", result.S)]
    lines += ["  " + line for line in _matrix_lines("D_a", result.D)]
    lines.append("  c_a = " + _vector(result.c) + "   (velocity terms at qd_a = "
                 + _vector(result.qd[list(structure.kernel.equations.actuated)]) + ")")
    lines.append("  g_a = " + _vector(result.g))
    if result.tau is not None:
        lines.append("")
        lines.append("inverse dynamics")
        lines += [f"  tau_{name} = {number_text(float(x))}" for name, x in zip(actuated, result.tau)]
        lines.append("loop forces lambda (J_p^T lambda = the tree's passive torques; a position row's force acts on "
                     "the loop joint's link, its opposite on 'to')")
        lines += [f"  {row} = {number_text(float(x))}" for row, x in zip(rows, result.forces)]
    return _wrap(lines, fmt, f"dynamics of {spec.name} (closed chain)")


SINGULAR_KINDS = {
    "direct": ("direct (parallel, type II) singularities: det J_p = 0",
               "with the actuators locked the chain still moves: the platform gains a freedom"),
    "inverse": ("inverse (serial, type I) singularities: det [J; J_x] = 0",
                "with the end effector held the actuators can move: a leg at its workspace boundary"),
}


def render_closed_singular(result, fmt: str):
    structure = result.structure
    spec = structure.spec
    names = spec.coordinate_names
    if fmt == "json":
        return to_json({"command": "singular", **structure_document(structure), "task_rows": list(result.task_rows),
                        "determinants": {k: sympy.sstr(v) for k, v in result.determinants.items()},
                        "constants": {k: sympy.sstr(v) for k, v in result.constants.items()},
                        "parameter_factors": {k: [sympy.sstr(x) for x in v] for k, v in result.parameter_factors.items()},
                        "factors": [{"kind": f.kind, "factor": sympy.sstr(f.expr), "multiplicity": f.multiplicity,
                                     "solved_for": None if f.roots is None else f.roots[0].name,
                                     "roots": None if f.roots is None else [sympy.sstr(r) for r in f.roots[1]],
                                     "example": None if f.example is None else dict(zip(names, f.example.tolist())),
                                     "ratio": f.ratio, "verified": f.verified} for f in result.factors],
                        "combined": [{"direct": sympy.sstr(result.factors[i].expr),
                                      "inverse": sympy.sstr(result.factors[j].expr),
                                      "example": dict(zip(names, q.tolist()))} for i, j, q in result.combined],
                        "unsearched": result.unsearched, "lines": _lines_document(result.lines, spec)})
    lines = structure_lines(structure)
    lines.append(f"end-effector task rows J_x: {', '.join(result.task_rows)}")
    for kind in ("direct", "inverse"):
        title, meaning = SINGULAR_KINDS[kind]
        lines += ["", title, f"  ({meaning})"]
        constant = result.constants[kind]
        if constant == 0:
            lines.append("  the determinant vanishes identically: singular everywhere")
            continue
        parameters = result.parameter_factors[kind]
        lines.append(f"  det = {sympy.sstr(constant)}" + "".join(f" * ({sympy.sstr(p)})" for p in parameters)
                     + "".join(f" * ({sympy.sstr(f.expr)})" + (f"**{f.multiplicity}" if f.multiplicity > 1 else "")
                               for f in result.factors if f.kind == kind))
        if kind == "direct" and result.lines is not None:
            lines += _lines_lines(result.lines, spec)
        kind_factors = [f for f in result.factors if f.kind == kind]
        if not kind_factors:
            lines.append("  no factor in the coordinates: never singular")
        for factor in kind_factors:
            lines += _closed_factor_lines(factor, names)
    lines += ["", "combined (type III): a direct and an inverse factor vanishing together"]
    if not result.combined:
        lines.append("  none found")
    if result.unsearched:
        lines.append(f"  (a factor of both determinants is combined wherever it vanishes; the {result.unsearched} pairs of "
                     "different factors were not searched: more than robotspec.loops.singular.COMBINED_PAIRS)")
    for i, j, q in result.combined:
        lines.append(f"  {sympy.sstr(result.factors[i].expr)} = 0 and {sympy.sstr(result.factors[j].expr)} = 0, e.g. at "
                     + ", ".join(f"{n} = {number_text(float(x))}" for n, x in zip(names, q)))
    return _wrap(lines, fmt, f"singularities of {spec.name} (closed chain)")


def _lines_document(found, spec) -> dict | None:
    """The legs' lines (robotspec.loops.lines.LegLines) for JSON, or None."""
    if found is None:
        return None
    return {"platform": spec.links[found.platform - 1].name, "legs": list(found.legs),
            "coordinates": [x.name for x in found.coordinates], "sign": found.sign,
            "kappa": {leg: sympy.sstr(k) for leg, k in zip(found.legs, found.kappa)},
            "pivots": {leg: [sympy.sstr(x) for x in c] for leg, c in zip(found.legs, found.pivots)},
            "platform_det": sympy.sstr(found.platform_det),
            "matrix": [[sympy.sstr(x) for x in found.matrix.row(i)] for i in range(found.matrix.rows)],
            "slides": [x.name for x in found.slides], "degree": found.degree}


def _lines_lines(found, spec) -> list[str]:
    """The text of the legs' lines route (robotspec.loops.lines)."""
    platform = spec.links[found.platform - 1].name
    X = ", ".join(x.name for x in found.coordinates)
    degree = ("" if found.degree is None else
              f"; det L has degree {found.degree} in {', '.join(x.name for x in found.slides)} at a fixed orientation")
    lines = [f"  by the legs' lines (robotspec.loops.lines), on h = 0: det J_p = {found.sign} * "
             + " * ".join(f"kappa_{leg}" for leg in found.legs) + f" * det J_{platform}[:, {X}] * det(L)"]
    lines += [f"    kappa_{leg} = {sympy.sstr(k)}  (det(a1, a2, P - c): the leg's pivot axes and the leg coplanar, "
              "or the leg of zero length)" for leg, k in zip(found.legs, found.kappa)]
    lines.append(f"    det J_{platform}[:, {X}] = {sympy.sstr(found.platform_det)}  (the platform's coordinates: "
                 "singular coordinates, not a singularity of the mechanism)")
    lines.append(f"    L: row i = [P_i - c_i, (P_i - o) x (P_i - c_i)], leg i's Plücker line (c_i its base pivot, P_i its "
                 f"point on {platform}, o {platform}'s origin), kept whole{degree}")
    return lines


def _closed_factor_lines(factor, names) -> list[str]:
    lines = [f"  {sympy.sstr(factor.expr)} = 0" + ("  (the legs' lines linearly dependent)"
                                                   if factor.expr == LINES else "")]
    if factor.roots is not None:
        variable, roots = factor.roots
        lines.append(f"    {variable} = " + " or ".join(sympy.sstr(r) for r in roots))
    if factor.example is None:
        lines.append("    not reached: no assembled configuration found where it vanishes")
    else:
        lines.append("    e.g. at " + ", ".join(f"{n} = {number_text(float(x))}" for n, x in zip(names, factor.example)))
        verdict = "the rank drops there" if factor.verified else "NOT confirmed: the matrix keeps its rank there"
        lines.append(f"    checked: smallest/largest singular value {factor.ratio:.1e} ({verdict})")
    return lines


def render_closed_simulation(run, torque: str, fmt: str):
    """simulate of a closed chain: the run's settings, the constraint violation, the energy and the final state."""
    structure = run.structure
    spec = structure.spec
    names = spec.coordinate_names
    actuated = [names[i] for i in structure.kernel.equations.actuated]
    steps = len(run.t) - 1
    final_q = dict(zip(names, (float(x) for x in run.q[-1])))
    final_rates = dict(zip(actuated, (float(x) for x in run.qd_a[-1])))
    if fmt == "json":
        return to_json({"command": "simulate", **structure_document(structure), "integrator": "rk4",
                        "stabilisation": "projection", "torque": torque, "dt": run.dt, "steps": steps,
                        "duration": float(run.t[-1]), "closure": run.closure,
                        "velocity_closure": run.velocity_closure, "energy_start": float(run.energy[0]),
                        "energy_end": float(run.energy[-1]), "drift": run.drift,
                        "final": {"q": final_q, "qd": final_rates}})
    lines = structure_lines(structure)
    lines.append(f"{steps} steps of {number_text(run.dt)} s ({number_text(float(run.t[-1]))} s): RK4 on the actuated "
                 f"coordinates ({', '.join(actuated)}), the passive ones projected onto h(q) = 0 at every evaluation "
                 "(Gauss-Newton; no Baumgarte stabilisation needed)")
    lines.append(f"torque: {torque}")
    lines.append(f"constraint violation over the run: max |h|_inf = {run.closure:.1e}, "
                 f"max |J qd|_inf = {run.velocity_closure:.1e}")
    lines.append(f"energy E = T + V: {number_text(float(run.energy[0]))} at the start, "
                 f"{number_text(float(run.energy[-1]))} at the end, max |E - E(0)| = {run.drift:.2e}")
    lines.append("final q: " + ", ".join(f"{k} = {number_text(v)}" for k, v in final_q.items()))
    lines.append("final qd: " + ", ".join(f"{k} = {number_text(v)}" for k, v in final_rates.items()))
    return _wrap(lines, fmt, f"simulate of {spec.name} (closed chain)")
