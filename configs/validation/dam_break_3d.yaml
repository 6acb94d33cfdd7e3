# Validation: 3D dam break to t = 1 s (make validate, docs/validation.md): no fluid particle
# may cross a wall plane or leave the domain; the surge front is reported. The shipped scene
# (configs/dam_break_3d.yaml) uses spacing 0.04 (80k particles, ~7 min on one core); this
# validation run uses 0.06 with walls 3 spacings thick so that make validate stays short.
dimension: 3
domain:
  min: [-0.18, -0.18, -0.18]
  max: [4.18, 0.78, 3.0]
particles:
  spacing: 0.06
  support_factor: 2.5
physics:
  kernel: wendland_c2  # the Müller set let fluid through wall_x1 at t = 0.9 s (tools/check_scenes.py)
  rest_density: 1000
  eos:
    type: tait
    sound_speed: 60
  viscosity:
    type: artificial   # as the shipped scene (Monaghan 1992, alpha 0.3)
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
    min: [-0.18, -0.18, -0.18]
    max: [4.18, 0.78, 0]
  - name: wall_x0
    kind: solid
    shape: box
    min: [-0.18, -0.18, 0]
    max: [0, 0.78, 3.0]
  - name: wall_x1
    kind: solid
    shape: box
    min: [4, -0.18, 0]
    max: [4.18, 0.78, 3.0]
  - name: wall_y0
    kind: solid
    shape: box
    min: [0, -0.18, 0]
    max: [4, 0, 3.0]
  - name: wall_y1
    kind: solid
    shape: box
    min: [0, 0.6, 0]
    max: [4, 0.78, 3.0]
