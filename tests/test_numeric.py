"""robotspec.compile.numeric: compiled batch kernels against sympy's own evaluation and the numpy DH reference."""

import numpy as np
import pytest
import sympy

from conftest import SPECS
from reference import fkine, fkine_all, jacobian_geometric
from robotspec import RobotspecError, forward_kinematics, geometric_jacobian, load_spec
from robotspec.compile import numeric
from robotspec.compile.numeric import compile_kernel
from jacobian_support import reference_robot

RNG = np.random.default_rng(5)
x, y, a = sympy.symbols("x y a")


def sympy_value(matrix, inputs, row, values=None):
    """The matrix evaluated by sympy's own substitution at one input row (the slow, independent way)."""
    point = {**dict(zip(inputs, row)), **(values or {})}
    return np.array(sympy.Matrix(matrix).subs(point).evalf(), dtype=float)


def test_kernel_matches_sympy_evaluation_entry_by_entry():
    matrices = {
        "R": sympy.Matrix([[sympy.cos(x), -sympy.sin(x)], [sympy.sin(x), sympy.cos(x)]]),
        "mixed": sympy.Matrix([[sympy.sqrt(x ** 2 + y ** 2) * a, sympy.atan2(y, x)],
                               [sympy.exp(-x) + sympy.log(1 + y ** 2), sympy.Rational(1, 3) * sympy.pi],
                               [0, sympy.tan(x / 3) + sympy.asin(y / 9) + sympy.acos(x / 9) + sympy.atan(y)]]),
    }
    kernel = compile_kernel(matrices, (x, y), {a: sympy.Rational(5, 2)})
    rows = RNG.uniform(-3, 3, (7, 2))
    out = kernel(rows)
    assert kernel.names == ("R", "mixed")
    assert out["R"].shape == (7, 2, 2) and out["mixed"].shape == (7, 3, 2)
    for k, row in enumerate(rows):
        for name, matrix in matrices.items():
            np.testing.assert_allclose(out[name][k], sympy_value(matrix, (x, y), row, {a: 2.5}), rtol=1e-13, atol=1e-13)


def test_constant_entries_broadcast_over_the_batch():
    kernel = compile_kernel({"I": sympy.eye(3), "c": sympy.Matrix([[sympy.pi, 0]])}, (x,))
    out = kernel(np.zeros((4, 1)))
    np.testing.assert_array_equal(out["I"], np.broadcast_to(np.eye(3), (4, 3, 3)))
    np.testing.assert_array_equal(out["c"], np.broadcast_to([[np.pi, 0.0]], (4, 1, 2)))


def test_subexpressions_are_shared_across_matrices():
    """cos(x) sin(y) appears in both matrices; the generated code computes it once."""
    shared = sympy.cos(x) * sympy.sin(y)
    kernel = compile_kernel({"A": sympy.Matrix([[shared + 1, shared ** 2]]),
                             "B": sympy.Matrix([[shared * x]])}, (x, y))
    assert kernel.source.count("np.cos(_x0)") == 1
    assert kernel.source.count("np.sin(_x1)") == 1
    out = kernel(np.array([[0.3, 0.7]]))
    s = np.cos(0.3) * np.sin(0.7)
    np.testing.assert_allclose([out["A"][0, 0, 0], out["A"][0, 0, 1], out["B"][0, 0, 0]], [s + 1, s ** 2, s * 0.3])


def test_generated_source_holds_no_spec_names():
    """Inputs and parameters are renamed or substituted before printing: only numbers and _x/_c names."""
    spec = load_spec(SPECS / "puma560.yaml")
    fk = forward_kinematics(spec)
    kernel = compile_kernel({"H": fk.end_effector}, spec.coordinates, spec.parameter_values())
    for name in ("q1", "a2", "d3", "d4"):
        assert name not in kernel.source


def test_missing_parameter_values_are_named():
    with pytest.raises(RobotspecError, match="no numeric value for a, y"):
        compile_kernel({"M": sympy.Matrix([[a * x + y]])}, (x,))


def test_input_shape_is_checked_and_one_row_is_a_batch_of_one():
    kernel = compile_kernel({"M": sympy.Matrix([[x + 2 * y]])}, (x, y))
    assert kernel(np.array([1.0, 2.0]))["M"].shape == (1, 1, 1)
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        kernel(np.zeros((3, 3)))


def test_batches_larger_than_a_block_equal_row_by_row_evaluation():
    kernel = compile_kernel({"M": sympy.Matrix([[sympy.sin(x) * y, x - y]])}, (x, y))
    rows = RNG.uniform(-1, 1, (numeric.BLOCK * 2 + 17, 2))
    batch = kernel(rows)["M"]
    single = np.stack([kernel(row)["M"][0] for row in rows[:: numeric.BLOCK // 3]])
    np.testing.assert_array_equal(batch[:: numeric.BLOCK // 3], single)
    np.testing.assert_allclose(batch[:, 0, 0], np.sin(rows[:, 0]) * rows[:, 1], rtol=1e-15)


@pytest.mark.parametrize("name", ["puma560", "stanford", "ur5", "panda"])
def test_frames_and_jacobian_match_the_numpy_dh_reference(name):
    """Every H_0^i, the end effector and J against tests/reference.py's per-configuration DH loop."""
    spec = load_spec(SPECS / f"{name}.yaml")
    values = spec.parameter_values()
    fk = forward_kinematics(spec, values)
    matrices = {f"H{i}": frame for i, frame in enumerate(fk.frames, 1)}
    matrices["ee"] = fk.end_effector
    matrices["J"] = geometric_jacobian(fk)
    kernel = compile_kernel(matrices, spec.coordinates)
    robot = reference_robot(spec)
    q = RNG.uniform(-np.pi, np.pi, (20, spec.n))
    out = kernel(q)
    for k, row in enumerate(q):
        for i, frame in enumerate(fkine_all(robot, row), 1):
            np.testing.assert_allclose(out[f"H{i}"][k], frame, atol=1e-12)
        np.testing.assert_allclose(out["ee"][k], fkine(robot, row), atol=1e-12)
        np.testing.assert_allclose(out["J"][k], jacobian_geometric(robot, row), atol=1e-12)
