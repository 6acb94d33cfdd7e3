#set blocks.1.vertices=[[1.2,0],[1.6,0],[1.4,0.5]]
# A 2D tank with an L-shaped water column and a triangular obstacle (the polygon shape).
dimension: 2
domain: {min: [0, 0], max: [2, 1.5]}
particles: {spacing: 0.05}
time: {end: 0.01}
blocks:
  - {name: column, kind: fluid, shape: polygon,
     vertices: [[0, 0], [0.8, 0], [0.8, 0.4], [0.4, 0.4], [0.4, 1.0], [0, 1.0]]}
  - {name: ramp, kind: solid, shape: polygon, vertices: [[1.0, 0], [2, 0], [2, 0.6]]}
