# a notch and a hole outside the lattice block, and a notch that removes no cell
# expect: generators[0].notches[0] (line 14): the notch x 2..3, y 0..0.5 lies outside the block (x 0..1, y 0..0.5)
# expect: generators[1].holes[0] (line 16): the hole lies outside the block
# expect: generators[2].notches[0] (line 18): the notch removes no cell (it lies on the lines between cells): widen it or move it off the grid lines
name: t
generators:
  - type: lattice
    name: block
    size: [1.0, 0.5]
    spacing: 0.1
    young_modulus: 1.0e9
    density: 1000
    notches:
      - {x: [2.0, 3.0], y: [0.0, 0.5]}
  - {type: lattice, name: block2, origin: [0, 2], size: [1.0, 0.5], spacing: 0.1, young_modulus: 1.0e9,
     density: 1000, holes: [{centre: [5, 5], radius: 0.1}]}
  - {type: lattice, name: block3, origin: [0, 4], size: [1.0, 0.5], spacing: 0.1, young_modulus: 1.0e9,
     density: 1000, notches: [{x: [0.5, 0.5], y: [4.0, 4.2]}]}
solver: {step: 0.01, end_time: 1}
