"""Test support for the kinematics tests: specs by name, parameter values and configurations
for checks, the oracle robot of a spec (tests/robot_data.py's typed data, never the loader's
values), and finite-difference Jacobians of a pose function.
"""

from __future__ import annotations

import os
import sys

import numpy as np
import sympy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference as ref  # noqa: E402,F401
import robot_data  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def spec_path(name: str) -> str:
    """specs/NAME.yaml, or tests/data/NAME.yaml."""
    for folder in ("specs", os.path.join("tests", "data")):
        path = os.path.join(ROOT, folder, f"{name}.yaml")
        if os.path.exists(path):
            return path
    raise FileNotFoundError(name)


def typed_values(spec, values=None) -> dict:
    """{parameter name: float} of ``values`` ({symbol or name: value}) that the typed robot needs:
    every value but those equal to the spec's own (which came from the loader; the typed data
    has its own copy of them). Coordinates are left out."""
    own = {p.name: p.value for p in spec.parameters}
    out = {}
    for key, value in (values or {}).items():
        name = key if isinstance(key, str) else key.name
        if name not in own:
            continue
        number = float(sympy.sympify(value))
        if own[name] is not None and float(own[name]) == number:
            continue
        out[name] = number
    return out


def oracle(spec, values=None) -> "ref.Robot":
    """The typed robot (tests/robot_data.py) of the spec file ``spec`` came from, with ``values``."""
    name = os.path.splitext(os.path.basename(spec.path))[0]
    if name not in robot_data.BUILDERS:
        raise KeyError(f"{spec.path}: no typed data in tests/robot_data.py")
    return robot_data.robot(name, **typed_values(spec, values))


def reference_robot(spec, values=None) -> "ref.SerialRobot":
    """tests/reference.py's SerialRobot of a serial spec, from the typed data with ``values``."""
    return oracle(spec, values).serial()


def values_for(spec, rng=None) -> dict:
    """The spec's parameter values, random in [0.3, 1.3] for the symbolic ones."""
    rng = rng or np.random.default_rng(7)
    return {p.symbol: (p.value if p.value is not None else sympy.Float(rng.uniform(0.3, 1.3)))
            for p in spec.parameters}


def configuration(spec, rng) -> dict:
    return {q: sympy.Float(rng.uniform(-np.pi, np.pi)) if q.name.startswith("q") else sympy.Float(rng.uniform(0.2, 1))
            for q in spec.coordinates}


def vex(S) -> np.ndarray:
    return np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]]) / 2


def finite_difference_jacobian(pose, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """[dp/dq; vex(dR/dq R^T)] by central differences of ``pose(q) -> 4x4``."""
    columns = []
    R = pose(q)[:3, :3]
    for k in range(len(q)):
        step = np.zeros(len(q))
        step[k] = h
        plus, minus = pose(q + step), pose(q - step)
        linear = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        angular = vex((plus[:3, :3] - minus[:3, :3]) / (2 * h) @ R.T)
        columns.append(np.concatenate([linear, angular]))
    return np.array(columns).T
