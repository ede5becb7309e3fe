"""The conformance matrix (issue 18), the suite's slice: every command on every robot class, each through
a real subprocess (tests/conformance.py; tests/test_conformance_urdf.py runs every URDF example-robot-data
ships through the cheap commands; bench/conformance.py runs every command on every URDF).

Each cell must exit 0, or 2 with a located message (FILE:LINE:COL: or 'robotspec: error:') that this
file documents in REFUSALS; never a traceback, never past its time. Where an oracle applies the
numbers are checked: fk --at's frames, jacobian --at and dynamics --at's D, g and tau against
Pinocchio on the URDFs (its own reading of the file), against the robots typed in tests/robot_data.py
(shipped specs) and in tests/test_cross_route.py (tests/data specs).
"""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
import sympy

import conformance
from robotspec.spec.loader import load_spec

BUDGET = 2.0        # CPU seconds of singular, dynamics, derive and check in the slice (--budget)
CLASS_TIMEOUT = 600  # wall seconds for every command on one robot class (a loaded 2-core machine)
TOL = 1e-8           # the JSON's 12 significant digits, relative to the largest entry (at least 1)

def _class_names():
    import tempfile
    import pathlib
    with tempfile.TemporaryDirectory() as directory:
        return list(conformance.robot_classes(pathlib.Path(directory), light=True))


# The identification cells run on every class (since the sampled-rank base parameters of numeric
# robots, about a second each); IDENTIFICATION_CLASSES can narrow them should they grow slow again.
IDENTIFICATION = {"codegen --what Y,Yb", "regressor", "excite", "identify"}
IDENTIFICATION_CLASSES = set(_class_names())

# (class, cell): a fragment of the documented refusal. A cell refusing without an entry here, or
# an entry whose cell answers, fails: the table is the documentation of what is refused and why.
NO_VALUE = "value (--set NAME=VALUE)"   # "no value for l1, l2; give each a value (--set NAME=VALUE)"
NO_NUMERIC = NO_VALUE   # "no numeric value for ...": the same want, worded by the numeric route
OVER_BUDGET = "stopped at its budget of"
NO_CLOSED_FORM = "closed form"
NOT_POLYNOMIAL = "not a polynomial in the sines and cosines"   # half angles (q/2): docs/output.md, singular
NO_URDF_VALUE = "a URDF holds numbers only"
NOT_WRITTEN = "cannot read"     # the cell before it (excite, convert) refused, so there is no file
NO_RANGE = "samples need a range"
ONE_AXIS = "a URDF joint moves about or along its one axis only"
REFUSALS = {
    **{("standard DH (symbolic)", cell): fragment for cell, fragment in (
        ("ik --target-of", NO_VALUE), ("sweep", NO_NUMERIC), ("codegen --what ik", NO_VALUE), ("regressor", NO_NUMERIC),
        ("excite", NO_NUMERIC), ("identify", NO_NUMERIC), ("convert", NO_URDF_VALUE), ("convert back", NOT_WRITTEN))},
    **{("prismatic", cell): fragment for cell, fragment in (
        ("ik --target-of", NO_VALUE), ("sweep", NO_RANGE), ("codegen --what ik", NO_VALUE), ("regressor", NO_NUMERIC),
        ("convert", NO_URDF_VALUE), ("convert back", NOT_WRITTEN))},
    **{("general joints, symbolic", cell): fragment for cell, fragment in (
        ("regressor", NO_NUMERIC), ("excite", NO_NUMERIC), ("identify", NO_NUMERIC), ("singular", OVER_BUDGET), ("ik --target-of", NO_NUMERIC), ("sweep", NO_RANGE),
        ("codegen --what ik", NO_NUMERIC), ("convert", NO_URDF_VALUE), ("convert back", NOT_WRITTEN),
        ("derive", OVER_BUDGET), ("check", OVER_BUDGET))},
    **{("general joints, tool, rotated base", cell): OVER_BUDGET for cell in ("singular", "derive", "check")},
    ("general joints, tool, rotated base", "sweep"): NO_RANGE,   # its slide has no limits
    **{("tree", cell): fragment for cell, fragment in (
        ("singular", OVER_BUDGET), ("sweep", NO_RANGE), ("codegen --what ik", NO_CLOSED_FORM), ("derive", OVER_BUDGET),
        ("check", OVER_BUDGET), ("convert", ONE_AXIS), ("convert back", NOT_WRITTEN))},
    **{("coupled coordinates", cell): fragment for cell, fragment in (
        ("sweep", NO_RANGE), ("codegen --what ik", NO_CLOSED_FORM), ("convert", ONE_AXIS),
        ("convert back", NOT_WRITTEN))},
    **{("moving origins", cell): fragment for cell, fragment in (
        ("singular", NOT_POLYNOMIAL), ("sweep", NO_RANGE), ("codegen --what ik", NO_CLOSED_FORM), ("convert", "a URDF joint's origin is fixed"),
        ("convert back", NOT_WRITTEN), ("derive", OVER_BUDGET), ("check", OVER_BUDGET))},
    **{("closed chain (five-bar)", cell): fragment for cell, fragment in (
        ("regressor", NO_NUMERIC), ("excite", NO_NUMERIC), ("identify", NO_NUMERIC), ("ik --target-of", NO_VALUE), ("sweep", NO_NUMERIC), ("codegen --what ik", NO_VALUE),
        ("convert", NO_URDF_VALUE), ("convert back", NOT_WRITTEN))},
    **{("mimic joint (URDF)", cell): fragment for cell, fragment in (
        ("singular", NOT_POLYNOMIAL), ("codegen --what ik", NO_CLOSED_FORM), ("derive", NOT_POLYNOMIAL),
        ("check", NOT_POLYNOMIAL))},
}


