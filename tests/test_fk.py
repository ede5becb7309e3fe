"""Forward kinematics against hand derivations (the seed) and an independent numpy DH product."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
import sympy

from conftest import ALL_SPECS, ROOT, SPECS
from reference import fkine, fkine_all
from robotspec import forward_kinematics, load_spec
from robotspec.spec.configuration import parse_vector
from robotspec.spec.expr import parse_expression
from jacobian_support import reference_robot

RNG = np.random.default_rng(20261214)


def symbols(spec, *names):
    return [spec.symbol(name) for name in names]


def test_seed_q5_cartesian_ppp():
    """The seed's Q5: H_0^3 and P_0 = (d2, -d3, d1 + l0), derived by hand there."""
    spec = load_spec(SPECS / "cartesian-ppp.yaml")
    d1, d2, d3, l0 = symbols(spec, "d1", "d2", "d3", "l0")
    fk = forward_kinematics(spec)
    expected = sympy.Matrix([[0, -1, 0, d2], [0, 0, -1, -d3], [1, 0, 0, d1 + l0], [0, 0, 0, 1]])
    assert fk.end_effector == expected
    assert list(fk.position) == [d2, -d3, d1 + l0]
    # The seed's printed H_0^1 is garbled (a zero row); Spong's A_1 with theta = alpha = pi/2:
    assert fk.transforms[0] == sympy.Matrix([[0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, d1 + l0], [0, 0, 0, 1]])


def test_scara_conventions_agree_on_position_not_orientation(cli):
    """Seed Q4: alpha2 = 180 deg vs a negative prismatic d give the same point, other axes."""
    alpha = load_spec(SPECS / "scara-alpha.yaml")
    negative = load_spec(SPECS / "scara-negative-d.yaml")
    assert alpha.coordinate_names == negative.coordinate_names
    fk_a, fk_n = forward_kinematics(alpha), forward_kinematics(negative)
    rename = {negative.symbol(p.name): alpha.symbol(p.name) for p in negative.parameters if alpha.symbol(p.name)}
    rename.update(zip(negative.coordinates, alpha.coordinates))
    position_n = fk_n.position.xreplace(rename)
    assert sympy.simplify(fk_a.position - position_n) == sympy.zeros(3, 1)
    assert sympy.simplify(fk_a.rotation - fk_n.rotation.xreplace(rename)) != sympy.zeros(3, 3)


def numeric_values(spec):
    """The spec's parameter values, with a random length for each symbolic parameter."""
    return {p.name: p.value if p.value is not None else sympy.Float(RNG.uniform(0.1, 1.0))
            for p in spec.parameters}


def _numeric_fk(spec, q, overrides):
    values = {**spec.parameter_values(overrides), **dict(zip(spec.coordinates, [sympy.Float(x, 30) for x in q]))}
    fk = forward_kinematics(spec, values)
    frames = [np.array(frame.evalf(), dtype=float) for frame in fk.frames]
    return frames, np.array(fk.end_effector.evalf(), dtype=float)


@pytest.mark.parametrize("name", ["puma560", "stanford", "panda", "ur5", "seed-q6-arm", "scara-alpha"])
def test_numeric_fk_matches_plain_numpy_dh_product(name):
    spec = load_spec(SPECS / f"{name}.yaml")
    overrides = numeric_values(spec)
    robot = reference_robot(spec, overrides)
    values = spec.parameter_values(overrides)
    configurations = [RNG.uniform(-np.pi, np.pi, spec.n) for _ in range(4)]
    configurations += [np.array([float(v.subs(values)) for v in c]) for c in spec.configurations.values()]
    for q in configurations:
        frames, end = _numeric_fk(spec, q, overrides)
        for mine, theirs in zip(frames, fkine_all(robot, q)):
            np.testing.assert_allclose(mine, theirs, atol=1e-12, rtol=0)
        np.testing.assert_allclose(end, fkine(robot, q), atol=1e-12, rtol=0)


def test_symbolic_fk_equals_numeric_substitution():
    """The compact symbolic product, evaluated, equals the product of evaluated links."""
    spec = load_spec(SPECS / "puma560.yaml")
    fk = forward_kinematics(spec)
    q = RNG.uniform(-np.pi, np.pi, spec.n)
    values = {**spec.parameter_values(), **dict(zip(spec.coordinates, q))}
    symbolic = np.array(fk.end_effector.subs(values).evalf(), dtype=float)
    np.testing.assert_allclose(symbolic, fkine(reference_robot(spec), q), atol=1e-12)


