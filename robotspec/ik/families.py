"""Families of closed-form solutions: where a step loses its variable for good and what the pose then fixes.

At such a configuration a whole family of joint values reaches one pose (the UR5 at
q5 = 0, a spherical wrist at q5 = 0): :func:`chain_families` for a whole-chain solution,
:func:`wrist_families` for a spherical wrist. Each is (q, root, combination): at q = root
the pose depends on the joints only through the combination (robotspec.render.ik states
it in ``ik SPEC``'s degenerate poses).
"""

from __future__ import annotations

import numpy as np
import sympy

from sympy.simplify.fu import TR10i

from robotspec.algebra.factoring import factor_trig, normalized_angle, solve_for
from robotspec.ik.equations import chain_product, numeric_matrix
from robotspec.spec.expr import as_sympy


def chain_families(transforms, steps, target, samples) -> list[tuple[sympy.Symbol, sympy.Expr, sympy.Expr]]:
    """Where a pair step of a whole-chain solution loses its variable x for good: a
    determinant's factor in one earlier joint q, solved (robotspec.algebra.factoring.solve_for),
    at whose root every determinant of the step vanishes at a consistent pose (checked at a
    sample configuration), and the one combination of x with other joints that R_0^n then
    depends on (the UR5 at q5 = 0: joints 2, 3, 4, 6 parallel, only q2 + q3 + q4 + q6 fixed)."""
    solved, out = [], []
    for step in steps:
        x = step.coordinate
        if step.kind == "pair" and step.degenerate:
            for d in step.degenerate:
                if as_sympy(d).free_symbols & set(target):
                    continue        # a factor in one joint alone comes from a determinant of the joints
                try:
                    factors = factor_trig(d).factors
                except (ValueError, ArithmeticError):
                    continue
                for factor in factors:
                    moving = factor.expr.free_symbols & set(solved)
                    if len(moving) != 1 or factor.expr.free_symbols - moving:
                        continue
                    q = moving.pop()
                    for root in solve_for(factor.expr, q) or []:
                        root = normalized_angle(root)
                        if not root.is_real or any(q == k and root == r for k, r, _ in out):
                            continue
                        combo = _degenerate_combination(transforms, steps, target, samples, step, q, root)
                        if combo is not None:
                            out.append((q, root, combo))
        solved.append(x)
    return out


def _rotation_at(transforms, point) -> np.ndarray:
    """R_0^n at ``point`` (numbers), the link transforms evaluated one by one and multiplied."""
    product = np.eye(4)
    for transform in transforms:
        product = product @ np.array(numeric_matrix(transform, point).tolist(), dtype=float)
    return product[:3, :3]


def _degenerate_combination(transforms, steps, target, samples, step, q, root):
    """x + sum of +-y over the joints y that can move against step's variable x without turning
    R_0^n, at q = root (numerically, at two sample configurations), when every determinant of
    ``step`` vanishes at the pose of such a configuration; None otherwise."""
    x = step.coordinate
    point = {**samples[0], q: float(root)}
    pose = _rotation_at(transforms, point)
    at = {**point, **{target[r, c]: pose[r, c] for r in range(3) for c in range(3)}}
    if any(abs(complex(as_sympy(d).xreplace(at).evalf())) > 1e-9 for d in step.degenerate):
        return None
    found = None
    for sample in samples[:2]:
        point = {**sample, q: float(root)}
        still = _rotation_at(transforms, point)
        signs = {}
        for y in (s.coordinate for s in steps if s.coordinate not in (x, q)):
            for sign in (1, -1):
                turned = _rotation_at(transforms, {**point, x: point[x] + 0.3, y: point[y] - sign * 0.3})
                if np.abs(turned - still).max() < 1e-9:
                    signs[y] = sign
        if not signs or (found is not None and signs != found):
            return None
        found = signs
    combo = x + sum(sign * y for y, sign in found.items())
    return -combo if sum(sign for sign in found.values()) < 0 else combo


def wrist_families(transforms, coordinates) -> list[tuple[sympy.Symbol, sympy.Expr, sympy.Expr]]:
    """Where the first and last wrist axes line up (z_5 . z_3 = +/-1 in frame 3, solved for the
    middle wrist coordinate) and the combination of the other two that R_3^6 then depends on
    (q5 = 0: R_3^6 is a function of q4 + q6): the wrist singularity of robotspec.singular."""
    first, middle, last = coordinates
    r35 = chain_product(transforms, 0, 2)
    r36 = chain_product(transforms, 0, 3)[:3, :3]
    out = []
    for side in (1, -1):
        for root in sympy.solve(sympy.Eq(r35[2, 2], side), middle):
            root = normalized_angle(root)
            if not root.is_real or any(root == known for _, known, _ in out):
                continue
            at = r36.subs(middle, root).applyfunc(lambda e: TR10i(sympy.expand(sympy.expand_trig(e))))
            arguments = {a.args[0] for e in at for a in e.atoms(sympy.sin, sympy.cos) if a.args[0].has(first, last)}
            combos = {sympy.expand(a - a.as_independent(first, last, as_Add=True)[0]) for a in arguments}
            if len(combos) == 1:
                combo = combos.pop()
                if combo.could_extract_minus_sign():
                    combo = -combo
                out.append((middle, root, combo))
    return out
