# expect: 4:22 parameter name 'lambda' is a Python keyword
robotspec: 1
convention: standard
parameters: {lambda: 1}
links: [{joint: R}]
