"""Commands on the equations of motion: dynamics (inverse and forward), codegen and simulate."""

from __future__ import annotations

import os
import sys
from typing import Annotated, Optional

import typer

from robotspec.cli.common import (
    DEFAULT_BUDGET, AbbreviateOption, AtOption, BudgetOption, ExactOption, FormatOption, OutputOption, SetOption,
    SpecArgument, check_budget, check_format, closed_structure, emit, emit_c, load, numeric_question)
from robotspec.cli.progress import Stages, SweepProgress
from robotspec.spec.errors import RobotspecError, SpecError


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
    check_format(fmt)
    check_budget(budget)
    robot = load(spec, "dynamics")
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
    if at_values is not None and not exact and not check and numeric_question(robot, values, at_values, True):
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
    with Stages(robot, "dynamics", budget, alternative) as stages:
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
    structure = closed_structure(robot, overrides, gamma=True)
    modes = closed_fk(structure, parse_actuated(robot, at, structure.values)).modes
    if not modes:
        raise RobotspecError(f"--at {at}: the loops do not close there (outside the workspace)")
    rates = parse_actuated(robot, qd, structure.values, "--qd") if qd is not None else None
    accelerations = parse_actuated(robot, qdd, structure.values, "--qdd") if qdd is not None else None
    emit(render_closed_dynamics(closed_dynamics(structure, modes[0].q, rates, accelerations), fmt), output)


def _closed_simulate(robot, overrides, start, qd, duration, dt, torque, fmt, output) -> None:
    """simulate of a closed chain (robotspec.loops.forward): from the assembly mode at --from's actuated values
    nearest the named configuration (the first mode found otherwise), the torque zero or gravity."""
    import numpy as np
    from robotspec.loops.check import named_configurations
    from robotspec.loops.forward import ClosedModel, simulate_closed
    from robotspec.loops.kinematics import closed_fk, parse_actuated
    from robotspec.loops.assembly import wrapped
    from robotspec.render.loops import render_closed_simulation
    law = (torque or "zero").strip()
    if law not in ("zero", "gravity"):
        raise RobotspecError(f"--torque '{torque}': a closed chain takes zero or gravity (tau_a = g_a(q))")
    structure = closed_structure(robot, overrides, gamma=True)
    named = dict(zip(robot.configurations, named_configurations(robot, structure.values)))
    start = start if start is not None else ("home" if "home" in named else next(iter(named), None))
    if start is None:
        raise RobotspecError("simulate of a closed chain needs --from (the actuated coordinates' values)")
    modes = closed_fk(structure, parse_actuated(robot, start, structure.values, "--from")).modes
    if not modes:
        raise RobotspecError(f"--from {start}: the loops do not close there (outside the workspace)")
    mode = modes[0]
    if start in named:
        mode = min(modes, key=lambda m: float(np.max(np.abs(wrapped(structure.kernel, m.q - named[start])))))
    rates = parse_actuated(robot, qd, structure.values, "--qd") if qd is not None else None
    model = ClosedModel(structure)
    push = (lambda t, q, qd_a: model.gravity(q)) if law == "gravity" else None
    run = simulate_closed(model, mode.q, rates if rates is not None else np.zeros(len(model.actuated)), duration,
                          dt, push)
    described = "gravity compensation tau_a = g_a(q)" if law == "gravity" else "zero (passive)"
    emit(render_closed_simulation(run, described, fmt), output)


