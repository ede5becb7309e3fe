# expect: 8:8 link 1 a: '1/(l - 1)' is not a finite real value with the parameters' values
# Loads symbolically but is singular once the values are put in.
robotspec: 1
convention: standard
parameters: {l: 1}
links:
  - joint: R
    a: 1/(l - 1)
