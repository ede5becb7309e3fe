# expect: 5:31 name 'q1_dot' is the name of q1's velocity in the equations of motion
# A parameter named like an output symbol would be read as that symbol: c1 = cos(q1), q1_dot.
robotspec: 1
convention: standard
parameters: {c1: 0.2, q1_dot: 1.5}
links:
  - {joint: R, a: c1, inertia: {izz: q1_dot}}
