# expect: ok
# A date-like name stays text (2001-13-45 would not construct as a date).
robotspec: 1
name: 2001-13-45
convention: standard
links:
  - name: 2001-12-14
    joint: R
    a: 1
