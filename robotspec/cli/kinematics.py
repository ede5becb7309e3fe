"""Commands on the kinematics: fk, jacobian, singular, validate, info and ik."""

from __future__ import annotations

from typing import Annotated, Optional

import typer

from robotspec.cli.common import (
    DEFAULT_BUDGET, AbbreviateOption, AtOption, BudgetOption, ExactOption, FormatOption, NumericOption,
    OutputOption, PointOption, SetOption, SpecArgument, check_budget, check_format, closed_structure, emit, load,
    numeric_question)
from robotspec.cli.progress import Stages
from robotspec.spec.errors import RobotspecError


def fk(spec: SpecArgument, at: AtOption = None, set_: SetOption = None, fmt: FormatOption = "text",
       output: OutputOption = None, abbreviate: AbbreviateOption = True, exact: ExactOption = False,
       budget: BudgetOption = DEFAULT_BUDGET) -> None:
    """Forward kinematics: every H_{i-1}^i, the product H_0^n, P_0 and R_0^n.

    With --at the parameters' values are used too, giving numbers: computed numerically
    when every value is known, printed as decimals (--exact: exact, by the symbolic route).
    """
    from robotspec.spec.configuration import parse_overrides, parse_vector, substitution
    from robotspec.render.common import render_fk
    check_format(fmt)
    robot = load(spec, "fk")
    overrides = parse_overrides(robot, set_ or [])
    if robot.loops is not None:
        from robotspec.loops.kinematics import closed_fk, parse_actuated
        from robotspec.render.loops import render_closed_kinematics
        if at is None:
            raise RobotspecError("fk of a closed chain needs --at (the actuated coordinates' values)")
        structure = closed_structure(robot, overrides)
        emit(render_closed_kinematics(closed_fk(structure, parse_actuated(robot, at, structure.values)), fmt), output)
        return
    values = substitution(robot, overrides)
    at_values = None
    if at is not None:
        at_values = parse_vector(robot, at, overrides=overrides)
        values = {**substitution(robot, overrides, numeric=True), **at_values}
    if at_values is not None and not exact and numeric_question(robot, values, at_values):
        from robotspec.compile.pointwise import forward_kinematics_at
        result = forward_kinematics_at(robot, values, at_values)
    else:
        from robotspec.kinematics.forward import forward_kinematics
        alternative = f"numerically, 'robotspec fk {spec} --at Q' gives every transform at a configuration"
        with Stages(robot, "fk", check_budget(budget), alternative) as stages:
            stages.stage("multiplying the link transforms")
            result = forward_kinematics(robot, values)
        if at_values is not None and not exact and fmt != "json":
            from robotspec.render.numbers import decimal_fk
            result = decimal_fk(result)
    emit(render_fk(result, fmt, at_values, overrides, abbreviate), output)


def jacobian(spec: SpecArgument, at: AtOption = None, point: PointOption = "end_effector", set_: SetOption = None,
             numeric: NumericOption = False,
             with_measures: Annotated[bool, typer.Option(
                 "--measures", help="Add Yoshikawa manipulability, condition number and smallest singular value "
                 "on the task rows (needs --at).")] = False,
             fmt: FormatOption = "text", output: OutputOption = None, abbreviate: AbbreviateOption = True,
             exact: ExactOption = False, budget: BudgetOption = DEFAULT_BUDGET) -> None:
    """The geometric Jacobian [v; omega] in the world frame, columns in coordinate order.

    With --at the parameters' values are used too, giving numbers: computed numerically
    when every value is known, printed as decimals (--exact: exact, by the symbolic route).
    """
    from robotspec.spec.configuration import parse_overrides, parse_vector, substitution
    from robotspec.singular.jacobian import jacobian_measures, numeric_point_jacobian, point_jacobian
    from robotspec.render.singular import render_jacobian
    check_format(fmt)
    robot = load(spec, "jacobian")
    overrides = parse_overrides(robot, set_ or [])
    at_values = parse_vector(robot, at, overrides=overrides) if at is not None else None
    if with_measures and at_values is None:
        raise RobotspecError("--measures needs a configuration: give --at")
    values = substitution(robot, overrides, numeric=numeric or at_values is not None)
    if at_values is not None and not exact and numeric_question(robot, values, at_values):
        result = numeric_point_jacobian(robot, point, values, at_values, overrides)
    else:
        alternative = (f"numerically, 'robotspec jacobian {spec} --at Q --measures' gives J and its conditioning "
                       "at a configuration")
        with Stages(robot, "jacobian", check_budget(budget), alternative) as stages:
            stages.stage("differentiating the forward kinematics")
            result = point_jacobian(robot, point, values, at_values, overrides)
        if at_values is not None and not exact and fmt != "json":
            from robotspec.render.numbers import decimal_jacobian
            result = decimal_jacobian(result)
    conditioning = jacobian_measures(robot, point, values, at_values) if with_measures else None
    emit(render_jacobian(result, fmt, conditioning, abbreviate), output)


