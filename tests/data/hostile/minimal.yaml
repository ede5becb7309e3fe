# expect: ok
# The smallest spec: one revolute joint, everything zero.
robotspec: 1
convention: standard
links: [{joint: R}]
