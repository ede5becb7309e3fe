"""Each link's ``limits`` bound its own joint variable, whatever order the ``coordinates`` are declared in
(issue 18 leftover): the spec loader's configuration check, the sweeps' ranges and warnings, the
simulation's limit counts, ik's starts and excite's trajectory bounds all pair a coordinate with the
link whose joint variable it is (``RobotSpec.coordinate_joints``), not coordinate i with link i.

The expected pairings are typed here from the specs' text (link 1 turns by a, link 2 by b + pi/2, ...),
independently of the code under test."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robotspec import load_spec
from robotspec.identify.excitation import joint_limits
from robotspec.ik.solve import Solver
from robotspec.spec.configuration import coordinate_limits
from robotspec.sweep import coordinate_ranges, joint_sweep, limit_warnings

# coordinates declared b, a, c; links turn by a, by b + pi/2 (an offset: still limited in b), slide by c
SHUFFLED = """\
robotspec: 1
name: shuffled
convention: standard
coordinates: [b, a, c]
links:
  - {joint: revolute, theta: a, a: 0.5, limits: [-1, 1]}
  - {joint: revolute, theta: b + pi/2, a: 0.4, limits: [-2, 0.5]}
  - {joint: prismatic, d: c, a: 0.1, limits: [0.1, 0.2]}
configurations:
  inside: [0.4, 0.9, 0.15]
  b_outside: [0.9, 0.4, 0.15]
"""

# a fourth link coupled to two coordinates (a - b): its limits bound a - b, no coordinate alone
COUPLED = SHUFFLED.replace("configurations:\n  inside", """\
  - {joint: revolute, theta: a - b, a: 0.2, limits: [-0.5, 0.5]}
configurations:
  coupled_outside: [0.1, 0.9, 0.15]
  inside""")


@pytest.fixture
def shuffled(write_spec):
    return write_spec(SHUFFLED, "shuffled.yaml")


def warnings_of(path):
    return [w.message for w in load_spec(path).warnings]


def test_each_coordinate_gets_the_limits_of_the_link_it_turns(shuffled):
    spec = load_spec(shuffled)
    assert [tuple(link.index for link in joints) for joints in spec.coordinate_joints] == [(2,), (1,), (3,)]
    assert coordinate_limits(spec, {}) == [(-2, 0.5), (-1, 1), (0.1, 0.2)]


def test_configurations_are_checked_against_the_right_link(shuffled):
    warnings = warnings_of(shuffled)
    # 'inside' has b = 0.4 <= 0.5 and a = 0.9 <= 1: no warning (pairing b with link 1 and a with link 2 warned)
    assert not any("'inside'" in w for w in warnings), warnings
    # 'b_outside' has b = 0.9 > 0.5, link 2's bound (pairing by position missed it)
    assert [w for w in warnings if "'b_outside'" in w] == [
        "configuration 'b_outside': link 2 value 0.9 is outside its limits [-2, 0.5]"]


def test_a_coupled_link_is_checked_on_its_joint_value(write_spec):
    warnings = warnings_of(write_spec(COUPLED, "coupled.yaml"))
    # a - b = 0.9 - 0.1 = 0.8 > 0.5 at link 4; 'inside' and 'b_outside' have a - b = 0.5 and -0.5, the bounds
    assert [w for w in warnings if "link 4" in w] == [
        "configuration 'coupled_outside': link 4 value 0.8 is outside its limits [-0.5, 0.5]"]
    spec = load_spec(write_spec(COUPLED, "coupled.yaml"))
    assert coordinate_limits(spec, {}) == [(-2, 0.5), (-1, 1), (0.1, 0.2)]


def test_sweeps_range_and_warn_by_the_right_link(shuffled):
    spec = load_spec(shuffled)
    assert coordinate_ranges(spec, {}) == [(-2, 0.5), (-1, 1), (0.1, 0.2)]
    swept = joint_sweep(spec, {}, "a", steps=3)
    assert np.allclose(swept.q[:, 1], [-1, 0, 1]) and np.allclose(swept.q[:, 0], 0)
    past = joint_sweep(spec, {}, "b", start=0, stop=1, steps=3)
    assert limit_warnings(spec, {}, past)[0].startswith("b goes over [0, 1], outside its limits [-2, 0.5]")


def test_excite_and_ik_bound_each_coordinate_by_its_link(shuffled):
    spec = load_spec(shuffled)
    bounds = joint_limits(spec, {}, 1.0, 1.0)
    assert list(bounds.low) == [-2, -1, 0.1] and list(bounds.high) == [0.5, 1, 0.2]
    assert Solver(spec).limits == [(-2, 0.5), (-1, 1), (0.1, 0.2)]


def test_links_sharing_a_coordinate_intersect_their_limits(write_spec):
    """A 1:1 mimic (the Panda's fingers) puts two links on one coordinate: both bounds hold."""
    path = write_spec("""\
        robotspec: 1
        name: fingers
        convention: standard
        coordinates: [q1]
        links:
          - {joint: prismatic, d: q1, limits: [0, 0.04]}
          - {joint: prismatic, d: q1, parent: base, limits: [-0.01, 0.03]}
        """)
    assert coordinate_limits(load_spec(path), {}) == [(0, 0.03)]


def test_limits_waiting_for_a_parameter_are_named(write_spec):
    spec = load_spec(write_spec("""\
        robotspec: 1
        name: open
        convention: standard
        parameters: {top: null}
        links:
          - {joint: revolute, a: 1, limits: [0, top]}
        """))
    with pytest.raises(Exception, match="link 1 .* limits of q1: no numeric value for top"):
        coordinate_limits(spec, {})
    assert coordinate_limits(spec, {}, required=False) == [None]
    assert coordinate_limits(spec, {spec.symbol("top"): 0.5 * math.pi}) == [(0, 0.5 * math.pi)]
