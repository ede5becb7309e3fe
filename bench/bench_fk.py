"""Forward kinematics: robotspec's compact product against plain sympy baselines, same run.

Baselines: (a) the plain product of the DH matrices, no simplification (fast, large);
(b) the plain product followed by sympy.trigsimp on every entry (compact, slow; only for
the smaller arms, as it takes minutes on a 7-axis arm). Figures: seconds and the total
sympy count_ops of H_0^n.

    python bench/bench_fk.py
"""

from __future__ import annotations

import pathlib
import time

import sympy
from sympy.core.cache import clear_cache

from robotspec import forward_kinematics, load_spec
from robotspec.kinematics.forward import link_transform

SPECS = pathlib.Path(__file__).resolve().parent.parent / "specs"
ROBOTS = ["planar-3r", "scara-alpha", "stanford", "puma560", "ur5", "panda"]
TRIGSIMP_ROBOTS = {"planar-3r", "scara-alpha", "puma560"}


def best_of(function, repeat=3):
    """Best wall time of ``repeat`` cold runs (sympy's cache cleared before each)."""
    best, value = float("inf"), None
    for _ in range(repeat):
        clear_cache()
        start = time.perf_counter()
        value = function()
        best = min(best, time.perf_counter() - start)
    return best, value


def plain_product(spec):
    product = sympy.eye(4)
    for link in spec.links:
        product = product * link_transform(spec, link)
    return product * spec.tool


def ops(matrix) -> int:
    return sum(sympy.count_ops(entry) for entry in matrix)


def main() -> None:
    print(f"{'robot':<12} {'robotspec s':>11} {'ops':>6} | {'plain s':>8} {'ops':>6} | {'trigsimp s':>10} {'ops':>6}")
    for name in ROBOTS:
        spec = load_spec(SPECS / f"{name}.yaml")
        ours, fk = best_of(lambda: forward_kinematics(spec))
        plain, product = best_of(lambda: plain_product(spec))
        row = f"{name:<12} {ours:>11.3f} {ops(fk.end_effector):>6} | {plain:>8.3f} {ops(product):>6} |"
        if name in TRIGSIMP_ROBOTS:
            slow, simplified = best_of(lambda: product.applyfunc(sympy.trigsimp), repeat=1)
            row += f" {slow:>10.2f} {ops(simplified):>6}"
        else:
            row += f" {'(minutes)':>10} {'':>6}"
        print(row)


if __name__ == "__main__":
    main()
