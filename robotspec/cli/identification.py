"""Commands of identification: regressor, identify and excite."""

from __future__ import annotations

import sys
from typing import Annotated, Optional

import typer

from robotspec.cli.common import (
    URDF_OPTIONS, AbbreviateOption, AtOption, FormatOption, NumericOption, OutputOption, SetOption, SpecArgument,
    check_format, emit, load, parse_integer, parse_number, parse_seed)
from robotspec.identify.blas import single_thread
from robotspec.spec.errors import RobotspecError


RigidOption = Annotated[bool, typer.Option(
    "--rigid", help="The links' inertial parameters only: leave out motor inertia and friction.")]
SeedOption = Annotated[int, typer.Option("--seed", parser=parse_seed, help="Seed of the random samples and searches.")]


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
    check_format(fmt)
    robot = load(spec, "regressor")
    if robot.loops is not None:
        _closed_regressor(robot, set_, at, qd, qdd, rigid, seed, fmt, output)
        return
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


def _closed_regressor(robot, set_, at, qd, qdd, rigid, seed, fmt, output) -> None:
    """regressor of a closed chain: Y_a = S^T Y_tree (robotspec.identify.closed) on the numeric route, its base
    parameters sampled in the assembly mode of robotspec.loops.dynamics.mode_start; with --at (actuated values)
    Y_a and Yb_a at the assembly of that mode nearest the start, --qd and --qdd the actuated rates."""
    import numpy as np
    from robotspec.cli.closed_identification import closed_identification
    from robotspec.loops.assembly import wrapped
    from robotspec.loops.dynamics import loop_rates
    from robotspec.loops.kinematics import closed_fk, parse_actuated
    from robotspec.render.identification import View, render_regressor
    from robotspec.spec.configuration import parse_overrides
    overrides = parse_overrides(robot, set_ or [])
    closed = closed_identification(robot, overrides, rigid, seed)
    structure, mode_name, start, result = closed.structure, closed.mode, closed.start, closed.result
    view = View(overrides=overrides, mode=mode_name)
    if at is not None:
        modes = closed_fk(structure, parse_actuated(robot, at, structure.values)).modes
        if not modes:
            raise RobotspecError(f"--at {at}: the loops do not close there (outside the workspace)")
        q = min(modes, key=lambda m: float(np.max(np.abs(wrapped(structure.kernel, m.q - start))))).q
        m = len(robot.loops.actuated)
        qd_a = parse_actuated(robot, qd, structure.values, "--qd") if qd is not None else np.zeros(m)
        qdd_a = parse_actuated(robot, qdd, structure.values, "--qdd") if qdd is not None else np.zeros(m)
        S, _, qd_full, s = loop_rates(structure, q, qd_a)
        qdd_full = S @ qdd_a + s
        numbers = {name: x[0] for name, x in result.at(np.concatenate([q, qd_full, qdd_full])[None, :], S[None]).items()}
        coordinates = robot.coordinates
        view = View(at=dict(zip(coordinates, q.tolist())), qd=dict(zip(coordinates, qd_full.tolist())),
                    qdd=dict(zip(coordinates, qdd_full.tolist())), values=structure.values, overrides=overrides,
                    numbers=numbers, mode=mode_name)
    emit(render_regressor(result, fmt, view), output)


