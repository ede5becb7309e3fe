# expect: ok
# Loads, and every command works at the test's configurations; exp(l*q1) overflows only far out (--at 100,0).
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
    theta: q2 + exp(l*q1)/100
    a: 1
    mass: m
