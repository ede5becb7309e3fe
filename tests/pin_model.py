"""A Pinocchio model of a tests/reference.py Robot (typed data), for tests/test_pinocchio.py.

Each DH row becomes a Pinocchio joint about (revolute) or along (prismatic) its
z axis, placed in its parent joint's frame, then a fixed placement to the link's
DH frame i, where the body and a frame named after the link sit:

- standard DH, A_i = Rz(theta) Tz(d) Tx(a) Rx(alpha): the joint acts about z of
  frame i-1. Revolute: joint placed at frame i-1 Rz(theta0) (the offset),
  RZ joint, then Tz(d) Tx(a) Rx(alpha). Prismatic: placed at Rz(theta) Tz(d0),
  PZ joint, then Tx(a) Rx(alpha).
- modified DH, A_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta) Tz(d): the joint acts
  about z of frame i. Revolute: placed at Rx Tx Rz(theta0), RZ joint, then
  Tz(d). Prismatic: placed at Rx Tx Rz(theta) Tz(d0), PZ joint, identity.

A child's joint placement is its parent's fixed placement times its own; the
base is the placement of the root joints; the tool a frame on the end-effector
link. Pinocchio's configuration is the joints' displacements theta = B q (the
offsets sit in the placements); armature holds the rotors' r^2 Jm. Pinocchio's
algorithms (crba) want every subtree's joints contiguous, so the joints are added
depth first, and B's rows taken in that order.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

import reference as ref


def se3(H) -> pin.SE3:
    H = np.asarray(H, dtype=float)
    return pin.SE3(H[:3, :3].copy(), H[:3, 3].copy())


def split(body: ref.SerialLink, convention: str):
    """(placement before the joint, placement after it) of one DH row, offsets in the first."""
    if convention == "standard":
        if body.joint == "R":
            return ref.rotz(body.theta), ref.transl(0, 0, body.d) @ ref.transl(body.a) @ ref.rotx(body.alpha)
        return ref.rotz(body.theta) @ ref.transl(0, 0, body.d), ref.transl(body.a) @ ref.rotx(body.alpha)
    before = ref.rotx(body.alpha) @ ref.transl(body.a) @ ref.rotz(body.theta)
    if body.joint == "R":
        return before, ref.transl(0, 0, body.d)
    return before @ ref.transl(0, 0, body.d), np.eye(4)


def depth_first(robot: ref.Robot) -> list:
    """0-based link indices, each subtree's links contiguous (pre-order, children in link order)."""
    order = []

    def visit(parent):
        for i, link in enumerate(robot.links):
            if link.parent == parent:
                order.append(i)
                visit(i + 1)

    visit(0)
    return order


class PinRobot:
    """pin.Model + pin.Data of ``robot``; ``link_frames[i]`` the frame id of DH frame i+1,
    ``tool_frame`` that of the end effector (tool included)."""

    def __init__(self, robot: ref.Robot):
        self.robot = robot
        model = pin.Model()
        model.name = robot.name
        order = depth_first(robot)
        joint_ids, after = [None] * len(robot.links), [None] * len(robot.links)
        for i in order:
            link = robot.links[i]
            before, fixed = split(link.body, robot.convention)
            if link.parent == 0:
                parent, placement = 0, robot.base @ before
            else:
                parent, placement = joint_ids[link.parent - 1], after[link.parent - 1] @ before
            joint = pin.JointModelRZ() if link.body.joint == "R" else pin.JointModelPZ()
            joint_ids[i] = model.addJoint(parent, joint, se3(placement), f"joint{i + 1}")
            after[i] = fixed
            body = link.body
            inertia = pin.Inertia(body.mass, np.asarray(body.com, dtype=float), body.inertia)
            model.appendBodyToJoint(joint_ids[i], inertia, se3(fixed))
        self.link_frames = [model.addFrame(pin.Frame(f"link{i + 1}", joint_ids[i], se3(after[i]),
                                                     pin.FrameType.OP_FRAME))
                            for i in range(len(robot.links))]
        ee = robot.end_effector - 1
        self.tool_frame = model.addFrame(pin.Frame("tool", joint_ids[ee], se3(after[ee] @ robot.tool),
                                                   pin.FrameType.OP_FRAME))
        self.joint_ids = joint_ids
        model.gravity = pin.Motion(np.asarray(robot.gravity, dtype=float), np.zeros(3))
        # Pinocchio's v index k is link order[k]'s joint
        assert [model.joints[joint_ids[i]].idx_v for i in order] == list(range(len(robot.links)))
        model.armature = np.array([robot.links[i].motor for i in order], dtype=float)
        self.model, self.data = model, model.createData()
        self.order = order
        self.B = robot.B[order]

    # -- in coordinates q: joint = B q, generalized force = B^T joint force --------
    def frames(self, q) -> list:
        """H_0^i of every link frame."""
        pin.framesForwardKinematics(self.model, self.data, self.B @ q)
        return [self.data.oMf[f].homogeneous for f in self.link_frames]

    def fk(self, q) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self.B @ q)
        return self.data.oMf[self.tool_frame].homogeneous

    def jacobian(self, q) -> np.ndarray:
        """[v; omega] of the tool frame's origin, world axes (LOCAL_WORLD_ALIGNED), times B."""
        J = pin.computeFrameJacobian(self.model, self.data, self.B @ q, self.tool_frame,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return J @ self.B

    def M(self, q) -> np.ndarray:
        M = pin.crba(self.model, self.data, self.B @ q)
        M = np.triu(M) + np.triu(M, 1).T
        return self.B.T @ M @ self.B

    def g(self, q) -> np.ndarray:
        return self.B.T @ pin.computeGeneralizedGravity(self.model, self.data, self.B @ q)

    def cqd(self, q, qd) -> np.ndarray:
        theta = self.B @ q
        h = pin.nonLinearEffects(self.model, self.data, theta, self.B @ qd)
        return self.B.T @ (h - pin.computeGeneralizedGravity(self.model, self.data, theta))

    def springs(self, q) -> np.ndarray:
        """k J_p^T (p - anchor) of each point spring, p and J_p from Pinocchio's placement of the link."""
        out = np.zeros(self.robot.n)
        theta = self.B @ q
        pin.framesForwardKinematics(self.model, self.data, theta)
        for spring in self.robot.springs:
            frame = self.link_frames[spring.link - 1]
            H = self.data.oMf[frame]
            p = H.act(np.asarray(spring.point, dtype=float))
            J = pin.computeFrameJacobian(self.model, self.data, theta, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            Jp = J[:3] - pin.skew(p - H.translation) @ J[3:]  # velocity of p = v_origin + omega x (p - origin)
            out += spring.k * (Jp @ self.B).T @ (p - np.asarray(spring.anchor, dtype=float))
        return out

    def rnea(self, q, qd, qdd) -> np.ndarray:
        """B^T rnea(theta, theta_d, theta_dd) (armature included) + point springs; joint springs
        and damping as their definitions say."""
        tau = pin.rnea(self.model, self.data, self.B @ q, self.B @ qd, self.B @ qdd)
        joint = np.zeros(len(self.robot.links))
        theta, theta_d = self.B @ q, self.B @ qd
        for j, i in enumerate(self.order):
            link = self.robot.links[i]
            joint[j] += link.damping * theta_d[j]
            if link.spring is not None:
                joint[j] += link.spring[0] * (theta[j] - link.spring[1])
        return self.B.T @ (tau + joint) + self.springs(q)
