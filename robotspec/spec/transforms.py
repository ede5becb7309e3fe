"""Elementary homogeneous transforms (Spong, Hutchinson & Vidyasagar, sec. 2.7).

Rz, Rx, Ry are the basic rotations; Tz, Tx, T the translations. Entries are
sympy expressions so exact angles stay exact (cos(pi/2) is 0).
"""

from __future__ import annotations

import math

import numpy as np
import sympy

from robotspec.spec.decimals import snap
from robotspec.spec.expr import as_sympy


def rot_x(angle) -> sympy.ImmutableMatrix:
    """Rot_{x,angle} as a 4x4 homogeneous transform."""
    c, s = sympy.cos(angle), sympy.sin(angle)
    return sympy.ImmutableMatrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def rot_y(angle) -> sympy.ImmutableMatrix:
    """Rot_{y,angle} as a 4x4 homogeneous transform."""
    c, s = sympy.cos(angle), sympy.sin(angle)
    return sympy.ImmutableMatrix([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])


def rot_z(angle) -> sympy.ImmutableMatrix:
    """Rot_{z,angle} as a 4x4 homogeneous transform."""
    c, s = sympy.cos(angle), sympy.sin(angle)
    return sympy.ImmutableMatrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def translation(x=0, y=0, z=0) -> sympy.ImmutableMatrix:
    """Trans(x, y, z) as a 4x4 homogeneous transform."""
    return sympy.ImmutableMatrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


def inverse_transform(transform) -> sympy.Matrix:
    """[R p; 0 1]^-1 = [R^T  -R^T p; 0 1] of a homogeneous transform (exact, no division)."""
    rotation, position = transform[:3, :3], transform[:3, 3]
    inverse = sympy.eye(4)
    inverse[:3, :3] = rotation.T
    inverse[:3, 3] = -rotation.T * position
    return inverse


def rpy_transform(xyz, rpy) -> sympy.ImmutableMatrix:
    """URDF-style fixed transform: Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll), rpy = (roll, pitch, yaw)."""
    result = translation(*xyz)
    for rotation, angle in zip((rot_z, rot_y, rot_x), reversed(tuple(rpy))):
        if angle != 0:   # a zero angle's factor is the identity: skipped, the product is the same
            result = result * rotation(angle)
    return result


def dh_standard(a, alpha, d, theta) -> sympy.ImmutableMatrix:
    """Standard DH link transform A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (Spong eq. 3.10)."""
    ct, st, ca, sa = sympy.cos(theta), sympy.sin(theta), sympy.cos(alpha), sympy.sin(alpha)
    return sympy.ImmutableMatrix([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0, sa, ca, d],
        [0, 0, 0, 1],
    ])


def dh_modified(a_prev, alpha_prev, d, theta) -> sympy.ImmutableMatrix:
    """Modified DH (Craig eq. 3.6): A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i)."""
    ct, st, ca, sa = sympy.cos(theta), sympy.sin(theta), sympy.cos(alpha_prev), sympy.sin(alpha_prev)
    return sympy.ImmutableMatrix([
        [ct, -st, 0, a_prev],
        [st * ca, ct * ca, -sa, -sa * d],
        [st * sa, ct * sa, ca, ca * d],
        [0, 0, 0, 1],
    ])


def axis_rotation(axis, angle) -> sympy.ImmutableMatrix:
    """Rot_{u,angle} about the unit vector u: Rx, Ry, Rz for the coordinate axes, else
    Rodrigues' formula R = c I + s [u]x + (1 - c) u u^T (Spong eq. 2.46)."""
    axis = tuple(as_sympy(x) for x in axis)
    for elementary, unit in ((rot_x, (1, 0, 0)), (rot_y, (0, 1, 0)), (rot_z, (0, 0, 1))):
        if axis == unit:
            return elementary(angle)
    c, s = sympy.cos(angle), sympy.sin(angle)
    u = sympy.Matrix(axis)
    skew = sympy.Matrix([[0, -u[2], u[1]], [u[2], 0, -u[0]], [-u[1], u[0], 0]])
    rotation = c * sympy.eye(3) + s * skew + (1 - c) * u * u.T
    return sympy.ImmutableMatrix(sympy.Matrix.vstack(sympy.Matrix.hstack(rotation, sympy.zeros(3, 1)),
                                                     sympy.Matrix([[0, 0, 0, 1]])))


def rotation_transform(xyz, rotation) -> sympy.ImmutableMatrix:
    """Trans(xyz) with the 3x3 ``rotation``: the homogeneous transform [[R, xyz], [0, 1]]."""
    R = sympy.Matrix(rotation)
    return sympy.ImmutableMatrix(sympy.Matrix.vstack(sympy.Matrix.hstack(R, sympy.Matrix(xyz)),
                                                     sympy.Matrix([[0, 0, 0, 1]])))


def rpy_from_rotation(rotation) -> tuple[sympy.Expr, sympy.Expr, sympy.Expr]:
    """(roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll) (URDF's convention), snapped like URDF input.

    pitch = atan2(-r31, sqrt(r11^2 + r21^2)), yaw = atan2(r21, r11), roll = atan2(r32, r33);
    at pitch = +-pi/2 (gimbal lock) roll = 0 and yaw = atan2(-r12, r22).
    """
    r = np.array(sympy.Matrix(rotation).evalf(17).tolist(), dtype=float)
    cos_pitch = math.hypot(r[0, 0], r[1, 0])
    pitch = math.atan2(-r[2, 0], cos_pitch)
    if cos_pitch > 1e-12:
        yaw, roll = math.atan2(r[1, 0], r[0, 0]), math.atan2(r[2, 1], r[2, 2])
    else:
        yaw, roll = math.atan2(-r[0, 1], r[1, 1]), 0.0
    return tuple(snap(angle, math.pi / 2)[0] for angle in (roll, pitch, yaw))
