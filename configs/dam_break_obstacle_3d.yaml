# 3D dam break against a box obstacle: the geometry of SPHERIC benchmark test 2 (Kleefsman,
# Fekken, Veldman, Iwanowski & Buchner 2005, J. Comput. Phys. 206, 363-393; the MARIN
# experiment). A closed tank 3.22 x 1 x 1 m; a water column 1.228 x 1 x 0.55 m at its far end
# (x from 1.992 m), released at t = 0; the obstacle 0.161 x 0.403 x 0.161 m on the floor, its
# upstream face at x = 0.8245 m, centred across the tank, read from the mesh
# meshes/kleefsman_obstacle.stl (12 triangles in its own frame, placed by `translate`).
# Pressure probes P1-P4 on the obstacle's upstream face and P5-P8 on its top, height gauges
# H1-H4 along the tank's centre line, at the benchmark's positions. At the coarse spacing
# of 0.04 m, 3.22 m is not a whole number of spacings: the tank is modelled 3.24 m long and
# the column is 31 x 25 x 14 particles, 1.24 x 1 x 0.56 m from x = 2.0 m (the lattice rounds
# its sides to spacings); the obstacle is 4 x 11 x 4 particles. `make validate --case dam_break_obstacle_3d`
# runs it and checks that no fluid enters a wall and none is lost (docs/validation.md).
dimension: 3
domain:
  min: [-0.12, -0.12, -0.12]   # three wall layers outside the tank [0, 3.24] x [0, 1] x [0, 1]
  max: [3.36, 1.12, 1.12]
particles:
  spacing: 0.04
  support_factor: 2.5
physics:
  kernel: wendland_c2
  rest_density: 1000
  eos:
    type: tait
    sound_speed: 40      # about 10 x the front's speed, 2 sqrt(g 0.55) = 4.6 m/s
  viscosity:
    type: artificial     # Monaghan (1992), as configs/dam_break_3d.yaml
    alpha: 0.1
  gravity: [0, 0, -9.81]
time:
  end: 2.0
output:
  snapshot_interval: 0.1
  diagnostics_interval: 0.01
  gauges_interval: 0.005
  gauges:
    - {name: P1, type: pressure, point: [0.8245, 0.5, 0.021]}
    - {name: P2, type: pressure, point: [0.8245, 0.5, 0.061]}
    - {name: P3, type: pressure, point: [0.8245, 0.5, 0.101]}
    - {name: P4, type: pressure, point: [0.8245, 0.5, 0.141]}
    - {name: P5, type: pressure, point: [0.8045, 0.5, 0.161]}
    - {name: P6, type: pressure, point: [0.7645, 0.5, 0.161]}
    - {name: P7, type: pressure, point: [0.7245, 0.5, 0.161]}
    - {name: P8, type: pressure, point: [0.6845, 0.5, 0.161]}
    - {name: H1, type: height, point: [0.496, 0.5, 0]}
    - {name: H2, type: height, point: [0.992, 0.5, 0]}
    - {name: H3, type: height, point: [1.488, 0.5, 0]}
    - {name: H4, type: height, point: [2.638, 0.5, 0]}
blocks:
  - name: column
    kind: fluid
    shape: box
    min: [1.992, 0, 0]
    max: [3.24, 1, 0.55]
  - name: obstacle
    kind: solid
    shape: mesh
    path: meshes/kleefsman_obstacle.stl
    translate: [0.6635, 0.2985, 0]
  - name: tank
    kind: solid
    shape: box
    min: [-0.12, -0.12, -0.12]
    max: [3.36, 1.12, 1.12]
    shell: 3             # floor, roof and four walls, three layers thick, around the tank
