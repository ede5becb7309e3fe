"""Arms of example-robot-data (a test dependency) as URDF files, and Pinocchio's forward kinematics of them.

Pinocchio reads the URDF itself (pin.buildModelFromUrdf), independently of robotspec's URDF
loader, so its frame placements are the outside oracle for robotspec's inverse kinematics of
these files. Joints are locked by writing a copy of the file with their type "fixed" (at 0,
the URDF's zero), the way the issue's comparison locked the z1's gripper.
"""

from __future__ import annotations

import importlib.metadata
import re
from pathlib import Path

import numpy as np

ROBOTS = Path(str(importlib.metadata.distribution("example-robot-data").locate_file(
    "cmeel.prefix/share/example-robot-data/robots")))
FILES = {
    "z1": "z1_description/urdf/z1.urdf",
    "so100": "so_arm_description/urdf/so100.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "xarm7": "xarm_description/urdf/xarm7.urdf",
    "kinova": "kinova_description/robots/kinova.urdf",
}


def urdf(name: str, directory: Path, locked: tuple[str, ...] = ()) -> Path:
    """A copy of the robot's URDF in ``directory``, each joint named in ``locked`` made fixed."""
    text = (ROBOTS / FILES[name]).read_text()
    for joint in locked:
        text, count = re.subn(rf'(<joint\s+name="{re.escape(joint)}"\s+type=")(revolute|continuous|prismatic)"',
                              r'\1fixed"', text)
        assert count == 1, joint
    path = directory / f"{name}{'-' + '-'.join(locked) if locked else ''}.urdf"
    path.write_text(text)
    return path


class PinocchioFK:
    """World pose of one frame of a URDF at configurations given in ``coordinates`` order (joint names)."""

    def __init__(self, path: Path, frame: str, coordinates: tuple[str, ...]):
        import pinocchio as pin
        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(path))
        self.data = self.model.createData()
        self.frame = self.model.getFrameId(frame)
        self.slots = []
        for name in coordinates:
            jid = self.model.getJointId(name)
            assert self.model.nqs[jid] == 1, name
            self.slots.append(self.model.idx_qs[jid])

    def __call__(self, q: np.ndarray) -> np.ndarray:
        q = np.atleast_2d(q)
        out = np.empty((len(q), 4, 4))
        x = self.pin.neutral(self.model)
        for i, row in enumerate(q):
            x[self.slots] = row
            self.pin.framesForwardKinematics(self.model, self.data, x)
            out[i] = self.data.oMf[self.frame].homogeneous
        return out

    def sigma_min(self, q: np.ndarray) -> float:
        """The smallest singular value of the frame's 6 x n Jacobian (Pinocchio's, world-aligned)."""
        pin = self.pin
        x = pin.neutral(self.model)
        x[self.slots] = q
        jacobian = pin.computeFrameJacobian(self.model, self.data, x, self.frame, pin.LOCAL_WORLD_ALIGNED)
        return float(np.linalg.svd(jacobian[:, [self.model.idx_vs[self.model.joints[j].id] for j in self._joints()]],
                                   compute_uv=False)[-1])

    def _joints(self):
        return [next(j for j in range(1, self.model.njoints) if self.model.idx_qs[j] == slot) for slot in self.slots]


def wrapped(d: np.ndarray) -> np.ndarray:
    """Angle differences into [-pi, pi)."""
    return np.remainder(d + np.pi, 2 * np.pi) - np.pi


def assert_inverts(fk: PinocchioFK, q: np.ndarray, poses: np.ndarray, solutions: np.ndarray, valid: np.ndarray,
                   tolerance: float = 1e-9, noise: float = 1e-15) -> None:
    """ik(fk(q)) contains q (angles mod 2 pi, ``tolerance``; next to a singularity within
    ``noise`` / sigma_min, where branches meet), and every valid solution reproduces the pose."""
    distance = np.abs(wrapped(solutions - q[:, None, :])).max(axis=-1)
    distance = np.where(valid, distance, np.inf).min(axis=-1)
    for i in np.flatnonzero(distance >= tolerance):
        sigma = fk.sigma_min(q[i])
        assert distance[i] < noise / sigma, (q[i], float(distance[i]), sigma)
    again = fk(solutions[valid])
    expected = np.repeat(poses[:, None], solutions.shape[1], axis=1)[valid]
    assert np.abs(again - expected).max() < tolerance