@single_thread()
def identify(spec: SpecArgument,
             data: Annotated[list[str], typer.Argument(
                 help="Samples: CSV files (columns q1, q1_dot, q1_ddot, tau_q1, ...) or directories of them, stacked.",
                 metavar="DATA...")],
             method: Annotated[str, typer.Option(
                 "--method", help="wls (weighted, Gautier) | ols | irls (Huber, per-joint MAD scale) | iv (IDIM-IV: "
                                  "instruments from simulating the estimate; needs a time column t) | physical "
                                  "(every link's pseudo-inertia PSD, an SDP).")] = "wls",
             compare: Annotated[bool, typer.Option("--compare", help="Every method on the same data, a table.")] = False,
             per_file: Annotated[bool, typer.Option(
                 "--per-file", help="Fit each file alone; flag files more than 3 sigma from the pooled fit.")] = False,
             jobs: Annotated[int, typer.Option("--jobs", parser=parse_integer, help="With --per-file: processes reading the files.")] = 1,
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
    from robotspec.identify.identification import accumulate_files, data_passes
    from robotspec.render import identification as view
    check_format(fmt)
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
    robot = load(spec, "identify")
    if robot.loops is not None and per_file and jobs > 1:
        raise RobotspecError("--jobs: a closed chain's files are read in this process (give --jobs 1)")
    overrides, result, values = _identification(robot, set_, numeric, rigid, seed)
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
    passes = data_passes(result, files, values)
    if compare:
        emit(view.render_compare(result, methods.compare(result, accumulator, values, bounds, label, passes), fmt),
             output)
        return
    identified = methods.fit(result, accumulator, values, method, bounds, label, passes)
    for warning in identified.warnings(result):
        print(f"robotspec: warning: {warning}", file=sys.stderr)
    if record is not None:
        from robotspec.identify.identification import predictions
        from robotspec.record import RecordingFile
        measured, predicted, time = predictions(result, files, values, identified.fit.estimate)
        with RecordingFile(record) as recording:
            recording.write_fit(robot, identified.fit, measured, predicted, time, result.equation_names)
    if spec_out is not None:
        from robotspec.render.identified_spec import identified_spec
        from robotspec.spec.loader import spec_text
        emit(identified_spec(spec_text(robot, *URDF_OPTIONS.get()), robot, result, identified, label), spec_out)
        print(f"wrote {spec_out}", file=sys.stderr)
        output = None
    emit(view.render_identify(result, identified, fmt), output)


def _identification(robot, set_, numeric, rigid, seed):
    """(overrides, the regression, the parameters' numbers) of a tree (:func:`_regression`) or a closed chain
    (robotspec.cli.closed_identification: its numeric regression in the assembly mode of its start)."""
    if robot.loops is None:
        overrides, result = _regression(robot, set_, numeric, rigid, seed)
        return overrides, result, _numeric_values(robot, overrides)
    from robotspec.cli.closed_identification import closed_identification
    from robotspec.spec.configuration import parse_overrides
    overrides = parse_overrides(robot, set_ or [])
    closed = closed_identification(robot, overrides, rigid, seed)
    return overrides, closed.result, closed.structure.values


def _per_file_accumulators(spec, set_, numeric, rigid, seed, files, jobs, result, values):
    """Each file's accumulator, in ``jobs`` processes (each derives the regressor once) or here."""
    from robotspec.identify.identification import accumulate_files
    if jobs == 1 or len(files) == 1:
        return [accumulate_files(result, [path], values) for path in files]
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(max_workers=min(jobs, len(files))) as pool:
        return list(pool.map(_accumulate_in_worker, [(spec, set_, numeric, rigid, seed, path) for path in files]))


@single_thread()
def _accumulate_in_worker(arguments):
    from robotspec.identify.identification import accumulate_files
    spec, set_, numeric, rigid, seed, path = arguments
    from robotspec.spec.loader import load_spec
    robot = load_spec(spec)
    overrides, result = _regression(robot, set_, numeric, rigid, seed)
    return accumulate_files(result, [path], _numeric_values(robot, overrides))


def excite(spec: SpecArgument,
           output: Annotated[str, typer.Option("--output", "-o", help="The trajectory CSV to write.")],
           period: Annotated[float, typer.Option("--period", parser=parse_number, help="Period T of the trajectory, s.")] = 10.0,
           harmonics: Annotated[int, typer.Option("--harmonics", parser=parse_integer, help="Harmonics L of the Fourier series.")] = 5,
           samples: Annotated[int, typer.Option("--samples", parser=parse_integer, help="Samples over one period.")] = 100,
           qd_max: Annotated[float, typer.Option(
               "--qd-max", parser=parse_number, help="Velocity limit of every joint (rad/s or m/s); a link's velocity_limit where lower.")] = 1.0,
           qdd_max: Annotated[float, typer.Option(
               "--qdd-max", parser=parse_number, help="Acceleration limit of every joint (rad/s^2 or m/s^2).")] = 2.0,
           iterations: Annotated[int, typer.Option("--iterations", parser=parse_integer, help="Steps of the descent.")] = 80,
           simulate: Annotated[bool, typer.Option(
               "--simulate", help="Fill tau from the spec's own parameter values.")] = False,
           noise: Annotated[float, typer.Option("--noise", parser=parse_number, help="With --simulate: Gaussian noise sigma on tau.")] = 0.0,
           set_: SetOption = None, numeric: NumericOption = False, rigid: RigidOption = False,
           seed: SeedOption = 0, fmt: FormatOption = "text", summary: Annotated[Optional[str], typer.Option(
               "--summary", help="Write the summary to FILE instead of stdout.")] = None) -> None:
    """Write an exciting trajectory (Swevers' Fourier series within the joint limits) as DATA.csv for identify.

    Reports the stacked base regressor's condition number beside a random trajectory's.
    """
    from robotspec.identify.excitation import excite as optimize, joint_limits, simulate as torques, write_csv
    from robotspec.render.identification import render_excite
    check_format(fmt)
    if noise < 0:
        raise RobotspecError("--noise must be >= 0")
    if noise > 0 and not simulate:
        raise RobotspecError("--noise applies to --simulate")
    robot = load(spec, "excite")
    if robot.loops is not None:
        _closed_excite(robot, output, period, harmonics, samples, qd_max, qdd_max, iterations, simulate, noise,
                       set_, rigid, seed, fmt, summary)
        return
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


def _closed_excite(robot, output, period, harmonics, samples, qd_max, qdd_max, iterations, simulate, noise, set_,
                   rigid, seed, fmt, summary) -> None:
    """excite of a closed chain (robotspec.cli.closed_identification): the series in the actuated coordinates
    about the assembly mode's start, every coordinate written, tau of the actuated ones from the closed chain's
    inverse dynamics with --simulate."""
    from robotspec.cli.closed_identification import actuated_path, closed_identification, closed_torques, excite_limits
    from robotspec.identify.excitation import excite as optimize, simulate as torques, write_csv
    from robotspec.render.identification import render_excite
    from robotspec.spec.configuration import parse_overrides
    closed = closed_identification(robot, parse_overrides(robot, set_ or []), rigid, seed)
    values = closed.structure.values
    excitation = optimize(closed.result, values, excite_limits(closed, values, qd_max, qdd_max), period, harmonics,
                          samples, iterations=iterations, seed=seed, path=actuated_path(closed))
    trajectory = excitation.optimized
    tau = torques(closed.result, values, trajectory.rows(), noise, seed, closed_torques(closed)) if simulate else None
    write_csv(output, robot, trajectory, tau, list(closed.result.equation_names))
    emit(render_excite(closed.result, excitation, fmt, output, closed.mode), summary)
