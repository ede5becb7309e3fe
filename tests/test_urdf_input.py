"""Reading URDF: hostile files refused with located errors, merging, lumping, snapping, names, the CLI."""

from __future__ import annotations

import numpy as np
import pytest
import sympy

from robotspec.convert.dh import dh_document
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import loads_spec
from robotspec.spec.urdf import identifier, read_urdf, spec_document
from test_hostile import run_all
from urdf_support import HOSTILE, URDFS, PinocchioRobot

HOSTILE_CASES = {   # file: (line, what the message says)
    "billion_laughs.urdf": (2, "document type declaration (<!DOCTYPE>) is not allowed"),
    "external_entity.urdf": (2, "document type declaration (<!DOCTYPE>) is not allowed"),
    "external_dtd.urdf": (2, "document type declaration (<!DOCTYPE>) is not allowed"),
    "xacro.urdf": (3, "run xacro first"),
    "floating.urdf": (4, '<joint name="free_flyer">: floating joints are not supported'),
    "planar.urdf": (4, '<joint name="slide">: planar joints are not supported'),
    "zero_axis.urdf": (4, '<joint name="elbow_joint">: axis is zero'),
    "cycle.urdf": (7, '<joint name="j2">: link \'a\' already has a parent joint'),
    "not_xml.urdf": (3, "not well-formed XML: mismatched tag"),
    "binary.urdf": (1, "not well-formed XML"),
    "nan.urdf": (7, 'xyz="nan 0 0" is not finite'),
    "missing_link.urdf": (3, "child link 'ghost' is not a link"),
    "mimic_unknown.urdf": (4, "mimics 'nobody', which is not a joint"),
    "negative_mass.urdf": (4, "mass -1 is negative"),
    "not_robot.urdf": (1, "the root element is not <robot>"),
    "unknown_encoding.urdf": (1, "the XML declaration's encoding cannot be read (unknown encoding: x-nope-42)"),
    "forbidden_char.urdf": (3, "not well-formed XML: reference to invalid character number"),
    "second_axis.urdf": (6, '<axis>: appears twice in <joint name="j">; expected one <axis>'),
    "second_limit.urdf": (6, '<limit>: appears twice in <joint name="j">; expected one <limit>'),
    "second_mass.urdf": (5, "<mass>: appears twice in <inertial>; expected one <mass>"),
    "xacro_in_joint.urdf": (5, 'xacro markup <origin xyz="${l} 0 0"> in <joint name="j">, in a part robotspec reads'),
    "mimic_huge.urdf": (8, 'multiplier="1e60" is larger than 1e+50 in magnitude'),
    "axis_overflow.urdf": (6, 'xyz="1e200 1e200 0" has a number larger than 1e+50 in magnitude'),
    "deep_nesting.urdf": (4, "is nested more than 64 elements deep"),
    "long_attribute.urdf": (4, "attribute filename is 70,000 characters long; expected at most 65,536"),
}
LOADING_CASES = {   # hostile files that load: (name of the spec, a warning every command prints)
    "joint_names.urdf": ("names", "joint '-dash': coordinate named dash (a valid identifier)"),
    "joint_names_2.urdf": ("names", "joint '关节1': coordinate named q_1 (a valid identifier)"),
    "unicode_names.urdf": ("机器人🤖", "joint 'j🤖': coordinate named j_ (a valid identifier)"),
    "xacro_outside.urdf": ("commented", "xacro markup <xacro:box> and 3 more in parts robotspec does not read"),
    "huge_numbers.urdf": ("huge", "end effector: link 'b'"),
}


def test_every_hostile_file_has_a_case():
    assert sorted(p.name for p in HOSTILE.glob("*.urdf")) == sorted({**HOSTILE_CASES, **LOADING_CASES})


@pytest.mark.parametrize("name", sorted(HOSTILE_CASES))
def test_hostile_urdf_is_refused_with_file_line_and_element(name, cli):
    line, fragment = HOSTILE_CASES[name]
    path = HOSTILE / name
    for args in (("convert", path), ("convert", path, "--dh", "standard"), ("fk", path)):
        result = cli(*args)
        assert result.status == 2, result
        assert result.stderr.startswith(f"{path}:{line}:"), result
        assert fragment in result.stderr, result
        assert "Traceback" not in result.stderr and result.stdout == ""


