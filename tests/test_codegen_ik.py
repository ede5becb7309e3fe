"""The generated C ik (robotspec.ik.program) against an independent forward kinematics and the generated NumPy.

The oracle is tests/reference.py's numeric DH (it does not import robotspec) fed the DH rows
typed in tests/test_ik.py from each spec's source. For the PUMA 560, the Stanford arm, the
UR5, the SCARA and the planar 3R and 2R (its task the position only), at 1,000 seeded
random configurations, the C function
compiled with cc -std=c99 -O2 -Wall -Wextra -Werror (skipped without cc):

- ik(fk(q)) contains q (angles mod 2 pi, 1e-9; within 1e-15/sigma_min(J) next to a
  singularity, where two branches meet), every valid solution reproduces the pose to 1e-9,
  and generic poses have the known number of solutions;
- it agrees with the generated NumPy ik(T) solution for solution: the same valid mask, the
  same count, the same values to 1e-12 (angles mod 2 pi);
- the PUMA's wrist flips are (q4 + pi, -q5, q6 + pi) of their partners (the wrist's
  Euler-angle identity, independent of the generator);
- next to the wrist singularity (q5 = 1e-6, 1e-3) and at the pose of q = 0 rounded (the
  rotation's entries exactly 0 and 1) every solution is valid and reproduces the pose, and
  q4 + q6 is that of the configuration; at q5 = 0 of a generic arm configuration too (q4
  free, q6 from a pair with a constant determinant);
- out of reach (10 m away) and with a NaN in the pose no branch is valid, in C as in NumPy.
"""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from robotspec.ik.program import c_source

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_ik import (COUNTS, POSITION_ONLY, ROBOTS, angle_mask, assert_contains, configurations, fk_reference,  # noqa: E402
                     generated_ik, solver, wrapped_difference)

CC = shutil.which("cc") or shutil.which("gcc")
PI = math.pi
NAMES = ["puma560", "stanford", "ur5", "scara", "planar3r", "planar2r"]
BATCH = r"""
int PREFIX_ik(const double T[16], double q[], int valid[]);
void batch(int count, const double *T, double *q, int *valid, int *found)
{
    for (int i = 0; i < count; i++) found[i] = PREFIX_ik(T + 16 * i, q + i * SIZE, valid + i * SOLUTIONS);
}
"""

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")


