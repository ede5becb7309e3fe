"""Pinocchio as the outside oracle for URDF files, and numeric evaluation of a spec (test-only)."""

from __future__ import annotations

import pathlib

import numpy as np
import sympy

ROOT = pathlib.Path(__file__).resolve().parent
URDFS = ROOT / "data" / "urdf"
HOSTILE = ROOT / "data" / "hostile" / "urdf"


class PinocchioRobot:
    """pin.buildModelFromUrdf on a file; configurations given per joint name (continuous -> cos, sin)."""

    def __init__(self, path):
        import pinocchio as pin
        self.pin = pin
        self.model = pin.buildModelFromUrdf(str(path))
        self.data = self.model.createData()

    def _vectors(self, displacement: dict, rate: dict, acceleration: dict):
        model = self.model
        q, v, a = np.zeros(model.nq), np.zeros(model.nv), np.zeros(model.nv)
        for jid in range(1, model.njoints):
            name, iq, iv = model.names[jid], model.idx_qs[jid], model.idx_vs[jid]
            if model.nqs[jid] == 2:        # continuous: (cos, sin)
                q[iq], q[iq + 1] = np.cos(displacement[name]), np.sin(displacement[name])
            else:
                q[iq] = displacement[name]
            v[iv], a[iv] = rate.get(name, 0.0), acceleration.get(name, 0.0)
        return q, v, a

    def compute(self, displacement, rate=None, acceleration=None):
        """{frame name: 4x4}, and per joint name: M, g, tau (rnea) in Pinocchio's velocity order."""
        pin, model, data = self.pin, self.model, self.data
        q, v, a = self._vectors(displacement, rate or {}, acceleration or {})
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        # a link's (BODY) frame wins over a joint's of the same name (so100: joint 'gripper' in link 'jaw')
        order = sorted(range(len(model.frames)), key=lambda i: model.frames[i].type == pin.FrameType.BODY)
        frames = {model.frames[i].name: data.oMf[i].homogeneous.copy() for i in order}
        M = pin.crba(model, data, q).copy()
        M = np.triu(M) + np.triu(M, 1).T
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        tau = pin.rnea(model, data, q, v, a).copy()
        return frames, M, g, tau

    def jacobian(self, displacement, frame: str):
        pin, model, data = self.pin, self.model, self.data
        q, _, _ = self._vectors(displacement, {}, {})
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        return pin.getFrameJacobian(model, data, model.getFrameId(frame), pin.LOCAL_WORLD_ALIGNED).copy()

    def velocity_index(self, joint: str) -> int:
        return self.model.idx_vs[self.model.getJointId(joint)]


def evaluate_program(program, values) -> dict:
    """A straight-line Program evaluated at numeric ``values`` ({symbol: number})."""
    env = {s: sympy.Float(v) for s, v in values.items()}
    for symbol, expr in program.assignments:
        env[symbol] = expr.xreplace(env)
    return {name: np.array(matrix.xreplace(env).evalf(), dtype=float) for name, matrix in program.outputs.items()}
