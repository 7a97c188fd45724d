# no name, no points, a solver without end_time
# expect: name (line 5): missing required key 'name'
# expect: points (line 5): the scenario has no points: give `points` (at least one), or `generators` that make them
# expect: solver.end_time (line 6): missing required key 'end_time'
description: nothing else
solver: {step: 0.01}
