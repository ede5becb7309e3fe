"""Numbers written on the command line and in a spec: decimal, finite, in range, through real processes.

Python's int() and float() read ``1_000``, and float() ``inf`` and ``nan``; its
literals read ``0x10``, ``0b1`` and ``1_000``; YAML 1.1 reads ``0x10``, ``010`` (8)
and ``1:30`` (90). robotspec takes decimal numbers only, refuses the others with
the option or the spec's place, and refuses a seed numpy would not take with one
message for every command that has --seed.
"""

from __future__ import annotations

import json
import math

import pytest

from real_process import ENCODINGS, run_many, two_link

BIG = "1" + "0" * 400


@pytest.fixture(scope="module", params=ENCODINGS, ids=["locale", "ascii"])
def report(request, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("numbers")
    arm = two_link(tmp)
    unvalued = two_link(tmp, {"  l1: 1.0": "  l1: 1.0\n  m: null", "mass: 1,": "mass: m,"}, "unvalued.yaml")
    csv = tmp / "samples.csv"
    cases = {}
    for text in ("0x10", "0b1", "1_000", "0o7"):
        cases[f"--at {text}"] = (["fk", arm, "--at", f"{text},0"], f"--at q1: '{text}' is not a decimal number")
        cases[f"--set {text}"] = (["fk", arm, "--set", f"l1={text}"], f"--set l1: '{text}' is not a decimal number")
    for option, value in (("--noise", "inf"), ("--noise", "nan"), ("--noise", "1_0"), ("--period", "0x10"),
                          ("--qd-max", "inf")):
        cases[f"excite {option} {value}"] = (["excite", arm, "-o", tmp / "x.csv", "--simulate", option, value],
                                             f"Invalid value for '{option}': '{value}' is not a finite decimal number")
    cases["excite --noise -1"] = (["excite", arm, "-o", tmp / "x.csv", "--simulate", "--noise", "-1"], "--noise must be >= 0")
    for option in ("--samples", "--steps"):
        cases[f"sweep {option} 0x10"] = (["sweep", arm, "--samples" if option == "--samples" else "--joint",
                                          "0x10" if option == "--samples" else "q1", *([option, "0x10"] if option == "--steps" else [])],
                                         f"Invalid value for '{option}': '0x10' is not a decimal integer")
    seed = "--seed -1: expected a seed in [0, 2^63 - 1]"
    cases["excite --seed -1"] = (["excite", arm, "-o", tmp / "x.csv", "--seed", "-1"], seed)
    cases["regressor --seed -1"] = (["regressor", arm, "--seed", "-1"], seed)
    cases["identify --seed -1"] = (["identify", arm, csv, "--seed", "-1"], seed)
    cases["sweep --seed -1"] = (["sweep", arm, "--samples", "3", "--seed", "-1"], seed)
    cases["regressor --seed 2^63"] = (["regressor", arm, "--seed", str(2**63)], "--seed 9223372036854775808: expected a seed")
    matrix = f"[[1,0,0,{BIG}],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"
    cases["ik --target 400 digits"] = (["ik", arm, "--target", matrix], "--target: every entry must be finite")
    cases["ik --target NaN"] = (["ik", arm, "--target", "[[1,0,0,NaN],[0,1,0,0],[0,0,1,0],[0,0,0,1]]"],
                                "--target: every entry must be finite")
    cases["sweep --line-to-pose 400 digits"] = (["sweep", arm, "--line", "home", "--line-to-pose", matrix],
                                                "--line-to-pose: every entry must be finite")
    cases["sweep --line-to-pose X,Y,Z 400 digits"] = (["sweep", arm, "--line", "home", "--line-to-pose", f"{BIG},0,0"],
                                                      "--line-to-pose: integer literal longer than 60 digits")
    cases["ik --target-of unvalued"] = (["ik", unvalued, "--target-of", "m,0"],
                                        "--target-of m,0: m has no value; give it with --set NAME=VALUE")
    for text in ("0x10", "010", "1_000", "1:30", "!!int 0x10"):
        spec = two_link(tmp, {"a: 0.7,": f"a: {text},"}, f"yaml-{len(cases)}.yaml")
        line = next(k for k, row in enumerate(spec.read_text().splitlines(), 1) if f"a: {text}," in row)
        col = spec.read_text().splitlines()[line - 1].index(f"a: {text},") + len("a: ") + 1
        cases[f"yaml {text}"] = (["validate", spec], f"{spec}:{line}:{col}: '{text.split()[-1]}' is not a decimal number")
    results = run_many([command for command, _ in cases.values()], request.param, cwd=tmp)
    return {name: (result, cases[name][1]) for name, result in zip(cases, results)}


CASES = ["--at 0x10", "--at 0b1", "--at 1_000", "--at 0o7", "--set 0x10", "--set 1_000", "excite --noise inf",
         "excite --noise nan", "excite --noise 1_0", "excite --period 0x10", "excite --qd-max inf", "excite --noise -1",
         "sweep --samples 0x10", "sweep --steps 0x10", "excite --seed -1", "regressor --seed -1", "identify --seed -1",
         "sweep --seed -1", "regressor --seed 2^63", "ik --target 400 digits", "ik --target NaN",
         "sweep --line-to-pose 400 digits", "sweep --line-to-pose X,Y,Z 400 digits", "ik --target-of unvalued",
         "yaml 0x10", "yaml 010", "yaml 1_000", "yaml 1:30", "yaml !!int 0x10"]


@pytest.mark.parametrize("case", CASES)
def test_a_number_that_is_not_a_plain_finite_decimal_is_refused(report, case):
    result, fragment = report[case]
    assert result["status"] == 2, result
    assert "Traceback" not in result["stderr"], result["stderr"]
    assert fragment in result["stderr"], result["stderr"]


def test_decimal_numbers_still_work(tmp_path):
    arm = two_link(tmp_path)
    results = run_many([["fk", arm, "--at", "1e-1,.5", "-f", "json"], ["fk", arm, "--at", "0.1,0.5", "-f", "json"],
                        ["excite", arm, "-o", tmp_path / "t.csv", "--simulate", "--noise", "1E-3", "--samples", "20",
                         "--iterations", "1", "--harmonics", "1", "--seed", "007"]], None, cwd=tmp_path)
    assert [r["status"] for r in results] == [0, 0, 0], results
    written, plain = (json.loads(r["stdout"])["end_effector"]["position"] for r in results[:2])
    assert written == plain and float(written[0]) == pytest.approx(math.cos(0.1) + 0.7 * math.cos(0.6))
