# A planar 3-RRR parallel robot: three legs, each an actuated revolute joint at the base, a passive
# elbow and a passive revolute joint at the platform, in the vertical xy plane (gravity -y).
#
# Base pivots A_i = Rb [cos phi_i, sin phi_i], phi_i = 90, 210, 330 degrees; proximal link l1 at
# th_i (absolute), distal link l2 at psi_i relative to it; the distal link's far end meets the
# platform at C_i = p + R(phi) rp [cos phi_i, sin phi_i] in a revolute loop joint. The platform
# moves in the plane: written as two prismatic joints from the base (massless links px, py) and a
# revolute one (phi). Textbook checks (tests/test_loops_3rrr.py, typed there): ik per leg by the
# law of cosines in the triangle A_i, elbow, C_i (two elbows per leg, eight working modes); fk has
# no closed form (a sextic: up to six assembly modes), so robotspec takes Gauss-Newton.
robotspec: 1
name: 3-rrr
description: A planar 3-RRR parallel robot (three actuated base joints), closed chain.
source: C. M. Gosselin and J. Angeles, "Singularity analysis of closed-loop kinematic chains", IEEE Trans. Robotics and Automation 6(3) (1990); Merlet, Parallel Robots (2nd ed., 2006), ch. 3
coordinates: [th1, psi1, th2, psi2, th3, psi3, x, y, phi]
parameters:
  Rb: 0.5       # base pivots' radius
  rp: 0.15      # platform joints' radius
  l1: 0.3       # proximal links
  l2: 0.3       # distal links
  m1: 0.5       # proximal link mass (uniform rod)
  m2: 0.4       # distal link mass (uniform rod)
  mp: 1.0       # platform mass
  Ip: 0.01      # platform inertia about z
  g: 9.81
gravity: [0, -g, 0]
links:
  - name: proximal1
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(pi/2), Rb*sin(pi/2), 0]}
    axis: [0, 0, 1]
    value: th1
    mass: m1
    com: [l1/2, 0, 0]
    inertia: {izz: m1*l1**2/12}
  - name: distal1
    parent: proximal1
    joint: revolute
    origin: {xyz: [l1, 0, 0]}
    axis: [0, 0, 1]
    value: psi1
    mass: m2
    com: [l2/2, 0, 0]
    inertia: {izz: m2*l2**2/12}
  - name: proximal2
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(7*pi/6), Rb*sin(7*pi/6), 0]}
    axis: [0, 0, 1]
    value: th2
    mass: m1
    com: [l1/2, 0, 0]
    inertia: {izz: m1*l1**2/12}
  - name: distal2
    parent: proximal2
    joint: revolute
    origin: {xyz: [l1, 0, 0]}
    axis: [0, 0, 1]
    value: psi2
    mass: m2
    com: [l2/2, 0, 0]
    inertia: {izz: m2*l2**2/12}
  - name: proximal3
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(11*pi/6), Rb*sin(11*pi/6), 0]}
    axis: [0, 0, 1]
    value: th3
    mass: m1
    com: [l1/2, 0, 0]
    inertia: {izz: m1*l1**2/12}
  - name: distal3
    parent: proximal3
    joint: revolute
    origin: {xyz: [l1, 0, 0]}
    axis: [0, 0, 1]
    value: psi3
    mass: m2
    com: [l2/2, 0, 0]
    inertia: {izz: m2*l2**2/12}
  - name: px
    parent: base
    joint: prismatic
    axis: [1, 0, 0]
    value: x
  - name: py
    parent: px
    joint: prismatic
    axis: [0, 1, 0]
    value: y
  - name: platform
    parent: py
    joint: revolute
    axis: [0, 0, 1]
    value: phi
    mass: mp
    com: [0, 0, 0]
    inertia: {izz: Ip}
loops:
  actuated: [th1, th2, th3]
  joints:
    - name: wrist1
      joint: revolute
      link: distal1
      origin: {xyz: [l2, 0, 0]}
      to: platform
      to_origin: {xyz: [rp*cos(pi/2), rp*sin(pi/2), 0]}
      axis: [0, 0, 1]
    - name: wrist2
      joint: revolute
      link: distal2
      origin: {xyz: [l2, 0, 0]}
      to: platform
      to_origin: {xyz: [rp*cos(7*pi/6), rp*sin(7*pi/6), 0]}
      axis: [0, 0, 1]
    - name: wrist3
      joint: revolute
      link: distal3
      origin: {xyz: [l2, 0, 0]}
      to: platform
      to_origin: {xyz: [rp*cos(11*pi/6), rp*sin(11*pi/6), 0]}
      axis: [0, 0, 1]
end_effector: platform
configurations:
  home: [-0.622826585412, -1.89593948277, 1.47156851698, -1.89593948277, -2.71722168781, -1.89593948277, 0, 0, 0]   # elbows turned the same way
