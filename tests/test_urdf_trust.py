"""URDF input as it comes, through real processes: Unicode names, encodings, limits, renamed joints,
huge angles, xacro in comments, --tip and --ignore-mimic on every command, convert's -o.

The Unicode tests run ``python -m robotspec`` with PYTHONIOENCODING unset and set to ``ascii``: an
in-process run writes to a StringIO, which never encodes, and cannot see a character that the real
stdout cannot write.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import site
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from robotspec.spec.errors import SpecError
from robotspec.spec.loader import load_spec
from robotspec.spec.urdf import load_urdf, read_urdf
from urdf_support import HOSTILE, URDFS

ENCODINGS = [None, "ascii"]
INERTIAL = '<inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>'


def robotspec(*args, encoding=None, cwd=None) -> subprocess.CompletedProcess:
    """``python -m robotspec ARGS`` in a fresh process, stdout's encoding from PYTHONIOENCODING (unset: UTF-8)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONIOENCODING"}
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    if encoding is not None:
        env["PYTHONIOENCODING"] = encoding
    done = subprocess.run([sys.executable, "-m", "robotspec", *map(str, args)], env=env, cwd=cwd,
                          capture_output=True, timeout=120)
    assert b"Traceback" not in done.stderr, done.stderr.decode("utf-8", "replace")
    assert done.returncode in (0, 2), done
    return done


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_unicode_names_survive_urdf_to_spec_to_urdf(encoding, tmp_path):
    """Names with CJK and emoji (beyond U+FFFF): the spec written keeps them as characters (no surrogate
    pairs), reads back with the same names, and its URDF too; info writes them (as escapes where
    stdout is ASCII)."""
    source = HOSTILE / "unicode_names.urdf"
    spec_path, back = tmp_path / "robot.yaml", tmp_path / "back.urdf"
    assert robotspec("convert", source, "-o", spec_path, encoding=encoding).returncode == 0
    assert "机器人🤖" in spec_path.read_text(encoding="utf-8") and "\\ud83e" not in spec_path.read_text(encoding="utf-8")
    spec = load_spec(spec_path)
    assert spec.name == "机器人🤖" and [link.name for link in spec.links] == ["arm😀", "手"]
    assert robotspec("convert", spec_path, "-o", back, encoding=encoding).returncode == 0
    assert read_urdf(back.read_bytes(), str(back)).name == "机器人🤖"
    info = robotspec("info", source, encoding=encoding)
    assert info.returncode == 0
    expected = "robot: 机器人🤖" if encoding is None else "robot: \\u673a\\u5668\\u4eba\\U0001f916"
    assert info.stdout.decode("ascii" if encoding else "utf-8").startswith(expected)


@pytest.mark.parametrize("encoding", ENCODINGS)
def test_a_lone_surrogate_in_a_spec_is_a_located_error_and_a_pair_is_its_character(encoding, tmp_path):
    lone, pair = tmp_path / "lone.yaml", tmp_path / "pair.yaml"
    body = 'convention: standard\nlinks:\n  - {joint: R, a: 1}\n'
    lone.write_text('robotspec: 1\nname: "r\\ud800"\n' + body)
    pair.write_text('robotspec: 1\nname: "r\\ud83e\\udd16"\n' + body)
    refused = robotspec("validate", lone, encoding=encoding)
    assert refused.returncode == 2
    assert refused.stderr.decode().startswith(f"{lone}:2:7: the escape \\ud800 is half of a UTF-16 surrogate pair")
    assert load_spec(pair).name == "r🤖"
    assert robotspec("info", pair, encoding=encoding).returncode == 0


@pytest.mark.parametrize("encoding", ENCODINGS)
@pytest.mark.parametrize("name, args, place", [
    ("unknown_encoding.urdf", ("fk",), "1:31"),
    ("mimic_huge.urdf", ("convert", "--dh", "standard"), "8:5"),
    ("axis_overflow.urdf", ("convert", "--dh", "standard"), "6:73"),
])
def test_refusals_are_located_in_a_real_process(name, args, place, encoding):
    """Before: LookupError (an unknown encoding), an uncaught ExpressionError (a mimic multiplier of
    1e60) and a ValueError (an axis of 1e200) from convert --dh."""
    path = HOSTILE / name
    done = robotspec(args[0], path, *args[1:], encoding=encoding)
    assert done.returncode == 2 and done.stderr.decode().startswith(f"{path}:{place}: "), done


