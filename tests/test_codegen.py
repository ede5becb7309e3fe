"""Generated code (robotspec.codegen.generate) against independent references.

- NumPy, C and Python functions (fk, jacobian, M, C, g, tau) of every robot in
  specs/ against the oracle, tests/reference.py's Robot built from the robots
  typed in tests/robot_data.py (trees and coordinate maps by linearity, motor
  inertia, damping, joint and point springs from their definitions; g is
  gravity alone, as in robotspec.dynamics.lagrange), at random configurations,
  to 1e-10; C(q, qd) qd against the oracle's Newton-Euler velocity terms.
- The operation counts in the header against a count of the printed C
  operators (Python's ast on each C expression), and the counting rules on
  hand-written expressions.
- C compiled with the machine's cc -O2 -Wall -Werror (skipped without one).
"""

from __future__ import annotations

import ast
import ctypes
import json
import os
import shutil
import subprocess
import sys
import types
import zlib
from pathlib import Path

import numpy as np
import pytest
import sympy
from typer.testing import CliRunner

from robotspec.cli import app, main
from robotspec.codegen.generate import c_prefix, code_model, render
from robotspec.dynamics.lagrange import equations_of_motion
from robotspec.dynamics.checks import numeric as dynamics_numeric
from robotspec.spec.errors import RobotspecError
from robotspec.compile.opcount import OpCount, count_expr
from robotspec.spec.loader import load_spec, loads_spec

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import reference as ref  # noqa: E402
import robot_data  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SPECS = sorted((ROOT / "specs").glob("*.yaml"))
CC = shutil.which("cc")
TOL = 1e-10


def close(actual, expected, what=""):
    scale = max(1.0, float(np.abs(expected).max()) if np.size(expected) else 1.0)
    np.testing.assert_allclose(actual, expected, rtol=TOL, atol=TOL * scale, err_msg=what)


def random_values(spec, rng):
    """Every symbolic parameter gets a random value (a random, not necessarily physical, robot)."""
    return {p.name: sympy.Float(rng.uniform(0.3, 1.2)) for p in spec.parameters if p.value is None}


# ----------------------------------------------------------------------------
# generated modules


def numpy_module(model):
    module = types.ModuleType(f"generated_{model.robot.replace('-', '_')}")
    exec(compile(render(model, "numpy")["source"], module.__name__, "exec"), module.__dict__)
    return module


def python_module(model):
    module = types.ModuleType("generated_python")
    exec(compile(render(model, "python")["source"], module.__name__, "exec"), module.__dict__)
    return module


class CLibrary:
    """The C flavour compiled with cc -O2 -Wall -Werror into a shared library, called through ctypes."""

    def __init__(self, model, directory: Path):
        files = render(model, "c", "robot.h")
        (directory / "robot.h").write_text(files["header"])
        (directory / "robot.c").write_text(files["source"])
        library = directory / "librobot.so"
        result = subprocess.run([CC, "-std=c99", "-O2", "-Wall", "-Werror", "-shared", "-fPIC", "-o", str(library),
                                 str(directory / "robot.c"), "-lm"], capture_output=True, text=True)
        assert result.returncode == 0, result.stderr
        self.lib = ctypes.CDLL(str(library))
        self.model = model
        self.prefix = c_prefix(model)

    def __call__(self, name, *args, params=None):
        function = self.model.function(name)
        arrays = [np.ascontiguousarray(a, dtype=float) for a in args]
        if params is not None:
            arrays.append(np.ascontiguousarray(params, dtype=float))
        rows, cols = function.shape
        out = np.zeros(rows * cols)
        pointer = ctypes.POINTER(ctypes.c_double)
        getattr(self.lib, f"{self.prefix}_{name}")(*(a.ctypes.data_as(pointer) for a in arrays), out.ctypes.data_as(pointer))
        return out if cols == 1 else out.reshape(rows, cols)


# ----------------------------------------------------------------------------
# fixtures: one model per spec (baked with random values for symbolic parameters)


_MODELS = {}


def baked(path):
    """(spec, model, oracle): symbolic parameters get random values, in both."""
    if path not in _MODELS:
        spec = load_spec(str(path))
        overrides = random_values(spec, np.random.default_rng(zlib.crc32(path.name.encode())))
        model = code_model(spec, parameters="baked", overrides=overrides)
        _MODELS[path] = (spec, model, robot_data.robot(path.stem, **overrides))
    return _MODELS[path]


