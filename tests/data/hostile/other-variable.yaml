# expect: 8:12 link 2: theta depends on q1, another joint's variable; declare 'coordinates'
robotspec: 1
convention: standard
links:
  - joint: R
    a: 1
  - joint: R
    theta: q2 - q1
    a: 1
