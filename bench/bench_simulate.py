"""Forward dynamics and simulation: generated fd beside Pinocchio's aba, and the simulate command.

    python bench/bench_simulate.py            # figures of bench/README.md "Simulation"
    python bench/bench_simulate.py --long     # also the 10^5-step symplectic runs (seconds each, in C)

Prints (nothing is asserted):
1. operations of codegen --what fd per route (LTDL of M, ABA) for the PUMA 560 and the Panda;
2. per call: the generated C fd in a compiled C loop, Pinocchio's C++ aba in a compiled loop (when
   Eigen's headers are installed: a C++ driver built against the wheel's headers, minutes to compile),
   the same C called from Python (ctypes), and Pinocchio's aba called from Python, on the same states;
3. the generated NumPy fd over a batch of 10,000 states, microseconds per state;
4. the rk4 loop of the Panda in Python (robotspec/simulate/run.py) beside the C loop (native_loop.c);
5. `robotspec simulate specs/panda.yaml --duration 10 --dt 0.001 -o run.rrd` wall and CPU time, cold (an
   empty kernel cache) and warm, with the load average;
6. energy drift of passive undamped runs (rk4 10 s at 1 ms, the Panda from home at 1, 0.5 and 0.25 ms
   upright and ceiling-mounted; with --long semi-implicit and variational 10^5 steps, the largest drift
   over the first and last second and the first and last tenth of the run).
"""

from __future__ import annotations

import argparse
import ctypes
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from robotspec import load_spec  # noqa: E402
from robotspec.codegen.generate import c_prefix, code_model, render  # noqa: E402
from bench_codegen import best, pinocchio_model as build_pinocchio  # noqa: E402

STARTS = {"puma560": [0, 0.5, -0.5, 0, 0.3, 0], "panda": [0.3, math.pi + 0.3, 0.3, 0.3, 0.3, 0.3, 0.3]}

C_DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "robot.h"
#define N %(n)d
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv) {
    int count = atoi(argv[1]), repeat = atoi(argv[2]);
    double *x = malloc(sizeof(double) * 3 * N * count), *out = malloc(sizeof(double) * N * count);
    srand(1);
    for (int i = 0; i < 3 * N * count; i++) x[i] = 3.0 * rand() / RAND_MAX - 1.5;
    double best = 1e30, sum = 0;
    for (int r = 0; r < repeat; r++) {
        double t0 = now();
        for (int i = 0; i < count; i++) %(prefix)s_fd(x + 3 * N * i, x + 3 * N * i + N, x + 3 * N * i + 2 * N, out + N * i);
        double t1 = now();
        if (t1 - t0 < best) best = t1 - t0;
        sum += out[0];
    }
    printf("%%.6e %%g\n", best / count, sum);
    return 0;
}
"""


def pinocchio_model(spec):
    """Pinocchio's model of a spec's chain (the joint frames), as bench_codegen builds it."""
    import pinocchio as pin
    return pin, build_pinocchio(pin, spec)


PINOCCHIO_DRIVER = r"""
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/serialization.hpp>
int main(int argc, char **argv) {
    pinocchio::Model model;
    model.loadFromBinary(argv[1]);
    pinocchio::Data data(model);
    int count = std::atoi(argv[2]), repeat = std::atoi(argv[3]);
    std::srand(1);
    std::vector<Eigen::VectorXd> q(count), v(count), tau(count);
    for (int i = 0; i < count; i++) {
        q[i] = Eigen::VectorXd::Random(model.nq) * 1.5;
        v[i] = Eigen::VectorXd::Random(model.nv) * 1.5;
        tau[i] = Eigen::VectorXd::Random(model.nv) * 1.5;
    }
    double best = 1e30, sum = 0;
    for (int r = 0; r < repeat; r++) {
        auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < count; i++) { pinocchio::aba(model, data, q[i], v[i], tau[i]); sum += data.ddq[0]; }
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (s < best) best = s;
    }
    std::printf("%.6e %g\n", best / count, sum);
}
"""


def native_pinocchio(directory: Path):
    """Pinocchio's C++ aba in a compiled loop (-O3 -march=native), built against the installed wheel's
    headers and Eigen's; (path of the driver, None) or (None, why not)."""
    import pinocchio as pin
    prefix = Path(pin.__file__).resolve().parents[4]   # .../cmeel.prefix
    eigen = next((p for p in (Path("/usr/include/eigen3"), prefix / "include" / "eigen3") if (p / "Eigen").exists()),
                 None)
    cxx = shutil.which("c++") or shutil.which("g++")
    if eigen is None or cxx is None or not (prefix / "include" / "pinocchio").exists():
        return None, "no C++ compiler, Pinocchio headers or Eigen headers (apt-get install libeigen3-dev)"
    (directory / "aba.cpp").write_text(PINOCCHIO_DRIVER)
    flags = ["-std=c++17", "-O3", "-march=native", "-DNDEBUG", "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
             "-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30"]
    build = subprocess.run([cxx, *flags, f"-I{prefix / 'include'}", f"-I{eigen}", str(directory / "aba.cpp"),
                            "-o", str(directory / "aba"), f"-L{prefix / 'lib'}", "-lpinocchio_default",
                            "-lboost_serialization", "-lboost_filesystem", f"-Wl,-rpath,{prefix / 'lib'}"],
                           capture_output=True, text=True)
    if build.returncode != 0:
        return None, "the C++ driver did not build: " + build.stderr.strip().splitlines()[-1]
    return directory / "aba", None