def test_a_mimic_chain_multiplying_past_the_bound_is_located_by_convert_dh(cli, tmp_path):
    links = "".join(f'<link name="{n}">{INERTIAL}</link>' for n in "abc")
    joints = ('<joint name="j" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>'
              '<joint name="k" type="revolute"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/>'
              '<axis xyz="0 0 1"/><mimic joint="j" multiplier="1e30"/></joint>'
              '<joint name="m" type="revolute"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/>'
              '<axis xyz="0 0 1"/><mimic joint="k" multiplier="1e30"/></joint>')
    path = tmp_path / "chain.urdf"
    path.write_text(f'<robot name="r"><link name="base"/>{links}{joints}</robot>')
    for args in (("convert", path, "--dh", "standard"), ("convert", path), ("fk", path)):
        result = cli(*args)
        assert result.status == 2 and result.stderr.startswith(f"{path}:1:") and '<joint name="m">' in result.stderr, \
            result


def test_huge_angles_are_reduced_exactly_not_snapped(cli):
    """rpy 1e20 (roll of joint j) and 1e15 (pitch of joint k): the tip's rotation at q = 0 is
    Rx(1e20) Ry(1e15), computed here by libm's exactly reduced cos and sin. Before, both were taken
    for multiples of pi/2 (k pi/2 rounded in doubles) and the frame was wrong."""
    result = cli("fk", HOSTILE / "huge_numbers.urdf", "--at", "0,0", "-f", "json")
    assert result.status == 0, result
    rotation = np.array(json.loads(result.stdout)["end_effector"]["rotation"], dtype=float)
    a, b = 1e20, 1e15
    rx = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    ry = np.array([[math.cos(b), 0, math.sin(b)], [0, 1, 0], [-math.sin(b), 0, math.cos(b)]])
    assert np.allclose(rotation, rx @ ry, atol=1e-9)


def test_joint_names_that_are_not_identifiers_are_renamed_and_info_says_how(cli):
    """Python keywords, a leading _ or -, the output's c1 and q1_dot, accented and CJK names."""
    expected = {"joint_names.urdf": ["lambda_joint", "None_joint", "under", "dash"],
                "joint_names_2.urdf": ["c1_joint", "q1_dot_joint", "e", "q_1"]}
    originals = {"joint_names.urdf": ["lambda", "None", "_under", "-dash"],
                 "joint_names_2.urdf": ["c1", "q1_dot", "é", "关节1"]}
    for name, coordinates in expected.items():
        spec = load_urdf(HOSTILE / name)
        assert list(spec.coordinate_names) == coordinates
        info = cli("info", HOSTILE / name)
        assert info.status == 0
        section = info.stdout.split("read from URDF\n")[1].split("\n\n")[0]
        for original, renamed in zip(originals[name], coordinates):
            assert f"joint '{original}': coordinate named {renamed} (a valid identifier)" in section


def test_urdf_limits_are_the_urdfs_not_the_intermediate_specs(tmp_path):
    """400 links with 3,000-character names make a spec text over the YAML bound of 1,000,000 bytes; the
    URDF (within its own bounds) loads."""
    names = [f"link_{k:03d}_" + "x" * 2992 for k in range(401)]
    parts = [f'<link name="{names[0]}"/>']
    for k in range(1, 401):
        parts.append(f'<link name="{names[k]}">{INERTIAL}</link>')
        parts.append(f'<joint name="j{k}" type="revolute"><parent link="{names[k - 1]}"/><child link="{names[k]}"/>'
                     '<origin xyz="0.1 0 0"/><axis xyz="0 0 1"/></joint>')
    path = tmp_path / "long.urdf"
    path.write_text('<robot name="long">' + "".join(parts) + "</robot>")
    from robotspec.spec.urdf import spec_document
    from robotspec.spec.loader import MAX_SPEC_BYTES
    assert len(spec_document(read_urdf(path.read_bytes(), str(path))).text.encode()) > MAX_SPEC_BYTES
    assert load_urdf(path).n == 400


