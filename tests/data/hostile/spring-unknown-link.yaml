# expect: 8:12 spring 1: link 'lower' is not a link; expected one of upper, fore
robotspec: 1
convention: standard
links:
  - {name: upper, joint: R, a: 1}
  - {name: fore, joint: R, a: 1}
springs:
  - {link: lower, k: 1}
