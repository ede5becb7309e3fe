# expect: 7:9 powers of powers make the exponent 4096
robotspec: 1
convention: standard
parameters: {l1: 2}
links:
  - joint: R
    a: ((l1**64)**64)**64
