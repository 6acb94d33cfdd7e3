/* config_schema.c: the schema tables of the config module, one per section of the file and one
 * for a block, and the defaults that depend on the rest of the config. The loader
 * (config_check.c), the writer and the reference (config_emit.c) and config_diff (config.c) all
 * walk these tables (the types are in config_internal.h). */
#include "config_internal.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* ---------------------------------------------------------------------------------------- */
/* Schema tables                                                                             */
/* ---------------------------------------------------------------------------------------- */

#define AT(field)                                                                                  \
	.offset = offsetof(struct config, field), .size = sizeof(((struct config *)0)->field)
#define BAT(field)                                                                                 \
	.offset = offsetof(struct config_block, field),                                            \
	.size = sizeof(((struct config_block *)0)->field)
/* a motion key of one or two motion types (cfg_entry.gate) */
#define MOTION_GATE(t)                                                                             \
	.gate = 1 + offsetof(struct config_block, motion.type), .gate_mask = 1u << CONFIG_MOTION_##t
#define MOTION_GATE2(t, u)                                                                         \
	.gate = 1 + offsetof(struct config_block, motion.type),                                    \
	.gate_mask = (1u << CONFIG_MOTION_##t) | (1u << CONFIG_MOTION_##u)

_Static_assert(sizeof(enum config_eos) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_viscosity) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_loop) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_kernel) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_integrator) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_flow) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_pressure_form) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_block_kind) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_density) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_shifting_speed) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_diffusion) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_wall_model) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_surface_tension) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_shape) == sizeof(int), "enums are stored as int");
_Static_assert(sizeof(enum config_gauge_type) == sizeof(int), "enums are stored as int");

static const char *const eos_names[] = { "linear", "tait", NULL };
static const char *const viscosity_names[] = { "none", "muller", "morris", "artificial", NULL };
const char *const config_kernel_names[] = { "muller", "cubic_spline", "wendland_c2", "wendland_c4",
					    NULL };
/* In bit order: the index of a choice is its axis mask (x = 1, y = 2, z = 4). */
static const char *const periodic_names[] = {
	"none", "x", "y", "xy", "z", "xz", "yz", "xyz", NULL
};
static const char *const loop_names[] = { "two_pass", "fused", NULL };
static const char *const integrator_names[] = { "symplectic_euler", "leapfrog", NULL };
static const char *const kind_names[] = { "fluid", "solid", "void", NULL };
const char *const config_shape_names[] = { "box",  "sphere", "cylinder", "polygon",
					   "file", "mesh",   NULL };
static const char *const flow_names[] = { "uniform", "taylor_green", NULL };
static const char *const motion_names[] = { "none", "oscillate", "rotate", "table", NULL };
static const char *const pressure_form_names[] = { "muller", "symmetric", "corrected", NULL };
static const char *const density_names[] = { "summation", "continuity", NULL };
static const char *const shifting_speed_names[] = { "local", "max", NULL };
static const char *const diffusion_names[] = { "none", "molteni", "fourtakas", NULL };
static const char *const wall_model_names[] = { "dynamic", "adami", NULL };
static const char *const surface_tension_names[] = { "none", "akinci", NULL };
static const char *const gauge_type_names[] = { "pressure", "height", NULL };

static int default_output_dir(const struct config *cfg, int block, void *field);
static int default_block_name(const struct config *cfg, int block, void *field);
static int default_gauge_name(const struct config *cfg, int gauge, void *field);

/* The schema tables are laid out by hand, a key per entry. */
/* clang-format off */
static const struct cfg_entry top_entries[] = {
	{ .key = "dimension", .type = CFG_INT, AT(dimension), .flags = CFG_REQUIRED | CFG_GE | CFG_LE,
	  .min = 2, .max = 3,
	  .doc = "Number of space dimensions; every vector in the file has this many components." },
};

static const struct cfg_entry domain_entries[] = {
	{ .key = "domain.min", .type = CFG_VECTOR, AT(domain_min), .flags = CFG_REQUIRED,
	  .units = "m", .doc = "Lower corner of the simulation box." },
	{ .key = "domain.max", .type = CFG_VECTOR, AT(domain_max), .flags = CFG_REQUIRED,
	  .units = "m",
	  .doc = "Upper corner of the simulation box; particles that leave the box are removed and "
		 "counted as lost." },
	{ .key = "domain.periodic", .type = CFG_ENUM, AT(periodic), .def = "none",
	  .choices = periodic_names,
	  .doc = "Periodic axes: a particle leaving through one face enters through the opposite "
		 "one, and neighbours are found across the seam. A periodic axis must be at least "
		 "3 kernel supports long." },
};

static const struct cfg_entry particles_entries[] = {
	{ .key = "particles.spacing", .type = CFG_DOUBLE, AT(spacing), .flags = CFG_REQUIRED | CFG_GT,
	  .min = 0, .units = "m",
	  .doc = "Lattice spacing dx of the initial particles; the particle mass is "
		 "rest_density * dx^dimension." },
	{ .key = "particles.support_factor", .type = CFG_DOUBLE, AT(support_factor),
	  .flags = CFG_GE | CFG_LE, .min = 1, .max = 6, .def = "2",
	  .doc = "Kernel support radius in lattice spacings: h = support_factor * spacing." },
};

