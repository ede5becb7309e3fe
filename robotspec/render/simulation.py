"""Forward dynamics at a state and simulation summaries: text, Markdown, LaTeX, JSON.

``robotspec dynamics SPEC --at Q --qd V --tau T`` (qdd from tau) and ``robotspec simulate``
(robotspec.simulate.run.SimulationResult). Numbers are written as the canonical printer
writes floats (12 significant digits); the JSON documents are docs/schema/dynamics-forward.schema.json and
docs/schema/simulate.schema.json.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from rich.text import Text

from robotspec import __version__
from robotspec.algebra.canonical import round_float
from robotspec.identify.data import sample_columns
from robotspec.render.common import to_json
from robotspec.render.numeric import number_text
from robotspec.spec.loader import RobotSpec

INTEGRATOR_TEXT = {
    "rk4": "classical Runge-Kutta, order 4 (energy error grows slowly: not symplectic)",
    "semi-implicit": "semi-implicit (symplectic) Euler, order 1 (energy error bounded, O(dt))",
    "variational": "midpoint variational integrator (Marsden & West 2001), order 2, symplectic "
                   "(energy error bounded)",
}
NO_CONTACT = "no contact model: joint limits are reported, not enforced"
FD_FORM = ("qdd = D(q)^-1 (tau - C(q, qd) qd - g(q) - damping - friction - springs): D factored as "
           "L^T diag(d) L along the tree (Featherstone's LTDL), never inverted")


def _vector(names: Sequence[str], values) -> dict:
    return {name: round_float(float(v)) for name, v in zip(names, values)}


def forward_document(spec: RobotSpec, q, qd, tau, qdd, overrides: Mapping | None = None) -> dict:
    """The JSON document of ``robotspec dynamics --at --qd --tau``: ``qdd`` by coordinate."""
    names = spec.coordinate_names
    document = {"robotspec": 1, "version": __version__, "command": "dynamics", "robot": spec.name,
                "coordinates": list(names), "at": _vector(names, q), "qd": _vector(names, qd),
                "tau": _vector(names, tau), "qdd": _vector(names, qdd), "form": FD_FORM}
    if overrides:
        document["set"] = {name: round_float(float(value)) for name, value in sorted(overrides.items())}
    return document


def _rows(names, columns) -> list[list[str]]:
    return [[name, *(number_text(float(c[k])) for c in columns)] for k, name in enumerate(names)]


def _table(head: list[str], rows: list[list[str]], markdown: bool) -> list[str]:
    if markdown:
        return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + ["| " + " | ".join(r) + " |" for r in rows]
    widths = [max(len(row[i]) for row in [head, *rows]) for i in range(len(head))]
    return ["  " + "  ".join(cell.rjust(w) if i else cell.ljust(w) for i, (cell, w) in enumerate(zip(row, widths)))
            for row in [head, *rows]]


def render_forward(spec: RobotSpec, q, qd, tau, qdd, fmt: str, overrides: Mapping | None = None):
    if fmt == "json":
        return to_json(forward_document(spec, q, qd, tau, qdd, overrides))
    names = spec.coordinate_names
    head = ["coordinate", "q", "qd", "tau", "qdd"]
    rows = _rows(names, [q, qd, tau, qdd])
    if fmt == "latex":
        lines = [r"\[", r"\ddot q = D(q)^{-1}\left(\tau - C(q,\dot q)\dot q - g(q)\right) = \begin{bmatrix}",
                 r" \\ ".join(number_text(float(x)) for x in qdd), r"\end{bmatrix}", r"\]"]
        return "\n".join(lines) + "\n"
    markdown = fmt == "markdown"
    title = f"# {spec.name}: forward dynamics" if markdown else f"{spec.name}: forward dynamics"
    lines = [title, "", FD_FORM + ".", ""] + _table(head, rows, markdown)
    text = "\n".join(lines) + "\n"
    return text if markdown else Text(text)


# ----------------------------------------------------------------------------
# simulation


@dataclass(frozen=True)
class RunSettings:
    """What the command was asked: the start (names and values), outputs written, total wall time."""

    start: str
    q0: np.ndarray
    qd0: np.ndarray
    duration: float
    outputs: tuple[str, ...] = ()
    total_time: float | None = None


def _drift_window(result, seconds: float) -> tuple[float, float]:
    """The spread of H over the first and over the last ``seconds`` (relative to the drift scale)."""
    k = max(1, min(len(result.t), int(round(seconds / result.dt)) + 1))
    H = result.conserved
    return float(np.ptp(H[:k])) / result.drift_scale, float(np.ptp(H[-k:])) / result.drift_scale


def simulation_document(spec: RobotSpec, result, settings: RunSettings) -> dict:
    """The JSON document of ``robotspec simulate`` (docs/schema/simulate.schema.json)."""
    names = spec.coordinate_names
    drift = result.drift
    first, last = _drift_window(result, min(1.0, settings.duration / 2))
    final = len(result.t) - 1
    return {
        "robotspec": 1, "version": __version__, "command": "simulate", "robot": spec.name,
        "coordinates": list(names), "integrator": result.integrator,
        "integrator_description": INTEGRATOR_TEXT[result.integrator], "dt": result.dt,
        "duration": round_float(float(result.t[-1])), "steps": result.steps, "torque": result.torque,
        "compiled": result.native, "start": {"from": settings.start, "q": _vector(names, settings.q0),
                                             "qd": _vector(names, settings.qd0)},
        "final": {"t": round_float(float(result.t[-1])), "q": _vector(names, result.q[final]),
                  "qd": _vector(names, result.qd[final])},
        "energy": {"initial": round_float(float(result.energy[0])), "final": round_float(float(result.energy[-1])),
                   "kinetic_max": round_float(float(np.max(result.kinetic))),
                   "work_in": round_float(float(result.work_in[-1])),
                   "dissipated": round_float(float(result.dissipated[-1])),
                   "drift_max": round_float(float(np.max(drift))), "drift_final": round_float(float(drift[-1])),
                   "drift_first_window": round_float(first), "drift_last_window": round_float(last),
                   "window": round_float(min(1.0, settings.duration / 2))},
        "limits": {"exits": [{"coordinate": e.coordinate, "step": e.step, "t": round_float(e.time),
                              "value": round_float(e.value), "bound": round_float(e.bound)}
                             for e in result.limit_exits],
                   "largest_violation": None if result.largest_violation is None else
                   {"coordinate": result.largest_violation[0],
                    "amount": round_float(result.largest_violation[1])},
                   "note": NO_CONTACT},
        "wall_time": {"integration": round(result.wall_time, 3),
                      "total": None if settings.total_time is None else round(settings.total_time, 3)},
        "outputs": list(settings.outputs),
    }


def _summary_lines(spec: RobotSpec, result, settings: RunSettings, markdown: bool) -> list[str]:
    document = simulation_document(spec, result, settings)
    energy, names = document["energy"], spec.coordinate_names
    wall = document["wall_time"]
    timing = f"{wall['integration']:.3f} s integrating" + \
        (f", {wall['total']:.3f} s in all" if wall["total"] is not None else "")
    bullet = "- " if markdown else "  "
    lines = [f"{bullet}integrator: {result.integrator}, {INTEGRATOR_TEXT[result.integrator]}",
             f"{bullet}steps: {result.steps} of dt = {number_text(result.dt)} s to t = {number_text(result.t[-1])} s "
             f"({timing}; dynamics {'compiled C' if result.native else 'Python'})",
             f"{bullet}torque: {result.torque}",
             f"{bullet}start: {settings.start}",
             f"{bullet}energy E = T + V: {number_text(energy['initial'])} J at the start, "
             f"{number_text(energy['final'])} J at the end (largest T {number_text(energy['kinetic_max'])} J)",
             f"{bullet}work: {number_text(energy['work_in'])} J in by the inputs, "
             f"{number_text(energy['dissipated'])} J dissipated by damping and friction",
             f"{bullet}drift of E - W_in + W_diss, relative to max(|E0|, T_max): largest "
             f"{energy['drift_max']:.3g}, final {energy['drift_final']:.3g}; spread over the first "
             f"{number_text(energy['window'])} s {energy['drift_first_window']:.3g}, over the last "
             f"{energy['drift_last_window']:.3g}"]
    if result.limit_exits:
        for e in result.limit_exits:
            lines.append(f"{bullet}limit: {e.coordinate} left its limits at step {e.step} (t = {number_text(e.time)} s, "
                         f"{e.coordinate} = {number_text(e.value)}, limit {number_text(e.bound)})")
        coordinate, amount = result.largest_violation
        lines.append(f"{bullet}largest limit violation: {coordinate} by {number_text(amount)}")
    else:
        lines.append(f"{bullet}limits: no coordinate left its limits")
    lines.append(f"{bullet}{NO_CONTACT}")
    for path in settings.outputs:
        lines.append(f"{bullet}wrote {path}")
    head = ["coordinate", "q", "qd"]
    final = len(result.t) - 1
    lines += ["", f"final state at t = {number_text(result.t[-1])} s:", ""]
    lines += _table(head, _rows(names, [result.q[final], result.qd[final]]), markdown)
    return lines


def simulation_csv(spec: RobotSpec, result) -> str:
    """run.csv: t, q1.., q1_dot.., q1_ddot.., tau_q1.. (the columns identify reads,
    robotspec.identify.data.sample_columns), energy; numbers to 17 significant digits."""
    q, qd, qdd, tau = sample_columns(spec)
    header = ",".join(["t", *q, *qd, *qdd, *tau, "energy"])
    table = np.column_stack([result.t, result.q, result.qd, result.qdd, result.tau, result.energy])
    out = io.StringIO()
    np.savetxt(out, table, fmt="%.17g", delimiter=",", header=header, comments="")
    return out.getvalue()


def render_simulation(spec: RobotSpec, result, settings: RunSettings, fmt: str):
    """The summary of a simulation in ``fmt`` (text, markdown or json)."""
    if fmt == "json":
        return to_json(simulation_document(spec, result, settings))
    markdown = fmt == "markdown"
    title = f"# {spec.name}: simulation" if markdown else f"{spec.name}: simulation"
    text = "\n".join([title, "", *_summary_lines(spec, result, settings, markdown)]) + "\n"
    return text if markdown else Text(text)
