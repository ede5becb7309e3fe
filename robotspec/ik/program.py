"""Generated inverse kinematics: a closed form (robotspec.ik.closed_form) as NumPy or C99 source.

The closed form's steps become lines over sign axes (robotspec.ik.program_lines: every
value computed once per combination of the branch signs it depends on, a flip's sign
none, robotspec.ik.flips), printed in NumPy or C (robotspec.ik.program_text). This
module writes the two files around those lines: the NumPy module of ``ik(T)`` and the C
function ``PREFIX_ik`` with its header, each with a docstring naming the branches.
NumPy works through the batch in blocks of CHUNK poses, each block's branches in one
buffer (reused from block to block) then copied into the (N, k, n) result.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy

from robotspec import __version__
from robotspec.compile.escape import c_comment, c_identifier, python_text
from robotspec.ik.program_lines import LineBuilder
from robotspec.ik.program_text import ProgramPrinter
from robotspec.ik.steps import ClosedForm
from robotspec.kinematics.model import angle_coordinates

CHUNK = 4096
"""NumPy: poses per block, so that a block's arrays stay small and in the cache (bench/bench_ik.py)."""


@dataclass(frozen=True)
class IKProgram:
    """The generated ik's shape: k solutions of n coordinates, and whether angles wrap."""

    solutions: int
    coordinates: tuple[str, ...]
    angles: tuple[bool, ...]


def _angles(form: ClosedForm) -> set:
    return angle_coordinates(form.spec)


def _shape(form: ClosedForm) -> IKProgram:
    coordinates = form.spec.coordinates
    return IKProgram(form.solutions, tuple(q.name for q in coordinates), tuple(q in _angles(form) for q in coordinates))


def _sign_constants(m: int) -> list[str]:
    """_SIGN<i>: sigma_i = (+1, -1) along axis i of the arrays (the batch axis last)."""
    return [f"_SIGN{i} = np.array([1.0, -1.0]).reshape({(1,) * i + (2,) + (1,) * (m - i)!r})" for i in range(m)]


def numpy_source(form: ClosedForm, base, tool, header: bool = True) -> str:
    """The NumPy module text of ``ik(T)`` (module docstring); ``header``: the docstring."""
    builder = LineBuilder(form, sympy.Matrix(base), sympy.Matrix(tool))
    solved, valid = builder.build()
    shape = _shape(form)
    k, n, m = shape.solutions, len(shape.coordinates), len(form.signs)
    body = ProgramPrinter(builder).numpy_lines(solved, valid)
    out = []
    if header:
        out += ['"""' + _doc(form, "numpy") + '"""', ""]
    out += ["import numpy as np", "", f"COORDINATES = {shape.coordinates!r}", f"SOLUTIONS = {k}",
            f"BRANCHES = {tuple(_branch_names(form))!r}", *_sign_constants(m), "", "",
            f"CHUNK = {CHUNK}", "", "",
            "def ik(T):",
            '    """Every closed-form solution reaching the pose T ((4, 4) or (N, 4, 4), world frame, tool included).',
            "",
            f"    Returns (q, valid): q of shape ({k}, {n}) or (N, {k}, {n}), solution i the branch BRANCHES[i]; valid",
            f"    ({k},) or (N, {k}), False where a square root's argument is negative (out of reach).",
            '    """',
            "    T = np.asarray(T, dtype=float)",
            "    single = T.ndim == 2",
            "    if T.shape[-2:] != (4, 4) or T.ndim not in (2, 3):",
            "        raise ValueError(f'expected T of shape (4, 4) or (N, 4, 4); got {T.shape}')",
            "    T = T.reshape(-1, 4, 4)",
            "    N = T.shape[0]",
            "    Tc = np.ascontiguousarray(np.moveaxis(T, 0, -1))",
            f"    q = np.empty((N, {k}, {n}))",
            f"    valid = np.empty((N, {k}), dtype=bool)",
            f"    Q = np.empty({(2,) * m!r} + ({n}, min(N, CHUNK)))",
            f"    V = np.empty({(2,) * m!r} + (min(N, CHUNK),), dtype=bool)",
            "    for start in range(0, N, CHUNK):",
            "        size = min(CHUNK, N - start)",
            "        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):",
            "            _block(Tc[..., start:start + size], Q[..., :size], V[..., :size])",
            "        V[..., :size] &= np.isfinite(Q[..., :size]).all(axis=-2)",
            f"        q[start:start + size] = np.moveaxis(Q[..., :size].reshape({k}, {n}, size), -1, 0)",
            f"        valid[start:start + size] = V[..., :size].reshape({k}, size).T",
            "    if single:", "        return q[0], valid[0]", "    return q, valid", "", "",
            "def _block(Tc, Q, V):",
            '    """Q[..., j, :] = coordinate j of every branch, V its validity, for the poses Tc[r, c, :]."""']
    out += ["    " + line for line in body]
    out.append("")
    return "\n".join(out)