def singular(spec: SpecArgument, set_: SetOption = None, numeric: NumericOption = False, fmt: FormatOption = "text",
             output: OutputOption = None, abbreviate: AbbreviateOption = True,
             budget: BudgetOption = DEFAULT_BUDGET) -> None:
    """Where the Jacobian loses rank: spherical wrist, decoupling, factored determinant,
    each condition solved, named and verified numerically."""
    from robotspec.spec.configuration import parse_overrides
    from robotspec.render.singular import render_singular
    from robotspec.singular.analysis import singularities
    check_format(fmt)
    check_budget(budget)
    robot = load(spec, "singular")
    overrides = parse_overrides(robot, set_ or [])
    alternative = (f"numerically, 'robotspec jacobian {spec} --at Q --measures' gives the smallest singular value "
                   f"at a configuration Q and 'robotspec sweep {spec}' plots it along a motion")
    if robot.loops is not None:
        from robotspec.loops.singular import closed_singularities
        from robotspec.render.loops import render_closed_singular
        closed_alternative = (f"numerically, 'robotspec fk {spec} --at Q_A' gives det J_p of every assembly mode at "
                              "the actuated values Q_A (zero at a direct singularity) and 'robotspec dynamics' "
                              "refuses a configuration where J_p is singular")
        with Stages(robot, "singular", budget, closed_alternative) as stages:
            stages.stage("checking the loops (closure, mobility)")
            result = closed_singularities(closed_structure(robot, overrides), stages.stage)
        emit(render_closed_singular(result, fmt), output)
        return
    with Stages(robot, "singular", budget, alternative) as stages:
        result = singularities(robot, overrides, numeric, stages.stage)
    emit(render_singular(result, fmt, abbreviate), output)


def validate(spec: SpecArgument) -> None:
    """Check a spec: 'SPEC: ok (NAME: N links, ... DH, W warnings)', or every error as FILE:LINE:COL: message
    (exit 2)."""
    robot = load(spec, "validate")
    if robot.loops is not None:
        from robotspec.render.loops import validate_line
        print(validate_line(spec, closed_structure(robot, {})))
        return
    general = sum(link.origin is not None for link in robot.links)
    kinds = [f"{robot.convention} DH"] if general < len(robot.links) else []
    kinds += ["general joints"] if general else []
    print(f"{spec}: ok ({robot.name}: {len(robot.links)} links, {' and '.join(kinds)}, "
          f"{len(robot.warnings)} warning{'s' if len(robot.warnings) != 1 else ''})")


def info(spec: SpecArgument, fmt: FormatOption = "text", output: OutputOption = None) -> None:
    """The DH table as the textbook prints it, parameters, coordinates, joint types."""
    from robotspec.render.common import render_info
    check_format(fmt)
    emit(render_info(load(spec, "info"), fmt), output)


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
           "(written like --at).")] = None,
       swivel: Annotated[Optional[str], typer.Option(
           "--swivel", help="An SRS arm (7 joints, spherical shoulder and wrist): every solution at these arm "
           "angles PSI[,PSI...] (rad).")] = None) -> None:
    """Inverse kinematics: the closed form (each joint's formula, branches, order, degenerate poses),
    or with a target every solution with its branch, fk residual and joint-limit flag."""
    from robotspec.spec.configuration import parse_overrides, parse_vector, substitution
    from robotspec.render.ik import render_ik
    check_format(fmt)
    robot = load(spec, "ik")
    overrides = parse_overrides(robot, set_ or [])
    given = [name for name, value in (("--target", target), ("--target-of", target_of), ("--xyz", xyz))
             if value is not None]
    if len(given) > 1:
        raise RobotspecError(f"{' and '.join(given)} each give a target; use one")
    if rpy is not None and xyz is None:
        raise RobotspecError("--rpy needs --xyz (the position of the target)")
    if swivel is not None and (free is not None or near is not None or samples is not None):
        raise RobotspecError("--swivel gives the arm angle; --free, --samples and --near hold a joint instead: use one")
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
        if swivel is not None:
            result = _swivel(robot, solver, values, pose, swivel)
        elif free is None and near is None and samples is None:
            result = solver.solve(pose)
        else:
            result = _redundant(robot, solver, values, pose, free, samples, near)
        emit(render_ik(solver.form, fmt, result, abbreviate, "the spec's values", solver.general, solver.geometry),
             output)
        return
    if free is not None or near is not None or samples is not None or swivel is not None:
        raise RobotspecError("--free, --samples, --near and --swivel go with a target (--target, --target-of or --xyz)")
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
    general, geometry, reach, srs = None, (), None, None
    if not form.found and len(form.task) == 6:
        from robotspec.ik.methods import general_for, srs_for
        general, geometry = general_for(robot, overrides)
        srs = srs_for(robot, overrides)
    if len(form.task) == 5 and robot.n == 5:
        from robotspec.ik.methods import reach_for
        reach = reach_for(robot, overrides)
    emit(render_ik(form, fmt, None, abbreviate, settings, general, geometry, reach, srs is not None), output)


MAX_FREE_SAMPLES = 1000


def _swivel(robot, solver, values, pose, text):
    """``ik --swivel PSI[,...]``: an SRS arm's solutions at each arm angle."""
    from robotspec.ik.target import numbers
    solver.swivel_arm()
    parts = [p for p in text.split(",") if p.strip()]
    if not parts or len(parts) > MAX_FREE_SAMPLES:
        raise RobotspecError(f"--swivel {text}: give 1 to {MAX_FREE_SAMPLES} values")
    return solver.solve_swivel(pose, numbers(robot, values, text, "--swivel", (len(parts),)))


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


def _closed_ik(robot, overrides, target, target_of, xyz, rpy, fmt, output) -> None:
    """ik of a closed chain: the actuated (and passive) coordinates of every working mode found for a pose."""
    from robotspec.ik.target import matrix_pose, numbers, xyz_rpy_pose
    from robotspec.loops.kinematics import closed_fk, closed_ik, parse_actuated
    from robotspec.render.loops import render_closed_kinematics
    structure = closed_structure(robot, overrides)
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
