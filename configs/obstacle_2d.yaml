# A 2D dam break against an obstacle on the floor, in a tank built as a shell: the tank is a
# box whose walls are its outer 3 layers (shell: 3), its top cut open by a void block; the
# shallow pool leaves out the obstacle's volume (subtract, which works in any order of the
# blocks). Gauges read the pressure on the obstacle's upstream face and the water height
# before and behind it. make check-scenes: no fluid in a wall, nothing lost.
dimension: 2
domain: {min: [-0.06, -0.06], max: [2.06, 1.5]}
particles: {spacing: 0.02, support_factor: 2.5}
physics:
  kernel: wendland_c2
  eos: {type: tait, sound_speed: 60, gamma: 7}   # at 40 one particle went 0.03 dx into the obstacle
  viscosity: {type: artificial, alpha: 0.3}
time: {end: 1.2}
output:
  gauges_interval: 0.005
  gauges:
    - {name: p_obstacle, type: pressure, point: [1.2, 0.05]}   # the obstacle's upstream face
    - {name: h_before, type: height, point: [0.8, 0]}
    - {name: h_behind, type: height, point: [1.6, 0]}
blocks:
  - name: open_top
    kind: void                       # listed first: the tank loses these lattice points
    shape: box
    min: [-0.06, 1.2]
    max: [2.06, 1.5]
  - name: tank
    kind: solid
    shape: box                       # floor and walls 3 layers thick, the inside left empty
    min: [-0.06, -0.06]
    max: [2.06, 1.5]
    shell: 3
  - name: column
    kind: fluid
    shape: box
    min: [0, 0]
    max: [0.5, 1]
  - name: pool
    kind: fluid
    shape: box                       # shallow water around the cylinder, less its volume
    min: [0.5, 0]
    max: [2, 0.12]
    subtract: [obstacle]
  - name: obstacle
    kind: solid
    shape: box
    min: [1.2, 0]
    max: [1.4, 0.24]
