# expect: ok
# A link name with a character XML 1.0 cannot hold (U+0001): every command works; convert refuses it at its place.
robotspec: 1
convention: standard
links:
  - {name: "a\x01b", joint: revolute, a: 1, mass: 1}
