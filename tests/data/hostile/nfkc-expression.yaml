# expect: 7:8 'ℓ1' has the non-ASCII character 'ℓ' (U+2113)
robotspec: 1
convention: standard
parameters: {l1: 1}
links:
  - joint: R
    a: ℓ1
