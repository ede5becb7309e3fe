"""Physically consistent identification: least squares in the standard parameters with every link's
pseudo-inertia positive semidefinite, a semidefinite program solved by Clarabel.

Wensing, Lee and Park, "Linear matrix inequalities for physically consistent inertial
parameter identification: a statistical perspective on the mass distribution", IEEE
RA-L 3(1), 2018: a body's ten parameters about a frame origin, the inertia tensor
I (XX XY XZ / XY YY YZ / XZ YZ ZZ, Khalil's entries), h = m c (MX MY MZ) and m (M),
are those of some mass distribution exactly when the pseudo-inertia

    J = [[Sigma, h], [h^T, m]],   Sigma = tr(I) / 2 * 1 - I   (the second moment, int x x^T dm)

is positive semidefinite; that implies m >= 0 and the triangle inequalities of the
principal moments. The fit (Sousa and Cortesao 2014 for the formulation, here with
Clarabel's PSD cone, Goulart and Chen 2024):

    minimize   |R_1 D beta - z|^2 + eps |beta - beta_spec|^2
    subject to J_i(beta) PSD for every link i, Ia_i >= 0, fv_i >= 0, fc_i >= 0,
               m_lo <= M_i <= m_hi and M_i c_lo <= MS_i <= M_i c_hi where the spec bounds them

with R_1, z the (weighted) least-squares factor of robotspec.identify.fit and
beta_b = D beta. The small eps (1e-9 of the objective's scale) picks, among the
standard parameters that give the same base parameters, the one nearest the
spec's own. The unconstrained least-squares estimate is tried first (constraints
plus D beta = that estimate, nearest the spec's beta): when some physical beta
reproduces it, it is the constrained optimum as well, and exact. The base estimate
reported is D beta of the solution, so the standard parameters reproduce it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from robotspec.dynamics.joint_frames import INERTIAL_NAMES
from robotspec.identify.fit import Accumulator, Fit, Solution, finish
from robotspec.identify.regressor import StandardParameter
from robotspec.spec.errors import RobotspecError

REGULARIZATION = 1e-9
NONNEGATIVE = ("Ia", "fv", "fc")
# svec order of Clarabel's PSDTriangleConeT: the upper triangle column by column, off-diagonals times sqrt(2)
_SVEC = [(r, c) for c in range(4) for r in range(c + 1)]


def pseudo_inertia(body: Sequence[float]) -> np.ndarray:
    """J (4 x 4) of ten parameters XX XY XZ YY YZ ZZ MX MY MZ M (module docstring)."""
    XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M = body
    inertia = np.array([[XX, XY, XZ], [XY, YY, YZ], [XZ, YZ, ZZ]], dtype=float)
    J = np.zeros((4, 4))
    J[:3, :3] = np.trace(inertia) / 2 * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = (MX, MY, MZ)
    J[3, 3] = M
    return J


def _pseudo_inertia_rows() -> np.ndarray:
    """(10, 10): svec(J) = rows @ body (the map is linear)."""
    rows = np.zeros((len(_SVEC), 10))
    for k in range(10):
        unit = np.zeros(10)
        unit[k] = 1.0
        J = pseudo_inertia(unit)
        rows[:, k] = [J[r, c] * (1.0 if r == c else math.sqrt(2.0)) for r, c in _SVEC]
    return rows


def links_of(standard: Sequence[StandardParameter]) -> dict[int, list[int]]:
    """{link: the indices in beta of its ten inertial parameters, in INERTIAL_NAMES order}."""
    links: dict[int, dict[str, int]] = {}
    for k, p in enumerate(standard):
        if p.kind in INERTIAL_NAMES:
            links.setdefault(p.link, {})[p.kind] = k
    return {link: [kinds[name] for name in INERTIAL_NAMES] for link, kinds in links.items()
            if len(kinds) == len(INERTIAL_NAMES)}


def smallest_eigenvalues(beta: np.ndarray, standard: Sequence[StandardParameter]) -> dict[int, float]:
    """{link: the smallest eigenvalue of its pseudo-inertia at ``beta``} (>= 0: physically consistent)."""
    return {link: float(np.linalg.eigvalsh(pseudo_inertia(beta[index]))[0])
            for link, index in links_of(standard).items()}


@dataclass(frozen=True)
class Bounds:
    """The spec's bounds on one link: mass [lo, hi] and centre of mass box [lo xyz, hi xyz] (None: unbounded)."""

    mass: tuple[float, float] | None = None
    com: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None


@dataclass(frozen=True)
class PhysicalFit:
    """The physically consistent fit: the Fit of its base estimate and the standard parameters behind it."""

    fit: Fit
    beta: np.ndarray  # the standard parameters, in the data's units
    status: str


