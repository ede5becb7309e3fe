# SCARA (RRPR) with alpha2 = 0 and the prismatic joint's d negative (d = -d3).
#
# Source: the same arm as scara-alpha.yaml (Spong, Hutchinson & Vidyasagar,
#   "Robot Modeling and Control" (2006), Ch. 3, "SCARA Manipulator" example),
#   written in the other convention of the seed homework's Q4 ("in previous
#   solution I took d as negative for prismatic"): every z axis points up, so
#   the quill's downward stroke d3 and the tool offset d4 enter as -d3, -d4.
#     link  a   alpha  d     theta
#     1     a1  0      0     theta1*
#     2     a2  0      0     theta2*
#     3     0   0      -d3*  0
#     4     0   0      -d4   theta4*
# Expected:
#     P_0   = [a1 c1 + a2 c12, a1 s1 + a2 s12, -d3 - d4]   (same as scara-alpha)
#     R_0^4 = Rz(q1 + q2 + q4)                             (differs: z4 up)
#   The linear Jacobian equals scara-alpha's (the d3 column is [0, 0, -1] in
#   both); the angular part differs (z axes [0,0,1] here, [0,0,-1] for joints
#   3 and 4 there). This is the seed's point for Q4: same position, not the
#   same orientation.
# Lengths are symbolic; no masses (Spong gives none).
robotspec: 1
name: scara-negative-d
description: SCARA RRPR with alpha2 = 0 and d = -d3 (seed Q4, convention b).
source: Spong, Hutchinson & Vidyasagar (2006) Ch. 3, SCARA example, re-expressed with z up; seed homework Q4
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
    alpha: 0
    theta: q2
  - name: link3
    joint: prismatic
    variable: d3
    a: 0
    alpha: 0
    d: -d3
    theta: 0
  - name: link4
    joint: revolute
    variable: q4
    a: 0
    alpha: 0
    d: -d4
    theta: q4
configurations:
  home: [0, 0, 0, 0]      # P_0 = [a1 + a2, 0, -d4]
  elbow: [0, pi/2, 0, 0]  # P_0 = [a1, a2, -d4]
