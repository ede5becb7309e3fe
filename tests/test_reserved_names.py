"""Names the derivations use for themselves work as a user's names (issue 26), through real processes.

robotspec keeps its own symbols apart from the spec's names instead of reserving
them: gravity is the number 9.81 when ``g`` names a coordinate (a parameter named
``g`` is gravity's magnitude, by design), generated code names its variables by
position (``q_0``, ``p_0``, ``x0``), and the regressor's and the outputs' symbols
(``m1``, ``XX1``, ``tau``, ``M``, ``Y``, ...) never meet the spec's. So each name below
is used as a coordinate, a parameter and a link name of a two-link arm, every
command is run on it in a real process (PYTHONIOENCODING=ascii), and every number
it prints (fk, jacobian, dynamics on both routes, regressor, singular, ik, excite's
trajectory, identify's fit, the fk of the URDF convert writes, the generated NumPy
and Python code evaluated) must equal those of the same arm with neutral names
(``x1``, ``x2``, ``lk1``, ...): a collision would change a number or fail a command.
The one collision that cannot be kept apart, a coordinate named like a column of
the samples (``t``, ``tau_q1``), is refused at load. The names the spec format
refuses otherwise (functions, constants, keywords, ``_`` prefixes, ``c1``/``s23``,
``q1_dot``) are tested in test_spec_errors.py.
"""

from __future__ import annotations

import importlib.util
import json
import math
import re

import numpy as np
import pytest

from real_process import run_many

RESERVED = ("g", "t", "tau", "q", "qd", "qdd", "p", "x0", "params", "M", "C", "Y", "beta", "m1", "XX1", "MX1", "Ia1",
            "c_111", "E", "nan")  # gravity, time, outputs, generated code's, regressor's, Christoffel's, sympy's names
NEUTRAL = ("x1", "x2", "lk1", "lk2", "mk1", "mk2", "upper", "lower")
NOT_A_PARAMETER = {"g"}  # a parameter named g is gravity's magnitude (docs/spec-format.md)
NOT_A_COORDINATE = {"t"}  # the samples' time column: refused at load (test_a_samples_column_is_refused_as_a_coordinate)

TEMPLATE = """robotspec: 1
name: arm
convention: standard
parameters:
  {2}: 1.0
  {3}: 0.7
  {4}: 1.0
  {5}: 1.5
links:
  - {{name: {6}, joint: revolute, variable: {0}, a: {2}, mass: {4}, com: [-0.5, 0, 0],
     inertia: {{ixx: 0.01, iyy: 0.1, izz: 0.1}}, limits: [-3, 3], velocity_limit: 2}}
  - {{name: {7}, joint: revolute, variable: {1}, a: {3}, mass: {5}, com: [-0.3, 0.05, 0],
     inertia: {{ixx: 0.01, iyy: 0.08, izz: 0.08}}, limits: [-3, 3], velocity_limit: 2}}
configurations:
  home: [0.3, 0.5]
  other: [0.6, -0.4]
"""
AT, QD, QDD = "0.3,0.5", "0.1,-0.2", "0.3,0.4"
DECIMAL = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")


def groups() -> list[tuple[str, ...]]:
    """Eight names per spec (2 coordinates, 4 parameters, 2 links), each reserved name in every role once."""
    n, out = len(RESERVED), []
    for k in range(0, n, 2):
        names = [RESERVED[(k + offset) % n] for offset in range(8)]
        for slot in range(8):  # a parameter slot never holds g, a coordinate slot never t: a neutral name instead
            if names[slot] in (NOT_A_PARAMETER if 2 <= slot < 6 else NOT_A_COORDINATE if slot < 2 else ()):
                names[slot] = f"lk{slot}"
        out.append(tuple(names))
    return out


def commands(spec, folder) -> list[list]:
    return [["fk", spec, "--at", AT, "-f", "json"], ["jacobian", spec, "--at", AT, "-f", "json"],
            ["dynamics", spec, "--at", AT, "--qd", QD, "--qdd", QDD, "-f", "json"],
            ["dynamics", spec, "--at", AT, "--qd", QD, "--qdd", QDD, "-f", "json", "--exact"],
            ["regressor", spec, "--at", AT, "--qd", QD, "--qdd", QDD, "-f", "json"],
            ["singular", spec, "--numeric", "-f", "json"], ["ik", spec, "--target-of", AT, "-f", "json"],
            ["codegen", spec, "--lang", "numpy", "-o", folder / "model_numpy.py"],
            ["codegen", spec, "--lang", "python", "-o", folder / "model_python.py"],
            ["codegen", spec, "--lang", "c", "-o", folder / "model.c"],
            ["sweep", spec, "--samples", "3", "-q", "-o", folder / "samples.rrd"],
            ["sweep", spec, "--line", "home,other", "--steps", "3", "-q", "-o", folder / "line.rrd"],
            ["excite", spec, "-o", folder / "trajectory.csv", "--simulate", "--samples", "12", "--harmonics", "1",
             "--iterations", "2"],
            ["identify", spec, folder / "trajectory.csv", "-f", "json"],
            ["convert", spec, "-o", folder / "arm.urdf"], ["fk", folder / "arm.urdf", "--at", AT, "-f", "json"]]