def compiled_loop(model, count: int, repeat: int) -> float | None:
    cc = shutil.which("cc")
    if cc is None:
        return None
    with tempfile.TemporaryDirectory() as directory:
        d = Path(directory)
        files = render(model, "c", "robot.h")
        (d / "robot.h").write_text(files["header"])
        (d / "robot.c").write_text(files["source"])
        (d / "main.c").write_text(C_DRIVER % {"n": len(model.coordinates), "prefix": c_prefix(model)})
        subprocess.run([cc, "-std=c99", "-O3", "-march=native", "-D_POSIX_C_SOURCE=199309L", "-o", str(d / "bench"),
                        str(d / "main.c"), str(d / "robot.c"), "-lm"], check=True)
        out = subprocess.run([str(d / "bench"), str(count), str(repeat)], check=True, capture_output=True, text=True)
    return float(out.stdout.split()[0])


def ctypes_function(model, directory: Path):
    files = render(model, "c", "robot.h")
    (directory / "robot.h").write_text(files["header"])
    (directory / "robot.c").write_text(files["source"])
    subprocess.run(["cc", "-std=c99", "-O3", "-march=native", "-shared", "-fPIC", "-o", str(directory / "lib.so"),
                    str(directory / "robot.c"), "-lm"], check=True)
    return getattr(ctypes.CDLL(str(directory / "lib.so")), f"{c_prefix(model)}_fd")


def per_call(count: int) -> None:
    print(f"## Forward dynamics per call ({count} states, best of 5), microseconds\n")
    print("| robot | fd ops LTDL / ABA (kept) | C loop -O3 | Pinocchio C++ aba loop -O3 | C via ctypes | "
          "pinocchio aba (Python) | NumPy batch of 10,000, per state | max abs diff vs aba |")
    print("|---|---|---|---|---|---|---|---|")
    work = Path(tempfile.mkdtemp(prefix="bench-simulate-"))
    driver, why = native_pinocchio(work)
    if why:
        print(f"(Pinocchio C++: {why})\n")
    for name in ("puma560", "panda"):
        spec = load_spec(str(ROOT / "specs" / f"{name}.yaml"))
        model = code_model(spec, ("fd",))
        routes = model.routes["fd"]
        kept = next(iter(routes))
        ops = f"{routes['ltdl']} / {routes['aba']} ({kept})"
        n = spec.n
        rng = np.random.default_rng(0)
        x = rng.uniform(-1.5, 1.5, (count, 3 * n))
        loop = compiled_loop(model, count, 5)
        pin, pmodel = pinocchio_model(spec)
        data = pmodel.createData()
        native = None
        if driver is not None:
            pmodel.saveToBinary(str(work / f"{name}.bin"))
            run = subprocess.run([str(driver), str(work / f"{name}.bin"), str(count), "5"], capture_output=True,
                                 text=True, check=True)
            native = float(run.stdout.split()[0])
        q, v, tau = (np.ascontiguousarray(x[:, k * n:(k + 1) * n]) for k in range(3))

        def aba():
            return [pin.aba(pmodel, data, a, b, c).copy() for a, b, c in zip(q, v, tau)]
        pinocchio = best(aba, 5) / count * 1e6
        with tempfile.TemporaryDirectory() as directory:
            function = ctypes_function(model, Path(directory))
            pointer = ctypes.POINTER(ctypes.c_double)
            out = np.zeros(n)
            rows = [[np.ascontiguousarray(r).ctypes.data_as(pointer) for r in (a, b, c)] for a, b, c in zip(q, v, tau)]
            target = out.ctypes.data_as(pointer)

            def c_calls():
                for a, b, c in rows:
                    function(a, b, c, target)
            via_ctypes = best(c_calls, 5) / count * 1e6
        module = types.ModuleType("generated")
        exec(compile(render(model, "numpy")["source"], "generated", "exec"), module.__dict__)
        batch = rng.uniform(-1.5, 1.5, (10000, 3 * n))
        numpy_time = best(lambda: module.fd(batch[:, :n], batch[:, n:2 * n], batch[:, 2 * n:]), 5) / 10000 * 1e6
        diff = float(np.max(np.abs(module.fd(q, v, tau) - np.array(aba()))))
        loop_text = f"{loop * 1e6:.3f}" if loop is not None else "- (no cc)"
        native_text = f"{native * 1e6:.3f}" if native is not None else "-"
        print(f"| {name} | {ops} | {loop_text} | {native_text} | {via_ctypes:.3f} | {pinocchio:.3f} | {numpy_time:.3f} "
              f"| {diff:.1e} |")
    shutil.rmtree(work, ignore_errors=True)
    print()


