"""Determinants of loop Jacobians by their block structure, exact.

A closed chain's matrices are sparse in a known way: the rows of one loop joint (a
``group``) touch the coordinates of its own leg and those of the platform. Three exact
rules reduce the determinant before anything is expanded:

1. block triangular: a group whose rows touch exactly as many columns as it has rows
   splits off, det M = +/- det M[g, C_g] det M[rest, rest];
2. components: rows and columns that share no entry factor, det = +/- the product;
3. legs: when every group g has columns I_g of its own (touched by no other group) and
   exactly one more row than those, Laplace's expansion along the I_g gives
   det M = +/- det [n_g^T M[g, X]]_g over the shared columns X, with n_g the generalized
   cross product of M[g, I_g] (n_g[j] = (-1)^j det M[g minus row j, I_g]): for a Delta,
   the forearm directions, and det J_p = 0 where they are coplanar.

Otherwise sympy's Berkowitz determinant, for blocks up to DENSE_LIMIT rows (larger ones are
refused: the work would be unbounded). Every rule keeps the sign (the permutations'
parities, Laplace's sign), so the result is det M itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy


def _pattern(M: sympy.Matrix) -> np.ndarray:
    return np.array([[entry != 0 for entry in M.row(i)] for i in range(M.rows)], dtype=bool).reshape(M.rows, M.cols)


def _components(P: np.ndarray) -> list[tuple[list[int], list[int]]]:
    """Connected components (rows, columns) of the bipartite graph of nonzero entries."""
    rows, cols = P.shape
    seen_rows, seen_cols, components = set(), set(), []
    for start in range(rows):
        if start in seen_rows:
            continue
        stack, comp_rows, comp_cols = [start], {start}, set()
        seen_rows.add(start)
        while stack:
            r = stack.pop()
            for c in np.nonzero(P[r])[0]:
                if c not in comp_cols:
                    comp_cols.add(int(c))
                    seen_cols.add(int(c))
                    for r2 in np.nonzero(P[:, c])[0]:
                        if r2 not in comp_rows:
                            comp_rows.add(int(r2))
                            seen_rows.add(int(r2))
                            stack.append(int(r2))
        components.append((sorted(comp_rows), sorted(comp_cols)))
    return components


def _restrict(groups, rows):
    index = {r: k for k, r in enumerate(rows)}
    return [[index[r] for r in g if r in index] for g in groups if any(r in index for r in g)]


def _parity(order: list[int]) -> int:
    """+1 or -1: the sign of the permutation ``order`` of 0..n-1."""
    order, sign, seen = list(order), 1, set()
    for start in range(len(order)):
        if start in seen:
            continue
        length, k = 0, start
        while k not in seen:
            seen.add(k)
            k = order[k]
            length += 1
        sign *= -1 if length % 2 == 0 else 1
    return sign


def structured_det(M: sympy.Matrix, groups: list[list[int]]) -> sympy.Expr:
    """det M, exactly (module docstring); ``groups`` partition M's rows."""
    n = M.rows
    if n == 0:
        return sympy.Integer(1)
    if n == 1:
        return M[0, 0]
    P = _pattern(M)
    if not P.any(axis=1).all() or not P.any(axis=0).all():
        return sympy.Integer(0)
    for g in groups:
        columns = sorted(set(np.nonzero(P[g].any(axis=0))[0].tolist()))
        if len(columns) == len(g) and len(g) < n:
            rest_rows = [r for r in range(n) if r not in g]
            rest_cols = [c for c in range(n) if c not in columns]
            sign = _parity(list(g) + rest_rows) * _parity(columns + rest_cols)
            return (sign * structured_det(M.extract(list(g), columns), [list(range(len(g)))])
                    * structured_det(M.extract(rest_rows, rest_cols), _restrict(groups, rest_rows)))
    components = _components(P)
    if len(components) > 1:
        if any(len(r) != len(c) for r, c in components):
            return sympy.Integer(0)
        product = _parity([r for rows, _ in components for r in rows]) * _parity([c for _, cols in components
                                                                                  for c in cols])
        for r, c in components:
            product *= structured_det(M.extract(r, c), _restrict(groups, r))
        return product
    legs = _leg_reduction(M, groups)
    if legs is not None:
        return legs
    return _berkowitz(M)


DENSE_LIMIT = 8
"""The largest block taken by sympy's Berkowitz determinant (its work grows as n^4 products of entries
that grow themselves): a larger block without structure is refused (TooLarge)."""


class TooLarge(ValueError):
    """A block of the determinant is larger than DENSE_LIMIT and has none of the structures above."""


def _berkowitz(M: sympy.Matrix) -> sympy.Expr:
    if M.rows > DENSE_LIMIT:
        raise TooLarge(f"a {M.rows} x {M.rows} block without block structure (more than {DENSE_LIMIT})")
    return M.det(method="berkowitz")


@dataclass(frozen=True)
class LegSplit:
    """Rule 3's bookkeeping: det M = sign * det [n_g^T M[g, shared]]_g, n_g the generalized cross product of
    M[g, own[g]] (leg_normal)."""

    sign: int
    own: tuple[tuple[int, ...], ...]
    shared: tuple[int, ...]


def leg_split(M: sympy.Matrix, groups: list[list[int]]) -> LegSplit | None:
    """Rule 3 of the module docstring, with Laplace's sign, or None when M lacks its structure: rows taken group
    after group, columns I_1, ..., I_K, X; sign = (-1)^(T + c0 + sum off_k) times the two orders' parities, with
    T = sum of the row positions, c0 = sum of the positions of the I columns, off_k the position of group k's
    first row."""
    P = _pattern(M)
    owners = [{k for k, g in enumerate(groups) if P[g, c].any()} for c in range(M.cols)]
    own = [[c for c in range(M.cols) if owners[c] == {k}] for k in range(len(groups))]
    shared = [c for c in range(M.cols) if len(owners[c]) > 1]
    if len(shared) != len(groups) or any(len(g) != len(cols) + 1 for g, cols in zip(groups, own)):
        return None
    row_order = [r for g in groups for r in g]
    column_order = [c for cols in own for c in cols] + shared
    n = M.rows
    internal = sum(len(cols) for cols in own)
    offsets, offset = [], 0
    for g in groups:
        offsets.append(offset)
        offset += len(g)
    exponent = n * (n - 1) // 2 + internal * (internal - 1) // 2 + sum(offsets)
    sign = _parity(row_order) * _parity(column_order) * (-1) ** exponent
    return LegSplit(sign, tuple(tuple(cols) for cols in own), tuple(shared))


def leg_normal(A: sympy.Matrix) -> list[sympy.Expr]:
    """The generalized cross product of the k+1 x k matrix A: n[j] = (-1)^j det A[minus row j] (for k = 2 the
    cross product of A's columns), so that n^T A = 0."""
    return [(-1) ** j * structured_det(A.extract([r for r in range(A.rows) if r != j], list(range(A.cols))),
                                       [list(range(A.rows - 1))])
            for j in range(A.rows)]


def _leg_reduction(M, groups):
    """Rule 3 of the module docstring (leg_split), the reduced matrix by Berkowitz."""
    split = leg_split(M, groups)
    if split is None:
        return None
    rows = []
    for g, cols in zip(groups, split.own):
        normal = leg_normal(M.extract(list(g), list(cols)))
        B = M.extract(list(g), list(split.shared))
        rows.append([sympy.expand(sum(normal[j] * B[j, k] for j in range(len(g)))) for k in range(len(split.shared))])
    return split.sign * _berkowitz(sympy.Matrix(rows))
