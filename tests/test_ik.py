"""Inverse kinematics (robotspec.ik, robotspec.ik.program) against an independent forward kinematics.

The oracle is tests/reference.py's numeric DH (it does not import robotspec), fed DH
rows typed below from each spec's source (Corke's PUMA 560, Spong/Corke Stanford arm,
UR's UR5 table, Spong's SCARA, the planar arms, Spong's elbow arm with spherical wrist
and shoulder offset for the seed's Q1 arm, the seed's Q6 arm), not read by robotspec's
loader.

- Generated NumPy ik(T) at 10,000 seeded random configurations each (the pose check on
  the first 2,000 solutions): ik(fk(q)) contains q (angles mod 2 pi, 1e-9; within
  1e-15/sigma_min(J) next to a singularity, sigma_min < 1e-6, where two branches meet),
  every valid solution reproduces the pose to 1e-9, and the number of valid solutions
  is the one the structure gives (COUNTS; for the UR5 at each pose :func:`ur_count`).
  tests/test_ik_counts.py checks against a numeric multi-start solver that none is missed.
- The command's solver (robotspec ik --target ...): solutions reproduce the pose, the
  joint-limit flag against the typed limits, the wrist family at q5 = 0, the distance
  of a target out of reach, the numeric solver for the seed's arm (no closed form).
- The generated C against the NumPy function (cc -O2 -Wall -Werror; skipped without cc).
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from robotspec.cli import app
from robotspec.ik.program import c_source, numpy_source
from robotspec.ik.solve import Solver
from robotspec.spec.loader import load_spec

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference as ref  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CC = shutil.which("cc")
PI = math.pi
R, P = "R", "P"

# (spec file, --set values, typed DH rows (joint, a, alpha, d, theta offset), prismatic range)
ROBOTS = {
    "puma560": ("puma560.yaml", {}, [(R, 0, PI / 2, 0, 0), (R, 0.4318, 0, 0, 0), (R, 0.0203, -PI / 2, 0.15005, 0),
                                     (R, 0, PI / 2, 0.4318, 0), (R, 0, -PI / 2, 0, 0), (R, 0, 0, 0, 0)]),
    "stanford": ("stanford.yaml", {}, [(R, 0, -PI / 2, 0.412, 0), (R, 0, PI / 2, 0.154, 0), (P, 0, 0, 0, -PI / 2),
                                       (R, 0, -PI / 2, 0, 0), (R, 0, PI / 2, 0, 0), (R, 0, 0, 0.263, 0)]),
    "ur5": ("ur5.yaml", {}, [(R, 0, PI / 2, 0.089159, 0), (R, -0.425, 0, 0, 0), (R, -0.39225, 0, 0, 0),
                             (R, 0, PI / 2, 0.10915, 0), (R, 0, -PI / 2, 0.09465, 0), (R, 0, 0, 0.0823, 0)]),
    "scara": ("scara-alpha.yaml", {"a1": "0.4", "a2": "0.3", "d4": "0.1"},
              [(R, 0.4, 0, 0, 0), (R, 0.3, PI, 0, 0), (P, 0, 0, 0, 0), (R, 0, 0, 0.1, 0)]),
    "planar3r": ("planar-3r.yaml", {}, [(R, 1.0, 0, 0, 0), (R, 0.8, 0, 0, 0), (R, 0.5, 0, 0, 0)]),
    "planar2r": ("planar-2r.yaml", {"l1": "1", "l2": "0.7"}, [(R, 1.0, 0, 0, 0), (R, 0.7, 0, 0, 0)]),
    # Spong's elbow manipulator with spherical wrist and shoulder offset d2 (the seed's Q1 arm)
    "seedq1": ("seed-q1-arm.yaml", {}, [(R, 0, PI / 2, 0.5, 0), (R, 0.45, 0, 0.15, 0), (R, 0.4, PI / 2, 0, 0),
                                        (R, 0, -PI / 2, 0, 0), (R, 0, PI / 2, 0, 0), (R, 0, 0, 0.1, 0)]),
}
SEED_ARM = {"l1": "0.5", "l2": "0.4", "l3": "0.35", "l4": "0.1", "l5": "0.08", "l6": "0.06"}
SEED_ROWS = [(R, 0, PI / 2, 0.5, 0), (R, 0.4, 0, 0, 0), (R, 0.35, 0, 0, PI / 2), (R, 0.1, -PI / 2, 0, -PI / 2),
             (R, 0.08, PI / 2, -0.1, PI / 2), (R, 0.06, 0, 0, 0)]
POSITION_ONLY = {"planar2r"}
CHECKED = 2_000
COUNTS = {"puma560": 8, "stanford": 8, "seedq1": 8, "scara": 2, "planar3r": 2, "planar2r": 2}
"""Valid solutions at every generic pose (the UR5's depend on the pose: :func:`ur_count`).

A spherical-wrist arm: 2 shoulder roots (real wherever the wrist centre is farther from
z0 than the shoulder offset, true at any reachable pose), 2 elbow roots (the distance from
the shoulder to the wrist centre is the same for both shoulder roots, so both reach or
neither does), 2 wrist roots; the Stanford arm's second elbow root is the negative
stroke d3 < 0, out of its limits but a real solution. SCARA and the planar arms: the
elbow's 2."""


UR5 = (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823)
"""UR's DH table: d1, a2, a3, d4, d5, d6."""


def ur_count(pose: np.ndarray) -> int:
    """The real solutions of a UR arm at ``pose``, by the structure of UR arms (Hawkins 2013,
    "Analytic inverse kinematics for the Universal Robots UR-5/UR-10 arms"), for the UR5's
    typed rows: q1 from (px - d6 ax) s1 - (py - d6 ay) c1 = d4 (two roots where the
    wrist-1 point is farther than d4 from z0); for each, c5 = R_1^6[3,3] (q5 = +/- acos,
    two roots) and q6 from the third row (s5 c6, -s5 s6, c5) of R_1^6; then the planar 2R
    of joints 2 and 3: that elbow pair is real only where the distance |P_1^3| from o1 to
    o3 lies between ||a2| - |a3|| and |a2| + |a3|. So 8 where every shoulder/wrist branch
    reaches, 6, 4 or 2 where some branch's planar distance is out of the elbow's reach."""
    _, a2, a3, d4, _, d6 = UR5
    model = robot(ROBOTS["ur5"][2])
    p, z = pose[:3, 3], pose[:3, 2]
    a, b = -(p[1] - d6 * z[1]), p[0] - d6 * z[0]
    if a * a + b * b < d4 * d4:
        return 0
    count = 0
    for shoulder in (1, -1):
        q1 = math.atan2(b, a) + shoulder * math.atan2(math.sqrt(a * a + b * b - d4 * d4), d4)
        t16 = np.linalg.inv(ref.link_transform(model, 0, q1)) @ pose
        for wrist in (1, -1):
            q5 = wrist * math.acos(min(1.0, max(-1.0, t16[2, 2])))
            s5 = math.sin(q5)
            q6 = math.atan2(-t16[2, 1] / s5, t16[2, 0] / s5)
            t14 = t16 @ np.linalg.inv(ref.link_transform(model, 5, q6)) @ np.linalg.inv(ref.link_transform(model, 4, q5))
            p13 = t14 @ np.array([0.0, -d4, 0.0, 1.0])  # o3: (0, -d4, 0) in frame 4 (A_4^-1's origin)
            assert abs(p13[2]) < 1e-9  # joints 2 and 3 move o3 in the plane z1 = 0 of frame 1
            cos3 = (p13[0] ** 2 + p13[1] ** 2 - a2 ** 2 - a3 ** 2) / (2 * a2 * a3)
            count += 2 if abs(cos3) < 1 else 0
    return count


def assert_contains(name, rows, q, solutions, valid, noise: float = 1e-15) -> None:
    """ik(fk(q)) contains q (angles mod 2 pi) to 1e-9; next to a singularity, where two branches
    meet, to ``noise`` / sigma_min of the reference Jacobian (the error grows as 1/sigma_min)."""
    distance = np.abs(wrapped_difference(solutions, q[:, None, :], angle_mask(rows))).max(axis=-1)
    distance = np.where(valid, distance, np.inf).min(axis=-1)
    for i in np.flatnonzero(distance >= 1e-9):
        sigma = np.linalg.svd(ref.jacobian_geometric(robot(rows), q[i]), compute_uv=False)[-1]
        assert distance[i] < noise / sigma, (name, q[i], float(distance[i]), sigma)


def robot(rows) -> ref.SerialRobot:
    links = []
    for joint, a, alpha, d, theta in rows:
        links.append(ref.SerialLink(joint=joint, a=a, alpha=alpha, d=d, theta=theta))
    return ref.SerialRobot(links)


def fk_reference(rows, q: np.ndarray) -> np.ndarray:
    model = robot(rows)
    return np.array([ref.fkine(model, row) for row in np.atleast_2d(q)])


def configurations(rows, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-PI, PI, (count, len(rows)))
    for j, row in enumerate(rows):
        if row[0] == P:
            q[:, j] = rng.uniform(0.3, 1.2, count)
    return q


def angle_mask(rows) -> np.ndarray:
    return np.array([row[0] == R for row in rows])


def wrapped_difference(a: np.ndarray, b: np.ndarray, angles: np.ndarray) -> np.ndarray:
    d = a - b
    d[..., angles] = np.remainder(d[..., angles] + PI, 2 * PI) - PI
    return d


_SOLVERS: dict = {}


def solver(name: str) -> Solver:
    if name not in _SOLVERS:
        path, values, _ = ROBOTS[name] if name in ROBOTS else ("seed-q6-arm.yaml", SEED_ARM, None)
        spec = load_spec(ROOT / "specs" / path)
        from robotspec.spec.configuration import parse_overrides
        _SOLVERS[name] = Solver(spec, parse_overrides(spec, [f"{k}={v}" for k, v in values.items()]))
    return _SOLVERS[name]


def generated_ik(name: str):
    s = solver(name)
    namespace: dict = {}
    exec(numpy_source(s.form, s.exact.base, s.exact.tool), namespace)
    return namespace


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_generated_numpy_inverts_reference_fk(name):
    rows = ROBOTS[name][2]
    count = 10_000
    q = configurations(rows, count, seed=len(name))
    poses = fk_reference(rows, q)
    module = generated_ik(name)
    assert solver(name).method == "closed form"
    solutions, valid = module["ik"](poses)
    k, n = module["SOLUTIONS"], len(rows)
    assert solutions.shape == (count, k, n) and valid.shape == (count, k)
    assert_contains(name, rows, q, solutions, valid)
    # every valid solution reproduces the pose (the independent fk; the first 2,000 of them)
    flat = solutions[valid][:CHECKED]
    again = fk_reference(rows, flat)
    expected = np.repeat(poses[:, None], k, axis=1)[valid][:CHECKED]
    if name in POSITION_ONLY:  # the task is the position: the orientation is whatever it is
        again, expected = again[:, :3, 3], expected[:, :3, 3]
    assert np.abs(again - expected).max() < 1e-9
    # generic poses: the known number of solutions
    found = valid.sum(axis=1)
    if name in COUNTS:
        assert np.all(found == COUNTS[name]), np.bincount(found)
    else:  # UR5: the count the structure gives at each pose, and every case occurs
        expected = np.array([ur_count(pose) for pose in poses])
        assert np.array_equal(found, expected), np.flatnonzero(found != expected)[:10]
        assert set(expected) == {2, 4, 6, 8}


def test_single_pose_shapes():
    module = generated_ik("planar2r")
    pose = fk_reference(ROBOTS["planar2r"][2], np.array([[0.3, 1.1]]))[0]
    q, valid = module["ik"](pose)
    assert q.shape == (2, 2) and valid.shape == (2,) and valid.all()
    assert module["BRANCHES"] == ("elbow up", "elbow down")


@pytest.mark.parametrize("name", ["puma560", "stanford", "seedq1", "ur5", "scara", "planar3r"])
def test_solver_targets(name):
    rows = ROBOTS[name][2]
    s = solver(name)
    angles = angle_mask(rows)
    for q in configurations(rows, 5, seed=100 + len(name)):
        pose = fk_reference(rows, q)[0]
        result = s.solve(pose)
        assert result.method == "closed form" and result.reachable
        found = np.array([sol.q for sol in result.solutions])
        assert np.abs(wrapped_difference(found, q[None], angles)).max(axis=-1).min() < 1e-9
        again = fk_reference(rows, found)
        assert np.abs(again - pose).max() < 1e-9
        for sol in result.solutions:
            assert sol.residual < 1e-9
            assert all(-PI < x <= PI for x, a in zip(sol.q, angles) if a)


def test_within_limits_flag_against_typed_limits():
    # PUMA 560 limits (Corke), degrees
    limits = np.radians([(-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266)])
    rows = ROBOTS["puma560"][2]
    s = solver("puma560")
    flags = []
    for q in configurations(rows, 6, seed=7):
        for sol in s.solve(fk_reference(rows, q)[0]).solutions:
            inside = all(any(lo - 1e-9 <= x + 2 * PI * k <= hi + 1e-9 for k in (-2, -1, 0, 1, 2))
                         for x, (lo, hi) in zip(sol.q, limits))
            assert sol.within_limits == inside
            flags.append(inside)
    assert any(flags) and not all(flags)  # out-of-limit ones are listed, flagged, not dropped


def test_wrist_family_at_q5_zero():
    rows = ROBOTS["puma560"][2]
    q = np.array([0.4, 0.9, -1.2, 0.7, 0.0, -0.2])
    pose = fk_reference(rows, q)[0]
    result = solver("puma560").solve(pose)
    family = [sol for sol in result.solutions if sol.free]
    assert family, "the wrist singularity is named"
    for sol in family:
        assert sol.free == ("q4", "q6") and sol.fixed == "q4 + q6" and abs(sol.q[3]) < 1e-9
        assert np.abs(fk_reference(rows, np.array(sol.q)) - pose).max() < 1e-9
    # the arm configuration of q has one representative, carrying q4 + q6 of q
    match = [sol for sol in family if np.allclose(sol.q[:3], q[:3], atol=1e-9)]
    assert len(match) == 1 and abs(match[0].q[5] - (q[3] + q[5])) < 1e-9


def test_out_of_reach_distance():
    result = solver("planar2r").solve(np.array([[1, 0, 0, 3.0], [0, 1, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]))
    assert not result.reachable
    assert abs(result.distance[0] - (math.hypot(3.0, 0.5) - 1.7)) < 1e-6


def test_seed_arm_without_closed_form_solved_by_elimination():
    """No closed form (the wrist axes do not meet): every solution by elimination
    (tests/test_ik_elimination.py checks it at 10,000 poses), among them the configuration."""
    s = solver("seed")
    assert not s.form.found and s.method == "elimination"
    for q in configurations(SEED_ROWS, 2, seed=3):
        pose = fk_reference(SEED_ROWS, q)[0]
        result = s.solve(pose)
        assert result.method == "elimination" and result.solutions
        found = np.array([sol.q for sol in result.solutions])
        assert np.abs(wrapped_difference(found, q, angle_mask(SEED_ROWS))).max(axis=-1).min() < 1e-9
        for sol in result.solutions:
            assert np.abs(fk_reference(SEED_ROWS, np.array(sol.q)) - pose).max() < 1e-9


def run(*args):
    result = CliRunner().invoke(app, [str(a) for a in args])
    return result.exit_code, result.output


def test_command_derivation_text():
    code, out = run("ik", ROOT / "specs/puma560.yaml")
    assert code == 0
    for text in ("kinematic decoupling", "wrist centre", "shoulder left", "elbow down", "wrist flip",
                 "only q4 + q6 is fixed", "8 solution(s)"):
        assert text in out
    code, out = run("ik", ROOT / "specs/seed-q6-arm.yaml")
    assert code == 0 and "no closed form found, because" in out and "damped least squares" in out


def test_command_json_and_targets():
    spec = ROOT / "specs/planar-3r.yaml"
    code, out = run("ik", spec, "--target-of", "ready", "--format", "json")
    assert code == 0
    document = json.loads(out)
    assert document["method"] == "closed form" and document["reachable"]
    assert {"q", "branch", "residual", "within_limits"} <= set(document["solutions"][0])
    assert any(abs(s["q"]["q1"] - PI / 4) < 1e-9 and abs(s["q"]["q2"] + PI / 2) < 1e-9 for s in document["solutions"])
    pose = fk_reference(ROBOTS["planar3r"][2], np.array([[0.2, 0.5, -0.4]]))[0]
    code, out = run("ik", spec, "--target", json.dumps(pose.tolist()), "--format", "json")
    assert code == 0 and len(json.loads(out)["solutions"]) == 2
    x, y, yaw = pose[0, 3], pose[1, 3], 0.3
    code, out = run("ik", spec, "--xyz", f"{x},{y},0", "--rpy", f"0,0,{yaw}", "--format", "json")
    assert code == 0
    for sol in json.loads(out)["solutions"]:
        assert abs(sum(sol["q"].values()) - yaw) < 1e-9
    code, out = run("ik", spec, "--format", "json")
    assert code == 0 and json.loads(out)["method"] == "closed form"
    for fmt in ("latex", "markdown"):
        assert run("ik", spec, "--format", fmt)[0] == 0


@pytest.mark.parametrize("args, message", [
    (["--target", "[[1, 0]]"], "4 x 4"),
    (["--target", "nope"], "not JSON"),
    (["--target", "[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"], "not a rotation"),
    (["--rpy", "0,0,1"], "--rpy needs --xyz"),
    (["--xyz", "1,2"], "three values"),
    (["--xyz", "1,0,0", "--target-of", "home"], "use one"),
])
def test_command_errors(args, message):
    from robotspec.cli import main
    import contextlib
    import io
    stderr = io.StringIO()
    with contextlib.redirect_stderr(stderr), pytest.raises(SystemExit) as exit_info:
        main(["ik", str(ROOT / "specs/planar-3r.yaml"), *args])
    assert exit_info.value.code == 2 and message in stderr.getvalue() and "Traceback" not in stderr.getvalue()


def test_codegen_command_numpy(tmp_path):
    out = tmp_path / "ik3r.py"
    code, _ = run("codegen", ROOT / "specs/planar-3r.yaml", "--what", "ik", "-o", out)
    assert code == 0
    namespace: dict = {}
    exec(out.read_text(), namespace)
    rows = ROBOTS["planar3r"][2]
    q = configurations(rows, 50, seed=11)
    solutions, valid = namespace["ik"](fk_reference(rows, q))
    assert valid.all()
    assert np.abs(wrapped_difference(solutions, q[:, None], angle_mask(rows))).max(axis=-1).min(axis=-1).max() < 1e-9
    # an arm with no closed form gets the elimination's module (its numbers: test_codegen_ik_elimination.py)
    eliminated = tmp_path / "seed_q6.py"
    code, _ = run("codegen", ROOT / "specs/seed-q6-arm.yaml", "--what", "ik", "-o", eliminated,
                  *sum((["--set", f"{k}={v}"] for k, v in SEED_ARM.items()), []))
    text = eliminated.read_text()
    assert code == 0 and "def ik(" in text and not re.search(r"^\s*(import|from) robotspec", text, re.M)


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_generated_c_matches_numpy(tmp_path):
    s = solver("puma560")
    files = c_source(s.form, s.exact.base, s.exact.tool, "puma", "puma_ik.h")
    (tmp_path / "puma_ik.h").write_text(files["header"])
    (tmp_path / "puma_ik.c").write_text(files["source"])
    library = tmp_path / "libik.so"
    result = subprocess.run([CC, "-std=c99", "-O2", "-Wall", "-Werror", "-shared", "-fPIC", "-o", str(library),
                             str(tmp_path / "puma_ik.c"), "-lm"], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    lib = ctypes.CDLL(str(library))
    rows = ROBOTS["puma560"][2]
    poses = fk_reference(rows, configurations(rows, 200, seed=5))
    expected, expected_valid = generated_ik("puma560")["ik"](poses)
    double = ctypes.POINTER(ctypes.c_double)
    for pose, want, want_valid in zip(poses, expected, expected_valid):
        t = np.ascontiguousarray(pose.reshape(16))
        q = np.zeros(48)
        valid = np.zeros(8, dtype=np.intc)
        found = lib.puma_ik(t.ctypes.data_as(double), q.ctypes.data_as(double),
                            valid.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        assert found == want_valid.sum() == valid.sum()
        assert np.abs(q.reshape(8, 6) - want).max() < 1e-12


def test_line_follows_one_branch_on_a_straight_line(tmp_path):
    from robotspec.ik.line import line_path
    rows = ROBOTS["planar3r"][2]
    s = solver("planar3r")
    a, b = np.array([PI / 4, -PI / 2, PI / 4]), np.array([0.3, 0.9, -0.4])
    line = line_path(s, fk_reference(rows, a)[0], fk_reference(rows, b)[0], 41, reference=a)
    assert not line.events and len(set(line.branch)) == 1
    poses = fk_reference(rows, line.q)
    start, end = fk_reference(rows, a)[0], fk_reference(rows, b)[0]
    for t, pose in zip(line.t, poses):
        assert np.abs(pose[:3, 3] - (start[:3, 3] + t * (end[:3, 3] - start[:3, 3]))).max() < 1e-9
    yaw = np.unwrap(np.arctan2(poses[:, 1, 0], poses[:, 0, 0]))
    assert np.abs(np.diff(yaw, 2)).max() < 1e-9  # the rotation turns at a constant rate
    assert np.abs(line.q[0] - a).max() < 1e-9
    code, _ = run("sweep", ROOT / "specs/planar-3r.yaml", "--line", "ready,up", "--steps", "11",
                  "-o", tmp_path / "line.rrd", "--quiet")
    assert code == 0 and (tmp_path / "line.rrd").stat().st_size > 0


def test_line_through_the_hole_leaves_the_workspace():
    from robotspec.ik.line import line_path
    s = solver("planar2r")  # l1 = 1, l2 = 0.7: nothing within 0.3 of the base is reachable
    rows = ROBOTS["planar2r"][2]
    line = line_path(s, fk_reference(rows, np.array([0.0, 2.6]))[0], fk_reference(rows, np.array([PI, 2.6]))[0], 41,
                     reference=np.array([0.0, 2.6]))
    kinds = [kind for kind, *_ in line.events]
    assert kinds and kinds[-1] == "leaves"
    _, step, t, where = line.events[-1]
    tip = fk_reference(rows, line.q[-1])[0][:3, 3]
    assert len(line.q) == step and np.hypot(tip[0], tip[1]) >= 0.3 - 1e-9
    # where it leaves: the line's point at that step, inside the hole the arm cannot reach
    start, end = fk_reference(rows, np.array([0.0, 2.6]))[0][:3, 3], fk_reference(rows, np.array([PI, 2.6]))[0][:3, 3]
    assert np.allclose(where, start + t * (end - start), atol=1e-12) and np.hypot(where[0], where[1]) < 0.3


def test_text_numbers_without_rounding_noise():
    spec = ROOT / "specs/planar-3r.yaml"
    pose = [[1, 1e-17, 0, 1.2], [-1e-17, 1, 0, 0.9], [0, 0, 1, 0], [0, 0, 0, 1]]
    code, out = run("ik", spec, "--target", json.dumps(pose), "--format", "json")
    assert code == 0
    document = json.loads(out)
    assert document["target"][0][1] == 1e-17  # JSON keeps the float
    for fmt in ("text", "markdown", "latex"):
        code, out = run("ik", spec, "--target", json.dumps(pose), "--format", fmt)
        printed = "\n".join(line for line in out.splitlines() if "residual" not in line)   # residuals: 1e-17 rad
        assert code == 0 and "1 0 0 1.2" in out and "e-17" not in printed
        lines = [line for line in out.splitlines() if "q1 = " in line]
        assert len(lines) == len(document["solutions"]) == 2
        for line, solution in zip(lines, document["solutions"]):
            values = list(solution["q"].values())
            scale = max(1.0, max(abs(v) for v in values))
            printed = [float(part.split("=")[1].strip(" ,\\")) for part in line.split("]")[1].split(",")]
            assert printed == [0.0 if abs(v) <= 1e-13 * scale else v for v in values]


def test_ur5_derivation_names_its_wrist_singular_families():
    """ik without a target: at q5 = 0 and pi the UR5's q6 step degenerates and the orientation
    fixes only q2 + q3 + q4 +- q6; checked here with the typed DH rows: moving q6 against each of
    q2, q3, q4 at q5 = 0 (pi) leaves R_0^6 as it is, moving q6 alone does not."""
    code, out = run("ik", ROOT / "specs/ur5.yaml", "--format", "json")
    assert code == 0
    families = json.loads(out)["families"]
    assert [(f["at"]["q5"], f["fixed"]) for f in families] == [(0, "q2 + q3 + q4 + q6"),
                                                               (pytest.approx(PI), "q2 + q3 + q4 - q6")]
    rows = ROBOTS["ur5"][2]
    q = np.array([0.4, -1.1, 0.8, 0.3, 0.0, -0.6])
    for q5, sign in ((0.0, 1), (PI, -1)):
        q[4] = q5
        still = fk_reference(rows, q)[0][:3, :3]
        for k in (1, 2, 3):
            step = np.zeros(6)
            step[5], step[k] = 0.3, -0.3 * sign
            assert np.abs(fk_reference(rows, q + step)[0][:3, :3] - still).max() < 1e-12
        alone = np.zeros(6)
        alone[5] = 0.3
        assert np.abs(fk_reference(rows, q + alone)[0][:3, :3] - still).max() > 1e-3
