# expect: 8:8 link 1 d: sqrt(q1) is not defined and smooth for every value of the coordinates
# Loads today, then the Jacobian is infinite at q1 = 0 and dynamics crash at q2 = 1.
robotspec: 1
convention: standard
parameters: {m: 1}
links:
  - joint: P
    d: sqrt(q1)
    mass: m
  - joint: R
    theta: acos(q2)
    a: 1
    mass: m
