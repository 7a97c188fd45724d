# characters YAML does not allow, written as escapes: a NUL in the name (the default output file name), a control character in an id, a lone surrogate in a key
# expect: name (line 5): the text contains U+0000 (NUL), which YAML text may not contain, not even as an escape
# expect: points[0].id (line 7): the text contains U+0007 (a control character), which YAML text may not contain, not even as an escape
# expect: solver (line 9): a key contains U+001B (a control character), which YAML text may not contain, not even as an escape
name: "t\0"
points:
  - {id: "a\x07", x: 0, y: 0, mass: 1, fixed: [x, y]}
  - {id: b, x: 1, y: 0, mass: 1}
solver: {step: 0.01, end_time: 1, "\x1b[1m": 2}
