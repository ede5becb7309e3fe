"""Generated code: operation counts and throughput, next to baselines and peers in the same run.

    python bench/bench_codegen.py [--batch 10000] [--repeat 5]

1. Operation counts (robotspec.compile.opcount rules: x**2 one mul, negation free,
   common subexpressions once; per configuration, the parameter block apart) of
   tau, M and g for the PUMA 560 with symbolic parameters and with Corke's
   numbers: robotspec's customized Newton-Euler with base parameters, the same
   without base parameters, and the in-repo baseline (Craig's plain
   Newton-Euler + one sympy CSE pass), all measured here; the peers' figures
   quoted in issue 7 (OpenSYMORO, SymPyBotics, the ARM package) beside them.
2. Throughput over a batch of configurations for the PUMA 560 and the Panda:
   the generated NumPy functions M and tau (one call on the whole batch), the
   generated C (a compiled loop, when cc exists), Pinocchio's crba and rnea
   (a Python loop over its bindings) and the Robotics Toolbox's rne (batched),
   when installed (`pip install -e '.[bench]'`); a missing peer is reported,
   not fatal. Each peer's results are compared with ours (max |difference|).
"""

from __future__ import annotations

import argparse
import importlib
import os
import shutil
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from robotspec.codegen.generate import code_model, render  # noqa: E402
from robotspec.dynamics.joint_frames import joint_frames  # noqa: E402
from robotspec.spec.loader import load_spec  # noqa: E402

QUOTED = {  # issue 7: figures measured on the peers (total operations)
    ("puma560-symbolic", "tau"): "OpenSYMORO 719 (597 with base parameters), plain NE + CSE 703, SymPyBotics 910",
    ("puma560-symbolic", "M"): "OpenSYMORO 595, SymPyBotics 739",
    ("puma560-symbolic", "g"): "plain NE 167, SymPyBotics 194",
    ("puma560", "tau"): "plain NE + CSE 499, ARM (hand-customized) 224 mul + 174 add = 398",
}
VARIANTS = (("robotspec (customized NE, base parameters)", "customized", True),
            ("customized NE, standard parameters", "customized", False),
            ("baseline: plain NE + one CSE pass", "plain", True))


def operation_counts() -> None:
    print("## Operation counts per configuration (mul + add + func; parameter block apart)\n")
    for name, mode in (("puma560-symbolic", "argument"), ("puma560", "baked")):
        spec = load_spec(str(ROOT / "specs" / f"{name}.yaml"))
        print(f"### {name} (parameters {mode})\n")
        print("| route | tau | M | g |")
        print("|---|---|---|---|")
        for label, route, grouped in VARIANTS:
            start = time.perf_counter()
            model = code_model(spec, ("tau", "M", "g"), parameters=mode, route=route, base_parameters=grouped)
            seconds = time.perf_counter() - start
            cells = []
            for function in ("tau", "M", "g"):
                per, block = model.counts(function)
                cells.append(f"{per.total} ({per.mul}m {per.add}a {per.func}f; block {block.total})")
            print(f"| {label} [{seconds:.1f} s] | " + " | ".join(cells) + " |")
        quoted = [f"{f}: {QUOTED[name, f]}" for f in ("tau", "M", "g") if (name, f) in QUOTED]
        print("\nQuoted peers (not measured here): " + "; ".join(quoted) + "\n")


# ----------------------------------------------------------------------------
# throughput


def best(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def numpy_module(model):
    module = types.ModuleType(f"generated_{model.robot}")
    exec(compile(render(model, "numpy")["source"], module.__name__, "exec"), module.__dict__)
    return module


C_DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "robot.h"
#define N %(n)d
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv) {
    int count = atoi(argv[1]), repeat = atoi(argv[2]);
    double *q = malloc(sizeof(double) * N * count), *out = malloc(sizeof(double) * N * N * count);
    srand(1);
    for (int i = 0; i < N * count; i++) q[i] = 3.0 * rand() / RAND_MAX - 1.5;
    double best_m = 1e30, best_tau = 1e30, sum = 0;
    for (int r = 0; r < repeat; r++) {
        double t0 = now();
        for (int i = 0; i < count; i++) M(q + N * i, out + N * N * i);
        double t1 = now();
        for (int i = 0; i < count; i++) tau(q + N * i, q + N * i, q + N * i, out + N * i);
        double t2 = now();
        if (t1 - t0 < best_m) best_m = t1 - t0;
        if (t2 - t1 < best_tau) best_tau = t2 - t1;
        sum += out[0];
    }
    printf("%%.6e %%.6e %%g\n", best_m / count, best_tau / count, sum);
    return 0;
}
"""


def c_throughput(model, count: int, repeat: int):
    cc = shutil.which("cc")
    if cc is None:
        return None, "no C compiler (cc) on this machine"
    n = len(model.coordinates)
    with tempfile.TemporaryDirectory() as directory:
        d = Path(directory)
        files = render(model, "c", "robot.h")
        (d / "robot.h").write_text(files["header"])
        (d / "robot.c").write_text(files["source"])
        (d / "main.c").write_text(C_DRIVER % {"n": n})
        subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Werror", "-D_POSIX_C_SOURCE=199309L", "-o",
                        str(d / "bench"), str(d / "main.c"), str(d / "robot.c"), "-lm"], check=True)
        result = subprocess.run([str(d / "bench"), str(count), str(repeat)], check=True, capture_output=True,
                                text=True)
    m, tau, _ = result.stdout.split()
    return (float(m), float(tau)), None


def optional(name: str):
    try:
        return importlib.import_module(name), None
    except ImportError as exc:
        return None, f"not installed ({exc}); pip install -e '.[bench]'"


def pinocchio_model(pin, spec):
    """The spec's chain as a Pinocchio model: joint placement Rx(alpha) Tx(a) Rz(theta0) Tz(d0), motion about z."""
    model = pin.Model()
    values = spec.parameter_values()
    frames = joint_frames(spec, values)
    ids = {0: 0}
    for f, coordinate in zip(frames, spec.coordinates):
        at_zero = {coordinate: 0}
        theta, d = float(f.theta.subs(at_zero)), float(f.d.subs(at_zero))
        alpha, a = float(f.alpha), float(f.a)
        rx = pin.utils.rotate("x", alpha)
        placement = pin.SE3(rx, rx @ np.array([a, 0.0, 0.0])) * pin.SE3(pin.utils.rotate("z", theta),
                                                                        np.array([0.0, 0.0, d]))
        joint = pin.JointModelPZ() if f.prismatic else pin.JointModelRZ()
        ids[f.index] = model.addJoint(ids[f.parent], joint, placement, f"joint{f.index}")
        mass, cx, cy, cz, ixx, ixy, ixz, iyy, iyz, izz = (float(x) for x in f.centroid)
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        model.appendBodyToJoint(ids[f.index], pin.Inertia(mass, np.array([cx, cy, cz]), inertia), pin.SE3.Identity())
        model.armature[f.index - 1] = float(f.motor)
    model.gravity.linear = np.array([float(g.subs(values)) for g in spec.gravity])
    return model


