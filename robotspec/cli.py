"""The ``robotspec`` command: thin typer commands over the library.

Commands only parse options and call the library; :func:`main` maps every
RobotspecError to ``FILE:LINE:COL: message`` lines on stderr and exit status 2,
and :func:`emit` is the one place that writes output (terminal, pipe or -o FILE).
"""

from __future__ import annotations

import contextvars
import functools
import inspect
import os
import sys
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.text import Text

from robotspec import __version__
from robotspec.spec.errors import RobotspecError, SpecError, printable

app = typer.Typer(
    name="robotspec",
    help="Kinematics and dynamics of a robot described in YAML (DH rows, masses, inertias).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # help texts are plain: [v; omega] is text, not rich markup
)

def _integer(text: str) -> int:
    """An integer option, decimal only (robotspec.spec.configuration.decimal_integer)."""
    if not isinstance(text, str):  # the default value
        return text
    from robotspec.spec.configuration import decimal_integer
    try:
        return decimal_integer(text)
    except ValueError as exc:
        raise typer.BadParameter(str(exc)) from None


def _number(text: str) -> float:
    """A number option, finite and decimal (robotspec.spec.configuration.decimal_number)."""
    if not isinstance(text, str):  # the default value
        return text
    from robotspec.spec.configuration import decimal_number
    try:
        return decimal_number(text)
    except ValueError as exc:
        raise typer.BadParameter(str(exc)) from None


def _seed(text: str) -> int:
    """--seed of sweep, regressor, identify and excite: a decimal integer that
    robotspec.spec.configuration.check_seed accepts (the library's one check)."""
    if not isinstance(text, str):  # the default value
        return text
    from robotspec.spec.configuration import check_seed
    return check_seed(_integer(text))


SpecArgument = Annotated[str, typer.Argument(help="The robot spec (YAML).", metavar="SPEC")]
FormatOption = Annotated[str, typer.Option("--format", "-f", help="text | latex | markdown | json.")]
OutputOption = Annotated[Optional[str], typer.Option("--output", "-o", help="Write to FILE instead of stdout.")]
AtOption = Annotated[Optional[str], typer.Option(
    "--at", help="Configuration: q1=0.3,q2=pi/4, a positional list, or a named configuration.")]
SetOption = Annotated[Optional[list[str]], typer.Option(
    "--set", help="Override a parameter's value: NAME=VALUE (repeatable).")]
AbbreviateOption = Annotated[bool, typer.Option(
    "--abbreviate/--no-abbreviate", help="Textbook abbreviations c1 = cos(q1), s23 = sin(q2 + q3).")]


def _check_format(fmt: str) -> str:
    from robotspec.render.common import FORMATS
    if fmt not in FORMATS:
        raise RobotspecError(f"--format '{fmt}' is not known; expected one of {', '.join(FORMATS)}")
    return fmt


CLOSED_CHAIN_COMMANDS = ("validate", "info", "fk", "ik", "singular", "dynamics")
"""The commands that answer for a spec with loops; the others refuse it, located at its 'loops' key."""

TipOption = Annotated[Optional[str], typer.Option(
    "--tip", help="A URDF's end-effector link (default: the leaf of the longest chain, a gripper's mimic-coupled "
    "joints left out; info says which and why).")]
IgnoreMimicOption = Annotated[bool, typer.Option(
    "--ignore-mimic", help="A URDF's mimic of a joint that does not exist: read the joint as an independent one "
    "(with a warning) instead of refusing the file.")]
_URDF_OPTIONS: contextvars.ContextVar = contextvars.ContextVar("urdf_options", default=(None, False))
"""(--tip, --ignore-mimic) of the running command, for :func:`_load` (set by :func:`_reading_urdf`)."""


def _load(path: str, command: str):
    from robotspec.spec.loader import load_spec
    tip, ignore_mimic = _URDF_OPTIONS.get()
    spec = load_spec(path, tip, ignore_mimic)
    for warning in spec.warnings:
        print(str(warning), file=sys.stderr)
    if spec.loops is not None:
        if command not in CLOSED_CHAIN_COMMANDS:
            from robotspec.spec.loops import located
            raise SpecError([located(spec.path, spec.loops.place, f"{command}: not available for a closed chain "
                                     f"(the spec has loops); expected one of {', '.join(CLOSED_CHAIN_COMMANDS)}")])
    return spec


def _closed_structure(robot, overrides, gamma: bool = False):
    """The loop checks of robotspec.loops.check with the spec's values after --set."""
    from robotspec.loops.check import check_loops
    from robotspec.spec.configuration import substitution
    return check_loops(robot, substitution(robot, overrides, numeric=True), gamma)


def _text(output) -> str:
    return output.plain if isinstance(output, Text) else output


def emit(output, path: Optional[str]) -> None:
    """Write a rendered result: rich on a terminal, plain text in a pipe, or -o FILE whole or not at all
    (robotspec.spec.output)."""
    if path is not None:
        from robotspec.spec.output import write_file
        write_file(path, _text(output))
        return
    if isinstance(output, Text) and sys.stdout.isatty():
        Console(highlight=False, soft_wrap=True).print(output, end="")
        return
    sys.stdout.write(_text(output))


def emit_files(files: dict) -> None:
    """Write several results that belong together ({path: rendered}): all of them or none."""
    from robotspec.spec.output import write_files
    write_files({path: _text(output) for path, output in files.items()})


ExactOption = Annotated[bool, typer.Option(
    "--exact", help="With --at: exact numbers (radicals, pi) and the symbolic route, not decimals.")]


@app.command()
def fk(spec: SpecArgument, at: AtOption = None, set_: SetOption = None, fmt: FormatOption = "text",
       output: OutputOption = None, abbreviate: AbbreviateOption = True, exact: ExactOption = False) -> None:
    """Forward kinematics: every H_{i-1}^i, the product H_0^n, P_0 and R_0^n.

    With --at the parameters' values are used too, giving numbers: computed numerically
    when every value is known, printed as decimals (--exact: exact, by the symbolic route).
    """
    from robotspec.spec.configuration import parse_overrides, parse_vector, substitution
    from robotspec.render.common import render_fk
    _check_format(fmt)
    robot = _load(spec, "fk")
    overrides = parse_overrides(robot, set_ or [])
    if robot.loops is not None:
        from robotspec.loops.kinematics import closed_fk, parse_actuated
        from robotspec.render.loops import render_closed_kinematics
        if at is None:
            raise RobotspecError("fk of a closed chain needs --at (the actuated coordinates' values)")
        structure = _closed_structure(robot, overrides)
        emit(render_closed_kinematics(closed_fk(structure, parse_actuated(robot, at, structure.values)), fmt), output)
        return
    values = substitution(robot, overrides)
    at_values = None
    if at is not None:
        at_values = parse_vector(robot, at, overrides=overrides)
        values = {**substitution(robot, overrides, numeric=True), **at_values}
    if at_values is not None and not exact and _numeric_question(robot, values, at_values):
        from robotspec.compile.pointwise import forward_kinematics_at
        result = forward_kinematics_at(robot, values, at_values)
    else:
        from robotspec.kinematics.forward import forward_kinematics
        with _Stages(robot, "fk") as stages:
            stages.stage("multiplying the link transforms")
            result = forward_kinematics(robot, values)
        if at_values is not None and not exact and fmt != "json":
            from robotspec.render.numbers import decimal_fk
            result = decimal_fk(result)
    emit(render_fk(result, fmt, at_values, overrides, abbreviate), output)


def _numeric_question(robot, values, at_values, dynamics: bool = False) -> bool:
    """True when the configuration and every parameter it needs have numbers: a numeric question."""
    from robotspec.compile.pointwise import known_values
    return known_values(robot, {k: v for k, v in values.items() if k not in set(robot.coordinates)},
                        at_values, dynamics) is not None


