# a flow mapping that is never closed
# expect: <scenario> (line 5): YAML syntax error: did not find expected ',' or '}'
name: t
points: [ {id: a, x: 0
solver: {step: 1}
