# expect: 3:12 'abc' is not a valid !!int
# A tag whose text does not fit it: constructed inside the error handling.
robotspec: !!int abc
convention: standard
links: [{joint: R}]
