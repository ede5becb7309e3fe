"""The elimination with prismatic joints (robotspec.ik.elimination): 6-joint arms with no closed form.

Typed DH rows (joint, a, alpha, d, theta offset) written here as specs; the oracle is
tests/reference.py's forward kinematics of the same rows. Three arms: a prismatic third joint
(RRPRRR, general offsets and twists: no spherical wrist, no parallel axes), two prismatic joints
(RPRPRR) and a prismatic last joint (RRRRRP, the elimination's last joint must be revolute, so
an ordering that ends elsewhere is taken), each as a chain built here from the rows (the spec's
chain, robotspec.ik.elimination.chain_of, checked equal on one). At 200 seeded configurations
each ik(fk(q)) contains q and every solution reproduces the pose to 1e-9 (reference fk); on
three poses of the first, a many-start Gauss-Newton search finds no solution the elimination
misses.
"""

from __future__ import annotations

import os
import sys

import numpy as np
import pytest

from robotspec.ik.elimination import Chain, Elimination, chain_of
from robotspec.spec.loader import load_spec

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_ik import PI, P, R, fk_reference  # noqa: E402

ARMS = {
    "rrprrr": [(R, 0.1, PI / 2, 0.3, 0), (R, 0.4, 0.3, 0.05, 0), (P, 0.05, -PI / 2, 0, 0.2), (R, 0.02, PI / 2, 0.1, 0),
               (R, 0.03, -PI / 2, 0.05, 0), (R, 0, 0, 0.1, 0)],
    "rprprr": [(R, 0.1, PI / 2, 0.3, 0), (P, 0.4, 0.3, 0.05, 0.4), (R, 0.05, -PI / 2, 0.1, 0.2),
               (P, 0.02, PI / 2, 0.1, -0.3), (R, 0.03, -PI / 2, 0.05, 0), (R, 0.1, 0.7, 0.1, 0)],
    "rrrrrp": [(R, 0.1, PI / 2, 0.3, 0), (R, 0.4, 0.3, 0.05, 0.4), (R, 0.05, -PI / 2, 0.1, 0.2),
               (R, 0.02, PI / 2, 0.1, -0.3), (R, 0.03, -PI / 2, 0.05, 0), (P, 0.1, 0.7, 0.1, 0.3)],
}


def exact(value: float) -> str:
    """A twist as the spec writes it: +/- pi/2 exactly, else the number."""
    for text, number in (("pi/2", PI / 2), ("-pi/2", -PI / 2)):
        if value == number:
            return text
    return repr(value)


def spec_text(name: str, rows) -> str:
    """A standard-DH spec of ``rows``: theta = q + offset (revolute), d = q + d (prismatic), twists of
    +/- pi/2 written exactly (the symbolic fk simplifies them in a fraction of the time)."""
    out = ["robotspec: 1", f"name: {name}", "convention: standard", "links:"]
    for i, (joint, a, alpha, d, theta) in enumerate(rows, 1):
        alpha = exact(alpha)
        out.append(f"  - name: link{i}")
        if joint == R:
            out += ["    joint: revolute", f"    theta: q{i} + {theta}", f"    d: {d}"]
        else:
            out += ["    joint: prismatic", f"    variable: q{i}", f"    theta: {theta}", f"    d: q{i} + {d}"]
        out += [f"    a: {a}", f"    alpha: {alpha}"]
    return "\n".join(out) + "\n"


def configurations(rows, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-PI, PI, (count, 6))
    for j, row in enumerate(rows):
        if row[0] == P:
            q[:, j] = rng.uniform(-0.5, 0.8, count)
    return q


def write(name: str, directory) -> str:
    path = directory / f"{name}.yaml"
    path.write_text(spec_text(name, ARMS[name]))
    return str(path)


