"""The equations of the closed-form inverse kinematics (Paul's method) and products of link transforms.

The target T' is the pose of frame n in frame 0 (T' = base^-1 T tool^-1, T the world
pose with the tool); forward kinematics says A_1 ... A_n = T'. Every split of the chain
gives twelve scalar equations (Paul's method; Spong sec. 3.3, Craig sec. 4.7):

    (A_1 ... A_i)^-1 T' (A_j+1 ... A_n)^-1 = A_i+1 ... A_j       0 <= i < j <= n

(the rotation entries when orientation is a task direction, the translation entries
and the squared length of the translation column when position is), each written as a
polynomial in c_k = cos q_k, s_k = sin q_k and the prismatic joint variables, reduced
modulo c_k^2 + s_k^2 = 1 (robotspec.algebra.trig, through robotspec.ik.search.Search),
so that an unknown that cancels (a rotation about z_i leaves a length unchanged) is seen
to be absent. A point target (the wrist centre, a position-only arm) gives
(A_1 ... A_i)^-1 w = A_i+1 ... A_m c and the squared lengths.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy

from robotspec.ik.search import Equation, Search

SPLITS = 3
"""Splits (A_1..A_i)^-1 T (A_j+1..A_n)^-1 with i < SPLITS and j > n - SPLITS: three joints
from either end, as many as a closed form of a 6-axis arm takes."""


def chain_product(transforms, i: int, j: int) -> sympy.Matrix:
    """A_i+1 ... A_j = transforms[i] ... transforms[j - 1], expanded."""
    out = sympy.eye(4)
    for t in transforms[i:j]:
        out = out * t
    return out.applyfunc(sympy.expand)


def numeric_matrix(matrix, point: Mapping) -> sympy.Matrix:
    """``matrix`` at a numeric ``point`` ({symbol: number}), to 17 significant digits."""
    return sympy.Matrix(matrix).xreplace({k: sympy.Float(v, 17) for k, v in point.items()}).evalf(17)


def _chain_products(search: Search, transforms):
    """Each A_i and its inverse as matrices of ring elements."""
    forward = [search.matrix(t) for t in transforms]
    return forward, [search.invert(a) for a in forward]


def split_equations(search: Search, transforms, target: sympy.Matrix, name: str, offset: int,
                    rotation: bool, position: bool) -> list[Equation]:
    """The equations (A_1..A_i)^-1 T (A_j+1..A_m)^-1 = A_i+1..A_j (module docstring), i < SPLITS
    and j > m - SPLITS, computed on reduced forms."""
    m = len(transforms)
    forward, inverses = _chain_products(search, transforms)
    t = search.matrix(target)
    one = [[search.one if r == c else search.zero for c in range(4)] for r in range(4)]
    entries = ([(r, c) for r in range(3) for c in range(3)] if rotation else []) + \
              ([(r, 3) for r in range(3)] if position else [])
    equations = []
    left = t
    for i in range(min(m, SPLITS)):
        if i:
            left = search.multiply(inverses[i - 1], left)
        right, lhs = one, left
        rhs_full = one
        for a in forward[i:]:
            rhs_full = search.multiply(rhs_full, a)
        rhs = rhs_full
        for j in range(m, max(i, m - SPLITS), -1):
            if j < m:
                right = search.multiply(right, inverses[j])
                lhs = search.multiply(left, right)
                rhs = one
                for a in forward[i:j]:
                    rhs = search.multiply(rhs, a)
            label = f"{name}_{i + offset}^{j + offset}"
            for r, col in entries:
                eq = search.make(f"{label}[{r + 1},{col + 1}]", lhs[r][col] - rhs[r][col])
                if eq is not None:
                    equations.append(eq)
            if position:
                norm = sum((lhs[r][3] ** 2 - rhs[r][3] ** 2 for r in range(3)), search.zero)
                eq = search.make(f"|{label} p|^2", search.reduce(norm))
                if eq is not None:
                    equations.append(eq)
    return equations


def point_equations(search: Search, transforms, point, target_point, offset: int) -> list[Equation]:
    """(A_1..A_i)^-1 w = A_i+1..A_m c for every i, components and squared lengths."""
    m = len(transforms)
    forward, inverses = _chain_products(search, transforms)
    c = search.matrix(sympy.Matrix([*point, 1]))
    lhs = search.matrix(sympy.Matrix([*target_point, 1]))
    equations = []
    for i in range(m):
        if i:
            lhs = search.multiply(inverses[i - 1], lhs)
        rhs = c
        for a in forward[i:][::-1]:
            rhs = search.multiply(a, rhs)
        label = f"H_{i + offset}^{m + offset}"
        for r in range(3):
            eq = search.make(f"{label} c[{r + 1}]", lhs[r][0] - rhs[r][0])
            if eq is not None:
                equations.append(eq)
        norm = sum((lhs[r][0] ** 2 - rhs[r][0] ** 2 for r in range(3)), search.zero)
        eq = search.make(f"|{label} c|^2", search.reduce(norm))
        if eq is not None:
            equations.append(eq)
    return equations

