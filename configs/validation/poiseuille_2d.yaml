# Validation: 2D start-up Poiseuille flow (make validate, docs/validation.md), the case of
# Morris, Fox & Zhu (1997, J. Comput. Phys. 136:214, sec. 4.2): water between two plates at
# rest L = 1 mm apart, periodic along the plates, driven from rest by a body force
# F = 1e-4 m/s^2 along them, nu = 1e-6 m^2/s (Re = v_max L / nu = 0.0125). The velocity rises
# to the parabola F / (2 nu) y (L - y), v_max = F L^2 / (8 nu) = 1.25e-5 m/s, on the time
# scale L^2 / (pi^2 nu) = 0.1 s; tools/validate.py compares the profile at t = 0.1, 0.3 and
# 1 s with Morris's series solution (eq. 21) at L / dx = 10, 20, 40 and 80. The geometry below
# is the one of dx = L / 20; validate.py sets the walls (3 spacings thick) for each spacing.
dimension: 2
domain:
  min: [0, -1.5e-4]
  max: [5.0e-4, 1.15e-3]
  periodic: x
particles:
  spacing: 5.0e-5
  support_factor: 2.5
physics:
  # cubic spline: its viscous Laplacian on the lattice is within 1 % of the exact one at
  # support 2.5 dx, Wendland C2's 7 % low (docs/accuracy.md)
  kernel: cubic_spline
  rest_density: 1000
  eos:
    type: tait
    sound_speed: 0.01          # 800 v_max (max density error 8.5e-4 at L / dx = 40: the
                               # lattice sum of W, not the flow)
    clamp_negative: false      # confined flow: negative pressures are physical here
  viscosity:
    type: morris               # the laminar viscosity of the same paper (eq. 8)
    mu: 1.0e-3                 # nu = 1e-6 m^2/s
  wall:
    model: adami
    no_slip: true              # Adami, Hu & Adams 2012, eqs. 22-23 (docs/physics.md)
  gravity: [0, 0]
  body_force: [1.0e-4, 0]
time:
  end: 1.0
  integrator: leapfrog
output:
  snapshot_interval: 0.1
  diagnostics_interval: 0.01
blocks:
  - name: water
    kind: fluid
    shape: box
    min: [0, 0]
    max: [5.0e-4, 1.0e-3]
  - name: bottom_plate
    kind: solid
    shape: box
    min: [0, -1.5e-4]
    max: [5.0e-4, 0]
  - name: top_plate
    kind: solid
    shape: box
    min: [0, 1.0e-3]
    max: [5.0e-4, 1.15e-3]
