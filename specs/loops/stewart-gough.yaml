# A Stewart-Gough platform, 6-UPS: six legs of actuated length, each a universal joint at the base,
# a prismatic joint along the leg and a spherical joint at the platform.
#
# Base joints B_i = Rb [cos b_i, sin b_i, 0] (b_i = -15, 15, 105, 135, 225, 255 degrees), platform
# joints P_i = p + R rp [cos a_i, sin a_i, 0] (a_i = -45, 45, 75, 165, 195, 285 degrees) in the
# platform frame. Leg i: u1_i about x and u2_i about y at B_i (the universal joint's cross), then
# the leg's length d_i along the leg's z axis (actuated); the leg's end meets P_i in a spherical
# loop joint. The platform's pose is six coordinates from the base: x, y, z (prismatic, massless
# links) then rx, ry, rz about the moving x, y, z axes (R = Rx Ry Rz). The legs are massless
# (their mass is often neglected): the dynamics is the platform's. Textbook checks
# (tests/test_loops_stewart.py, typed there): ik is d_i = |P_i - B_i| (the closed form); fk has no
# closed form (up to 40 assembly modes), so robotspec takes Gauss-Newton; the static leg forces
# balance the platform's weight, f = J^-T w.
robotspec: 1
name: stewart-gough
description: A 6-UPS Stewart-Gough platform, six actuated leg lengths, closed chain.
source: D. Stewart, "A platform with six degrees of freedom", Proc. IMechE 180 (1965); Merlet, Parallel Robots (2nd ed., 2006), ch. 3-4
coordinates: [u11, u21, d1, u12, u22, d2, u13, u23, d3, u14, u24, d4, u15, u25, d5, u16, u26, d6, x, y, z, rx, ry, rz]
parameters:
  Rb: 0.5       # base joints' radius
  rp: 0.3       # platform joints' radius
  mp: 2.0       # platform mass
  g: 9.81
gravity: [0, 0, -g]
links:
  - name: cross1
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(-15*pi/180), Rb*sin(-15*pi/180), 0]}
    axis: [1, 0, 0]
    value: u11
  - name: housing1
    parent: cross1
    joint: revolute
    axis: [0, 1, 0]
    value: u21
    limits: [-pi/2, pi/2]  # one of the two (u1, u2) that give a leg direction: the cross not flipped
  - name: leg1
    parent: housing1
    joint: prismatic
    axis: [0, 0, 1]
    value: d1
    limits: [0.3, 2.0]
  - name: cross2
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(15*pi/180), Rb*sin(15*pi/180), 0]}
    axis: [1, 0, 0]
    value: u12
  - name: housing2
    parent: cross2
    joint: revolute
    axis: [0, 1, 0]
    value: u22
    limits: [-pi/2, pi/2]  # one of the two (u1, u2) that give a leg direction: the cross not flipped
  - name: leg2
    parent: housing2
    joint: prismatic
    axis: [0, 0, 1]
    value: d2
    limits: [0.3, 2.0]
  - name: cross3
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(105*pi/180), Rb*sin(105*pi/180), 0]}
    axis: [1, 0, 0]
    value: u13
  - name: housing3
    parent: cross3
    joint: revolute
    axis: [0, 1, 0]
    value: u23
    limits: [-pi/2, pi/2]  # one of the two (u1, u2) that give a leg direction: the cross not flipped
  - name: leg3
    parent: housing3
    joint: prismatic
    axis: [0, 0, 1]
    value: d3
    limits: [0.3, 2.0]
  - name: cross4
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(135*pi/180), Rb*sin(135*pi/180), 0]}
    axis: [1, 0, 0]
    value: u14
  - name: housing4
    parent: cross4
    joint: revolute
    axis: [0, 1, 0]
    value: u24
    limits: [-pi/2, pi/2]  # one of the two (u1, u2) that give a leg direction: the cross not flipped
  - name: leg4
    parent: housing4
    joint: prismatic
    axis: [0, 0, 1]
    value: d4
    limits: [0.3, 2.0]
  - name: cross5
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(225*pi/180), Rb*sin(225*pi/180), 0]}
    axis: [1, 0, 0]
    value: u15
  - name: housing5
    parent: cross5
    joint: revolute
    axis: [0, 1, 0]
    value: u25
    limits: [-pi/2, pi/2]  # one of the two (u1, u2) that give a leg direction: the cross not flipped
  - name: leg5
    parent: housing5
    joint: prismatic
    axis: [0, 0, 1]
    value: d5
    limits: [0.3, 2.0]
  - name: cross6
    parent: base
    joint: revolute
    origin: {xyz: [Rb*cos(255*pi/180), Rb*sin(255*pi/180), 0]}
    axis: [1, 0, 0]
    value: u16
  - name: housing6
    parent: cross6
    joint: revolute
    axis: [0, 1, 0]
    value: u26
    limits: [-pi/2, pi/2]  # one of the two (u1, u2) that give a leg direction: the cross not flipped
  - name: leg6
    parent: housing6
    joint: prismatic
    axis: [0, 0, 1]
    value: d6
    limits: [0.3, 2.0]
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
  - name: pz
    parent: py
    joint: prismatic
    axis: [0, 0, 1]
    value: z
  - name: roll
    parent: pz
    joint: revolute
    axis: [1, 0, 0]
    value: rx
    limits: [-pi/2, pi/2]
  - name: pitch
    parent: roll
    joint: revolute
    axis: [0, 1, 0]
    value: ry
    limits: [-pi/2, pi/2]
  - name: platform
    parent: pitch
    joint: revolute
    axis: [0, 0, 1]
    value: rz
    limits: [-pi/2, pi/2]
    mass: mp
    com: [0, 0, 0]
    inertia: {ixx: 0.04, iyy: 0.04, izz: 0.08}
loops:
  actuated: [d1, d2, d3, d4, d5, d6]
  joints:
    - name: ball1
      joint: spherical
      link: leg1
      to: platform
      to_origin: {xyz: [rp*cos(-45*pi/180), rp*sin(-45*pi/180), 0]}
    - name: ball2
      joint: spherical
      link: leg2
      to: platform
      to_origin: {xyz: [rp*cos(45*pi/180), rp*sin(45*pi/180), 0]}
    - name: ball3
      joint: spherical
      link: leg3
      to: platform
      to_origin: {xyz: [rp*cos(75*pi/180), rp*sin(75*pi/180), 0]}
    - name: ball4
      joint: spherical
      link: leg4
      to: platform
      to_origin: {xyz: [rp*cos(165*pi/180), rp*sin(165*pi/180), 0]}
    - name: ball5
      joint: spherical
      link: leg5
      to: platform
      to_origin: {xyz: [rp*cos(195*pi/180), rp*sin(195*pi/180), 0]}
    - name: ball6
      joint: spherical
      link: leg6
      to: platform
      to_origin: {xyz: [rp*cos(285*pi/180), rp*sin(285*pi/180), 0]}
end_effector: platform
configurations:
  home: [0.103036950122, -0.32481621785, 0.848641490186, -0.103036950122, -0.32481621785, 0.848641490186, 0.236945281144, 0.24647224641, 0.848641490186, 0.332110418308, 0.0752211929579, 0.848641490186, -0.332110418308, 0.0752211929579, 0.848641490186, -0.236945281144, 0.24647224641, 0.848641490186, 0, 0, 0.8, 0, 0, 0]