class _Stages:
    """'robotspec: fk of NAME (N links, symbolic): STAGE ...' lines on stderr for long symbolic derivations.

    Shown when the chain has more than LONG links and stderr is a terminal, or whenever
    ROBOTSPEC_PROGRESS=1 (never with ROBOTSPEC_PROGRESS=0): a line when a stage starts, one
    every HEARTBEAT seconds while it runs, and the elapsed time when the derivation ends
    or is interrupted.

    With a ``budget`` (seconds of the process's CPU time, > 0) the derivation is stopped
    when it has used that much (a profiling timer, SIGPROF): a RobotspecError naming the
    budget, the stage it was in and ``alternative`` (the numeric command that answers instead).
    """

    LONG = 8
    HEARTBEAT = 15.0

    def __init__(self, robot, command: str, budget: float = 0.0, alternative: str = ""):
        setting = os.environ.get("ROBOTSPEC_PROGRESS")
        self.enabled = setting == "1" or (setting != "0" and len(robot.links) > self.LONG and sys.stderr.isatty())
        self.prefix = f"robotspec: {command} of {robot.name} ({len(robot.links)} links, symbolic)"
        self.budget, self.alternative, self.current = budget, alternative, "starting"
        self._timer = None

    def __enter__(self):
        import signal
        import time
        self.start = time.monotonic()
        if self.budget > 0:
            self._previous = signal.signal(signal.SIGPROF, self._over_budget)
            signal.setitimer(signal.ITIMER_PROF, self.budget, 1.0)  # again each second, should a handler swallow it
        return self

    def _over_budget(self, *_) -> None:
        raise RobotspecError(f"{self.prefix[len('robotspec: '):]} stopped at its budget of {self.budget:g} s of "
                             f"CPU time while {self.current} (--budget SECONDS sets it, 0 for none); {self.alternative}")

    def _elapsed(self) -> float:
        import time
        return time.monotonic() - self.start

    def _beat(self, text: str) -> None:
        import threading
        self._timer = threading.Timer(self.HEARTBEAT, self._tick, args=(text,))
        self._timer.daemon = True
        self._timer.start()

    def _tick(self, text: str) -> None:
        print(f"{self.prefix}: still {text}, {self._elapsed():.0f} s", file=sys.stderr, flush=True)
        self._beat(text)

    def stage(self, text: str) -> None:
        self.current = text
        if self.enabled:
            if self._timer is not None:
                self._timer.cancel()
            print(f"{self.prefix}: {text} ...", file=sys.stderr, flush=True)
            self._beat(text)

    def __exit__(self, kind, *exc) -> None:
        if self.budget > 0:
            import signal
            signal.setitimer(signal.ITIMER_PROF, 0)
            signal.signal(signal.SIGPROF, self._previous)
        if self._timer is not None:
            self._timer.cancel()
        if self.enabled:
            state = "done" if kind is None else "stopped"
            print(f"{self.prefix}: {state} after {self._elapsed():.1f} s", file=sys.stderr, flush=True)


PointOption = Annotated[str, typer.Option(
    "--point", help="Reference point: wrist (a spherical wrist's centre), end_effector, or a link's name.")]
NumericOption = Annotated[bool, typer.Option("--numeric", help="Substitute the spec's parameter values.")]


@app.command()
def jacobian(spec: SpecArgument, at: AtOption = None, point: PointOption = "end_effector", set_: SetOption = None,
             numeric: NumericOption = False,
             with_measures: Annotated[bool, typer.Option(
                 "--measures", help="Add Yoshikawa manipulability, condition number and smallest singular value "
                 "on the task rows (needs --at).")] = False,
             fmt: FormatOption = "text", output: OutputOption = None, abbreviate: AbbreviateOption = True,
             exact: ExactOption = False) -> None:
    """The geometric Jacobian [v; omega] in the world frame, columns in coordinate order.

    With --at the parameters' values are used too, giving numbers: computed numerically
    when every value is known, printed as decimals (--exact: exact, by the symbolic route).
    """
    from robotspec.spec.configuration import parse_overrides, parse_vector, substitution
    from robotspec.singular.jacobian import jacobian_measures, numeric_point_jacobian, point_jacobian
    from robotspec.render.singular import render_jacobian
    _check_format(fmt)
    robot = _load(spec, "jacobian")
    overrides = parse_overrides(robot, set_ or [])
    at_values = parse_vector(robot, at, overrides=overrides) if at is not None else None
    if with_measures and at_values is None:
        raise RobotspecError("--measures needs a configuration: give --at")
    values = substitution(robot, overrides, numeric=numeric or at_values is not None)
    if at_values is not None and not exact and _numeric_question(robot, values, at_values):
        result = numeric_point_jacobian(robot, point, values, at_values, overrides)
    else:
        with _Stages(robot, "jacobian") as stages:
            stages.stage("differentiating the forward kinematics")
            result = point_jacobian(robot, point, values, at_values, overrides)
        if at_values is not None and not exact and fmt != "json":
            from robotspec.render.numbers import decimal_jacobian
            result = decimal_jacobian(result)
    conditioning = jacobian_measures(robot, point, values, at_values) if with_measures else None
    emit(render_jacobian(result, fmt, conditioning, abbreviate), output)


BudgetOption = Annotated[float, typer.Option(
    "--budget", help="Stop the symbolic derivation after this many seconds of CPU time, naming the numeric "
    "alternative (0: no limit).")]
DEFAULT_BUDGET = 60.0   # singular, dynamics: a user waiting at a terminal
DERIVE_BUDGET = 600.0   # derive, check: every result of the spec, in CI


def _check_budget(budget: float) -> float:
    import math
    if not math.isfinite(budget) or budget < 0:
        raise RobotspecError(f"--budget {budget:g} is not a number of seconds >= 0")
    return budget


@app.command()
def singular(spec: SpecArgument, set_: SetOption = None, numeric: NumericOption = False, fmt: FormatOption = "text",
             output: OutputOption = None, abbreviate: AbbreviateOption = True,
             budget: BudgetOption = DEFAULT_BUDGET) -> None:
    """Where the Jacobian loses rank: spherical wrist, decoupling, factored determinant,
    each condition solved, named and verified numerically."""
    from robotspec.spec.configuration import parse_overrides
    from robotspec.render.singular import render_singular
    from robotspec.singular.analysis import singularities
    _check_format(fmt)
    _check_budget(budget)
    robot = _load(spec, "singular")
    overrides = parse_overrides(robot, set_ or [])
    alternative = (f"numerically, 'robotspec jacobian {spec} --at Q --measures' gives the smallest singular value "
                   f"at a configuration Q and 'robotspec sweep {spec}' plots it along a motion")
    if robot.loops is not None:
        from robotspec.loops.singular import closed_singularities
        from robotspec.render.loops import render_closed_singular
        emit(render_closed_singular(closed_singularities(_closed_structure(robot, overrides)), fmt), output)
        return
    with _Stages(robot, "singular", budget, alternative) as stages:
        result = singularities(robot, overrides, numeric, stages.stage)
    emit(render_singular(result, fmt, abbreviate), output)


@app.command()
def dynamics(spec: SpecArgument, at: AtOption = None,
             qd: Annotated[Optional[str], typer.Option("--qd", help="Velocities, written like --at.")] = None,
             qdd: Annotated[Optional[str], typer.Option("--qdd", help="Accelerations, written like --at.")] = None,
             tau: Annotated[Optional[str], typer.Option(
                 "--tau", help="Generalized forces, written like --at: answer qdd (forward dynamics).")] = None,
             set_: SetOption = None,
             numeric: Annotated[bool, typer.Option("--numeric", help="Use the parameters' values.")] = False,
             check: Annotated[bool, typer.Option(
                 "--check", help="Prove D symmetric and Ddot - 2C skew-symmetric; test D positive definite.")] = False,
             fmt: FormatOption = "text", output: OutputOption = None, abbreviate: AbbreviateOption = True,
             exact: ExactOption = False, budget: BudgetOption = DEFAULT_BUDGET) -> None:
    """Equations of motion D(q) qdd + C(q, qd) qd + g(q) = tau (Euler-Lagrange, Spong ch. 7).

    Prints D, the nonzero Christoffel symbols, C, the potential, g, the extra
    terms (springs, damping) and each tau_k written out; tau is the generalized
    force conjugate to the coordinates. With --at (and --qd, --qdd) the
    parameters' values are used too, giving numbers (inverse dynamics): computed
    numerically when every value is known, printed as decimals (--exact: exact).
    With --at, --tau (and --qd, default 0) it answers qdd instead (forward dynamics, D
    factored along the tree, never inverted).
    """
    from robotspec.spec.configuration import parse_overrides, parse_vector, substitution
    from robotspec.dynamics.lagrange import equations_of_motion
    from robotspec.dynamics.checks import couplings, positive_definite, skew_symmetric, symmetric
    from robotspec.render.dynamics import View, choose_fourier, render_dynamics
    _check_format(fmt)
    _check_budget(budget)
    robot = _load(spec, "dynamics")
    overrides = parse_overrides(robot, set_ or [])
    if robot.loops is not None:
        _closed_dynamics(robot, overrides, at, qd, qdd, fmt, output)
        return
    at_values = parse_vector(robot, at, overrides=overrides) if at is not None else None
    if at_values is None and (qd is not None or qdd is not None or tau is not None):
        raise RobotspecError("--qd, --qdd and --tau need --at (the configuration they belong to)")
    if tau is not None:
        if qdd is not None:
            raise RobotspecError("--tau and --qdd are two questions: --qdd gives tau (inverse dynamics), --tau gives "
                                 "qdd (forward dynamics); pass one")
        _forward_dynamics(robot, overrides, at_values, qd, tau, fmt, output, exact, check)
        return
    qd_values = parse_vector(robot, qd, "--qd", overrides) if qd is not None else None
    qdd_values = parse_vector(robot, qdd, "--qdd", overrides) if qdd is not None else None
    values = substitution(robot, overrides, numeric=numeric or at_values is not None)
    if at_values is not None and not exact and not check and _numeric_question(robot, values, at_values, True):
        from robotspec.dynamics.numeric import numeric_dynamics, numeric_dynamics_supported
        from robotspec.render.numeric import render_numeric_dynamics
        if numeric_dynamics_supported(robot) is None:
            try:
                result = numeric_dynamics(robot, values, at_values, qd_values, qdd_values)
            except RobotspecError:  # the recursions need affine joint values; the exact route does not
                result = None
            if result is not None:
                view = View(at=at_values, qd=qd_values, qdd=qdd_values, overrides=overrides)
                emit(render_numeric_dynamics(result, fmt, view), output)
                return
    alternative = (f"numerically, 'robotspec dynamics {spec} --at Q --qd QD --qdd QDD' gives M, g and tau at a "
                   "state (every parameter with a value)")
    with _Stages(robot, "dynamics", budget, alternative) as stages:
        stages.stage("Euler-Lagrange equations (composite inertias, Christoffel symbols, gravity)")
        eom = equations_of_motion(robot, values)
        checks = None
        if check:
            stages.stage("checking D symmetric, Ddot - 2C skew-symmetric, D positive definite")
            checks = {"symmetric": symmetric(eom), "skew": skew_symmetric(eom), "definite": positive_definite(eom)}
        stages.stage("finding the couplings and the Fourier form")
        view = View(at=at_values, qd=qd_values, qdd=qdd_values, overrides=overrides, checks=checks,
                    couplings=couplings(eom) if at_values is None else None,
                    fourier=choose_fourier(eom) if at_values is None else (),
                    decimals=at_values is not None and not exact and fmt != "json")
        stages.stage("writing the equations")
        rendered = render_dynamics(eom, fmt, view, abbreviate)
    emit(rendered, output)


