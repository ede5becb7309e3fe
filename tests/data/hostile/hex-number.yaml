# expect: 5:30 '0x10' is not a decimal number
# YAML 1.1 reads 0x10 as 16 (and 010 as 8, 1_000 as 1000, 1:30 as 90): numbers are decimal.
robotspec: 1
convention: standard
links: [{joint: revolute, a: 0x10, mass: 1}]
