# expect: 5:8 link 1 is a list; expected a mapping
# A list that contains itself (an anchor used inside its own node).
robotspec: 1
convention: standard
links: &l [*l]
