# expect: 5:17 parameter name 'ﬁ' has the non-ASCII character 'ﬁ' (U+FB01)
# Python's NFKC folds 'ﬁ' into 'fi': two parameters would become one.
robotspec: 1
convention: standard
parameters: {ﬁ: 1, fi: 2}
links:
  - joint: R
    a: fi
