# expect: 6:8 exp(exp(100)) is larger than 1e+50 in magnitude
robotspec: 1
convention: standard
links:
  - joint: R
    a: exp(exp(exp(100)))