def test_compact_form_recombines_parallel_axes():
    spec = load_spec(SPECS / "planar-3r.yaml")
    q1, q2, q3 = spec.coordinates
    fk = forward_kinematics(spec)
    assert fk.rotation[0, 0] == sympy.cos(q1 + q2 + q3)
    assert fk.position[0].has(sympy.cos(q1 + q2 + q3)) and not fk.position[0].has(sympy.cos(q3))


def test_puma_wrist_position_is_textbook():
    """Spong / Craig's PUMA: p_x = c1 (a2 c2 + a3 c23 - d4 s23) + d3 s1 (up to Corke's signs)."""
    spec = load_spec(SPECS / "puma560.yaml")
    q1, q2, q3 = spec.coordinates[:3]
    a2, a3, d3, d4 = symbols(spec, "a2", "a3", "d3", "d4")
    fk = forward_kinematics(spec)
    c1, s1, c2, c23, s23 = sympy.cos(q1), sympy.sin(q1), sympy.cos(q2), sympy.cos(q2 + q3), sympy.sin(q2 + q3)
    wrist = fk.frames[3][:3, 3]
    assert sympy.expand(wrist[0] - (c1 * (a2 * c2 + a3 * c23 - d4 * s23) + d3 * s1)) == 0


def test_base_and_tool_transforms(write_spec):
    path = write_spec("""
        robotspec: 1
        convention: standard
        parameters: {l1: 2}
        base: {xyz: [1, 0, 0], rpy: [0, 0, pi/2]}
        tool: {xyz: [0, 0, 0.5]}
        links:
          - {joint: R, a: l1}
    """)
    spec = load_spec(path)
    fk = forward_kinematics(spec, {spec.coordinates[0]: 0, **spec.parameter_values()})
    assert [float(x) for x in fk.position] == [1.0, 2.0, 0.5]


def test_tree_frames_follow_parents(write_spec):
    path = write_spec("""
        robotspec: 1
        convention: standard
        coordinates: [q1, q2]
        links:
          - {name: a, joint: R, theta: q1, a: 1}
          - {name: b, joint: R, theta: q2, a: 1, parent: base}
          - {name: c, joint: R, theta: q1 - q2, a: 1, parent: b}
    """)
    spec = load_spec(path)
    q1, q2 = spec.coordinates
    fk = forward_kinematics(spec)
    assert list(fk.frames[2][:2, 3]) == [sympy.cos(q1) + sympy.cos(q2), sympy.sin(q1) + sympy.sin(q2)]


@pytest.mark.parametrize("path", ALL_SPECS, ids=[p.stem for p in ALL_SPECS])
def test_fk_runs_on_every_spec_in_every_format(cli, path):
    for fmt in ("text", "latex", "markdown", "json"):
        result = cli("fk", path, "--format", fmt)
        assert result.status == 0, result
        assert result.stdout.strip()
    document = json.loads(cli("fk", path, "--format", "json").stdout)
    assert document["command"] == "fk" and len(document["transforms"]) == len(document["frames"])
    assert len(document["end_effector"]["position"]) == 3


def test_json_schema_and_values_at_configuration(cli):
    result = cli("fk", SPECS / "puma560.yaml", "--at", "qz", "--format", "json")
    document = json.loads(result.stdout)
    assert document["robotspec"] == 1 and document["robot"] == "puma560"
    assert document["convention"] == "standard"
    assert document["at"] == {f"q{i}": 0 for i in range(1, 7)}
    assert [t["name"] for t in document["transforms"]] == [f"H_{i}^{i + 1}" for i in range(6)]
    assert document["transforms"][0]["parent"] == "base"
    np.testing.assert_allclose(document["end_effector"]["position"], [0.4521, -0.15005, 0.4318], atol=1e-9)


def test_json_strings_parse_back_with_the_safe_parser(cli):
    document = json.loads(cli("fk", SPECS / "stanford.yaml", "--format", "json").stdout)
    spec = load_spec(SPECS / "stanford.yaml")
    names = {c.name: c for c in spec.coordinates} | {p.name: p.symbol for p in spec.parameters}
    fk = forward_kinematics(spec)
    for entry, expected in zip(sum(document["end_effector"]["matrix"], []), fk.end_effector):
        parsed = parse_expression(entry, names) if isinstance(entry, str) else entry
        assert sympy.expand(parsed - expected) == 0


