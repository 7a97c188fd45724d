# a lone surrogate written as an escape (a UnicodeEncodeError traceback when the name was written to netCDF)
# expect: <scenario> (line 4): YAML syntax error: found invalid Unicode character escape code
name: t
description: "half of a pair: \ud800"
points:
  - {id: a, x: 0, y: 0, mass: 1}
solver: {step: 0.01, end_time: 1}
