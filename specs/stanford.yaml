# Stanford (Scheinman) arm, RRPRRR: Spong's DH table with Corke's numbers.
#
# Sources:
#   - Kinematic structure: Spong, Hutchinson & Vidyasagar, "Robot Modeling and
#     Control" (2006), Ch. 3, "Stanford Manipulator" example:
#       link  d     a  alpha  theta
#       1     0     0  -90    theta1*
#       2     d2    0  +90    theta2*
#       3     d3*   0  0      0
#       4     0     0  -90    theta4*
#       5     0     0  +90    theta5*
#       6     d6    0  0      theta6*
#   - Numbers: Corke, Robotics Toolbox for MATLAB, models/mdl_stanford.m
#     (standard DH): d1 = 0.412, d2 = 0.154, d6 = 0.263, theta3 = -pi/2;
#     masses, centres of mass and inertias from Paul (1981), "Robot
#     Manipulators", Tables 6.5 and 6.6; limits from Dobrotin & Scheinman,
#     IJCAI 1973 (prismatic stroke 12 in to 50 in); armature inertias Jm with
#     gear ratio 1 (Corke: "gear ratios not currently known, though reflected
#     armature inertia is known, so gear ratios are set to 1").
# Differences from Spong's table, both as parameters: Corke has the base height
#   d1 = 0.412 (Spong 0) and a constant theta3 = -pi/2 on the prismatic joint
#   (Spong 0). Corke's inertial data are in Corke's frames, so his values are
#   the defaults; `--set d1=0 theta3=0` gives Spong's table exactly.
# Corrected: link 5's published moments [0.003, 0.0004, 0] are no rigid body's
#   (ixx = 0.003 > iyy + izz = 0.0004: izz = 0 makes a body a line along z,
#   whose ixx and iyy are equal). Its izz is written as 0.0026 = ixx - iyy, the
#   least value a rigid body with Paul's ixx and iyy can have (it then sits on
#   the triangle inequality, as link 4's [0.002, 0.001, 0.001] does). This
#   changes the dynamics of the published set by link 5's 0.0026 about z5.
# Corke's qz (all zero) has the quill at d3 = 0, below its 12 in stroke:
#   `home` here is the shortest stroke instead (= `ready`); fk at qz is
#   `--at 0,0,0,0,0,0`.
# Known oddities, kept AS PUBLISHED on purpose:
#   - Several centres of mass look ten times too large for metres (link 2
#     y = -1.054, link 3 z = -6.447, link 6 z = 1.554, link 5 y = 0.566), where
#     Paul's tables, in centimetres, suggest -0.1054, -0.6447, 0.1554, 0.0057 m;
#     link 1's [0, 0.0175, -0.1105] is already in metres. Kept as Corke
#     publishes them so results can be compared with the Toolbox.
#   - The Python Robotics Toolbox's Stanford.py also gives link 3 a = 0.0203;
#     the MATLAB model (used here) and Spong have a3 = 0.
#   Corke's I = [Ixx Iyy Izz Ixy Iyz Ixz]; all products of inertia are zero.
# Expected end-effector positions (Corke's values): at qz [0, 0.154, 0.675]
#   (= [0, d2, d1 + d6]: the quill points straight up); ready [0, 0.154,
#   0.9798]; extended [0, 0.154, 1.945].
robotspec: 1
name: stanford
description: Stanford arm (RRPRRR), Spong's structure with Corke's mdl_stanford numbers.
source: Spong, Hutchinson & Vidyasagar (2006) Ch. 3 Stanford manipulator; Corke RTB mdl_stanford.m (Paul 1981 Tables 6.5, 6.6)
convention: standard
parameters:
  d1: 0.412
  d2: 0.154
  d6: 0.263
  theta3: -pi/2
  inch: 0.0254
  g: 9.81
links:
  - name: link1
    joint: revolute
    variable: q1
    d: d1
    a: 0
    alpha: -pi/2
    mass: 9.29
    com: [0, 0.0175, -0.1105]
    inertia: {ixx: 0.276, iyy: 0.255, izz: 0.071}
    limits: [-170*deg, 170*deg]
    motor: {inertia: 0.953, gear_ratio: 1}
  - name: link2
    joint: revolute
    variable: q2
    d: d2
    a: 0
    alpha: pi/2
    mass: 5.01
    com: [0, -1.054, 0]
    inertia: {ixx: 0.108, iyy: 0.018, izz: 0.100}
    limits: [-170*deg, 170*deg]
    motor: {inertia: 2.193, gear_ratio: 1}
  - name: link3
    joint: prismatic
    variable: d3
    theta: theta3
    d: d3
    a: 0
    alpha: 0
    mass: 4.25
    com: [0, 0, -6.447]
    inertia: {ixx: 2.51, iyy: 2.51, izz: 0.006}
    limits: [12*inch, 50*inch]
    motor: {inertia: 0.782, gear_ratio: 1}
  - name: link4
    joint: revolute
    variable: q4
    d: 0
    a: 0
    alpha: -pi/2
    mass: 1.08
    com: [0, 0.092, -0.054]
    inertia: {ixx: 0.002, iyy: 0.001, izz: 0.001}
    limits: [-170*deg, 170*deg]
    motor: {inertia: 0.106, gear_ratio: 1}
  - name: link5
    joint: revolute
    variable: q5
    d: 0
    a: 0
    alpha: pi/2
    mass: 0.630
    com: [0, 0.566, 0.003]
    inertia: {ixx: 0.003, iyy: 0.0004, izz: 0.0026}   # izz 0 published (notes)
    limits: [-90*deg, 90*deg]
    motor: {inertia: 0.097, gear_ratio: 1}
  - name: link6
    joint: revolute
    variable: q6
    d: d6
    a: 0
    alpha: 0
    mass: 0.51
    com: [0, 0, 1.554]
    inertia: {ixx: 0.013, iyy: 0.013, izz: 0.0003}
    limits: [-170*deg, 170*deg]
    motor: {inertia: 0.020, gear_ratio: 1}
configurations:
  home: [0, 0, 12*inch, 0, 0, 0]      # the shortest stroke (Corke's qz, all zero, is below it)
  ready: [0, 0, 12*inch, 0, 0, 0]     # joint angles zero, quill at its shortest stroke
  extended: [0, 0, 50*inch, 0, 0, 0]  # quill fully out
