# history-dependent laws with impossible parameters
# expect: functions.snap (line 9): fracture_energy (0.01 J) must exceed the elastic energy at the peak, k·limit²/2 = 0.05 J (otherwise the softening branch snaps back)
# expect: functions.both (line 10): give exactly one of limit (the elongation at the peak) or strength (the peak force)
# expect: functions.nolimit (line 11): give a limit in tension or in compression (tension_limit, tension_strength, compression_limit or compression_strength); without one the law is linear
# expect: functions.twice (line 12): give tension_limit (an elongation) or tension_strength (a force), not both
# expect: functions.soft.yield_force (line 13): must be > 0, got 0.0
name: t
functions:
  snap: {type: softening, k: 1000, limit: 0.01, fracture_energy: 0.01}
  both: {type: softening, k: 1000, limit: 0.01, strength: 10, fracture_energy: 1}
  nolimit: {type: brittle, k: 1000}
  twice: {type: brittle, k: 1000, tension_limit: 0.01, tension_strength: 10}
  soft: {type: plastic, k: 1000, yield_force: 0}
points:
  - {id: a, x: 0, y: 0, mass: 1}
solver: {step: 0.001, end_time: 1}
