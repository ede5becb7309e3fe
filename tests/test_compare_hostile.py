"""``diff`` and ``check`` on hostile derived files (tests/data/hostile/derived/), through real processes.

Valid JSON of the wrong shape, integers beyond a double, lone surrogates and deep
nesting are refused with the file and the place in it (exit 2, no traceback);
a file holding NaN, infinities or a 4000-digit integer is the same as itself.
"""

from __future__ import annotations

import json
import shutil

import pytest

from real_process import ENCODINGS, ROOT, run_many

DERIVED = ROOT / "tests" / "data" / "hostile" / "derived"
MINIMAL = ROOT / "tests" / "data" / "hostile" / "minimal.yaml"

REFUSED = {
    "end-effector-int": "at end_effector: expected an object (name, position, rotation), got an integer",
    "end-effector-string": "at end_effector: expected an object (name, position, rotation), got a string",
    "end-effector-list": "at end_effector: expected an object (name, position, rotation), got an array",
    "end-effector-null": "at end_effector: expected an object (name, position, rotation), got null",
    "end-effector-position": "at end_effector.position: expected an array, got an integer",
    "christoffel-object": "at christoffel: expected an array of {i, j, k, value} objects, got an object",
    "christoffel-missing": "at christoffel[0]: expected an object with i, j, k and value; k, value missing",
    "christoffel-list": "at christoffel[0]: expected an object with i, j, k and value, got an array",
    "christoffel-index": "at christoffel[0].i: expected an index (an integer >= 0), got a string",
    "too-long-integer": "an integer of more than 4300 digits",
    "lone-surrogate": "at P_0[0]: a string with a lone surrogate (\\ud800), not text",
    "surrogate-key": "at the top level: a key with a lone surrogate, not text",
    "deep": "nested deeper than 64 levels",
}
SAME = ("nan", "long-integer")


def test_the_corpus_has_a_case_for_every_file():
    assert {path.stem for path in DERIVED.glob("*.json")} == set(REFUSED) | set(SAME)


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_diff_and_check_refuse_a_wrong_shape_located_and_compare_edge_numbers(tmp_path, encoding):
    commands, expected = [], []
    for stem, fragment in REFUSED.items():
        path = DERIVED / f"{stem}.json"
        command = json.loads(path.read_text(encoding="utf-8", errors="surrogatepass"))["command"] \
            if stem not in ("too-long-integer", "deep") else "fk"
        committed = tmp_path / stem
        committed.mkdir()
        shutil.copy(path, committed / f"minimal.{command}.json")
        commands += [["diff", path, path], ["check", MINIMAL, "--against", committed]]
        expected += [(path, fragment), (committed / f"minimal.{command}.json", fragment)]
    for stem in SAME:
        commands.append(["diff", DERIVED / f"{stem}.json", DERIVED / f"{stem}.json"])
    changed = tmp_path / "changed.json"
    changed.write_text((DERIVED / "long-integer.json").read_text().replace("7" * 4000, "7" * 3999, 1))  # a tenth of it
    commands.append(["diff", DERIVED / "long-integer.json", changed])
    results = run_many(commands, encoding, cwd=tmp_path)
    for result, (path, fragment) in zip(results, expected):
        assert result["status"] == 2, result
        assert "Traceback" not in result["stderr"]
        assert result["stderr"].startswith(f"robotspec: error: {path}: not a robotspec result: "), result["stderr"]
        assert fragment in result["stderr"], result["stderr"]
    for result in results[len(expected):len(expected) + len(SAME)]:
        assert result["status"] == 0 and "\nsame; unchanged: " in result["stdout"], result
    last = results[-1]
    assert last["status"] == 1 and "P_0[0]" in last["stdout"] and "P_0[2]" not in last["stdout"], last
