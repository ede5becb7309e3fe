# General joints whose origins move with the coordinates: a turret, an arm whose
# shoulder slides out with q3 and tilts with q1 (origin xyz and rpy as expressions of
# the coordinates), and a prismatic tip whose origin turns with q2; a test of the
# kinematic model's moving-origin factors (Tx Ty Tz Rz Ry Rx), not a real robot.
robotspec: 1
name: moving-origin
coordinates: [q1, q2, q3]
base: {xyz: [0, 0, 0.1], rpy: [0.2, 0, 0]}
links:
  - name: turret
    joint: revolute
    origin: {xyz: [0, 0, 0.3]}
    axis: [0, 0, 1]
    value: q1
    mass: 2.0
    com: [0.01, 0.02, 0.1]
    inertia: {ixx: 0.03, iyy: 0.03, izz: 0.02, ixy: 0.001}
  - name: arm
    joint: revolute
    origin: {xyz: [0.2 + 0.1*q3, 0, 0.1], rpy: [q1/2, 0, 0.3]}
    axis: [0, 1, 0]
    value: q2
    mass: 1.2
    com: [0.15, 0, 0.01]
    inertia: {ixx: 0.005, iyy: 0.02, izz: 0.02, ixz: 0.001}
  - name: tip
    joint: prismatic
    origin: {xyz: [0.4, 0, 0], rpy: [0, pi/2, q2]}
    axis: [1, 0, 0]
    value: q3 - q1
    mass: 0.5
    com: [0.02, 0.01, 0]
    inertia: {ixx: 0.001, iyy: 0.002, izz: 0.002}
tool: {xyz: [0.05, 0, 0.02], rpy: [0, 0, pi/2]}
