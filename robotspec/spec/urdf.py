"""URDF (XML) -> the same :class:`~robotspec.spec.model.RobotSpec` the YAML loader builds.

The modules, in the order a URDF passes through them:

- :mod:`robotspec.spec.urdf_xml`: the XML, streamed and bounded, with DTDs,
  entities and external references refused and xacro markup judged by where
  it stands;
- :mod:`robotspec.spec.urdf_reader`: the elements validated into a
  :class:`~robotspec.spec.urdf_model.UrdfRobot` (:mod:`robotspec.spec.urdf_model`);
- :mod:`robotspec.spec.urdf_document`: the robot as spec YAML text, each line
  with its URDF source (the text ``robotspec convert`` writes);
- :mod:`robotspec.spec.urdf_loops`: the loops of a closed chain, from the
  sidecar NAME.loops.yaml beside NAME.urdf, appended to that text;
- here, :func:`loads_urdf`: that text loaded by the YAML loader, every problem
  it finds reported at the URDF's element (or the sidecar's line).
"""

from __future__ import annotations

import os
from dataclasses import replace

from robotspec.spec.decimals import number_text
from robotspec.spec.errors import Diagnostic, Location, SpecError
from robotspec.spec.transforms import rpy_from_rotation
from robotspec.spec.urdf_document import SpecDocument, identifier, spec_document, welded
from robotspec.spec.urdf_loops import sidecar_of, with_sidecar
from robotspec.spec.urdf_model import UrdfRobot
from robotspec.spec.urdf_reader import read_urdf, read_urdf_file
from robotspec.spec.urdf_xml import printable
from robotspec.spec.yaml_spec import loads_spec

__all__ = ["SpecDocument", "UrdfRobot", "identifier", "load_document", "load_urdf", "loads_urdf", "number_text",
           "printable", "read_urdf", "read_urdf_file", "rpy_from_rotation", "spec_document", "urdf_document", "welded"]


def load_document(document: SpecDocument, path: str):
    """The RobotSpec of a URDF's spec ``document``, every problem the YAML loader finds reported at the
    URDF's element (not at the intermediate YAML's line); the document's notes are kept on the spec as
    ``conversion`` (info prints them) and as warnings (every command prints them on stderr)."""
    def source_of(line: int):
        return document.source_lines[min(max(line, 1), len(document.source_lines)) - 1]

    def relocate(diagnostic: Diagnostic) -> Diagnostic:
        source = source_of(diagnostic.line)
        if isinstance(source, Location):
            return replace(diagnostic, path=source.path or path, line=source.line, col=source.col,
                           message=f"{source.element}: {diagnostic.message}" if source.element else diagnostic.message)
        return replace(diagnostic, path=path, line=source, col=1)

    try:
        spec = loads_spec(document.text, path, generated=True)
    except SpecError as exc:
        raise SpecError([relocate(d) for d in exc.diagnostics]) from None
    notes = tuple(Diagnostic(path, 1, 1, note, "warning") for note in document.notes)
    spec = replace(spec, warnings=notes + tuple(relocate(w) for w in spec.warnings), conversion=document.notes)
    return spec if spec.loops is None else replace(spec, loops=_relocated_loops(spec.loops, source_of))


def _relocated_loops(loops, source_of):
    """The loops' places (the loop checks' errors, robotspec.loops.check) moved to their sources (a sidecar's)."""
    def place(at):
        source = source_of(at.line)
        return replace(at, line=source.line, col=source.col, path=source.path) if isinstance(source, Location) else at
    return replace(loops, place=place(loops.place), actuated_place=place(loops.actuated_place),
                   joints=tuple(replace(joint, place=place(joint.place)) for joint in loops.joints))


def urdf_document(robot: UrdfRobot, tip: str | None = None) -> SpecDocument:
    """The spec document of ``robot`` (:func:`spec_document`) with the loops of the sidecar beside its file
    (robotspec.spec.urdf_loops) when there is one."""
    return with_sidecar(spec_document(robot, tip), robot, sidecar_of(robot.path))


def loads_urdf(data, path: str = "<urdf>", tip: str | None = None, ignore_mimic: bool = False):
    """The RobotSpec of URDF text ``data``: :func:`spec_document` loaded by :func:`load_document`; the
    reader's own warnings (xacro markup skipped, mimics ignored) come first."""
    robot = read_urdf(data, path, ignore_mimic)
    return _with_reader_warnings(load_document(urdf_document(robot, tip), path), robot)


def load_urdf(path: str | os.PathLike, tip: str | None = None, ignore_mimic: bool = False):
    """Read the URDF file at ``path`` as a RobotSpec (:func:`loads_urdf`), streamed."""
    path = os.fspath(path)
    robot = read_urdf_file(path, ignore_mimic)
    return _with_reader_warnings(load_document(urdf_document(robot, tip), path), robot)


def _with_reader_warnings(spec, robot: UrdfRobot):
    return replace(spec, warnings=robot.warnings + spec.warnings) if robot.warnings else spec