def argument_model():
    """The symbolic PUMA with every parameter an argument of the generated functions."""
    key = "argument"
    if key not in _MODELS:
        spec = load_spec(str(ROOT / "specs" / "puma560-symbolic.yaml"))
        _MODELS[key] = (spec, code_model(spec, ("M", "g", "tau", "fk"), parameters="argument"))
    return _MODELS[key]


def samples(spec, rng, count=3):
    for _ in range(count):
        yield tuple(rng.uniform(-1.5, 1.5, spec.n) for _ in range(3))


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_numpy_against_reference(path):
    spec, model, reference = baked(path)
    module = numpy_module(model)
    rng = np.random.default_rng(3)
    for q, qd, qdd in samples(spec, rng):
        close(module.tau(q, qd, qdd), reference.tau(q, qd, qdd), f"{spec.name} tau")
        close(module.g(q), reference.g(q), f"{spec.name} g")
        close(module.M(q), reference.M(q), f"{spec.name} M")
        close(module.fk(q), reference.fk(q), f"{spec.name} fk")
        close(module.jacobian(q), reference.jacobian(q), f"{spec.name} jacobian")


@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_coriolis_matrix_against_reference_and_skew_symmetry(path):
    """C qd equals Newton-Euler's velocity terms; Mdot - 2C is skew (Mdot by central differences)."""
    spec, model, reference = baked(path)
    module = numpy_module(model)
    rng = np.random.default_rng(11)
    for q, qd, _ in samples(spec, rng, count=2):
        C = module.C(q, qd)
        close(C @ qd, reference.cqd(q, qd), f"{spec.name} C qd")
        h = 1e-6
        Mdot = (module.M(q + h * qd) - module.M(q - h * qd)) / (2 * h)
        N = Mdot - 2 * C
        np.testing.assert_allclose(N + N.T, 0, atol=1e-6 * max(1.0, np.abs(Mdot).max()))


@pytest.mark.skipif(CC is None, reason="no C compiler (cc) on this machine: the C flavour is not compiled")
@pytest.mark.parametrize("path", SPECS, ids=lambda p: p.stem)
def test_c_against_reference(path, tmp_path):
    spec, model, reference = baked(path)
    library = CLibrary(model, tmp_path)
    rng = np.random.default_rng(11)
    for q, qd, qdd in samples(spec, rng, 2):
        close(library("tau", q, qd, qdd), reference.tau(q, qd, qdd), f"{spec.name} C tau")
        close(library("C", q, qd) @ qd, reference.cqd(q, qd), f"{spec.name} C C(q, qd) qd")
        for name in ("g", "M", "fk", "jacobian"):
            close(library(name, q), getattr(reference, name)(q), f"{spec.name} C {name}")


def test_batches_and_shapes():
    spec, model, reference = baked(ROOT / "specs" / "puma560.yaml")
    module = numpy_module(model)
    rng = np.random.default_rng(2)
    q, qd, qdd = (rng.uniform(-2, 2, (5, 6)) for _ in range(3))
    M, tau = module.M(q), module.tau(q, qd, qdd)
    assert M.shape == (5, 6, 6) and tau.shape == (5, 6)
    assert module.M(q[0]).shape == (6, 6) and module.fk(q).shape == (5, 4, 4)
    assert module.jacobian(q).shape == (5, 6, 6) and module.g(q[0]).shape == (6,)
    for k in range(5):
        close(M[k], reference.M(q[k]))
        close(tau[k], reference.tau(q[k], qd[k], qdd[k]))
    with pytest.raises(ValueError):
        module.M(np.zeros(5))


def test_parameters_as_argument(tmp_path):
    """The symbolic PUMA with all 65 parameters passed at run time, numpy and C, against the reference."""
    spec, model = argument_model()
    module = numpy_module(model)
    rng = np.random.default_rng(9)
    library = CLibrary(model, tmp_path) if CC else None
    for _ in range(2):
        values = random_values(spec, rng)
        params = [float(values[s.name]) for s in model.parameters]
        reference = robot_data.robot("puma560-symbolic", **values)
        q, qd, qdd = (rng.uniform(-2, 2, 6) for _ in range(3))
        close(module.tau(q, qd, qdd, params), reference.tau(q, qd, qdd))
        close(module.M(q, params), reference.M(q))
        close(module.g(q, params), reference.g(q))
        if library:
            close(library("tau", q, qd, qdd, params=params), reference.tau(q, qd, qdd))
            close(library("M", q, params=params), reference.M(q))
    assert module.PARAMETERS == tuple(p.name for p in spec.parameters)


