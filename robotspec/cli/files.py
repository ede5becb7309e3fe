"""Commands on files: derive, diff and check (derived results in CI), sweep (a rerun recording) and convert (URDF)."""

from __future__ import annotations

import os
import sys
from typing import Annotated, Optional

import typer

from robotspec.cli.common import (
    DERIVE_BUDGET, AtOption, BudgetOption, FormatOption, IgnoreMimicOption, OutputOption, SetOption, SpecArgument,
    check_budget, check_format, emit, load, parse_integer, parse_seed)
from robotspec.cli.progress import Stages, SweepProgress
from robotspec.spec.errors import RobotspecError


def derive(spec: SpecArgument,
           output: Annotated[str, typer.Option("--output", "-o", help="Directory to write into.")] = "derived",
           budget: BudgetOption = DERIVE_BUDGET) -> None:
    """Write every derived result (JSON + Markdown, with a header) to DIR, ready to commit."""
    from robotspec.ci.derive import write_derived
    robot = load(spec, "derive")
    with Stages(robot, "derive", check_budget(budget), _DERIVE_ALTERNATIVE) as stages:
        stages.stage("deriving fk, the Jacobian, the singularities and the dynamics")
        paths = write_derived(robot, output)
    for path in paths:
        print(path)


_DERIVE_ALTERNATIVE = ("the numeric commands answer at a configuration instead (fk, jacobian --measures, "
                       "dynamics with --at)")


def diff(old: Annotated[str, typer.Argument(help="Old derived file or directory.")],
         new: Annotated[str, typer.Argument(help="New derived file or directory.")],
         fmt: FormatOption = "text", output: OutputOption = None) -> None:
    """Compare derived equations semantically. Exit 0 same, 1 different, 2 error."""
    from robotspec.ci.compare import diff_paths
    check_format(fmt)
    _report_diff(diff_paths(old, new), fmt, output)


def check(spec: SpecArgument,
          against: Annotated[str, typer.Option("--against", help="Directory of committed derivations.")],
          fmt: FormatOption = "text", output: OutputOption = None, budget: BudgetOption = DERIVE_BUDGET) -> None:
    """Re-derive SPEC and diff it against committed files. Exit 0 same, 1 stale, 2 error."""
    from robotspec.ci.derive import check_against
    check_format(fmt)
    robot = load(spec, "check")
    with Stages(robot, "check", check_budget(budget), _DERIVE_ALTERNATIVE) as stages:
        stages.stage("re-deriving fk, the Jacobian, the singularities and the dynamics")
        result = check_against(robot, against)
    _report_diff(result, fmt, output)


def _report_diff(result, fmt: str, output: Optional[str]) -> None:
    from robotspec.render.common import render_diff
    emit(render_diff(result, fmt), output)
    raise typer.Exit(0 if result.same else 1)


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


def sweep(
    spec: SpecArgument,
    joint: Annotated[Optional[str], typer.Option("--joint", help="Sweep this coordinate (e.g. q2).")] = None,
    start: Annotated[Optional[str], typer.Option(
        "--from", help="First value of --joint (default: its lower limit, or -pi).")] = None,
    stop: Annotated[Optional[str], typer.Option(
        "--to", help="Last value of --joint (default: its upper limit, or pi).")] = None,
    path: Annotated[Optional[str], typer.Option(
        "--path", help="A straight joint-space path through named configurations: home,ready.")] = None,
    samples: Annotated[Optional[int], typer.Option("--samples", parser=parse_integer, help="N random configurations within the limits.")] = None,
    line: Annotated[Optional[str], typer.Option(
        "--line", help="A straight task-space line between the poses of two named configurations A,B, solved by ik "
        "on one branch (with --line-from-pose or --line-to-pose: the configuration of the other end).")] = None,
    line_from: Annotated[Optional[str], typer.Option(
        "--line-from-pose", help="Start the line at this pose: a 4 x 4 matrix as JSON (as ik --target), or "
        "X,Y,Z or X,Y,Z,R,P,Y (as ik --xyz, --rpy).")] = None,
    line_to: Annotated[Optional[str], typer.Option(
        "--line-to-pose", help="End the line at this pose (written as --line-from-pose).")] = None,
    seed: Annotated[int, typer.Option("--seed", parser=parse_seed, help="Seed of --samples.")] = 0,
    steps: Annotated[Optional[int], typer.Option(
        "--steps", parser=parse_integer, help="Steps of --joint or --path, both ends included (default: 101).")] = None,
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
    robot = load(spec, "sweep")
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
            SweepProgress(not quiet and sys.stderr.isatty()) as progress:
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
        from robotspec.spec.urdf import load_document, read_urdf_file, urdf_document
        from robotspec.spec.urdf_loops import sidecar_of
        robot = read_urdf_file(source, ignore_mimic)
        for warning in robot.warnings:
            print(str(warning), file=sys.stderr)
        if dh is None:
            document = urdf_document(robot, tip)     # with the loops of the sidecar beside it
            load_document(document, source)     # what is written loads
        elif sidecar_of(source) is not None:
            raise RobotspecError(f"--dh {dh}: {source} is a closed chain's spanning tree ({sidecar_of(source)} holds "
                                 "its loop joints); a closed chain converts to the general-joint spec (leave out --dh)")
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
        robot = load(source, "convert")
        overrides = parse_overrides(robot, set_ or [])
        text = write_urdf(robot, overrides)
        if robot.loops is not None:
            from robotspec.convert.loops_sidecar import loops_sidecar, sidecar_path
            if output is None:
                raise RobotspecError(f"{source}: a closed chain is written as a URDF (its spanning tree) and a "
                                     "sidecar with its loop joints (URDF holds only trees); expected -o NAME.urdf")
            sidecar = sidecar_path(output)
            emit(loops_sidecar(robot, os.path.basename(output), overrides), sidecar)
            print(f"robotspec: note: URDF holds only trees: {output} is the spanning tree of {robot.name}, its "
                  f"{len(robot.loops.joints)} loop joints are in {sidecar}", file=sys.stderr)
        emit(text, output)
    if output is not None:
        print(f"wrote {output}", file=sys.stderr)
