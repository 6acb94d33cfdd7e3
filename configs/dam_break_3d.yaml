# 3D dam break: the Martin & Moyce column (a = 1 m wide, 2a = 2 m high) across a tank
# 4 m long and 0.5 m wide, with walls on every side but the top.
dimension: 3
domain:
  min: [-0.075, -0.075, -0.075]   # three wall layers outside [0, 4] x [0, 0.5] x [0, 2.6]
  max: [4.075, 0.575, 2.6]
particles:
  spacing: 0.025
  support_factor: 2.5
physics:
  rest_density: 1000
  eos:
    type: tait
    sound_speed: 60
  viscosity:
    type: muller
    mu: 20.0           # numerical viscosity: keeps the dynamic-boundary walls tight (docs/physics.md)
  gravity: [0, 0, -9.81]
solver:
  loop: two_pass
time:
  end: 1.0
output:
  snapshot_interval: 0.05
  diagnostics_interval: 0.01
blocks:
  - name: column
    kind: fluid
    shape: box
    min: [0, 0, 0]
    max: [1, 0.5, 2]
  - name: floor
    kind: solid
    shape: box
    min: [-0.075, -0.075, -0.075]
    max: [4.075, 0.575, 0]
  - name: wall_x0
    kind: solid
    shape: box
    min: [-0.075, -0.075, 0]
    max: [0, 0.575, 2.6]
  - name: wall_x1
    kind: solid
    shape: box
    min: [4, -0.075, 0]
    max: [4.075, 0.575, 2.6]
  - name: wall_y0
    kind: solid
    shape: box
    min: [0, -0.075, 0]
    max: [4, 0, 2.6]
  - name: wall_y1
    kind: solid
    shape: box
    min: [0, 0.5, 0]
    max: [4, 0.575, 2.6]