static const struct cfg_entry physics_entries[] = {
	{ .key = "physics.kernel", .type = CFG_ENUM, AT(kernel), .def = "muller",
	  .choices = config_kernel_names,
	  .doc = "Smoothing kernel (docs/physics.md): `muller` (poly6 density, spiky gradient, "
		 "viscosity Laplacian; Muller et al. 2003), `cubic_spline` (Monaghan 1992), "
		 "`wendland_c2` or `wendland_c4` (Wendland 1995); the support radius is h in every "
		 "case." },
	{ .key = "physics.pressure_form", .type = CFG_ENUM, AT(pressure_form), .def = "symmetric",
	  .choices = pressure_form_names,
	  .doc = "Pressure force: `symmetric`, -sum m_b (p_a + p_b) / (rho_a rho_b) grad W, "
		 "which approximates grad p / rho; or `muller`, the same with (p_a + p_b) / 2 "
		 "(Muller et al. 2003, eq. 10), which approximates grad p / (2 rho), so that a "
		 "fluid at rest carries twice the hydrostatic pressure (docs/physics.md); or "
		 "`corrected`, -L_a sum m_b (p_b - p_a) / (rho_a rho_b) grad W with L_a the "
		 "inverse of sum_b V_b (x_b - x_a) grad W_ab (renormalised gradient, Bonet & Lok "
		 "1999), exact for a linear pressure field on any particle set, not momentum "
		 "conserving; with it the Laplacian viscosity (muller, morris) is normalised by "
		 "its discrete second moment, exact for a quadratic velocity field on a lattice." },
	{ .key = "physics.corrected_surface", .type = CFG_DOUBLE, AT(corrected_surface),
	  .flags = CFG_GE | CFG_LE, .min = 0, .max = 1, .def = "0",
	  .doc = "With `pressure_form: corrected`: a particle whose renormalisation matrix M_a = "
		 "sum_b V_b (x_b - x_a) grad W_ab has a smallest eigenvalue below this is taken to "
		 "be at or near a free surface (Marrone et al. 2010; 0.75 there, M is the identity "
		 "in the bulk) and takes the `symmetric` form and the plain Laplacian instead, "
		 "which carry the surface's p = 0; 0 corrects every particle. With it the "
		 "corrected form runs with continuity density at a free surface (docs/physics.md)." },
	{ .key = "physics.rest_density", .type = CFG_DOUBLE, AT(rest_density), .flags = CFG_GT,
	  .min = 0, .def = "1000", .units = "kg/m^3", .doc = "Rest density rho0 of the fluid." },
	{ .key = "physics.density.method", .type = CFG_ENUM, AT(density), .def = "summation",
	  .choices = density_names,
	  .doc = "How density is found: `summation`, rho_a = sum_b m_b W_ab every step (Muller et al. "
		 "2003, eq. 3); or `continuity`, drho_a/dt = sum_b m_b v_ab . grad W_ab integrated "
		 "in time with the velocities each step ends with (Monaghan 1992), which starts "
		 "from rho0, keeps a free surface's density at rho0 and allows `diffusion`; two "
		 "traversals per step, as summation (docs/physics.md)." },
	{ .key = "physics.density.diffusion", .type = CFG_ENUM, AT(diffusion), .def = "none",
	  .choices = diffusion_names,
	  .doc = "Density diffusion of the continuity equation (delta-SPH), which damps its "
		 "density noise: `none`; `molteni` (Molteni & Colagrossi 2009); `fourtakas` "
		 "(Fourtakas et al. 2019: the same without the hydrostatic density difference, so "
		 "still water stays in equilibrium). Needs `method: continuity`." },
	{ .key = "physics.density.delta", .type = CFG_DOUBLE, AT(diffusion_delta),
	  .flags = CFG_GE | CFG_LE, .min = 0, .max = 1, .def = "0.1",
	  .doc = "Coefficient delta of the density diffusion (0.1 is the usual value)." },
	{ .key = "physics.xsph.epsilon", .type = CFG_DOUBLE, AT(xsph_epsilon),
	  .flags = CFG_GE | CFG_LE, .min = 0, .max = 1, .def = "0",
	  .doc = "XSPH (Monaghan 1989): particles move with their velocity plus epsilon times the "
		 "kernel-weighted mean velocity difference to their fluid neighbours; 0 is off, "
		 "0.5 the usual value." },
	{ .key = "physics.shifting.coefficient", .type = CFG_DOUBLE, AT(shifting_coefficient),
	  .flags = CFG_GE | CFG_LE, .min = 0, .max = 10, .def = "0",
	  .doc = "Particle shifting (Lind et al. 2012): each step a fluid particle moves by "
		 "-A hs |v| dt grad C towards lower particle concentration, which keeps the "
		 "distribution regular (hs = h / 2); this is A, 0 is off, 1 to 6 in the paper." },
	{ .key = "physics.shifting.speed", .type = CFG_ENUM, AT(shifting_speed), .def = "local",
	  .choices = shifting_speed_names,
	  .doc = "The speed |v| in the shifting distance: `local`, the particle's own (Lind et al. "
		 "2012), or `max`, the largest fluid speed, for every particle (Xu et al. 2009), "
		 "which also regularises particles near stagnation points (Taylor-Green vortex)." },
	{ .key = "physics.shifting.surface_threshold", .type = CFG_DOUBLE, AT(shifting_threshold),
	  .flags = CFG_GE | CFG_LE, .min = 0, .max = 2, .def = "0.95",
	  .doc = "Particles whose Shepard sum sum_b V_b W_ab is below this are taken to be at a "
		 "free surface and not shifted (0 shifts every particle)." },
	{ .key = "physics.shifting.repulsion", .type = CFG_DOUBLE, AT(shifting_repulsion),
	  .flags = CFG_GE | CFG_LE, .min = 0, .max = 1, .def = "0",
	  .doc = "R of the delta+-SPH shift (Sun et al. 2017): each pair's term of grad C "
		 "weighted by 1 + R (W_ab / W(dx))^4, so that pairs closer than the spacing push "
		 "apart even where the concentration is uniform (a stretched lattice, which the "
		 "plain shift does not see); 0 is the plain shift, 0.2 in the paper." },
	{ .key = "physics.transport_velocity.background_pressure", .type = CFG_DOUBLE,
	  AT(transport_background), .flags = CFG_GE, .min = 0, .def = "0", .units = "Pa",
	  .doc = "Transport-velocity formulation (Adami, Hu & Adams 2013) for internal flows: "
		 "particles move with v plus the push of a uniform background pressure p_b, "
		 "-(p_b / m_a) sum_b (V_a^2 + V_b^2) grad W_ab over the step, which keeps them on "
		 "a near-uniform lattice, and the momentum equation gains the extra stress of "
		 "that motion; this is p_b, 0 is off, rho0 c0^2 in the paper. Needs summation "
		 "density and no free surface (refused at start where a fluid particle's summed "
		 "density is below 0.9 rho0), and replaces XSPH and shifting." },
	{ .key = "physics.eos.type", .type = CFG_ENUM, AT(eos), .def = "tait", .choices = eos_names,
	  .doc = "Equation of state: `linear` p = k (rho - rho0), or `tait` "
		 "p = B ((rho / rho0)^gamma - 1) with B = rho0 c0^2 / gamma." },
	{ .key = "physics.eos.stiffness", .type = CFG_DOUBLE, AT(eos_stiffness), .flags = CFG_GE,
	  .min = 0, .def = "1000", .units = "m^2/s^2",
	  .doc = "Stiffness k of the linear equation of state." },
	{ .key = "physics.eos.sound_speed", .type = CFG_DOUBLE, AT(eos_sound_speed), .flags = CFG_GE,
	  .min = 0, .def = "20", .units = "m/s",
	  .doc = "Numerical sound speed c0 of the Tait equation, also used by the CFL limit; 0 "
		 "derives it as 10 * `physics.eos.max_speed`." },
	{ .key = "physics.eos.max_speed", .type = CFG_DOUBLE, AT(eos_max_speed), .flags = CFG_GE,
	  .min = 0, .def = "0", .units = "m/s",
	  .doc = "Largest flow speed expected (for a dam break of height H about sqrt(2 g H)); "
		 "used when `sound_speed` is 0, so that density varies by about 1 %." },
	{ .key = "physics.eos.background_pressure", .type = CFG_DOUBLE,
	  AT(eos_background_pressure), .flags = CFG_GE, .min = 0, .def = "0", .units = "Pa",
	  .doc = "Constant added to every pressure (after the clamp); it changes no force in the "
		 "bulk but counters tensile clumping." },
	{ .key = "physics.eos.gamma", .type = CFG_DOUBLE, AT(eos_gamma), .flags = CFG_GE, .min = 1,
	  .def = "7", .doc = "Exponent of the Tait equation (7 for water)." },
	{ .key = "physics.eos.clamp_negative", .type = CFG_BOOL, AT(eos_clamp_negative),
	  .def = "true",
	  .doc = "Clamp negative pressures to zero (free surfaces, tensile instability)." },
	{ .key = "physics.viscosity.type", .type = CFG_ENUM, AT(viscosity), .def = "muller",
	  .choices = viscosity_names,
	  .doc = "Viscosity model: `none`; `muller` (the Laplacian viscosity of Muller et al. "
		 "2003); `morris` (the laminar viscosity of Morris et al. 1997, accurate for shear "
		 "flows); `artificial` (Monaghan 1992, alpha and beta)." },
	{ .key = "physics.viscosity.mu", .type = CFG_DOUBLE, AT(viscosity_mu), .flags = CFG_GE,
	  .min = 0, .def = "0.1", .units = "Pa s",
	  .doc = "Dynamic viscosity (`muller`, `morris`)." },
	{ .key = "physics.viscosity.alpha", .type = CFG_DOUBLE, AT(viscosity_alpha),
	  .flags = CFG_GE, .min = 0, .def = "0.1",
	  .doc = "Linear coefficient of the artificial viscosity (`artificial`)." },
	{ .key = "physics.viscosity.beta", .type = CFG_DOUBLE, AT(viscosity_beta), .flags = CFG_GE,
	  .min = 0, .def = "0",
	  .doc = "Quadratic coefficient of the artificial viscosity (`artificial`)." },
	{ .key = "physics.gravity", .type = CFG_VECTOR, AT(gravity), .flags = CFG_DEF_LAST_AXIS,
	  .def = "-9.81", .units = "m/s^2", .doc = "Gravitational acceleration." },
	{ .key = "physics.gravity_ramp", .type = CFG_DOUBLE, AT(gravity_ramp), .flags = CFG_GE,
	  .min = 0, .def = "0", .units = "s",
	  .doc = "Time T over which gravity (not `body_force`) is ramped in: scaled by "
		 "(1 - cos(pi t / T)) / 2 for t < T, by 1 after, so that still water settles "
		 "without a jolt; 0 applies full gravity from the start." },
	{ .key = "physics.body_force", .type = CFG_VECTOR, AT(body_force), .def = "0",
	  .units = "m/s^2",
	  .doc = "Constant acceleration on every fluid particle besides gravity, e.g. the pressure "
		 "gradient that drives a periodic channel flow." },
	{ .key = "physics.wall.model", .type = CFG_ENUM, AT(wall_model), .def = "dynamic",
	  .choices = wall_model_names,
	  .doc = "Pressure of solid particles (docs/physics.md): `dynamic`, the equation of state "
		 "of their summed density (Crespo et al. 2007); or `adami`, extrapolated from the "
		 "fluid around them with the hydrostatic correction (Adami, Hu & Adams 2012, "
		 "eq. 27), their density from the inverse equation of state (eq. 28). `adami` "
		 "needs `solver.loop: two_pass`." },
	{ .key = "physics.wall.no_slip", .type = CFG_BOOL, AT(wall_no_slip), .def = "false",
	  .doc = "With `model: adami`: the viscous term of fluid-wall pairs takes the wall's "
		 "no-slip velocity 2 v_wall - v~ instead of v_wall, v~ the fluid velocity "
		 "extrapolated to the wall particle (Adami, Hu & Adams 2012, eqs. 22-23), so that "
		 "the fluid velocity is zero at the wall surface, not half a spacing outside it "
		 "(docs/physics.md). Needs the `muller` or `morris` viscosity." },
	{ .key = "physics.surface_tension.model", .type = CFG_ENUM, AT(surface_tension),
	  .def = "none", .choices = surface_tension_names,
	  .doc = "Surface tension between fluid particles: `none`, or `akinci` (cohesion and "
		 "curvature terms of Akinci, Akinci & Teschner 2013, eqs. 1-6; docs/physics.md)." },
	{ .key = "physics.surface_tension.coefficient", .type = CFG_DOUBLE,
	  AT(surface_tension_coefficient), .flags = CFG_GE, .min = 0, .def = "0.05",
	  .units = "m^4/(kg s^2)",
	  .doc = "Akinci's gamma (`akinci`): the cohesion acceleration is gamma m_b C(r), so gamma "
		 "is in m^4/(kg s^2); the curvature term gamma (n_a - n_b) uses the same number "
		 "as in the paper, where it is an acceleration in m/s^2 (docs/physics.md). 0.05 "
		 "rounds a 0.2 m square of water in about 0.5 s." },
};

