"""The conformance matrix's URDF part (issue 18): every URDF example-robot-data ships through the cheap
commands, in real subprocesses (tests/conformance.py), checked against Pinocchio's own reading of the file.
The classes are in tests/test_conformance.py (its cell checks are shared); bench/conformance.py runs every
command on every URDF."""

from __future__ import annotations

import json

import pytest

import conformance
from test_conformance import BUDGET, CLASS_TIMEOUT, check_against_pinocchio, check_cells

URDF_TIMEOUT = 600   # wall seconds for the cheap commands on URDF_CHUNK URDFs
URDF_CHUNK = 12


URDFS = conformance.urdf_files()


@pytest.fixture(scope="module")
def urdf_results(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("urdf")
    plans = [(path, conformance.commands(path, max(1, conformance.coordinates_of(path)), tmp, BUDGET, full=False))
             for path in URDFS]
    results = {}
    for start in range(0, len(plans), URDF_CHUNK):  # a slow robot costs its chunk's timeout, not the rest
        results.update(conformance.run_plans(plans[start:start + URDF_CHUNK], tmp, URDF_TIMEOUT))
    return results


def test_example_robot_data_is_installed():
    assert len(URDFS) >= 60, "example-robot-data (the test extra) ships 69 URDFs"


@pytest.mark.parametrize("path", URDFS, ids=[conformance.urdf_name(p) for p in URDFS])
def test_every_example_robot_data_urdf(path, urdf_results):
    results = urdf_results[str(path)]
    assert set(results) == set(CHEAP_CELLS), f"{path.name}: not every cell ran: {sorted(results)}"
    refusals = dict(URDF_REFUSALS.get(conformance.urdf_name(path), {}))
    check_cells(conformance.urdf_name(path), path, results, refusals)
    if all(r["status"] == 0 for r in results.values()):
        check_against_pinocchio(path, results)


# {urdf name: {cell: fragment}}: the URDFs robotspec refuses, and why.
CHEAP_CELLS = ("validate", "info", "fk --at", "jacobian --at", "dynamics --at")
URDF_REFUSALS: dict = {
    "alex_psyonic_hands": dict.fromkeys(CHEAP_CELLS, "--ignore-mimic"),   # mimics a joint it does not have
    "quadrotor_base": dict.fromkeys(CHEAP_CELLS, "has no moving joint"),  # a rigid body alone
    "iris_simple": dict.fromkeys(CHEAP_CELLS, "has no moving joint"),
    "ur3": dict.fromkeys(CHEAP_CELLS, "has no <link>"),   # a xacro wrapper: <robot> holding only includes
}


def test_singular_of_talos_left_arm(tmp_path):
    """Issue 18: singular on talos' left arm (7 joints and the gripper: minors) raised TypeError, a
    complex acos root of a solved condition reaching sympy.Float; now every condition found has
    examples on it with a lower rank and the generic rank nearby (its own numeric check)."""
    path = next((p for p in URDFS if p.name == "talos_left_arm.urdf"), None)
    if path is None:
        pytest.skip("example-robot-data has no talos_left_arm.urdf")
    results = conformance.run_robot(path, {"singular": ["singular", "-f", "json"]}, tmp_path, CLASS_TIMEOUT)
    result = results["singular"]
    assert result["status"] == 0 and "Traceback" not in result["stderr"], result["stderr"][-2000:]
    document = json.loads(result["stdout"])
    assert document["singularities"], "the arm has singular configurations"
    for found in document["singularities"]:
        verified = found["verified"]
        assert verified["passed"] and verified["examples"], found["equations"]
        for example in verified["examples"]:
            assert example["rank"] < document["generic_rank"] == example["nearby_rank"]


def test_symbolic_jacobian_of_a_large_tree_stops_at_its_budget(tmp_path):
    """The full matrix's one red cell (alex_nub_hands, 19 joints: the symbolic Jacobian of its 10-joint tip
    chain ran past the robot's 900 s): fk and jacobian take --budget as singular and dynamics do, and stop
    there with exit 2, the stage and the numeric command that answers instead."""
    path = next((p for p in URDFS if p.name == "alex_nub_hands.urdf"), None)
    if path is None:
        pytest.skip("example-robot-data has no alex_nub_hands.urdf")
    results = conformance.run_robot(path, {"jacobian": ["jacobian", "-f", "json", "--budget", "1"]}, tmp_path,
                                    CLASS_TIMEOUT)
    result = results["jacobian"]
    assert result["status"] == 2 and "Traceback" not in result["stderr"], result["stderr"][-2000:]
    assert "budget" in result["stderr"] and "--at Q --measures" in result["stderr"], result["stderr"][-2000:]
    assert conformance.verdict(result, path)[0] == "refused"
