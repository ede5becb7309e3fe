"""Inverse kinematics beside EAIK (issue 25), in the same run.

    python bench/bench_ik_eaik.py [--poses 1000] [--repeat 3] [--baseline REV] [--c-baseline REV]

For each arm: seeded random configurations, their poses by robotspec's fk, and

- EAIK 1.2 (``pip install eaik``, the bench extra): an HPRobot built from the arm's joint axes
  and points at q = 0 (read from robotspec.ik.elimination.chain_of, so that EAIK and robotspec
  solve the same robot: EAIK's pose is robotspec's with the tool rotation at q = 0 removed),
  ``IK_batched`` on one worker thread; its exact solutions (not least-squares) that reproduce
  the pose to 1e-6 by robotspec's fk;
- robotspec: the generated NumPy ik(T) on the batch and the generated C (cc -O2, timed in C)
  where there is a closed form, else the elimination (NumPy, batched: Solver.eliminated and the
  module codegen --what ik --lang numpy writes, beside --c-baseline's Elimination.solve, which is
  what that revision's module ran; and its generated C,
  robotspec.ik.elimination_c, timed in C at -O2 and -O3, beside the C of --c-baseline's generator on
  the same Elimination at -O2, with the solutions each returns a pose), every solution polished and
  checked;
- the solution sets compared pose by pose (1e-6 in every joint, angles mod 2 pi): solutions
  EAIK has that robotspec misses and the other way round;
- the numeric multi-start (damped least squares from the spec's configurations and 32
  seeded ones, robotspec's fallback before the elimination) on the first 20 poses.

Then ``ik --target`` in process (robotspec.ik.solve.Solver.solve, one pose at a time, the
PUMA 560 and the UR5) for this tree and for the baseline revision (``git archive`` into a
temporary folder, run by the same interpreter). CPU times (time.process_time), best of --repeat.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from bench_ik import c_run, c_throughput  # noqa: E402
from robotspec.ik.elimination import chain_of  # noqa: E402
from robotspec.ik.program import c_source  # noqa: E402
from robotspec.ik.solve import Solver  # noqa: E402
from robotspec.spec.configuration import parse_overrides  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402

BASELINE = "9a0c7b4"
"""main before issue 25's fixes."""
C_BASELINE = "02fed2b"
"""main before the eliminant derived once per robot and the constant deflation (per-pose interpolation and
per-pose deflation of the spurious roots)."""
SEED_SETS = ["l1=0.4", "l2=0.45", "l3=0.1", "l4=0.35", "l5=0.08", "l6=0.1"]


