# Spong's five-bar linkage as a true closed chain: the tree of specs/five-bar.yaml with
# relative passive joints, closed by a revolute loop joint where links 3 and 4 meet.
#
# Source: Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control" (2006),
#   Sec. 7.4, "Five-Bar Linkage". Links 1 and 2 turn about the base pivot (q1, q2,
#   absolute, actuated); link 4 hangs on link 1's far end (q4, relative), link 3 on
#   link 2's far end (q3, relative); the far ends of links 3 and 4 meet in a revolute
#   joint. Frames are standard DH, frame i at link i's far end, as in specs/five-bar.yaml:
#     link3's far end  l2 [c2, s2] + l3 [c(q2+q3), s(q2+q3)]
#     link4's far end  l1 [c1, s1] + l4 [c(q1+q4), s(q1+q4)]
#   With l3 = l1 and l4 = l2 (the values below) the loop closes as the parallelogram
#   q3 = q1 - q2, q4 = q2 - q1 (Spong's assembly, the one specs/five-bar.yaml assumes)
#   and in the folded mode; tests/test_loops.py checks that D and g projected
#   through the loop equal specs/five-bar.yaml's in the parallelogram mode.
#   Centres of mass as Spong's: r_c3 = l2 [c2, s2] + lc3 [c1, s1], r_c4 = l1 [c1, s1] - lc4 [c2, s2].
robotspec: 1
name: five-bar-closed
description: Spong's five-bar parallelogram as a closed chain (two actuated base joints, two passive joints, one loop joint).
source: Spong, Hutchinson & Vidyasagar, Robot Modeling and Control (2006), Sec. 7.4 Five-Bar Linkage
convention: standard
coordinates: [q1, q2, q3, q4]
parameters:
  l1: 0.4
  l2: 0.25
  l3: 0.4
  l4: 0.25
  lc1: 0.2
  lc2: 0.125
  lc3: 0.2
  lc4: 0.1
  m1: 1.2
  m2: 0.8
  m3: 1.1
  m4: 0.6
  I1: 0.016
  I2: 0.0042
  I3: 0.015
  I4: 0.0031
  g: 9.81
gravity: [0, -g, 0]
links:
  - name: link1
    parent: base
    joint: revolute
    theta: q1
    a: l1
    mass: m1
    com: [lc1 - l1, 0, 0]
    inertia: {izz: I1}
  - name: link2
    parent: base
    joint: revolute
    theta: q2
    a: l2
    mass: m2
    com: [lc2 - l2, 0, 0]
    inertia: {izz: I2}
  - name: link3
    parent: link2
    joint: revolute
    theta: q3
    a: l3
    mass: m3
    com: [lc3 - l3, 0, 0]
    inertia: {izz: I3}
  - name: link4
    parent: link1
    joint: revolute
    theta: q4
    a: l4
    mass: m4
    com: [-(l4 + lc4), 0, 0]
    inertia: {izz: I4}
loops:
  actuated: [q1, q2]
  joints:
    - name: elbow
      joint: revolute
      link: link3        # frame A: link 3's far end (frame 3's origin)
      to: link4          # frame B: link 4's far end (frame 4's origin)
      axis: [0, 0, 1]
end_effector: link3
configurations:
  home: [0, pi/2, -pi/2, pi/2]            # a rectangle: link 1 along +x, link 2 straight up
  square: [pi/4, 3*pi/4, -pi/2, pi/2]     # links 1 and 2 at right angles, tilted 45 degrees
