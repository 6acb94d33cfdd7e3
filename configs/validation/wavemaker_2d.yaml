# The piston wave-maker validation (tools/validate.py --case wavemaker_2d, docs/validation.md):
# configs/wavemaker_2d.yaml at dx = 0.01 m (the wave height H = 6.4 cm over 6 spacings) with
# continuity density, Molteni's diffusion, a fifth of its artificial viscosity and a kernel
# support of 3 spacings (at 2.5 the wave lost 10-20 % of its height per metre: the case
# standing_wave_2d measures why). The case runs it for three periods (blocks.0.motion.period
# and .ramp set to T) and compares the wave height at each gauge, until the reflection from
# the beach's toe at 6 m can be back, with Biesel's H / S = 2 (cosh 2kd - 1) / (sinh 2kd + 2kd).
dimension: 2
domain: {min: [-0.2, -0.06], max: [9.06, 0.8]}
particles: {spacing: 0.01, support_factor: 3}
physics:
  kernel: wendland_c2
  eos: {type: tait, sound_speed: 15, gamma: 7}   # 10 x the longest wave's speed sqrt(g d)
  viscosity: {type: artificial, alpha: 0.01}     # a fifth of the shipped scene's
  density: {method: continuity, diffusion: molteni}
time: {end: 12}
output:
  snapshot_interval: 0   # the first and the last only: the gauges measure
  gauges_interval: 0.01
  gauges:
    - {name: h1, type: height, point: [1, 0]}
    - {name: h2, type: height, point: [2, 0]}
    - {name: h3, type: height, point: [3, 0]}
    - {name: h4, type: height, point: [4, 0]}
    - {name: h5, type: height, point: [5, 0]}
blocks:
  - name: piston
    kind: solid
    shape: box                           # 4 spacings thick, above the water's surface
    min: [-0.08, 0]
    max: [0, 0.7]
    motion: {type: oscillate, amplitude: [0.04, 0], period: 1.5, ramp: 1.5}
  - name: beach
    kind: solid
    shape: polygon                       # 1:5 from x = 6 m to the end wall, in steps of one
    # spacing up and five along: the surface that its lattice points make, so that the first
    # fluid layer lies half a spacing off every face (a straight 1:5 edge passes lattice
    # points: the fluid that settles on its staircase sank 0.16 dx below the edge)
    vertices: [[6, 0], [6, 0.02], [6.1, 0.02], [6.1, 0.04], [6.2, 0.04], [6.2, 0.06],
               [6.3, 0.06], [6.3, 0.08], [6.4, 0.08], [6.4, 0.1], [6.5, 0.1], [6.5, 0.12],
               [6.6, 0.12], [6.6, 0.14], [6.7, 0.14], [6.7, 0.16], [6.8, 0.16], [6.8, 0.18],
               [6.9, 0.18], [6.9, 0.2], [7, 0.2], [7, 0.22], [7.1, 0.22], [7.1, 0.24],
               [7.2, 0.24], [7.2, 0.26], [7.3, 0.26], [7.3, 0.28], [7.4, 0.28], [7.4, 0.3],
               [7.5, 0.3], [7.5, 0.32], [7.6, 0.32], [7.6, 0.34], [7.7, 0.34], [7.7, 0.36],
               [7.8, 0.36], [7.8, 0.38], [7.9, 0.38], [7.9, 0.4], [8, 0.4], [8, 0.42],
               [8.1, 0.42], [8.1, 0.44], [8.2, 0.44], [8.2, 0.46], [8.3, 0.46], [8.3, 0.48],
               [8.4, 0.48], [8.4, 0.5], [8.5, 0.5], [8.5, 0.52], [8.6, 0.52], [8.6, 0.54],
               [8.7, 0.54], [8.7, 0.56], [8.8, 0.56], [8.8, 0.58], [8.9, 0.58], [8.9, 0.6],
               [9, 0.6], [9, 0]]
  - name: floor
    kind: solid
    shape: box                           # under the piston's whole stroke
    min: [-0.2, -0.06]
    max: [9.06, 0]
  - name: end
    kind: solid
    shape: box
    min: [9, 0]
    max: [9.06, 0.8]
  - name: water
    kind: fluid
    shape: box
    min: [0, 0]
    max: [9, 0.3]
