"""Poses written on the command line: the targets of ``robotspec ik`` and the ends of
``robotspec sweep --line``, parsed in one place.

- a 4 x 4 homogeneous matrix as JSON, ``[[r11, r12, r13, x], ..., [0, 0, 0, 1]]``
  (world frame, tool included; the rotation orthonormal to 1e-6, det +1);
- a position X,Y,Z and an orientation R,P,Y: Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll), the
  spec format's base/tool convention (robotspec.spec.transforms.rpy_transform); each
  number an expression in the spec's parameters (``pi/2``, ``l1``).
"""

from __future__ import annotations

import json
from collections.abc import Mapping

import numpy as np

from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec


def matrix_pose(text: str, option: str = "--target") -> np.ndarray:
    """A 4 x 4 homogeneous matrix from JSON text; its rotation must be orthonormal (1e-6).

    Every number is read as a double (an integer of 400 digits as inf, NaN and Infinity as
    not finite), so each entry must be finite: nothing overflows later."""
    try:
        value = json.loads(text, parse_int=float, parse_constant=lambda name: float("nan"))
    except (ValueError, RecursionError) as exc:
        raise RobotspecError(f"{option}: not JSON ({exc}); expected [[r11, r12, r13, x], ..., [0, 0, 0, 1]]") from None
    if (not isinstance(value, list) or len(value) != 4
            or not all(isinstance(row, list) and len(row) == 4 for row in value)
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for row in value for x in row)):
        raise RobotspecError(f"{option}: expected a 4 x 4 matrix of numbers [[r11, r12, r13, x], ..., [0, 0, 0, 1]]")
    pose = np.array(value, dtype=float)
    if not np.all(np.isfinite(pose)):
        raise RobotspecError(f"{option}: every entry must be finite")
    if not np.allclose(pose[3], [0, 0, 0, 1], atol=1e-9):
        raise RobotspecError(f"{option}: the last row must be [0, 0, 0, 1]")
    r = pose[:3, :3]
    if not np.allclose(r.T @ r, np.eye(3), atol=1e-6) or np.linalg.det(r) < 0:
        raise RobotspecError(f"{option}: the rotation part is not a rotation (R^T R = I, det R = 1, to 1e-6)")
    return pose


def xyz_rpy_pose(xyz: tuple[float, float, float], rpy: tuple[float, float, float]) -> np.ndarray:
    """Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll), the spec format's base/tool convention."""
    from robotspec.spec.transforms import rpy_transform
    return np.array(rpy_transform(xyz, rpy).evalf(), dtype=float)


def numbers(spec: RobotSpec, values: Mapping, text: str, option: str, counts: tuple[int, ...] = (3,)) -> list[float]:
    """Comma-separated expressions in the spec's parameters, evaluated with ``values``;
    as many as one of ``counts``."""
    from robotspec.spec.configuration import parse_value
    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in counts:
        expected = " or ".join({3: "three values X,Y,Z", 6: "six values X,Y,Z,R,P,Y"}[n] for n in counts)
        raise RobotspecError(f"{option} '{text}': expected {expected}")
    out = []
    for part in parts:
        value = parse_value(spec, part, option).xreplace(values)
        if not value.is_number:
            raise RobotspecError(f"{option} '{text}': expected numbers")
        out.append(float(value))
    return out


def pose_option(spec: RobotSpec, values: Mapping, text: str, option: str) -> np.ndarray:
    """A pose written as a 4 x 4 JSON matrix (text starting with '['), or X,Y,Z or X,Y,Z,R,P,Y."""
    if text.lstrip().startswith("["):
        return matrix_pose(text, option)
    found = numbers(spec, values, text, option, (3, 6))
    return xyz_rpy_pose(tuple(found[:3]), tuple(found[3:]) if len(found) == 6 else (0.0, 0.0, 0.0))
