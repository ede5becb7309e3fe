"""Which general method applies to a spec without a closed form, and the structures the methods need.

- :func:`general_method`: the elimination (robotspec.ik.elimination) of a 6-joint chain, or why not;
- :func:`default_free`: the joint a 7-joint arm holds by default (``ik --free``);
- :func:`general_for`: the method ``ik SPEC`` names, with the nearly special axes;
- :func:`five_axis_of`, :func:`reach_for`: a five-axis arm's reachable poses (robotspec.ik.reach);
- :func:`srs_of_kinematics`, :func:`srs_for`: an SRS arm's arm-angle solver (robotspec.ik.swivel).
"""

from __future__ import annotations

from collections.abc import Mapping

from robotspec.spec.loader import RobotSpec


def general_method(kinematics, n: int):
    """(robotspec.ik.elimination.Elimination, None) for a 6-joint chain where the elimination applies, else
    (None, reason code: "joints" (not six revolute or prismatic joints each driven by its coordinate) or "rank"
    (the elimination singular in every ordering of the loop: special geometry))."""
    from robotspec.ik.elimination import Elimination, chain_of
    chain = chain_of(kinematics, n) if n == 6 else None
    if chain is None:
        return None, "joints"
    elimination = Elimination(chain)
    return (elimination, None) if elimination.reason is None else (None, elimination.reason)


def five_axis_of(kinematics, spec: RobotSpec):
    """robotspec.ik.reach.FiveAxis of a five-joint arm of the so100's kind, else None."""
    from robotspec.ik.elimination import chain_of
    from robotspec.ik.reach import five_axis
    return five_axis(chain_of(kinematics, spec.n), spec.coordinate_names) if spec.n == 5 else None


def srs_of_kinematics(kinematics, spec: RobotSpec):
    """robotspec.ik.swivel.SRS of a 7-joint SRS arm, else None."""
    from robotspec.ik.elimination import chain_of
    from robotspec.ik.swivel import srs_of
    return srs_of(chain_of(kinematics, spec.n)) if spec.n == 7 else None


def srs_for(spec: RobotSpec, overrides: Mapping | None = None):
    """``ik SPEC``'s SRS arm (robotspec.ik.swivel.SRS), or None (not one, or a length without a value)."""
    from robotspec.compile.kinematics import compile_kinematics
    values = spec.parameter_values(overrides)
    if spec.n != 7 or any(p.symbol not in values for p in spec.parameters):
        return None
    return srs_of_kinematics(compile_kinematics(spec, values), spec)


def reach_for(spec: RobotSpec, overrides: Mapping | None = None):
    """``ik SPEC``'s statement of what a five-joint arm reaches: its FiveAxis (robotspec.ik.reach), or None
    (not of that kind, or a length without a value)."""
    from robotspec.compile.kinematics import compile_kinematics
    values = spec.parameter_values(overrides)
    if spec.n != 5 or any(p.symbol not in values for p in spec.parameters):
        return None
    return five_axis_of(compile_kinematics(spec, values), spec)


def default_free(kinematics, names) -> str | None:
    """The joint a 7-joint arm holds by default: the last one whose holding (at 0.3 rad) leaves six
    joints the elimination solves; None when none does (or the arm has not 7 revolute joints)."""
    from robotspec.ik.elimination import Elimination, chain_of
    chain = chain_of(kinematics, len(names)) if len(names) == 7 else None
    if chain is None:
        return None
    for i in reversed(range(len(names))):
        if Elimination(chain.locked({i: 0.3})).reason is None:
            return names[i]
    return None


def general_for(spec: RobotSpec, overrides: Mapping | None = None) -> tuple[str, tuple]:
    """("elimination" when :func:`general_method` applies to ``spec`` with its values, "free:NAME" for a
    7-joint arm whose default held joint is NAME (:func:`default_free`), else a reason code ("values"
    when a length has no value); the nearly special axes, robotspec.ik.elimination.near_special)."""
    from robotspec.compile.kinematics import compile_kinematics
    from robotspec.ik.elimination import chain_of, near_special
    values = spec.parameter_values(overrides)
    if any(p.symbol not in values for p in spec.parameters):
        return "values", ()
    kinematics = compile_kinematics(spec, values)
    chain = chain_of(kinematics, spec.n)
    geometry = near_special(chain) if chain is not None else ()
    if spec.n == 7:
        name = default_free(kinematics, spec.coordinate_names)
        return (f"free:{name}" if name is not None else "rank"), geometry
    elimination, reason = general_method(kinematics, spec.n)
    return ("elimination" if elimination is not None else reason), geometry
