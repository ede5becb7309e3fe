# expect: 5:25 link 1: inertia has 2 rows; expected a 3x3 matrix
robotspec: 1
convention: standard
links:
  - {joint: R, inertia: &i [*i, *i]}
