"""What the commands share: the options' types and parsers, reading SPEC, and writing the output.

:func:`load` reads a spec (or URDF, with the running command's --tip/--ignore-mimic from
:data:`URDF_OPTIONS`) and refuses a closed chain for the commands that do not answer for one;
:func:`emit` is the one place that writes output (terminal, pipe or -o FILE).
"""

from __future__ import annotations

import contextvars
import sys
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.text import Text

from robotspec.spec.errors import RobotspecError, SpecError


def _option_value(text, parse):
    """``parse(text)`` for an option given on the command line (a ValueError is typer's usage error,
    exit 2); the option's default, which is not text, as it is."""
    if not isinstance(text, str):
        return text
    try:
        return parse(text)
    except ValueError as exc:
        raise typer.BadParameter(str(exc)) from None


def parse_integer(text: str) -> int:
    """An integer option, decimal only (robotspec.spec.configuration.decimal_integer)."""
    from robotspec.spec.configuration import decimal_integer
    return _option_value(text, decimal_integer)


def parse_number(text: str) -> float:
    """A number option, finite and decimal (robotspec.spec.configuration.decimal_number)."""
    from robotspec.spec.configuration import decimal_number
    return _option_value(text, decimal_number)


def parse_seed(text: str) -> int:
    """--seed of sweep, regressor, identify and excite: a decimal integer that
    robotspec.spec.configuration.check_seed accepts (the library's one check)."""
    if not isinstance(text, str):  # the default value
        return text
    from robotspec.spec.configuration import check_seed
    return check_seed(parse_integer(text))


SpecArgument = Annotated[str, typer.Argument(help="The robot spec (YAML).", metavar="SPEC")]
FormatOption = Annotated[str, typer.Option("--format", "-f", help="text | latex | markdown | json.")]
OutputOption = Annotated[Optional[str], typer.Option("--output", "-o", help="Write to FILE instead of stdout.")]
AtOption = Annotated[Optional[str], typer.Option(
    "--at", help="Configuration: q1=0.3,q2=pi/4, a positional list, or a named configuration.")]
SetOption = Annotated[Optional[list[str]], typer.Option(
    "--set", help="Override a parameter's value: NAME=VALUE (repeatable).")]
AbbreviateOption = Annotated[bool, typer.Option(
    "--abbreviate/--no-abbreviate", help="Textbook abbreviations c1 = cos(q1), s23 = sin(q2 + q3).")]


def check_format(fmt: str) -> str:
    from robotspec.render.common import FORMATS
    if fmt not in FORMATS:
        raise RobotspecError(f"--format '{fmt}' is not known; expected one of {', '.join(FORMATS)}")
    return fmt


CLOSED_CHAIN_COMMANDS = ("validate", "info", "fk", "ik", "singular", "dynamics", "simulate", "convert", "codegen",
                         "regressor", "identify", "excite")
"""The commands that answer for a spec with loops; the others refuse it, located at its 'loops' key."""
TipOption = Annotated[Optional[str], typer.Option(
    "--tip", help="A URDF's end-effector link (default: the leaf of the longest chain, a gripper's mimic-coupled "
    "joints left out; info says which and why).")]
IgnoreMimicOption = Annotated[bool, typer.Option(
    "--ignore-mimic", help="A URDF's mimic of a joint that does not exist: read the joint as an independent one "
    "(with a warning) instead of refusing the file.")]
URDF_OPTIONS: contextvars.ContextVar = contextvars.ContextVar("urdf_options", default=(None, False))
"""(--tip, --ignore-mimic) of the running command, for :func:`load` (set by :func:`_reading_urdf`)."""


def load(path: str, command: str):
    from robotspec.spec.loader import load_spec
    tip, ignore_mimic = URDF_OPTIONS.get()
    spec = load_spec(path, tip, ignore_mimic)
    for warning in spec.warnings:
        print(str(warning), file=sys.stderr)
    if spec.loops is not None:
        if command not in CLOSED_CHAIN_COMMANDS:
            from robotspec.spec.loops import located
            raise SpecError([located(spec.path, spec.loops.place, f"{command}: not available for a closed chain "
                                     f"(the spec has loops); expected one of "
                                     f"{', '.join(CLOSED_CHAIN_COMMANDS)}")])
    return spec


def closed_structure(robot, overrides, gamma: bool = False):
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


def emit_c(files: dict, header, output) -> None:
    """Generated C ({"source": ..., "header": ... when --header was given}): the source and its header
    together (:func:`emit_files`), or the source alone to ``output``."""
    if "header" in files:
        emit_files({header: files["header"], output: files["source"]})
    else:
        emit(files["source"], output)


ExactOption = Annotated[bool, typer.Option(
    "--exact", help="With --at: exact numbers (radicals, pi) and the symbolic route, not decimals.")]


def numeric_question(robot, values, at_values, dynamics: bool = False) -> bool:
    """True when the configuration and every parameter it needs have numbers: a numeric question."""
    from robotspec.compile.pointwise import known_values
    return known_values(robot, {k: v for k, v in values.items() if k not in set(robot.coordinates)},
                        at_values, dynamics) is not None


PointOption = Annotated[str, typer.Option(
    "--point", help="Reference point: wrist (a spherical wrist's centre), end_effector, or a link's name.")]
NumericOption = Annotated[bool, typer.Option("--numeric", help="Substitute the spec's parameter values.")]


BudgetOption = Annotated[float, typer.Option(
    "--budget", help="Stop the symbolic derivation after this many seconds of CPU time, naming the numeric "
    "alternative (0: no limit).")]
DEFAULT_BUDGET = 60.0   # singular, dynamics: a user waiting at a terminal
DERIVE_BUDGET = 600.0   # derive, check: every result of the spec, in CI


def check_budget(budget: float) -> float:
    import math
    if not math.isfinite(budget) or budget < 0:
        raise RobotspecError(f"--budget {budget:g} is not a number of seconds >= 0")
    return budget
