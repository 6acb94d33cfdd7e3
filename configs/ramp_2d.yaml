# A 2D dam break onto a triangular ramp: a water column on a shallow pool, an obstacle and a
# tank, each a polygon (shape: polygon, 2D; docs/config.md). make check-scenes: no fluid in
# a wall, nothing lost.
dimension: 2
domain: {min: [-0.06, -0.06], max: [3.06, 3]}
particles: {spacing: 0.02, support_factor: 2.5}
physics:
  kernel: wendland_c2   # keeps the fluid off the ramp's thin toe (the cubic spline: 0.014 dx in)
  eos: {type: tait, sound_speed: 40, gamma: 7}
  viscosity: {type: artificial, alpha: 0.3}
time: {end: 1}
blocks:
  - name: ramp
    kind: solid
    shape: polygon                       # listed first: a lattice point belongs to the first block
    vertices: [[1.8, 0], [2.6, 0], [2.6, 0.5]]
  - name: tank
    kind: solid
    shape: polygon                       # floor and walls, 3 spacings thick
    vertices: [[-0.06, -0.06], [3.06, -0.06], [3.06, 3], [3, 3], [3, 0], [0, 0], [0, 3],
               [-0.06, 3]]
  - name: column
    kind: fluid
    shape: polygon                       # an L: a 0.6 m column on a 0.3 m pool, less the ramp
    vertices: [[0, 0], [3, 0], [3, 0.3], [0.6, 0.3], [0.6, 1.2], [0, 1.2]]