def _forward_dynamics(robot, overrides, at_values, qd: Optional[str], tau: str, fmt: str, output, exact: bool,
                      check: bool) -> None:
    """``dynamics --at --qd --tau``: qdd by LTDL of D on the compiled program (robotspec.dynamics.forward)."""
    import numpy as np
    from robotspec.compile.native import compile_scalar
    from robotspec.compile.pointwise import coordinates_vector
    from robotspec.dynamics.forward import check_pivots, ltdl_program, torque_symbols
    from robotspec.dynamics.joint_frames import velocity_symbols
    from robotspec.render.simulation import render_forward
    from robotspec.spec.configuration import parse_vector, substitution
    if exact or check:
        raise RobotspecError("--tau answers qdd in numbers; --exact and --check do not apply to it")
    values = substitution(robot, overrides, numeric=True)
    missing = [p.name for p in robot.parameters if robot.symbol(p.name) not in values]
    if missing:
        raise RobotspecError(f"--tau needs every parameter's value; {', '.join(missing)} "
                             f"{'has' if len(missing) == 1 else 'have'} none (--set NAME=VALUE)")
    q = coordinates_vector(robot, {**values, **at_values})
    qd_vector = coordinates_vector(robot, {**values, **parse_vector(robot, qd, "--qd", overrides)}) \
        if qd is not None else np.zeros(robot.n)
    tau_vector = coordinates_vector(robot, {**values, **parse_vector(robot, tau, "--tau", overrides)})
    program = ltdl_program(robot, values)
    kernel = compile_scalar(program, ["fd", "pivots", "M"], (*robot.coordinates, *velocity_symbols(robot),
                                                             *torque_symbols(robot)), values, native=False)
    slices = kernel.offsets()
    try:
        out = kernel(np.concatenate([q, qd_vector, tau_vector]))
    except ZeroDivisionError:
        out = np.zeros(sum(r * c for r, c in kernel.shapes.values()))
    D = out[slices["M"]].reshape(robot.n, robot.n)
    check_pivots(robot, out[slices["pivots"]], np.diag(D), "at --at")
    emit(render_forward(robot, q, qd_vector, tau_vector, out[slices["fd"]], fmt, overrides), output)


@app.command()
def validate(spec: SpecArgument) -> None:
    """Check a spec: 'SPEC: ok (NAME: N links, ... DH, W warnings)', or every error as FILE:LINE:COL: message
    (exit 2)."""
    robot = _load(spec, "validate")
    if robot.loops is not None:
        from robotspec.render.loops import validate_line
        print(validate_line(spec, _closed_structure(robot, {})))
        return
    general = sum(link.origin is not None for link in robot.links)
    kinds = [f"{robot.convention} DH"] if general < len(robot.links) else []
    kinds += ["general joints"] if general else []
    print(f"{spec}: ok ({robot.name}: {len(robot.links)} links, {' and '.join(kinds)}, "
          f"{len(robot.warnings)} warning{'s' if len(robot.warnings) != 1 else ''})")


@app.command()
def info(spec: SpecArgument, fmt: FormatOption = "text", output: OutputOption = None) -> None:
    """The DH table as the textbook prints it, parameters, coordinates, joint types."""
    from robotspec.render.common import render_info
    _check_format(fmt)
    emit(render_info(_load(spec, "info"), fmt), output)


@app.command()
def codegen(
    spec: SpecArgument,
    lang: Annotated[str, typer.Option("--lang", help="numpy | c | python.")] = "numpy",
    what: Annotated[str, typer.Option("--what", help="Comma-separated functions, or ik alone (the closed-form inverse "
        "kinematics, numpy or c): fk, jacobian, M, C, g, tau, Y, Yb, fd (forward dynamics), or all (all but Y, Yb, fd).")] = "all",
    output: Annotated[Optional[str], typer.Option(
        "--output", "-o", help="Write to FILE (for c also FILE's .h header) instead of stdout.")] = None,
    parameters: Annotated[Optional[str], typer.Option(
        "--parameters", help="baked | argument (default: baked when every parameter has a value).")] = None,
    set_: SetOption = None,
    prefix: Annotated[Optional[str], typer.Option(
        "--prefix", help="C only: the symbols' prefix, PREFIX_fk, PREFIX_tau, ... and the guard PREFIX_H "
        "(default: the robot's name made a C identifier).")] = None,
    stats: Annotated[bool, typer.Option("--stats", help="Print operation counts instead of code.")] = False,
    fmt: Annotated[str, typer.Option("--format", "-f", help="text | json (with --stats).")] = "text",
) -> None:
    """Generate standalone code (NumPy, C99 + header, Python) for fk, jacobian, M, C, g, tau.

    Common subexpressions are shared; operation counts are in the file header and in --stats.
    """
    from robotspec.compile.escape import checked_c_identifier
    from robotspec.codegen.generate import LANGUAGES, code_model, default_parameters, header_path, parse_what, render, stats_text
    from robotspec.spec.configuration import parse_overrides
    from robotspec.spec.output import check_target
    if lang not in LANGUAGES:
        raise RobotspecError(f"--lang '{lang}' is not known; expected one of {', '.join(LANGUAGES)}")
    if prefix is not None:
        if lang != "c":
            raise RobotspecError("--prefix names the C symbols; it applies to --lang c only")
        checked_c_identifier(prefix)
    if fmt not in ("text", "json"):
        raise RobotspecError(f"--format '{fmt}' is not known for codegen; expected text or json")
    if output is not None:
        check_target(output)  # before the derivation: a path it cannot write fails at once
    header = header_path(output) if lang == "c" and output is not None and not stats else None
    if header is not None:
        check_target(header)
    robot = _load(spec, "codegen")
    overrides = parse_overrides(robot, set_ or [])
    wanted = [w.strip() for w in what.split(",")]
    if wanted == ["ik"]:
        _codegen_ik(robot, overrides, lang, output, header, prefix, parameters, stats)
        return
    if "ik" in wanted:
        raise RobotspecError("--what ik is generated on its own (a module of its own, ik(T)): run "
                             f"'codegen --what ik' and 'codegen --what {','.join(w for w in wanted if w != 'ik')}' "
                             "separately")
    model = code_model(robot, parse_what(what), parameters or default_parameters(robot, overrides), overrides)
    if stats:
        emit(stats_text(model, fmt), output)
        return
    files = render(model, lang, os.path.basename(header) if header else None, prefix)
    if "header" in files:
        emit_files({header: files["header"], output: files["source"]})
    else:
        emit(files["source"], output)


