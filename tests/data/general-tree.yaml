# A tree: modified DH rows and general joints on one trunk, generalized coordinates
# that move a twist (alpha), a mimic joint (value: 2*q1) and a prismatic DH row;
# a test of the kinematic model, not a real robot.
robotspec: 1
name: general-tree
convention: modified
coordinates: [q1, q2, q3, q4]
base: {xyz: [0, 0, 0.5], rpy: [-0.4, 0.6, 0]}
links:
  - name: trunk
    joint: revolute
    theta: q1
    d: 0.3
    mass: 3.0
    com: [0.02, 0.01, 0.1]
    inertia: {ixx: 0.05, iyy: 0.06, izz: 0.04, ixz: 0.003}
  - name: left
    joint: revolute
    origin: {xyz: [0.1, 0.2, 0.3], rpy: [0.2, -0.1, 0.5]}
    axis: [1, 1, 1]
    value: q2 - q1
    parent: trunk
    mass: 1.0
    com: [0.1, 0, 0.01]
    inertia: {ixx: 0.01, iyy: 0.02, izz: 0.02}
  - name: left_tip
    joint: prismatic
    theta: 0.2
    d: q3
    a: 0.3
    alpha: q2 / 2
    parent: left
    mass: 0.4
    com: [0, 0.02, 0.05]
    inertia: {ixx: 0.002, iyy: 0.002, izz: 0.001}
  - name: right
    joint: revolute
    origin: {xyz: [-0.1, -0.2, 0.3], rpy: [0, pi/2, 0]}
    axis: [0, 1, 0]
    value: 2*q1 + q4
    parent: trunk
    mass: 0.9
    com: [0.05, 0.01, 0]
    inertia: {ixx: 0.01, iyy: 0.015, izz: 0.012, ixy: 0.001}
  - name: right_slide
    joint: prismatic
    origin: {xyz: [0.2, 0, 0]}
    axis: [0, 0, -1]
    value: q4 - q3
    parent: right
    mass: 0.2
    com: [0, 0, 0.03]
    inertia: {ixx: 0.001, iyy: 0.001, izz: 0.0005}