def _codegen_closed(robot, overrides, lang, wanted, stats, output, header, prefix) -> None:
    """codegen of a closed chain: one NumPy module with fk (Gauss-Newton) and the projected dynamics
    (robotspec.codegen.closed), or C99 of the loop kernels, the tree's dynamics and the projected dynamics
    (robotspec.codegen.closed_c)."""
    from robotspec.codegen.closed import closed_numpy_module
    from robotspec.codegen.closed_c import closed_c_files
    from robotspec.spec.loops import located
    allowed = ("all", "fk", "dynamics")
    unknown = [w for w in wanted if w not in allowed]
    if lang not in ("numpy", "c") or stats or unknown:
        asked = f"--lang {lang}" if lang not in ("numpy", "c") else "--stats" if stats else f"--what {','.join(unknown)}"
        raise SpecError([located(robot.path, robot.loops.place, f"codegen: {asked} not available for a closed chain "
                                 "(the spec has loops); expected --lang numpy or c with --what fk, dynamics or all "
                                 "(NumPy: one module, fk by Gauss-Newton and the dynamics projected onto the actuated "
                                 "coordinates; C: the loop kernels, fk in closed form where there is one and by "
                                 "Newton, and the projected dynamics)")])
    structure = closed_structure(robot, overrides, gamma=True)
    if lang == "numpy":
        emit(closed_numpy_module(structure), output)
        return
    parts = tuple(part for part in ("dynamics", "fk") if part in wanted or "all" in wanted)
    files = closed_c_files(structure, os.path.basename(header) if header else None, prefix, parts)
    emit_c(files, header, output)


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
    budget: BudgetOption = DEFAULT_BUDGET,
    free: Annotated[Optional[str], typer.Option(
        "--free", help="With --what ik, a 7-joint arm: hold joint NAME, its value an argument of the generated "
        "function (the first or last joint), or NAME=VALUE baked in (any joint).")] = None,
    swivel: Annotated[bool, typer.Option(
        "--swivel", help="With --what ik, an SRS arm: every solution at the arm angle psi, an argument of the "
        "generated function.")] = False,
) -> None:
    """Generate standalone code (NumPy, C99 + header, Python) for fk, jacobian, M, C, g, tau.

    Common subexpressions are shared; operation counts are in the file header and in --stats.
    The derivation stops at --budget seconds of CPU time (exit 2, naming the stage).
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
    check_budget(budget)
    if output is not None:
        check_target(output)  # before the derivation: a path it cannot write fails at once
    header = header_path(output) if lang == "c" and output is not None and not stats else None
    if header is not None:
        check_target(header)
    robot = load(spec, "codegen")
    overrides = parse_overrides(robot, set_ or [])
    wanted = [w.strip() for w in what.split(",")]
    if (free is not None or swivel) and wanted != ["ik"]:
        raise RobotspecError(f"{'--free' if free is not None else '--swivel'} goes with --what ik (the redundant arm's "
                             "inverse kinematics)")
    if free is not None and swivel:
        raise RobotspecError("--swivel gives the arm angle; --free holds a joint instead: use one")
    if robot.loops is not None:
        _codegen_closed(robot, overrides, lang, wanted, stats, output, header, prefix)
        return
    if wanted == ["ik"]:
        alternative = f"'robotspec ik {spec} --target ...' solves numerically, or a larger --budget"
        with Stages(robot, "codegen --what ik", budget, alternative) as stages:
            stages.stage("searching for the closed-form inverse kinematics")
            if free is not None or swivel:
                _codegen_redundant(robot, overrides, lang, output, header, prefix, parameters, stats, free, swivel)
            else:
                _codegen_ik(robot, overrides, lang, output, header, prefix, parameters, stats)
        return
    if "ik" in wanted:
        raise RobotspecError("--what ik is generated on its own (a module of its own, ik(T)): run "
                             f"'codegen --what ik' and 'codegen --what {','.join(w for w in wanted if w != 'ik')}' "
                             "separately")
    alternative = (f"numerically, 'robotspec fk {spec} --at Q', 'jacobian --at Q' and 'dynamics --at Q --qd QD "
                   "--qdd QDD' answer at a configuration; or generate a sub-chain's code with --tip LINK (a URDF), "
                   "fewer functions with --what, or a larger --budget")
    with Stages(robot, "codegen", budget, alternative) as stages:
        model = code_model(robot, parse_what(what), parameters or default_parameters(robot, overrides), overrides,
                           stage=stages.stage)
    if stats:
        emit(stats_text(model, fmt), output)
        return
    files = render(model, lang, os.path.basename(header) if header else None, prefix)
    emit_c(files, header, output)


def _ik_options(lang: str, parameters, stats) -> None:
    """Refuse what --what ik does not generate."""
    if lang not in ("numpy", "c"):
        raise RobotspecError(f"--what ik is generated for --lang numpy or c, not {lang}")
    if stats:
        raise RobotspecError("--stats counts the operations of fk, jacobian, M, C, g, tau; not of --what ik")
    if parameters == "argument":
        raise RobotspecError("--what ik bakes the parameters in (--parameters baked); give values with --set")


def _codegen_redundant(robot, overrides, lang: str, output, header, prefix, parameters, stats, free, swivel) -> None:
    """``codegen --what ik --free NAME[=VALUE]`` (robotspec.ik.held, robotspec.ik.held_code) or ``--swivel``
    (robotspec.ik.swivel_code): a 7-joint arm's inverse kinematics with the held value or the arm angle an argument."""
    from robotspec.compile.escape import c_identifier, c_include_name
    from robotspec.ik.solve import Solver
    _ik_options(lang, parameters, stats)
    joint, _, given = (free or "").partition("=")
    joint = joint.strip()
    if "," in given:
        raise RobotspecError(f"--free {free}: generated code bakes one value (NAME=VALUE), or takes it at run time (NAME)")
    solver = Solver(robot, overrides)
    prefix = c_identifier(robot.name) if prefix is None else prefix
    name = c_include_name(os.path.basename(header)) if header else None
    if swivel:
        from robotspec.ik import swivel_code
        srs = solver.swivel_arm()
        if lang == "numpy":
            emit(swivel_code.numpy_source(srs, robot.name, robot.coordinate_names), output)
        else:
            emit_c(swivel_code.c_files(srs, robot.name, robot.coordinate_names, prefix, name), header, output)
        return
    from robotspec.ik import held_code
    from robotspec.ik.held import held_six
    from robotspec.ik.target import numbers
    value = numbers(robot, solver.values, given, "--free", (1,))[0] if given.strip() else None
    six = held_six(solver, joint, value, overrides)
    if lang == "numpy":
        emit(held_code.numpy_source(six, robot.name, robot.coordinate_names), output)
        return
    emit_c(held_code.c_files(six, robot.name, robot.coordinate_names, prefix, name), header, output)


