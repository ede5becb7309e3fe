# expect: 7:8 expands to more than 24 terms
robotspec: 1
convention: standard
parameters: {a: null, b: null, c: null, d: null, e: null, f: null}
links:
  - joint: R
    a: (a+b+c+d+e+f)**64
