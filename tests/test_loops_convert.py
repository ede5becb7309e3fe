"""convert of a closed chain: the URDF holds the spanning tree, a sidecar YAML the loop joints.

Pinocchio reads the URDF (robotspec's writer, not its kinematics) and the sidecar's numbers are
applied to Pinocchio's link frames: at the spec's named configuration (typed here from the spec
file) every loop joint's two frames must meet, and a revolute's axes agree.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
import yaml

from conftest import ROOT

HOME = {   # the specs' 'home' configurations, as written there
    "delta": dict(zip(["th1", "a1", "b1", "th2", "a2", "b2", "th3", "a3", "b3", "x", "y", "z"],
                      [0.5, 1.61366395122, 0, 0.5, 1.61366395122, 0, 0.5, 1.61366395122, 0, 0, 0, -0.828812307881])),
    "five-bar": dict(zip(["q1", "q2", "q3", "q4"], [0, np.pi / 2, -np.pi / 2, np.pi / 2])),
}


def placement(frame: dict) -> pin.SE3:
    roll, pitch, yaw = frame["rpy"]
    return pin.SE3(pin.rpy.rpyToMatrix(roll, pitch, yaw), np.array(frame["xyz"], dtype=float))


@pytest.mark.parametrize("name", ["delta", "five-bar"])
def test_convert_writes_the_tree_and_a_sidecar_whose_loops_close(tmp_path, name):
    urdf = tmp_path / f"{name}.urdf"
    done = subprocess.run([sys.executable, "-m", "robotspec", "convert", str(ROOT / "specs" / "loops" / f"{name}.yaml"),
                           "-o", str(urdf)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "URDF holds only trees" in done.stderr
    sidecar = yaml.safe_load((tmp_path / f"{name}.loops.yaml").read_text())
    assert sidecar["urdf"] == urdf.name and sidecar["robotspec_loops"] == 1
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    q = pin.neutral(model)
    for joint, value in HOME[name].items():
        index = model.getJointId(joint)
        assert index < model.njoints, joint
        position = model.joints[index].idx_q
        if model.joints[index].nq == 2:        # a continuous joint: (cos, sin)
            q[position:position + 2] = [np.cos(value), np.sin(value)]
        else:
            q[position] = value
    pin.framesForwardKinematics(model, data, q)

    def frame_of(link: str) -> pin.SE3:
        return data.oMf[model.getFrameId(link, pin.FrameType.BODY)]
    assert sidecar["joints"]
    for joint in sidecar["joints"]:
        A = frame_of(joint["link"]) * placement(joint["origin"])
        B = frame_of(joint["to"]) * placement(joint["to_origin"])
        assert np.max(np.abs(A.translation - B.translation)) <= 1e-9, joint["name"]
        if joint["joint"] == "revolute":
            assert np.max(np.abs(A.rotation @ joint["axis"] - B.rotation @ joint["axis"])) <= 1e-9
    assert set(sidecar["actuated"]) <= set(HOME[name])


def test_convert_of_a_closed_chain_needs_an_output_file():
    done = subprocess.run([sys.executable, "-m", "robotspec", "convert", str(ROOT / "specs" / "loops" / "four-bar.yaml")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode != 0 and "expected -o NAME.urdf" in done.stderr and "Traceback" not in done.stderr