static const struct cfg_entry solver_entries[] = {
	{ .key = "solver.loop", .type = CFG_ENUM, AT(loop), .def = "two_pass", .choices = loop_names,
	  .doc = "Neighbour-loop strategy: `two_pass` (a density pass, then a force pass) or "
		 "`fused` (both in one pass)." },
	{ .key = "solver.verlet_skin", .type = CFG_DOUBLE, AT(verlet_skin),
	  .flags = CFG_GE | CFG_LE, .min = 0, .max = 1, .def = "0",
	  .doc = "Verlet lists: each particle keeps the list of particles within h (1 + skin) and "
		 "the lists and the cell sort are reused until a fluid particle has moved 0.45 skin "
		 "h (docs/physics.md); 0 sorts into cells and searches them every step. The same "
		 "physics either way (every pair within h is found), summed in another particle "
		 "order; memory grows with (1 + skin)^dim. A periodic axis must be at least "
		 "3 h (1 + skin) long; a particle that crosses a periodic face is wrapped at the "
		 "next build (snapshots show it wrapped)." },
};

static const struct cfg_entry time_entries[] = {
	{ .key = "time.integrator", .type = CFG_ENUM, AT(integrator), .def = "symplectic_euler",
	  .choices = integrator_names,
	  .doc = "`symplectic_euler` (v += dt a, then x += dt v; first order) or `leapfrog` "
		 "(kick-drift-kick: v += dt/2 a, x += dt v, new forces, v += dt/2 a; second "
		 "order)." },
	{ .key = "time.end", .type = CFG_DOUBLE, AT(t_end),
	  .flags = CFG_REQUIRED | CFG_GT | CFG_RESTARTABLE, .min = 0, .units = "s",
	  .doc = "Simulated time at which the run stops; a restart may extend it." },
	{ .key = "time.dt", .type = CFG_DOUBLE, AT(dt_fixed), .flags = CFG_GE, .min = 0, .def = "0",
	  .units = "s", .doc = "Fixed time step; 0 selects the adaptive step." },
	{ .key = "time.safety", .type = CFG_DOUBLE, AT(dt_safety), .flags = CFG_GT | CFG_LE, .min = 0,
	  .max = 1, .def = "0.25",
	  .doc = "Safety factor on the adaptive time-step limits (CFL, force, viscous)." },
	{ .key = "time.dt_max", .type = CFG_DOUBLE, AT(dt_max), .flags = CFG_GT, .min = 0,
	  .def = "1e-3", .units = "s", .doc = "Upper bound on the adaptive time step." },
};

