# expect: ok
# Names that would break out of a docstring or a C comment; nothing may run.
robotspec: 1
name: 'x""";import os;os.system("touch PWNED");""" */ #define fk 1 /* C:\Users\n'
description: "*/ #include </etc/passwd> /*"
convention: standard
parameters: {l1: 1, m1: 1}
links:
  - name: 'a""" */ \x'
    joint: R
    a: l1
    mass: m1
