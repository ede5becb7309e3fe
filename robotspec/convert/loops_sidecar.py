"""The loops of a closed chain written beside its URDF: URDF holds only trees.

``convert`` of a spec with ``loops`` writes the spanning tree as the URDF (robotspec.convert.urdf_writer)
and this sidecar, a YAML document holding the loop joints with every number baked (the spec's
parameter values after ``--set``), in the spec's ``loops`` format (docs/spec-format.md, "Closed
chains") plus the URDF it belongs to::

    robotspec_loops: 1
    urdf: NAME.urdf
    actuated: [th1, th2, th3]          # the URDF's joint names: the spec's coordinate names
    joints:
      - {name: wrist1, joint: spherical, link: forearm1, origin: {xyz: [...], rpy: [...]},
         to: platform, to_origin: {xyz: [...], rpy: [...]}}

``link`` and ``to`` are the URDF's link names (the spec's; the base is the URDF's root link); frame A
is ``origin`` in the URDF link's frame (the spec's origin moved by the link's fixed DH part where the
URDF frame is not the spec's, robotspec.convert.urdf_writer.spec_frames_in_urdf), frame B likewise
``to_origin``; ``axis`` and ``axis2`` as in the spec (unit vectors in frames A and B); ``configurations`` the spec's
named configurations as {name: {joint: value}} (the URDF's joint names: the spec's coordinate names), so
that the assembly modes they name survive the round trip. robotspec.spec.urdf_loops reads the sidecar back
when NAME.urdf is read.
"""

from __future__ import annotations

import numpy as np
import sympy
import yaml

from robotspec.convert.urdf_writer import root_link_name, spec_frames_in_urdf
from robotspec.spec.expr import as_sympy
from robotspec.spec.loader import RobotSpec
from robotspec.spec.urdf import rpy_from_rotation
from robotspec.spec.urdf_loops import SIDECAR_SUFFIX, sidecar_path

__all__ = ["SIDECAR_SUFFIX", "loops_sidecar", "sidecar_path"]


def _numbers(matrix, values) -> np.ndarray:
    return np.array(sympy.Matrix(matrix).xreplace(values).evalf(17).tolist(), dtype=float)


def _frame(matrix, values, post: np.ndarray) -> dict:
    h = post @ _numbers(matrix, values)
    rpy = rpy_from_rotation(sympy.Matrix(h[:3, :3]))
    return {"xyz": [float(x) + 0.0 for x in h[:3, 3]], "rpy": [float(a) + 0.0 for a in rpy]}


def loops_sidecar(spec: RobotSpec, urdf_name: str, overrides=None) -> str:
    """The sidecar's YAML text (module docstring) for ``spec``'s loops, naming ``urdf_name``."""
    values = spec.parameter_values(overrides)
    names = {0: root_link_name(spec), **{link.index: link.name for link in spec.links}}
    post = spec_frames_in_urdf(spec, values)
    joints = []
    for joint in spec.loops.joints:
        entry = {"name": joint.name, "joint": joint.joint, "link": names[joint.link],
                 "origin": _frame(joint.origin, values, post[joint.link]), "to": names[joint.to],
                 "to_origin": _frame(joint.to_origin, values, post[joint.to])}
        for key in ("axis", "axis2"):
            axis = getattr(joint, key)
            if axis is not None:
                entry[key] = [float(sympy.N(as_sympy(x).xreplace(values), 17)) for x in axis]
        joints.append(entry)
    document = {"robotspec_loops": 1, "urdf": urdf_name, "actuated": [q.name for q in spec.loops.actuated],
                "joints": joints}
    if spec.configurations:
        numbers = {symbol: sympy.Float(value, 17) if value.is_number else value for symbol, value in values.items()}
        document["configurations"] = {name: {q.name: float(sympy.N(as_sympy(x).xreplace(numbers), 17)) + 0.0
                                             for q, x in zip(spec.coordinates, configuration)}
                                      for name, configuration in spec.configurations.items()}
    header = (f"# The loop joints of {spec.name} (written by robotspec convert from {spec.path}): URDF holds only\n"
              f"# trees, so {urdf_name} is the spanning tree and this file the joints that close it.\n")
    return header + yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=100)