@pytest.mark.parametrize("name", ["stanford", "five-bar", "belt-2r"])
def test_python_flavour_against_reference(name):
    spec, model, reference = baked(ROOT / "specs" / f"{name}.yaml")
    plain = python_module(model)
    for q, qd, qdd in samples(spec, np.random.default_rng(4), 2):
        close(np.array(plain.tau(list(q), list(qd), list(qdd))), reference.tau(q, qd, qdd), f"{name} tau")
        close(np.array(plain.C(list(q), list(qd))) @ qd, reference.cqd(q, qd), f"{name} C(q, qd) qd")
        for function in ("M", "g", "fk", "jacobian"):
            close(np.array(getattr(plain, function)(list(q))), getattr(reference, function)(q), f"{name} {function}")


@pytest.mark.parametrize("route, grouped, name", [("customized", False, "stanford"), ("plain", True, "belt-2r")])
def test_other_routes_agree_with_reference(route, grouped, name):
    """The bench's variants (standard parameters; the plain baseline) are right too."""
    spec = load_spec(str(ROOT / "specs" / f"{name}.yaml"))
    model = code_model(spec, ("M", "g", "tau"), parameters="argument", route=route, base_parameters=grouped)
    values = random_values(spec, np.random.default_rng(6))
    params = [float(values.get(p.name, p.value)) for p in spec.parameters]
    module, reference = numpy_module(model), robot_data.robot(name, **values)
    q, qd, qdd = next(samples(spec, np.random.default_rng(6)))
    close(module.tau(q, qd, qdd, params), reference.tau(q, qd, qdd))
    close(module.M(q, params), reference.M(q))
    close(module.g(q, params), reference.g(q))


def test_joint_spring_damping_motor():
    """tau adds k (deflection - rest), b qd_j and r^2 Jm qdd_j (docs/spec-format.md); M adds r^2 Jm."""
    spec = loads_spec("""
robotspec: 1
convention: modified
links:
  - {joint: revolute, d: 0.3, mass: 2, com: [0.1, 0.02, 0], inertia: {izz: 0.1}, damping: 0.4,
     motor: {inertia: 0.01, gear_ratio: 5}}
  - {joint: prismatic, alpha: pi/2, theta: pi/6, mass: 1.5, com: [0, 0.05, 0.1], inertia: {ixx: 0.02, iyy: 0.03},
     spring: {k: 30, rest: 0.2}}
  - {joint: revolute, alpha: -pi/3, a: 0.2, theta: q3 + pi/6, mass: 1, com: [0.1, 0, 0],
     inertia: {ixx: 0.01, iyy: 0.02, izz: 0.03, ixy: 0.001}, spring: {k: 5, rest: -0.1}, damping: 0.2}
""")
    model = code_model(spec, ("M", "g", "tau"))
    reference = ref.Robot("motors-springs", ["q1", "d2", "q3"], [  # the spec above, typed
        ref.TreeLink(ref.SerialLink("R", d=0.3, mass=2, com=(0.1, 0.02, 0), inertia=np.diag([0, 0, 0.1])), 0,
                     [1, 0, 0], damping=0.4, motor=5**2 * 0.01),
        ref.TreeLink(ref.SerialLink("P", alpha=np.pi / 2, theta=np.pi / 6, mass=1.5, com=(0, 0.05, 0.1),
                                    inertia=np.diag([0.02, 0.03, 0])), 1, [0, 1, 0], spring=(30, 0.2)),
        ref.TreeLink(ref.SerialLink("R", alpha=-np.pi / 3, a=0.2, theta=np.pi / 6, mass=1, com=(0.1, 0, 0),
                                    inertia=[[0.01, 0.001, 0], [0.001, 0.02, 0], [0, 0, 0.03]]), 2, [0, 0, 1],
                     spring=(5, -0.1), damping=0.2),
    ], convention="modified")
    module = numpy_module(model)
    lagrange = dynamics_numeric(equations_of_motion(spec, spec.parameter_values()))
    for q, qd, qdd in samples(spec, np.random.default_rng(12), 2):
        close(module.tau(q, qd, qdd), reference.tau(q, qd, qdd))
        close(module.tau(q, qd, qdd), lagrange(q, qd, qdd)[-1], "Newton-Euler tau vs Euler-Lagrange tau")
        close(module.M(q), reference.M(q))
        close(module.g(q), reference.g(q))


def test_joint_value_not_affine_is_an_error():
    spec = loads_spec("""
robotspec: 1
convention: standard
coordinates: [q1]
links:
  - {joint: revolute, theta: q1**2, a: 1, mass: 1}
""")
    with pytest.raises(RobotspecError, match="not affine in the coordinates"):
        code_model(spec, ("tau",))


