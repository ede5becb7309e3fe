"""Iteratively reweighted least squares (``--method irls``): a Huber M-estimate of the base parameters.

Huber, "Robust estimation of a location parameter", Ann. Math. Statist. 35, 1964;
Holland and Welsch, "Robust regression using iteratively reweighted least-squares",
1977. The estimate minimises sum_i sum_j rho(r_ij / s_j), r_ij = tau_ij - Yb_ij x the
residual of joint j at sample i, with Huber's rho (quadratic within |u| <= c, linear
beyond) and c = 1.345 (95 % efficiency at Gaussian noise). Its normal equations are
those of weighted least squares with the weights

    w(u) = 1 for |u| <= c,   w(u) = c / |u| beyond,

so each pass over the data (robotspec.identify.passes) scales joint j's rows of
sample i by sqrt(w(r_ij / s_j)) / s_j and solves the weighted problem by the
chunked QR of robotspec.identify.fit. The per-joint scale s_j is the median absolute
deviation of that joint's residuals, s_j = 1.4826 MAD (consistent for Gaussian
noise), from the pass before; the first pass takes the ordinary least-squares fit's
residual RMS per joint. The passes stop when neither x nor s changes by more than
``SETTLED`` relative (at most ``MAX_PASSES``; otherwise declined). When some joint's
residuals vanish (noise-free data) the ordinary fit is exact and kept, as the
weighted fit does. The residuals of a pass are kept for the MAD: 8 N n bytes.

The deviations are those of the last weighted problem, sigma^2 (W^T Omega W)^-1 with
sigma^2 its weighted residual over N n - b (the usual IRLS approximation of Huber's
asymptotic covariance).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from robotspec.identify.fit import (Accumulator, Declined, Fit, covariance_factor, finish, least_squares, solve_factor,
                                   stacked_factor)
from robotspec.identify.passes import Passes

HUBER = 1.345
MAD_GAUSSIAN = 1.4826
SETTLED = 1e-9
MAX_PASSES = 100


def huber_weights(u: np.ndarray) -> np.ndarray:
    """w(u) = min(1, c / |u|), c = HUBER (module docstring)."""
    magnitude = np.abs(u)
    with np.errstate(divide="ignore"):
        return np.where(magnitude <= HUBER, 1.0, HUBER / np.maximum(magnitude, 1e-300))


def mad_scale(residuals: np.ndarray) -> np.ndarray:
    """1.4826 median |r_j - median r_j| per joint (columns of ``residuals``)."""
    centre = np.median(residuals, axis=0)
    return MAD_GAUSSIAN * np.median(np.abs(residuals - centre), axis=0)


def irls(names, acc: Accumulator, data: Passes, path: str = "") -> tuple[Fit, int]:
    """(the Huber fit, passes made) on the samples of ``data``, whose stacking is ``acc`` (module docstring)."""
    start = least_squares(names, acc, "ols", path)
    scale = acc.scale or 1.0
    s = np.asarray(start.residual_rms, dtype=float)
    tiny = 1e-12 * max(acc.largest, 1e-300)
    if np.any(s <= tiny):
        return replace(start, method="irls"), 0
    x = start.estimate / scale
    for passes in range(1, MAX_PASSES + 1):
        weighted = Accumulator(acc.n, acc.b)
        weighted.scale = scale
        residuals = []
        for chunk, Yb in data:
            r = chunk.tau - (Yb @ x) * scale
            residuals.append(r)
            multiplier = np.sqrt(huber_weights(r / s)) / s
            weighted.add(Yb * multiplier[:, :, None], chunk.tau * multiplier, chunk.path, chunk.first_row)
        solution = stacked_factor(weighted)
        new_x = solve_factor(solution)
        new_s = mad_scale(np.vstack(residuals))
        if not (np.all(np.isfinite(new_x)) and np.all(np.isfinite(new_s))):
            raise Declined(f"--method irls: the reweighted fit is not finite in floating point at pass {passes}")
        if np.any(new_s <= tiny):
            return replace(start, method="irls"), passes
        moved = np.max(np.abs(new_x - x)) <= SETTLED * max(float(np.max(np.abs(new_x))), 1e-300)
        rescaled = np.max(np.abs(new_s - s) / s) <= SETTLED
        x, s = new_x, new_s
        if moved and rescaled:
            return finish("irls", names, acc, solution, x, covariance_factor(solution, weighted, x)), passes
    raise Declined(f"--method irls: the estimate still changed after {MAX_PASSES} passes")