static const struct cfg_entry output_entries[] = {
	{ .key = "output.dir", .type = CFG_STRING, AT(output_dir), .flags = CFG_RESTARTABLE,
	  .def_fn = default_output_dir,
	  .def_doc = "`out/<name>`, where name is the config file name without `.yaml` or `.yml`",
	  .doc = "Directory for snapshots, diagnostics and the resolved config." },
	{ .key = "output.snapshot_interval", .type = CFG_DOUBLE, AT(snapshot_interval),
	  .flags = CFG_GE | CFG_RESTARTABLE, .min = 0, .def = "0.05", .units = "s",
	  .doc = "Simulated time between snapshots, at k x interval; 0 writes only the first "
		 "and the last. A restart with another value goes on with its multiples from "
		 "the checkpoint's time." },
	{ .key = "output.diagnostics_interval", .type = CFG_DOUBLE, AT(diagnostics_interval),
	  .flags = CFG_GT | CFG_RESTARTABLE, .min = 0, .def = "0.01", .units = "s",
	  .doc = "Simulated time between rows of the diagnostics file." },
	{ .key = "output.progress_interval", .type = CFG_DOUBLE, AT(progress_interval),
	  .flags = CFG_GT | CFG_RESTARTABLE, .min = 0, .def = "10", .units = "s",
	  .doc = "Wall-clock time between progress lines in the log when not on a terminal." },
	{ .key = "output.gauges_interval", .type = CFG_DOUBLE, AT(gauges_interval),
	  .flags = CFG_GT | CFG_RESTARTABLE, .min = 0, .def = "0.01", .units = "s",
	  .doc = "Simulated time between rows of `gauges.csv` (with `output.gauges`); a row is "
		 "written at the first step at or after each k x interval." },
};

