"""``convert SPEC -o FILE.urdf`` with names that collide with the generated ones, or that XML cannot hold.

The generated names (the root ``base_link``, the end effector ``tool0`` and its
joint ``tool0_joint``, the intermediate links and mimic joints ``LINK__Q``) are
made unique in their URDF name space, so the written URDF is well-formed, every
name in it is unique, and it reads back to the same kinematics: checked against
the planar chain's forward kinematics written out by hand. A character XML 1.0
forbids is refused at the link's place in the spec, and the existing output is kept.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ElementTree

import pytest

from real_process import ENCODINGS, run_many

COLLIDING = """robotspec: 1
convention: standard
coordinates: [tool0_joint, q2, q3, q4, q5]
links:
  - {name: base_link, joint: revolute, theta: tool0_joint, a: 1, mass: 1}
  - {name: b, joint: revolute, theta: tool0_joint + q2, a: 0.9, mass: 1}
  - {name: b__tool0_joint, joint: revolute, theta: q3, a: 0.8, mass: 1}
  - {name: tool0, joint: revolute, theta: q4, a: 0.7, mass: 1}
  - {name: robotspec_base, joint: revolute, theta: q5, a: 0.6, mass: 1}
"""
Q = (0.1, 0.2, 0.3, 0.4, 0.5)
LENGTHS = (1, 0.9, 0.8, 0.7, 0.6)


def hand_fk(q) -> tuple[float, float]:
    """The tip of the planar chain: joint angles tool0_joint, tool0_joint + q2, q3, q4, q5, summed along the chain."""
    angles = (q[0], q[0] + q[1], q[2], q[3], q[4])
    x = y = total = 0.0
    for angle, length in zip(angles, LENGTHS):
        total += angle
        x, y = x + length * math.cos(total), y + length * math.sin(total)
    return x, y


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_generated_names_never_collide_and_the_urdf_reads_back(tmp_path, encoding):
    spec = tmp_path / "names.yaml"
    spec.write_text(COLLIDING)
    urdf = tmp_path / "names.urdf"
    at = ",".join(map(str, Q))
    results = run_many([["convert", spec, "-o", urdf], ["validate", urdf], ["fk", urdf, "--at", at, "-f", "json"]],
                       encoding, cwd=tmp_path)
    assert [r["status"] for r in results] == [0, 0, 0], results
    robot = ElementTree.parse(urdf).getroot()  # well-formed XML
    links = [e.get("name") for e in robot.iter("link")]
    joints = [e.get("name") for e in robot.iter("joint")]
    assert len(links) == len(set(links)) and len(joints) == len(set(joints))
    assert {"base_link", "b", "b__tool0_joint", "tool0", "robotspec_base"} <= set(links)
    assert {"tool0_joint", "q2", "q3", "q4", "q5"} <= set(joints)
    position = json.loads(results[2]["stdout"])["end_effector"]["position"]
    x, y = hand_fk(Q)
    assert [float(v) for v in position] == pytest.approx([x, y, 0.0], abs=1e-9)


@pytest.mark.parametrize("encoding", ENCODINGS, ids=["locale", "ascii"])
def test_a_name_xml_cannot_hold_is_refused_at_its_place_and_the_output_kept(tmp_path, encoding):
    commands, expected = [], []
    existing = tmp_path / "robot.urdf"
    existing.write_text("<robot name='kept'/>\n")
    for k, escape in enumerate(("\\x01", "\\0", "\\uFFFE", "\\x1b", "\\uFFFF")):
        spec = tmp_path / f"bad{k}.yaml"
        spec.write_text(f'robotspec: 1\nconvention: standard\nlinks:\n  - {{joint: revolute, a: 1, mass: 1}}\n'
                        f'  - {{name: "a{escape}b", joint: revolute, a: 1, mass: 1}}\n')
        commands.append(["convert", spec, "-o", existing])
        expected.append(f"{spec}:5:5: link 2's name 'a")
    named = tmp_path / "robot-name.yaml"
    named.write_text('robotspec: 1\nname: "r\\x02"\nconvention: standard\nlinks:\n  - {joint: revolute, a: 1, mass: 1}\n')
    commands.append(["convert", named, "-o", existing])
    expected.append(f"{named}:2:1: the robot's name 'r")
    for result, fragment in zip(run_many(commands, encoding, cwd=tmp_path), expected):
        assert result["status"] == 2 and "Traceback" not in result["stderr"], result
        assert result["stderr"].startswith(fragment) and "which XML 1.0 cannot hold" in result["stderr"], result
    assert existing.read_text() == "<robot name='kept'/>\n"
