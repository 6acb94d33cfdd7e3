# A standing wave in a closed tank (tools/validate.py --case standing_wave_2d,
# docs/validation.md): the first sloshing mode of a tank L = 1.225 m long, water d = 0.3 m
# deep, released from rest with the surface d + a cos(pi x / L), a = 3 cm (a k = 0.077). Its
# wave number k = pi / L is that of the wave-maker flume's T = 1.5 s wave, so the damping per
# period here is the damping per wavelength there, without a piston or a beach. Linear theory:
# omega^2 = g k tanh(k d), T = 1.558 s, and no damping without viscosity. The physics is the
# wave-maker case's (continuity, Molteni, alpha = 0.01, c0 = 15 m/s); the case runs it at two
# kernel supports. The surface is a polygon of 61 points (made by the snippet in the case's
# docstring).
dimension: 2
domain: {min: [-0.06, -0.06], max: [1.285, 0.6]}
particles: {spacing: 0.01, support_factor: 3}
physics:
  kernel: wendland_c2
  eos: {type: tait, sound_speed: 15, gamma: 7}
  viscosity: {type: artificial, alpha: 0.01}
  density: {method: continuity, diffusion: molteni}
time: {end: 8}
output:
  snapshot_interval: 0
  gauges_interval: 0.005
  gauges:
    - {name: h0, type: height, point: [0.05, 0]}
blocks:
  - name: water
    kind: fluid
    shape: polygon
    vertices: [[0, 0], [1.225, 0], [1.225, 0.27], [1.20458, 0.270041],
               [1.18417, 0.270164], [1.16375, 0.270369], [1.14333, 0.270656], [1.12292, 0.271022],
               [1.1025, 0.271468], [1.08208, 0.271993], [1.06167, 0.272594], [1.04125, 0.27327],
               [1.02083, 0.274019], [1.00042, 0.27484], [0.98, 0.275729], [0.959583, 0.276686],
               [0.939167, 0.277706], [0.91875, 0.278787], [0.898333, 0.279926], [0.877917, 0.28112],
               [0.8575, 0.282366], [0.837083, 0.283661], [0.816667, 0.285], [0.79625, 0.28638],
               [0.775833, 0.287798], [0.755417, 0.289249], [0.735, 0.290729], [0.714583, 0.292235],
               [0.694167, 0.293763], [0.67375, 0.295307], [0.653333, 0.296864], [0.632917, 0.29843],
               [0.6125, 0.3], [0.592083, 0.30157], [0.571667, 0.303136], [0.55125, 0.304693],
               [0.530833, 0.306237], [0.510417, 0.307765], [0.49, 0.309271], [0.469583, 0.310751],
               [0.449167, 0.312202], [0.42875, 0.31362], [0.408333, 0.315], [0.387917, 0.316339],
               [0.3675, 0.317634], [0.347083, 0.31888], [0.326667, 0.320074], [0.30625, 0.321213],
               [0.285833, 0.322294], [0.265417, 0.323314], [0.245, 0.324271], [0.224583, 0.32516],
               [0.204167, 0.325981], [0.18375, 0.32673], [0.163333, 0.327406], [0.142917, 0.328007],
               [0.1225, 0.328532], [0.102083, 0.328978], [0.0816667, 0.329344], [0.06125, 0.329631],
               [0.0408333, 0.329836], [0.0204167, 0.329959], [0, 0.33]]
  - name: tank
    kind: solid
    shape: box
    min: [-0.06, -0.06]
    max: [1.285, 0.6]
    subtract: [inside]
  - name: inside
    kind: void
    shape: box
    min: [0, 0]
    max: [1.225, 0.6]