# ----------------------------------------------------------------------------
# operation counts


def test_counting_rules():
    x, y, z = sympy.symbols("x y z")
    assert count_expr(x ** 2) == OpCount(mul=1)
    assert count_expr(x - y) == OpCount(add=1)
    assert count_expr(-x * y) == OpCount(mul=1)
    assert count_expr(2 * x) == OpCount(mul=1)
    assert count_expr(x / y) == OpCount(mul=1)
    assert count_expr(x * y / (z + 1)) == OpCount(mul=2, add=1)
    assert count_expr(sympy.sin(x) + sympy.cos(y)) == OpCount(add=1, func=2)
    assert count_expr(x ** 3 - sympy.sqrt(2) / 2) == OpCount(mul=2, add=1)


class _CCounter(ast.NodeVisitor):
    """Operators of C expressions read as Python (the C flavour's expressions are both)."""

    def __init__(self):
        self.count = OpCount()

    def visit_BinOp(self, node):
        kind = "mul" if isinstance(node.op, (ast.Mult, ast.Div)) else "add"
        self.count = self.count + OpCount(**{kind: 1})
        self.generic_visit(node)

    def visit_Call(self, node):
        self.count = self.count + OpCount(func=1)
        for arg in node.args:
            self.visit(arg)


@pytest.mark.parametrize("name", ["puma560", "puma560-symbolic", "panda"])
def test_header_counts_are_the_printed_operations(name):
    model = argument_model()[1] if name == "puma560-symbolic" else baked(ROOT / "specs" / f"{name}.yaml")[1]
    source = render(model, "c")["source"]
    for function in model.functions:
        body = source.split(f"void {c_prefix(model)}_{function.name}(")[2].split("\n}")[0].split("{", 1)[1]
        counter = _CCounter()
        for line in body.strip().splitlines():
            expression = line.split("=", 1)[1].strip().rstrip(";")
            if not expression.startswith("out["):
                counter.visit(ast.parse(expression, mode="eval"))
        per, block = model.counts(function.name)
        assert counter.count == per + block, function.name
        assert f"Operations per configuration: {per.mul} mul, {per.add} add, {per.func} func ({per.total})" in source


# ----------------------------------------------------------------------------
# command line


def test_cli_stats_json_and_files(tmp_path):
    runner = CliRunner()
    result = runner.invoke(app, ["codegen", str(ROOT / "specs" / "planar-2r.yaml"), "--stats", "--format", "json"])
    assert result.exit_code == 0, result.output
    stats = json.loads(result.stdout)
    assert list(stats) == ["fk", "jacobian", "M", "C", "g", "tau"]
    assert all(set(v) >= {"mul", "add", "func", "total"} and v["total"] == v["mul"] + v["add"] + v["func"]
               for v in stats.values())
    target = tmp_path / "arm.c"
    result = runner.invoke(app, ["codegen", str(ROOT / "specs" / "planar-2r.yaml"), "--lang", "c", "--what", "M,tau",
                                 "-o", str(target)])
    assert result.exit_code == 0, result.output
    assert '#include "arm.h"' in target.read_text() and "void planar_2r_tau(" in (tmp_path / "arm.h").read_text()
    assert "planar_2r_fk(" not in target.read_text() and "#ifndef PLANAR_2R_H" in (tmp_path / "arm.h").read_text()
    if CC:  # without -o, header and source come as one compilable file
        result = runner.invoke(app, ["codegen", str(ROOT / "specs" / "planar-2r.yaml"), "--lang", "c"])
        single = tmp_path / "single.c"
        single.write_text(result.stdout)
        compiled = subprocess.run([CC, "-std=c99", "-O2", "-Wall", "-Werror", "-c", "-o", str(tmp_path / "single.o"),
                                   str(single)], capture_output=True, text=True)
        assert compiled.returncode == 0, compiled.stderr


def test_cli_errors_exit_2(monkeypatch, capsys):
    spec = str(ROOT / "specs" / "puma560-symbolic.yaml")
    for args in (["--what", "Q"], ["--parameters", "baked"], ["--lang", "rust"]):
        monkeypatch.setattr(sys, "argv", ["robotspec", "codegen", spec, *args])
        with pytest.raises(SystemExit) as exit_:
            main()
        assert exit_.value.code == 2, args
        err = capsys.readouterr().err
        assert "Traceback" not in err and "error" in err


