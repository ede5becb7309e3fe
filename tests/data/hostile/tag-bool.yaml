# expect: 5:12 'maybe' is not a valid !!bool
robotspec: 1
convention: standard
links:
  - joint: !!bool maybe
