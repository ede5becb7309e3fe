# A Delta robot (Clavel, 1988), its standard kinematic model as a closed chain.
#
# Three arms at phi_i = 0, 120, 240 degrees about the vertical z axis. Arm i: an actuated
# revolute joint at B_i = R [cos phi_i, sin phi_i, 0] about the horizontal tangent, the upper
# arm of length L at th_i below the horizontal (elbow E_i = (R + L cos th_i) r_i - L sin th_i z,
# r_i = [cos phi_i, sin phi_i, 0]); a forearm of length l from a universal joint at the elbow
# (a_i about the arm's joint axis, b_i about the axis normal to it) to a spherical joint at the
# platform point P_i = p + r r_i. The platform translates only (x, y, z): the Delta's
# parallelograms keep it parallel to the base, written here as three prismatic joints from
# the base (massless links px, py), so each forearm is one rod (the usual model; a real
# Delta's two parallel rods per arm have the same platform kinematics). The textbook
# equations, tests/test_loops_delta.py: |P_i - E_i| = l for each arm; inverse kinematics
# A cos th + B sin th = C per arm, forward kinematics the meeting point of three spheres.
robotspec: 1
name: delta
description: A Delta robot (Clavel), three actuated arms, a translating platform, closed chain.
source: R. Clavel, "DELTA, a fast robot with parallel geometry", 18th ISIR (1988); R. L. Williams II, "The Delta Parallel Robot - Kinematics Solutions" (2016)
coordinates: [th1, a1, b1, th2, a2, b2, th3, a3, b3, x, y, z]
parameters:
  R: 0.2        # base radius: the motor axes' distance from the centre
  r: 0.05       # platform radius
  L: 0.3        # upper arm
  l: 0.8        # forearm
  mu: 0.4       # upper arm mass (uniform rod)
  mf: 0.2       # forearm mass (uniform rod)
  mp: 0.5       # platform mass (with its load)
  g: 9.81
links:
  - name: upper1
    parent: base
    joint: revolute
    origin: {xyz: [R*cos(0), R*sin(0), 0], rpy: [0, 0, 0]}
    axis: [0, 1, 0]        # the tangent: th1 > 0 turns the arm down
    value: th1
    mass: mu
    com: [L/2, 0, 0]
    inertia: {iyy: mu*L**2/12, izz: mu*L**2/12}
  - name: cross1         # the universal joint's cross (massless)
    parent: upper1
    joint: revolute
    origin: {xyz: [L, 0, 0]}
    axis: [0, 1, 0]
    value: a1
  - name: forearm1
    parent: cross1
    joint: revolute
    axis: [0, 0, 1]
    value: b1
    limits: [-pi/2, pi/2]  # one of the two (a, b) that give a rod direction: the cross not flipped
    mass: mf
    com: [l/2, 0, 0]
    inertia: {iyy: mf*l**2/12, izz: mf*l**2/12}
  - name: upper2
    parent: base
    joint: revolute
    origin: {xyz: [R*cos(2*pi/3), R*sin(2*pi/3), 0], rpy: [0, 0, 2*pi/3]}
    axis: [0, 1, 0]        # the tangent: th2 > 0 turns the arm down
    value: th2
    mass: mu
    com: [L/2, 0, 0]
    inertia: {iyy: mu*L**2/12, izz: mu*L**2/12}
  - name: cross2         # the universal joint's cross (massless)
    parent: upper2
    joint: revolute
    origin: {xyz: [L, 0, 0]}
    axis: [0, 1, 0]
    value: a2
  - name: forearm2
    parent: cross2
    joint: revolute
    axis: [0, 0, 1]
    value: b2
    limits: [-pi/2, pi/2]  # one of the two (a, b) that give a rod direction: the cross not flipped
    mass: mf
    com: [l/2, 0, 0]
    inertia: {iyy: mf*l**2/12, izz: mf*l**2/12}
  - name: upper3
    parent: base
    joint: revolute
    origin: {xyz: [R*cos(4*pi/3), R*sin(4*pi/3), 0], rpy: [0, 0, 4*pi/3]}
    axis: [0, 1, 0]        # the tangent: th3 > 0 turns the arm down
    value: th3
    mass: mu
    com: [L/2, 0, 0]
    inertia: {iyy: mu*L**2/12, izz: mu*L**2/12}
  - name: cross3         # the universal joint's cross (massless)
    parent: upper3
    joint: revolute
    origin: {xyz: [L, 0, 0]}
    axis: [0, 1, 0]
    value: a3
  - name: forearm3
    parent: cross3
    joint: revolute
    axis: [0, 0, 1]
    value: b3
    limits: [-pi/2, pi/2]  # one of the two (a, b) that give a rod direction: the cross not flipped
    mass: mf
    com: [l/2, 0, 0]
    inertia: {iyy: mf*l**2/12, izz: mf*l**2/12}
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
    joint: prismatic
    axis: [0, 0, 1]
    value: z
    mass: mp
    com: [0, 0, 0]
    inertia: {ixx: 0.001, iyy: 0.001, izz: 0.002}
loops:
  actuated: [th1, th2, th3]
  joints:
    - name: wrist1
      joint: spherical
      link: forearm1
      origin: {xyz: [l, 0, 0]}
      to: platform
      to_origin: {xyz: [r*cos(0), r*sin(0), 0]}
    - name: wrist2
      joint: spherical
      link: forearm2
      origin: {xyz: [l, 0, 0]}
      to: platform
      to_origin: {xyz: [r*cos(2*pi/3), r*sin(2*pi/3), 0]}
    - name: wrist3
      joint: spherical
      link: forearm3
      origin: {xyz: [l, 0, 0]}
      to: platform
      to_origin: {xyz: [r*cos(4*pi/3), r*sin(4*pi/3), 0]}
end_effector: platform
configurations:              # passive values where the loops close (fk starts from them)
  home: [0.5, 1.61366395122, 0, 0.5, 1.61366395122, 0, 0.5, 1.61366395122, 0, 0, 0, -0.828812307881]