/* Each trigger that is on writes a checkpoint when it fires. */
static const struct cfg_entry checkpoint_entries[] = {
	{ .key = "checkpoint.every_steps", .type = CFG_INT, AT(checkpoint_every_steps),
	  .flags = CFG_GE | CFG_RESTARTABLE, .min = 0, .def = "0", .units = "steps",
	  .doc = "Time steps between checkpoints; 0 turns this trigger off." },
	{ .key = "checkpoint.interval", .type = CFG_DOUBLE, AT(checkpoint_interval),
	  .flags = CFG_GE | CFG_RESTARTABLE, .min = 0, .def = "0", .units = "s",
	  .doc = "Simulated time between checkpoints; 0 turns this trigger off." },
	{ .key = "checkpoint.every_wall_minutes", .type = CFG_DOUBLE,
	  AT(checkpoint_every_wall_minutes), .flags = CFG_GE | CFG_RESTARTABLE, .min = 0,
	  .def = "0", .units = "min",
	  .doc = "Wall-clock time between checkpoints; 0 turns this trigger off." },
	{ .key = "checkpoint.keep", .type = CFG_INT, AT(checkpoint_keep),
	  .flags = CFG_GE | CFG_RESTARTABLE, .min = 1, .def = "2",
	  .doc = "Number of checkpoints kept in the output folder: older ones are removed once a "
		 "newer one is complete." },
	{ .key = "checkpoint.at_end", .type = CFG_BOOL, AT(checkpoint_at_end),
	  .flags = CFG_RESTARTABLE, .def = "true",
	  .doc = "Write a checkpoint when the run reaches `time.end`, so that it can be extended." },
};

static const struct cfg_entry run_entries[] = {
	{ .key = "run.max_wall_time", .type = CFG_DOUBLE, AT(max_wall_time),
	  .flags = CFG_GE | CFG_RESTARTABLE, .min = 0, .def = "0", .units = "s",
	  .doc = "Wall-clock budget of one run (a batch job's limit): the run stops cleanly, with a "
		 "checkpoint, before it is spent; 0 sets no limit." },
};

