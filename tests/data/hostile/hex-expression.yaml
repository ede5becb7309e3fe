# expect: 5:30 link 1 a: '0b1' is not a decimal number
# Python's literals read 0b1, 0x10 and 1_000: numbers in expressions are decimal.
robotspec: 1
convention: standard
links: [{joint: revolute, a: "0b1 + 1", mass: 1}]
