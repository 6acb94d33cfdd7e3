# Validation: 2D dam break against Martin & Moyce (1952) (make validate, docs/validation.md).
# Column a = 1 m wide, 2a high, tank 4 m; the run ends just after the surge front reaches the
# far wall (Z = 4 at T = t sqrt(2g/a) ~ 3.3, t ~ 0.75 s). Walls are 3 spacings thick;
# tools/validate.py rebuilds them (and the domain) for each spacing it runs.
dimension: 2
domain:
  min: [-0.06, -0.06]
  max: [4.06, 3.0]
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
    type: artificial   # as the shipped scene (Monaghan 1992, alpha 0.3)
    alpha: 0.3
  gravity: [0, -9.81]
solver:
  loop: two_pass
time:
  end: 0.75
output:
  snapshot_interval: 0.02
  diagnostics_interval: 0.01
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
    max: [0, 3.0]
  - name: right_wall
    kind: solid
    shape: box
    min: [4, 0]
    max: [4.06, 3.0]
