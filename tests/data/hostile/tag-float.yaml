# expect: 6:8 'abc' is not a valid !!float
robotspec: 1
convention: standard
links:
  - joint: R
    a: !!float abc
