"""The shipped specs do not warn about themselves (issue 18): each loads, validates and converts with
nothing on stderr, so a warning a user sees is about their own robot."""

from __future__ import annotations

import pytest

from conftest import ALL_SPECS, SPECS

SHIPPED = [*ALL_SPECS, *sorted((SPECS / "loops").glob("*.yaml"))]


@pytest.mark.parametrize("spec", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_a_shipped_spec_validates_without_warnings(cli, spec):
    result = cli("validate", spec)
    assert result.status == 0 and result.stderr == "", result
    assert "0 warnings" in result.stdout
