# A planar crank-rocker four-bar linkage as a closed chain.
#
# Ground pivots O2 = (0, 0) and O4 = (d, 0); crank a (q1, actuated), coupler b
# hanging on the crank's end (q2, relative), rocker c about O4 (q3, absolute);
# the coupler's far end meets the rocker's far end in a revolute loop joint. Lengths
# a = 0.1, b = 0.35, c = 0.25, d = 0.3 satisfy Grashof's condition with the crank shortest
# (s + l = 0.45 <= p + q = 0.55): the crank turns fully, the rocker rocks. Freudenstein's
# equation K1 cos(q3) - K2 cos(q1) + K3 = cos(q1 - q3) (K1 = d/a, K2 = d/c,
# K3 = (a^2 - b^2 + c^2 + d^2) / (2 a c)) is the textbook check (tests/test_loops.py).
robotspec: 1
name: four-bar
description: A Grashof crank-rocker four-bar, the crank actuated.
source: Norton, Design of Machinery (5th ed., 2012), ch. 4 (four-bar position analysis, Freudenstein's equation)
convention: standard
coordinates: [q1, q2, q3]
parameters:
  a: 0.1
  b: 0.35
  c: 0.25
  d: 0.3
  m2: 0.5
  m3: 1.2
  m4: 0.9
  g: 9.81
gravity: [0, -g, 0]
links:
  - name: crank
    parent: base
    joint: revolute
    theta: q1
    a: a
    mass: m2
    com: [-a/2, 0, 0]
    inertia: {izz: m2*a**2/12}
  - name: coupler
    parent: crank
    joint: revolute
    theta: q2
    a: b
    mass: m3
    com: [-b/2, 0, 0]
    inertia: {izz: m3*b**2/12}
  - name: rocker        # a general joint: its frame at the pivot O4, x along the rocker
    parent: base
    joint: revolute
    origin: {xyz: [d, 0, 0]}
    axis: [0, 0, 1]
    value: q3
    mass: m4
    com: [c/2, 0, 0]
    inertia: {izz: m4*c**2/12}
loops:
  actuated: [q1]
  joints:
    - name: coupler_rocker
      joint: revolute
      link: coupler
      to: rocker
      to_origin: {xyz: [c, 0, 0]}   # the rocker's far end
      axis: [0, 0, 1]
end_effector: coupler
configurations:            # q2, q3 are where the loop closes (to 12 digits); fk starts from them
  open: [pi/3, -0.587983672154, 1.31298822814]
  crossed: [pi/3, -2.17335777474, -1.97993457264]
