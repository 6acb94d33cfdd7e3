# 2D dam break after Martin & Moyce (1952): a water column of width a = 1 m and height
# 2a = 2 m (n^2 = 2) collapses into a tank 4 m wide. Validation against their surge-front
# measurements: make validate (docs/validation.md).
dimension: 2
domain:
  min: [-0.06, -0.06]   # three wall layers outside the tank's interior [0, 4] x [0, 5]
  max: [4.06, 5.0]
particles:
  spacing: 0.02
  support_factor: 2.5
physics:
  rest_density: 1000
  eos:
    type: tait
    sound_speed: 60     # about 10 x the largest speed, sqrt(2 g 2a) = 6.3 m/s
    gamma: 7
  viscosity:
    type: artificial   # Monaghan (1992); keeps the dynamic-boundary walls tight (docs/physics.md)
    alpha: 0.3
  gravity: [0, -9.81]
solver:
  loop: two_pass
time:
  end: 1.5
output:
  snapshot_interval: 0.05
  diagnostics_interval: 0.01
  gauges_interval: 0.005
  gauges:               # read while the run goes, into gauges.csv (docs/output.md)
    - {name: p_wall, type: pressure, point: [4.0, 0.1]}  # the right wall's face, 0.1 m up
    - {name: h_column, type: height, point: [0.1, 0]}    # the column, near the left wall
    - {name: h_mid, type: height, point: [2.0, 0]}       # mid-tank
blocks:
  - name: column
    kind: fluid
    shape: box
    min: [0, 0]
    max: [1, 2]
  - name: floor
    kind: solid
    shape: box
    min: [-0.06, -0.06]
    max: [4.06, 0]
  - name: left_wall
    kind: solid
    shape: box
    min: [-0.06, 0]
    max: [0, 5.0]
  - name: right_wall
    kind: solid
    shape: box
    min: [4, 0]
    max: [4.06, 5.0]
