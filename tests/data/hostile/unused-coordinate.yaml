# expect: 4:19 coordinate 'q2' is declared but no link's a, alpha, d, theta, value or origin uses it
robotspec: 1
convention: standard
coordinates: [q1, q2, q3]
links:
  - joint: R
    theta: q1
