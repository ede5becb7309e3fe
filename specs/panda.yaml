# Franka Emika Panda (7 revolute joints), Franka's modified-DH table with the
# dynamic parameters identified by Gaz et al. (2019).
#
# Sources:
#   - Kinematics and joint limits: Franka Control Interface documentation,
#     "Robot and interface specifications" (Craig's modified DH):
#       joint  a_{i-1}   d_i    alpha_{i-1}
#       1      0         0.333  0
#       2      0         0      -pi/2
#       3      0         0.316  pi/2
#       4      0.0825    0      pi/2
#       5      -0.0825   0.384  -pi/2
#       6      0         0      pi/2
#       7      0.088     0      pi/2
#       flange 0         0.107  0       (here the `tool`)
#     limits q_min = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973],
#            q_max = [ 2.8973,  1.7628,  2.8973, -0.0698,  2.8973,  3.7525,  2.8973] rad.
#   - Masses, centres of mass and inertias: C. Gaz, M. Cognetti, A. Oliva,
#     P. Robuffo Giordano, A. De Luca, "Dynamic Identification of the Franka
#     Emika Panda Robot With Retrieval of Feasible Parameters Using
#     Penalty-Based Optimization", IEEE RA-L 4(4), 2019, Supplementary material
#     Tables VIII-IX (also in github.com/marcocognetti/FrankaEmikaPandaDynModel).
#     Each link's centre of mass and inertia (about the centre of mass, axes
#     parallel to the link frame) are in the frame of the modified DH above,
#     i.e. frame i at joint i.
# Notes:
#   - Link 1's centre of mass has z = 0 as Gaz et al. list it: that component
#     does not enter the dynamics (link 1 only turns about the vertical z1), so
#     it cannot be identified.
#     Franka's own URDF-based models use -0.04762; either gives the same
#     equations of motion. Link 1's large ixx, iyy likewise do not enter.
#   - Friction (identified in the same paper) is not modelled.
#   - The all-zero pose is outside joint 4's range (q4 <= -0.0698), so it is
#     not a named configuration (`--at 0,0,0,0,0,0,0` still computes it);
#     `home` is libfranka's start pose from its examples.
# Expected flange position (tool frame origin):
#   q = 0 [0.088, 0, 0.926]   home [0.306891, 0, 0.590282]
# Gravity torques from these parameters (g = 9.81) agree within 0.1 N m with
#   the generated get_GravityVector.m of the same repository (built from the
#   identified base parameters): at home g(q) is about
#   [0, -1.771, -0.644, 18.574, 0.634, 1.694, 0].
robotspec: 1
name: panda
description: Franka Emika Panda, modified DH (Franka docs), dynamics from Gaz et al. RA-L 2019.
source: Franka Control Interface docs (modified DH, limits); Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca, IEEE RA-L 2019
convention: modified
parameters:
  g: 9.81
links:
  - name: link1
    joint: revolute
    a: 0
    alpha: 0
    d: 0.333
    mass: 4.970684
    com: [3.875e-03, 2.081e-03, 0]
    inertia: {ixx: 7.0337e-01, iyy: 7.0661e-01, izz: 9.1170e-03, ixy: -1.3900e-04, ixz: 6.7720e-03, iyz: 1.9169e-02}
    limits: [-2.8973, 2.8973]
  - name: link2
    joint: revolute
    a: 0
    alpha: -pi/2
    d: 0
    mass: 0.646926
    com: [-3.141e-03, -2.872e-02, 3.495e-03]
    inertia: {ixx: 7.9620e-03, iyy: 2.8110e-02, izz: 2.5995e-02, ixy: -3.9250e-03, ixz: 1.0254e-02, iyz: 7.0400e-04}
    limits: [-1.7628, 1.7628]
  - name: link3
    joint: revolute
    a: 0
    alpha: pi/2
    d: 0.316
    mass: 3.228604
    com: [2.7518e-02, 3.9252e-02, -6.6502e-02]
    inertia: {ixx: 3.7242e-02, iyy: 3.6155e-02, izz: 1.0830e-02, ixy: -4.7610e-03, ixz: -1.1396e-02, iyz: -1.2805e-02}
    limits: [-2.8973, 2.8973]
  - name: link4
    joint: revolute
    a: 0.0825
    alpha: pi/2
    d: 0
    mass: 3.587895
    com: [-5.317e-02, 1.04419e-01, 2.7454e-02]
    inertia: {ixx: 2.5853e-02, iyy: 1.9552e-02, izz: 2.8323e-02, ixy: 7.7960e-03, ixz: -1.3320e-03, iyz: 8.6410e-03}
    limits: [-3.0718, -0.0698]
  - name: link5
    joint: revolute
    a: -0.0825
    alpha: -pi/2
    d: 0.384
    mass: 1.225946
    com: [-1.1953e-02, 4.1065e-02, -3.8437e-02]
    inertia: {ixx: 3.5549e-02, iyy: 2.9474e-02, izz: 8.6270e-03, ixy: -2.1170e-03, ixz: -4.0370e-03, iyz: 2.2900e-04}
    limits: [-2.8973, 2.8973]
  - name: link6
    joint: revolute
    a: 0
    alpha: pi/2
    d: 0
    mass: 1.666555
    com: [6.0149e-02, -1.4117e-02, -1.0517e-02]
    inertia: {ixx: 1.9640e-03, iyy: 4.3540e-03, izz: 5.4330e-03, ixy: 1.0900e-04, ixz: -1.1580e-03, iyz: 3.4100e-04}
    limits: [-0.0175, 3.7525]
  - name: link7
    joint: revolute
    a: 0.088
    alpha: pi/2
    d: 0
    mass: 7.35522e-01
    com: [1.0517e-02, -4.252e-03, 6.1597e-02]
    inertia: {ixx: 1.2516e-02, iyy: 1.0027e-02, izz: 4.8150e-03, ixy: -4.2800e-04, ixz: -1.1960e-03, iyz: -7.4100e-04}
    limits: [-2.8973, 2.8973]
tool:
  xyz: [0, 0, 0.107]    # flange: Franka's row "F: a = 0, d = 0.107, alpha = 0"
  rpy: [0, 0, 0]
configurations:
  home: [0, -pi/4, 0, -3*pi/4, 0, pi/2, pi/4]        # libfranka examples' start pose
  ready: [0, -pi/4, 0, -3*pi/4, 0, pi/2, pi/4]       # = home
