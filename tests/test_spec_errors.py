"""Bad input through the CLI: one FILE:LINE:COL message each, exit status 2, no traceback."""

import subprocess
import sys

import pytest

from conftest import ROOT

GOOD_HEAD = """\
robotspec: 1
convention: standard
parameters: {l1: 1.0, l2: 0.5, m1: 2.0}
"""


def check_error(cli, path, fragment, line=None, col=None):
    result = cli("validate", path)
    assert result.status == 2, result
    assert "Traceback" not in result.stderr
    matches = [m for m in result.stderr.splitlines() if fragment in m]
    assert matches, result.stderr
    message = matches[0]
    assert message.startswith(f"{path}:"), message
    if line is not None:
        assert message.startswith(f"{path}:{line}:" + (f"{col}:" if col is not None else "")), message
    return result


CASES = [
    # (id, spec text, fragment, line, col)
    ("not-yaml", "robotspec: 1\nlinks: [\n", "not valid YAML", None, None),
    ("not-mapping", "- 1\n- 2\n", "expected a mapping", 1, 1),
    ("empty", "", "expected one mapping", 1, 1),
    ("missing-robotspec", "convention: standard\nlinks: [{joint: R}]\n", "missing required key 'robotspec'", 1, 1),
    ("missing-convention", "robotspec: 1\nlinks: [{joint: R}]\n", "missing required key 'convention'", 1, 1),
    ("missing-links", "robotspec: 1\nconvention: standard\n", "missing required key 'links'", 1, 1),
    ("unknown-convention", "robotspec: 1\nconvention: standrad\nlinks: [{joint: R}]\n",
     "unknown convention 'standrad' (did you mean 'standard'?)", 2, 13),
    ("unknown-joint", GOOD_HEAD + "links:\n  - joint: revolut\n", "unknown joint type 'revolut' (did you mean 'revolute'?)", 5, 12),
    ("unknown-key", GOOD_HEAD + "links:\n  - joint: R\n    alhpa: 0\n", "unknown key 'alhpa' (did you mean 'alpha'?)", 6, 5),
    ("unknown-top-key", GOOD_HEAD + "gravty: [0, 0, -9.81]\nlinks:\n  - joint: R\n", "unknown key 'gravty' (did you mean 'gravity'?)", 4, 1),
    ("bad-expression", GOOD_HEAD + "links:\n  - joint: R\n    a: l1 +\n", "cannot parse 'l1 +'", 6, 8),
    ("function", GOOD_HEAD + "links:\n  - joint: R\n    a: open(l1)\n", "calling 'open' is not allowed", 6, 8),
    ("attribute", GOOD_HEAD + "links:\n  - joint: R\n    a: l1.real\n", "attribute access is not allowed", 6, 8),
    ("lambda", GOOD_HEAD + "links:\n  - joint: R\n    a: 'lambda: 1'\n", "lambda is not allowed", 6, 8),
    ("subscript", GOOD_HEAD + "links:\n  - joint: R\n    a: l1[0]\n", "subscript is not allowed", 6, 8),
    ("string", GOOD_HEAD + "links:\n  - joint: R\n    a: \"'abc'\"\n", "a string is not allowed", 6, 8),
    ("undeclared", GOOD_HEAD + "links:\n  - joint: R\n    a: l3\n", "undeclared name 'l3'; did you mean 'l2' or 'l1'?", 6, 8),
    ("revolute-without-variable", GOOD_HEAD + "links:\n  - joint: R\n    theta: l1\n",
     "revolute joint's theta 'l1' does not contain its variable q1", 6, 12),
    ("prismatic-without-variable", GOOD_HEAD + "links:\n  - joint: P\n    d: l1\n",
     "prismatic joint's d 'l1' does not contain its variable q1", 6, 8),
    ("parent-missing", GOOD_HEAD + "links:\n  - joint: R\n  - joint: R\n    parent: shoulder\n",
     "parent 'shoulder' is not a link; expected 'base' or one of link1, link2", 7, 13),
    ("parent-cycle", GOOD_HEAD + "links:\n  - {name: a, joint: R, parent: b}\n  - {name: b, joint: R, parent: a}\n",
     "link 1: parent chain makes a cycle", 5, 33),
    ("inertia-not-symmetric", GOOD_HEAD + "links:\n  - joint: R\n    inertia: [[1, 2, 0], [0, 1, 0], [0, 0, 1]]\n",
     "inertia is not symmetric", 6, 14),
    ("inertia-wrong-size", GOOD_HEAD + "links:\n  - joint: R\n    inertia: [[1, 0], [0, 1]]\n",
     "expected a 3x3 matrix", 6, 14),
    ("negative-mass", GOOD_HEAD + "links:\n  - joint: R\n    mass: -m1\n", "mass is negative (-2)", 6, 11),
    ("limits-reversed", GOOD_HEAD + "links:\n  - joint: R\n    limits: [pi, -pi]\n", "have lo > hi", 6, 13),
    ("configuration-length", GOOD_HEAD + "links:\n  - joint: R\n  - joint: R\nconfigurations:\n  home: [0]\n",
     "configuration 'home' has 1 values; expected 2 (q1, q2)", 8, 9),
    ("configuration-unknown-name", GOOD_HEAD + "links:\n  - joint: R\nconfigurations:\n  home: {q2: 0}\n",
     "unknown key 'q2'", 7, 10),
    ("version", "robotspec: 2\nconvention: standard\nlinks: [{joint: R}]\n", "unsupported format version 2", 1, 12),
    ("gravity-size", GOOD_HEAD + "gravity: [0, -9.81]\nlinks:\n  - joint: R\n", "'gravity' has 2 entries; expected 3", 4, 10),
    ("end-effector", GOOD_HEAD + "end_effector: tip\nlinks:\n  - joint: R\n", "end_effector 'tip' is not a link; expected one of link1", 4, 15),
    ("coupled-a", GOOD_HEAD + "links:\n  - joint: R\n  - joint: R\n    a: q1\n", "a depends on a joint variable", 7, 8),
    ("links-empty", GOOD_HEAD + "links: []\n", "'links' is empty", 4, 8),
    ("spring-names", GOOD_HEAD + "links:\n  - {name: a, joint: R}\nsprings:\n  - {name: s, link: a, k: 1}\n"
     "  - {name: s, link: a, k: 2}\n", "spring 2: name 's' is already used", 8, 12),
    # wrong node types and keys: a located message, never a traceback
    ("parameter-key-number", "robotspec: 1\nconvention: standard\nparameters:\n  1: 2\nlinks: [{joint: R}]\n",
     "parameters: key the int 1 is not a name; expected a name", 4, 3),
    ("configuration-key-list", GOOD_HEAD + "links: [{joint: R}]\nconfigurations:\n  ? [a]\n  : [0]\n",
     "configurations: key a list is not a name", 6, 5),
    ("merge-key", GOOD_HEAD + "links:\n  - <<: {joint: R}\n    a: 1\n", "merge keys (<<) are not supported", 5, 5),
    ("custom-tag", GOOD_HEAD + "links:\n  - joint: !foo R\n", "tag '!foo' is not supported", 5, 12),
    ("python-tag", GOOD_HEAD + "links:\n  - joint: R\n    a: !!python/object/apply:os.system [ls]\n",
     "is not supported; expected plain YAML", 6, 8),
    ("com-empty", GOOD_HEAD + "links:\n  - joint: R\n    com: []\n", "'link 1 com' has 0 entries; expected 3", 6, 10),
    ("gravity-empty", GOOD_HEAD + "gravity: []\nlinks: [{joint: R}]\n", "'gravity' has 0 entries", 4, 10),
    ("links-number", GOOD_HEAD + "links: 5\n", "'links' is the int 5; expected a list", 4, 8),
    ("joint-mapping", GOOD_HEAD + "links:\n  - joint: {type: R}\n", "link 1 joint is a mapping; expected revolute", 5, 12),
    ("parent-list", GOOD_HEAD + "links:\n  - joint: R\n  - joint: R\n    parent: [a]\n",
     "link 2 parent is a list; expected a link name or 'base'", 7, 13),
    ("convention-list", "robotspec: 1\nconvention: [standard]\nlinks: [{joint: R}]\n",
     "'convention' is a list; expected 'standard' or 'modified'", 2, 13),
    ("version-bool", "robotspec: true\nconvention: standard\nlinks: [{joint: R}]\n",
     "'robotspec' is the bool True; expected the format version 1", 1, 12),
    ("end-effector-list", GOOD_HEAD + "end_effector: [a]\nlinks: [{joint: R}]\n", "'end_effector' is a list", 4, 15),
    ("spring-link-mapping", GOOD_HEAD + "links: [{joint: R}]\nsprings:\n  - {link: {a: 1}, k: 1}\n",
     "spring 1 link is a mapping", 6, 12),
    ("parameter-complex", "robotspec: 1\nconvention: standard\nparameters: {l1: asin(2)}\nlinks: [{joint: R}]\n",
     "parameter 'l1': 'asin(2)' is not a finite real value", 3, 18),
    ("parameter-minus-infinity", "robotspec: 1\nconvention: standard\nparameters: {l1: -.inf}\nlinks: [{joint: R}]\n",
     "is not a finite real value", 3, 18),
    # constants may not move with the joints
    ("mass-of-q", GOOD_HEAD + "links:\n  - joint: R\n    mass: q1\n",
     "link 1 mass depends on the coordinate q1; expected a constant", 6, 11),
    ("gravity-of-q", GOOD_HEAD + "gravity: [0, q1, 0]\nlinks: [{joint: R}]\n", "gravity[1] depends on the coordinate q1", 4, 14),
    ("com-of-q", GOOD_HEAD + "links:\n  - joint: R\n    com: [q1, 0, 0]\n", "link 1 com[0] depends on the coordinate q1", 6, 11),
    ("inertia-of-q", GOOD_HEAD + "links:\n  - joint: R\n    inertia: {izz: q1}\n", "inertia izz depends on the coordinate", 6, 20),
    ("spring-of-q", GOOD_HEAD + "links:\n  - joint: R\n    spring: {k: q1}\n", "spring k depends on the coordinate", 6, 17),
    ("limits-of-q", GOOD_HEAD + "links:\n  - joint: R\n    limits: [-q1, 1]\n", "limits[0] depends on the coordinate", 6, 14),
    ("tool-of-q", GOOD_HEAD + "tool: {xyz: [q1, 0, 0]}\nlinks: [{joint: R}]\n", "tool xyz[0] depends on the coordinate", 4, 14),
    ("configuration-of-q", GOOD_HEAD + "links: [{joint: R}]\nconfigurations:\n  home: [q1]\n",
     "configuration 'home' q1 depends on the coordinate q1", 6, 10),
    # YAML tags whose text does not fit them: constructed inside the error handling
    ("tag-int", "robotspec: !!int abc\nconvention: standard\nlinks: [{joint: R}]\n",
     "'abc' is not a valid !!int; expected an integer", 1, 12),
    ("tag-float", GOOD_HEAD + "links:\n  - joint: R\n    a: !!float abc\n", "'abc' is not a valid !!float", 6, 8),
    ("tag-bool", GOOD_HEAD + "links:\n  - joint: !!bool maybe\n", "'maybe' is not a valid !!bool", 5, 12),
    ("tag-timestamp", GOOD_HEAD + "links:\n  - joint: R\n    a: !!timestamp x\n", "tag '!!timestamp' is not supported", 6, 8),
    ("tag-map-on-scalar", GOOD_HEAD + "links:\n  - joint: !!map R\n", "tag '!!map' is not supported", 5, 12),
    ("tag-set", GOOD_HEAD + "links: !!set {a: null}\n", "tag '!!set' is not supported", 4, 8),
    ("tag-omap", GOOD_HEAD + "links: !!omap [{a: 1}]\n", "tag '!!omap' is not supported", 4, 8),
    ("tag-binary", GOOD_HEAD + "name: !!binary aGk=\nlinks: [{joint: R}]\n", "tag '!!binary' is not supported", 4, 7),
    ("tag-huge-int", "robotspec: !!int 1" + "0" * 5000 + "\nconvention: standard\nlinks: [{joint: R}]\n",
     "is not a valid !!int", 1, 12),
    # nesting is bounded while the YAML is read
    ("deep-flow", GOOD_HEAD + "links: " + "[" * 3000 + "]" * 3000 + "\n", "nested more than 32 levels deep", 4, None),
    ("deep-block", GOOD_HEAD + "links:\n  " + "- " * 1500 + "1\n",
     "nested more than 32 levels deep", None, None),
    ("deep-mapping", GOOD_HEAD + "links: " + "{a: " * 500 + "1" + "}" * 500 + "\n", "nested more than 32", 4, None),
    # values put in: non-finite at the parameters' values, at the expression's place
    ("singular-at-values", "robotspec: 1\nconvention: standard\nparameters: {l: 1}\nlinks:\n  - joint: R\n    a: 1/(l - 1)\n",
     "link 1 a: '1/(l - 1)' is not a finite real value with the parameters' values: 1/(l - 1) divides by zero", 6, 8),
    ("log-at-values", "robotspec: 1\nconvention: standard\nparameters: {l: 0}\nlinks:\n  - joint: R\n    d: log(l)\n",
     "link 1 d: 'log(l)' is not a finite real value with the parameters' values", 6, 8),
    ("complex-at-values", "robotspec: 1\nconvention: standard\nparameters: {l: 2}\nlinks:\n  - joint: R\n    mass: asin(l)\n",
     "link 1 mass: 'asin(l)' is not a finite real value", 6, 11),
    ("large-at-values", "robotspec: 1\nconvention: standard\nparameters: {l: 1e30}\nlinks:\n  - joint: R\n    a: l**2\n",
     "is larger than 1e+50 in magnitude", 6, 8),
    # overflow: powers of powers, towers, huge literals; bounded without evaluating them
    ("power-tower", "robotspec: 1\nconvention: standard\nparameters: {l1: 2}\nlinks:\n  - joint: R\n"
     "    a: ((l1**64)**64)**64\n", "powers of powers make the exponent 4096; expected at most 64", 6, 9),
    ("power-of-product", GOOD_HEAD + "links:\n  - joint: R\n    a: ((l1*l2)**64)**64\n", "powers of powers", 6, 8),
    ("exp-tower", GOOD_HEAD + "links:\n  - joint: R\n    a: exp(exp(exp(100)))\n",
     "exp(exp(100)) is larger than 1e+50 in magnitude", 6, 8),
    ("exp-tower-symbolic", GOOD_HEAD + "links:\n  - joint: R\n    a: l1*exp(exp(exp(100)))\n", "larger than 1e+50", 6, 8),
    ("huge-float", GOOD_HEAD + "links:\n  - joint: R\n    a: 1e60*l1\n", "larger than 1e+50", 6, 8),
    ("huge-integer-power", GOOD_HEAD + "links:\n  - joint: R\n    a: (2**64)**64\n", "larger than 1e+50", 6, 8),
    # expansion: a power of a sum is bounded by the terms it expands to
    ("expansion", "robotspec: 1\nconvention: standard\nparameters: {a: null, b: null, c: null, d: null, e: null, f: null}\n"
     "links:\n  - joint: R\n    a: (a+b+c+d+e+f)**64\n", "expands to more than 24 terms", 6, 8),
    ("expansion-product", GOOD_HEAD + "links:\n  - joint: R\n    a: (l1 + l2)**8 * (l1 - l2)**8 * (l1 + m1)**8\n",
     "expands to more than 24 terms", 6, 8),
    ("expansion-bound", GOOD_HEAD + "links:\n  - joint: R\n    a: (l1 + l2)**24\n", "expands to more than 24 terms", 6, 8),
    ("nested-deep", GOOD_HEAD + "links:\n  - joint: R\n    a: " + "sin(" * 40 + "l1" + ")" * 40 + "\n",
     "nested more than 32 levels deep", 6, None),
    # the coordinates enter the DH rows smoothly: no division by them, roots, log, tan, asin, acos, atan2
    ("unsmooth-root", GOOD_HEAD + "links:\n  - joint: P\n    d: sqrt(q1)\n",
     "link 1 d: sqrt(q1) is not defined and smooth for every value of the coordinates", 6, 8),
    ("unsmooth-division", GOOD_HEAD + "coordinates: [q1, q2]\nlinks:\n  - {joint: R, theta: q1}\n"
     "  - {joint: R, theta: q2/(l1 - q1)}\n", "link 2 theta: 1/(l1 - q1) is not defined and smooth", 7, 23),
    ("unsmooth-acos", GOOD_HEAD + "links:\n  - joint: R\n    theta: acos(q1)\n", "acos(q1) is not defined", 6, 12),
    ("unsmooth-alpha", GOOD_HEAD + "coordinates: [q1]\nlinks:\n  - {joint: R, theta: q1, alpha: log(q1)}\n",
     "link 1 alpha: log(q1) is not defined", 6, 34),
    # unused coordinates
    ("unused-coordinate", GOOD_HEAD + "coordinates: [q1, q2, q3]\nlinks:\n  - joint: R\n    theta: q1\n",
     "coordinate 'q2' is declared but no link's a, alpha, d, theta, value or origin uses it", 4, 19),
    # names: ASCII identifiers only (Python folds \u2113 to l and \ufb01 to fi), quoted as written
    ("nfkc-parameter", "robotspec: 1\nconvention: standard\nparameters: {\ufb01: 1, fi: 2}\nlinks: [{joint: R}]\n",
     "parameter name '\ufb01' has the non-ASCII character '\ufb01' (U+FB01)", 3, 17),
    ("nfkc-expression", GOOD_HEAD + "links:\n  - joint: R\n    a: \u21131\n",
     "'\u21131' has the non-ASCII character '\u2113' (U+2113)", 6, 8),
    ("nfkc-coordinate", GOOD_HEAD + "coordinates: [\u03b8]\nlinks:\n  - {joint: R, theta: q1}\n",
     "coordinate '\u03b8' has the non-ASCII character", 4, 15),
    ("nfkc-variable", GOOD_HEAD + "links:\n  - {joint: R, variable: \u03b81}\n", "variable '\u03b81' has the non-ASCII", 5, 26),
    ("keyword-parameter", "robotspec: 1\nconvention: standard\nparameters: {lambda: 1}\nlinks: [{joint: R}]\n",
     "parameter name 'lambda' is a Python keyword", 3, 22),
    ("underscore-coordinate", GOOD_HEAD + "coordinates: [_x0]\nlinks:\n  - {joint: R, theta: _x0}\n",
     "coordinate '_x0' starts with '_'", 4, 15),
    # without coordinates, a joint's theta or d may use its own variable only
    ("other-variable", GOOD_HEAD + "links:\n  - joint: R\n  - joint: R\n    theta: q2 - q1\n",
     "link 2: theta depends on q1, another joint's variable; declare 'coordinates'", 7, 12),
    ("other-variable-prismatic", GOOD_HEAD + "links:\n  - joint: R\n  - joint: P\n    d: q2 + l1*q1\n",
     "link 2: d depends on q1, another joint's variable", 7, 8),
    # a spring's link lists the valid names like every other error
    ("spring-link-unknown", GOOD_HEAD + "links:\n  - {name: upper, joint: R}\n  - {name: fore, joint: R}\n"
     "springs:\n  - {link: lower, k: 1}\n", "spring 1: link 'lower' is not a link; expected one of upper, fore", 8, 12),
    # names the output uses for its own symbols
    ("abbreviation-name", "robotspec: 1\nconvention: standard\nparameters: {c1: 1}\nlinks: [{joint: R}]\n",
     "name 'c1' reads like the output's abbreviation c1 = cos(...)", 3, 18),
    ("velocity-name", "robotspec: 1\nconvention: standard\nparameters: {q1_ddot: 1}\nlinks: [{joint: R}]\n",
     "name 'q1_ddot' is the name of q1's acceleration in the equations of motion", 3, 23),
    ("velocity-variable", GOOD_HEAD + "links:\n  - {joint: R}\n  - {joint: R, variable: q1_dot}\n",
     "name 'q1_dot' is the name of q1's velocity", 6, 26),
    ("too-large", GOOD_HEAD + "links: [{joint: R}]\n" + "#" * 1_000_001 + "\n", "the spec is larger than 1,000,000 bytes", 1, 1),
]


