"""Every JSON document matches its schema in docs/schema/, and docs/output.md names every key.

Real outputs: every committed derivation in tests/golden/ (fk, jacobian, singular
and dynamics of every shipped spec as derive writes them, `derived_from` included);
info, fk --at --set and jacobian --at --measures on every shipped spec (keys the
derivations do not have); dynamics --check, dynamics --at and codegen --stats on a
few; ik (derivation and --target-of), regressor (symbolic and --at), excite and
identify on planar-2r (puma560 for ik); diff and check reports. The schemas forbid
keys they do not name, so a key added to a document without its documentation fails here.
"""

from __future__ import annotations

import json
import re
import shutil

import jsonschema
import pytest
import yaml

from conftest import ALL_SPECS, ROOT

SCHEMAS = ROOT / "docs" / "schema"
GOLDEN = ROOT / "tests" / "golden"
FEW = ["planar-2r", "belt-2r", "five-bar"]  # couplings, checks, a spring's terms


def validator(name: str) -> jsonschema.Draft202012Validator:
    schema = json.loads((SCHEMAS / f"{name}.schema.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def check(name: str, document, where: str) -> None:
    errors = sorted(validator(name).iter_errors(document), key=lambda e: list(e.absolute_path))
    assert not errors, f"{where}: " + "; ".join(f"{list(e.absolute_path)}: {e.message}" for e in errors[:5])


def values_for(path) -> list[str]:
    """--set for every symbolic parameter (read from the YAML), so that --at gives numbers."""
    parameters = yaml.safe_load(path.read_text()).get("parameters") or {}
    return [f"--set={name}=0.7" for name, value in parameters.items() if value is None]


def json_of(cli, *args):
    result = cli(*args, "--format", "json")
    assert result.status == 0, result
    return json.loads(result.stdout)


@pytest.mark.parametrize("path", ALL_SPECS, ids=[p.stem for p in ALL_SPECS])
def test_cheap_commands_on_every_spec(cli, path):
    info = json_of(cli, "info", path)
    zeros = ",".join(["0.3"] * len(info["coordinates"]))
    check("info", info, f"info {path.stem}")
    check("fk", json_of(cli, "fk", path, "--at", zeros, *values_for(path)), f"fk --at {path.stem}")
    check("jacobian", json_of(cli, "jacobian", path, "--at", zeros, "--measures", *values_for(path)),
          f"jacobian --at --measures {path.stem}")


@pytest.mark.parametrize("stem", FEW)
def test_expensive_commands_on_a_few_specs(cli, stem):
    path = ROOT / "specs" / f"{stem}.yaml"
    check("dynamics", json_of(cli, "dynamics", path, "--check"), f"dynamics --check {stem}")
    n = len(json_of(cli, "info", path)["coordinates"])
    vector = ",".join(["0.2"] * n)
    check("dynamics", json_of(cli, "dynamics", path, "--at", vector, "--qd", vector, "--qdd", vector,
                              *values_for(path)), f"dynamics --at {stem}")
    if stem == "planar-2r":
        check("singular", json_of(cli, "singular", path, "--set", "l1=1", "--set", "l2=1"), "singular --set")
        result = cli("codegen", path, "--stats", "--format", "json", "--parameters", "argument")
        assert result.status == 0, result
        check("codegen-stats", json.loads(result.stdout), "codegen --stats")


@pytest.mark.parametrize("path", sorted(GOLDEN.glob("*.json")), ids=lambda p: p.name)
def test_committed_derivations(path):
    document = json.loads(path.read_text())
    check(document["command"], document, str(path.relative_to(ROOT)))


def test_diff_and_check_reports(cli, tmp_path):
    old = GOLDEN / "planar-2r.dynamics.json"
    changed = tmp_path / "planar-2r.dynamics.json"
    document = json.loads(old.read_text())
    document["g"][0] = "0"
    changed.write_text(json.dumps(document))
    for new in (old, changed):
        result = cli("diff", old, new, "--format", "json")
        assert result.status in (0, 1), result
        check("diff", json.loads(result.stdout), f"diff {new}")
    directory = tmp_path / "golden"
    shutil.copytree(GOLDEN, directory, ignore=lambda _, names: [n for n in names if not n.startswith("planar-2r.")])
    result = cli("check", ROOT / "specs" / "planar-2r.yaml", "--against", directory, "--format", "json")
    assert result.status == 0, result
    check("diff", json.loads(result.stdout), "check")


PLANAR = ["--set=l1=1", "--set=l2=0.8"]
DYNAMIC = [*PLANAR, "--set=g=9.81", "--set=m1=2", "--set=m2=1", "--set=lc1=0.5", "--set=lc2=0.4",
           "--set=I1=0.1", "--set=I2=0.05"]


def test_ik_derivations_and_solutions(cli):
    planar, puma = ROOT / "specs" / "planar-2r.yaml", ROOT / "specs" / "puma560.yaml"
    check("ik", json_of(cli, "ik", planar), "ik planar-2r")
    check("ik", json_of(cli, "ik", puma), "ik puma560")
    solutions = json_of(cli, "ik", planar, "--target-of", "elbow_up", *PLANAR)
    assert solutions["solutions"], solutions
    check("ik", solutions, "ik planar-2r --target-of elbow_up")
    solutions = json_of(cli, "ik", puma, "--target-of", "qn")
    assert solutions["solutions"], solutions
    check("ik", solutions, "ik puma560 --target-of qn")
    panda = ROOT / "specs" / "panda.yaml"
    solutions = json_of(cli, "ik", panda, "--target-of", "ready", "--free", "q7=0.3", "--near", "ready")
    assert solutions["method"] == "elimination, q7 held" and solutions["solutions"], solutions
    check("ik", solutions, "ik panda --free q7=0.3")


def test_regressor_excite_and_identify(cli, tmp_path):
    planar = ROOT / "specs" / "planar-2r.yaml"
    check("regressor", json_of(cli, "regressor", planar), "regressor planar-2r")
    check("regressor", json_of(cli, "regressor", planar, "--at", "0.2,0.3", "--qd", "0.1,0.2", "--qdd", "0.3,0.4",
                               "--set=g=9.81", *PLANAR), "regressor planar-2r --at --qd --qdd")
    data = tmp_path / "tmp.csv"
    check("excite", json_of(cli, "excite", planar, "-o", data, "--simulate", "--samples", "40", "--iterations", "10",
                            *DYNAMIC), "excite planar-2r")
    check("identify", json_of(cli, "identify", planar, data, "--set=g=9.81", *PLANAR), "identify planar-2r")
    for mode in ("--evaluate", "--compare"):
        check("identify", json_of(cli, "identify", planar, data, mode, *DYNAMIC),
              f"identify planar-2r {mode}")
    check("identify", json_of(cli, "identify", planar, data, data, "--per-file", "--set=g=9.81", *PLANAR),
          "identify planar-2r --per-file")

def test_output_md_documents_every_key_and_names_the_schemas():
    text = (ROOT / "docs" / "output.md").read_text()
    assert "docs/schema/" in text
    sections = dict(re.findall(r"^## (.+?)\n(.*?)(?=^## |\Z)", text, re.S | re.M))
    for schema_file in sorted(SCHEMAS.glob("*.schema.json")):
        name = schema_file.name.removesuffix(".schema.json")
        assert schema_file.name in text, f"docs/output.md does not name {schema_file.name}"
        section = next((body for title, body in sections.items() if f"`{name.split('-')[0]}" in title), None)
        assert section is not None, f"docs/output.md has no section for {name}"
        properties = json.loads(schema_file.read_text()).get("properties", {})
        for key in properties:
            assert f'"{key}"' in section, f"docs/output.md, section {name}: key {key!r} is not documented"
