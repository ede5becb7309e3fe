"""diff's entry names are the names the text outputs print (issue 18: `P_0[0]` in diff, `P_0[0,0]` in
fk's text), and the fast routes of a large diff (a rectangular matrix in one update, equal documents
at C speed) name and count entries as the entry-by-entry route does. The expected names are typed
here from docs/output.md's rules."""

from __future__ import annotations

import json
import re

from robotspec.ci.compare import compare_documents, flatten

WIDE_SPEC = """\
robotspec: 1
name: wide
convention: standard
parameters: {l1: null, l2: null, l3: null, l4: null, l5: null, l6: null}
links:
  - {joint: R, a: l1, alpha: pi/2, d: l4, mass: 1, com: [l1, l2, l3], inertia: {ixx: 1, iyy: 1, izz: 1}}
  - {joint: R, a: l2, alpha: -pi/2, d: l5, mass: 1, com: [l2, l3, l1], inertia: {ixx: 1, iyy: 1, izz: 1}}
  - {joint: R, a: l3, alpha: pi/2, d: l6, mass: 1, com: [l3, l1, l2], inertia: {ixx: 1, iyy: 1, izz: 1}}
"""


def entry_names(text: str) -> set[str]:
    """The entry names of a text output's one-entry-per-line blocks: '  NAME[...] = value'."""
    return {m[1] for m in re.finditer(r"^  (\S+\[[0-9,]+\]) = ", text, re.MULTILINE)}


def test_text_entries_are_named_as_diff_names_them(cli, write_spec, tmp_path):
    """fk's wide position prints P_0[0]..P_0[2] and dynamics' wide D prints D[1,1].., as diff names
    them (fk from 0, dynamics from 1); before, the text said P_0[0,0] and D[0,0]."""
    spec = write_spec(WIDE_SPEC, "wide.yaml")
    text = cli("fk", spec).stdout
    printed = entry_names(text)
    assert {"P_0[0]", "P_0[1]", "P_0[2]"} <= printed and not any(n.startswith("P_0[0,") for n in printed)
    document = json.loads(cli("fk", spec, "-f", "json").stdout)
    assert {n for n in printed if n.startswith("P_0")} == {n for n in flatten(document) if n.startswith("P_0")}
    text = cli("dynamics", spec).stdout
    printed = {n for n in entry_names(text) if n.startswith(("D[", "C["))}
    assert "D[1,1]" in printed and "D[0,0]" not in printed and "D[3,3]" in printed
    document = json.loads(cli("dynamics", spec, "-f", "json").stdout)
    assert printed <= set(flatten(document))


def test_named_matrices_flatten_by_shape_and_entry_by_entry_alike():
    document = {"robotspec": 1, "command": "fk", "x": [
        {"name": "A", "matrix": [[1, 2], [3, "q1"]]},           # rectangular: one update
        {"name": "B", "matrix": [[1], [2, 3]]},                 # ragged: entry by entry
        {"name": "C", "matrix": [[1, [2, 3]], [4, 5]]},          # a nested entry
        {"name": "E", "matrix": [[None, True]], "unit": "m"}]}
    assert flatten(document) == {
        "A[0,0]": 1, "A[0,1]": 2, "A[1,0]": 3, "A[1,1]": "q1",
        "B[0,0]": 1, "B[1,0]": 2, "B[1,1]": 3,
        "C[0,0]": 1, "C[0,1][0]": 2, "C[0,1][1]": 3, "C[1,0]": 4, "C[1,1]": 5,
        "E[0,0]": None, "E[0,1]": True, "E.unit": "m"}
    dynamics = {"robotspec": 1, "command": "dynamics", "D": [[1, 2], [2, 3]]}
    assert list(flatten(dynamics)) == ["D[1,1]", "D[1,2]", "D[2,1]", "D[2,2]"]


def test_equal_documents_count_every_entry_and_nan_takes_the_entry_route():
    document = {"robotspec": 1, "command": "fk", "x": [{"name": f"n{i}", "matrix": [[1, 2], [3, 4]]} for i in range(5)]}
    counts: dict = {}
    assert compare_documents(document, json.loads(json.dumps(document)), "f", counts) == ([], [], [])
    assert counts == {"identical": 20}
    with_nan = {"robotspec": 1, "command": "fk", "x": [[float("nan"), 1.0]]}
    counts = {}
    assert compare_documents(with_nan, json.loads(json.dumps(with_nan)), "f", counts) == ([], [], [])
    assert counts == {"identical": 2}
    changed = json.loads(json.dumps(document))
    changed["x"][4]["matrix"][1][1] = 5
    counts = {}
    found, added, removed = compare_documents(document, changed, "f", counts)
    assert [(c.name, c.old, c.new) for c in found] == [("n4[1,1]", 4, 5)] and not added and not removed
    assert counts == {"identical": 19}


def test_a_surrogate_pair_escape_is_text_and_a_lone_one_is_refused(cli, tmp_path):
    pair, lone = tmp_path / "pair.json", tmp_path / "lone.json"
    pair.write_text('{"robotspec": 1, "command": "fk", "name": "\\ud83e\\udd16"}')
    lone.write_text('{"robotspec": 1, "command": "fk", "name": "\\ud83e"}')
    assert cli("diff", pair, pair).status == 0
    refused = cli("diff", lone, lone)
    assert refused.status == 2 and "lone surrogate" in refused.stderr


def test_a_uniform_named_list_flattens_as_item_by_item():
    """fk's frames (every item {"name", "matrix"}, one shape) go in one pass; a repeated name, a name with
    '[' or a ragged matrix among them take the item-by-item loop, whose rules stay (the first of a repeated
    name wins)."""
    uniform = {"robotspec": 1, "command": "fk", "x": [{"name": "H_0^1", "matrix": [[1, "c1"], [0, 1]]},
                                                       {"name": "H_0^2", "matrix": [[2, 3], [None, 1.5]]}]}
    assert list(flatten(uniform).items()) == [("H_0^1[0,0]", 1), ("H_0^1[0,1]", "c1"), ("H_0^1[1,0]", 0),
                                              ("H_0^1[1,1]", 1), ("H_0^2[0,0]", 2), ("H_0^2[0,1]", 3),
                                              ("H_0^2[1,0]", None), ("H_0^2[1,1]", 1.5)]
    repeated = {"robotspec": 1, "command": "fk", "x": [{"name": "A", "matrix": [[1]]}, {"name": "A", "matrix": [[2]]}]}
    assert flatten(repeated) == {"A[0,0]": 1}
    bracket = {"robotspec": 1, "command": "fk", "x": [{"name": "A", "matrix": [[1]]}, {"name": "A[0]", "matrix": [[2]]}]}
    assert flatten(bracket) == {"A[0,0]": 1}
    dynamics = {"robotspec": 1, "command": "dynamics", "x": [{"name": "M", "matrix": [[1, 2]]}]}
    assert flatten(dynamics) == {"M[1,1]": 1, "M[1,2]": 2}
