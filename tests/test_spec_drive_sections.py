"""A link's ``spring: {k, rest}`` and ``motor: {inertia, gear_ratio}``: one reader of a section with a
required and a defaulted key (robotspec.spec.loader_links.LinkReader.required_and_default)."""

from __future__ import annotations

import pytest
import sympy

from conftest import SPECS
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import loads_spec

PLANAR = (SPECS / "planar-2r.yaml").read_text(encoding="utf-8")
LINK2 = "    inertia: {izz: I2}\n"


def with_link2(extra: str):
    assert LINK2 in PLANAR
    return loads_spec(PLANAR.replace(LINK2, LINK2 + extra, 1), "arm.yaml")


def test_defaults_and_given_values():
    spec = with_link2("    spring: {k: 3}\n    motor: {inertia: 0.5}\n")
    link = spec.links[1]
    assert (link.spring.k, link.spring.rest) == (3, 0)
    assert (link.motor.inertia, link.motor.gear_ratio) == (sympy.Float(0.5), 1)
    spec = with_link2("    spring: {k: 3, rest: pi/4}\n    motor: {inertia: 0.5, gear_ratio: 100}\n")
    link = spec.links[1]
    assert (link.spring.rest, link.motor.gear_ratio) == (sympy.pi / 4, 100)


@pytest.mark.parametrize("extra, line, message", [
    ("    spring: {rest: 0.1}\n", "spring:", "link 2 spring: missing 'k' (stiffness)"),
    ("    motor: {gear_ratio: 50}\n", "motor:", "link 2 motor: missing 'inertia' (rotor inertia Jm)"),
    ("    motor: {inertia: 1, ratio: 50}\n", "motor:", "ratio"),
])
def test_missing_or_unknown_keys_are_located(extra, line, message):
    with pytest.raises(SpecError) as error:
        with_link2(extra)
    text = PLANAR.replace(LINK2, LINK2 + extra, 1)
    expected_line = text.splitlines().index(next(x for x in text.splitlines() if x.strip().startswith(line))) + 1
    diagnostic = error.value.diagnostics[0]
    assert message in diagnostic.message and diagnostic.line == expected_line, diagnostic
