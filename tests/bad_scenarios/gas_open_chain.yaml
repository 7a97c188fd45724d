# a gas in a chain of springs that does not close, one whose springs do not follow, a pressure on no spring
# expect: gas[0].springs (line 17): the chain does not close: its last spring does not end where its first begins
# expect: gas[1].springs (line 18): the chain is open: spring 1 shares no point with spring 0
# expect: pressures[0].springs (line 15): unknown spring 'nowhere'
name: t
points:
  - {id: a, x: 0, y: 0, mass: 1}
  - {id: b, x: 1, y: 0, mass: 1}
  - {id: c, x: 1, y: 1, mass: 1}
  - {id: d, x: 0, y: 1, mass: 1}
springs:
  - {id: ab, points: [a, b], function: {type: linear, k: 1}}
  - {id: bc, points: [b, c], function: {type: linear, k: 1}}
  - {id: cd, points: [c, d], function: {type: linear, k: 1}}
pressures: [{springs: [ab, nowhere], p: 1}]
gas:
  - {springs: [ab, bc, cd], p0: 1, gamma: 1.4}
  - {springs: [ab, cd, bc], p0: 1, gamma: 1.4}
solver: {step: 0.01, end_time: 1}
