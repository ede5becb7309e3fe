# expect: ok
# Aliases are plain YAML: the same link written once and used three times.
robotspec: 1
convention: standard
parameters: {l: 1, m: 1}
links:
  - &arm {joint: R, a: l, mass: m, inertia: &I {izz: 0.1}}
  - {joint: R, a: l, mass: m, inertia: *I}
  - {joint: P, alpha: pi/2, mass: m, inertia: *I}