def strict_library(files: dict, batch: str, directory) -> ctypes.CDLL:
    """Generated ``gen_ik.c`` (its ``files``' source and header) and a ``batch.c`` driver, compiled with
    cc -std=c99 -O2 -Wall -Wextra -Werror into a shared library in ``directory`` and loaded."""
    (directory / "gen_ik.h").write_text(files["header"])
    (directory / "gen_ik.c").write_text(files["source"])
    (directory / "batch.c").write_text(batch)
    library = directory / "libgen.so"
    result = subprocess.run([CC, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC", "-o",
                             str(library), str(directory / "gen_ik.c"), str(directory / "batch.c"), "-lm"],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return ctypes.CDLL(str(library))


class CompiledIK:
    """The generated C of one robot (its robotspec.ik.solve.Solver), compiled into a shared library,
    called on a batch of poses."""

    def __init__(self, s, directory):
        self.k, self.n = s.form.solutions, s.spec.n
        files = c_source(s.form, s.exact.base, s.exact.tool, "gen", "gen_ik.h")
        self.lib = strict_library(files, BATCH.replace("PREFIX", "gen").replace("SIZE", str(self.k * self.n))
                                  .replace("SOLUTIONS", str(self.k)), directory)

    def __call__(self, poses: np.ndarray):
        poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 16)
        count = len(poses)
        q = np.full((count, self.k, self.n), np.nan)
        valid = np.zeros((count, self.k), dtype=np.intc)
        found = np.zeros(count, dtype=np.intc)
        pointer = np.ctypeslib.as_ctypes_type
        self.lib.batch(ctypes.c_int(count), poses.ctypes.data_as(ctypes.POINTER(pointer(np.float64))),
                       q.ctypes.data_as(ctypes.POINTER(pointer(np.float64))),
                       valid.ctypes.data_as(ctypes.POINTER(ctypes.c_int)),
                       found.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        return q, valid.astype(bool), found


_COMPILED: dict = {}


@pytest.fixture
def compiled(tmp_path_factory):
    def get(name: str) -> CompiledIK:
        if name not in _COMPILED:
            _COMPILED[name] = CompiledIK(solver(name), tmp_path_factory.mktemp(f"ik_{name}"))
        return _COMPILED[name]
    return get


def check_solutions(name, q, poses, solutions, valid):
    """ik(fk(q)) contains q; every valid solution reproduces the pose (the independent fk)."""
    rows = ROBOTS[name][2]
    assert_contains(name, rows, q, solutions, valid)
    k = solutions.shape[1]
    again = fk_reference(rows, solutions[valid])
    expected = np.repeat(poses[:, None], k, axis=1)[valid]
    if name in POSITION_ONLY:
        again, expected = again[:, :3, 3], expected[:, :3, 3]
    assert np.abs(again - expected).max() < 1e-9


@pytest.mark.parametrize("name", NAMES)
def test_generated_c_inverts_reference_fk_and_matches_numpy(name, compiled):
    rows = ROBOTS[name][2]
    q = configurations(rows, 1_000, seed=17 + len(name))
    poses = fk_reference(rows, q)
    solutions, valid, found = compiled(name)(poses)
    check_solutions(name, q, poses, solutions, valid)
    assert np.all(found == valid.sum(axis=1))
    if name in COUNTS:
        assert np.all(found == COUNTS[name]), np.bincount(found)
    else:  # UR5: 2, 4, 6 or 8, all 8 at most poses
        assert set(np.unique(found)) <= {2, 4, 6, 8} and np.mean(found == 8) > 0.5
    # solution for solution the generated NumPy
    expected, expected_valid = generated_ik(name)["ik"](poses)
    assert np.array_equal(valid, expected_valid)
    difference = np.abs(wrapped_difference(solutions, expected, angle_mask(rows)))[valid]
    assert difference.max() < 1e-12
    assert np.all(np.isfinite(solutions[valid]))


def test_puma_wrist_flip_partners(compiled):
    rows = ROBOTS["puma560"][2]
    poses = fk_reference(rows, configurations(rows, 500, seed=23))
    solutions, valid, _ = compiled("puma560")(poses)
    names = generated_ik("puma560")["BRANCHES"]
    for k in range(0, 8, 2):
        assert names[k].endswith("wrist no flip") and names[k + 1] == names[k][:-len("no flip")] + "flip"
        plain, flipped = solutions[:, k], solutions[:, k + 1]
        assert np.array_equal(valid[:, k], valid[:, k + 1])
        partner = plain + np.array([0, 0, 0, PI, 0, PI])
        partner[:, 4] = -plain[:, 4]
        assert np.abs(wrapped_difference(flipped, partner, np.ones(6, bool))).max() < 1e-12
        assert np.all((-PI < flipped) & (flipped <= PI))


def wrist_poses(q):
    rows = ROBOTS["puma560"][2]
    return fk_reference(rows, np.array(q, dtype=float))


@pytest.mark.parametrize("lang", ["c", "numpy"])
def test_puma_next_to_and_at_an_exact_wrist_singularity(lang, compiled):
    rows = ROBOTS["puma560"][2]
    ik = compiled("puma560") if lang == "c" else generated_ik("puma560")["ik"]
    # next to q5 = 0 (1e-6, 1e-3); and q = 0, rounded to 12 digits: the rotation's entries exactly 0 and 1
    q = np.array([[0.4, 0.9, -1.2, 0.7, 1e-6, -0.2], [0.4, 0.9, -1.2, 0.7, 1e-3, -0.2], [0.0] * 6])
    poses = wrist_poses(q)
    poses[2] = np.round(poses[2], 12)
    solutions, valid = ik(poses)[:2]
    assert valid.all()
    again = fk_reference(rows, solutions.reshape(-1, 6)).reshape(3, 8, 4, 4)
    assert np.abs(again - poses[:, None]).max() < 1e-9
    for i in range(3):
        arm = np.abs(wrapped_difference(solutions[i, :, :3], q[i, None, :3], np.ones(3, bool))).max(axis=-1) < 1e-9
        assert arm.sum() == 2  # the configuration's arm branch, with and without the wrist flip
        for s in solutions[i][arm]:  # q4 + q6 is that of q (with q5, -q5: the flip adds 2 pi)
            assert abs(math.remainder(s[3] + s[5] - q[i, 3] - q[i, 5], 2 * PI)) < 1e-6


@pytest.mark.parametrize("lang", ["c", "numpy"])
def test_puma_at_the_wrist_singularity(lang, compiled):
    """At q5 = 0 exactly q4 is free (set to 0) and q6 comes from (R_3^5)^T R_3^6 = R_5^6, whose
    pair has the constant determinant -1: every solution still reproduces the pose."""
    rows = ROBOTS["puma560"][2]
    ik = compiled("puma560") if lang == "c" else generated_ik("puma560")["ik"]
    poses = wrist_poses([[0.4, 0.9, -1.2, 0.7, 0.0, -0.2]])
    solutions, valid = ik(poses)[:2]
    assert valid.all()
    assert np.abs(fk_reference(rows, solutions[0]) - poses[0]).max() < 1e-9


@pytest.mark.parametrize("name", NAMES)
def test_out_of_reach_agrees_with_numpy(name, compiled):
    """Poses moved away from the base (positions times 3; 10 m away, beyond every arm's reach but
    the Stanford arm's stroke) or with a NaN: C and NumPy flag the same branches invalid, and a
    valid one still reproduces its pose."""
    rows = ROBOTS[name][2]
    poses = fk_reference(rows, configurations(rows, 200, seed=31))
    far = np.concatenate([poses, poses, poses[:5]])
    far[:200, :3, 3] *= 3.0
    far[200:400, :3, 3] *= 10.0 / np.linalg.norm(far[200:400, :3, 3], axis=-1, keepdims=True)
    far[400:, 0, 3] = np.nan
    solutions, valid, found = compiled(name)(far)
    expected, expected_valid = generated_ik(name)["ik"](far)
    assert np.array_equal(valid, expected_valid) and np.all(found == valid.sum(axis=1))
    assert not valid[400:].any()  # no pose at all: nothing
    if name != "stanford":  # its stroke d3 reaches any distance
        assert not valid[200:400].any()  # 10 m away: nothing
    if valid.any():
        again = fk_reference(rows, solutions[valid])
        expected = np.repeat(far[:, None], valid.shape[1], axis=1)[valid]
        if name in POSITION_ONLY:
            again, expected = again[:, :3, 3], expected[:, :3, 3]
        assert np.abs(again - expected).max() < 1e-9
