# The six-axis arm of the seed homework's question 1: a three-joint elbow arm with a
# spherical wrist (kinematic decoupling, det J = det J11 det J22).
#
# Source: the seed homework (Q1; not part of this repository) names the structure,
#   "Arm 3 DOF & Wrist Spherical", and gives no table. The table is Spong,
#   Hutchinson & Vidyasagar, "Robot Modeling and Control" (2006): the elbow
#   manipulator with a spherical wrist of sec. 4.10 (as tests/data/elbow-arm.yaml),
#   with the shoulder offset d of the articulated arm's inverse position (sec. 3.3)
#   as d2 along the shoulder axis z1. Standard DH:
#     joint  a    alpha   d    theta
#     1 R    0    pi/2    d1   q1       waist
#     2 R    a2   0       d2   q2       shoulder (offset d2 along z1)
#     3 R    a3   pi/2    0    q3       elbow; o3 is the wrist centre
#     4 R    0    -pi/2   0    q4       wrist roll  (z3)
#     5 R    0    pi/2    0    q5       wrist pitch (z4)
#     6 R    0    0       d6   q6       flange      (z5)
#   z3, z4 and z5 meet at o3 = o4 = o5. The lengths are illustrative numbers (the
#   seed has none; they are tests/robot_data.py's elbow-arm samples and d2 = 0.15).
#   No masses and no joint limits (the seed and Spong give none): question 1 is about
#   singularities and inverse kinematics.
# Expected results:
#   home (all q = 0): H_0^6 = [[1, 0, 0, a2 + a3], [0, -1, 0, -d2], [0, 0, -1, d1 - d6],
#     [0, 0, 0, 1]] = [[1, 0, 0, 0.85], [0, -1, 0, -0.15], [0, 0, -1, 0.4], [0, 0, 0, 1]]
#   ready [0, pi/4, pi/2, pi/6, pi/4, 0]: wrist centre o3 = [a2 c2 + a3 c23, -d2,
#     d1 + a2 s2 + a3 s23] = [0.0353553, -0.15, 1.1010408]; flange o6 = o3 + d6 z6 =
#     [0.0420541, -0.1853553, 1.1943420]
#   det J11 = -a2 a3 s3 (a2 c2 + a3 c23) at the wrist centre (elbow: s3 = 0; shoulder:
#     a2 c2 + a3 c23 = 0, the wrist centre in the plane through z0 parallel to z1,
#     the offset d2 moving it off z0), det J22 = -s5 (wrist: z3 and z5 line up).
#   Inverse kinematics: 2 shoulder x 2 elbow x 2 wrist = 8 solutions at a generic
#     reachable pose.
robotspec: 1
name: seed-q1-arm
description: Seed Q1 arm, an elbow arm with shoulder offset d2 and a spherical wrist (Spong's standard DH).
source: seed homework Q1 (structure); Spong, Hutchinson & Vidyasagar 2006, sec. 4.10 elbow manipulator with spherical wrist, shoulder offset of sec. 3.3
convention: standard
parameters:
  d1: 0.5
  a2: 0.45
  d2: 0.15
  a3: 0.4
  d6: 0.1
links:
  - name: waist
    joint: revolute
    a: 0
    alpha: pi/2
    d: d1
  - name: shoulder
    joint: revolute
    a: a2
    alpha: 0
    d: d2
  - name: elbow
    joint: revolute
    a: a3
    alpha: pi/2
    d: 0
  - name: wrist_roll
    joint: revolute
    a: 0
    alpha: -pi/2
    d: 0
  - name: wrist_pitch
    joint: revolute
    a: 0
    alpha: pi/2
    d: 0
  - name: flange
    joint: revolute
    a: 0
    alpha: 0
    d: d6
configurations:
  home: [0, 0, 0, 0, 0, 0]                  # stretched (elbow singular), wrist axes z3, z5 lined up
  ready: [0, pi/4, pi/2, pi/6, pi/4, 0]     # a generic pose: 8 ik solutions