def numbers(value) -> list[float]:
    """Every number in a JSON value (numbers written as strings too), sorted: the order of keys that are
    names (which sort differently) does not matter."""
    found = []

    def walk(v):
        if isinstance(v, dict):
            for item in v.values():
                walk(item)
        elif isinstance(v, list):
            for item in v:
                walk(item)
        elif isinstance(v, (int, float)) and not isinstance(v, bool):
            found.append(float(v))
        elif isinstance(v, str) and DECIMAL.fullmatch(v):  # a number written as text, not a name such as 'nan'
            found.append(float(v))
    walk(value)
    return sorted(found)


def generated(path) -> list[float]:
    """fk, M, g and tau of the generated module at the test's configuration."""
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    q, qd, qdd = (np.array([float(x) for x in text.split(",")]) for text in (AT, QD, QDD))
    parts = [module.fk(q), module.M(q), module.g(q), module.tau(q, qd, qdd)]
    return [float(x) for part in parts for x in np.ravel(np.array(part, dtype=float))]


def figures(folder, names) -> list:
    """Run every command on the arm named with ``names``; the numbers each gives, in command order."""
    folder.mkdir()
    spec = folder / "arm.yaml"
    spec.write_text(TEMPLATE.format(*names))
    results = run_many(commands(spec, folder), "ascii", cwd=folder)
    for result in results:
        assert result["status"] == 0, (names, result["command"][0], result["stderr"][-2000:])
        assert "Traceback" not in result["stderr"]
    out = [numbers(json.loads(r["stdout"])) for r in results[:7]]
    out += [generated(folder / "model_numpy.py"), generated(folder / "model_python.py")]
    out += [(folder / name).stat().st_size > 0 for name in ("model.c", "model.h", "samples.rrd", "line.rrd")]
    rows = (folder / "trajectory.csv").read_text().splitlines()
    out.append([float(x) for row in rows[1:] for x in row.split(",")])
    out += [numbers(json.loads(results[k]["stdout"])) for k in (-3, -1)]  # identify's fit, fk of the written URDF
    return out


@pytest.fixture(scope="module")
def neutral(tmp_path_factory):
    return figures(tmp_path_factory.mktemp("neutral") / "arm", NEUTRAL)


def test_every_reserved_name_is_in_every_role():
    roles = ((slice(0, 2), NOT_A_COORDINATE), (slice(2, 6), NOT_A_PARAMETER), (slice(6, 8), set()))
    for role, excluded in roles:  # coordinates, parameters, link names
        used = {name for group in groups() for name in group[role]}
        assert used >= set(RESERVED) - excluded


@pytest.mark.parametrize("names", groups(), ids=lambda names: ",".join(names))
def test_a_reserved_name_gives_the_numbers_of_a_neutral_one(names, neutral, tmp_path):
    got = figures(tmp_path / "arm", names)
    assert len(got) == len(neutral)
    for k, (mine, theirs) in enumerate(zip(got, neutral)):
        if isinstance(theirs, bool):
            assert mine is True, (names, k)
            continue
        assert len(mine) == len(theirs), (names, k)
        assert all(math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12) for a, b in zip(mine, theirs)), (names, k)


@pytest.mark.parametrize("variable, message", [
    ("t", "coordinate 't' is named like the samples' time column of identify and excite"),
    ("tau_q2", "coordinate 'tau_q2' is named like the samples' torque column of q2 of identify and excite")])
def test_a_samples_column_is_refused_as_a_coordinate(tmp_path, variable, message):
    spec = tmp_path / "arm.yaml"
    spec.write_text(TEMPLATE.format(variable, "q2", *NEUTRAL[2:]))
    line = next(k for k, row in enumerate(spec.read_text().splitlines(), 1) if f"variable: {variable}," in row)
    col = spec.read_text().splitlines()[line - 1].index(f"variable: {variable},") + len("variable: ") + 1
    result, = run_many([["validate", spec]], "ascii", cwd=tmp_path)
    assert result["status"] == 2 and result["stderr"].startswith(f"{spec}:{line}:{col}: {message}"), result
