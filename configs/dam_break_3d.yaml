# 3D dam break: the Martin & Moyce column (a = 1 m long, 2a = 2 m high, 0.6 m across)
# in a tank 4 m long and 0.6 m wide, walls on every side but the top.
dimension: 3
domain:
  min: [-0.12, -0.12, -0.12]   # three wall layers outside [0, 4] x [0, 0.6] x [0, 3]
  max: [4.12, 0.72, 3.0]
particles:
  spacing: 0.04
  support_factor: 2.5
physics:
  kernel: wendland_c2  # the Müller set let fluid through wall_x1 at t = 0.9 s (tools/check_scenes.py)
  rest_density: 1000
  eos:
    type: tait
    sound_speed: 60     # about 10 x the largest speed, sqrt(2 g 2a) = 6.3 m/s
  viscosity:
    type: artificial   # Monaghan (1992); keeps the dynamic-boundary walls tight (docs/physics.md)
    alpha: 0.3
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
    max: [1, 0.6, 2]
  - name: floor
    kind: solid
    shape: box
    min: [-0.12, -0.12, -0.12]
    max: [4.12, 0.72, 0]
  - name: wall_x0
    kind: solid
    shape: box
    min: [-0.12, -0.12, 0]
    max: [0, 0.72, 3.0]
  - name: wall_x1
    kind: solid
    shape: box
    min: [4, -0.12, 0]
    max: [4.12, 0.72, 3.0]
  - name: wall_y0
    kind: solid
    shape: box
    min: [0, -0.12, 0]
    max: [4, 0, 3.0]
  - name: wall_y1
    kind: solid
    shape: box
    min: [0, 0.6, 0]
    max: [4, 0.72, 3.0]