def close(actual, expected, what: str) -> None:
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    scale = max(1.0, float(np.abs(expected).max()) if expected.size else 1.0)
    worst = float(np.abs(actual - expected).max()) if expected.size else 0.0
    assert worst <= TOL * scale, f"{what}: differs by {worst:.3g}"


def check_cells(name: str, spec, results: dict, refusals: dict) -> None:
    """Every cell ok or a documented refusal (``refusals``: {cell: fragment})."""
    for cell, result in results.items():
        assert result["status"] != "timeout", f"{name}: robotspec {' '.join(result['command'])}: no answer in time"
        kind, why = conformance.verdict(result, spec)
        what = f"{name}: robotspec {' '.join(result['command'])}"
        assert kind != "RED", f"{what}: {why}"
        if cell in refusals and refusals[cell] == OVER_BUDGET and kind == "ok":
            continue  # a faster machine answers within the budget
        if cell in refusals:
            assert kind == "refused" and refusals[cell] in why, f"{what}: expected a refusal '{refusals[cell]}', got {kind} {why}"
        else:
            assert kind == "ok", f"{what}: refused, not documented in REFUSALS: {why}"


# ----------------------------------------------------------------------------
# oracles


def _oracle(spec):
    """(frames(q) -> {link name: 4x4}, end(q), J(q), M(q), g(q), tau(q, qd, qdd)) of a typed robot, or None."""
    import os
    name = os.path.splitext(os.path.basename(spec.path))[0]
    from test_cross_route import ORACLES
    if name in ORACLES:
        robot = ORACLES[name]()
        return None, robot.end, robot.jacobian, robot.M, robot.g, robot.tau
    import robot_data
    from jacobian_support import oracle
    if name in robot_data.BUILDERS and not any(p.value is None for p in spec.parameters):
        robot = oracle(spec)
        return None, robot.fk, robot.jacobian, robot.M, robot.g, robot.tau
    return None


def numbers(document: dict, key: str) -> np.ndarray:
    return np.array(document[key], dtype=float)


