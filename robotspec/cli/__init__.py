"""The ``robotspec`` command: thin typer commands over the library.

Commands only parse options and call the library; :func:`main` maps every
RobotspecError to ``FILE:LINE:COL: message`` lines on stderr and exit status 2,
and :func:`robotspec.cli.common.emit` is the one place that writes output
(terminal, pipe or -o FILE). The commands live in the modules of their job
(kinematics, dynamics, identification, files) and are registered here, in the
order ``--help`` lists them.
"""

from __future__ import annotations

import functools
import inspect
import os
import sys
from typing import Annotated, Optional

import typer

from robotspec import __version__
from robotspec.cli import dynamics, files, identification, kinematics
from robotspec.cli.common import URDF_OPTIONS, IgnoreMimicOption, TipOption
from robotspec.spec.errors import RobotspecError, SpecError, printable
from robotspec.spec.output import check_target

app = typer.Typer(
    name="robotspec",
    help="Kinematics and dynamics of a robot described in YAML (DH rows, masses, inertias).",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,  # help texts are plain: [v; omega] is text, not rich markup
)


for _callback in (kinematics.fk, kinematics.jacobian, kinematics.singular, dynamics.dynamics, kinematics.validate,
                 kinematics.info, dynamics.codegen, files.derive, files.diff, files.check, files.sweep,
                 dynamics.simulate, files.convert, identification.regressor, identification.identify,
                 identification.excite, kinematics.ik):
    app.command()(_callback)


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
    a URDF SPEC and reach :func:`robotspec.cli.common.load` through :data:`robotspec.cli.common.URDF_OPTIONS`,
    so no command handles them."""
    signature = inspect.signature(callback, eval_str=True)

    @functools.wraps(callback)
    def command(*args, tip=None, ignore_mimic=False, **kwargs):
        token = URDF_OPTIONS.set((tip, ignore_mimic))
        try:
            return callback(*args, **kwargs)
        finally:
            URDF_OPTIONS.reset(token)

    added = [inspect.Parameter("tip", inspect.Parameter.KEYWORD_ONLY, default=None, annotation=TipOption),
             inspect.Parameter("ignore_mimic", inspect.Parameter.KEYWORD_ONLY, default=False,
                               annotation=IgnoreMimicOption)]
    command.__signature__ = signature.replace(parameters=[*signature.parameters.values(), *added])
    command.__annotations__ = {**callback.__annotations__, "tip": TipOption, "ignore_mimic": IgnoreMimicOption}
    return command


FILE_OPTIONS = ("output", "summary")
"""The parameters naming a file a command writes (``derive``'s ``--output`` is a directory, checked by derive)."""


def _checking_targets(callback):
    """The command ``callback`` with each file it is asked to write checked before any work
    (robotspec.spec.output.check_target: a link, a directory, a FIFO or a missing folder is refused at
    once, not after a derivation or a simulation; the write checks again)."""
    @functools.wraps(callback)
    def command(*args, **kwargs):
        for name in FILE_OPTIONS:
            if kwargs.get(name) is not None:
                check_target(kwargs[name])
        return callback(*args, **kwargs)
    return command


for _command in app.registered_commands:   # every command registered above
    parameters = inspect.signature(_command.callback).parameters
    if _command.callback is not files.derive and any(name in parameters for name in FILE_OPTIONS):
        _command.callback = _checking_targets(_command.callback)
    if "spec" in parameters:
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