def _codegen_ik(robot, overrides, lang: str, output, header, prefix, parameters, stats) -> None:
    """``robotspec codegen --what ik``: the closed form as NumPy ik(T) or C PREFIX_ik (robotspec.ik.program), else the
    elimination (robotspec.ik.elimination_numpy, robotspec.ik.elimination_c)."""
    from robotspec.ik.program import c_source, numpy_source
    from robotspec.ik.solve import Solver
    _ik_options(lang, parameters, stats)
    solver = Solver(robot, overrides)
    if not solver.form.found and solver.method == "elimination" and lang == "numpy":
        from robotspec.ik.elimination_numpy import numpy_source as elimination_numpy
        emit(elimination_numpy(solver.elimination, robot.name), output)
        return
    if not solver.form.found and solver.method == "elimination":
        from robotspec.compile.escape import c_identifier, c_include_name
        from robotspec.ik.elimination_c import c_files
        name = c_include_name(os.path.basename(header)) if header else None
        files = c_files(solver.elimination, c_identifier(robot.name) if prefix is None else prefix, name)
        emit_c(files, header, output)
        return
    if not solver.form.found:
        from robotspec.render.ik import reason_text
        how = "solves numerically"
        raise RobotspecError(f"{robot.name}: no closed form found, because {reason_text(solver.form)}; "
                             f"`robotspec ik SPEC --target ...` {how}")
    if lang == "numpy":
        emit(numpy_source(solver.form, solver.exact.base, solver.exact.tool), output)
        return
    from robotspec.compile.escape import c_include_name
    name = c_include_name(os.path.basename(header)) if header else None
    files = c_source(solver.form, solver.exact.base, solver.exact.tool, prefix, name)
    emit_c(files, header, output)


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
    no_kernel_cache: Annotated[bool, typer.Option(
        "--no-kernel-cache", help="Neither load nor keep compiled kernels in ~/.cache/robotspec/kernels "
        "(as ROBOTSPEC_KERNEL_CACHE=off): compile into a private temporary directory.")] = False,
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
    from robotspec.spec.configuration import coordinate_limits, parse_overrides, parse_vector, substitution
    from robotspec.spec.loader_sections import check_finite
    from robotspec.sweep import home
    began = time.perf_counter()
    if no_kernel_cache:
        from robotspec.compile import kernel_cache
        kernel_cache.disable()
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
    robot = load(spec, "simulate")
    overrides = parse_overrides(robot, set_ or [])
    if robot.loops is not None:
        refused = [name for name, given in (("--pd", pd), ("--output", output), ("--csv", csv)) if given is not None]
        if refused or integrator != "rk4":
            raise RobotspecError(f"simulate of a closed chain: {', '.join(refused) or '--integrator ' + integrator} "
                                 "not available (it integrates its actuated coordinates by RK4, the torque zero "
                                 "or gravity); expected none of --pd, --output, --csv and --integrator rk4")
        _closed_simulate(robot, overrides, start, qd, duration, dt, torque, fmt, summary)
        return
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
    with SweepProgress(not quiet and sys.stderr.isatty()) as progress:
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
                evaluated = evaluate(robot, compile_kinematics(robot, values, model.key), configurations)
                recording.write_simulation(evaluated, result, progress=progress.stage(f"writing {output}", steps))
            written.append(output)
    start_name = start if start is not None else ("home" if "home" in robot.configurations else "zero")
    settings = RunSettings(start_name, q0, qd0, duration, tuple(written), time.perf_counter() - began)
    emit(render_simulation(robot, result, settings, fmt), summary)
