"""Generated inverse kinematics of 7-joint arms: the arm angle (codegen --what ik --swivel) and a held
joint (--free NAME, its value an argument; --free NAME=VALUE baked), NumPy and C (cc -std=c99 -Wall
-Wextra -Werror).

Arms: the iiwa 14's standard DH rows typed in tests/test_ik_swivel.py (an SRS arm; with q1 held the other
six have a spherical wrist, so their closed form is generated) and the Panda (specs/panda.yaml, its
modified DH rows typed here from Franka's table; with q7 held the six have no closed form and the
elimination's C is wrapped). The oracles: tests/reference.py's fk of the typed rows; the seeded
configuration itself (its arm angle computed here from its frames, its q1 or q7 the held value); the
library path (robotspec ik --swivel: robotspec.ik.swivel with fk checks; ik --free: the elimination of the
chain locked at the value, or for the iiwa's q1 the swivel method at each solution's arm angle, a
different method). Every solution reproduces the pose to 1e-10 and the sets are equal.
"""

from __future__ import annotations

import ctypes
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from robotspec.ik import held_code, swivel_code
from robotspec.ik.held import held_six
from robotspec.ik.solve import Solver
from robotspec.ik.swivel import srs_of
from robotspec.spec.loader import load_spec

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference as ref  # noqa: E402
from test_codegen_ik import CC, strict_library  # noqa: E402
from test_ik import PI, R, fk_reference  # noqa: E402
from test_ik_prismatic import spec_text, typed_chain  # noqa: E402
from test_ik_swivel import IIWA, arm_angle  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PANDA = [(R, 0, 0, 0.333, 0), (R, 0, -PI / 2, 0, 0), (R, 0, PI / 2, 0.316, 0), (R, 0.0825, PI / 2, 0, 0),
         (R, -0.0825, -PI / 2, 0.384, 0), (R, 0, PI / 2, 0, 0), (R, 0.088, PI / 2, 0, 0)]
"""Franka's modified DH (a_(i-1), alpha_(i-1), d_i), the flange 0.107 along z as the tool."""


def panda_reference(q: np.ndarray) -> np.ndarray:
    links = [ref.SerialLink(joint=j, a=a, alpha=alpha, d=d, theta=theta) for j, a, alpha, d, theta in PANDA]
    model = ref.SerialRobot(links, convention="modified", tool=ref.transl(0, 0, 0.107))
    return np.array([ref.fkine(model, row) for row in np.atleast_2d(q)])


def wrapped(x: np.ndarray) -> np.ndarray:
    return np.remainder(x + PI, 2 * PI) - PI


def same_sets(a: np.ndarray, b: np.ndarray) -> bool:
    """Two lists of configurations (k, 7) are one set (angles mod 2 pi, to 1e-7)."""
    if len(a) != len(b):
        return False
    d = np.abs(wrapped(a[:, None] - b[None])).max(axis=-1)
    return bool(np.all(d.min(axis=1) < 1e-7) and np.all(d.min(axis=0) < 1e-7))


