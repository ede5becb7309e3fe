"""codegen --lang c --what fk of a closed chain against robotspec.loops (the library's fk, itself checked against
textbook closed forms in tests/test_loops_closed_form.py and tests/test_loops_delta.py)."""

from __future__ import annotations

import ctypes
import shutil
import subprocess

import numpy as np
import pytest

from conftest import ROOT
from robotspec.codegen.closed_c import closed_c_files
from robotspec.loops.check import check_loops
from robotspec.loops.kinematics import closed_fk
from robotspec.spec.loader import load_spec

CC = shutil.which("cc") or shutil.which("gcc")
LOOPS = ROOT / "specs" / "loops"


def library(structure, tmp_path):
    source = tmp_path / "fk.c"
    source.write_text(closed_c_files(structure, prefix="chain", what=("fk",))["source"], encoding="utf-8")
    path = tmp_path / "fk.so"
    subprocess.run([CC, "-std=c99", "-O0", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC", str(source), "-o",
                    str(path), "-lm"], check=True, capture_output=True, timeout=120)
    return ctypes.CDLL(str(path))


def pointer(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def wrapped_difference(structure, a, b):
    """|a - b|_inf with the angle coordinates' differences taken modulo 2 pi."""
    from robotspec.kinematics.model import angle_coordinates
    angles = set(angle_coordinates(structure.spec))
    d = np.asarray(a) - np.asarray(b)
    for k, q in enumerate(structure.spec.coordinates):
        if q in angles:
            d[k] = np.pi - (np.pi - d[k]) % (2 * np.pi)
    return float(np.max(np.abs(d)))


@pytest.mark.skipif(CC is None, reason="no C compiler (cc or gcc) on PATH")
@pytest.mark.parametrize("name, grid", [("five-bar.yaml", [[0.3, 1.9], [-1.0, 0.4], [2.5, 2.0]]),
                                        ("four-bar.yaml", [[0.7], [2.2], [-1.9]]),
                                        ("delta.yaml", [[0.2, 0.7, -0.4]])])
def test_c_closed_form_fk_gives_the_library_modes(name, grid, tmp_path):
    """PREFIX_fk (the closed form's branches, polished by Newton) writes every assembly mode closed_fk finds in
    closed form, each closing the loops to 1e-12 (the library's residual over every loop row); PREFIX_fk_newton
    (the route of chains without a closed form) from a start near a mode reaches that mode."""
    structure = check_loops(load_spec(LOOPS / name))
    c = library(structure, tmp_path)
    n = structure.spec.n
    c.chain_fk.restype = ctypes.c_int
    c.chain_fk_newton.restype = ctypes.c_int
    passive = list(structure.kernel.equations.passive)
    rng = np.random.default_rng(4)
    for actuated in grid:
        expected = closed_fk(structure, actuated)
        assert expected.method == "closed form"
        modes = np.zeros(4096 * n)
        count = c.chain_fk(pointer(np.ascontiguousarray(actuated, dtype=float)), pointer(modes))
        found = modes[:count * n].reshape(count, n)
        assert count == len(expected.modes), (actuated, count, len(expected.modes))
        for q in found:
            assert np.max(np.abs(structure.kernel.residual(q))) <= 1e-12
            assert min(wrapped_difference(structure, q, mode.q) for mode in expected.modes) <= 1e-9
        for mode in expected.modes:     # PREFIX_fk_newton from a start near a mode reaches that mode
            start = mode.q.copy()
            start[passive] += rng.uniform(-0.02, 0.02, len(passive))
            q = np.zeros(n)
            assert c.chain_fk_newton(pointer(np.ascontiguousarray(actuated, dtype=float)), pointer(start),
                                     pointer(q)) == 0
            assert np.max(np.abs(structure.kernel.residual(q))) <= 1e-12
            assert wrapped_difference(structure, q, mode.q) <= 1e-9


def test_codegen_c_fk_through_the_cli(cli):
    """codegen --lang c --what fk writes the fk functions (and no dynamics) through the CLI."""
    done = cli("codegen", LOOPS / "four-bar.yaml", "--lang", "c", "--what", "fk")
    assert done.status == 0, done
    assert "_fk_newton(" in done.stdout and "_fk(" in done.stdout and "closed_dynamics" not in done.stdout