def test_c_header_sits_next_to_the_source(cli, tmp_path):
    """-o DIR.v1/arm writes DIR.v1/arm.h (not DIR.h); -o arm.h is refused, not overwritten by its source."""
    spec = ROOT / "specs" / "planar-2r.yaml"
    directory = tmp_path / "out.v1"
    directory.mkdir()
    result = cli("codegen", spec, "--lang", "c", "--what", "g", "-o", directory / "arm")
    assert result.status == 0, result
    assert sorted(os.listdir(directory)) == ["arm", "arm.h"] and sorted(os.listdir(tmp_path)) == ["out.v1"]
    clash = cli("codegen", spec, "--lang", "c", "--what", "g", "-o", tmp_path / "arm.h")
    assert clash.status == 2 and "would overwrite its own header" in clash.stderr
    assert not (tmp_path / "arm.h").exists()


def test_general_joint_origin_with_a_parameter_baked(tmp_path):
    """Issue 18: a general joint whose origin holds a parameter (xyz [l, 0, 0]) crashed codegen
    ('KeyError: l': the Jacobian's screw point kept l). fk and J against the typed product
    Tz(0.1) Rz(q1) Tx(l) Rot(u, q2) Tx(0.3) (u = (0, 1, 1)/sqrt 2, Rodrigues) and the columns
    [w x (p - o); w] of its two axes."""
    spec = loads_spec("robotspec: 1\nname: gl\nparameters: {l: 0.25}\ntool: {xyz: [0.3, 0, 0]}\nlinks:\n"
                      "  - {joint: revolute, origin: {xyz: [0, 0, 0.1]}, axis: [0, 0, 1]}\n"
                      "  - {joint: revolute, origin: {xyz: [l, 0, 0]}, axis: [0, 1, 1]}\n", "gl.yaml")
    module = numpy_module(code_model(spec, ("fk", "jacobian")))
    u = np.array([0.0, 1.0, 1.0]) / np.sqrt(2.0)

    def rot(axis, angle):
        K = ref.skew(axis)
        H = np.eye(4)
        H[:3, :3] = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        return H

    for q1, q2 in ((0.3, -0.7), (1.1, 0.4)):
        H1 = ref.transl(0, 0, 0.1) @ rot([0, 0, 1], q1)
        H2 = H1 @ ref.transl(0.25) @ rot(u, q2)
        end = H2 @ ref.transl(0.3)
        p = end[:3, 3]
        columns = []
        for w, o in ((np.array([0, 0, 1.0]), H1[:3, 3]), (H1[:3, :3] @ u, H2[:3, 3])):
            columns.append(np.concatenate([np.cross(w, p - o), w]))
        close(module.fk(np.array([q1, q2])), end, "fk")
        close(module.jacobian(np.array([q1, q2])), np.array(columns).T, "jacobian")


def test_what_ik_is_in_the_help_and_refused_beside_other_outputs(cli):
    """Issue 18: the --what help did not name ik, and fk,ik failed obscurely."""
    result = CliRunner().invoke(app, ["codegen", "--help"], env={"COLUMNS": "200"})
    assert "or ik alone" in result.output
    out = cli("codegen", ROOT / "specs" / "puma560.yaml", "--what", "fk,ik")
    assert out.status == 2 and "--what ik is generated on its own" in out.stderr and "'codegen --what fk'" in out.stderr


# ----------------------------------------------------------------------------
# the CPU budget (issue 18: codegen of a 19-joint tree ran past 900 s)


def test_code_model_names_each_derivation_as_it_starts():
    """code_model's stage callback (the CLI's stage lines and budget) hears every derivation, in order."""
    stages = []
    code_model(load_spec(ROOT / "specs" / "planar-2r.yaml"), ("fk", "C", "g"), parameters="argument",
               stage=stages.append)
    assert stages == ["deriving the forward kinematics and the Jacobian", "deriving g, M",
                      "deriving C from the mass matrix", "sharing common subexpressions"]


def test_codegen_stops_at_its_budget_naming_the_stage(cli, tmp_path):
    """--budget SECONDS (CPU time of the derivation): past it, exit 2 naming the budget, the stage it was in
    and what answers instead; nothing written. The Panda's whole dynamics take seconds, not 10 ms."""
    target = tmp_path / "panda.py"
    result = cli("codegen", ROOT / "specs" / "panda.yaml", "--budget", "0.01", "-o", target)
    assert result.status == 2, result.stderr
    assert "stopped at its budget of 0.01 s of CPU time while deriving" in result.stderr
    assert "dynamics" in result.stderr and "--at Q" in result.stderr and "--tip LINK" in result.stderr
    assert not target.exists()
    assert cli("codegen", ROOT / "specs" / "panda.yaml", "--budget", "-1").status == 2