def test_external_entities_are_never_resolved(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("TOP SECRET")
    text = f'<?xml version="1.0"?><!DOCTYPE r [<!ENTITY s SYSTEM "file://{secret}">]><robot name="&s;"/>'
    with pytest.raises(SpecError) as caught:
        read_urdf(text, "x.urdf")
    assert "TOP SECRET" not in str(caught.value)


def _robot(name):
    path = URDFS / name
    return read_urdf(path.read_bytes(), str(path))


def test_fixed_joints_merge_and_lump_the_inertials_exactly():
    """panda_link7 + link8 (massless) + panda_hand (0.73 kg at [-0.01, 0, 0.03], yawed -pi/4, 0.107 up):
    hand computation of the lumped mass, COM and inertia by the parallel-axis theorem."""
    document = spec_document(_robot("panda.urdf"), "panda_hand_tcp")
    text = document.text
    block = text[text.index('- name: "panda_link7"'):]
    spec_lines = block.splitlines()
    mass = float(next(l for l in spec_lines if l.strip().startswith("mass:")).split(":")[1])
    m7, mh = 0.735522, 0.73
    assert mass == pytest.approx(m7 + mh, abs=1e-12)
    c7 = np.array([0.010517, -0.004252, 0.061597])
    yaw = -np.pi / 4
    R = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
    ch = R @ np.array([-0.01, 0, 0.03]) + np.array([0, 0, 0.107])
    com = (m7 * c7 + mh * ch) / (m7 + mh)
    com_line = next(l for l in spec_lines if l.strip().startswith("com:"))
    written = np.array([float(v) for v in com_line.split("[")[1].rstrip("]").split(",")])
    assert np.allclose(written, com, atol=1e-15)
    I7 = np.array([[0.012516, -0.000428, -0.001196], [-0.000428, 0.010027, -0.000741],
                   [-0.001196, -0.000741, 0.004815]])
    Ih = R @ np.diag([0.001, 0.0025, 0.0017]) @ R.T
    def shift(m, d):
        return m * (d @ d * np.eye(3) - np.outer(d, d))
    expected = I7 + shift(m7, c7 - com) + Ih + shift(mh, ch - com)
    spec = loads_spec(dh_document(_robot("panda.urdf"), "modified", "panda_hand_tcp").text)
    assert float(spec.links[6].mass) == pytest.approx(m7 + mh)
    inertia_line = next(l for l in spec_lines if l.strip().startswith("inertia:"))
    entries = dict(part.split(": ") for part in inertia_line.split("{")[1].rstrip("}").split(", "))
    got = np.array([[entries["ixx"], entries["ixy"], entries["ixz"]], [entries["ixy"], entries["iyy"], entries["iyz"]],
                    [entries["ixz"], entries["iyz"], entries["izz"]]], dtype=float)
    assert np.allclose(got, expected, atol=1e-15)


def test_ur5_decimals_near_pi_over_2_become_exact_and_the_count_is_said():
    robot = _robot("ur5.urdf")
    joint = robot.joints["shoulder_lift_joint"]
    assert joint.rpy[1] == sympy.pi / 2          # written 1.57079632679
    assert robot.snapped == 5      # four rpy entries written +-1.57079632679 and one written -3.14159265359
    document = spec_document(robot)
    assert any("snapped 5 xyz/rpy decimals" in note for note in document.notes)
    assert any("leaf of the longest chain" in note and "'ee_link'" in note for note in document.notes)


def test_mimic_joint_is_a_dependent_coordinate():
    document = spec_document(_robot("panda.urdf"))
    assert "panda_finger_joint2" not in document.coordinates
    assert 'value: "panda_finger_joint1"' in document.text.split('- name: "panda_rightfinger"')[1]


def test_joint_names_become_identifiers_and_the_change_is_said():
    assert identifier("shoulder-pan joint", set()) == "shoulder_pan_joint"
    assert identifier("1st", set()) == "q_1st"
    assert identifier("sin", set()) == "sin_joint"
    assert identifier("a.b", {"a_b"}) == "a_b_2"
    text = (URDFS / "double_pendulum.urdf").read_text().replace('name="joint1"', 'name="joint-1"')
    document = spec_document(read_urdf(text, "p.urdf"))
    assert document.coordinates[0] == "joint_1"
    assert any("joint 'joint-1': coordinate named joint_1" in note for note in document.notes)


def test_skew_chain_with_a_prismatic_joint_as_dh_matches_pinocchio(tmp_path):
    """A chain with skew, parallel, collinear and intersecting axes and a prismatic joint, typed here."""
    joints = [("revolute", "0 0 0.3", "0.2 -0.4 0.9", "0 0 1"), ("revolute", "0.1 0.2 0", "0.7 0.1 -0.3", "1 0 0"),
              ("prismatic", "0 0.3 0.1", "0 0 0", "0 1 0"), ("revolute", "0.2 0 0", "0 0 0", "0 1 0"),
              ("revolute", "0 0 0", "1.5707963267948966 0 0", "0 0 1"),
              ("revolute", "0 0 0.1", "0 0 0", "0 0 1"),       # collinear with the last axis
              ("revolute", "0 0 0", "0 0 0", "1 0 0")]         # intersecting it
    parts = ['<robot name="skew">', '<link name="l0"/>']
    for i, (kind, xyz, rpy, axis) in enumerate(joints, 1):
        parts += [f'<link name="l{i}"><inertial><origin xyz="0.05 0.01 0.02" rpy="0.3 0.2 0.1"/><mass value="{i}"/>'
                  f'<inertia ixx="0.3" iyy="0.2" izz="0.25" ixy="0.01" ixz="0.02" iyz="0.03"/></inertial></link>',
                  f'<joint name="j{i}" type="{kind}"><parent link="l{i-1}"/><child link="l{i}"/>'
                  f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>'
                  '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>']
    parts.append("</robot>")
    path = tmp_path / "skew.urdf"
    path.write_text("\n".join(parts))
    robot = read_urdf(path.read_bytes(), str(path))
    oracle = PinocchioRobot(path)
    from robotspec.kinematics.forward import forward_kinematics
    for convention in ("standard", "modified"):
        spec = loads_spec(dh_document(robot, convention).text)
        q = np.random.default_rng(1).uniform(-1, 1, len(joints))
        frames, _, _, _ = oracle.compute({f"j{i}": v for i, v in enumerate(q, 1)})
        at = dict(zip(spec.coordinates, map(sympy.Float, q)))
        ee = np.array(forward_kinematics(spec, at).end_effector.evalf(), dtype=float)
        assert np.allclose(ee, frames[f"l{len(joints)}"], atol=1e-9)


def test_convert_writes_a_spec_and_a_urdf(cli, tmp_path):
    out = tmp_path / "ur5.yaml"
    result = cli("convert", URDFS / "ur5.urdf", "--dh", "standard", "-o", out)
    assert result.status == 0, result
    assert "note: end effector: link 'ee_link'" in result.stderr
    assert loads_spec(out.read_text()).n == 6
    back = tmp_path / "ur5.urdf"
    result = cli("convert", out, "-o", back)
    assert result.status == 0, result
    assert read_urdf(back.read_bytes(), str(back)).joints["shoulder_pan_joint"].kind == "revolute"


def test_convert_options_in_the_wrong_direction_are_refused(cli):
    assert "apply to reading a URDF" in cli("convert", "specs/ur5.yaml", "--dh", "standard").stderr
    assert "expected standard or modified" in cli("convert", URDFS / "ur5.urdf", "--dh", "craig").stderr
    result = cli("convert", URDFS / "ur5.urdf", "--tip", "nowhere", "--dh", "standard")
    assert result.status == 2 and "--tip 'nowhere' is not a link" in result.stderr


def test_convert_without_dh_writes_the_spec_every_command_reads(cli, tmp_path):
    out = tmp_path / "panda.yaml"
    result = cli("convert", URDFS / "panda.urdf", "-o", out)
    assert result.status == 0, result
    from robotspec.spec.loader import load_spec
    from robotspec.kinematics.forward import forward_kinematics
    written, direct = loads_spec(out.read_text()), load_spec(URDFS / "panda.urdf")
    at = {c: sympy.Float(0.1 * k) for k, c in enumerate(direct.coordinates)}
    a = np.array(forward_kinematics(written, at).end_effector.evalf(), dtype=float)
    b = np.array(forward_kinematics(direct, at).end_effector.evalf(), dtype=float)
    assert np.array_equal(a, b)
    result = cli("fk", URDFS / "double_pendulum.urdf", "--at", "0.1,0.2")
    assert result.status == 0 and "warning: snapped" in result.stderr


def test_names_cannot_inject_lines_into_the_written_yaml_or_urdf(cli, tmp_path):
    """Character references put newlines, quotes and '-->' into names; they stay inside their names."""
    evil = "x&#10;links: []&#10;# --&gt; &quot;'"
    text = (f'<robot name="{evil}"><link name="base{evil}"/><link name="arm{evil}"/>'
            f'<joint name="j{evil}" type="continuous"><parent link="base{evil}"/><child link="arm{evil}"/>'
            '<axis xyz="0 0 1"/><limit effort="1" velocity="2"/></joint></robot>')
    path = tmp_path / "evil.urdf"
    path.write_text(text)
    out = tmp_path / "evil.yaml"
    result = cli("convert", path, "-o", out)
    assert result.status == 0, result
    spec = loads_spec(out.read_text())
    assert spec.name == "x\nlinks: []\n# --> \"'" and spec.links[0].name.startswith("armx\n")
    assert all(line.startswith(("#", " ", "robotspec", "name", "source", "base_frame", "links", "tool", "end_effector"))
               for line in out.read_text().splitlines())
    back = tmp_path / "back.urdf"
    assert cli("convert", out, "-o", back).status == 0
    written = back.read_text()
    assert written.count("-->") == written.count("<!--")
    assert read_urdf(written, str(back)).name == spec.name


def test_what_the_spec_loader_finds_is_reported_at_the_urdf_element():
    """A non-physical inertia (principal moments 1, 1, 5 break the triangle inequality): the loader's
    warning names the URDF file, the <link> element's line and the element."""
    from robotspec.spec.urdf import loads_urdf
    text = ('<robot name="r">\n<link name="a"/>\n<link name="b">\n  <inertial><mass value="1"/>'
            '<inertia ixx="1" iyy="1" izz="5"/></inertial>\n</link>\n'
            '<joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>\n</robot>\n')
    spec = loads_urdf(text, "bad.urdf")
    warning = next(w for w in spec.warnings if "triangle inequality" in w.message)
    assert (warning.path, warning.line) == ("bad.urdf", 3) and warning.message.startswith('<link name="b">: ')


@pytest.fixture(scope="module")
def corpus_reports(tmp_path_factory):
    """The hostile corpus's driver (tests/test_hostile.py: every command, in one subprocess with a timeout)
    on every hostile URDF and on a valid one."""
    tmp = tmp_path_factory.mktemp("urdf-corpus")
    paths = [HOSTILE / name for name in sorted(HOSTILE_CASES)] + [URDFS / "double_pendulum.urdf"]
    return tmp, run_all(paths, tmp)


@pytest.mark.parametrize("name", sorted({**HOSTILE_CASES, **LOADING_CASES}) + ["double_pendulum.urdf"])
def test_every_command_refuses_or_answers_on_urdf(name, corpus_reports, tmp_path):
    """Exit 0 or 2, no traceback; a hostile URDF refused by every command at its line, or read (each in a
    driver of its own: every command runs) with the warning it deserves."""
    path = HOSTILE / name if name in HOSTILE_CASES or name in LOADING_CASES else URDFS / name
    report = run_all([path], tmp_path)[str(path)] if name in LOADING_CASES else corpus_reports[1][str(path)]
    assert report["loads"] == (name not in HOSTILE_CASES)
    for result in report["results"]:
        assert result["status"] in (0, 2) and "Traceback" not in result["stderr"], (result["command"], result["stderr"])
        if name in HOSTILE_CASES:
            line, fragment = HOSTILE_CASES[name]
            assert result["stderr"].startswith(f"{path}:{line}:") and fragment in result["stderr"], result
        if name in LOADING_CASES:
            assert LOADING_CASES[name][1] in result["stderr"], result
    if name in LOADING_CASES:
        validate = next(r for r in report["results"] if r["command"] == ["validate"])
        assert validate["status"] == 0 and f"ok ({LOADING_CASES[name][0]}:" in validate["stdout"], validate


def _two_joints(tmp_path, limit1, limit2):
    text = ('<robot name="rates">\n<link name="l0"/>\n<link name="l1"/>\n<link name="l2"/>\n'
            '<joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/>\n'
            f'{limit1}</joint>\n'
            '<joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>\n'
            f'{limit2}</joint>\n</robot>\n')
    path = tmp_path / "rates.urdf"
    path.write_text(text)
    return path


def test_velocity_and_effort_limits_are_kept_both_ways(cli, tmp_path):
    """<limit velocity effort> becomes velocity_limit / effort_limit (continuous joints too), a 0 is
    read as not given, and convert writes the numbers back into <limit>."""
    path = _two_joints(tmp_path, '<limit lower="-2" upper="1.5" effort="150" velocity="3.15"/>',
                       '<limit effort="0" velocity="2.5"/>')
    out = tmp_path / "rates.yaml"
    assert cli("convert", path, "-o", out).status == 0
    spec = loads_spec(out.read_text())
    first, second = spec.links
    assert (float(first.velocity_limit), float(first.effort_limit)) == (3.15, 150.0)
    assert float(second.velocity_limit) == 2.5 and second.effort_limit is None and second.limits is None
    info = cli("info", out, "--format", "json")
    import json
    links = json.loads(info.stdout)["links"]
    assert [(link["velocity_limit"], link["effort_limit"]) for link in links] == [(3.15, 150), (2.5, None)]
    back = tmp_path / "back.urdf"
    assert cli("convert", out, "-o", back).status == 0
    written = back.read_text()
    assert '<limit lower="-2" upper="1.5" effort="150" velocity="3.15"/>' in written
    assert '<limit effort="0" velocity="2.5"/>' in written
    again = read_urdf(back.read_bytes(), str(back)).joints
    assert (again["j1"].velocity, again["j1"].effort, again["j2"].velocity, again["j2"].effort) == (3.15, 150, 2.5, None)


def test_negative_velocity_or_effort_is_a_located_error(cli, tmp_path):
    path = _two_joints(tmp_path, '<limit lower="-2" upper="2" effort="-1" velocity="1"/>', "")
    result = cli("fk", path)
    assert result.status == 2 and result.stderr.startswith(f"{path}:6:"), result   # the <limit> line
    assert 'in <joint name="j1">: effort -1 is negative; expected a bound >= 0' in result.stderr


@pytest.mark.parametrize("key", ["velocity_limit", "effort_limit"])
def test_spec_rate_limits_must_be_finite_and_not_negative(key):
    text = f"robotspec: 1\nname: r\nconvention: standard\nlinks:\n  - joint: R\n    {key}: -3\n"
    with pytest.raises(SpecError) as caught:
        loads_spec(text)
    assert f"{key} is -3; expected a finite bound >= 0" in str(caught.value) and ":6:" in str(caught.value)
    assert loads_spec(text.replace("-3", "2*pi")).links[0].__getattribute__(key) == 2 * sympy.pi


def test_a_velocity_limit_set_negative_is_refused_when_writing(cli, tmp_path):
    spec = tmp_path / "vl.yaml"
    spec.write_text("robotspec: 1\nname: vl\nparameters: {pp: null}\nlinks:\n"
                    "  - {name: a, joint: revolute, origin: {xyz: [0, 0, 0.1]}, axis: [0, 0, 1], velocity_limit: pp,"
                    " limits: [-1, 1]}\n")
    refused = cli("convert", spec, "--set", "pp=-5", "-o", tmp_path / "vl.urdf")
    assert refused.status == 2 and "velocity_limit is -5" in refused.stderr and not (tmp_path / "vl.urdf").exists()
    assert cli("convert", spec, "--set", "pp=2", "-o", tmp_path / "vl.urdf").status == 0
    assert 'velocity="2"' in (tmp_path / "vl.urdf").read_text()
