# expect: ok
# Parameters named like the symbols the code generators make (x0, c0, p0, h0) or like outputs (M, C, g, tau, fk).
robotspec: 1
convention: modified
parameters: {x0: 1, c0: 0.5, p0: 2, h0: 0.3, M: 1, C: 2, g: 9.81, tau: 1, fk: 1, sin1: 1, q1_d: 0.2}
links:
  - joint: R
    a: x0
    d: c0
    mass: p0
    com: [h0, 0, 0]
    inertia: {izz: q1_d}
  - joint: R
    alpha: pi/2
    a: M + C + tau + fk + sin1
    mass: p0
    com: [c0, 0, 0]
    inertia: {izz: h0}
