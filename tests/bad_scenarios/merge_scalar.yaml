# a merge key whose value is a scalar
# expect: <scenario> (line 4): YAML error: expected a mapping or list of mappings for merging, but found scalar
name: t
<<: 5