def vector(text: str) -> np.ndarray:
    return np.array([float(x) for x in text.split(",")])


def generated_module(results: dict):
    """The module ``codegen numpy`` wrote (its -o FILE), or None when that cell did not run or answer."""
    result = results.get("codegen numpy")
    if result is None or result["status"] != 0:
        return None
    import types
    path = result["command"][result["command"].index("-o") + 1]
    module = types.ModuleType("generated_conformance")
    exec(compile(open(path).read(), path, "exec"), module.__dict__)
    return module


def check_against_typed(spec_path, results: dict) -> bool:
    """fk --at, jacobian --at, dynamics --at against the typed oracle; False when there is none."""
    spec = load_spec(str(spec_path))
    oracle = _oracle(spec)
    if oracle is None:
        return False
    _, end, jacobian, M, g, tau = oracle
    at, qd, qdd = (vector(conformance.configuration(spec.n, seed)) for seed in (1, 2, 3))
    fk = json.loads(results["fk --at"]["stdout"])
    close(fk["end_effector"]["matrix"], np.real(end(at)), f"{spec.name} fk --at")
    module = generated_module(results)
    if module is not None:
        close(module.fk(at), np.real(end(at)), f"{spec.name} codegen numpy fk")
        close(module.jacobian(at), np.real(jacobian(at)), f"{spec.name} codegen numpy jacobian")
    J = json.loads(results["jacobian --at"]["stdout"])
    close(J["jacobian"], np.real(jacobian(at)), f"{spec.name} jacobian --at")
    if any(link.has_inertia for link in spec.links):
        document = json.loads(results["dynamics --at"]["stdout"])
        close(numbers(document, "D"), M(at), f"{spec.name} D")
        close(numbers(document, "g"), g(at), f"{spec.name} g")
        extra = sum((np.array(v, dtype=float) for v in document.get("terms", {}).values()), np.zeros(spec.n))
        close(numbers(document, "tau") - extra, tau(at, qd, qdd), f"{spec.name} tau")
    return True


class Pinocchio:
    """Pinocchio's own reading of a URDF (fixed base, every joint its own; robotspec's mimic maps are
    applied as the joints' displacements) at robotspec's coordinates."""

    def __init__(self, path, spec):
        from urdf_support import PinocchioRobot
        self.robot, self.spec = PinocchioRobot(path), spec
        model = self.robot.model
        body = self.robot.pin.FrameType.BODY
        self.joint_of = {link.name: model.names[model.frames[model.getFrameId(link.name, body)].parentJoint]
                         for link in spec.links}
        self.B = np.zeros((model.nv, spec.n))
        for link in spec.links:
            for k, q in enumerate(spec.coordinates):
                self.B[self.robot.velocity_index(self.joint_of[link.name]), k] = float(sympy.diff(link.joint_value, q))

    def displacements(self, q, rate=None) -> dict:
        values = dict(zip(self.spec.coordinates, q))
        if rate is not None:
            return {self.robot.model.names[j]: (self.B @ rate)[self.robot.model.idx_vs[j]]
                    for j in range(1, self.robot.model.njoints)}
        result = {name: 0.0 for name in self.robot.model.names[1:]}
        for link in self.spec.links:
            result[self.joint_of[link.name]] = float(link.joint_value.xreplace(values))
        return result

    def compute(self, q, qd, qdd):
        return self.robot.compute(self.displacements(q), self.displacements(q, qd), self.displacements(q, qdd))