def compiled(files: dict, directory, call: str, slots: int, argument: bool):
    """The C ``gen_ik`` in a shared library with a batch loop; ik(T (N, 4, 4), x (N,)) -> (q, valid, found)."""
    extra = ", x[i]" if argument else ""
    lib = strict_library(files, '#include "gen_ik.h"\n'
                         "void batch(int count, const double *T, const double *x, double *q, int *valid, int *found)\n{\n"
                         f"    for (int i = 0; i < count; i++) found[i] = {call}(T + 16 * i{extra}, q + {slots * 7} * i, "
                         f"valid + {slots} * i);\n"
                         "    (void)x;\n}\n", directory)

    def ik(poses, x=None):
        poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 16)
        x = np.ascontiguousarray(np.zeros(len(poses)) if x is None else x, dtype=np.float64)
        q = np.zeros((len(poses), slots, 7))
        valid = np.zeros((len(poses), slots), dtype=np.intc)
        found = np.zeros(len(poses), dtype=np.intc)
        double = ctypes.POINTER(ctypes.c_double)
        lib.batch(ctypes.c_int(len(poses)), poses.ctypes.data_as(double), x.ctypes.data_as(double),
                  q.ctypes.data_as(double), valid.ctypes.data_as(ctypes.POINTER(ctypes.c_int)),
                  found.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        assert np.array_equal(valid.sum(axis=1), found)
        return q, valid.astype(bool)
    return ik


def module(source: str) -> dict:
    namespace: dict = {}
    exec(compile(source, "<generated>", "exec"), namespace)
    return namespace


def check(q, valid, poses, fk, configurations, count=None):
    """Every valid solution reproduces its pose to 1e-10; each pose's solutions contain its configuration."""
    assert valid.any(axis=1).all()
    if count is not None:
        assert (valid.sum(axis=1) == count).all(), valid.sum(axis=1)
    reproduced = fk(q[valid]) - np.repeat(poses[:, None], q.shape[1], 1)[valid]
    assert np.abs(reproduced).max() < 1e-10
    distance = np.where(valid, np.abs(wrapped(q - configurations[:, None])).max(axis=-1), np.inf).min(axis=1)
    assert distance.max() < 1e-9, np.sort(distance)[-3:]


def iiwa_spec(tmp_path) -> str:
    path = tmp_path / "iiwa.yaml"
    path.write_text(spec_text("iiwa", IIWA))
    return str(path)


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_swivel_code_numpy_and_c_match_the_library(tmp_path):
    srs = srs_of(typed_chain(IIWA))
    names = [f"q{i}" for i in range(1, 8)]
    numpy_ik = module(swivel_code.numpy_source(srs, "iiwa", names))["ik"]
    c_ik = compiled(swivel_code.c_files(srs, "iiwa", names, "gen", "gen_ik.h"), tmp_path, "gen_ik", 8, True)
    q = np.random.default_rng(5).uniform(-2.8, 2.8, (100, 7))
    poses = fk_reference(IIWA, q)
    psi = np.array([arm_angle(row) for row in q])
    for solutions, valid in (numpy_ik(poses, psi), c_ik(poses, psi)):
        check(solutions, valid, poses, lambda x: fk_reference(IIWA, x), q, count=8)
        assert all(abs(wrapped(arm_angle(x) - a)) < 1e-9 for x, a in zip(solutions[valid], np.repeat(psi, 8)))
    # another arm angle: the C's set is the library path's (robotspec ik --swivel), pose by pose
    solver = Solver(load_spec(iiwa_spec(tmp_path)))
    other, other_valid = c_ik(poses[:10], np.full(10, 0.3))
    for pose, found, ok in zip(poses[:10], other, other_valid):
        library = np.array([s.q for s in solver.solve_swivel(pose, [0.3]).solutions])
        assert same_sets(found[ok], library)
    assert np.abs(fk_reference(IIWA, other[other_valid]) - np.repeat(poses[:10, None], 8, 1)[other_valid]).max() < 1e-10


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_free_first_joint_closed_form_code(tmp_path):
    """The iiwa with q1 held at run time: the six's closed form; its solutions lie on the swivel method's."""
    solver = Solver(load_spec(iiwa_spec(tmp_path)))
    six = held_six(solver, "q1", None)
    assert six.method == "closed form"
    files = held_code.c_files(six, "iiwa", solver.spec.coordinate_names, "gen", "gen_ik.h")
    assert "#define GEN_IK_SOLUTIONS 8" in files["header"]
    c_ik = compiled(files, tmp_path, "gen_ik", 8, True)
    numpy_ik = module(held_code.numpy_source(six, "iiwa", solver.spec.coordinate_names))["ik"]
    q = np.random.default_rng(6).uniform(-2.8, 2.8, (100, 7))
    poses = fk_reference(IIWA, q)
    numpy_q, numpy_valid = numpy_ik(poses, q[:, 0])
    c_q, c_valid = c_ik(poses, q[:, 0])
    for solutions, valid in ((numpy_q, numpy_valid), (c_q, c_valid)):
        check(solutions, valid, poses, lambda x: fk_reference(IIWA, x), q, count=8)
        assert np.all(solutions[..., 0][valid] == np.repeat(q[:, :1], 8, 1)[valid])
    assert np.array_equal(numpy_valid, c_valid) and np.abs(numpy_q - c_q)[c_valid].max() < 1e-12
    srs = srs_of(typed_chain(IIWA))
    for pose, found, ok in zip(poses[:10], c_q[:10], c_valid[:10]):
        for x in found[ok]:            # the swivel method at the solution's own arm angle contains it
            at = np.array([y for y, _ in srs.solve(pose, arm_angle(x))])
            assert np.abs(wrapped(at - x)).max(axis=-1).min() < 1e-9
    # robotspec ik --free q1=V (the elimination is singular there: the same closed form, polished, fk-checked)
    family = solver.solve_family(poses[0], "q1", [q[0, 0]])
    assert family.method == "closed form, q1 held"
    assert same_sets(np.array([s.q for s in family.solutions]), c_q[0][c_valid[0]])


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_free_last_joint_elimination_code_matches_the_library(tmp_path):
    """The Panda with q7 held at run time: the elimination's C at q7 = 0 behind the pose transform; the
    library path locks the chain at each value instead."""
    solver = Solver(load_spec(os.path.join(ROOT, "specs", "panda.yaml")))
    six = held_six(solver, "q7", None)
    assert six.method == "elimination"
    names = solver.spec.coordinate_names
    files = held_code.c_files(six, "panda", names, "gen", "gen_ik.h")
    slots = int(files["header"].split("GEN_IK_SOLUTIONS ")[1].split()[0])
    c_ik = compiled(files, tmp_path, "gen_ik", slots, True)
    numpy_ik = module(held_code.numpy_source(six, "panda", names))["ik"]
    q = np.random.default_rng(7).uniform(-2.5, 2.5, (5, 7))
    poses = panda_reference(q)
    c_q, c_valid = c_ik(poses, q[:, 6])
    numpy_q, numpy_valid = numpy_ik(poses, q[:, 6])
    check(c_q, c_valid, poses, panda_reference, q)
    check(numpy_q, numpy_valid, poses, panda_reference, q)
    for k, pose in enumerate(poses):
        family = solver.solve_family(pose, "q7", [q[k, 6]])
        library = np.array([s.q for s in family.solutions])
        assert same_sets(c_q[k][c_valid[k]], library) and same_sets(numpy_q[k][numpy_valid[k]], library)


def test_free_middle_joint_baked_and_refusals(tmp_path, cli):
    """--free q4=VALUE bakes a middle joint (the chain locked there, as ik --free); a run-time middle joint,
    --swivel on a non-SRS arm, several baked values and --free without --what ik are refused: exit 2 with
    the reason, no traceback (robotspec.cli.main as a user runs it)."""
    panda = os.path.join(ROOT, "specs", "panda.yaml")
    result = cli("codegen", panda, "--what", "ik", "--free", "q4=-2.356")
    assert result.status == 0, result
    ik = module(result.stdout)["ik"]
    q = np.array([[0.3, -0.4, 0.5, -2.356, 0.6, 1.7, -0.2]])
    pose = panda_reference(q)[0]
    found, valid = ik(pose)
    check(found[None], valid[None], pose[None], panda_reference, q)
    assert np.all(found[valid][:, 3] == -2.356)
    for arguments, words in ((["--what", "ik", "--free", "q4"], "give its value, --free q4=VALUE"),
                             (["--what", "ik", "--swivel"], "is not one"),
                             (["--what", "fk", "--free", "q7"], "goes with --what ik"),
                             (["--what", "ik", "--free", "q7=1,2"], "bakes one value")):
        result = cli("codegen", panda, *arguments)
        assert result.status == 2 and words in result.stderr and "Traceback" not in result.stderr, result


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_hostile_name_in_generated_swivel(tmp_path, cli):
    """The robot's name reaches the swivel's NumPy docstring and C comments through the escapes: the module
    imports and runs nothing, the C compiles and defines PREFIX_ik only."""
    from test_codegen_security import HOSTILE, files_in
    text, prefix = HOSTILE[0]
    spec = tmp_path / "iiwa.yaml"
    spec.write_text(spec_text("iiwa", IIWA).replace("name: iiwa", f"name: {json.dumps(text)}"))
    work = tmp_path / "work"
    work.mkdir()
    for lang, target in (("numpy", "generated_ik.py"), ("c", "ik.c")):
        assert cli("codegen", spec, "--what", "ik", "--swivel", "--lang", lang, "-o", work / target).status == 0
    before = files_in(work)
    script = "import sys; sys.path.insert(0, '.'); import generated_ik as m; print(m.__doc__.split(': inverse')[0])"
    imported = subprocess.run([sys.executable, "-B", "-c", script], cwd=work, capture_output=True, text=True)
    assert imported.returncode == 0 and imported.stdout.rstrip("\n") == text, imported
    compiled = subprocess.run([CC, "-std=c99", "-Wall", "-Werror", "-c", "-o", "ik.o", "ik.c"], cwd=work,
                              capture_output=True, text=True)
    assert compiled.returncode == 0, compiled.stderr
    (work / "ik.o").unlink()
    assert files_in(work) == before and f"int {prefix}_ik(" in (work / "ik.h").read_text()
