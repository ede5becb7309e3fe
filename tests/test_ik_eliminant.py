"""The elimination's equations as functions of the pose (robotspec.ik.eliminant) and the constant
deflation of the spurious roots (robotspec.ik.elimination.Elimination.deflation).

Oracles typed here or computed independently of the code under test: Raghavan and Roth's
quantities of a transformed line evaluated directly (their definition typed here, at
(R l, R p + t)); each side of the loop as the plain product of the chain's 4 x 4 frames and
joint motions at sampled joint values, against the derived coefficients times the joints'
monomials; the companion matrix's eigenvalues by numpy's dense eig of the whole 24 x 24 matrix.
Arms: the calibrated UR5's and the RPRPRR arm's typed rows (general geometry, prismatic
joints), the seed's Q6 arm's typed rows (its constant deflation).
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

from robotspec.ik.eliminant import Eliminant, transfer
from robotspec.ik.elimination import Elimination, Ordering, motion

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_ik_elimination import SEED_Q6_ROWS, UR5_CALIBRATED  # noqa: E402
from test_ik_prismatic import ARMS, typed_chain  # noqa: E402


def quantities(l, p):
    """Raghavan and Roth's fourteen, typed here: l, p, p.p, p.l, p x l, (p.p) l - 2 (p.l) p."""
    pp = np.sum(p * p, axis=-1, keepdims=True)
    pl = np.sum(p * l, axis=-1, keepdims=True)
    return np.concatenate([l, p, pp, pl, np.cross(p, l), pp * l - 2 * pl * p], axis=-1)


def rigid(rng, count: int) -> np.ndarray:
    q, _ = np.linalg.qr(rng.standard_normal((count, 3, 3)))
    q *= np.sign(np.linalg.det(q))[:, None, None]
    h = np.tile(np.eye(4), (count, 1, 1))
    h[:, :3, :3], h[:, :3, 3] = q, rng.normal(0, 2, (count, 3))
    return h


def with_one(l, p):
    return np.concatenate([np.ones(l.shape[:-1] + (1,)), quantities(l, p)], axis=-1)


def test_transfer_maps_the_quantities_of_a_moved_line():
    rng = np.random.default_rng(3)
    h = rigid(rng, 50)
    l, p = rng.standard_normal((50, 3)), rng.normal(0, 3, (50, 3))
    moved = with_one(np.einsum("nij,nj->ni", h[:, :3, :3], l), np.einsum("nij,nj->ni", h[:, :3, :3], p) + h[:, :3, 3])
    assert np.abs(np.einsum("nij,nj->ni", transfer(h), with_one(l, p)) - moved).max() < 1e-12
    g = rigid(rng, 50)
    assert np.abs(transfer(h @ g) - transfer(h) @ transfer(g)).max() < 1e-12      # a representation


def monomials(q: np.ndarray, prismatic: bool) -> np.ndarray:
    return np.stack([np.ones_like(q), q, q * q] if prismatic else [np.ones_like(q), np.cos(q), np.sin(q)], -1)


@pytest.mark.parametrize("rows", [UR5_CALIBRATED, ARMS["rprprr"]], ids=["ur5-calibrated", "rprprr"])
def test_sides_are_the_chain_products_at_every_ordering(rows):
    """Both sides' coefficients times the joints' monomials reproduce the quantities of the loop's products
    F'_3 M_3 .. F'_6 and (F'_1 M_1 F'_2 M_2)^-1 F'_7^-1, at random poses and joint values, in all twelve
    orderings (the pose's frame in each of F'_2 .. F'_7)."""
    rng = np.random.default_rng(5)
    elimination = Elimination(typed_chain(rows), orderings=[])
    poses = elimination.chain.pose(rng.uniform(-3, 3, (6, 6)))
    q = rng.uniform(-2, 2, (6, 6))
    for reverse in (False, True):
        for shift in range(6):
            ordering = Ordering(reverse, shift)
            types = ordering.types(elimination.chain)
            offset = 0.0 if types[2] else 0.9
            frames = elimination._frames(ordering, poses)
            sides = Eliminant(elimination._frames(ordering, np.eye(4)[None])[0], ordering.pose_index, types, offset)
            pose = frames[:, ordering.pose_index]
            h = frames[:, 2]
            for k in range(3):
                h = h @ motion(q[:, 2 + k], types[2 + k]) @ frames[:, 3 + k]
            t = [monomials(q[:, i] - (offset if i == 2 else 0.0), types[i]) for i in range(6)]
            m345 = np.einsum("na,nb,nc->nabc", t[2], t[3], t[4]).reshape(-1, 27)
            left = np.einsum("nm,nmq->nq", m345, sides.left(pose))
            assert np.abs(left - quantities(h[:, :3, 2], h[:, :3, 3])).max() < 1e-10, (reverse, shift)
            h = np.linalg.inv(frames[:, 0] @ motion(q[:, 0], types[0]) @ frames[:, 1] @ motion(q[:, 1], types[1])) \
                @ np.linalg.inv(frames[:, 6])
            right = np.einsum("nm,nmq->nq", np.einsum("na,nb->nab", t[0], t[1]).reshape(-1, 9), sides.right(pose))
            assert np.abs(right - quantities(h[:, :3, 2], h[:, :3, 3])).max() < 1e-10, (reverse, shift)
            if sides.null is not None:                       # the right side constant: its null space too
                assert np.abs(sides.null @ sides.right(pose)[0, 1:].T).max() < 1e-10


def test_constant_deflation_keeps_every_other_eigenvalue():
    """Where a basis deflates the spurious roots at every pose, Q2^T C Q2's eigenvalues and y* (with its conjugate,
    each as often as the basis removes) are the whole companion matrix's, by numpy's dense eig of C at seeded
    poses; and the span removed is invariant under C there."""
    elimination = Elimination(typed_chain(SEED_Q6_ROWS))
    ordering = elimination.orderings[0]
    basis = elimination.deflation(ordering)
    assert basis is not None and basis.shape == (24, 12)
    poses = elimination.chain.pose(np.random.default_rng(8).uniform(-3, 3, (10, 6)))
    n0, n1, n2, _, _ = elimination._pencil(ordering, elimination._frames(ordering, poses))
    x = np.linalg.solve(n2, np.concatenate([n0, n1], axis=2))
    companion = np.zeros((10, 24, 24))
    companion[:, :12, 12:] = np.eye(12)
    companion[:, 12:] = -x
    a, b, c, d = elimination.moebius
    spurious = (d * 1j - b) / (a - c * 1j)
    removed = (24 - basis.shape[1]) // 2
    for full, kept in zip(np.linalg.eigvals(companion), np.linalg.eigvals(basis.T @ companion @ basis)):
        near, near_kept = (np.minimum(np.abs(x - spurious), np.abs(x - np.conj(spurious))) < 1e-3 for x in (full, kept))
        assert len(kept) == 24 - 2 * removed and near.sum() == near_kept.sum() + 2 * removed   # (a defective cluster)
        assert np.abs(np.sort_complex(full[~near]) - np.sort_complex(kept[~near_kept])).max() < 1e-8 * (1 + np.abs(full).max())
    removed_span = np.linalg.svd(basis.T)[2][basis.shape[1]:].T            # basis's orthogonal complement
    moved = companion @ removed_span
    assert np.abs(moved - removed_span @ (removed_span.T @ moved)).max() < 1e-8 * np.abs(companion).max()