/* Kind and shape come before the keys whose meaning depends on the shape. */
const struct cfg_entry config_block_entries[] = {
	{ .key = "name", .type = CFG_STRING, BAT(name), .def_fn = default_block_name,
	  .def_doc = "`block<i>`", .doc = "Name used in messages and output." },
	{ .key = "kind", .type = CFG_ENUM, BAT(kind), .flags = CFG_REQUIRED, .choices = kind_names,
	  .doc = "`fluid` particles move; `solid` particles stay put and form walls; `void` makes "
		 "no particles: a region that the blocks after it, or those that `subtract` it, "
		 "leave empty (a hole)." },
	{ .key = "shape", .type = CFG_ENUM, BAT(shape), .flags = CFG_REQUIRED,
	  .choices = config_shape_names,
	  .doc = "Region filled with particles on the lattice: `box`, `sphere` (a circle in 2D), "
		 "`cylinder` (3D), `polygon` (2D) or `mesh` (3D: a closed triangle mesh from an "
		 "STL or OBJ file, `path`, placed by `scale`, `rotate` and `translate`); or `file`: "
		 "the particles of a file, where they are (`path`)." },
	{ .key = "min", .type = CFG_VECTOR, BAT(min), .flags = CFG_BOX, .units = "m",
	  .doc = "Lower corner of the box." },
	{ .key = "max", .type = CFG_VECTOR, BAT(max), .flags = CFG_BOX, .units = "m",
	  .doc = "Upper corner of the box." },
	{ .key = "center", .type = CFG_VECTOR, BAT(center), .flags = CFG_SPHERE | CFG_CYLINDER,
	  .units = "m", .doc = "Centre of the sphere; for a cylinder, the midpoint of its axis." },
	{ .key = "radius", .type = CFG_DOUBLE, BAT(radius),
	  .flags = CFG_SPHERE | CFG_CYLINDER | CFG_GT, .min = 0, .units = "m",
	  .doc = "Radius of the sphere or the cylinder." },
	{ .key = "axis", .type = CFG_VECTOR, BAT(axis), .flags = CFG_CYLINDER,
	  .doc = "Direction of the cylinder's axis, e.g. `[0, 0, 1]`; any length but zero." },
	{ .key = "length", .type = CFG_DOUBLE, BAT(length), .flags = CFG_CYLINDER | CFG_GT, .min = 0,
	  .units = "m", .doc = "Length of the cylinder along its axis (`center` is its midpoint)." },
	{ .key = "vertices", .type = CFG_POINTS, BAT(polygon), .flags = CFG_POLYGON, .units = "m",
	  .doc = "Corners of the polygon in order around it, e.g. `[[0, 0], [1, 0], [0, 1]]`; "
		 "its edges may not cross. A lattice point on an edge belongs to it as to a box: "
		 "on a lower or left edge, not on an upper or right one." },
	{ .key = "path", .type = CFG_STRING, BAT(path), .flags = CFG_FILE | CFG_MESH,
	  .doc = "The file of a `file` or `mesh` block, relative to the config file's folder (the "
		 "resolved config holds it absolute). A mesh: `.stl` (binary, or ASCII from "
		 "`solid`) or `.obj` (`v` and `f` statements; faces of more than three corners "
		 "are split into fans from their first corner), a closed surface: every edge "
		 "shared by two triangles (or an even number), corners that coincide written "
		 "with the same coordinates; its inside is where a ray crosses it an odd number "
		 "of times, so the triangles' orientation does not matter. A lattice point "
		 "exactly on the surface may fall on either side. "
		 "A file block's: an sph-run snapshot (`.h5`: its fluid "
		 "particles for a fluid block, its solid ones for a solid block; positions, "
		 "velocities, densities), or CSV with a header line naming its columns, `x, y` "
		 "(`z` in 3D), and optionally `vx, vy` (`vz`) and `rho`, in any order, `#` lines "
		 "skipped. Every "
		 "particle must lie in the domain; each has the mass rho0 spacing^dimension; the "
		 "densities are the initial state of `density.method: continuity` (summation "
		 "computes its own). A file block claims no lattice points of other blocks. A restart "
		 "takes the particles from its checkpoint and does not read the file." },
	{ .key = "scale", .type = CFG_VECTOR, BAT(scale), .flags = CFG_MESH | CFG_GT, .min = 0,
	  .def = "1",
	  .doc = "Factors on the mesh file's coordinates, per axis, applied first: `0.001` for a "
		 "CAD export in millimetres." },
	{ .key = "rotate", .type = CFG_VECTOR, BAT(rotate), .flags = CFG_MESH, .def = "0",
	  .units = "degrees",
	  .doc = "Rotation of the scaled mesh about the file's origin: counter-clockwise about "
		 "x, then about y, then about z, by these angles (multiples of 90 are exact, so "
		 "that a quarter turn keeps faces on the lattice where they were)." },
	{ .key = "translate", .type = CFG_VECTOR, BAT(translate), .flags = CFG_MESH, .def = "0",
	  .units = "m", .doc = "Shift of the scaled and rotated mesh, applied last." },
	{ .key = "shell", .type = CFG_INT, BAT(shell), .flags = CFG_GE, .min = 0, .def = "0",
	  .units = "layers",
	  .doc = "N > 0: only the lattice points of the shape within N spacings of its surface, "
		 "a wall N layers thick around a hull that stays empty (a box's six faces, a "
		 "sphere's or cylinder's skin, a polygon's rim, a mesh's hull: the distance to "
		 "its nearest triangle); 0 fills the shape. Not for "
		 "`file`." },
	{ .key = "subtract", .type = CFG_NAMES, BAT(subtract), .def = "[]",
	  .doc = "Names of other blocks (any kind, any place in the list, `void` ones "
		 "included) whose volume this block leaves out: a box with an obstacle cut out, a "
		 "tank with a hole. (A block also loses the lattice points of the blocks before "
		 "it.) Not for `file`." },
	{ .key = "velocity", .type = CFG_VECTOR, BAT(velocity), .def = "0", .units = "m/s",
	  .doc = "Initial velocity of the block's particles (with `flow: taylor_green`, its x "
		 "component is the amplitude U); of a `file` block's, when its file has none." },
	{ .key = "flow", .type = CFG_ENUM, BAT(flow), .def = "uniform", .choices = flow_names,
	  .doc = "Initial velocity field: `uniform` (`velocity`), or `taylor_green`: "
		 "u = -U cos(kx) sin(ky), v = U sin(kx) cos(ky), k = 2 pi / L, L the domain extent "
		 "on x, coordinates from domain.min (2D; in 3D the same field in every z plane)." },

	/* motion.*: the keys of each motion type apply to it alone (gate, cfg_entry) */
	{ .key = "motion.type", .type = CFG_ENUM, BAT(motion.type), .def = "none",
	  .choices = motion_names,
	  .doc = "Prescribed motion of a solid block, as a rigid body (motion.h, docs/physics.md): "
		 "`none` (it stays put), `oscillate` (x = x0 + A (f(t) sin(2 pi t / T + phase) - "
		 "f(0) sin(phase)), a piston wave-maker), `rotate` (the same signal as an angle "
		 "about `center`, a flap paddle or a sloshing tank's roll) or `table` (a "
		 "piecewise-linear displacement from `path`). The wall particles' velocity enters "
		 "the viscosity, the continuity rate, the no-slip and the Adami wall pressure "
		 "(with the wall's acceleration). Solid blocks only." },
	{ .key = "motion.amplitude", .type = CFG_VECTOR, BAT(motion.amplitude),
	  .flags = CFG_REQUIRED, .units = "m", MOTION_GATE(OSCILLATE),
	  .doc = "`oscillate`: the displacement amplitude A, half the stroke, e.g. `[0.05, 0]`." },
	{ .key = "motion.angle", .type = CFG_DOUBLE, BAT(motion.angle), .flags = CFG_REQUIRED,
	  .units = "rad", MOTION_GATE(ROTATE),
	  .doc = "`rotate`: the angular amplitude, counter-clockwise about the axis." },
	{ .key = "motion.center", .type = CFG_VECTOR, BAT(motion.center), .flags = CFG_REQUIRED,
	  .units = "m", MOTION_GATE(ROTATE), .doc = "`rotate`: a point on the axis of rotation." },
	{ .key = "motion.axis", .type = CFG_VECTOR, BAT(motion.axis),
	  .flags = CFG_REQUIRED | CFG_3D_ONLY, MOTION_GATE(ROTATE),
	  .doc = "`rotate`, 3D only: the direction of the axis, any length but zero (in 2D the "
		 "rotation is in the plane)." },
	{ .key = "motion.period", .type = CFG_DOUBLE, BAT(motion.period),
	  .flags = CFG_REQUIRED | CFG_GT, .min = 0, .units = "s",
	  MOTION_GATE2(OSCILLATE, ROTATE), .doc = "`oscillate`, `rotate`: the period T." },
	{ .key = "motion.phase", .type = CFG_DOUBLE, BAT(motion.phase), .def = "0", .units = "rad",
	  MOTION_GATE2(OSCILLATE, ROTATE),
	  .doc = "`oscillate`, `rotate`: the phase; the block starts where the scene puts it "
		 "whatever the phase." },
	{ .key = "motion.ramp", .type = CFG_DOUBLE, BAT(motion.ramp), .flags = CFG_GE, .min = 0,
	  .def = "0", .units = "s", MOTION_GATE2(OSCILLATE, ROTATE),
	  .doc = "`oscillate`, `rotate`: the signal is multiplied by f(t) = (1 - cos(pi t / "
		 "ramp)) / 2 up to t = ramp, 1 after, so that the motion starts smoothly from "
		 "rest; 0: f = 1, the block starts at full speed." },
	{ .key = "motion.path", .type = CFG_STRING, BAT(motion.path), .flags = CFG_REQUIRED,
	  MOTION_GATE(TABLE),
	  .doc = "`table`: CSV relative to the config file's folder (absolute in the resolved "
		 "config), a header `t, x, y` (`z` in 3D) and one row per time, times increasing: "
		 "the displacement from the scene's position, linear between rows, the first "
		 "row's before it and the last's after it (the velocity is the slope; the "
		 "acceleration, for the Adami wall, 0). Read at the start and at each restart." },
};

