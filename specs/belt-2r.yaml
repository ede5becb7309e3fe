# Belt-driven (remotely actuated) two-link planar arm in absolute angles, with a
# spring from the tip to the base: the seed homework's questions 7 and 8.
#
# Source: the seed homework (Q7-Q8; not part of this repository) and
#   Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control" (2006),
#   Sec. 7.4, "Planar Elbow Manipulator with Remotely Driven Link". This is
#   the example of docs/spec-format.md, plus the spring and three configurations.
# Coordinates: q1 is link 1's angle and q2 link 2's angle, both measured from
#   the base x axis (the belt drives joint 2 from the base), so link 2's DH
#   theta is q2 - q1. Links are uniform (centres of mass at the midpoints).
# Expected (the seed's results, with the corrections noted in parentheses):
#   D = [[m1 l1^2/4 + m2 l1^2 + I1,    m2 l1 (l2/2) cos(q2 - q1)],
#        [m2 l1 (l2/2) cos(q2 - q1),   m2 l2^2/4 + I2           ]]
#     (the seed's d12 lacks the 1/2)
#   c221 = -m2 l1 (l2/2) sin(q2 - q1),  c112 = m2 l1 (l2/2) sin(q2 - q1),
#   all other c_ijk = 0 (the seed's c112 lacks the 1/2)
#   phi1 = (m1/2 + m2) g l1 cos q1,  phi2 = m2 g (l2/2) cos q2
#     (the seed writes cos q2 in phi1, and garbles the gravity term of tau1)
# Spring: the seed's "spring-like action" T1B, T2B is garbled; what it encodes
#   is a linear spring of stiffness k and zero rest length from the tip
#   p = [l1 c1 + l2 c2, l1 s1 + l2 s2, 0] to the base origin p0 = 0. Its
#   potential is k/2 |p - p0|^2 and it adds k J^T (p - p0) to the left side
#   of D qdd + C qd + g = tau:
#     row 1: k l1 [(l1 s1 + l2 s2) c1 - (l1 c1 + l2 c2) s1] = k l1 l2 sin(q2 - q1)
#     row 2: k l2 [(l1 s1 + l2 s2) c2 - (l1 c1 + l2 c2) s2] = -k l1 l2 sin(q2 - q1)
#   (the bracketed forms are the seed's T1B, T2B with their garbles undone).
#   The seed adds them to tau (T1 -> T1 + T1B), a sign that pushes the tip
#   away; a restoring spring pulls it toward the anchor, as here.
robotspec: 1
name: planar-2r-belt
description: Seed Q7-Q8 belt-driven two-link arm, absolute angles, with a tip-to-base spring.
source: seed homework Q7-Q8; Spong, Hutchinson & Vidyasagar (2006) Sec. 7.4 remotely driven link; docs/spec-format.md example
convention: standard
coordinates: [q1, q2]
parameters:
  l1: 1.0
  l2: 0.8
  m1: 2.0
  m2: 1.5
  I1: null
  I2: null
  k: null
  g: 9.81
gravity: [0, -g, 0]
links:
  - name: upper
    joint: revolute
    theta: q1
    a: l1
    mass: m1
    com: [-l1/2, 0, 0]
    inertia: {izz: I1}
  - name: fore
    joint: revolute
    theta: q2 - q1
    a: l2
    mass: m2
    com: [-l2/2, 0, 0]
    inertia: {izz: I2}
springs:
  - name: tip_spring
    link: fore
    point: [0, 0, 0]      # the tip: frame 2's origin, at the distal end of link 2
    anchor: [0, 0, 0]     # the base origin (the shoulder), zero rest length
    k: k
configurations:
  home: [0, 0]            # both links along +x: tip at [1.8, 0, 0]
  up: [pi/2, pi/2]        # both links straight up: tip at [0, 1.8, 0]
  elbow: [pi/2, 0]        # link 1 up, link 2 horizontal: tip at [0.8, 1.0, 0]