def _report_diff(result, fmt: str, output: Optional[str]) -> None:
    from robotspec.render.common import render_diff
    emit(render_diff(result, fmt), output)
    raise typer.Exit(0 if result.same else 1)


@app.command()
def derive(spec: SpecArgument,
           output: Annotated[str, typer.Option("--output", "-o", help="Directory to write into.")] = "derived",
           budget: BudgetOption = DERIVE_BUDGET) -> None:
    """Write every derived result (JSON + Markdown, with a header) to DIR, ready to commit."""
    from robotspec.ci.derive import write_derived
    robot = _load(spec, "derive")
    with _Stages(robot, "derive", _check_budget(budget), _DERIVE_ALTERNATIVE) as stages:
        stages.stage("deriving fk, the Jacobian, the singularities and the dynamics")
        paths = write_derived(robot, output)
    for path in paths:
        print(path)


_DERIVE_ALTERNATIVE = ("the numeric commands answer at a configuration instead (fk, jacobian --measures, "
                       "dynamics with --at)")


@app.command()
def diff(old: Annotated[str, typer.Argument(help="Old derived file or directory.")],
         new: Annotated[str, typer.Argument(help="New derived file or directory.")],
         fmt: FormatOption = "text", output: OutputOption = None) -> None:
    """Compare derived equations semantically. Exit 0 same, 1 different, 2 error."""
    from robotspec.ci.compare import diff_paths
    _check_format(fmt)
    _report_diff(diff_paths(old, new), fmt, output)


@app.command()
def check(spec: SpecArgument,
          against: Annotated[str, typer.Option("--against", help="Directory of committed derivations.")],
          fmt: FormatOption = "text", output: OutputOption = None, budget: BudgetOption = DERIVE_BUDGET) -> None:
    """Re-derive SPEC and diff it against committed files. Exit 0 same, 1 stale, 2 error."""
    from robotspec.ci.derive import check_against
    _check_format(fmt)
    robot = _load(spec, "check")
    with _Stages(robot, "check", _check_budget(budget), _DERIVE_ALTERNATIVE) as stages:
        stages.stage("re-deriving fk, the Jacobian, the singularities and the dynamics")
        result = check_against(robot, against)
    _report_diff(result, fmt, output)


class _SweepProgress:
    """A rich progress bar on stderr that appears only once a sweep has taken more than a moment.

    Disabled with --quiet or when stderr is not a terminal.
    """

    DELAY = 0.5

    def __init__(self, enabled: bool):
        self._progress = None
        if enabled:
            import threading

            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
            self._progress = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                      TimeElapsedColumn(), console=Console(stderr=True), transient=True)
            self._timer = threading.Timer(self.DELAY, self._progress.start)

    def __enter__(self):
        if self._progress is not None:
            self._timer.start()
        return self

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._timer.cancel()
            self._timer.join()
            self._progress.stop()

    def stage(self, description: str, total: int | None = None):
        """Start a stage; returns progress(done, total) for it (None when disabled)."""
        if self._progress is None:
            return None
        for task in self._progress.tasks:  # the stages before this one are done
            self._progress.update(task.id, completed=task.total or 1, total=task.total or 1)
        task = self._progress.add_task(description, total=total)
        return lambda done, total: self._progress.update(task, completed=done, total=total)


def _check_viewer_address(address: str) -> str:
    """``--connect``'s HOST:PORT or rerun+http(s)://HOST:PORT/... checked before any work.

    rerun raises a RuntimeError deep in the sweep for an address it cannot
    parse; this refuses it up front with what is expected.
    """
    import re
    from urllib.parse import urlsplit
    url = address if "://" in address else f"rerun+http://{address}"
    expected = (f"--connect '{address}' is not a viewer address; expected HOST:PORT (such as 127.0.0.1:9876) "
                "or a rerun+http://HOST:PORT/proxy URL")
    try:
        parts = urlsplit(url)
        port = parts.port
    except ValueError:
        raise RobotspecError(expected) from None
    host = parts.hostname or ""
    if (parts.scheme not in ("rerun+http", "rerun+https", "rerun") or port is None
            or not re.fullmatch(r"[A-Za-z0-9.-]+|[0-9A-Fa-f:]+", host) or parts.query or parts.fragment
            or parts.username or parts.password or parts.path != ("/proxy" if "://" in address else "")
            or any(c.isspace() or not c.isprintable() for c in address)):
        raise RobotspecError(expected)
    return address


@app.command()
def sweep(
    spec: SpecArgument,
    joint: Annotated[Optional[str], typer.Option("--joint", help="Sweep this coordinate (e.g. q2).")] = None,
    start: Annotated[Optional[str], typer.Option(
        "--from", help="First value of --joint (default: its lower limit, or -pi).")] = None,
    stop: Annotated[Optional[str], typer.Option(
        "--to", help="Last value of --joint (default: its upper limit, or pi).")] = None,
    path: Annotated[Optional[str], typer.Option(
        "--path", help="A straight joint-space path through named configurations: home,ready.")] = None,
    samples: Annotated[Optional[int], typer.Option("--samples", parser=_integer, help="N random configurations within the limits.")] = None,
    line: Annotated[Optional[str], typer.Option(
        "--line", help="A straight task-space line between the poses of two named configurations A,B, solved by ik "
        "on one branch (with --line-from-pose or --line-to-pose: the configuration of the other end).")] = None,
    line_from: Annotated[Optional[str], typer.Option(
        "--line-from-pose", help="Start the line at this pose: a 4 x 4 matrix as JSON (as ik --target), or "
        "X,Y,Z or X,Y,Z,R,P,Y (as ik --xyz, --rpy).")] = None,
    line_to: Annotated[Optional[str], typer.Option(
        "--line-to-pose", help="End the line at this pose (written as --line-from-pose).")] = None,
    seed: Annotated[int, typer.Option("--seed", parser=_seed, help="Seed of --samples.")] = 0,
    steps: Annotated[Optional[int], typer.Option(
        "--steps", parser=_integer, help="Steps of --joint or --path, both ends included (default: 101).")] = None,
    at: AtOption = None,
    output: Annotated[Optional[str], typer.Option(
        "--output", "-o", help="The recording to write (default: NAME-sweep.rrd, NAME the spec's name).")] = None,
    spawn: Annotated[bool, typer.Option("--spawn", help="Open a rerun viewer as well.")] = False,
    connect: Annotated[Optional[str], typer.Option(
        "--connect", help="Stream to a running viewer as well: HOST:PORT or a rerun+http:// URL.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar, no summary line.")] = False,
    force: Annotated[bool, typer.Option("--force", help="Sweep beyond the joint limits.")] = False,
    set_: SetOption = None,
) -> None:
    """Sweep the robot through configurations and write a rerun recording (open it with: rerun FILE.rrd).

    Sweeps one joint (--joint; the others at --at or home), a path through named configurations (--path), \
a straight task-space line between two poses solved by ik (--line A,B between configurations' poses; \
--line-from-pose, --line-to-pose for an end given as a pose), or random samples within the limits (--samples).

    The recording shows the links, their frames and the end-effector path in 3D, beside plots of the joint \
values and the Jacobian's manipulability, determinant and smallest singular value.
    """
    from robotspec.spec.configuration import check_range, parse_overrides, parse_value, parse_vector, substitution
    from robotspec.compile.kinematics import compile_kinematics
    from robotspec.sweep import (DEFAULT_STEPS, compile_gravity, evaluate, joint_sweep, limit_warnings, path_sweep,
                                 sample_sweep)
    lined = line is not None or line_from is not None or line_to is not None
    chosen = [option for option, given in (("--joint", joint is not None), ("--path", path is not None),
                                           ("--samples", samples is not None), ("--line", lined)) if given]
    if len(chosen) != 1:
        got = f" (got {' and '.join(chosen)})" if chosen else ""
        raise RobotspecError(f"{'choose one of' if chosen else 'choose what to sweep:'} "
                             f"--joint NAME, --path A,B, --line A,B or --samples N{got}")
    if spawn and connect is not None:
        raise RobotspecError("--spawn and --connect both name a viewer; use one")
    if connect is not None:
        _check_viewer_address(connect)
    misplaced = [name for name, value, allowed in (("--from", start, joint), ("--to", stop, joint),
                                                   ("--at", at, joint), ("--steps", steps, joint or path or lined))
                 if value is not None and not allowed]
    if misplaced:
        raise RobotspecError(f"{', '.join(misplaced)} {'does' if len(misplaced) == 1 else 'do'} "
                             f"not apply to {chosen[0]}")
    robot = _load(spec, "sweep")
    overrides = parse_overrides(robot, set_ or [])
    values = substitution(robot, overrides, numeric=True)
    steps = DEFAULT_STEPS if steps is None else steps
    if joint is not None:
        bounds = [None if text is None else parse_value(robot, text, option, overrides)
                  for option, text in (("--from", start), ("--to", stop))]
        configurations = joint_sweep(robot, values, joint, *bounds, steps=steps,
                                     at=None if at is None else parse_vector(robot, at, overrides=overrides))
    elif path is not None:
        configurations = path_sweep(robot, values, [name.strip() for name in path.split(",") if name.strip()], steps)
    elif lined:
        from robotspec.ik.target import pose_option
        from robotspec.render.ik import line_event_text
        from robotspec.sweep import line_sweep
        poses = [None if text is None else pose_option(robot, values, text, option)
                 for option, text in (("--line-from-pose", line_from), ("--line-to-pose", line_to))]
        configurations, events = line_sweep(robot, overrides, [name.strip() for name in (line or "").split(",")
                                                               if name.strip()], steps, *poses)
        for event in events:
            print(f"robotspec: warning: {line_event_text(*event)}", file=sys.stderr)
    else:
        configurations = sample_sweep(robot, values, samples, seed)
    check_range(robot, values, configurations.q)
    warnings = limit_warnings(robot, values, configurations)
    for warning in warnings:
        print(f"robotspec: warning: {warning}", file=sys.stderr)
    if warnings and not force:
        raise RobotspecError("the sweep goes beyond the joint limits; pass --force to sweep anyway")
    from robotspec.record import RecordingFile, default_path
    with RecordingFile(output or default_path(robot)) as recording, \
            _SweepProgress(not quiet and sys.stderr.isatty()) as progress:
        progress.stage("deriving kinematics")
        kinematics = compile_kinematics(robot, values)
        progress.stage("deriving g(q)")
        gravity = compile_gravity(robot, values)
        result = evaluate(robot, kinematics, configurations, gravity,
                          progress=progress.stage("evaluating", configurations.steps))
        recording.write(result, spawn=spawn, connect=connect,
                        progress=progress.stage(f"writing {recording.path}", configurations.steps))
    if not quiet:
        print(f"wrote {recording.path}: {configurations.steps} steps of {robot.name}; "
              f"open it with: rerun {recording.path}")


