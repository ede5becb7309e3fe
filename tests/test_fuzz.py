"""Property tests of the loader and the CLI over mutated specs (hypothesis).

The inputs are the shipped specs, read as plain data here (yaml.safe_load, not
robotspec's loader) and mutated: keys dropped, duplicated, renamed or added,
values replaced by other types, random expressions, unicode, huge or non-finite
numbers; or the YAML text itself cut and spliced. The properties:

- ``loads_spec`` returns a spec or raises SpecError, nothing else, and every
  diagnostic has the given path and a line and column inside the text;
- it does so within a time bound;
- the same input gives the same result twice;
- through ``robotspec.cli.main``, ``validate`` and ``fk`` exit 0 or 2 and each
  line of an exit-2 message is located (FILE:LINE:COL) or a ``robotspec: error``.

Examples are derandomized (the same ones on every run) and bounded so that the
file runs in well under 30 s.
"""

from __future__ import annotations

import contextlib
import io
import re
import tempfile
import time
from pathlib import Path

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ALL_SPECS
from robotspec.cli import main
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import loads_spec

SEEDS = {path.name: yaml.safe_load(path.read_text(encoding="utf-8")) for path in ALL_SPECS}
SMALL = ["planar-2r.yaml", "planar-3r.yaml", "cylindrical.yaml", "cartesian-ppp.yaml", "scara-alpha.yaml"]
TIME_BOUND = 10.0  # seconds for one load: generous for a loaded CI machine; a hang is minutes
PATH = "fuzz.yaml"

NAMES = ["q1", "q2", "q3", "l1", "l2", "d1", "m1", "g", "pi", "deg", "x", "\u21131", "\ufb01", "_x0", "lambda"]
FUNCTIONS = ["sin", "cos", "tan", "asin", "acos", "atan", "sqrt", "exp", "log", "open", "__import__"]
NUMBERS = st.one_of(st.integers(-10**70, 10**70), st.floats(allow_nan=True, allow_infinity=True),
                    st.sampled_from(["1e308", "1e400", "-0.0", "0", "1/0", "9**9**9", "1e-320"]))


def _expressions():
    leaf = st.one_of(st.sampled_from(NAMES), NUMBERS.map(str))

    def extend(inner):
        return st.one_of(
            st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "**", "%", "^", "//"]), inner)
            .map(lambda t: f"({t[0]}) {t[1]} ({t[2]})"),
            st.tuples(st.sampled_from(FUNCTIONS), inner).map(lambda t: f"{t[0]}({t[1]})"),
            st.tuples(inner, inner).map(lambda t: f"atan2({t[0]}, {t[1]})"),
            inner.map(lambda e: f"-({e})"),
            st.tuples(inner, st.integers(-100, 100)).map(lambda t: f"({t[0]})**{t[1]}"),
        )
    return st.recursive(leaf, extend, max_leaves=12)


EXPRESSIONS = _expressions()
SCALARS = st.one_of(st.none(), st.booleans(), NUMBERS, EXPRESSIONS, st.text(max_size=20),
                    st.sampled_from(["R", "P", "revolute", "prismatic", "standard", "modified", "base", "link1"]))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=8), inner, max_size=3)),
                      max_leaves=8)
KEYS = st.one_of(st.sampled_from(["robotspec", "convention", "links", "parameters", "coordinates", "gravity",
                                  "base", "tool", "name", "joint", "theta", "d", "a", "alpha", "mass", "com",
                                  "inertia", "limits", "parent", "variable", "spring", "motor", "springs",
                                  "configurations", "end_effector", "damping", "k", "xyz", "rpy", "izz"]),
                 st.text(max_size=8))


def _paths(node, prefix=()):
    """Every (path, value) inside a YAML data tree."""
    yield prefix, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for index, value in enumerate(node):
            yield from _paths(value, prefix + (index,))


def _set(tree, path, value):
    if not path:
        return value
    parent = tree
    for step in path[:-1]:
        parent = parent[step]
    parent[path[-1]] = value
    return tree


def _drop(tree, path):
    if not path:
        return tree
    parent = tree
    for step in path[:-1]:
        parent = parent[step]
    del parent[path[-1]]
    return tree


@st.composite
def mutated_text(draw, seeds=tuple(SEEDS)) -> str:
    """A shipped spec, mutated 1-4 times as data, then written as YAML; sometimes also cut as text."""
    tree = yaml.safe_load(yaml.safe_dump(SEEDS[draw(st.sampled_from(seeds))]))  # a fresh copy
    for _ in range(draw(st.integers(1, 4))):
        places = list(_paths(tree))
        path, node = places[draw(st.integers(0, len(places) - 1))]
        kind = draw(st.sampled_from(["replace", "drop", "duplicate", "add-key", "expression", "swap"]))
        if kind == "replace":
            tree = _set(tree, path, draw(VALUES))
        elif kind == "expression":
            tree = _set(tree, path, draw(EXPRESSIONS))
        elif kind == "drop" and path:
            tree = _drop(tree, path)
        elif kind == "duplicate" and isinstance(node, list) and node:
            node.append(yaml.safe_load(yaml.safe_dump(node[draw(st.integers(0, len(node) - 1))])))
        elif kind == "add-key" and isinstance(node, dict):
            node[draw(KEYS)] = draw(VALUES)
        elif kind == "swap":
            other = places[draw(st.integers(0, len(places) - 1))][1]
            tree = _set(tree, path, yaml.safe_load(yaml.safe_dump(other)))
    text = yaml.safe_dump(tree, allow_unicode=draw(st.booleans()), sort_keys=False)
    if draw(st.integers(0, 4)) == 0:  # a text-level cut and splice: broken YAML, odd characters
        start = draw(st.integers(0, len(text)))
        text = text[:start] + draw(st.text(max_size=12)) + text[start + draw(st.integers(0, 40)):]
    return text


def _outcome(text: str):
    """('ok', spec) or ('error', diagnostics), checking what any SpecError holds."""
    lines = text.count("\n") + 1
    try:
        return "ok", loads_spec(text, PATH)
    except SpecError as exc:
        assert exc.diagnostics
        for d in exc.diagnostics:
            assert d.path == PATH and 1 <= d.line <= lines + 1 and d.col >= 1 and d.message, d
        return "error", tuple(str(d) for d in exc.diagnostics)


@settings(max_examples=150, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_text())
def test_loader_raises_only_located_spec_errors(text):
    start = time.perf_counter()
    first = _outcome(text)
    assert time.perf_counter() - start < TIME_BOUND
    assert _outcome(text) == first


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(st.text(max_size=200))
def test_loader_on_any_text(text):
    assert _outcome(text) == _outcome(text)


def _run(*args) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main([str(a) for a in args])
            status = 0
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    return status, out.getvalue(), err.getvalue()


@settings(max_examples=20, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_text(seeds=tuple(SMALL)))
def test_cli_validate_and_fk_exit_0_or_2_with_located_messages(text):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "spec.yaml"
        path.write_text(text, encoding="utf-8")
        for command in ("validate", "fk"):
            status, _, err = _run(command, path)
            assert status in (0, 2), (command, err)
            if status == 2:
                for line in err.strip().splitlines():
                    assert re.match(re.escape(str(path)) + r":\d+:\d+: ", line) or line.startswith("robotspec: error: ") \
                        or "warning:" in line, line
            assert _run(command, path)[0] == status