#define GAT(field)                                                                                 \
	.offset = offsetof(struct config_gauge, field),                                            \
	.size = sizeof(((struct config_gauge *)0)->field)

static const struct cfg_entry gauge_entries[] = {
	{ .key = "name", .type = CFG_STRING, GAT(name), .def_fn = default_gauge_name,
	  .def_doc = "`gauge<i>`",
	  .doc = "Its column in `gauges.csv`: letters, digits, `_`, `-` and `.`, unique among the "
		 "gauges." },
	{ .key = "type", .type = CFG_ENUM, GAT(type), .flags = CFG_REQUIRED,
	  .choices = gauge_type_names,
	  .doc = "`pressure`: the fluid's pressure at `point`, interpolated from the fluid "
		 "particles within h (Shepard-normalised: sum_b V_b p_b W / sum_b V_b W, "
		 "V_b = m_b / rho_b), `nan` when none is; `height`: the elevation of the free "
		 "surface on the vertical line up from `point` along the last axis, where the fluid "
		 "volume fraction sum_b V_b W falls below 0.5 for the first time after reaching it "
		 "(docs/output.md)." },
	{ .key = "point", .type = CFG_VECTOR, GAT(point), .flags = CFG_REQUIRED, .units = "m",
	  .doc = "The probe point, or the foot of the height gauge's line; inside the domain." },
};

/* clang-format on */