@app.command()
def simulate(
    spec: SpecArgument,
    start: Annotated[Optional[str], typer.Option(
        "--from", help="Start configuration, written like --at (default: the spec's home, else zeros).")] = None,
    qd: Annotated[Optional[str], typer.Option("--qd", help="Start velocities, written like --at (default 0).")] = None,
    duration: Annotated[float, typer.Option("--duration", help="Simulated seconds.")] = 5.0,
    dt: Annotated[float, typer.Option("--dt", help="Time step in seconds.")] = 0.001,
    integrator: Annotated[str, typer.Option(
        "--integrator", help="rk4 | semi-implicit | variational.")] = "rk4",
    torque: Annotated[Optional[str], typer.Option(
        "--torque", help="zero (passive), gravity (tau = g(q)), or one expression per coordinate "
        "of t, the coordinates, their rates q1_dot.. and the parameters: 'sin(t),0'.")] = None,
    pd: Annotated[Optional[str], typer.Option(
        "--pd", help="KP,KD: joint-space PD with gravity compensation toward --to.")] = None,
    to: Annotated[Optional[str], typer.Option("--to", help="The PD target configuration, written like --at.")] = None,
    output: Annotated[Optional[str], typer.Option("--output", "-o", help="Write a rerun recording (.rrd).")] = None,
    csv: Annotated[Optional[str], typer.Option(
        "--csv", help="Write the samples: t, q1.., q1_dot.., q1_ddot.., tau_q1.., energy.")] = None,
    fmt: Annotated[str, typer.Option("--format", "-f", help="text | markdown | json (the summary).")] = "text",
    summary: Annotated[Optional[str], typer.Option("--summary", help="Write the summary to FILE.")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
    set_: SetOption = None,
) -> None:
    """Simulate the robot: integrate its equations of motion from a state under a torque input.

    Prints the steps, the energy E = T + V, the work in and dissipated, the drift of
    E - W_in + W_diss, the final state and where a coordinate left its limits (there is no
    contact model: limits are reported, not enforced).
    """
    import time
    import numpy as np
    from robotspec.compile.pointwise import coordinates_vector
    from robotspec.render.simulation import RunSettings, render_simulation, simulation_csv
    from robotspec.simulate.inputs import expression_input, gravity_input, parse_gains, pd_input, zero_input
    from robotspec.simulate.model import SimulationModel
    from robotspec.simulate.run import INTEGRATORS, simulate as run_simulation, steps_for
    from robotspec.spec.configuration import parse_overrides, parse_vector, substitution
    from robotspec.spec.loader_sections import check_finite
    from robotspec.sweep import coordinate_limits, home
    began = time.perf_counter()
    if fmt not in ("text", "markdown", "json"):
        raise RobotspecError(f"--format '{fmt}' is not known for simulate; expected text, markdown or json")
    if integrator not in INTEGRATORS:
        raise RobotspecError(f"--integrator '{integrator}' is not known; expected one of {', '.join(INTEGRATORS)}")
    if (pd is None) != (to is None):
        raise RobotspecError("--pd KP,KD and --to CONFIG go together (a PD toward a configuration)")
    if pd is not None and torque is not None:
        raise RobotspecError("--pd and --torque both give the torque; pass one")
    steps_for(duration, dt)
    gains = parse_gains(pd) if pd is not None else None
    robot = _load(spec, "simulate")
    overrides = parse_overrides(robot, set_ or [])
    values = substitution(robot, overrides, numeric=True)
    missing = [p.name for p in robot.parameters if robot.symbol(p.name) not in values]
    if missing:
        raise RobotspecError(f"simulate needs every parameter's value; {', '.join(missing)} "
                             f"{'has' if len(missing) == 1 else 'have'} none (--set NAME=VALUE)")

    def vector(text, option, configuration=False):
        parsed = parse_vector(robot, text, option, overrides)
        if configuration:   # the spec's expressions must stay finite there, as for --at
            check_finite(robot, {**values, **parsed}, f"at {option} {text.strip()}")
        return coordinates_vector(robot, {**values, **parsed})
    q0 = vector(start, "--from", True) if start is not None else home(robot, values)
    qd0 = vector(qd, "--qd") if qd is not None else np.zeros(robot.n)
    target = vector(to, "--to", True) if to is not None else None
    with _SweepProgress(not quiet and sys.stderr.isatty()) as progress:
        progress.stage("deriving and compiling the dynamics")
        model = SimulationModel(robot, values)
        if pd is not None:
            law = pd_input(model.gravity, *gains, target, to)
        elif torque is None or torque.strip() == "zero":
            law = zero_input(robot.n)
        elif torque.strip() == "gravity":
            law = gravity_input(model.gravity)
        else:
            law = expression_input(robot, values, torque)
        steps = steps_for(duration, dt)
        if integrator == "variational":
            progress.stage("deriving the Lagrangian's gradient")
            model.lagrangian
        result = run_simulation(model, q0, qd0, duration, dt, integrator, law, coordinate_limits(robot, values),
                                progress.stage("simulating", steps))
        written = []
        if csv is not None:
            progress.stage(f"writing {csv}")
            emit(simulation_csv(robot, result), csv)
            written.append(csv)
        if output is not None:
            from robotspec.compile.kinematics import compile_kinematics
            from robotspec.record import RecordingFile
            from robotspec.sweep import simulation_configurations, evaluate
            with RecordingFile(output) as recording:
                progress.stage("evaluating the kinematics")
                configurations = simulation_configurations(result, overrides)
                evaluated = evaluate(robot, compile_kinematics(robot, values), configurations)
                recording.write_simulation(evaluated, result, progress=progress.stage(f"writing {output}", steps))
            written.append(output)
    start_name = start if start is not None else ("home" if "home" in robot.configurations else "zero")
    settings = RunSettings(start_name, q0, qd0, duration, tuple(written), time.perf_counter() - began)
    emit(render_simulation(robot, result, settings, fmt), summary)


# --- URDF: convert ---------------------------------------------------------------------


@app.command()
def convert(
    source: Annotated[str, typer.Argument(help="A URDF (.urdf) or a robot spec (YAML).", metavar="FILE")],
    output: Annotated[Optional[str], typer.Option(
        "--output", "-o", help="Write to FILE (a spec from a URDF, a URDF from a spec) instead of stdout.")] = None,
    dh: Annotated[Optional[str], typer.Option(
        "--dh", help="From a URDF: rewrite the chain as DH rows, standard | modified.")] = None,
    tip: Annotated[Optional[str], typer.Option(
        "--tip", help="From a URDF: the end-effector link (default: the leaf of the longest chain).")] = None,
    set_: SetOption = None,
    ignore_mimic: IgnoreMimicOption = False,
) -> None:
    """Convert between URDF and robotspec: FILE.urdf -> spec YAML (general joints, or DH rows with --dh), \
or a spec -> URDF (parameters without values named, or given with --set).

    What the conversion did (the tip chosen, names changed, decimals snapped) is said on stderr.
    """
    from_urdf = source.endswith(".urdf")
    if output is not None and output.lower().endswith((".urdf", ".yaml", ".yml")) \
            and output.lower().endswith(".urdf") == from_urdf:
        raise RobotspecError(f"-o {output}: convert writes {'a spec (YAML)' if from_urdf else 'a URDF'} from "
                             f"{source}; expected -o NAME.{'yaml' if from_urdf else 'urdf'}")
    if from_urdf:
        if set_:
            raise RobotspecError("--set applies to a spec written as URDF, not to reading a URDF")
        if dh is not None and dh not in ("standard", "modified"):
            raise RobotspecError(f"--dh '{dh}' is not known; expected standard or modified")
        from robotspec.spec.urdf import load_document, load_urdf_file, spec_document
        robot = load_urdf_file(source, ignore_mimic)
        for warning in robot.warnings:
            print(str(warning), file=sys.stderr)
        if dh is None:
            document = spec_document(robot, tip)
            load_document(document, source)     # what is written loads
        else:
            from robotspec.convert.dh import dh_document
            document = dh_document(robot, dh, tip)
        for note in document.notes:
            print(f"robotspec: note: {note}", file=sys.stderr)
        emit(document.text, output)
    else:
        if dh is not None or tip is not None or ignore_mimic:
            raise RobotspecError("--dh, --tip and --ignore-mimic apply to reading a URDF; a spec is written as URDF "
                                 "as it is")
        from robotspec.convert.urdf_writer import write_urdf
        from robotspec.spec.configuration import parse_overrides
        robot = _load(source, "convert")
        emit(write_urdf(robot, parse_overrides(robot, set_ or [])), output)
    if output is not None:
        print(f"wrote {output}", file=sys.stderr)


# --- identification: regressor, identify, excite ------------------------------------------


RigidOption = Annotated[bool, typer.Option(
    "--rigid", help="The links' inertial parameters only: leave out motor inertia and friction.")]
SeedOption = Annotated[int, typer.Option("--seed", parser=_seed, help="Seed of the random samples and searches.")]


def _regression(robot, set_, numeric: bool, rigid: bool, seed: int):
    """The regression of ``robot``: the numeric route for a numeric robot (no parameters, or --numeric)."""
    from robotspec.spec.configuration import parse_overrides, substitution
    from robotspec.identify.identification import numeric_robot, regression
    overrides = parse_overrides(robot, set_ or [])
    numeric = numeric or numeric_robot(robot)
    values = substitution(robot, overrides, numeric=numeric)
    return overrides, regression(robot, values, drives=not rigid, seed=seed, numeric=numeric)


def _numeric_values(robot, overrides) -> dict:
    from robotspec.spec.configuration import substitution
    return substitution(robot, overrides, numeric=True)


@app.command()
def regressor(spec: SpecArgument, at: AtOption = None,
              qd: Annotated[Optional[str], typer.Option("--qd", help="Velocities, written like --at.")] = None,
              qdd: Annotated[Optional[str], typer.Option("--qdd", help="Accelerations, written like --at.")] = None,
              set_: SetOption = None, numeric: NumericOption = False, rigid: RigidOption = False,
              seed: SeedOption = 0, fmt: FormatOption = "text", output: OutputOption = None,
              abbreviate: AbbreviateOption = True) -> None:
    """The dynamic regressor tau = Y(q, qd, qdd) beta and the base parameters tau = Yb beta_b.

    beta: Khalil's ten standard parameters per link about its frame's origin, then each joint's
    rotor inertia and friction. The base parameters are printed as regrouping formulas and checked
    numerically (rank, Yb beta_b = Y beta). With --at (and --qd, --qdd) Y and Yb are numbers.
    """
    from robotspec.spec.configuration import parse_vector
    from robotspec.render.identification import View, render_regressor
    _check_format(fmt)
    robot = _load(spec, "regressor")
    at_values = parse_vector(robot, at) if at is not None else None
    if at_values is None and (qd is not None or qdd is not None):
        raise RobotspecError("--qd and --qdd need --at (the configuration they belong to)")
    overrides, result = _regression(robot, set_, numeric, rigid, seed)
    view = View(overrides=overrides)
    if at_values is not None:
        view = View(at=at_values, qd=parse_vector(robot, qd, "--qd") if qd is not None else None,
                    qdd=parse_vector(robot, qdd, "--qdd") if qdd is not None else None,
                    values=_numeric_values(robot, overrides), overrides=overrides)
    emit(render_regressor(result, fmt, view, abbreviate), output)


@app.command()
def identify(spec: SpecArgument,
             data: Annotated[list[str], typer.Argument(
                 help="Samples: CSV files (columns q1, q1_dot, q1_ddot, tau_q1, ...) or directories of them, stacked.",
                 metavar="DATA...")],
             method: Annotated[str, typer.Option(
                 "--method", help="wls (weighted, Gautier) | ols | physical (every link's pseudo-inertia PSD, an SDP) "
                                  "| iv, irls (declined, with the reason).")] = "wls",
             compare: Annotated[bool, typer.Option("--compare", help="Every method on the same data, a table.")] = False,
             per_file: Annotated[bool, typer.Option(
                 "--per-file", help="Fit each file alone; flag files more than 3 sigma from the pooled fit.")] = False,
             jobs: Annotated[int, typer.Option("--jobs", parser=_integer, help="With --per-file: processes reading the files.")] = 1,
             evaluate: Annotated[bool, typer.Option(
                 "--evaluate", help="Fit nothing: the residual RMS per joint of the spec's own parameters.")] = False,
             set_: SetOption = None, numeric: NumericOption = False, rigid: RigidOption = False,
             seed: SeedOption = 0, fmt: FormatOption = "text",
             output: Annotated[Optional[str], typer.Option(
                 "--output", "-o", help="FILE.yaml: write the identified robot as a spec (the report stays on "
                                        "stdout); any other FILE: write the report there.")] = None,
             record: Annotated[Optional[str], typer.Option(
                 "--record", "-r", help="Also write FILE.rrd: measured against predicted torque per joint.")] = None,
             ) -> None:
    """Fit the base parameters to measured torques: estimates, standard deviations, condition number,
    residual RMS per joint; --method physical gives physically consistent standard parameters."""
    from robotspec.identify import methods
    from robotspec.identify.data import data_files
    from robotspec.identify.identification import accumulate_files
    from robotspec.render import identification as view
    _check_format(fmt)
    if output is not None and output.endswith(".rrd"):
        raise RobotspecError(f"-o {output}: a recording is written with --record {output}; -o takes the report "
                             "or, as FILE.yaml, the identified spec")
    if sum((compare, per_file, evaluate)) > 1:
        raise RobotspecError("--compare, --per-file and --evaluate are separate questions; give one")
    if not 1 <= jobs <= 64:
        raise RobotspecError(f"--jobs must be within [1, 64] (got {jobs})")
    spec_out = output if output is not None and output.endswith((".yaml", ".yml")) else None
    if spec_out is not None and (compare or per_file or evaluate):
        raise RobotspecError("-o FILE.yaml writes the robot of one fit; not with --compare, --per-file or --evaluate")
    robot = _load(spec, "identify")
    overrides, result = _regression(robot, set_, numeric, rigid, seed)
    values = _numeric_values(robot, overrides)
    files = data_files(data)
    label = files[0] if len(files) == 1 else f"{len(files)} files"
    if per_file:
        accumulators = _per_file_accumulators(spec, set_, numeric, rigid, seed, files, jobs, result, values)
        found = methods.per_file([p.name for p in result.base.parameters], accumulators, files, method)
        emit(view.render_per_file(result, found, fmt), output)
        return
    accumulator = accumulate_files(result, files, values)
    bounds = view.spec_bounds(robot)
    if evaluate:
        emit(view.render_evaluate(result, methods.evaluate(result, accumulator, values), accumulator.count, fmt),
             output)
        return
    if compare:
        emit(view.render_compare(result, methods.compare(result, accumulator, values, bounds, label), fmt), output)
        return
    identified = methods.fit(result, accumulator, values, method, bounds, label)
    for warning in identified.warnings(result):
        print(f"robotspec: warning: {warning}", file=sys.stderr)
    if record is not None:
        from robotspec.identify.identification import predictions
        from robotspec.record import RecordingFile
        measured, predicted, time = predictions(result, files, values, identified.fit.estimate)
        with RecordingFile(record) as recording:
            recording.write_fit(robot, identified.fit, measured, predicted, time)
    if spec_out is not None:
        from robotspec.render.identified_spec import identified_spec
        emit(identified_spec(spec, robot, result, identified, label), spec_out)
        print(f"wrote {spec_out}", file=sys.stderr)
        output = None
    emit(view.render_identify(result, identified, fmt), output)


def _per_file_accumulators(spec, set_, numeric, rigid, seed, files, jobs, result, values):
    """Each file's accumulator, in ``jobs`` processes (each derives the regressor once) or here."""
    from robotspec.identify.identification import accumulate_files
    if jobs == 1 or len(files) == 1:
        return [accumulate_files(result, [path], values) for path in files]
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(max_workers=min(jobs, len(files))) as pool:
        return list(pool.map(_accumulate_in_worker, [(spec, set_, numeric, rigid, seed, path) for path in files]))


def _accumulate_in_worker(arguments):
    from robotspec.identify.identification import accumulate_files
    spec, set_, numeric, rigid, seed, path = arguments
    from robotspec.spec.loader import load_spec
    robot = load_spec(spec)
    overrides, result = _regression(robot, set_, numeric, rigid, seed)
    return accumulate_files(result, [path], _numeric_values(robot, overrides))


@app.command()
def excite(spec: SpecArgument,
           output: Annotated[str, typer.Option("--output", "-o", help="The trajectory CSV to write.")],
           period: Annotated[float, typer.Option("--period", parser=_number, help="Period T of the trajectory, s.")] = 10.0,
           harmonics: Annotated[int, typer.Option("--harmonics", parser=_integer, help="Harmonics L of the Fourier series.")] = 5,
           samples: Annotated[int, typer.Option("--samples", parser=_integer, help="Samples over one period.")] = 100,
           qd_max: Annotated[float, typer.Option(
               "--qd-max", parser=_number, help="Velocity limit of every joint (rad/s or m/s); a link's velocity_limit where lower.")] = 1.0,
           qdd_max: Annotated[float, typer.Option(
               "--qdd-max", parser=_number, help="Acceleration limit of every joint (rad/s^2 or m/s^2).")] = 2.0,
           iterations: Annotated[int, typer.Option("--iterations", parser=_integer, help="Steps of the descent.")] = 80,
           simulate: Annotated[bool, typer.Option(
               "--simulate", help="Fill tau from the spec's own parameter values.")] = False,
           noise: Annotated[float, typer.Option("--noise", parser=_number, help="With --simulate: Gaussian noise sigma on tau.")] = 0.0,
           set_: SetOption = None, numeric: NumericOption = False, rigid: RigidOption = False,
           seed: SeedOption = 0, fmt: FormatOption = "text", summary: Annotated[Optional[str], typer.Option(
               "--summary", help="Write the summary to FILE instead of stdout.")] = None) -> None:
    """Write an exciting trajectory (Swevers' Fourier series within the joint limits) as DATA.csv for identify.

    Reports the stacked base regressor's condition number beside a random trajectory's.
    """
    from robotspec.identify.excitation import excite as optimize, joint_limits, simulate as torques, write_csv
    from robotspec.render.identification import render_excite
    _check_format(fmt)
    if noise < 0:
        raise RobotspecError("--noise must be >= 0")
    if noise > 0 and not simulate:
        raise RobotspecError("--noise applies to --simulate")
    robot = _load(spec, "excite")
    overrides, result = _regression(robot, set_, numeric, rigid, seed)
    values = _numeric_values(robot, overrides)
    excitation = optimize(result, values, joint_limits(robot, values, qd_max, qdd_max), period, harmonics,
                          samples, iterations=iterations, seed=seed)
    trajectory = excitation.optimized
    tau = None
    if simulate:
        tau = torques(result, values, trajectory.rows(), noise, seed)
    write_csv(output, robot, trajectory, tau)
    emit(render_excite(result, excitation, fmt, output), summary)



# --- inverse kinematics: ik ---------------------------------------------------------------


def _codegen_ik(robot, overrides, lang: str, output, header, prefix, parameters, stats) -> None:
    """``robotspec codegen --what ik``: the closed form as NumPy ik(T) or C PREFIX_ik (robotspec.ik.program)."""
    from robotspec.ik.program import c_source, numpy_source
    from robotspec.ik.solve import Solver
    if lang not in ("numpy", "c"):
        raise RobotspecError(f"--what ik is generated for --lang numpy or c, not {lang}")
    if stats:
        raise RobotspecError("--stats counts the operations of fk, jacobian, M, C, g, tau; not of --what ik")
    if parameters == "argument":
        raise RobotspecError("--what ik bakes the parameters in (--parameters baked); give values with --set")
    solver = Solver(robot, overrides)
    if not solver.form.found:
        from robotspec.render.ik import reason_text
        how = ("gives every solution by elimination (not generated as code yet)" if solver.method == "elimination"
               else "solves numerically")
        raise RobotspecError(f"{robot.name}: no closed form found, because {reason_text(solver.form)}; "
                             f"`robotspec ik SPEC --target ...` {how}")
    if lang == "numpy":
        emit(numpy_source(solver.form, solver.exact.base, solver.exact.tool), output)
        return
    from robotspec.compile.escape import c_include_name
    name = c_include_name(os.path.basename(header)) if header else None
    files = c_source(solver.form, solver.exact.base, solver.exact.tool, prefix, name)
    if "header" in files:
        emit_files({header: files["header"], output: files["source"]})
    else:
        emit(files["source"], output)


@app.command()
def ik(spec: SpecArgument,
       target: Annotated[Optional[str], typer.Option(
           "--target", help="Pose to reach: a 4 x 4 matrix as JSON, world frame, tool included.")] = None,
       target_of: Annotated[Optional[str], typer.Option(
           "--target-of", help="Reach the pose of this configuration (written like --at).")] = None,
       xyz: Annotated[Optional[str], typer.Option("--xyz", help="Position X,Y,Z of the target.")] = None,
       rpy: Annotated[Optional[str], typer.Option(
           "--rpy", help="Orientation R,P,Y of the target (Rz(Y) Ry(P) Rx(R); default 0,0,0).")] = None,
       set_: SetOption = None, numeric: NumericOption = False, fmt: FormatOption = "text",
       output: OutputOption = None, abbreviate: AbbreviateOption = True,
       free: Annotated[Optional[str], typer.Option(
           "--free", help="A redundant (7-joint) arm: hold this joint at these values, NAME=V1[,V2,...], or "
           "NAME alone with --samples over its limits; the other six are solved by elimination.")] = None,
       samples: Annotated[Optional[int], typer.Option(
           "--samples", help="With --free NAME: this many values over the joint's limits (default 8).")] = None,
       near: Annotated[Optional[str], typer.Option(
           "--near", help="A redundant arm: list first the solution reached from this configuration "
           "(written like --at).")] = None) -> None:
    """Inverse kinematics: the closed form (each joint's formula, branches, order, degenerate poses),
    or with a target every solution with its branch, fk residual and joint-limit flag."""
    from robotspec.spec.configuration import parse_overrides, parse_vector, substitution
    from robotspec.render.ik import render_ik
    _check_format(fmt)
    robot = _load(spec, "ik")
    overrides = parse_overrides(robot, set_ or [])
    given = [name for name, value in (("--target", target), ("--target-of", target_of), ("--xyz", xyz))
             if value is not None]
    if len(given) > 1:
        raise RobotspecError(f"{' and '.join(given)} each give a target; use one")
    if rpy is not None and xyz is None:
        raise RobotspecError("--rpy needs --xyz (the position of the target)")
    if robot.loops is not None:
        _closed_ik(robot, overrides, target, target_of, xyz, rpy, fmt, output)
        return
    if given:
        import numpy as np
        from robotspec.ik.solve import Solver
        from robotspec.ik.target import matrix_pose, numbers, xyz_rpy_pose
        solver = Solver(robot, overrides)
        values = substitution(robot, overrides, numeric=True)
        if target is not None:
            pose = matrix_pose(target)
        elif target_of is not None:
            at = {c: value.xreplace(values) for c, value in parse_vector(robot, target_of, "--target-of").items()}
            unknown = sorted({s.name for value in at.values() for s in value.free_symbols})
            if unknown:
                raise RobotspecError(f"--target-of {target_of}: {', '.join(unknown)} ha{'ve' if len(unknown) > 1 else 's'} "
                                     "no value; give it with --set NAME=VALUE")
            q = np.array([float(at[c]) for c in robot.coordinates])
            pose = solver.poses(q)[0]
        else:
            pose = xyz_rpy_pose(tuple(numbers(robot, values, xyz, "--xyz")),
                                tuple(numbers(robot, values, rpy or "0,0,0", "--rpy")))
        if free is None and near is None and samples is None:
            result = solver.solve(pose)
        else:
            result = _redundant(robot, solver, values, pose, free, samples, near)
        emit(render_ik(solver.form, fmt, result, abbreviate, "the spec's values", solver.general, solver.geometry),
             output)
        return
    if free is not None or near is not None or samples is not None:
        raise RobotspecError("--free, --samples and --near go with a target (--target, --target-of or --xyz)")
    from robotspec.ik.closed_form import derive
    from robotspec.ik.solve import task_of
    from robotspec.kinematics.structure import angle_parameters, exact_spec
    values = substitution(robot, overrides, numeric=numeric)
    valued = substitution(robot, overrides, numeric=True)
    angles = {p: valued[p] for p in angle_parameters(robot) if p in valued and p not in values}
    exact, _, _ = exact_spec(robot, {**values, **angles})
    form = derive(exact, task_of(robot, valued))
    given = [f"{k} = {v}" for k, v in overrides.items()] + [f"{k} = {v} (an angle)" for k, v in angles.items()]
    settings = "the spec's values" if numeric else "symbolic" + "".join(f", {g}" for g in given)
    general, geometry = None, ()
    if not form.found and len(form.task) == 6:
        from robotspec.ik.solve import general_for
        general, geometry = general_for(robot, overrides)
    emit(render_ik(form, fmt, None, abbreviate, settings, general, geometry), output)


MAX_FREE_SAMPLES = 1000


def _redundant(robot, solver, values, pose, free, samples, near):
    """``ik --free/--samples/--near``: a redundant arm's solutions, one joint held at each value."""
    import numpy as np
    from robotspec.spec.configuration import parse_vector
    if solver.spec.n != 7 or len(solver.rows) != 6:
        raise RobotspecError(f"--free, --samples and --near are for a 7-joint arm with a 6-direction task; "
                             f"{robot.name} has {robot.n} joints")
    if samples is not None and not 1 <= samples <= MAX_FREE_SAMPLES:
        raise RobotspecError(f"--samples {samples}: give 1 to {MAX_FREE_SAMPLES}")
    name, given = (free or "").partition("=")[::2]
    name = name.strip() or solver.default_free()
    if name is None:
        raise RobotspecError("no joint to hold: with any one joint held the other six are singular for the elimination")
    if given:
        if samples is not None:
            raise RobotspecError("--free NAME=VALUES lists the values; --samples goes with --free NAME alone")
        parts = [p for p in given.split(",") if p.strip()]
        if not parts or len(parts) > MAX_FREE_SAMPLES:
            raise RobotspecError(f"--free {free}: give 1 to {MAX_FREE_SAMPLES} values")
        from robotspec.ik.target import numbers
        held = numbers(robot, values, given, "--free", (len(parts),))
    else:
        if name not in robot.coordinate_names:
            raise RobotspecError(f"--free {name}: not a coordinate; the coordinates are {', '.join(robot.coordinate_names)}")
        held = solver.free_values(name, samples or 8)
    start = None
    if near is not None:
        at = parse_vector(robot, near, "--near")
        start = np.array([float(at[c].xreplace(values)) for c in robot.coordinates])
    return solver.solve_family(pose, name, held, start)


def _closed_dynamics(robot, overrides, at, qd, qdd, fmt, output) -> None:
    """dynamics of a closed chain at an assembly: D_a, c_a, g_a, and with --qdd tau_a and the loop forces."""
    from robotspec.loops.dynamics import closed_dynamics
    from robotspec.loops.kinematics import closed_fk, parse_actuated
    from robotspec.render.loops import render_closed_dynamics
    if at is None:
        raise RobotspecError("dynamics of a closed chain needs --at (the actuated coordinates' values); its "
                             "equations are given at an assembled configuration")
    if qdd is not None and qd is None:
        raise RobotspecError("--qdd needs --qd (the velocities of the actuated coordinates)")
    structure = _closed_structure(robot, overrides, gamma=True)
    modes = closed_fk(structure, parse_actuated(robot, at, structure.values)).modes
    if not modes:
        raise RobotspecError(f"--at {at}: the loops do not close there (outside the workspace)")
    rates = parse_actuated(robot, qd, structure.values, "--qd") if qd is not None else None
    accelerations = parse_actuated(robot, qdd, structure.values, "--qdd") if qdd is not None else None
    emit(render_closed_dynamics(closed_dynamics(structure, modes[0].q, rates, accelerations), fmt), output)


def _closed_ik(robot, overrides, target, target_of, xyz, rpy, fmt, output) -> None:
    """ik of a closed chain: the actuated (and passive) coordinates of every working mode found for a pose."""
    from robotspec.ik.target import matrix_pose, numbers, xyz_rpy_pose
    from robotspec.loops.kinematics import closed_fk, closed_ik, parse_actuated
    from robotspec.render.loops import render_closed_kinematics
    structure = _closed_structure(robot, overrides)
    if target is not None:
        pose = matrix_pose(target)
    elif target_of is not None:
        modes = closed_fk(structure, parse_actuated(robot, target_of, structure.values, "--target-of")).modes
        if not modes:
            raise RobotspecError(f"--target-of {target_of}: the loops do not close there")
        pose = modes[0].pose
    elif xyz is not None:
        pose = xyz_rpy_pose(tuple(numbers(robot, structure.values, xyz, "--xyz")),
                            tuple(numbers(robot, structure.values, rpy or "0,0,0", "--rpy")))
    else:
        raise RobotspecError("ik of a closed chain needs a target (--target, --target-of or --xyz)")
    emit(render_closed_kinematics(closed_ik(structure, pose), fmt), output)


def _version_callback(value: bool) -> None:
    if value:
        print(f"robotspec {__version__}")
        raise typer.Exit()


@app.callback()
def _root(version: Annotated[bool, typer.Option("--version", callback=_version_callback, is_eager=True,
                                                help="Print the version and exit.")] = False) -> None:
    """Kinematics and dynamics of a robot described in YAML."""


def _reading_urdf(callback):
    """The command ``callback`` (one that reads SPEC) with --tip and --ignore-mimic added: they apply to
    a URDF SPEC and reach :func:`_load` through :data:`_URDF_OPTIONS`, so no command handles them."""
    signature = inspect.signature(callback, eval_str=True)

    @functools.wraps(callback)
    def command(*args, tip=None, ignore_mimic=False, **kwargs):
        token = _URDF_OPTIONS.set((tip, ignore_mimic))
        try:
            return callback(*args, **kwargs)
        finally:
            _URDF_OPTIONS.reset(token)

    added = [inspect.Parameter("tip", inspect.Parameter.KEYWORD_ONLY, default=None, annotation=TipOption),
             inspect.Parameter("ignore_mimic", inspect.Parameter.KEYWORD_ONLY, default=False,
                               annotation=IgnoreMimicOption)]
    command.__signature__ = signature.replace(parameters=[*signature.parameters.values(), *added])
    command.__annotations__ = {**callback.__annotations__, "tip": TipOption, "ignore_mimic": IgnoreMimicOption}
    return command


for _command in app.registered_commands:   # every command that reads a SPEC, defined above
    if "spec" in inspect.signature(_command.callback).parameters:
        _command.callback = _reading_urdf(_command.callback)


def main(argv: Optional[list[str]] = None) -> None:
    """Entry point: typer handles usage errors (exit 2); RobotspecError becomes messages and exit 2.

    Text is Unicode end to end: where a stream's encoding cannot write a character of a name (ASCII
    under PYTHONIOENCODING=ascii), it is written as a backslash escape (\\u673a, \\U0001f916), as
    Python writes stderr; -o FILE is always UTF-8.
    """
    for stream in (sys.stdout, sys.stderr):
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="backslashreplace")
    try:
        app(args=argv, prog_name="robotspec")
    except SpecError as exc:
        for diagnostic in exc.diagnostics:
            print(str(diagnostic), file=sys.stderr)
        sys.exit(2)
    except RobotspecError as exc:
        print(printable(f"robotspec: error: {exc}"), file=sys.stderr)
        sys.exit(2)
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
    except KeyboardInterrupt:
        print("robotspec: interrupted", file=sys.stderr)
        sys.exit(130)