def physical_fit(names, acc: Accumulator, solution: Solution, D: np.ndarray,
                 standard: Sequence[StandardParameter], prior: np.ndarray,
                 bounds: Mapping[int, Bounds] | None = None) -> PhysicalFit:
    """Solve the SDP of the module docstring with Clarabel; ``prior`` is the spec's beta."""
    import clarabel
    from scipy import sparse

    bounds = dict(bounds or {})
    scale = acc.scale or 1.0
    p = len(standard)
    M = solution.R1 @ D
    z = solution.z
    prior_scaled = np.asarray(prior, dtype=float) / scale
    size = max(float(np.sum(M * M)) / max(p, 1), 1e-300)
    eps = REGULARIZATION * size
    P = M.T @ M + eps * np.eye(p)
    q = -(M.T @ z + eps * prior_scaled)
    rows, rhs, cones = [], [], []  # b - A x in each cone
    svec = _pseudo_inertia_rows()
    linear_rows = []  # A x <= b rows (nonnegative cone on b - A x)

    def at_most(coefficients: Mapping[int, float], bound: float) -> None:
        row = np.zeros(p)
        for k, v in coefficients.items():
            row[k] += v
        linear_rows.append((row, bound))

    for k, parameter in enumerate(standard):
        if parameter.kind in NONNEGATIVE:
            at_most({k: -1.0}, 0.0)
    links = links_of(standard)
    for link, index in links.items():
        limit = bounds.get(link)
        if limit is None:
            continue
        mass = index[INERTIAL_NAMES.index("M")]
        if limit.mass is not None:
            lo, hi = limit.mass
            at_most({mass: -1.0}, -lo / scale)
            at_most({mass: 1.0}, hi / scale)
        if limit.com is not None:
            for axis, name in enumerate(("MX", "MY", "MZ")):
                moment = index[INERTIAL_NAMES.index(name)]
                at_most({moment: -1.0, mass: limit.com[0][axis]}, 0.0)  # M c_lo <= MS
                at_most({moment: 1.0, mass: -limit.com[1][axis]}, 0.0)  # MS <= M c_hi
    if linear_rows:
        rows.append(np.array([r for r, _ in linear_rows]))
        rhs.append(np.array([b for _, b in linear_rows]))
        cones.append(clarabel.NonnegativeConeT(len(linear_rows)))
    for link, index in links.items():
        A = np.zeros((len(_SVEC), p))
        A[:, index] = -svec
        rows.append(A)
        rhs.append(np.zeros(len(_SVEC)))
        cones.append(clarabel.PSDTriangleConeT(4))
    if not links:
        raise RobotspecError("--method physical: the spec has no link with inertial parameters to constrain")

    def solve(P, q, equal=None):
        A, b, K = list(rows), list(rhs), list(cones)
        if equal is not None:
            A.insert(0, equal[0])
            b.insert(0, equal[1])
            K.insert(0, clarabel.ZeroConeT(len(equal[1])))
        settings = clarabel.DefaultSettings()
        settings.verbose = False
        settings.tol_gap_abs = settings.tol_gap_rel = 1e-12
        settings.tol_feas = 1e-12
        settings.tol_ktratio = 1e-10
        settings.max_iter = 200
        solver = clarabel.DefaultSolver(sparse.csc_matrix(np.triu(P)), q, sparse.csc_matrix(np.vstack(A)),
                                        np.concatenate(b), K, settings)
        result = solver.solve()
        return str(result.status), np.array(result.x)

    # the unconstrained optimum first: when standard parameters within the constraints reproduce it,
    # it is the constrained optimum too (found exactly, not at the interior method's accuracy)
    unconstrained = np.linalg.solve(solution.R1, z) if solution.R1.size else np.zeros(0)
    status, beta = solve(eps * np.eye(p), -eps * prior_scaled, (D, unconstrained))
    if status == "Solved" and np.max(np.abs(D @ beta - unconstrained), initial=0.0) <= \
            1e-9 * max(1.0, float(np.max(np.abs(unconstrained), initial=0.0))):
        beta = standard_from_base(D, unconstrained, beta)
    else:
        status, beta = solve(P, q)
        if "Solved" not in status:
            raise RobotspecError(f"--method physical: the semidefinite program was not solved ({status}); the "
                                 "bounds of the spec may contradict each other")
    fit = finish("physical", names, acc, solution, D @ beta)
    return PhysicalFit(fit, beta * scale, status)


def standard_from_base(D: np.ndarray, base: np.ndarray, prior: np.ndarray) -> np.ndarray:
    """The standard parameters nearest ``prior`` (least change) with D beta = ``base``: prior + D^+ (base - D prior)."""
    correction, *_ = np.linalg.lstsq(D, base - D @ prior, rcond=None)
    return prior + correction