def example_robot(name: str, locked: tuple[str, ...], directory: Path) -> Path:
    import importlib.metadata
    robots = Path(str(importlib.metadata.distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots")))
    text = (robots / name).read_text()
    for joint in locked:
        text = re.sub(rf'(<joint\s+name="{joint}"\s+type=")(revolute|prismatic)"', r'\1fixed"', text)
    path = directory / (Path(name).stem + ".urdf")
    path.write_text(text)
    return path


def arms(directory: Path) -> dict:
    ur5 = (ROOT / "specs" / "ur5.yaml").read_text().split("\n")
    for name, value in (("upper_arm", "0.005"), ("forearm", "-0.005")):
        start = ur5.index(f"  - name: {name}")
        k = next(i for i in range(start, start + 8) if ur5[i].strip() == "alpha: 0")
        ur5[k] = ur5[k].replace("alpha: 0", f"alpha: {value}")
    (directory / "ur5-calibrated.yaml").write_text("\n".join(ur5))
    seed = load_spec(ROOT / "specs" / "seed-q6-arm.yaml")
    return {
        "UR5": lambda: Solver(load_spec(ROOT / "specs" / "ur5.yaml")),
        "PUMA 560": lambda: Solver(load_spec(ROOT / "specs" / "puma560.yaml")),
        "z1, gripper locked": lambda: Solver(load_spec(example_robot("z1_description/urdf/z1.urdf",
                                                                     ("jointGripper",), directory))),
        "seed Q6 arm": lambda: Solver(seed, parse_overrides(seed, SEED_SETS)),
        "Panda, joint 7 locked": lambda: Solver(load_spec(example_robot(
            "panda_description/urdf/panda.urdf", ("panda_joint7", "panda_finger_joint1", "panda_finger_joint2"),
            directory))),
        "UR5, 0.005 rad calibration error": lambda: Solver(load_spec(directory / "ur5-calibrated.yaml")),
    }


def eaik_robot(solver: Solver):
    """EAIK's HPRobot of the same arm, and the rotation R0 with pose_eaik = [R R0^T, p]."""
    from eaik.IK_HP import HPRobot
    chain = chain_of(solver.kinematics, 6)
    h = np.broadcast_to(chain.frames[0], (4, 4))
    axes, points = [], []
    for i in range(6):
        axes.append(h[:3, 2].copy())
        points.append(h[:3, 3].copy())
        h = h @ chain.frames[i + 1]
    tip = solver.poses(np.zeros(6))[0]
    offsets = [points[0]] + [points[i + 1] - points[i] for i in range(5)] + [tip[:3, 3] - points[5]]
    return HPRobot(np.array(axes), np.array(offsets)), tip[:3, :3]


def best_of(function, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        function()
        best = min(best, time.process_time() - start)
    return best


def wrapped(d):
    return np.remainder(d + np.pi, 2 * np.pi) - np.pi


def compare(ours: list, theirs: list) -> tuple[int, int]:
    """(solutions of theirs missing from ours, of ours missing from theirs), summed over poses."""
    missed_ours = missed_theirs = 0
    for a, b in zip(ours, theirs):
        for row in b:
            missed_ours += not len(a) or np.abs(wrapped(a - row)).max(axis=-1).min() > 1e-6
        for row in a:
            missed_theirs += not len(b) or np.abs(wrapped(b - row)).max(axis=-1).min() > 1e-6
    return missed_ours, missed_theirs


def run_arm(name: str, solver: Solver, count: int, repeat: int, cc: str | None, c_baseline: str) -> None:
    q = np.random.default_rng(25).uniform(-np.pi, np.pi, (count, 6))
    poses = solver.poses(q)
    line = [f"{name}: robotspec {solver.method}"]
    if solver.method == "closed form":
        q_ours, valid = solver.closed_form(poses)
        ours = []
        for pose, rows, mask in zip(poses, q_ours, valid):
            rows = rows[mask]
            e = np.abs(solver.poses(rows) - pose).max(axis=(-1, -2)) if len(rows) else np.zeros(0)
            ours.append(rows[e < 1e-6])
        numpy_time = best_of(lambda: solver.closed_form(poses), repeat) / count
        line.append(f"NumPy {numpy_time * 1e6:.2f} us")
        if cc:
            files = c_source(solver.form, solver.exact.base, solver.exact.tool, "bench")
            with tempfile.TemporaryDirectory() as headers:
                line.append(f"C {c_throughput(cc, files['source'], solver, poses, repeat, Path(headers)) * 1e6:.2f} us")
    elif solver.method == "elimination":
        q_ours, valid = solver.eliminated(poses)
        ours = [rows[mask] for rows, mask in zip(q_ours, valid)]
        line.append(f"NumPy {best_of(lambda: solver.eliminated(poses), repeat) / count * 1e6:.0f} us")
        module = generated_numpy(solver)
        line.append(f"generated NumPy {best_of(lambda: module.ik(poses), repeat) / count * 1e6:.0f} us "
                    f"({module.ik(poses)[1].sum() / count:.2f} a pose)")
        old = baseline_elimination(c_baseline, solver.elimination)
        if old is not None:       # the generated module is the library's source and the arm's constants
            line.append(f"generated NumPy at {c_baseline} {best_of(lambda: old.solve(poses), repeat) / count * 1e6:.0f} us "
                        f"({old.solve(poses)[1].sum() / count:.2f} a pose)")
        if cc:
            from robotspec.ik.elimination_c import c_files
            before = baseline_c_files(c_baseline, solver.elimination)
            for label, generator, flags in (("C", (c_files, solver.elimination), None),
                                            ("C -O3", (c_files, solver.elimination), ["-std=gnu99", "-O3"]),
                                            (f"C at {c_baseline}", before, None)):
                if generator is None:
                    continue
                with tempfile.TemporaryDirectory() as headers:
                    seconds, found = c_run(cc, generator[0](generator[1], "bench")["source"], solver, poses, repeat,
                                           Path(headers), (24, 6), flags)
                line.append(f"{label} {seconds * 1e6:.1f} us ({found / count:.2f} a pose)")
    else:
        ours = [np.zeros((0, 6))] * count
    line.append(f"{np.mean([len(a) for a in ours]):.2f} solutions a pose")
    try:
        robot, r0 = eaik_robot(solver)
    except ImportError:
        print("  ".join(line) + "; EAIK not installed (pip install -e '.[bench]')")
        return
    few = poses[:20]
    start = time.process_time()
    numeric = [solver.dls(pose, solver.seeds(), 200) for pose in few]
    numeric_time = (time.process_time() - start) / len(few)
    reached = [distinct(solver, rows[np.abs(solver.poses(rows) - pose).max(axis=(-1, -2)) < 1e-9])
               for pose, rows in zip(few, numeric)]
    missed = compare(ours[:20], reached)[0]
    numeric_line = (f"| numeric multi-start {numeric_time * 1e3:.0f} ms, {np.mean([len(r) for r in reached]):.1f} "
                    f"a pose, {missed} robotspec lacks")
    if not robot.hasKnownDecomposition():
        print("  ".join(line + ["| EAIK: no decomposition known (declines)", numeric_line]))
        return
    targets = poses.copy()
    targets[:, :3, :3] = poses[:, :3, :3] @ r0.T
    batch = [t for t in targets]
    theirs = []
    results = robot.IK_batched(batch, 1)
    for pose, result in zip(poses, results):
        rows = np.asarray(result.Q)[~np.asarray(result.is_LS, dtype=bool)] if result.num_solutions else np.zeros((0, 6))
        rows = rows.reshape(-1, 6)
        e = np.abs(solver.poses(rows) - pose).max(axis=(-1, -2)) if len(rows) else np.zeros(0)
        theirs.append(rows[e < 1e-6])
    eaik_time = best_of(lambda: robot.IK_batched(batch, 1), repeat) / count
    missed_ours, missed_theirs = compare(ours, theirs)
    line.append(f"| EAIK ({robot.getKinematicFamily()}) {eaik_time * 1e6:.2f} us, "
                f"{np.mean([len(b) for b in theirs]):.2f} a pose | missed by robotspec {missed_ours}, "
                f"by EAIK {missed_theirs}")
    print("  ".join(line + [numeric_line]))


def generated_numpy(solver: Solver):
    """The module ``codegen --what ik --lang numpy`` writes for the elimination arm (robotspec.ik.elimination_numpy),
    imported from a temporary file."""
    import importlib.util
    from robotspec.ik.elimination_numpy import numpy_source
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "generated_ik.py"
        path.write_text(numpy_source(solver.elimination, solver.spec.name))
        spec = importlib.util.spec_from_file_location("generated_ik", path)
        module = importlib.util.module_from_spec(spec)
        sys.modules["generated_ik"] = module
        spec.loader.exec_module(module)
    return module


def baseline_module(revision: str, path: str):
    """The module at ``path`` as of ``revision`` (imported from a temporary file under its own name), or None where
    that revision has none."""
    import importlib.util
    shown = subprocess.run(["git", "-C", str(ROOT), "show", f"{revision}:{path}"], capture_output=True, text=True)
    if shown.returncode:
        return None
    name = Path(path).stem + "_baseline"
    with tempfile.TemporaryDirectory() as directory:
        file = Path(directory) / f"{name}.py"
        file.write_text(shown.stdout)
        spec = importlib.util.spec_from_file_location(name, file)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module                  # dataclasses look their module up
        spec.loader.exec_module(module)
    return module


def baseline_elimination(revision: str, elimination):
    """robotspec.ik.elimination's Elimination as of ``revision`` on the same chain (its own orderings), or None."""
    module = baseline_module(revision, "robotspec/ik/elimination.py")
    if module is None:
        return None
    return module.Elimination(module.Chain(elimination.chain.frames, elimination.chain.prismatic))


def baseline_c_files(revision: str, elimination):
    """(robotspec.ik.elimination_c.c_files as of ``revision``, that revision's Elimination of the same chain: the
    generator before this tree's changes on its own equations), or None where that revision has none."""
    module = baseline_module(revision, "robotspec/ik/elimination_c.py")
    old = baseline_elimination(revision, elimination)
    if module is None or old is None:
        return None
    return module.c_files, old


def distinct(solver: Solver, rows: np.ndarray) -> np.ndarray:
    """``rows`` with those within 1e-6 of an earlier one (angles mod 2 pi) left out."""
    kept = []
    for row in solver.wrap(rows):
        if not any(np.abs(wrapped(row - other)).max() < 1e-6 for other in kept):
            kept.append(row)
    return np.array(kept).reshape(-1, 6)


SNIPPET = r"""
import sys, time, numpy as np
from robotspec.spec.loader import load_spec
from robotspec.ik.solve import Solver
for name in ("puma560", "ur5"):
    s = Solver(load_spec(sys.argv[1] + f"/specs/{name}.yaml"))
    poses = s.poses(np.random.default_rng(1).uniform(-3, 3, (50, 6)))
    best = 1e9
    for _ in range(int(sys.argv[2])):
        start = time.process_time()
        for pose in poses:
            s.solve(pose)
        best = min(best, (time.process_time() - start) / len(poses))
    print(f"{name} {best * 1e3:.2f}")
"""


def target_in_process(baseline: str, repeat: int) -> None:
    with tempfile.TemporaryDirectory() as directory:
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", baseline], capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", directory], input=archive, check=True)
        rows = {}
        for label, tree in ((baseline, directory), ("this tree", str(ROOT))):
            out = subprocess.run([sys.executable, "-c", SNIPPET, tree, str(repeat)], capture_output=True, text=True, cwd=tree,
                                 env={**os.environ, "PYTHONPATH": tree}, check=True).stdout.split()
            rows[label] = dict(zip(out[::2], out[1::2]))
    print("\nik --target in process (Solver.solve, one pose at a time, ms a pose):")
    for label, figures in rows.items():
        print(f"  {label}: PUMA 560 {figures['puma560']}, UR5 {figures['ur5']}")


def main() -> None:
    import shutil
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--poses", type=int, default=1_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--baseline", default=BASELINE)
    parser.add_argument("--c-baseline", default=C_BASELINE, help="the revision whose elimination C is timed beside")
    args = parser.parse_args()
    cc = shutil.which("cc")
    print(f"robotspec bench_ik_eaik: {os.cpu_count()} CPUs, numpy {np.__version__}, {args.poses} poses per arm, "
          "CPU time per pose\n")
    with tempfile.TemporaryDirectory() as directory:
        for name, make in arms(Path(directory)).items():
            run_arm(name, make(), args.poses, args.repeat, cc, args.c_baseline)
    target_in_process(args.baseline, args.repeat)


if __name__ == "__main__":
    main()
