#set blocks.1.axis=[0,1,1]
#set blocks.1.length=0.3
# A 3D tank with a tilted cylindrical obstacle and a water column (the cylinder shape).
dimension: 3
domain: {min: [0, 0, 0], max: [1, 0.5, 0.6]}
particles: {spacing: 0.05}
time: {end: 0.01}
blocks:
  - {name: column, kind: fluid, shape: box, min: [0, 0, 0], max: [0.3, 0.5, 0.4]}
  - {name: pile, kind: solid, shape: cylinder, center: [0.6, 0.25, 0.3], radius: 0.1,
     axis: [0, 0, 1], length: 0.6}
