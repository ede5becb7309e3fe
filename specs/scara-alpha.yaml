# SCARA (RRPR), Spong's textbook DH table: alpha2 = 180 degrees, d3 positive.
#
# Source: Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control" (2006),
#   Ch. 3, the "SCARA Manipulator" example and its DH table:
#     link  a   alpha  d    theta
#     1     a1  0      0    theta1*
#     2     a2  180    0    theta2*
#     3     0   0      d3*  0
#     4     0   0      d4   theta4*
# This is the convention the seed homework (Q4) chose: z2 is turned to point
#   down (alpha2 = pi), so the prismatic joint's d3 is positive downwards.
#   scara-negative-d.yaml is the same arm with alpha2 = 0 and d = -d3.
# Expected (c12 = cos(q1 + q2), s12 = sin(q1 + q2), angle = q1 + q2 - q4):
#     P_0   = [a1 c1 + a2 c12, a1 s1 + a2 s12, -d3 - d4]
#     R_0^4 = [[cos(angle),  sin(angle),  0],
#              [sin(angle), -cos(angle),  0],
#              [0,           0,          -1]]
#   The position and the linear Jacobian equal scara-negative-d's; the
#   orientation does not (there z4 points up, here down: the seed's Q4 point).
# Lengths are symbolic; Spong gives no masses, so none are given here.
robotspec: 1
name: scara-alpha
description: SCARA RRPR, Spong's table with alpha2 = pi and positive d3 (seed Q4, convention a).
source: Spong, Hutchinson & Vidyasagar (2006) Ch. 3, SCARA DH table; seed homework Q4
convention: standard
parameters:
  a1: null
  a2: null
  d4: null
links:
  - name: link1
    joint: revolute
    variable: q1
    a: a1
    alpha: 0
    theta: q1
  - name: link2
    joint: revolute
    variable: q2
    a: a2
    alpha: pi
    theta: q2
  - name: link3
    joint: prismatic
    variable: d3
    a: 0
    alpha: 0
    d: d3
    theta: 0
  - name: link4
    joint: revolute
    variable: q4
    a: 0
    alpha: 0
    d: d4
    theta: q4
configurations:
  home: [0, 0, 0, 0]      # P_0 = [a1 + a2, 0, -d4]
  elbow: [0, pi/2, 0, 0]  # P_0 = [a1, a2, -d4]