@pytest.mark.parametrize("text", ["q1=0.3,q2=pi/4", "0.3, pi/4", "q2=45*deg, q1=0.3"])
def test_configuration_forms(text):
    spec = load_spec(SPECS / "planar-2r.yaml")
    q1, q2 = spec.coordinates
    assert parse_vector(spec, text) == {q1: sympy.Float(0.3), q2: sympy.pi / 4}


def test_set_overrides_a_parameter(cli):
    result = cli("fk", SPECS / "planar-2r.yaml", "--at", "0,pi/2", "--set", "l1=2", "--set", "l2=1/2",
                 "--format", "json")
    document = json.loads(result.stdout)
    assert document["end_effector"]["position"] == [2, 0.5, 0]
    assert document["set"] == {"l1": 2, "l2": 0.5}
    symbolic = json.loads(cli("fk", SPECS / "planar-2r.yaml", "--at", "0,0", "--format", "json").stdout)
    assert symbolic["end_effector"]["position"][0] == "l1 + l2"


@pytest.mark.parametrize("args, fragment", [
    (["--at", "q1=0"], "no value for q2"),
    (["--at", "q9=0,q1=0"], "'q9' is not a coordinate"),
    (["--at", "1,2,3"], "has 3 values; expected 2"),
    (["--set", "bogus=1"], "'bogus' is not a parameter"),
    (["--set", "l1"], "expected NAME=VALUE"),
    (["--at", "open(1),0"], "calling 'open' is not allowed"),
    (["--format", "html"], "--format 'html' is not known"),
    (["--at", "q1=1,q2=2,q2=3"], "--at: q2 is given twice"),
    (["--at", "q1=1,q1=2"], "--at: q1 is given twice"),
    (["--at", "nonsense"], "'nonsense' is not a named configuration (the spec has: home, up, elbow_up, folded)"),
    (["--set", "l1=1", "--set", "l1=2"], "--set: l1 is given twice"),
    (["--at", "asin(2),0"], "'asin(2)' is not a finite real value"),
])
def test_bad_options_are_clear(cli, args, fragment):
    result = cli("fk", SPECS / "planar-2r.yaml", *args)
    assert result.status == 2 and fragment in result.stderr and "Traceback" not in result.stderr


def test_output_file(cli, tmp_path):
    target = tmp_path / "fk.json"
    result = cli("fk", SPECS / "planar-2r.yaml", "--format", "json", "-o", target)
    assert result.status == 0 and result.stdout == ""
    assert json.loads(target.read_text())["command"] == "fk"


def test_text_abbreviations_and_legend(cli):
    out = cli("fk", SPECS / "puma560.yaml").stdout
    assert "c23" in out and "s23 = sin(q2 + q3)" in out and "c1 = cos(q1)" in out
    plain = cli("fk", SPECS / "puma560.yaml", "--no-abbreviate").stdout
    assert "cos(q2 + q3)" in plain and "legend" not in plain


def test_info_and_validate(cli):
    info = cli("info", SPECS / "puma560.yaml")
    assert info.status == 0 and "alpha_i" in info.stdout and "pi/2" in info.stdout
    assert cli("validate", SPECS / "puma560.yaml").status == 0
    assert json.loads(cli("info", SPECS / "panda.yaml", "--format", "json").stdout)["convention"] == "modified"


def test_python_dash_m_and_hash_seed_determinism():
    """Byte-identical JSON across runs and PYTHONHASHSEED values, through `python -m robotspec`."""
    outputs = set()
    for seed in ("0", "1", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
        result = subprocess.run(
            [sys.executable, "-m", "robotspec", "fk", str(SPECS / "five-bar.yaml"), "--format", "json"],
            capture_output=True, text=True, env=env, timeout=120)
        assert result.returncode == 0, result.stderr
        outputs.add(result.stdout)
    assert len(outputs) == 1


def test_unknown_configuration_name_on_a_one_joint_robot(cli, write_spec):
    path = write_spec("robotspec: 1\nconvention: standard\nlinks:\n  - {joint: P}\n")
    result = cli("fk", path, "--at", "home")
    assert result.status == 2 and "--at: 'home' is not a named configuration (the spec has: none)" in result.stderr
    assert cli("fk", path, "--at", "pi").status == 0
