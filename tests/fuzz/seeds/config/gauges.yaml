#set output.gauges.2.type=height
#set output.gauges.2.point=[1.5,0]
# A 2D tank with run-time gauges (output.gauges): a probe, a named height gauge, and one
# appended by --set.
dimension: 2
domain: {min: [0, 0], max: [2, 1.5]}
particles: {spacing: 0.05}
time: {end: 0.01}
output:
  gauges_interval: 0.002
  gauges:
    - {name: p_floor, type: pressure, point: [0.3, 0.02]}
    - {name: h.left, type: height, point: [0.2, 0]}
blocks:
  - {name: column, kind: fluid, shape: box, min: [0, 0], max: [0.6, 1]}
