"""An SRS arm (iiwa-like: spherical shoulder and wrist) at a given arm angle (robotspec.ik.swivel).

The arm: KUKA iiwa 14's standard DH rows (d1 = 0.36, d3 = 0.42, d5 = 0.4, d7 = 0.126, twists
+/- pi/2), typed here. The oracle: tests/reference.py's forward kinematics of the rows, and the
arm angle of a configuration computed here from its frames (S, E, W the origins of DH frames
1, 3 and 5; psi the angle of E - S about d = (W - S)/|W - S| from the part of the base's z
orthogonal to d). At 200 seeded configurations, the solutions at the configuration's own arm
angle contain it, each reproduces the pose to 1e-9 and has that arm angle; there are eight
(two elbows, two shoulders, two wrists). The same with an offset after the elbow (a4 = 0.0825);
an offset before it (axis 4 missing axis 3) is not an SRS arm. The command lists them with
--swivel.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from robotspec.cli import app
from robotspec.ik.swivel import srs_of

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference as ref  # noqa: E402
from test_ik import PI, R, fk_reference, robot  # noqa: E402
from test_ik_prismatic import spec_text, typed_chain  # noqa: E402

IIWA = [(R, 0, -PI / 2, 0.36, 0), (R, 0, PI / 2, 0, 0), (R, 0, PI / 2, 0.42, 0), (R, 0, -PI / 2, 0, 0),
        (R, 0, -PI / 2, 0.4, 0), (R, 0, PI / 2, 0, 0), (R, 0, 0, 0.126, 0)]


OFFSET_ELBOW = [*IIWA[:3], (R, 0.0825, -PI / 2, 0, 0), *IIWA[4:]]
"""The iiwa with the Panda's kind of offset after the elbow (a4 = 0.0825): axis 4 still meets axis 3."""


def arm_angle(q: np.ndarray, rows=IIWA) -> float:
    frames = ref.fkine_all(robot(rows), q)
    s, e, w = frames[0][:3, 3], frames[2][:3, 3], frames[4][:3, 3]
    d = (w - s) / np.linalg.norm(w - s)
    r = np.array([0.0, 0.0, 1.0]) - d[2] * d
    r /= np.linalg.norm(r)
    return float(np.arctan2(np.cross(d, r) @ (e - s), r @ (e - s)))


@pytest.mark.parametrize("rows, count", [(IIWA, 200), (OFFSET_ELBOW, 50)])
def test_solutions_at_the_arm_angle_of_a_configuration_contain_it(rows, count):
    srs = srs_of(typed_chain(rows))
    assert srs is not None
    q = np.random.default_rng(14).uniform(-2.8, 2.8, (count, 7))
    poses = fk_reference(rows, q)
    for row, pose in zip(q, poses):
        psi = arm_angle(row, rows)
        found = np.array([x for x, _ in srs.solve(pose, psi)])
        assert len(found) == 8
        assert np.abs(fk_reference(rows, found) - pose).max() < 1e-9
        assert np.abs(np.remainder(found - row + PI, 2 * PI) - PI).max(axis=-1).min() < 1e-9
        assert all(abs(np.remainder(arm_angle(x, rows) - psi + PI, 2 * PI) - PI) < 1e-9 for x in found)


def test_not_an_srs_arm():
    rows = list(IIWA)
    rows[2] = (R, 0.0825, PI / 2, 0.42, 0)       # the Panda's offset before the elbow: axis 4 misses axis 3
    assert srs_of(typed_chain(rows)) is None


def test_command_swivel(tmp_path):
    path = tmp_path / "iiwa-like.yaml"
    path.write_text(spec_text("iiwa-like", IIWA))
    q = [0.1, 0.5, 0.2, -1.0, 0.3, 0.7, 0.2]
    result = CliRunner().invoke(app, ["ik", str(path), "--target-of", ",".join(map(str, q)),
                                      "--swivel", f"{arm_angle(np.array(q))!r},0.3", "--format", "json"])
    assert result.exit_code == 0, result.output
    document = json.JSONDecoder().raw_decode(result.output[result.output.index("{"):])[0]
    assert document["method"] == "swivel" and len(document["solutions"]) == 16
    found = np.array([[s["q"][f"q{i + 1}"] for i in range(7)] for s in document["solutions"]])
    assert np.abs(fk_reference(IIWA, found) - fk_reference(IIWA, np.array(q))).max() < 1e-9
    assert np.abs(found[:8] - q).max(axis=-1).min() < 1e-9
    result = CliRunner().invoke(app, ["ik", str(path), "--target-of", "0,0,0,0,0,0,0", "--swivel", "1",
                                      "--free", "q7=0"])
    assert result.exit_code != 0 and "--swivel gives the arm angle" in result.output + str(result.exception)


def test_swivel_undefined_at_the_stretched_vertical_arm():
    """At q = 0 the wrist is on the base axis (no reference plane): no solution at any psi, which
    Solver.solve_swivel reports as an undefined arm angle, not as out of reach (the pose is reached)."""
    srs = srs_of(typed_chain(IIWA))
    pose = fk_reference(IIWA, np.zeros(7))[0]
    assert all(srs.solve(pose, psi) == [] for psi in (-1.0, 0.0, 0.5))
