"""Generated inverse kinematics of 7-joint arms per arm angle or held-joint value (codegen --what ik --swivel,
--free NAME), C and NumPy, beside the library path and the numeric multi-start, in one run.

    python bench/bench_ik_redundant.py [--count 10000] [--numeric 20] [--cc cc]

For each arm, --count seeded configurations, their poses by tests/reference.py's fk of typed DH rows
(the iiwa 14's standard rows, the Panda's modified rows with the 0.107 m flange; Pinocchio's of the
xArm7 URDF of example-robot-data), and each pose solved
at the configuration's own arm angle or held value:

- iiwa-like SRS, --swivel: the generated C (PREFIX_ik(T, psi, q, valid), cc -O2, a loop over the poses
  in C, called once through ctypes), the generated NumPy ik(T, psi) on the batch, robotspec.ik.swivel's
  SRS.solve one pose at a time (ik --swivel's core, before its fk checks);
- iiwa-like with q1 held (its six's closed form) and the Panda with q7 held (the elimination's C):
  --free q1 / --free q7, C and NumPy likewise, and for the Panda robotspec's Solver.solve_family
  (ik --free q7=V) on --numeric poses; the xArm7 URDF with joint7 held, its C;
- the numeric multi-start (damped least squares from 32 seeded starts, every joint moving,
  robotspec.ik.solve.Solver.dls) on --numeric poses.

Each line: CPU time per pose (time.process_time), the share of poses whose solutions contain the
configuration (1e-9), solutions a pose, the largest pose error of any valid solution.
"""

from __future__ import annotations

import argparse
import ctypes
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "bench"))

from bench_ik_arms import numeric  # noqa: E402  (the many-start search, timed the same way)
from example_robots import PinocchioFK, urdf  # noqa: E402
from test_codegen_ik_redundant import panda_reference  # noqa: E402
from test_ik import PI, fk_reference  # noqa: E402
from test_ik_prismatic import spec_text, typed_chain  # noqa: E402
from test_ik_swivel import IIWA, arm_angle  # noqa: E402

from robotspec.ik import held_code, swivel_code  # noqa: E402
from robotspec.ik.held import held_six  # noqa: E402
from robotspec.ik.solve import Solver  # noqa: E402
from robotspec.ik.swivel import srs_of  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402


def wrapped(d):
    return np.remainder(d + PI, 2 * PI) - PI


def compiled(files: dict, cc: str, directory: Path, slots: int):
    """The generated C with a batch loop, ik(T (N, 4, 4), x (N,)) -> (q, valid, CPU seconds of the call)."""
    (directory / "gen_ik.h").write_text(files["header"])
    (directory / "gen_ik.c").write_text(files["source"])
    (directory / "batch.c").write_text(
        '#include "gen_ik.h"\nvoid batch(int count, const double *T, const double *x, double *q, int *valid)\n{\n'
        f"    for (int i = 0; i < count; i++) gen_ik(T + 16 * i, x[i], q + {slots * 7} * i, valid + {slots} * i);\n}}\n")
    library = directory / "libgen.so"
    subprocess.run([cc, "-std=c99", "-O2", "-shared", "-fPIC", "-o", str(library), str(directory / "gen_ik.c"),
                    str(directory / "batch.c"), "-lm"], check=True)
    lib = ctypes.CDLL(str(library))

    def ik(poses, x):
        poses = np.ascontiguousarray(poses, dtype=np.float64)
        x = np.ascontiguousarray(x, dtype=np.float64)
        q = np.zeros((len(poses), slots, 7))
        valid = np.zeros((len(poses), slots), dtype=np.intc)
        double = ctypes.POINTER(ctypes.c_double)
        start = time.process_time()
        lib.batch(ctypes.c_int(len(poses)), poses.ctypes.data_as(double), x.ctypes.data_as(double),
                  q.ctypes.data_as(double), valid.ctypes.data_as(ctypes.POINTER(ctypes.c_int)))
        return q, valid.astype(bool), time.process_time() - start
    return ik


def report(label: str, seconds: float, q, valid, poses, fk, configurations) -> None:
    count = len(poses)
    distance = np.where(valid, np.abs(wrapped(q - configurations[:, None])).max(axis=-1), np.inf).min(axis=1)
    error = np.abs(fk(q[valid]) - np.repeat(poses[:, None], q.shape[1], 1)[valid]).max()
    print(f"{label:48s} {seconds / count * 1e6:9.2f} us/pose  contains q {np.mean(distance < 1e-9):8.4%}  "
          f"solutions a pose {valid.sum(1).mean():5.2f}  largest pose error {error:.1e}")


