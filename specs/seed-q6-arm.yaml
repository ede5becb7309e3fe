# Six-axis revolute arm of the seed homework, question 6, with its DH table corrected.
#
# Source: the seed homework (Q6; not part of this repository), standard
#   DH (Spong, Hutchinson & Vidyasagar's convention). Corrected table:
#     joint  a    alpha   d     theta
#     1 R    0    pi/2    l1    q1
#     2 R    l2   0       0     q2
#     3 R    l3   0       0     q3 + pi/2
#     4 R    l4   -pi/2   0     q4 - pi/2
#     5 R    l5   pi/2    -l4   q5 + pi/2
#     6 R    l6   0       0     q6
# What was corrected, checked against the seed's own link matrices:
#   - Row 4: the OCR "a = l4 - pi/2, alpha = 0" is a garble of a = l4,
#     alpha = -pi/2. The seed's H_3^4 has third row [0, -1, 0, 0],
#     which only alpha = -pi/2 gives.
#   - H_3^4 as printed has slips: its (2,1) entry -S4 must be -C4, and the
#     position entries l4 S_{q24}, -l4 C_{q24} must be l4 S4, -l4 C4. From the
#     table: H_3^4 = [[s4, 0, c4, l4 s4], [-c4, 0, s4, -l4 c4], [0, -1, 0, 0],
#     [0, 0, 0, 1]] (theta = q4 - pi/2, so cos theta = s4, sin theta = -c4).
#   - The end point is H_0^6 [0 0 0 1]^T; the seed multiplies by [0 0 1].
#   - Rows 1, 2, 3, 5 and 6 agree with the seed's H_0^1, H_1^2, H_2^3, H_4^5,
#     H_5^6 and are kept as written, including d5 = -l4 (the seed's table and
#     its H_4^5 both use -l4, so the same symbol l4 is kept for both offsets).
# All lengths are symbolic; the seed gives no masses.
# Expected at home (all q = 0):
#   H_0^6 = [[0, 0, 1, l2 + l4], [1, 0, 0, l5 + l6], [0, 1, 0, l1 + l3 - l4], [0, 0, 0, 1]]
robotspec: 1
name: seed-q6-arm
description: Seed Q6 six-axis revolute arm, DH table corrected (row 4 a = l4, alpha = -pi/2).
source: seed homework Q6, standard DH; row 4 and H_3^4 corrected as the header says
convention: standard
parameters:
  l1: null
  l2: null
  l3: null
  l4: null
  l5: null
  l6: null
links:
  - name: link1
    joint: revolute
    a: 0
    alpha: pi/2
    d: l1
    theta: q1
  - name: link2
    joint: revolute
    a: l2
    alpha: 0
    d: 0
    theta: q2
  - name: link3
    joint: revolute
    a: l3
    alpha: 0
    d: 0
    theta: q3 + pi/2
  - name: link4
    joint: revolute
    a: l4
    alpha: -pi/2
    d: 0
    theta: q4 - pi/2
  - name: link5
    joint: revolute
    a: l5
    alpha: pi/2
    d: -l4
    theta: q5 + pi/2
  - name: link6
    joint: revolute
    a: l6
    alpha: 0
    d: 0
    theta: q6
configurations:
  home: [0, 0, 0, 0, 0, 0]
