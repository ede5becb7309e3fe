"""Inverse kinematics: derivation time and throughput, beside baselines in the same run.

    python bench/bench_ik.py [--batch 10000] [--repeat 5] [--baseline REV]

Times are CPU time (time.process_time; a child's user + system time), best of --repeat,
so that other jobs on the machine inflate them less than wall time.

1. Derivation: the time to derive the closed form (robotspec.ik.closed_form.derive,
   the spec's values substituted) for the PUMA 560, the Stanford arm and the UR5,
   best of --repeat, and the whole `robotspec ik specs/puma560.yaml` command
   (symbolic parameters, start-up included).
2. Throughput per pose over a batch of seeded random poses (fk of random
   configurations): the generated NumPy ik(T) (one call on the batch) and the generated
   C (a compiled loop timed in C with clock_gettime(CLOCK_PROCESS_CPUTIME_ID), when cc
   exists; cc -std=gnu99 -O2), each beside the previous generator's output for the same
   robot (`robotspec codegen --what ik` of the baseline revision, --baseline, default
   83c1e94: before branches became axes; generated at run time from `git archive` of that
   revision into a temporary folder), and the in-repo baseline, the damped-least-squares solver of
   robotspec.ik.solve run on the batch from one seed per pose (which finds one solution,
   not all). Quoted: IKFast's own figure for the PUMA-class arms, about 4 microseconds
   per pose (OpenRAVE's documentation); IKFast needs Python 2 and is not run here.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from robotspec.ik.program import c_source, numpy_source  # noqa: E402
from robotspec.ik.closed_form import derive  # noqa: E402
from robotspec.ik.solve import Solver  # noqa: E402
from robotspec.kinematics.structure import exact_spec  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402

ROBOTS = ("puma560", "stanford", "ur5")
BASELINE = "83c1e94"
"""The revision whose generated ik is the throughput baseline: before branches became axes."""
CFLAGS = ["-std=gnu99", "-O2"]
HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
int bench_ik(const double T[16], double q[], int valid[]);
int main(int argc, char **argv)
{
    FILE *f = fopen(argv[1], "rb");
    int n = atoi(argv[2]), repeat = atoi(argv[3]);
    double *T = malloc(sizeof(double) * 16 * n);
    if (fread(T, sizeof(double), 16 * n, f) != (size_t)(16 * n)) return 1;
    fclose(f);
    double q[SOLUTIONS * COORDINATES];
    int valid[SOLUTIONS];
    double best = 1e30;
    long found = 0;
    for (int r = 0; r < repeat; r++) {
        struct timespec a, b;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &a);
        for (int i = 0; i < n; i++) found += PREFIX_ik(T + 16 * i, q, valid);
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &b);
        double t = (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
        if (t < best) best = t;
    }
    printf("%.6e %ld\n", best / n, found / repeat);
    return 0;
}
"""


def best_of(function, repeat: int) -> float:
    """The smallest CPU time (this process) of ``repeat`` calls."""
    times = []
    for _ in range(repeat):
        start = time.process_time()
        function()
        times.append(time.process_time() - start)
    return min(times)


def command_time(command, repeat: int) -> float:
    """The smallest CPU time of a child process (user + system), from os.wait4."""
    times = []
    for _ in range(repeat):
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _, _, usage = os.wait4(process.pid, 0)
        times.append(usage.ru_utime + usage.ru_stime)
    return min(times)


def derivation(repeat: int) -> None:
    print("## Derivation (the spec's values; best of", repeat, "runs)\n")
    print("| robot | derive s, first run | derive s, best (sympy's caches warm) | solutions |")
    print("|---|---|---|---|")
    for name in ROBOTS:
        spec = load_spec(ROOT / "specs" / f"{name}.yaml")
        exact, _, _ = exact_spec(spec, spec.parameter_values())
        task = ("vx", "vy", "vz", "wx", "wy", "wz")
        forms = []
        first = best_of(lambda: forms.append(derive(exact, task)), 1)
        seconds = best_of(lambda: forms.append(derive(exact, task)), repeat)
        print(f"| {name} | {first:.2f} | {seconds:.2f} | {forms[-1].solutions} |")
    command = [sys.executable, "-m", "robotspec", "ik", str(ROOT / "specs/puma560.yaml")]
    seconds = command_time(command, min(repeat, 3))
    print(f"\nwhole command `robotspec ik specs/puma560.yaml` (symbolic parameters, CPU time): {seconds:.2f} s\n")


def previous_sources(revision: str, directory: Path) -> Path:
    """The baseline revision's generated ik of every robot, written into ``directory``.

    The revision's tree comes from `git archive` (no work tree of this checkout is
    touched); its own `robotspec codegen --what ik` writes NAME.py (NumPy) and NAME.c /
    NAME.h (C, prefix bench), run with this interpreter and the revision on PYTHONPATH.
    """
    tree = directory / "tree"
    tree.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", revision], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    environment = {**os.environ, "PYTHONPATH": str(tree)}
    for name in ROBOTS:
        spec = str(tree / "specs" / f"{name}.yaml")
        for extra, out in (([], f"{name}.py"), (["--lang", "c", "--prefix", "bench"], f"{name}.c")):
            subprocess.run([sys.executable, "-m", "robotspec", "codegen", spec, "--what", "ik", *extra,
                            "-o", str(directory / out)], check=True, cwd=tree, env=environment, capture_output=True)
    return directory


