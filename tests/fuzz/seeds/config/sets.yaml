#set time.end=0.5
#set domain.max=[4,3]
#set blocks.0.radius=0.2
#set solver.loop=fused
# A small 2D dam break for the command-line tests: a 0.5 m x 1 m column in a 2 m tank at
# 0.05 m spacing (200 fluid particles), walls three spacings thick.
dimension: 2
domain:
  min: [-0.15, -0.15]
  max: [2.15, 2.0]
particles:
  spacing: 0.05
  support_factor: 2.5
physics:
  eos:
    type: tait
    sound_speed: 45
  viscosity:
    type: muller
    mu: 20.0
  gravity: [0, -9.81]
time:
  end: 0.02
output:
  snapshot_interval: 0.01
  diagnostics_interval: 0.005
blocks:
  - name: column
    kind: fluid
    shape: box
    min: [0, 0]
    max: [0.5, 1]
  - name: floor
    kind: solid
    shape: box
    min: [-0.15, -0.15]
    max: [2.15, 0]
  - name: left_wall
    kind: solid
    shape: box
    min: [-0.15, 0]
    max: [0, 2.0]
  - name: right_wall
    kind: solid
    shape: box
    min: [2, 0]
    max: [2.15, 2.0]
