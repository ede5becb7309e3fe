"""A configuration over a subset of the coordinates (robotspec.spec.configuration.parse_vector's
``coordinates``), the one reader of ``--at`` that a closed chain's actuated values go through too
(robotspec.loops.kinematics.parse_actuated).

The expected values are typed here from the specs' text (planar-2r's and the five-bar's
configurations), not read back through the code under test.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import sympy

from conftest import SPECS
from real_process import run_many
from robotspec.loops.check import loop_values
from robotspec.loops.kinematics import parse_actuated
from robotspec.spec.configuration import parse_vector
from robotspec.spec.errors import RobotspecError
from robotspec.spec.loader import load_spec

FIVE_BAR = SPECS / "loops" / "five-bar.yaml"


@pytest.fixture(scope="module")
def planar():
    return load_spec(SPECS / "planar-2r.yaml")


def test_subset_in_every_form(planar):
    q1, q2 = planar.coordinates
    only = (q2,)
    assert parse_vector(planar, "q2=0.5", coordinates=only) == {q2: sympy.Float(0.5)}
    assert parse_vector(planar, "pi/3", coordinates=only) == {q2: sympy.pi / 3}
    assert parse_vector(planar, "elbow_up", coordinates=only) == {q2: sympy.pi / 2}   # elbow_up: [0, pi/2]
    # a subset in another order than the spec's: positional values follow the subset's order
    assert parse_vector(planar, "0.1, 0.2", coordinates=(q2, q1)) == {q2: sympy.Float(0.1), q1: sympy.Float(0.2)}


@pytest.mark.parametrize("text, message", [
    ("q1=0.3", "'q1' is not a joint of the wrist; expected one of q2"),
    ("q2=1,q2=2", "q2 is given twice"),
    ("0.1, 0.2", "'0.1, 0.2' has 2 values; expected 1 (q2)"),
    ("q2=1,0.3", "mix of name=value and positional values"),
])
def test_subset_refuses(planar, text, message):
    with pytest.raises(RobotspecError, match=re.escape(message)):
        parse_vector(planar, text, coordinates=planar.coordinates[1:], kind="a joint of the wrist")


def test_whole_configuration_unchanged(planar):
    q1, q2 = planar.coordinates
    assert parse_vector(planar, "up") == {q1: sympy.pi / 2, q2: 0}                 # up: [pi/2, 0]
    with pytest.raises(RobotspecError, match="'q3' is not a coordinate; expected one of q1, q2"):
        parse_vector(planar, "q3=0,q1=0")


def test_actuated_values_of_the_five_bar():
    spec = load_spec(FIVE_BAR)
    values, _ = loop_values(spec, {})
    np.testing.assert_allclose(parse_actuated(spec, "q2=1.2, q1=0.3", values), [0.3, 1.2])
    np.testing.assert_allclose(parse_actuated(spec, "0.3, 1.2", values), [0.3, 1.2])
    np.testing.assert_allclose(parse_actuated(spec, "square", values), [math.pi / 4, 3 * math.pi / 4])


def test_actuated_refusals_in_a_real_process():
    """Hostile --at values of a closed chain: exit 2, the message, no traceback (one driver process)."""
    commands = [["fk", FIVE_BAR, "--at", text] for text in ("q1=0.3,q3=1", "q1=0.3,q1=0.4,q2=1")]
    results = run_many(commands, encoding=None, timeout=120)
    expected = ["'q3' is not an actuated coordinate; expected one of q1, q2",
                "q1 is given twice"]                       # the copy parse_actuated was took the last value
    for result, message in zip(results, expected):
        assert result["status"] == 2, result
        assert message in result["stderr"], result
        assert "Traceback" not in result["stderr"], result