def check_against_pinocchio(path, results: dict) -> None:
    """fk --at's every frame and end effector, dynamics --at's D, g and tau - extra terms, against Pinocchio."""
    spec = load_spec(str(path))
    oracle = Pinocchio(path, spec)
    at, qd, qdd = (vector(conformance.configuration(spec.n, seed)) for seed in (1, 2, 3))
    frames, M, g, tau = oracle.compute(at, qd, qdd)
    fk = json.loads(results["fk --at"]["stdout"])
    for frame in fk["frames"]:
        close(frame["matrix"], frames[frame["link"]], f"{path.name} fk --at frame {frame['link']}")
    info = json.loads(results["info"]["stdout"])
    tip = next((m.group(1) for note in info.get("conversion", [])
                for m in [re.match(r"end effector: link '([^']+)'", note)] if m), None)
    if tip is not None and tip in frames:
        close(fk["end_effector"]["matrix"], frames[tip], f"{path.name} fk --at end effector {tip}")
        module = generated_module(results)
        if module is not None:
            close(module.fk(at), frames[tip], f"{path.name} codegen numpy fk")
    if "dynamics --at" in results and results["dynamics --at"]["status"] == 0:
        document = json.loads(results["dynamics --at"]["stdout"])
        B = oracle.B
        close(numbers(document, "D"), B.T @ M @ B, f"{path.name} D")
        close(numbers(document, "g"), B.T @ g, f"{path.name} g")
        extra = sum((np.array(v, dtype=float) for v in document.get("terms", {}).values()), np.zeros(spec.n))
        close(numbers(document, "tau") - extra, B.T @ tau, f"{path.name} tau")


# ----------------------------------------------------------------------------
# every command x every robot class


@pytest.fixture(scope="module")
def classes(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("classes")
    return tmp, conformance.robot_classes(tmp, light=True)


@pytest.mark.parametrize("name", _class_names())
def test_every_command_on_every_robot_class(name, classes):
    tmp, table = classes
    spec = table[name]
    n = conformance.coordinates_of(spec)
    assert n > 0, f"{name}: {spec} does not load"
    plan = conformance.commands(spec, n, tmp, BUDGET, full=True)
    if name not in IDENTIFICATION_CLASSES:
        plan = {cell: arguments for cell, arguments in plan.items() if cell not in IDENTIFICATION}
    results = conformance.run_robot(spec, plan, tmp, CLASS_TIMEOUT)
    check_cells(name, spec, results, {cell: fragment for (robot, cell), fragment in REFUSALS.items() if robot == name})
    if spec.suffix == ".urdf":
        check_against_pinocchio(spec, results)
    else:
        check_against_typed(spec, results)


def test_the_classes_cover_issue_18():
    names = set(_class_names())
    for required in ("standard DH", "modified DH", "general joints, symbolic", "general joints, tool, rotated base",
                     "prismatic", "tree", "coupled coordinates", "moving origins", "mimic joint"):
        assert any(n.startswith(required) for n in names), required


def test_codegen_of_a_large_tree_stops_at_its_budget(tmp_path):
    """The full matrix's codegen cell on alex_nub_hands (19 joints, a tree) ran past the robot's 900 s:
    codegen takes --budget as fk, jacobian, singular and dynamics do and stops
    there with exit 2 naming the stage and the numeric commands (or --tip) that answer instead."""
    path = next((p for p in conformance.urdf_files() if p.name == "alex_nub_hands.urdf"), None)
    if path is None:
        pytest.skip("example-robot-data has no alex_nub_hands.urdf")
    plan = {"codegen numpy": ["codegen", "--lang", "numpy", "-o", str(tmp_path / "alex.py"), "--budget", "1"]}
    result = conformance.run_robot(path, plan, tmp_path, CLASS_TIMEOUT)["codegen numpy"]
    assert result["status"] == 2 and "Traceback" not in result["stderr"], result["stderr"][-2000:]
    assert "codegen of alex_nub_hands" in result["stderr"] and "budget of 1 s" in result["stderr"]
    assert "while deriving" in result["stderr"] and "--tip LINK" in result["stderr"], result["stderr"][-2000:]
    assert conformance.verdict(result, path)[0] == "refused"
    assert not (tmp_path / "alex.py").exists()
