"""URDF (XML) -> the same :class:`~robotspec.spec.model.RobotSpec` the YAML loader builds.

The modules, in the order a URDF passes through them:

- :mod:`robotspec.spec.urdf_xml`: the XML, streamed and bounded, with DTDs,
  entities and external references refused and xacro markup judged by where
  it stands;
- :mod:`robotspec.spec.urdf_reader`: the elements validated into a
  :class:`~robotspec.spec.urdf_model.UrdfRobot` (:mod:`robotspec.spec.urdf_model`);
- :mod:`robotspec.spec.urdf_document`: the robot as spec YAML text, each line
  with its URDF source (the text ``robotspec convert`` writes);
- here, :func:`loads_urdf`: that text loaded by the YAML loader, every problem
  it finds reported at the URDF's element.
"""

from __future__ import annotations

import os
from dataclasses import replace

from robotspec.spec.decimals import expression_text, number_text, snap, tidy
from robotspec.spec.errors import Diagnostic, Location, SpecError
from robotspec.spec.transforms import rpy_from_rotation
from robotspec.spec.urdf_document import SpecDocument, identifier, spec_document, welded
from robotspec.spec.urdf_model import UrdfRobot, lump
from robotspec.spec.urdf_reader import read_urdf, read_urdf_file
from robotspec.spec.urdf_xml import printable
from robotspec.spec.yaml_spec import loads_spec

__all__ = ["SpecDocument", "UrdfRobot", "expression_text", "identifier", "load_document", "load_urdf",
           "load_urdf_file", "loads_urdf", "lump", "number_text", "printable", "read_urdf", "rpy_from_rotation",
           "snap", "spec_document", "tidy", "welded"]


def load_document(document: SpecDocument, path: str):
    """The RobotSpec of a URDF's spec ``document``, every problem the YAML loader finds reported at the
    URDF's element (not at the intermediate YAML's line); the document's notes are kept on the spec as
    ``conversion`` (info prints them) and as warnings (every command prints them on stderr)."""
    def relocate(diagnostic: Diagnostic) -> Diagnostic:
        source = document.source_lines[min(max(diagnostic.line, 1), len(document.source_lines)) - 1]
        if isinstance(source, Location):
            return replace(diagnostic, path=path, line=source.line, col=source.col,
                           message=f"{source.element}: {diagnostic.message}")
        return replace(diagnostic, path=path, line=source, col=1)

    try:
        spec = loads_spec(document.text, path, generated=True)
    except SpecError as exc:
        raise SpecError([relocate(d) for d in exc.diagnostics]) from None
    notes = tuple(Diagnostic(path, 1, 1, note, "warning") for note in document.notes)
    return replace(spec, warnings=notes + tuple(relocate(w) for w in spec.warnings), conversion=document.notes)


def loads_urdf(data, path: str = "<urdf>", tip: str | None = None, ignore_mimic: bool = False):
    """The RobotSpec of URDF text ``data``: :func:`spec_document` loaded by :func:`load_document`; the
    reader's own warnings (xacro markup skipped, mimics ignored) come first."""
    robot = read_urdf(data, path, ignore_mimic)
    return _with_reader_warnings(load_document(spec_document(robot, tip), path), robot)


def load_urdf_file(path: str | os.PathLike, ignore_mimic: bool = False) -> UrdfRobot:
    """Read and validate the URDF file at ``path``, streamed."""
    return read_urdf_file(path, ignore_mimic)


def load_urdf(path: str | os.PathLike, tip: str | None = None, ignore_mimic: bool = False):
    """Read the URDF file at ``path`` as a RobotSpec (:func:`loads_urdf`), streamed."""
    path = os.fspath(path)
    robot = read_urdf_file(path, ignore_mimic)
    return _with_reader_warnings(load_document(spec_document(robot, tip), path), robot)


def _with_reader_warnings(spec, robot: UrdfRobot):
    return replace(spec, warnings=robot.warnings + spec.warnings) if robot.warnings else spec
