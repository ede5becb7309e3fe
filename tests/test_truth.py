"""Outputs and documents that tell the truth.

- No output of a command on a shipped spec holds an unfilled template `{name}`:
  fk, jacobian, info, validate (and codegen --stats, regressor on two small arms)
  as shipped; singular and dynamics, whose sentences depend on the values, also
  with equal lengths and with zero offsets (--set).
- The planar 2R with equal lengths: s2 = 0 is the elbow, stretched or folded
  onto the base axis (the tip at the base: |l1 - l2| = 0), checked against the
  geometry typed here.
- Help texts lose no bracketed text (rich markup once ate `[v; omega]`).
- diff proves trigonometric identities exactly (sin^2 + cos^2 = 1).
- validate prints what the README says it prints.
"""

from __future__ import annotations

import math
import re

import click
import pytest
import typer.main
import yaml

from conftest import ALL_SPECS, ROOT
from robotspec.ci.compare import equal_by
from robotspec.cli import app

PLACEHOLDER = re.compile(r"(?<![\\\w^_}$])\{[A-Za-z_][A-Za-z0-9_]*\}")
"""A str.format field left in a sentence; LaTeX groups (\\frac{a}{b}, x_{1}, \\text{l1}) do not match."""

EXPENSIVE = {"panda"}  # 7 axes: its singular analysis takes seconds; its sentences come from the same code
CODEGEN = {"planar-2r", "five-bar"}  # codegen --stats and regressor take seconds on the larger arms


def lengths(path) -> tuple[list[str], list[str]]:
    """(parameters in some link's a, parameters in some link's d), read from the YAML directly."""
    document = yaml.safe_load(path.read_text())
    names = list(document.get("parameters") or {})
    words = {key: set() for key in ("a", "d")}
    for link in document["links"]:
        for key in words:
            words[key] |= set(re.findall(r"[A-Za-z_]\w*", str(link.get(key, ""))))
    return [n for n in names if n in words["a"]], [n for n in names if n in words["d"]]


def variants(path) -> dict[str, list[str]]:
    a, d = lengths(path)
    result = {"as shipped": []}
    if a or d:
        result["equal lengths"] = [f"--set={n}=1" for n in dict.fromkeys(a + d)]
    if d:
        result["zero offsets"] = [f"--set={n}=0" for n in d] + [f"--set={n}=1" for n in a if n not in d]
    return result


def assert_filled(text: str, where: str) -> None:
    found = PLACEHOLDER.findall(text)
    assert not found, f"{where}: unfilled {found}"


@pytest.mark.parametrize("path", ALL_SPECS, ids=[p.stem for p in ALL_SPECS])
def test_no_output_holds_an_unfilled_template(cli, path):
    for label, sets in variants(path).items():
        commands = [("dynamics",)] + ([("singular",)] if path.stem not in EXPENSIVE else [])
        if label == "as shipped":  # fk, jacobian, info: no sentence of theirs depends on the values
            commands += [("fk",), ("jacobian",), ("info",), ("info", "--format", "markdown"), ("validate",)]
            if path.stem in CODEGEN:
                commands += [("codegen", "--stats"), ("regressor",)]
        for command in commands:
            result = cli(command[0], path, *command[1:], *(sets if command[0] not in ("info", "validate") else []))
            where = f"{path.stem} ({label}): robotspec {' '.join(command)}"
            if command[0] == "codegen" and result.status == 2:  # symbolic parameters: codegen says so
                assert "--parameters argument" in result.stderr or "no value" in result.stderr, where
                continue
            assert result.status == 0, f"{where}: {result}"
            assert_filled(result.stdout + result.stderr, where)


def test_equal_lengths_planar_2r_folds_onto_the_base(cli):
    """l1 = l2: at q2 = pi the tip is at the base (x = y = 0); the condition is the elbow, and says so."""
    for q1 in (0.3, -1.2):
        x = math.cos(q1) + math.cos(q1 + math.pi)
        y = math.sin(q1) + math.sin(q1 + math.pi)
        assert abs(x) < 1e-15 and abs(y) < 1e-15
    result = cli("singular", ROOT / "specs" / "planar-2r.yaml", "--set", "l1=1", "--set", "l2=1")
    assert result.status == 0, result
    line = next(line for line in result.stdout.splitlines() if line.strip().startswith("1."))
    assert line.strip() == "1. elbow (arm): s2 = 0"
    meaning = next(line for line in result.stdout.splitlines() if "meaning:" in line)
    assert "stretched (q2 = 0) or folded onto the base axis z0 (joint 1) (q2 = pi)" in meaning
    assert "the end effector lies on that axis" in meaning
    shipped = cli("singular", ROOT / "specs" / "planar-2r.yaml")
    assert "the arm is stretched (q2 = 0) or folded back (q2 = pi)" in shipped.stdout
    assert "(the edge of the workspace they reach)" in shipped.stdout


def _commands():
    group = typer.main.get_command(app)
    return [(name, group.commands[name]) for name in sorted(group.commands)]


