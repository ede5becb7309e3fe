# Unimation PUMA 560, Corke's standard-DH model with dynamics.
#
# Source: Corke, Robotics Toolbox for MATLAB, models/mdl_puma560.m (standard
#   DH, "params of 8/95"): kinematics after Paul's link twists; masses, centres
#   of mass and inertias from Armstrong, Khatib & Burdick (1986) as reconciled in
#   Corke & Armstrong-Helouvry, "A search for consensus among model parameters
#   reported for the PUMA 560 robot", ICRA 1994; joint limits from Wang & Chen,
#   IEEE Trans. RA 7(4) 1991; motor armature inertias Jm and gear ratios G from
#   the same file.
# Notes:
#   - m1 = 0 as in Corke: Armstrong found no value for it, and link 1 only
#     rotates about its own axis (its inertia enters through iyy, the
#     axis of joint 1 being y1 of frame 1).
#   - Centres of mass and inertias are in the standard-DH link frames; Corke's
#     I = [Ixx Iyy Izz Ixy Iyz Ixz], all products of inertia zero.
#   - Link 3's published moments (Armstrong, Khatib & Burdick 1986:
#     0.066, 0.0125, 0.086 in their frame; Corke's [0.066, 0.086, 0.0125] in
#     the standard-DH frame 3) are no rigid body's: iyy = 0.086 > ixx + izz =
#     0.0785 breaks the triangle inequality. They are written here corrected
#     without changing the dynamics: delta = 0.01 is added to link 3's two
#     moments normal to joint 3 (ixx, izz: joint 3 turns about y3) and taken
#     from link 1's moment about the waist (iyy = 0.35 - 0.01). Link 3's
#     angular velocity normal to its joint axis is q1_dot z0 (z0 stays
#     normal to z1 = z2), so delta (1 - y3 y3^T) adds delta q1_dot^2 / 2 to
#     the kinetic energy, exactly what delta on link 1's waist moment
#     removes: D(q), C, g and tau are those of the published set (checked in
#     tests/test_robot_data.py against the published numbers). Link 1's
#     [0, 0.34, 0] is only its axis component (the others do not enter the
#     dynamics).
#   - Negative gear ratios are kept: they record the motor's sense of rotation.
#     Motor friction (Corke's B, Tc) is not modelled.
#   - Shoulder height: d1 = 0 as in the MATLAB model (base frame at the
#     shoulder). The Python Robotics Toolbox puts d1 = 0.672 (mounting surface
#     to shoulder); use `base: {xyz: [0, 0, 0.672]}` for that.
#   - Corke's qn has q3 = pi, outside his own joint-3 limits [-225, 45] deg;
#     it is written here as the same pose with q3 = -pi, which is inside.
#   - Corke's gravity load is the motor torque needed to hold the arm; here
#     g(q) is the same quantity on the left of D qdd + C qd + g = tau.
# Expected end-effector (frame 6 origin) positions, Corke's values:
#   qz [0.4521, -0.15005, 0.4318]   qr [0.0203, -0.15005, 0.8636]
#   qs [0.8636, -0.15005, -0.0203]  qn [0.596303, -0.15005, -0.014354]
# and gravity torques g(q) (g = 9.81), as Corke's gravload gives them:
#   qz [0, 37.4837, 0.2489, 0, 0, 0]   qn [0, 31.6399, 6.0351, 0, 0.0283, 0]
robotspec: 1
name: puma560
description: PUMA 560 with Corke's standard-DH kinematics, dynamics, motor inertias and gear ratios.
source: Corke, Robotics Toolbox for MATLAB, mdl_puma560.m, standard DH; Armstrong, Khatib, Burdick 1986; Corke & Armstrong-Helouvry 1994
convention: standard
parameters:
  a2: 0.4318
  a3: 0.0203
  d3: 0.15005
  d4: 0.4318
  g: 9.81
links:
  - name: link1
    joint: revolute
    d: 0
    a: 0
    alpha: pi/2
    mass: 0
    com: [0, 0, 0]
    inertia: {ixx: 0, iyy: 0.34, izz: 0}        # 0.35 - 0.01 (notes)
    limits: [-160*deg, 160*deg]
    motor: {inertia: 200.0e-6, gear_ratio: -62.6111}
  - name: link2
    joint: revolute
    d: 0
    a: a2
    alpha: 0
    mass: 17.4
    com: [-0.3638, 0.006, 0.2275]
    inertia: {ixx: 0.13, iyy: 0.524, izz: 0.539}
    limits: [-45*deg, 225*deg]
    motor: {inertia: 200.0e-6, gear_ratio: 107.815}
  - name: link3
    joint: revolute
    d: d3
    a: a3
    alpha: -pi/2
    mass: 4.8
    com: [-0.0203, -0.0141, 0.070]
    inertia: {ixx: 0.076, iyy: 0.086, izz: 0.0225}  # 0.066 + 0.01, 0.086, 0.0125 + 0.01 (notes)
    limits: [-225*deg, 45*deg]
    motor: {inertia: 200.0e-6, gear_ratio: -53.7063}
  - name: link4
    joint: revolute
    d: d4
    a: 0
    alpha: pi/2
    mass: 0.82
    com: [0, 0.019, 0]
    inertia: {ixx: 1.8e-3, iyy: 1.3e-3, izz: 1.8e-3}
    limits: [-110*deg, 170*deg]
    motor: {inertia: 33.0e-6, gear_ratio: 76.0364}
  - name: link5
    joint: revolute
    d: 0
    a: 0
    alpha: -pi/2
    mass: 0.34
    com: [0, 0, 0]
    inertia: {ixx: 0.3e-3, iyy: 0.4e-3, izz: 0.3e-3}
    limits: [-100*deg, 100*deg]
    motor: {inertia: 33.0e-6, gear_ratio: 71.923}
  - name: link6
    joint: revolute
    d: 0
    a: 0
    alpha: 0
    mass: 0.09
    com: [0, 0, 0.032]
    inertia: {ixx: 0.15e-3, iyy: 0.15e-3, izz: 0.04e-3}
    limits: [-266*deg, 266*deg]
    motor: {inertia: 33.0e-6, gear_ratio: 76.686}
configurations:
  qz: [0, 0, 0, 0, 0, 0]              # zero angles, L-shaped pose
  home: [0, 0, 0, 0, 0, 0]            # = qz
  qr: [0, pi/2, -pi/2, 0, 0, 0]       # ready pose, arm up
  ready: [0, pi/2, -pi/2, 0, 0, 0]    # = qr
  qs: [0, 0, -pi/2, 0, 0, 0]          # arm stretched out in the x direction
  stretch: [0, 0, -pi/2, 0, 0, 0]     # = qs
  qn: [0, pi/4, -pi, 0, pi/4, 0]      # nominal, non-singular (table-top) pose (Corke: q3 = pi)
  nominal: [0, pi/4, -pi, 0, pi/4, 0] # = qn
