"""Build tests/reference.py's plain-numpy robot from a RobotSpec's numbers.

Only the spec's numeric values cross over (floats from its DH rows, masses,
COMs, inertias, base, tool, gravity); the reference then computes everything
itself, independently of robotspec.kinematics.forward and robotspec.dynamics.lagrange.
"""

from __future__ import annotations

import numpy as np
import sympy

from reference import SerialLink, SerialRobot


def _number(expr, values) -> float:
    return float(sympy.sympify(expr).subs(values))


def is_serial(spec) -> bool:
    """A chain whose joint i is driven by coordinate i alone, offset by a constant."""
    if len(spec.links) != spec.n:
        return False
    for link, q in zip(spec.links, spec.coordinates):
        if link.parent != link.index - 1 or sympy.diff(link.joint_value, q) != 1:
            return False
        if (link.joint_value - q).free_symbols & set(spec.coordinates):
            return False
    return True


def reference_robot(spec, overrides=None) -> SerialRobot:
    """The SerialRobot of a serial RobotSpec with every parameter given a number."""
    assert is_serial(spec), f"{spec.name} is not a plain serial chain"
    values = spec.parameter_values(overrides)
    links = []
    for link, q in zip(spec.links, spec.coordinates):
        offset = _number(link.joint_value - q, values)
        links.append(SerialLink(
            joint="R" if link.joint == "revolute" else "P",
            a=_number(link.a, values), alpha=_number(link.alpha, values),
            d=offset if link.joint == "prismatic" else _number(link.d, values),
            theta=offset if link.joint == "revolute" else _number(link.theta, values),
            mass=_number(link.mass, values), com=[_number(c, values) for c in link.com],
            inertia=np.array([[_number(link.inertia[r, c], values) for c in range(3)] for r in range(3)])))
    base = np.array(spec.base.subs(values).evalf(), dtype=float)
    tool = np.array(spec.tool.subs(values).evalf(), dtype=float)
    gravity = [_number(g, values) for g in spec.gravity]
    return SerialRobot(links, convention=spec.convention, gravity=gravity, base=base, tool=tool)
