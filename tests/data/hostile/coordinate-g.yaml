# expect: ok
# Issue 26: a coordinate named g (the derivations' gravity symbol) is a joint's value; gravity is 9.81.
robotspec: 1
convention: standard
links:
  - {joint: revolute, variable: g, a: 1, mass: 1, com: [-0.5, 0, 0]}
  - {joint: revolute, a: 1, mass: 1, com: [-0.5, 0, 0]}