@pytest.mark.parametrize("bound, text, message", [
    ("MAX_ELEMENTS", '<robot name="r"><link name="a"><visual>' + "<g/>" * 20 + "</visual></link></robot>",
     "more than 10 elements"),
    ("MAX_BYTES", '<robot name="r"><link name="a"/>' + " " * 50 + "</robot>", "larger than 10 bytes"),
])
def test_the_element_count_and_byte_bounds_are_located(bound, text, message, monkeypatch):
    from robotspec.spec import urdf_xml
    monkeypatch.setattr(urdf_xml, bound, 10)
    monkeypatch.setattr(urdf_xml, "CHUNK", 8)
    with pytest.raises(SpecError) as caught:
        read_urdf(text, "x.urdf")
    assert caught.value.diagnostics[0].path == "x.urdf" and message in str(caught.value)


def test_convert_locates_what_the_loader_finds_in_the_urdf(cli, tmp_path):
    """A one-line URDF whose lumped inertia passes the number bound (1e40 kg welded 1e30 m away): the
    error is at the URDF's line 1 and its <link> (before: line 14 of the intermediate YAML)."""
    path = tmp_path / "lumped.urdf"
    path.write_text('<robot name="r"><link name="base"/><link name="a"><inertial><mass value="1"/>'
                    '<inertia ixx="1" iyy="1" izz="1"/></inertial></link><link name="w"><inertial>'
                    '<origin xyz="1e30 0 0"/><mass value="1e40"/><inertia ixx="1" iyy="1" izz="1"/></inertial></link>'
                    '<joint name="j" type="continuous"><parent link="base"/><child link="a"/></joint>'
                    '<joint name="f" type="fixed"><parent link="a"/><child link="w"/></joint></robot>')
    result = cli("convert", path)
    assert result.status == 2 and result.stderr.startswith(f'{path}:1:36: <link name="a">: link 1 inertia'), result


def _erd_robots() -> pathlib.Path | None:
    for folder in site.getsitepackages():
        robots = pathlib.Path(folder) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
        if robots.is_dir():
            return robots
    return None


@pytest.mark.skipif(_erd_robots() is None, reason="example-robot-data is not installed")
def test_example_robot_data_urdfs_with_xacro_in_comments_are_read():
    """Every URDF of example-robot-data parses and validates but two: alex_psyonic_hands (a mimic of a
    joint it does not have) and ur3.urdf (no link). Eighteen were refused for ${...} or <xacro: in comments."""
    refused = {}
    for path in sorted(_erd_robots().glob("**/*.urdf")):
        try:
            read_urdf(path.read_bytes(), str(path))
        except SpecError as exc:
            refused[path.name] = str(exc)
    assert sorted(refused) == ["alex_psyonic_hands.urdf", "ur3.urdf"], refused
    assert "mimics 'index_q1', which is not a joint" in refused["alex_psyonic_hands.urdf"]
    assert "--ignore-mimic" in refused["alex_psyonic_hands.urdf"]


def test_every_command_that_reads_a_spec_takes_tip_and_ignore_mimic():
    import typer.main
    from robotspec.cli import app
    group = typer.main.get_command(app)
    readers = [name for name, command in group.commands.items()
               if any(param.name == "spec" for param in command.params)]
    assert {"fk", "ik", "dynamics", "jacobian", "singular", "sweep", "codegen", "regressor", "excite", "identify",
            "info", "validate", "derive", "check"} <= set(readers)
    for name in readers:
        options = {opt for param in group.commands[name].params for opt in param.opts}
        assert {"--tip", "--ignore-mimic"} <= options, name
    assert {"--tip", "--ignore-mimic"} <= {opt for param in group.commands["convert"].params for opt in param.opts}


