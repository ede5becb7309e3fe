# expect: 6:8 tag '!!timestamp' is not supported
robotspec: 1
convention: standard
links:
  - joint: R
    a: !!timestamp x