const struct cfg_list config_lists[CFG_N_LISTS] = {
	[CFG_LIST_BLOCKS] = {
		.key = BLOCKS_KEY, .items_name = "blocks", .title = "`blocks`",
		.doc = "Required: a list of 1 to " CFG_STR(CONFIG_MAX_BLOCKS) " blocks, each a "
		       "region filled with particles on the lattice of spacing `particles.spacing`. "
		       "Keys marked for one shape are errors with the other (`radius` does not "
		       "apply to a box). A settled state starts another run (other physics, a "
		       "longer tank) from a block such as `{name: water, kind: fluid, shape: file, "
		       "path: ../out/settle/snapshot_0040.h5}` beside the walls' boxes. An obstacle "
		       "from a CAD export in millimetres: `{name: hull, kind: solid, shape: mesh, "
		       "path: meshes/hull.stl, scale: [0.001, 0.001, 0.001], rotate: [0, 0, 90], "
		       "translate: [2, 0.5, 0]}` (configs/dam_break_obstacle_3d.yaml ships one).",
		.entries = config_block_entries, .n_entries = N_OF(config_block_entries),
		.items = offsetof(struct config, blocks), .item_size = sizeof(struct config_block),
		.count = offsetof(struct config, n_blocks),
		.line = offsetof(struct config_block, line), .col = offsetof(struct config_block, col),
		.min = 1, .max = CONFIG_MAX_BLOCKS, .selector = offsetof(struct config_block, shape),
	},
	[CFG_LIST_GAUGES] = {
		.key = GAUGES_KEY, .items_name = "gauges", .title = "`output.gauges`",
		.doc = "Optional: up to " CFG_STR(CONFIG_MAX_GAUGES) " run-time gauges, measured "
		       "every `output.gauges_interval` and written to `gauges.csv` as one column "
		       "each (docs/output.md), so that a long run is measured without snapshots. "
		       "None: no file, and nothing is computed. For example "
		       "`gauges: [{name: p_wall, type: pressure, point: [1.6, 0.05]}, "
		       "{name: h_mid, type: height, point: [0.8, 0]}]` in `output`.",
		.entries = gauge_entries, .n_entries = N_OF(gauge_entries),
		.items = offsetof(struct config, gauges), .item_size = sizeof(struct config_gauge),
		.count = offsetof(struct config, n_gauges),
		.line = offsetof(struct config_gauge, line), .col = offsetof(struct config_gauge, col),
		.min = 0, .max = CONFIG_MAX_GAUGES, .selector = SIZE_MAX,
	},
};

const struct cfg_list *config_list_find(const char *key, size_t len)
{
	for (int l = 0; l < CFG_N_LISTS; l++)
		if (strlen(config_lists[l].key) == len &&
		    memcmp(config_lists[l].key, key, len) == 0)
			return &config_lists[l];
	return NULL;
}

const struct cfg_section config_sections[] = {
	{ "", "Top level", "", top_entries, N_OF(top_entries) },
	{ "domain", "`domain`", "The simulation box.", domain_entries, N_OF(domain_entries) },
	{ "particles", "`particles`", "The initial lattice and the kernel.", particles_entries,
	  N_OF(particles_entries) },
	{ "physics", "`physics`", "Fluid properties, equation of state, viscosity and gravity.",
	  physics_entries, N_OF(physics_entries) },
	{ "solver", "`solver`", "How the neighbour loops are organised.", solver_entries,
	  N_OF(solver_entries) },
	{ "time", "`time`", "Time stepping.", time_entries, N_OF(time_entries) },
	{ "output", "`output`", "What is written where, and how often.", output_entries,
	  N_OF(output_entries) },
	{ "checkpoint", "`checkpoint`",
	  "Checkpoints for restart (`sph-run --restart`): when they are written and how many are "
	  "kept. Each trigger that is on writes one when it fires.",
	  checkpoint_entries, N_OF(checkpoint_entries) },
	{ "run", "`run`", "Limits of one run in a batch queue.", run_entries, N_OF(run_entries) },
};

const size_t config_n_sections = N_OF(config_sections);
const size_t config_n_block_entries = N_OF(config_block_entries);

static int default_output_dir(const struct config *cfg, int block, void *field)
{
	(void)block;
	const char *base = strrchr(cfg->path, '/');
	base = base ? base + 1 : cfg->path;
	size_t len = strlen(base);
	static const char *const exts[] = { ".yaml", ".yml" };
	for (size_t i = 0; i < N_OF(exts); i++) {
		size_t n = strlen(exts[i]);
		if (len > n && strcmp(base + len - n, exts[i]) == 0) {
			len -= n;
			break;
		}
	}
	if (len == 0)
		return -1;
	int n = snprintf(field, sizeof(cfg->output_dir), "out/%.*s", (int)len, base);
	return n < 0 || (size_t)n >= sizeof(cfg->output_dir) ? -1 : 0;
}

static int default_block_name(const struct config *cfg, int block, void *field)
{
	snprintf(field, sizeof(cfg->blocks[0].name), "block%d", block);
	return 0;
}

static int default_gauge_name(const struct config *cfg, int gauge, void *field)
{
	snprintf(field, sizeof(cfg->gauges[0].name), "gauge%d", gauge);
	return 0;
}

_Static_assert(CFG_SPHERE == CFG_BOX << CONFIG_SHAPE_SPHERE &&
		       CFG_CYLINDER == CFG_BOX << CONFIG_SHAPE_CYLINDER &&
		       CFG_POLYGON == CFG_BOX << CONFIG_SHAPE_POLYGON &&
		       CFG_FILE == CFG_BOX << CONFIG_SHAPE_FILE &&
		       CFG_MESH == CFG_BOX << CONFIG_SHAPE_MESH,
	       "one flag bit per shape, in enum order");
unsigned config_shape_flag(int shape)
{
	return CFG_BOX << shape;
}
