"""The elimination as generated C (robotspec.ik.elimination_c), compiled with cc -std=c99 -Wall -Wextra -Werror.

Arms with no closed form: the seed's Q6 arm at issue 25's values (its chain read from the
compiled spec) and the typed RPRPRR arm of tests/test_ik_prismatic.py (two prismatic joints).
The oracle: tests/reference.py's fk of the arms' DH rows, typed in the tests. At 200 seeded
configurations the C's solutions contain q, every one reproduces the pose to 1e-9, and the
count a pose equals the NumPy path's (robotspec.ik.elimination's roots, Newton-polished here
and kept when they reproduce the pose: the same set, found independently of the C).
"""

from __future__ import annotations

import ctypes
import os
import subprocess
import sys

import numpy as np
import pytest

from robotspec.ik.elimination import Elimination
from robotspec.ik.elimination_c import c_files

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_codegen_ik import BATCH, CC, strict_library  # noqa: E402
from test_ik import PI, P, fk_reference  # noqa: E402
from test_ik_elimination import SEED_Q6_ROWS, SEED_SETS, UR5_CALIBRATED  # noqa: E402
from test_ik_prismatic import ARMS, configurations, difference, polished, typed_chain  # noqa: E402

pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def compiled(elimination: Elimination, directory):
    files = c_files(elimination, "gen", "gen_ik.h")
    lib = strict_library(files, BATCH.replace("PREFIX", "gen").replace("SIZE", "144").replace("SOLUTIONS", "24"),
                         directory)

    def ik(poses):
        poses = np.ascontiguousarray(poses, dtype=np.float64).reshape(-1, 16)
        q = np.full((len(poses), 24, 6), np.nan)
        valid = np.zeros((len(poses), 24), dtype=np.intc)
        found = np.zeros(len(poses), dtype=np.intc)
        double = ctypes.POINTER(ctypes.c_double)
        lib.batch(ctypes.c_int(len(poses)), poses.ctypes.data_as(double), q.ctypes.data_as(double),
                  valid.ctypes.data_as(ctypes.POINTER(ctypes.c_int)), found.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        return q, valid.astype(bool), found
    return ik


def seed_elimination() -> Elimination:
    from robotspec.compile.kinematics import compile_kinematics
    from robotspec.ik.elimination import chain_of
    from robotspec.spec.configuration import parse_overrides
    from robotspec.spec.loader import load_spec
    spec = load_spec(os.path.join(ROOT, "specs", "seed-q6-arm.yaml"))
    chain = chain_of(compile_kinematics(spec, spec.parameter_values(parse_overrides(spec, SEED_SETS))), 6)
    return Elimination(chain)


@pytest.mark.parametrize("name", ["seedq6", "rprprr"])
def test_generated_c_elimination_inverts_reference_fk(name, tmp_path):
    rows = SEED_Q6_ROWS if name == "seedq6" else ARMS[name]
    elimination = seed_elimination() if name == "seedq6" else Elimination(typed_chain(rows))
    ik = compiled(elimination, tmp_path)
    q = configurations(rows, 200, 21) if any(row[0] == P for row in rows) else \
        np.random.default_rng(21).uniform(-PI, PI, (200, 6))
    poses = fk_reference(rows, q)
    solutions, valid, found = ik(poses)
    assert np.array_equal(valid.sum(axis=1), found)
    distance = np.where(valid, np.abs(difference(rows, solutions, q[:, None])).max(axis=-1), np.inf).min(axis=1)
    assert distance.max() < 1e-9, np.sort(distance)[-5:]
    assert np.abs(fk_reference(rows, solutions[valid]) - np.repeat(poses[:, None], 24, 1)[valid]).max() < 1e-9
    roots, real = elimination.candidates(poses)
    numpy_q, numpy_valid = polished(elimination.chain, poses, roots, real)
    for row in range(len(poses)):
        distinct = []
        for x in numpy_q[row][numpy_valid[row]]:
            if not any(np.abs(difference(rows, x, other)).max() < 1e-7 for other in distinct):
                distinct.append(x)
        assert len(distinct) == found[row], (row, len(distinct), found[row])


def test_generated_c_deflates_a_calibrated_ur5(tmp_path):
    """The calibrated UR5's typed rows (N(y) of rank 8 at the spurious roots: a 16 x 16 problem left after
    deflation, where the seed's arm leaves 12 x 12): at 60 seeded configurations the C's solutions contain q,
    reproduce the reference fk's pose to 1e-9, and number as many a pose as the NumPy batch's (Elimination.solve)."""
    elimination = Elimination(typed_chain(UR5_CALIBRATED))
    ik = compiled(elimination, tmp_path)
    q = np.random.default_rng(23).uniform(-PI, PI, (60, 6))
    poses = fk_reference(UR5_CALIBRATED, q)
    solutions, valid, found = ik(poses)
    distance = np.where(valid, np.abs(np.remainder(solutions - q[:, None] + PI, 2 * PI) - PI).max(-1), np.inf).min(axis=1)
    assert distance.max() < 1e-9, np.sort(distance)[-5:]
    assert np.abs(fk_reference(UR5_CALIBRATED, solutions[valid]) - np.repeat(poses[:, None], 24, 1)[valid]).max() < 1e-9
    assert np.array_equal(found, elimination.solve(poses)[1].sum(axis=1))


def test_command_writes_the_elimination_as_c(tmp_path):
    """``codegen --what ik --lang c`` on an arm without a closed form (the seed's Q6 arm with --set) writes the
    elimination's C; it compiles on its own and inverts the reference fk."""
    from typer.testing import CliRunner
    from robotspec.cli import app
    arguments = ["codegen", os.path.join(ROOT, "specs", "seed-q6-arm.yaml"), "--what", "ik",
                 *[x for s in SEED_SETS for x in ("--set", s)]]
    result = CliRunner().invoke(app, [*arguments, "--lang", "c", "--prefix", "gen", "-o", str(tmp_path / "gen_ik.c")])
    assert result.exit_code == 0, result.output
    (tmp_path / "batch.c").write_text(BATCH.replace("PREFIX", "gen").replace("SIZE", "144").replace("SOLUTIONS", "24"))
    library = tmp_path / "libgen.so"
    subprocess.run([CC, "-std=c99", "-O2", "-shared", "-fPIC", "-o", str(library), str(tmp_path / "gen_ik.c"),
                    str(tmp_path / "batch.c"), "-lm"], check=True)
    lib = ctypes.CDLL(str(library))
    q = np.random.default_rng(5).uniform(-PI, PI, (20, 6))
    poses = np.ascontiguousarray(fk_reference(SEED_Q6_ROWS, q)).reshape(-1, 16)
    solutions = np.full((20, 24, 6), np.nan)
    valid = np.zeros((20, 24), dtype=np.intc)
    found = np.zeros(20, dtype=np.intc)
    double = ctypes.POINTER(ctypes.c_double)
    lib.batch(ctypes.c_int(20), poses.ctypes.data_as(double), solutions.ctypes.data_as(double),
              valid.ctypes.data_as(ctypes.POINTER(ctypes.c_int)), found.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
    distance = np.where(valid.astype(bool), np.abs(np.remainder(solutions - q[:, None] + PI, 2 * PI) - PI).max(-1),
                        np.inf).min(axis=1)
    assert distance.max() < 1e-9


def test_command_writes_the_elimination_as_a_numpy_batch(tmp_path):
    """``codegen --what ik --lang numpy`` on the seed's Q6 arm writes a module of its own (NumPy only): on 40 seeded
    poses of the reference fk its batch ik(T) contains each q, every solution reproduces the pose to 1e-9 by the
    reference fk, and the count a pose equals the library path's (Solver.eliminated, polished on the spec's kinematics)."""
    import importlib.util
    from typer.testing import CliRunner
    from robotspec.cli import app
    from robotspec.ik.solve import Solver
    from robotspec.spec.configuration import parse_overrides
    from robotspec.spec.loader import load_spec
    path = os.path.join(ROOT, "specs", "seed-q6-arm.yaml")
    result = CliRunner().invoke(app, ["codegen", path, "--what", "ik", *[x for s in SEED_SETS for x in ("--set", s)],
                                      "--lang", "numpy", "-o", str(tmp_path / "seed_ik.py")])
    assert result.exit_code == 0, result.output
    text = (tmp_path / "seed_ik.py").read_text()
    assert "import robotspec" not in text and "from robotspec" not in text
    spec = importlib.util.spec_from_file_location("seed_ik", tmp_path / "seed_ik.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["seed_ik"] = module           # its dataclasses look their module up
    try:
        spec.loader.exec_module(module)
    finally:
        del sys.modules["seed_ik"]
    q = np.random.default_rng(8).uniform(-PI, PI, (40, 6))
    poses = fk_reference(SEED_Q6_ROWS, q)
    solutions, valid = module.ik(poses)
    distance = np.where(valid, np.abs(np.remainder(solutions - q[:, None] + PI, 2 * PI) - PI).max(-1), np.inf).min(axis=1)
    assert distance.max() < 1e-9
    assert np.abs(fk_reference(SEED_Q6_ROWS, solutions[valid]) - np.repeat(poses[:, None], solutions.shape[1], 1)[valid]).max() < 1e-9
    robot = load_spec(path)
    _, library_valid = Solver(robot, parse_overrides(robot, SEED_SETS)).eliminated(poses)
    assert np.array_equal(valid.sum(axis=1), library_valid.sum(axis=1))
    one, one_valid = module.ik(poses[0])
    assert one.shape == (1,) + solutions.shape[1:] and one_valid.sum() == valid[0].sum()
