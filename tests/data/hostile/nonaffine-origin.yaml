# expect: 8:20 link 1 origin xyz[0] = 0.1*sin(q2)*cos(q3) is not affine in the coordinates; expected a constant plus a linear combination of them
robotspec: 1
name: nonaffine-origin
coordinates: [q1, q2, q3]
links:
  - joint: revolute
    value: q1
    origin: {xyz: [0.1*sin(q2)*cos(q3), 0, 0.1], rpy: [0, 0, 0]}
    axis: [0, 0, 1]
  - {joint: revolute, value: q2, axis: [0, 1, 0]}
  - {joint: revolute, value: q3, axis: [0, 1, 0]}
