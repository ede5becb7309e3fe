"""Singularities: the whole `robotspec singular` command against a plain sympy baseline, same run.

robotspec: the command as a user runs it (start-up, loading, wrist proof,
decoupled or square determinant or minors, factoring, solving, naming, numeric
verification, rendering), best of three, for the PUMA 560 with symbolic
parameters, with its numbers (--numeric) and for the Panda; then the library
call alone, split into its stages.

Baseline: what one would write with plain sympy: the 6 x 6 geometric Jacobian
at the end effector (robotspec.kinematics.forward, the same for both), its determinant
by sympy's det() and sympy.factor(trigsimp(...)) of it, with no decoupling and
no canonical trigonometric algebra. It runs in a child process stopped after
BASELINE_LIMIT seconds. For the Panda (6 x 7) the baseline is det(J J^T),
which is hopeless with plain sympy; it is given the same limit.

    python bench/bench_singular.py
"""

from __future__ import annotations

import multiprocessing
import pathlib
import statistics
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # this checkout's robotspec, installed or not
CASES = [("puma560, symbolic parameters", "specs/puma560.yaml", []),
         ("puma560-symbolic (60 symbols)", "specs/puma560-symbolic.yaml", []),
         ("puma560, --numeric", "specs/puma560.yaml", ["--numeric"]),
         ("elbow arm, d6 != 0 (tests/data)", "tests/data/elbow-arm.yaml", []),
         ("ur5, no spherical wrist", "specs/ur5.yaml", []),
         ("panda (7 axes)", "specs/panda.yaml", [])]
BASELINE_LIMIT = 60.0


def command_seconds(spec: str, options: list[str], repeat: int = 3) -> list[float]:
    """Wall times of ``robotspec singular SPEC OPTIONS`` in a fresh interpreter."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "robotspec", "singular", str(ROOT / spec), *options],
                       check=True, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
    return times


def stages(spec_name: str, numeric: bool) -> dict[str, float]:
    """Seconds of the library's stages, in this process."""
    from sympy.core.cache import clear_cache

    from robotspec import load_spec, singularities
    from robotspec.render.singular import render_singular
    clear_cache()
    start = time.perf_counter()
    spec = load_spec(ROOT / spec_name)
    loaded = time.perf_counter()
    analysis = singularities(spec, numeric=numeric)
    analysed = time.perf_counter()
    render_singular(analysis, "text")
    rendered = time.perf_counter()
    return {"load": loaded - start, "analyse": analysed - loaded, "render": rendered - analysed}


def _baseline(spec_name: str, numeric: bool, queue) -> None:
    import sympy

    from robotspec import forward_kinematics, geometric_jacobian, load_spec
    spec = load_spec(ROOT / spec_name)
    values = spec.parameter_values() if numeric else None
    start = time.perf_counter()
    matrix = geometric_jacobian(forward_kinematics(spec, values))
    if matrix.shape[1] > 6:
        matrix = matrix * matrix.T
    determinant = matrix.det()
    factored = sympy.factor(sympy.trigsimp(determinant))
    queue.put((time.perf_counter() - start, sympy.count_ops(factored)))


def baseline_seconds(spec_name: str, numeric: bool) -> str:
    queue = multiprocessing.Queue()
    child = multiprocessing.Process(target=_baseline, args=(spec_name, numeric, queue))
    child.start()
    child.join(BASELINE_LIMIT)
    if child.is_alive():
        child.terminate()
        child.join()
        return f"> {BASELINE_LIMIT:.0f} (stopped)"
    seconds, ops = queue.get()
    return f"{seconds:.2f} ({ops} ops)"


def main() -> None:
    print(f"{'case':<32} {'robotspec singular s (best, median of 3)':>42} | {'plain sympy det + factor s':>28}")
    for label, spec, options in CASES:
        times = command_seconds(spec, options)
        baseline = baseline_seconds(spec, "--numeric" in options)
        ours = f"{min(times):.2f}, {statistics.median(times):.2f}"
        print(f"{label:<32} {ours:>42} | {baseline:>28}")
    print()
    print(f"{'case':<32} {'load s':>8} {'analyse s':>10} {'render s':>9}  (in process, sympy cache cleared)")
    for label, spec, options in CASES:
        parts = stages(spec, "--numeric" in options)
        print(f"{label:<32} {parts['load']:>8.3f} {parts['analyse']:>10.3f} {parts['render']:>9.3f}")


if __name__ == "__main__":
    main()
