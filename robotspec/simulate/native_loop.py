"""The integrators' loops in C: many steps per call into native_loop.c (the same steps as run.py's).

A Python loop around compiled kernels spends most of a step in the interpreter (four kernel
calls, array arithmetic and the bookkeeping of rk4: about 0.1 ms a step on the Panda, so 1 s
for 10 s at 1 kHz; the symplectic methods' Newton iterations more). ``native_loop.c`` is fixed
text (no spec or command-line text in it), compiled once per compiler and kept in the kernel
cache like the kernels (robotspec.compile.native.build_library); it calls the kernels through
their C function pointers and writes the rows of run.py's recorder directly, ``CHUNK`` steps
per call, so a progress bar still moves.

It applies when every kernel a step needs is compiled C (the damping and friction forces are
outputs of the state and Lagrangian kernels, robotspec.simulate.model); without a C compiler
run.py's Python loop runs (the same steps: tests/test_simulate_native_loop.py compares the two).
"""

from __future__ import annotations

import ctypes
import functools
import os
import tempfile

import numpy as np

from robotspec.compile import kernel_cache
from robotspec.compile.native import build_library
from robotspec.spec.errors import RobotspecError

METHODS = {"rk4": 0, "semi-implicit": 1, "variational": 2}
TORQUES = {"zero": 0, "gravity": 1, "pd": 2, "expressions": 3}
CHUNK = 1000
"""Steps per call (between progress reports)."""
OK, EVALUATION_FAILED, DIVERGED, NOT_CONVERGED, NO_MEMORY = range(5)


@functools.lru_cache(maxsize=1)
def _integrate():
    """The C ``integrate`` function, or None without a compiler (the library stays loaded while the
    process runs; a temporary copy is removed once loaded)."""
    with open(os.path.join(os.path.dirname(__file__), "native_loop.c")) as handle:
        source = handle.read()
    with tempfile.TemporaryDirectory(prefix="robotspec-loop-") as work:
        library = build_library(source, kernel_cache.directory(), work)
        if library is None:
            return None
        function = ctypes.CDLL(library).integrate   # the function keeps its library loaded
    pointer = ctypes.c_void_p
    function.argtypes = [pointer] * 8
    function.restype = ctypes.c_long
    return function


def _address(array: np.ndarray) -> int:
    return array.ctypes.data


def _start(slices: dict, name: str) -> int:
    """The offset of output ``name`` in a kernel's result, -1 when it has none."""
    return slices[name].start if name in slices else -1


def applies(model, torque, integrator: str) -> bool:
    """The C loop can run this simulation (module docstring)."""
    if not model.state.native or model.state.address is None:
        return False
    if torque.kind in ("gravity", "pd") and model.gravity_kernel.address is None:
        return False
    if torque.kind == "expressions" and (torque.kernel is None or torque.kernel.address is None):
        return False
    if torque.kind not in TORQUES:
        return False
    if integrator != "rk4" and model.lagrangian.address is None:
        return False
    return _integrate() is not None


def run(model, torque, integrator: str, q, qd, h: float, steps: int, record, progress, where,
        iterations: int, tolerance: float) -> tuple[bool, int] | None:
    """Integrate with native_loop.c into ``record`` (run.py's recorder): None when done; (diverged, step)
    when an implicit step's iteration diverged or did not converge (run.py words it); the located error
    of run.py's loops when D or the state fails at a step."""
    n = model.n
    state = model.state
    slices = state.offsets()
    torque_kernel = {"gravity": model.gravity_kernel, "pd": model.gravity_kernel,
                     "expressions": torque.kernel}.get(torque.kind)
    torque_size = sum(r * c for r, c in torque_kernel.shapes.values()) if torque_kernel else 0
    symplectic = integrator != "rk4"
    lagrangian = model.lagrangian if symplectic else None
    lagrangian_slices = lagrangian.offsets() if lagrangian else {"dLdq": slice(0, 0), "M": slice(0, 0)}
    gains = torque.gains or (0.0, 0.0)
    target = np.ascontiguousarray(torque.target if torque.target is not None else np.zeros(n), dtype=float)
    reals = np.array([h, gains[0], gains[1], model.pivot_floor, tolerance], dtype=float)
    kernels = (ctypes.c_void_p * 3)(state.address, torque_kernel.address if torque_kernel else None,
                                    lagrangian.address if lagrangian else None)
    carry = np.concatenate([q, qd, np.zeros(n), [0.0, 0.0, 0.0]])
    outputs = [record.t, record.q, record.qd, record.qdd, record.tau, record.kinetic, record.potential,
               record.work_in, record.dissipated]
    output_pointers = (ctypes.c_void_p * 9)(*(_address(a) for a in outputs))
    bad, status = np.zeros(3 * n + 1), np.zeros(2, dtype=np.int64)
    integrate = _integrate()
    for first in range(0, steps, CHUNK):
        last = min(first + CHUNK, steps)
        ints = np.array([n, steps, first, last, sum(r * c for r, c in state.shapes.values()), slices["fd"].start,
                         slices["pivots"].start, slices["M"].start, slices["V"].start, TORQUES[torque.kind],
                         torque_size, 0, sum(r * c for r, c in lagrangian.shapes.values()) if lagrangian else 0,
                         lagrangian_slices["dLdq"].start, lagrangian_slices["M"].start, iterations,
                         _start(slices, "dissipation"), _start(lagrangian_slices, "dissipation"),
                         METHODS[integrator]], dtype=np.int64)
        done = integrate(_address(ints), _address(reals), kernels, _address(target), _address(carry),
                         output_pointers, _address(bad), _address(status))
        if not done:
            code, step = int(status[0]), int(status[1])
            if code == EVALUATION_FAILED:
                model.evaluate(bad[:n], bad[n:2 * n], bad[2 * n:3 * n], where(step, float(bad[3 * n])))
                raise RobotspecError(f"the state is not finite {where(step, float(bad[3 * n]))()}: the integration "
                                     "diverged; reduce --dt")
            if code == NO_MEMORY:
                raise MemoryError("the C integrator's work space")
            return code == DIVERGED, step
        if progress is not None:
            progress(last, steps)
    return None
