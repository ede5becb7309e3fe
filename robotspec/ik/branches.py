"""Branch names: each two-branch step's sign named by the joint's role.

The + root of a step is called left (shoulder), up (elbow), no flip (wrist) or
extended (a prismatic reach); the - root right, down, flip, reversed. The names
follow the sign of the formula (robotspec.ik.closed_form.Step.formula), a convention
stated with the formulas, not a claim about where the elbow points in space.
"""

from __future__ import annotations

WORDS = {"shoulder": ("left", "right"), "elbow": ("up", "down"), "wrist": ("no flip", "flip"),
         "reach": ("extended", "reversed")}


def sign_word(role: str, sign: int) -> str:
    plus, minus = WORDS.get(role, ("+", "-"))
    return f"{role} {plus if sign > 0 else minus}"


def branch_name(form, signs) -> str:
    """"shoulder left, elbow up, wrist no flip" for one sign combination; "unique" without branches."""
    steps = [step for step in form.steps if step.sign is not None]
    if not steps:
        return "unique"
    return ", ".join(sign_word(step.role or step.coordinate.name, sign) for step, sign in zip(steps, signs))
