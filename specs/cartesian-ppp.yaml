# Cartesian (PPP) manipulator of the seed homework, question 5.
#
# Source: the seed homework (Q5; not part of this repository), in
#   Spong, Hutchinson & Vidyasagar's standard DH convention. Its DH table:
#     joint  type  a   alpha   d        theta
#     0-1    P     0   pi/2    l0 + d1  pi/2
#     1-2    P     0   -pi/2   d2       pi/2
#     2-3    P     0   0       d3       0
# Expected result (the seed's final answer, which is right):
#     H_0^3 = [[0, -1,  0,  d2     ],
#              [0,  0, -1, -d3     ],
#              [1,  0,  0,  d1 + l0],
#              [0,  0,  0,  1      ]]
#   so the tool point is P_0 = [d2, -d3, d1 + l0].
# Slips in the seed not reproduced here: the printed H_0^1 has a zero row and
#   H_1^2 has five rows (OCR garbles); the correct link matrices are
#     H_0^1 = [[0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, l0 + d1], [0, 0, 0, 1]]
#     H_1^2 = [[0, 0, -1, 0], [1, 0, 0, 0], [0, -1, 0, d2], [0, 0, 0, 1]]
#   and H_2^3 = Tz(d3). The seed's product line is right: it shows the
#   correct H_0^1 times H_1^3 = H_1^2 H_2^3 =
#   [[0, 0, -1, -d3], [1, 0, 0, 0], [0, -1, 0, d2], [0, 0, 0, 1]].
# l0 is the fixed height of the first slide's base; it is symbolic. The joint
#   variables are the slide extensions d1, d2, d3 (named with `variable:`).
# No masses: the seed gives none.
robotspec: 1
name: cartesian-ppp
description: Seed Q5 Cartesian PPP arm (three prismatic joints), symbolic.
source: seed homework Q5 (Spong-style standard DH table)
convention: standard
parameters:
  l0: null
links:
  - name: slide1
    joint: prismatic
    variable: d1
    a: 0
    alpha: pi/2
    d: l0 + d1
    theta: pi/2
  - name: slide2
    joint: prismatic
    variable: d2
    a: 0
    alpha: -pi/2
    d: d2
    theta: pi/2
  - name: slide3
    joint: prismatic
    variable: d3
    a: 0
    alpha: 0
    d: d3
    theta: 0
configurations:
  home: [0, 0, 0]         # P_0 = [0, 0, l0]
  unit: [1, 1, 1]         # P_0 = [1, -1, 1 + l0]
