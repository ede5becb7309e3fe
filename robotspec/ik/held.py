"""A 7-joint arm with one joint held, as the six-joint problem generated code solves
(``codegen --what ik --free``): which six-joint solver, and how the held value enters.

The chain (robotspec.ik.elimination.Chain): T = F_1 M_1(q_1) F_2 ... M_7(q_7) F_8, M_i = Rz or Tz.

- The first or the last joint held at a value v given at run time. The six joints left keep their
  axes whatever v is (the held joint moves only the base or the tool), so they are solved once
  for all v at the reference value 0: with the first joint held, T = F_1 M(v) F_1^-1 (F_1 F_2
  M_2 ... F_8), so the six-joint arm held at 0 reaches T_0 = F_1 M(-v) F_1^-1 T; with the last
  held, T = (F_1 ... M_6 F_7 F_8) F_8^-1 M(v) F_8, T_0 = T F_8^-1 M(-v) F_8. The six-joint arm is
  the spec with the held link folded into the base or the tool (A_1(0) after the base, A_7(0)
  before the tool: any convention or general joint), solved by its closed form
  (robotspec.ik.closed_form) where the search finds one, else by the elimination of the locked
  chain (robotspec.ik.elimination, Chain.locked).
- A joint held at a value given at generation (``--free qK=VALUE``): any joint; the six are the
  chain locked there (F_i M_i(v) F_(i+1) one frame), solved by the elimination as ``ik --free``
  does; for the first or last joint the folded spec's closed form at that value when it has one.
  A middle joint at a run-time value is refused: the six axes move with it, so neither one closed
  form nor one elimination's constants serve every value.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import sympy

from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import RobotSpec


@dataclass(frozen=True)
class HeldJoint:
    """The joint held: ``index`` (0-based) and ``name``, ``value`` (None: an argument at run time),
    ``prismatic``, ``end`` "first", "last" or None (a middle joint), ``frame`` F_1 or F_8 (the pose
    transform's constant, module docstring; None for a middle joint)."""

    index: int
    name: str
    value: float | None
    prismatic: bool
    end: str | None
    frame: np.ndarray | None


@dataclass(frozen=True)
class HeldSix:
    """The six-joint solver of a held joint: ``method`` "closed form" (``form`` and ``exact`` the folded spec's
    ClosedForm and exact spec, robotspec.ik.program's input) or "elimination" (``elimination`` the locked
    chain's robotspec.ik.elimination.Elimination); ``reference`` the value the six are solved at."""

    joint: HeldJoint
    method: str
    reference: float
    form: object = None
    exact: object = None
    elimination: object = None


def folded(spec: RobotSpec, index: int, value: float) -> RobotSpec:
    """``spec`` with its first (``index`` 0) or last joint held at ``value`` folded into the base or the tool:
    base A_1(value) or A_7(value) tool (robotspec.kinematics.model.link_transform), six coordinates."""
    from robotspec.kinematics.model import link_transform
    chain = spec.chain(spec.end_effector)
    coordinate = spec.coordinates[index]
    at = {coordinate: sympy.nsimplify(value) if value == 0 else sympy.Float(value)}
    if index == 0:
        base = sympy.ImmutableMatrix(spec.base * link_transform(spec, chain[0]).xreplace(at))
        links = tuple(replace(link, index=link.index - 1, parent=max(link.parent - 1, 0)) for link in chain[1:])
        return replace(spec, base=base, links=links, end_effector=spec.end_effector - 1,
                       coordinates=spec.coordinates[1:], configurations={}, springs=())
    tool = sympy.ImmutableMatrix(link_transform(spec, chain[-1]).xreplace(at) * spec.tool)
    return replace(spec, tool=tool, links=chain[:-1], end_effector=spec.end_effector - 1,
                   coordinates=spec.coordinates[:-1], configurations={}, springs=())


def _end(spec: RobotSpec, index: int) -> str | None:
    """"first" or "last" when the joint is the chain's first or last and its only link moves with it alone."""
    chain = spec.chain(spec.end_effector)
    if len(chain) != spec.n or any(link.parent != k for k, link in enumerate(chain)):
        return None
    link = chain[0] if index == 0 else chain[-1] if index == spec.n - 1 else None
    if link is None or set(link.joint_value.free_symbols) & set(spec.coordinates) != {spec.coordinates[index]}:
        return None
    return "first" if index == 0 else "last"


def closed_six(solver, joint: HeldJoint, reference: float, overrides=None) -> HeldSix | None:
    """The closed form of the six joints with the first or last joint folded in at ``reference``, or None
    (a middle joint, or no closed form found)."""
    from robotspec.ik.closed_form import derive
    from robotspec.kinematics.structure import exact_spec
    if joint.end is None:
        return None
    derived = solver.__dict__.setdefault("_closed_six", {})      # derived once per solver, joint and value
    if (joint.index, reference) not in derived:
        six = folded(solver.spec, joint.index, reference)
        exact, _, _ = exact_spec(six, six.parameter_values(overrides))
        derived[joint.index, reference] = (derive(exact, solver.task), exact)
    form, exact = derived[joint.index, reference]
    return HeldSix(joint, "closed form", reference, form=form, exact=exact) if form.found else None


def held_joint(solver, name: str, value: float | None) -> tuple[HeldJoint, object]:
    """(the :class:`HeldJoint` of ``name`` held at ``value`` (None: at run time), the chain
    robotspec.ik.elimination.Chain) of ``solver``'s 7-joint arm (a robotspec.ik.solve.Solver), checked
    (module docstring); RobotspecError where it cannot be held so."""
    from robotspec.ik.elimination import chain_of
    spec = solver.spec
    names = list(spec.coordinate_names)
    if name not in names:
        raise RobotspecError(f"--free {name}: not a coordinate; the coordinates are {', '.join(names)}")
    if spec.n != 7 or len(solver.rows) != 6:
        raise RobotspecError(f"--free holds one joint of a 7-joint arm with a 6-direction task; {spec.name} has "
                             f"{spec.n} joints and {len(solver.rows)} task directions")
    chain = chain_of(solver.kinematics, spec.n)
    if chain is None:
        raise RobotspecError("--free: the held joint's code needs revolute or prismatic joints, each driven by its "
                             "own coordinate")
    index = names.index(name)
    end = _end(spec, index)
    if value is None and end is None:
        raise RobotspecError(f"--free {name}: a run-time value is generated for the first or the last joint "
                             f"({names[0]} or {names[-1]}), whose holding moves only the base or the tool; a middle "
                             f"joint moves the other axes: give its value, --free {name}=VALUE")
    joint = HeldJoint(index, name, None if value is None else float(value), bool(chain.prismatic[index]), end,
                      None if end is None else np.array(chain.frames[0] if end == "first" else chain.frames[-1]))
    return joint, chain


def held_six(solver, name: str, value: float | None, overrides=None) -> HeldSix:
    """The six-joint solver for ``solver``'s 7-joint arm with ``name`` held at ``value`` (None: at run time),
    module docstring: the closed form (:func:`closed_six`) where there is one, else the elimination;
    RobotspecError where there is neither."""
    from robotspec.ik.elimination import Elimination
    joint, chain = held_joint(solver, name, value)
    reference = 0.0 if value is None else float(value)
    closed = closed_six(solver, joint, reference, overrides)
    if closed is not None:
        return closed
    elimination = Elimination(chain.locked({joint.index: reference}))
    if elimination.reason is not None:
        raise RobotspecError(f"--free {name}: with {name} held the other six joints have no closed form and their "
                             f"equations are singular for the elimination in every ordering of the loop (special "
                             f"axes); hold another joint (robotspec ik SPEC names the default)")
    return HeldSix(joint, "elimination", reference, elimination=elimination)