def difference(rows, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a - b, the revolute joints' angles mod 2 pi into [-pi, pi)."""
    d = a - b
    angles = np.array([row[0] == R for row in rows])
    d[..., angles] = np.remainder(d[..., angles] + PI, 2 * PI) - PI
    return d


def dh(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Rz(theta) Tz(d) Tx(a) Rx(alpha), standard DH, typed here."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])


def typed_chain(rows) -> Chain:
    """A_i = M_i(q_i) Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (Rz and Tz along the same axis commute), so
    F_1 = I and F_(i+1) = the constant part of A_i."""
    return Chain((np.eye(4), *(dh(theta, d, a, alpha) for _, a, alpha, d, theta in rows)),
                 tuple(row[0] == P for row in rows))


def test_chain_of_a_spec_reads_its_prismatic_joint(tmp_path):
    """robotspec.ik.elimination.chain_of on the compiled spec: the prismatic joint found, the chain's
    poses those of the reference fk."""
    from robotspec.compile.kinematics import compile_kinematics
    rows = ARMS["rrprrr"]
    spec = load_spec(write("rrprrr", tmp_path))
    chain = chain_of(compile_kinematics(spec, spec.parameter_values()), 6)
    assert chain.prismatic == (False, False, True, False, False, False)
    q = configurations(rows, 20, 1)
    assert np.abs(chain.pose(q) - fk_reference(rows, q)).max() < 1e-12
    assert np.abs(typed_chain(rows).pose(q) - fk_reference(rows, q)).max() < 1e-12


@pytest.mark.parametrize("name", sorted(ARMS))
def test_prismatic_elimination_inverts_reference_fk(name):
    """Every root, Newton-polished on the typed chain (the Solver's polish is the 6R's, tested there),
    against the reference fk: each configuration among the solutions, each solution reproducing its pose."""
    rows = ARMS[name]
    elimination = Elimination(typed_chain(rows))
    assert elimination.reason is None
    assert all(not ordering.types(elimination.chain)[5] for ordering in elimination.orderings)
    q = configurations(rows, 200, len(name))
    poses = fk_reference(rows, q)
    roots, real = elimination.candidates(poses)
    solutions, valid = polished(elimination.chain, poses, roots, real)
    distance = np.where(valid, np.abs(difference(rows, solutions, q[:, None])).max(axis=-1), np.inf).min(axis=1)
    assert np.mean(distance < 1e-9) > 0.99 and distance.max() < 1e-6, np.sort(distance)[-5:]
    again = fk_reference(rows, solutions[valid])
    assert np.abs(again - np.repeat(poses[:, None], roots.shape[1], 1)[valid]).max() < 1e-9


def polished(chain: Chain, poses, roots, real, steps: int = 3):
    """Gauss-Newton on the typed chain's pose (finite-difference Jacobian of [p; rotation vector]):
    the roots refined, kept where they reproduce the pose to 1e-10."""
    from scipy.spatial.transform import Rotation
    x = np.where(real[..., None], roots, 0.0)
    target = np.repeat(poses[:, None], roots.shape[1], 1)

    def error(q):
        h = chain.pose(q)
        rot = Rotation.from_matrix((target[..., :3, :3] @ np.swapaxes(h[..., :3, :3], -1, -2)).reshape(-1, 3, 3))
        return np.concatenate([target[..., :3, 3] - h[..., :3, 3], rot.as_rotvec().reshape(h.shape[:-2] + (3,))], -1)

    for _ in range(steps):
        e = error(x)
        jacobian = np.stack([(error(x + 1e-7 * np.eye(6)[k]) - e) / -1e-7 for k in range(6)], -1)
        x = x + np.einsum("...ij,...j->...i", np.linalg.pinv(jacobian), e)
    return x, real & (np.abs(error(x)).max(axis=-1) < 1e-10)


def test_prismatic_elimination_misses_nothing_a_many_start_search_finds():
    """On three poses of the RRPRRR arm, Gauss-Newton from 128 seeded starts (typed chain) finds no
    solution the elimination's roots miss."""
    rows = ARMS["rrprrr"]
    chain = typed_chain(rows)
    poses = fk_reference(rows, configurations(rows, 3, 5))
    roots, real = Elimination(chain).candidates(poses)
    solutions, valid = polished(chain, poses, roots, real)
    total = 0
    for pose, found, mask in zip(poses, solutions, valid):
        starts = configurations(rows, 128, 11)
        numeric, ok = polished(chain, pose[None], starts[None], np.ones((1, 128), bool), 40)
        distinct = []
        for row in numeric[0][ok[0]]:
            if not any(np.abs(difference(rows, row, other)).max() < 1e-6 for other in distinct):
                distinct.append(row)
        total += len(distinct)
        for row in distinct:
            assert np.abs(difference(rows, found[mask], row)).max(axis=-1).min() < 1e-6, row
    assert total >= 3