def rtb_robot(rtb, spec):
    values = spec.parameter_values()
    links = []
    for link, coordinate in zip(spec.links, spec.coordinates):
        num = lambda e: float(e.subs(values).subs({coordinate: 0}))  # noqa: E731
        standard = spec.convention == "standard"
        cls = {("revolute", True): rtb.RevoluteDH, ("revolute", False): rtb.RevoluteMDH,
               ("prismatic", True): rtb.PrismaticDH, ("prismatic", False): rtb.PrismaticMDH}[link.joint, standard]
        kwargs = dict(a=num(link.a), alpha=num(link.alpha), m=num(link.mass), r=[num(c) for c in link.com],
                      I=np.array(link.inertia.subs(values), dtype=float))
        if link.joint == "revolute":
            kwargs.update(d=num(link.d), offset=num(link.theta))
        else:
            kwargs.update(theta=num(link.theta), offset=num(link.d))
        if link.motor:
            kwargs.update(Jm=num(link.motor.inertia), G=num(link.motor.gear_ratio))
        links.append(cls(**kwargs))
    robot = rtb.DHRobot(links, name=spec.name)
    robot.gravity = [float(g.subs(values)) for g in spec.gravity]
    return robot


def throughput(count: int, repeat: int) -> None:
    print(f"## Throughput: batch of {count} configurations, microseconds per configuration (best of {repeat})\n")
    pin, pin_missing = optional("pinocchio")
    rtb, rtb_missing = optional("roboticstoolbox")
    print("| robot | numpy M | numpy tau | C M | C tau | pinocchio crba | pinocchio rnea | rtb rne (batched) |")
    print("|---|---|---|---|---|---|---|---|")
    notes = []
    for name in ("puma560", "panda"):
        spec = load_spec(str(ROOT / "specs" / f"{name}.yaml"))
        model = code_model(spec, ("M", "tau"))
        module = numpy_module(model)
        rng = np.random.default_rng(0)
        q, qd, qdd = (rng.uniform(-1.5, 1.5, (count, spec.n)) for _ in range(3))
        M, tau = module.M(q), module.tau(q, qd, qdd)
        row = [f"{best(lambda: module.M(q), repeat) / count * 1e6:.3f}",
               f"{best(lambda: module.tau(q, qd, qdd), repeat) / count * 1e6:.3f}"]
        c, c_missing = c_throughput(model, count, repeat)
        row += [f"{c[0] * 1e6:.3f}", f"{c[1] * 1e6:.3f}"] if c else ["-", "-"]
        if c_missing:
            notes.append(f"C: {c_missing}")
        if pin:
            pmodel = pinocchio_model(pin, spec)
            data = pmodel.createData()

            def crba():
                return [pin.crba(pmodel, data, x).copy() for x in q]

            def rnea():
                return [pin.rnea(pmodel, data, x, v, a).copy() for x, v, a in zip(q, qd, qdd)]
            row += [f"{best(crba, repeat) / count * 1e6:.3f}", f"{best(rnea, repeat) / count * 1e6:.3f}"]
            pM = np.array(crba())
            pM = np.triu(pM) + np.triu(pM, 1).transpose(0, 2, 1)
            notes.append(f"{name}: max |M - pinocchio crba| = {np.abs(M - pM).max():.1e}, "
                         f"max |tau - pinocchio rnea| = {np.abs(tau - np.array(rnea())).max():.1e}")
        else:
            row += ["-", "-"]
        if rtb:
            robot = rtb_robot(rtb, spec)
            row.append(f"{best(lambda: robot.rne(q, qd, qdd), repeat) / count * 1e6:.3f}")
            notes.append(f"{name}: max |tau - rtb rne| = {np.abs(tau - robot.rne(q, qd, qdd)).max():.1e}")
        else:
            row.append("-")
        print(f"| {name} | " + " | ".join(row) + " |")
    if pin_missing:
        notes.append(f"pinocchio: {pin_missing}")
    if rtb_missing:
        notes.append(f"roboticstoolbox: {rtb_missing}")
    print()
    for note in notes:
        print(f"- {note}")
    print()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--batch", type=int, default=10000)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-counts", action="store_true")
    args = parser.parse_args()
    print(f"robotspec bench_codegen: python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"{os.cpu_count()} cores\n")
    if not args.skip_counts:
        operation_counts()
    throughput(args.batch, args.repeat)


if __name__ == "__main__":
    main()
