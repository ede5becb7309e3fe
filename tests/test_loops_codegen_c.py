"""codegen --lang c of a closed chain against the generated NumPy module (itself checked against robotspec.loops
in tests/test_loops_codegen.py, which Pinocchio checks in tests/test_loops_dynamics.py)."""

from __future__ import annotations

import ctypes
import importlib.util
import shutil
import subprocess

import numpy as np
import pytest

from conftest import ROOT
from robotspec.codegen.closed import closed_numpy_module
from robotspec.codegen.closed_c import closed_c_files
from robotspec.loops.check import check_loops
from robotspec.loops.kinematics import closed_fk
from robotspec.spec.loader import load_spec

CC = shutil.which("cc") or shutil.which("gcc")
LOOPS = ROOT / "specs" / "loops"


def generate(structure, tmp_path):
    """(the C library, the NumPy module) of ``structure``, written in-process (the CLI's path is
    tests/test_loops_codegen.py's)."""
    source = tmp_path / "closed.c"
    source.write_text(closed_c_files(structure, prefix="chain")["source"], encoding="utf-8")
    library = tmp_path / "closed.so"
    subprocess.run([CC, "-std=c99", "-O0", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC", str(source), "-o",
                    str(library), "-lm"], check=True, capture_output=True, timeout=120)
    python = tmp_path / "closed_module.py"
    python.write_text(closed_numpy_module(structure), encoding="utf-8")
    loaded = importlib.util.spec_from_file_location("closed_module", python)
    module = importlib.util.module_from_spec(loaded)
    loaded.loader.exec_module(module)
    return ctypes.CDLL(str(library)), module


def array(values):
    return np.ascontiguousarray(values, dtype=float)


def pointer(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


@pytest.mark.skipif(CC is None, reason="no C compiler (cc or gcc) on PATH")
@pytest.mark.parametrize("name, actuated, qd_a, qdd_a", [("five-bar.yaml", [0.3, 1.9], [0.4, -0.8], [1.5, 2.0]),
                                                        ("four-bar.yaml", [0.7], [2.0], [-1.0])])
def test_c_dynamics_equal_the_numpy_module(name, actuated, qd_a, qdd_a, tmp_path):
    structure = check_loops(load_spec(LOOPS / name), with_gamma=True)
    c, module = generate(structure, tmp_path)
    c.chain_closed_dynamics.restype = ctypes.c_int
    c.chain_closed_inverse_dynamics.restype = ctypes.c_int
    n, m = structure.spec.n, len(actuated)
    for mode in closed_fk(structure, actuated).modes:        # every assembly mode
        q = array(mode.q)
        expected = module.dynamics(q, qd_a, qdd_a)
        S, D, cc, g, tau = array(np.zeros((n, m))), array(np.zeros((m, m))), *(array(np.zeros(m)) for _ in range(3))
        status = c.chain_closed_dynamics(pointer(q), pointer(array(qd_a)), pointer(array(qdd_a)), pointer(S),
                                         pointer(D), pointer(cc), pointer(g), pointer(tau))
        assert status == 0
        for key, value in (("S", S), ("D", D), ("c", cc), ("g", g), ("tau", tau)):
            assert np.max(np.abs(value - expected[key])) <= 1e-10 * max(1.0, np.max(np.abs(expected[key]))), key
        fused = array(np.zeros(m))     # closed_inverse_dynamics: one straight-line function, no M, J_p factored once
        assert c.chain_closed_inverse_dynamics(pointer(q), pointer(array(qd_a)), pointer(array(qdd_a)),
                                               pointer(fused)) == 0
        assert np.max(np.abs(fused - expected["tau"])) <= 1e-10 * max(1.0, np.max(np.abs(expected["tau"])))
        residual = array(np.zeros(len(structure.rows)))
        c.chain_residual(pointer(q), pointer(residual))
        assert np.max(np.abs(residual - module.residual(q))) <= 1e-14
    if name == "five-bar.yaml":     # J_p singular where links 3 and 4 align (q2 + q3 = q1 + q4): refused, nothing written
        tau = array(np.full(m, 7.0))
        status = c.chain_closed_dynamics(pointer(array(np.zeros(n))), pointer(array(qd_a)), pointer(array(qdd_a)),
                                         None, None, None, None, pointer(tau))
        assert status == 1 and np.all(tau == 7.0)
        status = c.chain_closed_inverse_dynamics(pointer(array(np.zeros(n))), pointer(array(qd_a)),
                                                 pointer(array(qdd_a)), pointer(tau))
        assert status == 1 and np.all(tau == 7.0)

