# expect: ok
# Loads, and every command works at --at 0,...; only q1 = 2 is singular.
robotspec: 1
convention: standard
coordinates: [q1, q2]
parameters: {l: 2, m: 1}
links:
  - joint: R
    theta: q1
    a: 1
    mass: m
  - joint: R
    theta: q2/(l - q1)
    a: 1
    mass: m
