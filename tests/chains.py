"""Long serial chains with numeric values, for the numeric path's tests and bench/bench_chain.py.

chain_yaml(n) is an n-link revolute chain (standard DH) whose twists alternate
between 0, pi/2 and -pi/2 and whose lengths, offsets, masses and inertias are
decimals, every value known: the shape of the issue's 12-link chain, at any n.
chain_row(i) gives the numbers of link i, so tests can build their oracle from
them directly, without robotspec's loader.
"""

from __future__ import annotations

TWISTS = ("pi/2", "0", "-pi/2")
TWIST_VALUES = (1.5707963267948966, 0.0, -1.5707963267948966)


def chain_row(i: int) -> dict:
    """Link i's numbers (1-based): a, alpha (float), d, mass, COM, principal inertia."""
    return {
        "a": round(0.1 + 0.01 * (i % 7), 3),
        "alpha": TWIST_VALUES[i % 3],
        "d": round(0.05 * ((i + 1) % 4), 3),
        "mass": round(1.0 + 0.1 * (i % 5), 3),
        "com": (round(-0.05 - 0.005 * (i % 3), 4), 0.01, round(0.002 * (i % 4), 4)),
        "inertia": (round(0.01 + 0.001 * (i % 6), 4), round(0.012 + 0.001 * (i % 4), 4), round(0.008 + 0.0005 * (i % 3), 4)),
    }


def chain_yaml(n: int) -> str:
    lines = ["robotspec: 1", f"name: chain{n}", "convention: standard", "parameters:", "  g: 9.81", "links:"]
    for i in range(1, n + 1):
        row = chain_row(i)
        ixx, iyy, izz = row["inertia"]
        lines += [f"  - name: link{i}", "    joint: revolute", f"    a: {row['a']}", f"    alpha: {TWISTS[i % 3]}",
                  f"    d: {row['d']}", f"    mass: {row['mass']}", f"    com: [{', '.join(str(c) for c in row['com'])}]",
                  f"    inertia: {{ixx: {ixx}, iyy: {iyy}, izz: {izz}}}"]
    return "\n".join(lines) + "\n"


def configuration(n: int, seed: int = 0) -> list[float]:
    import numpy as np
    return [round(x, 6) for x in np.random.default_rng(seed).uniform(-1.5, 1.5, n)]