def test_tip_chooses_the_end_effector_and_the_pandas_default_is_its_hand(cli):
    panda = URDFS / "panda.urdf"
    default = json.loads(cli("info", panda, "-f", "json").stdout)
    assert default["end_effector"] == "panda_link7"       # the body panda_hand_tcp is welded to
    assert any("link 'panda_hand_tcp'" in note and "mimic-coupled joints panda_finger_joint1, panda_finger_joint2"
               in note for note in default["conversion"])
    chosen = json.loads(cli("info", panda, "--tip", "panda_link4", "-f", "json").stdout)
    assert chosen["end_effector"] == "panda_link4" and not any("end effector" in n for n in chosen["conversion"])
    fk = cli("fk", panda, "--tip", "panda_link4", "--at", ",".join(["0"] * 8), "-f", "json")
    assert fk.status == 0 and json.loads(fk.stdout)["end_effector"]["link"] == "panda_link4"
    refused = cli("fk", "specs/planar-2r.yaml", "--tip", "link1")
    assert refused.status == 2 and "apply to a URDF" in refused.stderr


def test_ignore_mimic_reads_the_joint_as_independent(cli):
    path = HOSTILE / "mimic_unknown.urdf"
    refused = cli("validate", path)
    assert refused.status == 2 and "pass --ignore-mimic" in refused.stderr
    read = cli("validate", path, "--ignore-mimic")
    assert read.status == 0 and "warning:" in read.stderr and "read as an independent joint" in read.stderr
    assert load_urdf(path, ignore_mimic=True).coordinate_names == ("finger",)


def test_convert_refuses_an_output_name_of_the_wrong_kind(cli, tmp_path):
    for source, output in ((URDFS / "ur5.urdf", tmp_path / "x.urdf"), ("specs/planar-2r.yaml", tmp_path / "x.yaml")):
        result = cli("convert", source, "-o", output)
        assert result.status == 2 and "expected -o NAME." in result.stderr and not output.exists(), result


def test_a_round_trip_keeps_the_root_frames_name_and_every_frames_place(cli, tmp_path):
    """tiago's and pr2's shape: the root is base_footprint and base_link a fixed child 0.1 m above it.
    URDF -> spec -> URDF names the written root base_footprint (before: base_link, at the footprint's
    place, 0.1 m from where base_link is); every link both files have is where Pinocchio has it in the
    original, at q = 0 and at another configuration."""
    from urdf_support import PinocchioRobot
    arm = (f'<link name="shoulder">{INERTIAL}</link><link name="forearm">{INERTIAL}</link>'
           '<joint name="j1" type="revolute"><parent link="base_link"/><child link="shoulder"/>'
           '<origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
           '<joint name="j2" type="revolute"><parent link="shoulder"/><child link="forearm"/>'
           '<origin xyz="0.3 0 0" rpy="0 0.5 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" '
           'velocity="1"/></joint>')
    original = tmp_path / "mobile.urdf"
    original.write_text('<robot name="mobile"><link name="base_footprint"/><link name="base_link"/>'
                        '<joint name="footprint" type="fixed"><parent link="base_footprint"/><child link="base_link"/>'
                        f'<origin xyz="0 0 0.1"/></joint>{arm}</robot>')
    spec, back = tmp_path / "mobile.yaml", tmp_path / "back.urdf"
    assert cli("convert", original, "-o", spec).status == 0
    assert cli("convert", spec, "-o", back).status == 0
    assert read_urdf(back.read_bytes(), str(back)).root == "base_footprint"
    first, second = PinocchioRobot(original), PinocchioRobot(back)
    for q in ({"j1": 0.0, "j2": 0.0}, {"j1": 0.7, "j2": -1.1}):
        frames, written = first.compute(q)[0], second.compute(q)[0]
        common = set(frames) & set(written) - {"universe"}
        assert {"base_footprint", "shoulder", "forearm"} <= common
        for name in common:
            assert np.allclose(frames[name], written[name], atol=1e-12), name
