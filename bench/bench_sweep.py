"""A 100,000-step PUMA 560 sweep written to .rrd, and the numeric kernel against plain baselines, same run.

Figures:
(1) the sweep, stage by stage: deriving and compiling the kernel, evaluating frames, end
    effector, Jacobian and its measures (manipulability, det, smallest singular value) at
    every step, and writing the .rrd; then the whole `robotspec sweep` command, start-up
    included (goal: under 5 s on the 2-core CI machine);
(2) throughput in configurations per second of the compiled kernel (all six frames, the
    end effector and the 6 x 6 geometric Jacobian per configuration) against a plain
    per-configuration numpy DH loop computing the same (products of A_i, then the Jacobian
    columns z x (p - o), z), and against sympy substitution per configuration, which a
    sweep never does.

    python bench/bench_sweep.py
"""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

from robotspec import forward_kinematics, load_spec
from robotspec.record import RecordingFile
from robotspec.compile.kinematics import compile_kinematics
from robotspec.sweep import evaluate, path_sweep

ROOT = pathlib.Path(__file__).resolve().parent.parent
SPEC = ROOT / "specs" / "puma560.yaml"
STEPS = 100_000
PATH = ["home", "ready", "stretch", "home"]


def timed(function):
    start = time.perf_counter()
    value = function()
    return time.perf_counter() - start, value


def dh_loop(rows, q):
    """Plain numpy, one configuration at a time: H_0^i = prod Rz Tz Tx Rx, then J (Spong eq. 4.64)."""
    frames = []
    H = np.eye(4)
    for (a, alpha, d, offset), qi in zip(rows, q):
        theta = offset + qi
        ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
        H = H @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st],
                          [0.0, sa, ca, d], [0.0, 0.0, 0.0, 1.0]])
        frames.append(H)
    p = frames[-1][:3, 3]
    J = np.empty((6, len(rows)))
    for i, previous in enumerate([np.eye(4)] + frames[:-1]):
        z, o = previous[:3, 2], previous[:3, 3]
        J[:3, i] = np.cross(z, p - o)
        J[3:, i] = z
    return frames, J


def main() -> None:
    spec = load_spec(SPEC)
    values = spec.parameter_values()
    sweep = path_sweep(spec, values, PATH, STEPS)

    compile_s, kinematics = timed(lambda: compile_kinematics(spec, values))
    evaluate_s, result = timed(lambda: evaluate(spec, kinematics, sweep))
    with tempfile.TemporaryDirectory() as directory:
        target = os.path.join(directory, "puma560.rrd")

        def write():
            with RecordingFile(target) as recording:
                recording.write(result)
        write_s, _ = timed(write)
        size = os.path.getsize(target)
        command = [sys.executable, "-m", "robotspec", "sweep", str(SPEC), "--path", ",".join(PATH),
                   "--steps", str(STEPS), "-o", target, "--quiet"]
        command_s, _ = timed(lambda: subprocess.run(command, check=True, stderr=subprocess.DEVNULL))

    print(f"PUMA 560, {STEPS:,} steps along {' -> '.join(PATH)}")
    for label, seconds in (("derive + compile the kernel", compile_s),
                           ("evaluate frames, J, w, det J, sigma_min", evaluate_s),
                           (f"write the .rrd ({size / 2 ** 20:.0f} MiB)", write_s),
                           ("in-process total", compile_s + evaluate_s + write_s),
                           ("`robotspec sweep`, start-up included", command_s)):
        print(f"  {label:<42} {seconds:6.2f} s")
    print("  (goal: the command under 5 s)")

    q = sweep.q
    kernel = kinematics.kernel
    kernel_s, _ = timed(lambda: kernel(q))
    rows = [(float(link.a.subs(values)), float(link.alpha.subs(values)), float(link.d.subs(values)), 0.0)
            for link in spec.links]
    loop_n = 5_000
    loop_s, _ = timed(lambda: [dh_loop(rows, row) for row in q[:loop_n]])
    symbolic_n = 20
    symbolic_s, _ = timed(lambda: [forward_kinematics(spec, {**values, **dict(zip(spec.coordinates, row))})
                                   for row in q[:symbolic_n]])
    frames, jacobian = dh_loop(rows, q[12345])
    out = kernel(q[12345])
    assert np.allclose(out["jacobian"][0], jacobian) and np.allclose(out["frame6"][0], frames[-1])

    print("\nthroughput, configurations per second (frames H_0^1..H_0^6, end effector, 6 x 6 J)")
    print(f"  compiled kernel (robotspec.compile.numeric)  {STEPS / kernel_s:>12,.0f}   ({STEPS:,} in {kernel_s:.3f} s)")
    print(f"  plain numpy DH loop, per config      {loop_n / loop_s:>12,.0f}   ({loop_n:,} in {loop_s:.3f} s)")
    print(f"  sympy substitution, per config (fk)  {symbolic_n / symbolic_s:>12,.1f}   "
          f"({symbolic_n} in {symbolic_s:.3f} s, frames only)")
    print(f"  kernel / numpy loop: {STEPS / kernel_s / (loop_n / loop_s):.0f}x")


if __name__ == "__main__":
    main()
