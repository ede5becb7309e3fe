"""Canonical output, derive, semantic diff and check (CI diffing of derived equations)."""

import json
import re
import os
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT, SPECS
from robotspec.ci.compare import equal_by, flatten

PLANAR = """\
robotspec: 1
convention: standard
parameters: {l1: 1.0, l2: null, m1: 2.0, m2: 1.5}
links:
  - {joint: R, a: l1, mass: m1, com: [-l1/2, 0, 0], alpha: 0}
  - {joint: R, a: l2, mass: m2, com: [-l2/2, 0, 0], theta: q2 + pi/2}
"""
# The same robot written differently: reordered keys, degrees, an equal but rewritten expression.
PLANAR_REWRITTEN = """\
links:
  - {com: [-l1/2, 0, 0], mass: m1, a: l1, joint: revolute}
  - {theta: q2 + 90*deg, joint: revolute, com: [-(l2/2), 0, 0], a: 2*l2/2, mass: m2}
parameters: {m2: 1.5, m1: 2.0, l2: null, l1: 1.0}
convention: standard
robotspec: 1
"""


def derive_to(cli, spec_path, directory):
    result = cli("derive", spec_path, "-o", directory)
    assert result.status == 0, result
    return sorted(os.listdir(directory))


def test_derive_writes_stable_files_with_a_header(cli, tmp_path):
    names = derive_to(cli, SPECS / "puma560.yaml", tmp_path / "a")
    assert "puma560.fk.json" in names and "puma560.fk.md" in names
    document = json.loads((tmp_path / "a" / "puma560.fk.json").read_text())
    assert document["derived_from"]["spec"] == "puma560.yaml"
    assert len(document["derived_from"]["sha256"]) == 64
    assert "derived by robotspec" in (tmp_path / "a" / "puma560.fk.md").read_text().splitlines()[0]
    derive_to(cli, SPECS / "puma560.yaml", tmp_path / "b")
    for name in names:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_derive_is_identical_across_hash_seeds(tmp_path):
    outputs = []
    for seed in ("0", "4242"):
        target = tmp_path / seed
        env = dict(os.environ, PYTHONHASHSEED=seed)
        env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
        for spec in ("five-bar.yaml", "stanford.yaml"):
            subprocess.run([sys.executable, "-m", "robotspec", "derive", str(SPECS / spec), "-o", str(target)],
                           check=True, capture_output=True, env=env, timeout=300)
        outputs.append({name: (target / name).read_bytes() for name in sorted(os.listdir(target))})
    assert outputs[0] == outputs[1]


def test_same_robot_in_another_form_diffs_equal(cli, write_spec, tmp_path):
    a = write_spec(PLANAR, "arm.yaml")
    derive_to(cli, a, tmp_path / "old")
    (tmp_path / "new").mkdir()
    b = (tmp_path / "new" / "arm.yaml")
    b.write_text(PLANAR_REWRITTEN)
    derive_to(cli, b, tmp_path / "new-derived")
    result = cli("diff", tmp_path / "old", tmp_path / "new-derived")
    assert result.status == 0, result.stdout
    assert "same" in result.stdout
    assert cli("check", b, "--against", tmp_path / "old").status == 0


def test_changed_length_reports_exactly_its_entries(cli, write_spec, tmp_path):
    derive_to(cli, write_spec(PLANAR, "arm.yaml"), tmp_path / "old")
    changed = PLANAR.replace("l1: 1.0", "l1: 1.25")
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "arm.yaml").write_text(changed)
    derive_to(cli, tmp_path / "x" / "arm.yaml", tmp_path / "new")
    result = cli("diff", tmp_path / "old", tmp_path / "new", "--format", "json")
    assert result.status == 1
    report = json.loads(result.stdout)
    names = {c["name"] for c in report["changed"] if c["file"] == "arm.fk.json"}
    # l1 enters the x, y of frames 1 and 2 and of the end effector, nothing else of fk.
    assert names == {"H_0^1[0,3]", "H_0^1[1,3]", "H_0^2[0,3]", "H_0^2[1,3]", "P_0[0]", "P_0[1]"}
    assert not report["added"] and not report["removed"]
    assert cli("check", tmp_path / "x" / "arm.yaml", "--against", tmp_path / "old").status == 1


def test_markdown_report_names_entries(cli, write_spec, tmp_path):
    derive_to(cli, write_spec(PLANAR, "arm.yaml"), tmp_path / "old")
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "arm.yaml").write_text(PLANAR.replace("l1: 1.0", "l1: 2"))
    derive_to(cli, tmp_path / "x" / "arm.yaml", tmp_path / "new")
    out = cli("diff", tmp_path / "old", tmp_path / "new", "--format", "markdown").stdout
    assert out.startswith("### robotspec diff: ") and " changed, 0 added, 0 removed" in out.splitlines()[0]
    assert "| arm.fk.json | `P_0[0]` |" in out