def throughput(batch: int, repeat: int, previous: Path) -> None:
    print(f"## Throughput, microseconds per pose (batch of {batch}; best of {repeat}; cc {' '.join(CFLAGS)})\n")
    print("| robot | NumPy ik(T) | previous NumPy | C PREFIX_ik | previous C | baseline: DLS, one solution "
          "| solutions per pose |")
    print("|---|---|---|---|---|---|---|")
    cc = shutil.which("cc")
    agreement = []
    for name in ROBOTS:
        spec = load_spec(ROOT / "specs" / f"{name}.yaml")
        solver = Solver(spec)
        rng = np.random.default_rng(0)
        q = rng.uniform(-np.pi, np.pi, (batch, spec.n))
        for j, link in enumerate(spec.links):
            if link.joint == "prismatic":
                q[:, j] = rng.uniform(0.3, 1.2, batch)
        poses = solver.poses(q)
        ik = numpy_ik(numpy_source(solver.form, solver.exact.base, solver.exact.tool))
        previous_ik = numpy_ik((previous / f"{name}.py").read_text())
        numpy_time, previous_time = (best_of(lambda f=f: f(poses), repeat) / batch for f in (ik, previous_ik))
        q_new, valid = ik(poses)
        agreement.append(f"{name}: {agree(q_new, valid, *previous_ik(poses), solver.angles)}")
        c_time = old_c_time = "no cc"
        if cc is not None:
            source = c_source(solver.form, solver.exact.base, solver.exact.tool, "bench")["source"]
            c_time = f"{c_throughput(cc, source, solver, poses, repeat, previous) * 1e6:.3f}"
            old = (previous / f"{name}.c").read_text()
            old_c_time = f"{c_throughput(cc, old, solver, poses, repeat, previous) * 1e6:.3f}"
        subset = poses[: min(batch, 500)]
        start = q[: len(subset)] + rng.normal(0, 0.3, (len(subset), spec.n))
        dls_time = best_of(lambda: [solver.dls(t, s[None], 60) for t, s in zip(subset, start)], 1) / len(subset)
        print(f"| {name} | {numpy_time * 1e6:.3f} | {previous_time * 1e6:.3f} | {c_time} | {old_c_time} "
              f"| {dls_time * 1e6:.0f} | {valid.sum(1).mean():.2f} |")
    print("\nQuoted: IKFast, about 4 microseconds per pose for a 6-axis arm (its own documentation).")
    print("\nThe NumPy ik(T) against the previous generator's on the batch: " + "; ".join(agreement))


def agree(q, valid, q_previous, valid_previous, angles) -> str:
    """Whether two generated ik agree: the same valid mask, the largest difference of the valid
    solutions (angles mod 2 pi)."""
    if q.shape != q_previous.shape:
        return f"not comparable (solutions {q.shape[1]} and {q_previous.shape[1]})"
    if not np.array_equal(valid, valid_previous):
        return f"valid masks differ at {int((valid != valid_previous).sum())} solutions"
    d = q - q_previous
    d[..., angles] = np.remainder(d[..., angles] + np.pi, 2 * np.pi) - np.pi
    return f"same valid solutions, largest difference {np.abs(d[valid]).max():.1e}"


def numpy_ik(source: str):
    namespace: dict = {}
    exec(source, namespace)
    return namespace["ik"]


def c_throughput(cc: str, source: str, solver: Solver, poses: np.ndarray, repeat: int, headers: Path,
                 shape: tuple[int, int] | None = None) -> float:
    """CPU seconds per pose of ``source``'s bench_ik over ``poses`` (best of ``repeat`` loops, timed in C;
    ``headers`` holds the previous generator's NAME.h that its source includes); ``shape`` (solutions,
    coordinates) of q, default the closed form's."""
    return c_run(cc, source, solver, poses, repeat, headers, shape)[0]


def c_run(cc: str, source: str, solver: Solver, poses: np.ndarray, repeat: int, headers: Path,
          shape: tuple[int, int] | None = None, flags: list[str] | None = None) -> tuple[float, int]:
    """(CPU seconds per pose, solutions returned over all ``poses``) of :func:`c_throughput`'s run, compiled with
    ``flags`` (default CFLAGS)."""
    k, n = shape or (solver.form.solutions, solver.spec.n)
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory)
        (path / "ik.c").write_text(source)
        (path / "main.c").write_text(HARNESS.replace("PREFIX_ik", "bench_ik")
                                     .replace("SOLUTIONS", str(k)).replace("COORDINATES", str(n)))
        (path / "poses.bin").write_bytes(np.ascontiguousarray(poses, dtype=np.float64).tobytes())
        subprocess.run([cc, *(flags or CFLAGS), "-I", str(headers), "-o", str(path / "bench"), str(path / "ik.c"),
                        str(path / "main.c"), "-lm"], check=True)
        out = subprocess.run([str(path / "bench"), str(path / "poses.bin"), str(len(poses)), str(repeat)],
                             capture_output=True, text=True, check=True).stdout.split()
        return float(out[0]), int(out[1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=10_000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--baseline", default=BASELINE, help="the git revision whose generated ik is the baseline")
    args = parser.parse_args()
    print(f"robotspec bench_ik: {os.cpu_count()} CPUs, numpy {np.__version__}\n")
    derivation(args.repeat)
    with tempfile.TemporaryDirectory() as directory:
        throughput(args.batch, args.repeat, previous_sources(args.baseline, Path(directory)))


if __name__ == "__main__":
    main()
