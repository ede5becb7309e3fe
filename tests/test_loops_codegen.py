"""codegen of a closed chain: the generated NumPy module against robotspec.loops (itself checked against
Pinocchio's constraint dynamics and the textbook closed forms in the other test_loops files)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys

import numpy as np

from conftest import ROOT
from robotspec.loops.check import check_loops
from robotspec.loops.dynamics import closed_dynamics
from robotspec.loops.kinematics import closed_fk
from robotspec.spec.loader import load_spec


def test_generated_fk_and_dynamics_of_the_five_bar(tmp_path):
    path = ROOT / "specs" / "loops" / "five-bar.yaml"
    out = tmp_path / "five_bar.py"
    done = subprocess.run([sys.executable, "-m", "robotspec", "codegen", str(path), "--what", "fk,dynamics",
                           "-o", str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    spec = importlib.util.spec_from_file_location("five_bar", out)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    structure = check_loops(load_spec(path), with_gamma=True)
    for mode in closed_fk(structure, [0.3, 1.9]).modes:     # both assembly modes
        q, H = module.fk([0.3, 1.9], mode.q + 0.03)          # a start near the mode
        assert np.max(np.abs(q - mode.q)) <= 1e-10 and np.max(np.abs(H - mode.pose)) <= 1e-10
        assert np.max(np.abs(module.residual(q))) <= 1e-12
        expected = closed_dynamics(structure, mode.q, [0.4, -0.8], [1.5, 2.0])
        generated = module.dynamics(q, [0.4, -0.8], [1.5, 2.0])
        for key, value in (("S", expected.S), ("D", expected.D), ("c", expected.c), ("g", expected.g),
                           ("tau", expected.tau)):
            assert np.max(np.abs(generated[key] - value)) <= 1e-9 * max(1.0, np.max(np.abs(value))), key


def test_codegen_of_a_closed_chain_refuses_what_it_does_not_write():
    path = ROOT / "specs" / "loops" / "four-bar.yaml"
    for extra in (["--lang", "c", "--what", "jacobian"], ["--what", "jacobian"]):
        done = subprocess.run([sys.executable, "-m", "robotspec", "codegen", str(path), *extra],
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 2 and done.stderr.startswith(f"{path}:") and "closed chain" in done.stderr