@pytest.mark.parametrize("content, fragment", [
    ('{"robotspec": 1, "command": ', "not valid JSON"),
    ('{"hello": "world"}', "not a robotspec result"),
    ('[1, 2]', "not a robotspec result"),
    (b"\x80\xff binary", "not UTF-8 text (byte 0)"),
    ("[" * 100000 + "]" * 100000, "nested too deeply"),
])
def test_corrupt_or_foreign_files_exit_2(cli, tmp_path, content, fragment):
    good = tmp_path / "good.json"
    good.write_text(cli("fk", SPECS / "planar-2r.yaml", "--format", "json").stdout)
    bad = tmp_path / "bad.json"
    bad.write_bytes(content) if isinstance(content, bytes) else bad.write_text(content)
    result = cli("diff", good, bad)
    assert result.status == 2 and fragment in result.stderr


def test_added_and_removed_files(cli, tmp_path):
    derive_to(cli, SPECS / "planar-2r.yaml", tmp_path / "old")
    shutil.copytree(tmp_path / "old", tmp_path / "new")
    os.remove(tmp_path / "new" / "planar-2r.fk.json")
    report = json.loads(cli("diff", tmp_path / "old", tmp_path / "new", "--format", "json").stdout)
    assert report["removed"] and not report["added"] and not report["same"]


@pytest.mark.parametrize("old, new, method", [
    ("cos(q1 + q2)", "cos(q1)*cos(q2) - sin(q1)*sin(q2)", "exact"),
    ("l1*(1 + q1)", "l1 + l1*q1", "exact"),
    ("sin(q1)**2 + cos(q1)**2", "1", "exact"),  # trig.is_zero proves it
    (0.5, 0.5000000000001, "numeric"),
    ("q1", "q1", "identical"),
    ("q1", "q2", None),
    ("cos(q1)", "sin(q1)", None),
    (1, 2, None),
])
def test_equal_by(old, new, method):
    assert equal_by("x", old, new) == method


def test_flatten_names_entries_like_a_textbook():
    document = {"robotspec": 1, "command": "dynamics", "D": [[1, 2], [2, 3]], "g": ["x", 0],
                "christoffel": [{"i": 2, "j": 2, "k": 1, "value": "-h"}]}
    assert flatten(document) == {"D[1,1]": 1, "D[1,2]": 2, "D[2,1]": 2, "D[2,2]": 3, "g[1]": "x", "g[2]": 0,
                                 "c_221": "-h"}


def test_scara_conventions_differ_only_in_orientation(cli, tmp_path):
    """Seed Q4, said by the tool: the two tables' positions agree, their orientations do not."""
    for name in ("scara-alpha", "scara-negative-d"):
        (tmp_path / f"{name}.json").write_text(cli("fk", SPECS / f"{name}.yaml", "--format", "json").stdout)
    result = cli("diff", tmp_path / "scara-alpha.json", tmp_path / "scara-negative-d.json", "--format", "json")
    assert result.status == 1
    changed = {c["name"] for c in json.loads(result.stdout)["changed"]}
    assert not any(name.startswith("P_0") for name in changed)
    assert any(name.startswith("R_0^4") for name in changed)


def test_changed_mass_reports_exactly_the_entries_that_depend_on_it(cli, write_spec, tmp_path):
    """The oracle: the entries whose symbolic form (m2 left symbolic) contains m2."""
    spec = PLANAR.replace("l2: null", "l2: 0.7")
    derive_to(cli, write_spec(spec, "arm.yaml"), tmp_path / "old")
    (tmp_path / "x").mkdir()
    (tmp_path / "x" / "arm.yaml").write_text(spec.replace("m2: 1.5", "m2: 2.5"))
    derive_to(cli, tmp_path / "x" / "arm.yaml", tmp_path / "new")
    result = cli("diff", tmp_path / "old", tmp_path / "new", "--format", "json")
    assert result.status == 1
    changed = {(c["file"], c["name"]) for c in json.loads(result.stdout)["changed"]}

    (tmp_path / "y").mkdir()
    (tmp_path / "y" / "arm.yaml").write_text(spec.replace("m2: 1.5", "m2: null"))
    derive_to(cli, tmp_path / "y" / "arm.yaml", tmp_path / "symbolic")
    symbolic = flatten(json.loads((tmp_path / "symbolic" / "arm.dynamics.json").read_text()))
    depends = {("arm.dynamics.json", name) for name, value in symbolic.items()
               if isinstance(value, str) and "m2" in re.findall(r"[A-Za-z_]\w*", value)
               and not name.startswith("couplings")}
    assert depends and changed == depends
