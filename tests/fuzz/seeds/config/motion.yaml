#set blocks.1.motion.phase=0.3
# A 2D tank with moving walls of every motion type: a piston, a rocking wall and a table.
dimension: 2
domain: {min: [-0.3, -0.1], max: [2.3, 1.5]}
particles: {spacing: 0.05}
time: {end: 0.01}
blocks:
  - {name: water, kind: fluid, shape: box, min: [0, 0], max: [1, 0.5]}
  - name: piston
    kind: solid
    shape: box
    min: [-0.1, 0]
    max: [0, 1]
    motion: {type: oscillate, amplitude: [0.05, 0], period: 1, ramp: 0.5}
  - name: flap
    kind: solid
    shape: box
    min: [2, 0]
    max: [2.1, 1]
    motion: {type: rotate, angle: 0.1, center: [2, 0], period: 2, phase: 0.5}
  - name: floor
    kind: solid
    shape: box
    min: [-0.3, -0.1]
    max: [2.3, 0]
    motion: {type: table, path: floor.csv}
