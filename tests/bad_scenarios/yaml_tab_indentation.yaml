# YAML does not allow tabs for indentation
# expect: <scenario> (line 4): YAML syntax error: found a tab character that violates indentation
name: t
	points: []
solver: {step: 0.01, end_time: 1}
