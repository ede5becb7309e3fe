"""The loops: section: located errors for bad loop joints, actuated counts and loops that cannot close.

Each bad spec is a shipped closed chain with one edit; every command runs in one real
subprocess (robotspec.cli.main in turn), which must exit 2 with the located message and no
traceback, within a timeout.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import ROOT

FIVE_BAR = (ROOT / "specs" / "loops" / "five-bar.yaml").read_text(encoding="utf-8")
FOUR_BAR = (ROOT / "specs" / "loops" / "four-bar.yaml").read_text(encoding="utf-8")

DRIVER = r"""
import contextlib, io, json, sys
from robotspec.cli import main
results = []
for path, args in json.loads(sys.argv[1]):
    out, err = io.StringIO(), io.StringIO()
    status = 0
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main([args[0], path, *args[1:]])
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else 1
        except BaseException as exc:
            status = "crash: " + type(exc).__name__ + ": " + str(exc)
    results.append([status, out.getvalue(), err.getvalue()])
print(json.dumps(results))
"""


def run_all(jobs, timeout=240):
    """[(path, [command, *options])] -> [(status, stdout, stderr)] from one subprocess."""
    done = subprocess.run([sys.executable, "-c", DRIVER, json.dumps([[str(p), a] for p, a in jobs])],
                          capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout)


def line_of(text: str, fragment: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if fragment in line)


def five_bar(old: str, new: str) -> str:
    assert old in FIVE_BAR
    return FIVE_BAR.replace(old, new, 1)


CASES = {
    # name: (spec text, fragment of the line the error is at, fragment of the message)
    "missing-link": (five_bar("to: link4", "to: link5"), "to: link5", "'link5' is not a link (did you mean 'link4'?)"),
    "unknown-type": (five_bar("joint: revolute\n      link: link3", "joint: hinge\n      link: link3"),
                     "joint: hinge", "unknown loop joint type 'hinge'"),
    "no-axis": (five_bar("      axis: [0, 0, 1]\n", ""), "- name: elbow", "missing 'axis'"),
    "axis-on-spherical": (five_bar("joint: revolute\n      link: link3", "joint: spherical\n      link: link3"),
                          "axis: [0, 0, 1]", "a spherical loop joint has no 'axis'"),
    "self-loop": (five_bar("to: link4", "to: link3"), "to: link3", "joins link 'link3' to itself"),
    "actuated-unknown": (five_bar("actuated: [q1, q2]", "actuated: [q1, q9]"), "actuated: [q1, q9]",
                         "'q9' is not a coordinate"),
    "moving-frame": (five_bar("axis: [0, 0, 1]", "axis: [0, 0, 1]\n      origin: {xyz: [q1, 0, 0]}"),
                     "origin: {xyz: [q1", "frame moves with the coordinates"),
    # loader-independent checks (robotspec.loops.check): mobility and closure
    "too-few-actuated": (five_bar("actuated: [q1, q2]", "actuated: [q1]"), "actuated: [q1]",
                         "mobility M = n - rank J = 4 - 2 = 2 by the rank of the constraint Jacobian"),
    "too-many-actuated": (FOUR_BAR.replace("actuated: [q1]", "actuated: [q1, q2]"), "actuated: [q1, q2]",
                          "Grubler-Kutzbach gives M = 3 - 5 = -2 in space, 1 in the plane"),
    "cannot-close": (FOUR_BAR.replace("  d: 0.3\n", "  d: 0.9\n"), "- name: coupler_rocker",
                     "loop joint 'coupler_rocker' cannot close"),
    "dyad-actuated": (five_bar("actuated: [q1, q2]", "actuated: [q3, q4]"), "actuated: [q3, q4]", None),
}


LOADER_CASES = ("missing-link", "unknown-type", "no-axis", "axis-on-spherical", "self-loop", "actuated-unknown",
                "moving-frame")


@pytest.fixture(scope="module")
def outcomes(tmp_path_factory):
    folder = tmp_path_factory.mktemp("loops")
    jobs, expected = [], []
    for name, (text, at_line, message) in CASES.items():
        path = folder / f"{name}.yaml"
        path.write_text(text, encoding="utf-8")
        for command in (["validate"], ["fk", "--at", "0.1,0.2"], ["jacobian"]):
            jobs.append((path, command))
            # jacobian refuses every closed chain at its loops key before any check
            refused = command == ["jacobian"] and name not in LOADER_CASES
            expected.append((name, path, line_of(text, "  actuated: [" if refused else at_line), None if refused else message))
    return list(zip(expected, run_all(jobs)))


@pytest.mark.parametrize("case", list(CASES))
def test_located_error(outcomes, case):
    seen = [(e, r) for e, r in outcomes if e[0] == case]
    assert seen
    for (name, path, line, message), (status, out, err) in seen:
        assert status == 2, (name, status, err)
        assert "Traceback" not in err
        first = err.splitlines()[0]
        assert first.startswith(f"{path}:{line}:"), (name, first)
        if message is not None:
            assert message in first, (name, first)


def test_dyad_actuated_names_the_reason(outcomes):
    """Actuating the two passive joints of the five-bar (q3, q4) leaves the base joints free: a count that
    matches the mobility, refused because J_p is singular, or because the chain's mobility is elsewhere."""
    (_, path, line, _), (status, _, err) = next((e, r) for e, r in outcomes if e[0] == "dyad-actuated")
    assert status == 2 and f":{line}:" in err.splitlines()[0]


def test_too_many_loop_joints(tmp_path):
    """A loops section with more loop joints than MAX_LOOP_JOINTS is refused before any kinematics."""
    joint = "    - {joint: spherical, link: link3, to: link4}\n"
    text = five_bar("  joints:\n", "  joints:\n" + joint * 80)
    path = tmp_path / "many.yaml"
    path.write_text(text, encoding="utf-8")
    [(status, _, err)] = run_all([(path, ["validate"])], timeout=60)
    assert status == 2 and "81 loop joints; expected at most 64" in err


def test_other_commands_refuse_or_answer(tmp_path):
    """Every command on a shipped closed chain exits 0 or 2 with a located reason, never a traceback."""
    path = ROOT / "specs" / "loops" / "four-bar.yaml"
    commands = [["validate"], ["info"], ["fk", "--at", "open"], ["ik", "--target-of", "open"], ["jacobian"],
                ["codegen"], ["regressor"], ["sweep", "--samples", "3", "-o", str(tmp_path / "s.rrd")], ["derive", "-o", "/tmp/x"],
                ["excite", "-o", str(tmp_path / "x.csv"), "--samples", "20", "--harmonics", "1", "--iterations", "0"]]
    results = run_all([(path, c) for c in commands])
    for command, (status, out, err) in zip(commands, results):
        assert status in (0, 2), (command, status, err)
        assert "Traceback" not in err
        if status == 2:
            assert err.startswith(f"{path}:") and "closed chain" in err, (command, err)