def held_c(label: str, solver: Solver, joint: str, cc: str, directory: Path, poses, q, fk):
    """Time and report the generated C of ``codegen --what ik --free JOINT`` (the held joint's value, q's
    column, a run-time argument) on the poses; returns the held six (robotspec.ik.held.held_six)."""
    six = held_six(solver, joint, None)
    (directory / joint).mkdir()
    files = held_code.c_files(six, solver.spec.name, solver.spec.coordinate_names, "gen", "gen_ik.h")
    slots = int(files["header"].split("GEN_IK_SOLUTIONS ")[1].split()[0])
    column = list(solver.spec.coordinate_names).index(joint)
    solutions, valid, seconds = compiled(files, cc, directory / joint, slots)(poses, q[:, column])
    report(f"{label} --free {joint} ({six.method}): generated C", seconds, solutions, valid, poses, fk, q)
    return six


def module(source: str) -> dict:
    namespace: dict = {}
    exec(compile(source, "<generated>", "exec"), namespace)
    return namespace


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--count", type=int, default=10_000)
    parser.add_argument("--numeric", type=int, default=20)
    parser.add_argument("--cc", default=shutil.which("cc") or "gcc")
    args = parser.parse_args()
    n = args.count
    directory = Path(tempfile.mkdtemp())
    (directory / "iiwa.yaml").write_text(spec_text("iiwa", IIWA))
    iiwa = Solver(load_spec(str(directory / "iiwa.yaml")))
    names = iiwa.spec.coordinate_names
    fk_iiwa = lambda x: fk_reference(IIWA, x)  # noqa: E731

    q = np.random.default_rng(14).uniform(-2.8, 2.8, (n, 7))
    poses = fk_reference(IIWA, q)
    psi = np.array([arm_angle(row) for row in q])
    srs = srs_of(typed_chain(IIWA))
    (directory / "swivel").mkdir()
    c_ik = compiled(swivel_code.c_files(srs, "iiwa", names, "gen", "gen_ik.h"), args.cc, directory / "swivel", 8)
    solutions, valid, seconds = c_ik(poses, psi)
    report("iiwa-like --swivel: generated C", seconds, solutions, valid, poses, fk_iiwa, q)
    numpy_ik = module(swivel_code.numpy_source(srs, "iiwa", names))["ik"]
    start = time.process_time()
    solutions, valid = numpy_ik(poses, psi)
    report("iiwa-like --swivel: generated NumPy (batch)", time.process_time() - start, solutions, valid, poses,
           fk_iiwa, q)
    start = time.process_time()
    for pose, angle in zip(poses, psi):
        srs.solve(pose, angle)
    print(f"{'iiwa-like --swivel: SRS.solve, one pose at a time':48s} {(time.process_time() - start) / n * 1e6:9.2f} us/pose")

    six = held_six(iiwa, "q1", None)
    (directory / "q1").mkdir()
    c_ik = compiled(held_code.c_files(six, "iiwa", names, "gen", "gen_ik.h"), args.cc, directory / "q1", 8)
    solutions, valid, seconds = c_ik(poses, q[:, 0])
    report(f"iiwa-like --free q1 ({six.method}): generated C", seconds, solutions, valid, poses, fk_iiwa, q)
    numpy_ik = module(held_code.numpy_source(six, "iiwa", names))["ik"]
    start = time.process_time()
    solutions, valid = numpy_ik(poses, q[:, 0])
    report("iiwa-like --free q1: generated NumPy (batch)", time.process_time() - start, solutions, valid, poses,
           fk_iiwa, q)
    print(f"{'iiwa-like numeric multi-start (32 starts)':48s} "
          f"{numeric(iiwa, poses[:args.numeric]) / args.numeric * 1e6:9.2f} us/pose")

    panda = Solver(load_spec(str(ROOT / "specs" / "panda.yaml")))
    q = np.random.default_rng(15).uniform(-2.5, 2.5, (n, 7))
    poses = panda_reference(q)
    six = held_c("Panda", panda, "q7", args.cc, directory, poses, q, panda_reference)
    numpy_ik = module(held_code.numpy_source(six, "panda", panda.spec.coordinate_names))["ik"]
    start = time.process_time()
    solutions, valid = numpy_ik(poses, q[:, 6])
    report("Panda --free q7: generated NumPy (batch)", time.process_time() - start, solutions, valid, poses,
           panda_reference, q)
    start = time.process_time()
    for pose, value in zip(poses[:args.numeric], q[:args.numeric, 6]):
        panda.solve_family(pose, "q7", [value])
    print(f"{'Panda ik --free q7=V (Solver.solve_family)':48s} "
          f"{(time.process_time() - start) / args.numeric * 1e6:9.2f} us/pose")
    print(f"{'Panda numeric multi-start (32 starts)':48s} "
          f"{numeric(panda, poses[:args.numeric]) / args.numeric * 1e6:9.2f} us/pose")

    path = urdf("xarm7", directory)
    xarm = Solver(load_spec(str(path)))
    fk = PinocchioFK(path, "link7", xarm.spec.coordinate_names)
    q = np.random.default_rng(16).uniform(-2.5, 2.5, (n, 7))
    poses = fk(q)
    held_c("xArm7 URDF", xarm, "joint7", args.cc, directory, poses, q, fk)


if __name__ == "__main__":
    main()