@pytest.mark.parametrize("text, fragment, line, col", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_located(cli, write_spec, text, fragment, line, col):
    check_error(cli, write_spec(text), fragment, line, col)


def test_every_error_is_reported_in_one_pass(cli, write_spec):
    path = write_spec(GOOD_HEAD + "links:\n  - joint: R\n    a: l3\n    mass: -m1\n  - joint: Q\n")
    result = cli("validate", path)
    assert result.status == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 3, result.stderr
    assert [int(line.split(":")[1]) for line in lines] == sorted(int(line.split(":")[1]) for line in lines)


def test_commands_share_the_errors(cli, write_spec):
    path = write_spec(GOOD_HEAD + "links:\n  - joint: R\n    a: l3\n")
    for command in ("fk", "info", "validate"):
        result = cli(command, path)
        assert result.status == 2 and f"{path}:6:8: link 1 a: undeclared name 'l3'" in result.stderr


@pytest.mark.parametrize("text, fragment, line", [
    (GOOD_HEAD + "links:\n  - joint: R\n    alpha: 1.5707963\n", "within 1e-06 of pi/2; write pi/2", 6),
    (GOOD_HEAD + "links:\n  - joint: R\n    theta: q1 - 3.14159265\n", "within 1e-06 of -pi", 6),
    (GOOD_HEAD + "links:\n  - joint: R\n    inertia: {ixx: -1, iyy: 1, izz: 1}\n", "not positive semi-definite", 6),
    (GOOD_HEAD + "links:\n  - joint: R\n    inertia: {ixx: 0.1, iyy: 0.1, izz: 0.5}\n", "triangle inequality", 6),
    (GOOD_HEAD + "links:\n  - joint: R\n    limits: [-1, 1]\nconfigurations:\n  far: [2]\n",
     "configuration 'far': link 1 value 2 is outside its limits [-1, 1]", 8),
])
def test_warnings_keep_the_spec_loading(cli, write_spec, text, fragment, line):
    path = write_spec(text)
    result = cli("validate", path)
    assert result.status == 0, result
    assert ": ok" in result.stdout
    warning = next(w for w in result.stderr.splitlines() if fragment in w)
    assert warning.startswith(f"{path}:{line}:") and "warning:" in warning


def test_an_endless_file_is_read_boundedly(cli):
    result = cli("validate", "/dev/zero")
    assert result.status == 2 and "/dev/zero:1:1: the spec is larger than 1,000,000 bytes" in result.stderr


def test_missing_file(cli, tmp_path):
    result = cli("fk", tmp_path / "nope.yaml")
    assert result.status == 2 and "cannot read spec" in result.stderr


@pytest.mark.parametrize("expression", [
    "__import__('os').system('touch HACKED')",
    "().__class__.__bases__[0].__subclasses__()",
    "9**9**9",
    "(9**64)**64",
])
def test_hostile_spec_is_refused_without_running_anything(tmp_path, expression):
    """Through the real command in a subprocess: refused, nothing run, and no hang."""
    spec = tmp_path / "evil.yaml"
    spec.write_text(GOOD_HEAD + f'links:\n  - joint: R\n    a: "{expression}"\n')
    result = subprocess.run([sys.executable, "-m", "robotspec", "fk", str(spec)], cwd=tmp_path,
                            capture_output=True, text=True, timeout=120, env=_env())
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert f"{spec}:6:8:" in result.stderr
    assert not (tmp_path / "HACKED").exists()


def _env():
    import os
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def test_each_problem_is_reported_once(cli, write_spec):
    """A bad node gives one message, not one per reader that looks at it."""
    path = write_spec(GOOD_HEAD + "links:\n  - joint: R\n    name: [a]\n")
    result = cli("validate", path)
    assert result.status == 2
    assert result.stderr.strip().splitlines() == [f"{path}:6:11: 'link 1 name' is a list; expected text"]


SINGULAR_WHEN_SET = """\
robotspec: 1
convention: standard
coordinates: [q1, q2]
parameters: {l: 2, k: null}
links:
  - joint: R
    theta: q1
    a: 1/(k - 1)
  - joint: R
    theta: q2 + exp(l*q1)
"""


@pytest.mark.parametrize("args, message", [
    (("fk", "--set", "k=1"), "8:8: link 1 a: '1/(k - 1)' is not a finite real value with --set k=1: 1/(k - 1) divides by zero"),
    (("fk", "--set", "k=3", "--at", "100,0"), "10:12: link 2 theta: 'q2 + exp(l*q1)' is not a finite real value at "
     "--at 100,0 with --set k=3: exp(l*q1) is larger than 1e+50 in magnitude"),
    (("fk", "--set", "k=3", "--set", "l=3", "--at", "50,0"), "10:12: link 2 theta: 'q2 + exp(l*q1)' is not a finite "
     "real value at --at 50,0 with --set k=3 --set l=3"),
    (("jacobian", "--set", "k=3", "--at", "q1=100,q2=0"), "10:12: link 2 theta"),
    (("dynamics", "--set", "k=3", "--at", "100,0"), "10:12: link 2 theta"),
    (("singular", "--set", "k=1"), "8:8: link 1 a"),
    (("codegen", "--set", "k=1"), "8:8: link 1 a"),
])
def test_values_put_in_on_the_command_line_are_checked_at_the_expression(cli, write_spec, args, message):
    path = write_spec(SINGULAR_WHEN_SET)
    result = cli(args[0], path, *args[1:])
    assert result.status == 2, result
    assert "Traceback" not in result.stderr
    assert result.stderr.startswith(f"{path}:{message}"), result.stderr


@pytest.mark.parametrize("args, message", [
    (("dynamics", "--set", "k=3", "--at", "0,0", "--qd", "1/(l - 2),0"), "--qd q1: 1/(l - 2) divides by zero"),
    (("dynamics", "--set", "k=3", "--at", "0,0", "--qd", "0,0", "--qdd", "exp(exp(exp(100))),0"), "--qdd q1:"),
    (("fk", "--at", "q1=1e400,q2=0"), "--at q1:"),
    (("fk", "--set", "k=1e60"), "--set k:"),
    (("fk", "--set", "k=\u21131"), "--set k: '\u21131' has the non-ASCII character"),
    (("sweep", "--joint", "q2", "--from", "log(0)"), "--from:"),
    (("sweep", "--joint", "q2", "--set", "k=3", "--connect", "not a host"), "--connect 'not a host' is not a viewer address"),
    (("sweep", "--joint", "q2", "--set", "k=3", "--connect", "localhost:99999"), "--connect 'localhost:99999' is not a"),
    (("sweep", "--joint", "q2", "--set", "k=3", "--connect", "rerun+http://x:1/other"), "--connect 'rerun+http://x:1/other' is not"),
])
def test_bad_command_line_values_are_errors(cli, write_spec, tmp_path, args, message):
    path = write_spec(SINGULAR_WHEN_SET)
    result = cli(args[0], path, *args[1:], *(("-o", tmp_path / "x.rrd") if args[0] == "sweep" else ()))
    assert result.status == 2, result
    assert "Traceback" not in result.stderr
    assert f"robotspec: error: {message}" in result.stderr, result.stderr
    assert not (tmp_path / "x.rrd").exists()


def test_named_configurations_are_checked_at_load(cli, write_spec):
    path = write_spec(SINGULAR_WHEN_SET.replace("k: null", "k: 3") + "configurations:\n  bad: [100, 0]\n")
    result = cli("validate", path)
    assert result.status == 2, result
    assert result.stderr.startswith(f"{path}:10:12: link 2 theta: 'q2 + exp(l*q1)' is not a finite real value "
                                    "in configuration 'bad'"), result.stderr


def test_the_number_of_errors_is_bounded(cli, write_spec):
    """A spec with thousands of errors stops after MAX_ERRORS, each located; the last line says so."""
    from robotspec.spec.loader import MAX_ERRORS
    text = GOOD_HEAD + "links:\n" + "".join(f"  - {{joint: R, a: zz{i}}}\n" for i in range(2000))
    result = cli("validate", write_spec(text))
    assert result.status == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == MAX_ERRORS + 1 and lines[-1].endswith(f"stopping after {MAX_ERRORS} errors"), lines[-3:]
    assert all("undeclared name 'zz" in line for line in lines[:-1])


def test_a_long_chain_loads_and_a_cycle_is_found(cli, write_spec):
    """The parent check is linear: 3,000 links load; a cycle at the end of a long chain is still found."""
    chain = GOOD_HEAD + "links:\n" + "".join(f"  - {{name: l{i}, joint: R, a: 1}}\n" for i in range(3000))
    assert cli("validate", write_spec(chain)).status == 0
    cycle = chain.replace("{name: l0, joint: R,", "{name: l0, joint: R, parent: l2999,")
    result = cli("validate", write_spec(cycle, "cycle.yaml"))
    assert result.status == 2 and "link 1: parent chain makes a cycle through link 1" in result.stderr, result.stderr


def test_a_sweep_is_checked_over_its_range(cli, write_spec, tmp_path):
    """d = exp(q1) swept to q1 = 800 would be inf (NaN frames); bounded over the range, at the expression."""
    path = write_spec(GOOD_HEAD + "links:\n  - joint: P\n    d: exp(q1)\n    mass: m1\n  - {joint: R, a: l1}\n")
    out = tmp_path / "x.rrd"
    result = cli("sweep", path, "--joint", "q1", "--from", "0", "--to", "800", "--force", "-q", "-o", out)
    assert result.status == 2, result
    assert result.stderr.startswith(f"{path}:6:8: link 1 d: 'exp(q1)' can exceed 1e+50 in magnitude over the sweep "
                                    "(|q1| <= 800)"), result.stderr
    assert not out.exists()
    assert cli("sweep", path, "--joint", "q1", "--from", "0", "--to", "10", "--force", "-q", "-o", out).status == 0


def test_magnitude_bound_holds():
    """The interval bound is an upper bound of |expr| on the box (checked on a grid) and finite where it should be."""
    import itertools
    import math

    import sympy

    from robotspec.spec.expr import magnitude_bound, numeric_value, parse_expression
    q1, q2, l = (sympy.Symbol(n, real=True) for n in ("q1", "q2", "l"))
    names = {"q1": q1, "q2": q2, "l": l}
    for text in ("q1 + l*q2", "exp(q1)*sin(q2) - q1**3", "atan(q1*q2) + cos(q1 - q2)**2", "(q1 - 2*q2)**4 / 7"):
        expr = parse_expression(text, names)
        bound = magnitude_bound(expr, {q1: 3.0, q2: 2.0}, {l: 1.5})
        assert math.isfinite(bound)
        for a, b in itertools.product([-3, -1.2, 0, 0.7, 3], [-2, -0.4, 0, 1.1, 2]):
            assert abs(numeric_value(expr, {q1: a, q2: b, l: 1.5})) <= bound * (1 + 1e-12), (text, a, b)
    assert magnitude_bound(parse_expression("exp(exp(q1))", names), {q1: 10.0}) == math.inf


def test_the_expansion_bound_is_exact(cli, write_spec):
    """(l1 + l2)**23 has 24 terms and loads; **24 (25 terms) is refused above; the count is the multinomial one."""
    import sympy

    from robotspec.spec.expr import expanded_terms
    assert cli("validate", write_spec(GOOD_HEAD + "links:\n  - joint: R\n    a: (l1 + l2)**23\n")).status == 0
    a, b, c = sympy.symbols("a b c")
    for expr in ((a + b + c)**5, (a + b)**3 * (a - c)**2, (a + 2*b)**4 + c*(a + b)):
        assert expanded_terms(expr, 10**6) >= len(sympy.Add.make_args(sympy.expand(expr)))
    assert expanded_terms((a + b + c)**5, 10**6) == len(sympy.Add.make_args(sympy.expand((a + b + c)**5))) == 21
