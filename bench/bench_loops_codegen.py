"""Generated closed-chain dynamics: C's PREFIX_closed_dynamics per call beside the NumPy module's dynamics().

For each spec, at its generic assembly (robotspec.loops.check): the C source of
robotspec.codegen.closed_c compiled with the C compiler at -O2 together with a timing driver
(CALLS calls of PREFIX_closed_dynamics with tau only, then of PREFIX_closed_inverse_dynamics, J_p factored
once and no mass matrix; the process's CPU time by clock_gettime, so that a busy machine's preemption is not
counted; best of 5 each), beside the baseline,
the generated NumPy module's dynamics(q, qd_a, qdd_a) (robotspec.codegen.closed) timed in the same
run (best of 5 over 200 calls). The two answers' largest tau_a difference is printed too.

    python bench/bench_loops_codegen.py [SPEC ...]    (default: the five-bar, four-bar and Delta)
"""

from __future__ import annotations

import importlib.util
import pathlib
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from robotspec.codegen.closed import closed_numpy_module  # noqa: E402
from robotspec.codegen.closed_c import closed_c_files  # noqa: E402
from robotspec.loops.check import check_loops  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402

CALLS = 200000
DRIVER = r"""
#include <stdio.h>
#include <time.h>
static double best_of_five(const double *q, const double *qd, const double *qdd, double *tau, int fused) {
    double best = 1e30, sink = 0.0;
    for (int run = 0; run < 5; ++run) {
        struct timespec a, b;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &a);
        for (int k = 0; k < %(calls)d; ++k) {
            if (fused) bench_closed_inverse_dynamics(q, qd, qdd, tau);
            else bench_closed_dynamics(q, qd, qdd, 0, 0, 0, 0, tau);
            sink += tau[0];
        }
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &b);
        double per = ((b.tv_sec - a.tv_sec) * 1e9 + (b.tv_nsec - a.tv_nsec)) / %(calls)d;
        if (per < best) best = per;
    }
    return sink == 12345.678 ? -best : best;
}
int main(void) {
    const double q[%(n)d] = {%(q)s}, qd[%(m)d] = {%(qd)s}, qdd[%(m)d] = {%(qdd)s};
    double tau[%(m)d], fused[%(m)d];
    double full_ns = best_of_five(q, qd, qdd, tau, 0), fused_ns = best_of_five(q, qd, qdd, fused, 1);
    printf("%%.1f %%.1f", full_ns, fused_ns);
    for (int i = 0; i < %(m)d; ++i) printf(" %%.17g", tau[i]);
    for (int i = 0; i < %(m)d; ++i) printf(" %%.17g", fused[i]);
    printf("\n");
    return 0;
}
"""


def measure(path: pathlib.Path, cc: str, work: pathlib.Path) -> tuple[float, float, float, float, float]:
    structure = check_loops(load_spec(path), with_gamma=True)
    q = structure.generic
    m = len(structure.kernel.equations.actuated)
    rng = np.random.default_rng(0)
    qd, qdd = rng.uniform(-1, 1, m), rng.uniform(-1, 1, m)
    source = work / f"{path.stem}.c"
    text = closed_c_files(structure, prefix="bench")["source"]
    text += DRIVER % {"n": len(q), "m": m, "q": ", ".join(repr(float(x)) for x in q),
                      "qd": ", ".join(repr(float(x)) for x in qd), "qdd": ", ".join(repr(float(x)) for x in qdd), "calls": CALLS}
    source.write_text(text, encoding="utf-8")
    binary = work / path.stem
    subprocess.run([cc, "-std=c99", "-D_POSIX_C_SOURCE=199309L", "-O2", str(source), "-o", str(binary), "-lm"], check=True)
    out = subprocess.run([str(binary)], capture_output=True, text=True, check=False).stdout.split()
    c_ns, fused_ns = float(out[0]), float(out[1])
    c_tau, fused_tau = np.array([float(x) for x in out[2:2 + m]]), np.array([float(x) for x in out[2 + m:]])
    module_path = work / f"{path.stem.replace('-', '_')}_module.py"
    module_path.write_text(closed_numpy_module(structure), encoding="utf-8")
    loaded = importlib.util.spec_from_file_location(module_path.stem, module_path)
    module = importlib.util.module_from_spec(loaded)
    loaded.loader.exec_module(module)
    best = float("inf")
    for _ in range(5):
        start = time.perf_counter()
        for _ in range(200):
            numpy_tau = module.dynamics(q, qd, qdd)["tau"]
        best = min(best, (time.perf_counter() - start) / 200 * 1e9)
    return c_ns, fused_ns, best, float(np.max(np.abs(c_tau - numpy_tau))), float(np.max(np.abs(fused_tau - numpy_tau)))


def main(argv: list[str]) -> None:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        sys.exit("no C compiler (cc or gcc) on PATH")
    specs = [pathlib.Path(a) for a in argv] or [ROOT / "specs" / "loops" / f"{n}.yaml"
                                                for n in ("five-bar", "four-bar", "delta")]
    print(f"{'spec':<12} {'C closed_dynamics ns':>21} {'C closed_inverse_dynamics ns':>29} {'NumPy dynamics() ns':>20} "
          f"{'|tau - NumPy|':>14} {'|fused - NumPy|':>16}")
    with tempfile.TemporaryDirectory() as work:
        for path in specs:
            c_ns, fused_ns, numpy_ns, difference, fused_difference = measure(path, cc, pathlib.Path(work))
            print(f"{path.stem:<12} {c_ns:>21.1f} {fused_ns:>29.1f} {numpy_ns:>20.1f} {difference:>14.2e} "
                  f"{fused_difference:>16.2e}")

if __name__ == "__main__":
    main(sys.argv[1:])
