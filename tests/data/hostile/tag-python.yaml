# expect: 6:8 tag '!!python/object/apply:os.system' is not supported
robotspec: 1
convention: standard
links:
  - joint: R
    a: !!python/object/apply:os.system ["touch PWNED"]
