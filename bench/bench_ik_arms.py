"""Inverse kinematics of the arms issue 21 left: five-axis, prismatic, SRS (in one run, beside the numeric search).

    python bench/bench_ik_arms.py [--count 10000] [--numeric 20]

For each arm, --count seeded configurations, their poses by an independent forward kinematics
(Pinocchio's of the so100 URDF, tests/reference.py's of the typed DH rows), and:

- so100 (gripper locked, five axes): the closed form on the batch (robotspec.ik.solve.Solver.closed_form),
  ik(fk(q)) containing q, the largest pose error of any solution; then targets turned 0.3 rad off
  the reachable set, solved one at a time at the nearest reachable orientation (Solver.solve);
- RRPRRR (typed, a prismatic third joint, no closed form): the elimination on the batch
  (Elimination.candidates on the typed chain, before polishing) with containment;
- iiwa-like SRS (typed iiwa 14 rows): every solution at the configuration's own arm angle
  (robotspec.ik.swivel.SRS.solve_many on the batch), containment and the count a psi (the generated
  C and NumPy of it: bench/bench_ik_redundant.py);
- beside each, the numeric multi-start a 6-direction arm without these methods gets (damped least
  squares from 32 seeded starts, robotspec.ik.solve.Solver.dls) on --numeric poses.

CPU times (time.process_time) per pose.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from example_robots import PinocchioFK, urdf  # noqa: E402
from test_ik import PI, fk_reference  # noqa: E402
from test_ik_prismatic import ARMS, configurations, typed_chain  # noqa: E402
from test_ik_swivel import IIWA, arm_angle  # noqa: E402

from robotspec.ik.elimination import Elimination  # noqa: E402
from robotspec.ik.solve import Solver  # noqa: E402
from robotspec.ik.swivel import srs_of  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402


def wrapped(d):
    return np.remainder(d + PI, 2 * PI) - PI


def per_pose(seconds: float, count: int) -> str:
    return f"{seconds / count * 1e6:10.1f} us/pose"


def numeric(solver: Solver, poses: np.ndarray) -> float:
    start = time.process_time()
    for pose in poses:
        seeds = np.random.default_rng(0).uniform(-PI, PI, (32, solver.spec.n))
        solver.dls(pose, seeds, 200, 1e-14, list(range(solver.spec.n)))
    return time.process_time() - start


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--count", type=int, default=10_000)
    parser.add_argument("--numeric", type=int, default=20)
    args = parser.parse_args()
    n = args.count

    path = urdf("so100", Path(tempfile.mkdtemp()), ("gripper",))
    solver = Solver(load_spec(path))
    fk = PinocchioFK(path, "jaw", solver.spec.coordinate_names)
    q = np.random.default_rng(100).uniform(-2.5, 2.5, (n, 5))
    poses = fk(q)
    start = time.process_time()
    solutions, valid = solver.closed_form(poses)
    seconds = time.process_time() - start
    distance = np.where(valid, np.abs(wrapped(solutions - q[:, None])).max(axis=-1), np.inf).min(axis=1)
    error = np.abs(fk(solutions[valid]) - np.repeat(poses[:, None], 4, 1)[valid]).max()
    print(f"so100 closed form (NumPy batch)  {per_pose(seconds, n)}  contains q: {np.mean(distance < 1e-9):.4%}"
          f"  largest pose error {error:.1e}  solutions a pose {valid.sum(1).mean():.2f}")
    rng = np.random.default_rng(7)
    turned = poses[:200].copy()
    for pose in turned:
        w = rng.normal(size=3)
        from scipy.spatial.transform import Rotation
        pose[:3, :3] = Rotation.from_rotvec(0.3 * w / np.linalg.norm(w)).as_matrix() @ pose[:3, :3]
    start = time.process_time()
    results = [solver.solve(pose) for pose in turned]
    seconds = time.process_time() - start
    print(f"so100 off the reachable set (ik --target, one at a time)  {per_pose(seconds, len(turned))}  "
          f"mean turn {np.mean([r.reached.angle for r in results]):.3f} rad, solutions a pose "
          f"{np.mean([len(r.solutions) for r in results]):.2f}")
    print(f"so100 numeric multi-start (32 starts)  {per_pose(numeric(solver, poses[:args.numeric]), args.numeric)}")

    rows = ARMS["rrprrr"]
    chain = typed_chain(rows)
    elimination = Elimination(chain)
    q = configurations(rows, n, 3)
    poses = fk_reference(rows, q)
    start = time.process_time()
    roots, real = elimination.candidates(poses)
    seconds = time.process_time() - start
    d = roots - q[:, None]
    angles = np.array([row[0] == "R" for row in rows])
    d[..., angles] = wrapped(d[..., angles])
    distance = np.where(real, np.abs(d).max(axis=-1), np.inf).min(axis=1)
    print(f"RRPRRR elimination roots (NumPy batch, before polish)  {per_pose(seconds, n)}  "
          f"contains q to 1e-7: {np.mean(distance < 1e-7):.4%}")

    srs = srs_of(typed_chain(IIWA))
    q = np.random.default_rng(14).uniform(-2.8, 2.8, (n, 7))
    poses = fk_reference(IIWA, q)
    psis = [arm_angle(row) for row in q]
    start = time.process_time()
    found, produced = srs.solve_many(poses, psis)
    seconds = time.process_time() - start
    distance = np.where(produced, np.abs(wrapped(found - q[:, None])).max(axis=-1), np.inf).min(axis=1)
    print(f"iiwa-like swivel (NumPy batch, SRS.solve_many)  {per_pose(seconds, n)}  contains q: {np.mean(distance < 1e-9):.4%}"
          f"  solutions a psi {produced.sum(1).mean():.2f}")


if __name__ == "__main__":
    main()