def _bracketed(command: click.Command) -> list[str]:
    texts = [command.help or ""] + [p.help or "" for p in command.params if isinstance(p, click.Option)]
    return [b for text in texts for b in re.findall(r"\[[^\]]*\]", text)]


def _flat(text: str) -> str:
    return " ".join(text.split())


@pytest.mark.parametrize("name", [None] + [name for name, _ in _commands()])
def test_help_loses_no_bracketed_text(cli, name, monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")
    result = cli(*([name] if name else []), "--help")
    assert result.status == 0, result
    out = _flat(result.stdout)
    command = typer.main.get_command(app) if name is None else dict(_commands())[name]
    wanted = _bracketed(command) if name else ["[v; omega]"]
    for text in wanted:
        assert _flat(text) in out, f"robotspec {name or ''} --help lost {text!r}"


def test_jacobian_help_names_its_rows(cli):
    assert "The geometric Jacobian [v; omega] in the world frame" in _flat(cli("jacobian", "--help").stdout)


@pytest.mark.parametrize("old,new", [("sin(q1)**2 + cos(q1)**2 - 1", "0"), ("sin(q1)**2", "1 - cos(q1)**2"),
                                     ("sin(2*q1)", "2*sin(q1)*cos(q1)"),
                                     ("l1*cos(q1 + q2)", "l1*cos(q1)*cos(q2) - l1*sin(q1)*sin(q2)")])
def test_diff_proves_trigonometric_identities_exactly(old, new):
    assert equal_by("x", old, new) == "exact"
    assert equal_by("x", old, new + " + 1e-3") is None


def test_validate_prints_what_the_readme_says(cli):
    result = cli("validate", ROOT / "specs" / "puma560.yaml")
    assert result.status == 0
    assert re.fullmatch(re.escape(f"{ROOT / 'specs' / 'puma560.yaml'}: ok (puma560: 6 links, standard DH, ")
                        + r"\d+ warnings?\)\n", result.stdout), result.stdout
    readme = (ROOT / "README.md").read_text()
    assert "`SPEC: ok (NAME: N links, KINDS, W warnings)`, KINDS `standard DH`, `modified DH`, `general joints`" in readme
    general = cli("validate", ROOT / "tests" / "data" / "general-arm.yaml")
    assert general.status == 0 and "general joints" in general.stdout, general.stdout


EXTERNAL = {"Stanford.py", "UR5.py", "config/ur5/physical_parameters.yaml", "physical_parameters.yaml"}
"""Files of other projects that the headers cite with the project's name (Robotics Toolbox, UR's descriptions)."""


@pytest.mark.parametrize("path", ALL_SPECS, ids=[p.stem for p in ALL_SPECS])
def test_spec_headers_cite_only_files_in_the_checkout(path):
    text = path.read_text()
    cited = set(re.findall(r"(?<![\w/.-])([\w-]+(?:/[\w.-]+)*\.(?:md|txt|yaml|py|json))\b", text))
    for name in cited - EXTERNAL:
        assert (ROOT / name).exists() or (ROOT / "specs" / name).exists(), \
            f"{path.name} cites {name}, not in the checkout"


def test_readme_has_no_stale_statements():
    readme = (ROOT / "README.md").read_text()
    assert "not generated yet" not in readme
    assert "Common options:" not in readme


def test_examples_that_disagree_are_described_each(monkeypatch):
    """A condition whose examples read differently is 'other', and its meaning says what each example shows."""
    from types import SimpleNamespace

    import sympy

    from robotspec.singular import naming
    q1, q2 = sympy.symbols("q1 q2")
    examples = [SimpleNamespace(configuration={q1: sympy.Integer(1), q2: sympy.Integer(0)},
                                nearby={q1: sympy.Integer(1), q2: sympy.Rational(1, 10)}),
                SimpleNamespace(configuration={q1: sympy.Integer(1), q2: sympy.pi},
                                nearby={q1: sympy.Integer(1), q2: sympy.pi + sympy.Rational(1, 10)})]
    links = [SimpleNamespace(parent=0, index=1, origin=None), SimpleNamespace(parent=1, index=2, origin=None)]
    readings = iter([naming._elbow(SimpleNamespace(convention="standard"), links, "end effector", 0, 1,
                                   shape="stretched"),
                     naming._Reading("shoulder", "the end effector lies on the axis z0 (joint 1)")])
    monkeypatch.setattr(naming, "_read", lambda builder, example, block: next(readings))
    kind, name, meaning = naming.classify(None, "arm", examples)
    assert (kind, name) == ("arm", "other")
    assert meaning == ("at q2 = 0: the arm is stretched: the parallel axes z0 (joint 1) and z1 (joint 2) and the end "
                       "effector lie in one plane, so joints 1 and 2 move the end effector in the same direction (the "
                       "edge of the workspace they reach); at q2 = pi: the end effector lies on the axis z0 (joint 1)")
