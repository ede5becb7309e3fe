# General (URDF-style) joints mixed with standard DH rows on a base rotated in roll,
# pitch and yaw, with a tool: a test of the kinematic model, not a real robot.
robotspec: 1
name: general-arm
convention: standard
parameters:
  l1: 0.4
  l2: 0.35
  m: 1.2
base: {xyz: [0.1, -0.2, 0.3], rpy: [0.3, -0.5, 0.7]}
tool: {xyz: [0.05, 0.02, 0.12], rpy: [pi/2, 0, -pi/2]}
links:
  - name: turret
    joint: revolute
    origin: {xyz: [0, 0, 0.2], rpy: [0, 0, pi/4]}
    axis: [0, 0, 1]
    mass: 2.0
    com: [0.01, 0.02, 0.05]
    inertia: {ixx: 0.03, iyy: 0.04, izz: 0.02, ixy: 0.001}
  - name: shoulder
    joint: revolute
    origin: {xyz: [0.05, 0, 0.1], rpy: [pi/2, 0, 0]}
    axis: [1, 0, 0]
    mass: m
    com: [l1/2, 0.01, 0]
    inertia: {ixx: 0.01, iyy: 0.05, izz: 0.05, ixz: 0.002}
  - name: elbow
    joint: revolute
    theta: q3
    a: l2
    alpha: pi/2
    d: 0.05
    parent: shoulder
    mass: 0.8
    com: [-0.1, 0.01, 0.02]
    inertia: {ixx: 0.004, iyy: 0.02, izz: 0.02, iyz: 0.001}
  - name: slide
    joint: prismatic
    origin: {xyz: [0.02, 0.1, 0], rotation: [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]}
    axis: [1, 2, 2]
    mass: 0.5
    com: [0, 0.03, 0.01]
    inertia: {ixx: 0.002, iyy: 0.003, izz: 0.001}