def command() -> None:
    import json
    import resource
    print("## `robotspec simulate specs/panda.yaml --duration 10 --dt 0.001 -o run.rrd` (rk4), seconds\n")
    print(f"load average before: {os.getloadavg()[0]:.2f}\n")
    print("| run | wall | CPU (user + system) | integration (its summary) | in C |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as directory:
        environment = {**os.environ, "PYTHONPATH": str(ROOT), "XDG_CACHE_HOME": directory}
        for run in ("cold (empty kernel cache)", "warm", "warm", "warm"):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            out = subprocess.run([sys.executable, "-m", "robotspec", "simulate", str(ROOT / "specs" / "panda.yaml"),
                                  "--duration", "10", "--dt", "0.001", "-o", str(Path(directory) / "run.rrd"),
                                  "-f", "json", "--quiet"], capture_output=True, text=True, env=environment,
                                 check=True)
            wall = time.perf_counter() - start
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
            document = json.loads(out.stdout)
            print(f"| {run} | {wall:.2f} | {cpu:.2f} | {document['wall_time']['integration']:.3f} | "
                  f"{document['compiled']} |")
    print(f"\nload average after: {os.getloadavg()[0]:.2f}\n")


def integrate_loops() -> None:
    """The same rk4 run through run.py's Python loop and through native_loop.c."""
    from robotspec.simulate.model import SimulationModel
    from robotspec.simulate.run import simulate
    print("## rk4, Panda from home, 10 s at 1 ms: the Python loop beside the C loop, seconds\n")
    spec = load_spec(str(ROOT / "specs" / "panda.yaml"))
    model = SimulationModel(spec, spec.parameter_values())
    home = [0, -math.pi / 4, 0, -3 * math.pi / 4, 0, math.pi / 2, math.pi / 4]
    runs = {loop: simulate(model, home, np.zeros(7), 10.0, 1e-3, "rk4", compiled_loop=loop == "C")
            for loop in ("Python", "C")}
    difference = float(np.max(np.abs(runs["Python"].q - runs["C"].q)))
    print(f"Python loop {runs['Python'].wall_time:.3f}, C loop {runs['C'].wall_time:.3f}; "
          f"largest |q_Python - q_C| {difference:.1e}\n")


def drift(long: bool) -> None:
    from robotspec.simulate.model import SimulationModel
    from robotspec.simulate.run import simulate
    print("## Energy drift of the passive, undamped robot (relative to max(|E0|, T_max))\n")
    print("| robot | integrator | steps of 1 ms | largest drift | largest over the first / last second | wall s |")
    print("|---|---|---|---|---|---|")
    runs = [("rk4", 10_000)] + ([("semi-implicit", 100_000), ("variational", 100_000)] if long else [])
    for name in ("puma560", "panda"):
        spec = load_spec(str(ROOT / "specs" / f"{name}.yaml"))
        model = SimulationModel(spec, spec.parameter_values())
        for integrator, steps in runs:
            result = simulate(model, STARTS[name], np.zeros(spec.n), steps * 1e-3, 1e-3, integrator)
            d = result.drift
            tenth = (len(d) - 1) // 10 + 1
            print(f"| {name} | {integrator} | {steps} | {d.max():.3g} | {d[:1001].max():.3g} / {d[-1001:].max():.3g} "
                  f"(first / last tenth {d[:tenth].max():.3g} / {d[-tenth:].max():.3g}) | {result.wall_time:.1f} |")
    spec = load_spec(str(ROOT / "specs" / "panda.yaml"))
    home = [0, -math.pi / 4, 0, -3 * math.pi / 4, 0, math.pi / 2, math.pi / 4]
    for label, values in (("panda upright, falling from home", {}), ("panda ceiling-mounted (g = -9.81), from home",
                                                                      {"g": -9.81})):
        model = SimulationModel(spec, spec.parameter_values(values))
        for dt in (1e-3, 5e-4, 2.5e-4):
            result = simulate(model, home, np.zeros(7), 10.0, dt, "rk4")
            first = result.drift[:int(round(1 / dt)) + 1].max()
            print(f"| {label} | rk4 | {int(round(10 / dt))} of {dt * 1e3:g} ms | {result.drift.max():.3g} "
                  f"| {first:.3g} / {result.drift[-int(round(1 / dt)) - 1:].max():.3g} (fastest joint "
                  f"{np.max(np.abs(result.qd)):.0f} rad/s) | {result.wall_time:.1f} |")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--long", action="store_true", help="also the 10^5-step symplectic runs")
    parser.add_argument("--count", type=int, default=2000)
    arguments = parser.parse_args()
    print(f"load average at the start: {os.getloadavg()[0]:.2f}\n")
    per_call(arguments.count)
    integrate_loops()
    command()
    drift(arguments.long)
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