def c_source(form: ClosedForm, base, tool, prefix: str | None = None, header_name: str | None = None) -> dict[str, str]:
    """{"header": ..., "source": ...} of ``int <prefix>_ik(const double T[16], double q[k*n], int valid[k])``
    (``prefix`` default: the robot's name made a C identifier); without ``header_name`` one
    self-contained source."""
    builder = LineBuilder(form, sympy.Matrix(base), sympy.Matrix(tool))
    solved, valid = builder.build()
    shape = _shape(form)
    k, n = shape.solutions, len(shape.coordinates)
    prefix = c_identifier(form.spec.name) if prefix is None else prefix
    body = ProgramPrinter(builder).c_lines(solved, valid)
    signature = f"int {prefix}_ik(const double T[16], double q[{k * n}], int valid[{k}])"
    doc = ["/*", *(f" * {line}".rstrip() for line in _doc(form, "c").splitlines()), " */"]
    header = [*doc, f"#ifndef {prefix.upper()}_IK_H", f"#define {prefix.upper()}_IK_H", "",
              f"#define {prefix.upper()}_IK_SOLUTIONS {k}", f"#define {prefix.upper()}_IK_COORDINATES {n}", "",
              f"{signature};", "", f"#endif /* {prefix.upper()}_IK_H */", ""]
    source = ["#include <math.h>", *([f'#include "{header_name}"'] if header_name else []), "",
              "static double wrap_angle(double q)  /* atan2's [-pi, pi] into (-pi, pi] */", "{",
              "    const double pi = 3.141592653589793;", "    return q <= -pi ? q + 2.0*pi : q;", "}",
              "", signature, "{", "    int found = 0;"]
    source += ["    " + line for line in body]
    source += ["    return found;", "}", ""]
    if header_name is None:
        return {"source": "\n".join(header) + "\n" + "\n".join(source)}
    return {"header": "\n".join(header), "source": "\n".join(source)}


def _branch_names(form: ClosedForm) -> list[str]:
    from robotspec.ik.branches import branch_name
    return [branch_name(form, signs) for signs in form.branch_signs()]


def _doc(form: ClosedForm, lang: str) -> str:
    spec = form.spec
    name = (python_text if lang == "numpy" else c_comment)(spec.name)
    shape = _shape(form)
    lines = [f"{name}: closed-form inverse kinematics ik(T), generated by robotspec {__version__}.",
             "Do not edit: regenerate with `robotspec codegen --what ik`.",
             "",
             f"Coordinates: {', '.join(shape.coordinates)}; {shape.solutions} solutions (branches):"]
    lines += [f"  {i}: {b}" for i, b in enumerate(_branch_names(form))]
    lines += ["T: the end effector's pose in the world frame (tool included), 4 x 4"
              + (" row-major." if lang == "c" else "."),
              "Angles in (-pi, pi] rad; lengths in the spec's units. A solution is not valid where its",
              "formulas have no real value (the pose is out of reach on that branch)."]
    return "\n".join(lines) + "\n"
