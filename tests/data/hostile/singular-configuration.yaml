# expect: 10:12 link 2 theta: 'q2 + exp(l*q1)' is not a finite real value in configuration 'far'
robotspec: 1
convention: standard
coordinates: [q1, q2]
parameters: {l: 2}
links:
  - joint: R
    theta: q1
  - joint: R
    theta: q2 + exp(l*q1)
configurations:
  far: [100, 0]
