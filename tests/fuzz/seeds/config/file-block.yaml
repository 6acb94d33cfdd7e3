#set blocks.0.path=tests/data/tiny_dam_2d.yaml
# A block of shape file; the --set points it at a YAML file (the fuzz harness reads from the
# repository root), so that the CSV reader's errors are reached.
dimension: 2
domain: {min: [0, 0], max: [2, 1.5]}
particles: {spacing: 0.05}
time: {end: 0.01}
blocks:
  - {name: water, kind: fluid, shape: file, path: missing.csv}
  - {name: floor, kind: solid, shape: box, min: [0, 0], max: [2, 0.15]}
