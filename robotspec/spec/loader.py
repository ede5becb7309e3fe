"""The spec loader's entry: a file -> a frozen :class:`~robotspec.spec.model.RobotSpec`.

A ``.urdf`` file is read as URDF (:mod:`robotspec.spec.urdf`), anything else as a
robotspec YAML spec (:mod:`robotspec.spec.yaml_spec`, the format of
docs/spec-format.md). The model's dataclasses and the YAML entry points are
importable from here too, the names the rest of the package uses.
"""

from __future__ import annotations

import os

from robotspec.spec.errors import Diagnostic, SpecError
from robotspec.spec.model import (Friction, JointSpring, LocatedExpression, Link, Motor, Parameter, PointSpring,
                                  RobotSpec)
from robotspec.spec.urdf import load_urdf
from robotspec.spec.yaml_nodes import MAX_ERRORS, MAX_NESTING
from robotspec.spec.loader_sections import check_finite
from robotspec.spec.yaml_spec import MAX_SPEC_BYTES, loads_spec

__all__ = ["Friction", "JointSpring", "Link", "LocatedExpression", "MAX_ERRORS", "MAX_NESTING", "MAX_SPEC_BYTES", "Motor",
           "Parameter", "PointSpring", "RobotSpec", "check_finite", "load_spec", "loads_spec"]


def load_spec(path: str | os.PathLike, tip: str | None = None, ignore_mimic: bool = False) -> RobotSpec:
    """Read and validate the spec file at ``path``; a ``.urdf`` file is read as URDF (robotspec.spec.urdf)
    with ``tip`` as its end effector (default: the URDF's default tip) and ``ignore_mimic``."""
    path = os.fspath(path)
    if path.endswith(".urdf"):
        return load_urdf(path, tip, ignore_mimic)
    if tip is not None or ignore_mimic:
        raise SpecError([Diagnostic(path, 1, 1, "--tip and --ignore-mimic apply to a URDF (.urdf); a spec names its "
                                    "end effector with 'end_effector:'")])
    try:
        with open(path, "rb") as handle:
            data = handle.read(MAX_SPEC_BYTES + 1)  # bounded: /dev/zero is not a spec
    except OSError as exc:
        raise SpecError([Diagnostic(path, 1, 1, f"cannot read spec: {exc.strerror or exc}")]) from None
    return loads_spec(data, path)
