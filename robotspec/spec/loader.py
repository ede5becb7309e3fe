"""The spec loader's entry: a file -> a frozen :class:`~robotspec.spec.model.RobotSpec`.

A ``.urdf`` file is read as URDF (:mod:`robotspec.spec.urdf`), anything else as a
robotspec YAML spec (:mod:`robotspec.spec.yaml_spec`, the format of
docs/spec-format.md). The model's dataclasses and the YAML entry points are
importable from here too, the names the rest of the package uses.
"""

from __future__ import annotations

import hashlib
import os

from robotspec.spec.errors import Diagnostic, SpecError
from robotspec.spec.model import (Friction, JointSpring, LocatedExpression, Link, Motor, Parameter, PointSpring,
                                  RobotSpec)
from robotspec.spec.urdf import load_urdf, urdf_document
from robotspec.spec.urdf_reader import read_urdf_file
from robotspec.spec.yaml_nodes import MAX_ERRORS, MAX_NESTING
from robotspec.spec.loader_sections import check_finite
from robotspec.spec.yaml_spec import MAX_SPEC_BYTES, loads_spec

__all__ = ["Friction", "JointSpring", "Link", "LocatedExpression", "MAX_ERRORS", "MAX_NESTING", "MAX_SPEC_BYTES", "Motor",
           "Parameter", "PointSpring", "RobotSpec", "check_finite", "load_spec", "loads_spec", "spec_text"]


def load_spec(path: str | os.PathLike, tip: str | None = None, ignore_mimic: bool = False) -> RobotSpec:
    """Read and validate the spec file at ``path``; a ``.urdf`` file is read as URDF (robotspec.spec.urdf)
    with ``tip`` as its end effector (default: the URDF's default tip) and ``ignore_mimic``."""
    path = os.fspath(path)
    if path.endswith(".urdf"):
        return load_urdf(path, tip, ignore_mimic)
    if tip is not None or ignore_mimic:
        raise SpecError([Diagnostic(path, 1, 1, "--tip and --ignore-mimic apply to a URDF (.urdf); a spec names its "
                                    "end effector with 'end_effector:'")])
    return loads_spec(_spec_bytes(path), path)


def _spec_bytes(path: str) -> bytes:
    try:
        with open(path, "rb") as handle:
            return handle.read(MAX_SPEC_BYTES + 1)  # bounded: /dev/zero is not a spec
    except OSError as exc:
        raise SpecError([Diagnostic(path, 1, 1, f"cannot read spec: {exc.strerror or exc}")]) from None


def spec_text(spec: RobotSpec, tip: str | None = None, ignore_mimic: bool = False) -> str:
    """The YAML text ``spec`` was loaded from (by :func:`load_spec` with the same ``tip`` and
    ``ignore_mimic``): its file's, or for a URDF the spec document written from it
    (robotspec.spec.urdf_document.spec_document, ``tip`` its end effector). Read again from
    ``spec.path`` and checked against ``spec.content_hash`` (SHA-256 of that text): a file
    changed since is refused, located at its first line."""
    path = spec.path
    if path.endswith(".urdf"):
        data = urdf_document(read_urdf_file(path, ignore_mimic), tip).text.encode()
    else:
        data = _spec_bytes(path)
    if hashlib.sha256(data).hexdigest() != spec.content_hash:
        raise SpecError([Diagnostic(path, 1, 1, "the file changed after it was read; expected the text the robot was "
                                    "loaded from (run the command again)")])
    return data.decode("utf-8")
