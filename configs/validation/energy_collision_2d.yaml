# Energy conservation: two blocks of inviscid fluid collide head-on, with no walls, no gravity
# and a fixed time step, so that kinetic + internal (elastic) energy is all there is and
# nothing should change it but the scheme (issue 19; docs/accuracy.md, "Energy"). Each block
# is 0.5 m x 0.5 m at 1 m/s towards the other; c0 = 20 m/s.
dimension: 2
domain:
  min: [-2.0, -1.5]
  max: [2.0, 1.5]
particles:
  spacing: 0.02
  support_factor: 2.5
physics:
  eos:
    type: tait
    sound_speed: 20
    gamma: 7
  viscosity:
    type: none
  gravity: [0, 0]
time:
  dt: 2.0e-4
  end: 0.5
output:
  snapshot_interval: 0.1
  diagnostics_interval: 0.01
blocks:
  - name: left
    kind: fluid
    shape: box
    min: [-0.75, -0.25]
    max: [-0.25, 0.25]
    velocity: [1, 0]
  - name: right
    kind: fluid
    shape: box
    min: [0.25, -0.25]
    max: [0.75, 0.25]
    velocity: [-1, 0]
