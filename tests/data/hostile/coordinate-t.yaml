# expect: 6:33 coordinate 't' is named like the samples' time column
# Issue 26: a coordinate named t would be the time column t of identify's and excite's samples.
robotspec: 1
convention: standard
links:
  - {joint: revolute, variable: t, a: 1, mass: 1}
  - {joint: revolute, a: 1, mass: 1}
