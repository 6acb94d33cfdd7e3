/* config.c: the YAML config loader, its validator, the resolved-config writer and the
 * reference generator.
 *
 * Three stages, kept apart:
 *  1. libyaml's event API builds a small node tree (scalar / sequence / mapping) in which every
 *     node remembers where it came from: a line and column of the file, or the --set override
 *     that made it.
 *  2. --set overrides are grafted onto that tree, so they meet exactly the same validator.
 *  3. The tree is checked against the schema tables below (one per section, one for a block)
 *     and each value is stored through its entry's offset into struct config. Every problem is
 *     collected, sorted by position and printed at the end; nothing stops at the first one.
 * The resolved YAML, the Markdown reference and config_diff walk the same tables, so a key
 * added to a table is parsed, validated, defaulted, written back, documented and compared on
 * restart with no other change. config_load_string runs the same stages on text held in
 * memory (the resolved config stored in a checkpoint).
 */
#include "config.h"
#include "log.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include <yaml.h>

/* ---------------------------------------------------------------------------------------- */
/* Schema tables                                                                             */
/* ---------------------------------------------------------------------------------------- */

enum cfg_type {
	CFG_DOUBLE, /* double */
	CFG_INT,    /* int */
	CFG_BOOL,   /* int, 0 or 1 */
	CFG_ENUM,   /* an enum stored as int; its value is the index into `choices` */
	CFG_STRING, /* char[size] */
	CFG_VECTOR, /* double[3]; `dimension` components are read, the others are 0 */
};

/* Entry flags. Bounds apply to numbers and to every component of a vector. */
#define CFG_REQUIRED 0x01u      /* no default: the key must be given */
#define CFG_GT 0x02u            /* value > min */
#define CFG_GE 0x04u            /* value >= min */
#define CFG_LT 0x08u            /* value < max */
#define CFG_LE 0x10u            /* value <= max */
#define CFG_BOX 0x20u           /* block key that applies to (and is required for) boxes only */
#define CFG_SPHERE 0x40u        /* ... spheres only */
#define CFG_DEF_LAST_AXIS 0x80u /* vector default: `def` on the last axis, 0 on the others */
#define CFG_RESTARTABLE 0x100u  /* may differ between a run and its restart (config_diff) */

/* Computes a default that depends on the rest of the config (`block` is the block index, or
 * -1 outside blocks). Returns 0, or -1 when no default can be made (the loader reports it). */
typedef int (*cfg_default_fn)(const struct config *cfg, int block, void *field);

/* One typed descriptor: everything the loader, the writer and the reference need to know. */
struct cfg_entry {
	const char *key; /* full dotted key ("physics.eos.type"); relative in the block table */
	enum cfg_type type;
	size_t offset; /* into struct config, or into struct config_block for block keys */
	size_t size;   /* of the field; for strings the buffer size, so the most is size - 1 */
	unsigned flags;
	double min, max;            /* bounds, used as the CFG_GT/GE/LT/LE flags say */
	const char *def;            /* default as YAML text; NULL when required or computed */
	cfg_default_fn def_fn;      /* computed default */
	const char *def_doc;        /* how a computed default is made, for the reference */
	const char *const *choices; /* enum names in enum order, NULL-terminated */
	const char *units;
	const char *doc;
};

struct cfg_section {
	const char *name;  /* "" for the top level */
	const char *title; /* Markdown heading */
	const char *doc;
	const struct cfg_entry *entries;
	size_t n_entries;
};

#define AT(field)                                                                                  \
	.offset = offsetof(struct config, field), .size = sizeof(((struct config *)0)->field)
#define BAT(field)                                                                                 \
	.offset = offsetof(struct config_block, field),                                            \
	.size = sizeof(((struct config_block *)0)->field)
#define N_OF(a) (sizeof(a) / sizeof((a)[0]))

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

static const char *const eos_names[] = { "linear", "tait", NULL };
static const char *const viscosity_names[] = { "none", "muller", "morris", "artificial", NULL };
static const char *const kernel_names[] = { "muller", "cubic_spline", "wendland_c2", "wendland_c4",
					    NULL };
/* In bit order: the index of a choice is its axis mask (x = 1, y = 2, z = 4). */
static const char *const periodic_names[] = {
	"none", "x", "y", "xy", "z", "xz", "yz", "xyz", NULL
};
static const char *const loop_names[] = { "two_pass", "fused", NULL };
static const char *const integrator_names[] = { "symplectic_euler", "leapfrog", NULL };
static const char *const kind_names[] = { "fluid", "solid", NULL };
static const char *const shape_names[] = { "box", "sphere", NULL };
static const char *const flow_names[] = { "uniform", "taylor_green", NULL };
static const char *const pressure_form_names[] = { "muller", "symmetric", NULL };
static const char *const density_names[] = { "summation", "continuity", NULL };
static const char *const shifting_speed_names[] = { "local", "max", NULL };
static const char *const diffusion_names[] = { "none", "molteni", "fourtakas", NULL };
static const char *const wall_model_names[] = { "dynamic", "adami", NULL };
static const char *const surface_tension_names[] = { "none", "akinci", NULL };

static int default_output_dir(const struct config *cfg, int block, void *field);
static int default_block_name(const struct config *cfg, int block, void *field);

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
	  .choices = kernel_names,
	  .doc = "Smoothing kernel (docs/physics.md): `muller` (poly6 density, spiky gradient, "
		 "viscosity Laplacian; Muller et al. 2003), `cubic_spline` (Monaghan 1992), "
		 "`wendland_c2` or `wendland_c4` (Wendland 1995); the support radius is h in every "
		 "case." },
	{ .key = "physics.pressure_form", .type = CFG_ENUM, AT(pressure_form), .def = "symmetric",
	  .choices = pressure_form_names,
	  .doc = "Pressure force: `symmetric`, -sum m_b (p_a + p_b) / (rho_a rho_b) grad W, "
		 "which approximates grad p / rho; or `muller`, the same with (p_a + p_b) / 2 "
		 "(Muller et al. 2003, eq. 10), which approximates grad p / (2 rho), so that a "
		 "fluid at rest carries twice the hydrostatic pressure (docs/physics.md)." },
	{ .key = "physics.rest_density", .type = CFG_DOUBLE, AT(rest_density), .flags = CFG_GT,
	  .min = 0, .def = "1000", .units = "kg/m^3", .doc = "Rest density rho0 of the fluid." },
	{ .key = "physics.density.method", .type = CFG_ENUM, AT(density), .def = "summation",
	  .choices = density_names,
	  .doc = "How density is found: `summation`, rho_a = sum_b m_b W_ab every step (Muller et al. "
		 "2003, eq. 3); or `continuity`, drho_a/dt = sum_b m_b v_ab . grad W_ab integrated "
		 "in time (Monaghan 1992), which starts from rho0, needs one neighbour traversal per "
		 "step and allows `diffusion` (docs/physics.md)." },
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
		 "order; memory grows with (1 + skin)^dim. Not with periodic axes." },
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
	  .doc = "Simulated time between snapshots; 0 writes only the first and the last." },
	{ .key = "output.diagnostics_interval", .type = CFG_DOUBLE, AT(diagnostics_interval),
	  .flags = CFG_GT | CFG_RESTARTABLE, .min = 0, .def = "0.01", .units = "s",
	  .doc = "Simulated time between rows of the diagnostics file." },
	{ .key = "output.progress_interval", .type = CFG_DOUBLE, AT(progress_interval),
	  .flags = CFG_GT | CFG_RESTARTABLE, .min = 0, .def = "10", .units = "s",
	  .doc = "Wall-clock time between progress lines in the log when not on a terminal." },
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
static const struct cfg_entry block_entries[] = {
	{ .key = "name", .type = CFG_STRING, BAT(name), .def_fn = default_block_name,
	  .def_doc = "`block<i>`", .doc = "Name used in messages and output." },
	{ .key = "kind", .type = CFG_ENUM, BAT(kind), .flags = CFG_REQUIRED, .choices = kind_names,
	  .doc = "`fluid` particles move; `solid` particles stay put and form walls." },
	{ .key = "shape", .type = CFG_ENUM, BAT(shape), .flags = CFG_REQUIRED,
	  .choices = shape_names,
	  .doc = "Region filled with particles on the lattice (`sphere` is a circle in 2D)." },
	{ .key = "min", .type = CFG_VECTOR, BAT(min), .flags = CFG_BOX, .units = "m",
	  .doc = "Lower corner of the box." },
	{ .key = "max", .type = CFG_VECTOR, BAT(max), .flags = CFG_BOX, .units = "m",
	  .doc = "Upper corner of the box." },
	{ .key = "center", .type = CFG_VECTOR, BAT(center), .flags = CFG_SPHERE, .units = "m",
	  .doc = "Centre of the sphere." },
	{ .key = "radius", .type = CFG_DOUBLE, BAT(radius), .flags = CFG_SPHERE | CFG_GT, .min = 0,
	  .units = "m", .doc = "Radius of the sphere." },
	{ .key = "velocity", .type = CFG_VECTOR, BAT(velocity), .def = "0", .units = "m/s",
	  .doc = "Initial velocity of the block's particles (with `flow: taylor_green`, its x "
		 "component is the amplitude U)." },
	{ .key = "flow", .type = CFG_ENUM, BAT(flow), .def = "uniform", .choices = flow_names,
	  .doc = "Initial velocity field: `uniform` (`velocity`), or `taylor_green`: "
		 "u = -U cos(kx) sin(ky), v = U sin(kx) cos(ky), k = 2 pi / L, L the domain extent "
		 "on x, coordinates from domain.min (2D; in 3D the same field in every z plane)." },
};

/* clang-format on */

static const struct cfg_section sections[] = {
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

/* The block list: required, 1 to CONFIG_MAX_BLOCKS mappings described by block_entries. */
#define BLOCKS_KEY "blocks"

/* A complete config, shown at the top of the reference (and loaded by the tests). */
static const char config_example[] = "dimension: 2\n"
				     "domain:\n"
				     "  min: [-0.06, -0.06]\n"
				     "  max: [4.06, 3]\n"
				     "particles:\n"
				     "  spacing: 0.02\n"
				     "physics:\n"
				     "  eos:\n"
				     "    type: tait\n"
				     "    sound_speed: 40\n"
				     "  viscosity:\n"
				     "    mu: 0.05\n"
				     "time:\n"
				     "  end: 2.0\n"
				     "output:\n"
				     "  snapshot_interval: 0.02\n"
				     "blocks:\n"
				     "  - name: column\n"
				     "    kind: fluid\n"
				     "    shape: box\n"
				     "    min: [0, 0]\n"
				     "    max: [1, 2]\n"
				     "  - name: floor\n"
				     "    kind: solid\n"
				     "    shape: box\n"
				     "    min: [-0.06, -0.06]\n"
				     "    max: [4.06, 0]\n"
				     "  - name: drop\n"
				     "    kind: fluid\n"
				     "    shape: sphere\n"
				     "    center: [3, 2]\n"
				     "    radius: 0.25\n"
				     "    velocity: [0, -1]\n";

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

/* ---------------------------------------------------------------------------------------- */
/* Small helpers                                                                             */
/* ---------------------------------------------------------------------------------------- */

struct sbuf {
	char *s;
	size_t len, cap;
};

static void sbuf_printf(struct sbuf *b, const char *fmt, ...) SPH_PRINTF(2, 3);

static void sbuf_printf(struct sbuf *b, const char *fmt, ...)
{
	va_list ap, ap2;
	va_start(ap, fmt);
	va_copy(ap2, ap);
	int n = vsnprintf(NULL, 0, fmt, ap);
	va_end(ap);
	SPH_ASSERT(n >= 0);
	if (b->len + (size_t)n + 1 > b->cap) {
		b->cap = (b->len + (size_t)n + 1) * 2;
		b->s = sph_realloc(b->s, b->cap, "config text");
	}
	vsnprintf(b->s + b->len, b->cap - b->len, fmt, ap2);
	va_end(ap2);
	b->len += (size_t)n;
}

/* `v` as "%.17g" writes it, so that it reads back exactly, but without the noise digits:
 * the fewest significant digits that still read back as `v` ("0.1", not
 * "0.10000000000000001"), and an exponent only where "%.17g" has one ("1000", not "1e+03"). */
static void fmt_double(char *buf, size_t size, double v)
{
	char full[32];
	snprintf(full, sizeof(full), "%.17g", v);
	bool exp = strchr(full, 'e') != NULL;
	for (int prec = 1; prec < 17; prec++) {
		snprintf(buf, size, "%.*g", prec, v);
		if (strtod(buf, NULL) == v && (strchr(buf, 'e') != NULL) == exp)
			return;
	}
	snprintf(buf, size, "%s", full);
}

/* Optimal-string-alignment distance (Levenshtein plus adjacent transpositions), or a large
 * number for strings too long to be worth a hint. */
static int edit_distance(const char *a, const char *b)
{
	enum { MAXLEN = 63 };
	size_t la = strlen(a), lb = strlen(b);
	if (la > MAXLEN || lb > MAXLEN)
		return 1000;
	int d[MAXLEN + 1][MAXLEN + 1];
	for (size_t i = 0; i <= la; i++)
		d[i][0] = (int)i;
	for (size_t j = 0; j <= lb; j++)
		d[0][j] = (int)j;
	for (size_t i = 1; i <= la; i++) {
		for (size_t j = 1; j <= lb; j++) {
			int cost = tolower((unsigned char)a[i - 1]) !=
				   tolower((unsigned char)b[j - 1]);
			int best = d[i - 1][j] + 1;
			if (d[i][j - 1] + 1 < best)
				best = d[i][j - 1] + 1;
			if (d[i - 1][j - 1] + cost < best)
				best = d[i - 1][j - 1] + cost;
			if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] &&
			    d[i - 2][j - 2] + 1 < best)
				best = d[i - 2][j - 2] + 1;
			d[i][j] = best;
		}
	}
	return d[la][lb];
}

/* Keeps the closest candidate within hint range: at most 2 edits, and fewer edits than the
 * candidate has characters (so "xy" does not suggest "mu"). */
struct hint {
	const char *best;
	size_t best_len;
	int best_d;
};

static void hint_consider(struct hint *h, const char *word, const char *cand, size_t cand_len)
{
	char buf[64];
	if (cand_len >= sizeof(buf))
		return;
	memcpy(buf, cand, cand_len);
	buf[cand_len] = '\0';
	int d = edit_distance(word, buf);
	if (d > 2 || (size_t)d >= cand_len || (h->best && d >= h->best_d))
		return;
	h->best = cand;
	h->best_len = cand_len;
	h->best_d = d;
}

/* " (did you mean 'x'?)" or "". */
static const char *hint_text(const struct hint *h, char *buf, size_t size)
{
	if (!h->best)
		return "";
	snprintf(buf, size, " (did you mean '%.*s'?)", (int)h->best_len, h->best);
	return buf;
}

static bool parse_double(const char *s, size_t len, double *out)
{
	if (len == 0 || isspace((unsigned char)s[0]))
		return false;
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (end != s + len || !isfinite(v))
		return false;
	*out = v;
	return true;
}

static bool parse_int(const char *s, size_t len, int *out)
{
	if (len == 0 || isspace((unsigned char)s[0]))
		return false;
	char *end;
	errno = 0;
	long v = strtol(s, &end, 10);
	if (end != s + len || errno == ERANGE || v < INT32_MIN || v > INT32_MAX)
		return false;
	*out = (int)v;
	return true;
}

static bool parse_bool(const char *s, size_t len, int *out)
{
	static const char *const yes[] = { "true", "yes", "on" };
	static const char *const no[] = { "false", "no", "off" };
	for (size_t i = 0; i < N_OF(yes); i++) {
		if (len == strlen(yes[i]) && strncasecmp(s, yes[i], len) == 0) {
			*out = 1;
			return true;
		}
		if (len == strlen(no[i]) && strncasecmp(s, no[i], len) == 0) {
			*out = 0;
			return true;
		}
	}
	return false;
}

static int enum_index(const char *const *choices, const char *s, size_t len)
{
	for (int i = 0; choices[i]; i++)
		if (strlen(choices[i]) == len && memcmp(choices[i], s, len) == 0)
			return i;
	return -1;
}

static unsigned shape_flag(int shape)
{
	return shape == CONFIG_SHAPE_BOX ? CFG_BOX : CFG_SPHERE;
}

static const char axis_names[] = "xyz";

/* ---------------------------------------------------------------------------------------- */
/* The node tree                                                                             */
/* ---------------------------------------------------------------------------------------- */

enum cnode_type { CNODE_SCALAR, CNODE_SEQUENCE, CNODE_MAPPING };

/* One node of the parsed document. A mapping keeps its keys and values interleaved in `items`
 * (key 2i, value 2i + 1); a sequence keeps its entries. */
struct cnode {
	enum cnode_type type;
	int origin;    /* 0: the file; k > 0: the k-th --set override */
	int line, col; /* 1-based in the file; 0 for nodes from an override */
	char *text;    /* scalar value, NUL-terminated (a quoted "\0" inside ends it early) */
	size_t len;
	bool plain; /* scalar written without quotes, so that ``, `~` and `null` mean nothing */
	struct cnode **items;
	int n, cap;
};

#define TREE_MAX_DEPTH 64

static struct cnode *node_new(enum cnode_type type, int origin, int line, int col)
{
	struct cnode *n = sph_calloc(1, sizeof(*n), "config node");
	n->type = type;
	n->origin = origin;
	n->line = origin ? 0 : line;
	n->col = origin ? 0 : col;
	return n;
}

static struct cnode *node_scalar(int origin, int line, int col, const char *text, size_t len,
				 bool plain)
{
	struct cnode *n = node_new(CNODE_SCALAR, origin, line, col);
	n->text = sph_malloc(len + 1, "config value");
	memcpy(n->text, text, len);
	n->text[len] = '\0';
	n->len = len;
	n->plain = plain;
	return n;
}

static void node_append(struct cnode *parent, struct cnode *child)
{
	if (parent->n == parent->cap) {
		parent->cap = parent->cap ? 2 * parent->cap : 8;
		parent->items =
			sph_realloc(parent->items, (size_t)parent->cap * sizeof(*parent->items),
				    "config node list");
	}
	parent->items[parent->n++] = child;
}

static void node_free(struct cnode *n)
{
	if (!n)
		return;
	for (int i = 0; i < n->n; i++)
		node_free(n->items[i]);
	free(n->items);
	free(n->text);
	free(n);
}

static bool node_is_null(const struct cnode *n)
{
	if (n->type != CNODE_SCALAR || !n->plain)
		return false;
	return n->len == 0 || strcmp(n->text, "~") == 0 || strcmp(n->text, "null") == 0 ||
	       strcmp(n->text, "Null") == 0 || strcmp(n->text, "NULL") == 0;
}

/* The scalar's text for a message: cut at a newline or after 40 characters. */
static const char *node_text(const struct cnode *n, char *buf, size_t size)
{
	size_t len = strcspn(n->text, "\n");
	bool cut = len < n->len;
	if (len > 40) {
		len = 40;
		cut = true;
	}
	snprintf(buf, size, "%.*s%s", (int)len, n->text, cut ? "..." : "");
	return buf;
}

/* What a node is, for "expected X, got Y". */
static const char *node_describe(const struct cnode *n, char *buf, size_t size)
{
	if (n->type == CNODE_SEQUENCE)
		return "a list";
	if (n->type == CNODE_MAPPING)
		return "a mapping";
	if (node_is_null(n))
		return "nothing";
	char t[64];
	snprintf(buf, size, "'%s'", node_text(n, t, sizeof(t)));
	return buf;
}

static bool key_is(const struct cnode *k, const char *s, size_t len)
{
	return k->type == CNODE_SCALAR && k->len == len && memcmp(k->text, s, len) == 0;
}

/* Finds the value at dotted `key` below `map` (the first of duplicate keys). Returns it, with
 * its key node in *key_node; or NULL, and then *where is the node to blame for the missing key
 * (the innermost mapping on the way, or the key of an empty section), or NULL when a node on
 * the way is not a mapping (that is reported elsewhere). */
static struct cnode *tree_lookup(struct cnode *map, const char *key, struct cnode **key_node,
				 const struct cnode **where)
{
	const struct cnode *prev_key = NULL;
	struct cnode *n = map;
	for (const char *s = key;;) {
		const char *dot = strchr(s, '.');
		size_t len = dot ? (size_t)(dot - s) : strlen(s);
		if (n->type != CNODE_MAPPING) {
			*where = node_is_null(n) ? prev_key : NULL;
			return NULL;
		}
		struct cnode *k = NULL, *v = NULL;
		for (int i = 0; i + 1 < n->n; i += 2) {
			if (key_is(n->items[i], s, len)) {
				k = n->items[i];
				v = n->items[i + 1];
				break;
			}
		}
		if (!v) {
			*where = n;
			return NULL;
		}
		if (!dot) {
			*key_node = k;
			return v;
		}
		prev_key = k;
		n = v;
		s = dot + 1;
	}
}

/* ---------------------------------------------------------------------------------------- */
/* Diagnostics                                                                               */
/* ---------------------------------------------------------------------------------------- */

struct diag {
	int origin, line, col; /* as in struct cnode; line 0 in the file: no position */
	int seq;               /* report order, to keep the sort stable */
	bool warning;
	char *msg;
};

struct ctx {
	const char *path; /* the file, or the name that stands for `text` in messages */
	const char *text; /* the config itself (config_load_string), or NULL to read `path` */
	const struct config_override *over;
	struct config *cfg;
	struct cnode *root;
	struct cnode *block_nodes[CONFIG_MAX_BLOCKS];
	int dim; /* 0 while `dimension` is unknown or invalid */
	int n_errors;
	struct diag *diags;
	int n_diags, cap_diags;
	/* ok[i] is set when the field at byte offset i of struct config holds a valid value:
	 * the cross-checks look only at fields that passed their own checks, so one mistake does
	 * not cascade into several messages. */
	unsigned char ok[sizeof(struct config)];
};

static void diag_add(struct ctx *c, int origin, int line, int col, bool warning, const char *fmt,
		     va_list ap) SPH_PRINTF(6, 0);

static void diag_add(struct ctx *c, int origin, int line, int col, bool warning, const char *fmt,
		     va_list ap)
{
	va_list ap2;
	va_copy(ap2, ap);
	int n = vsnprintf(NULL, 0, fmt, ap);
	SPH_ASSERT(n >= 0);
	char *msg = sph_malloc((size_t)n + 1, "config message");
	vsnprintf(msg, (size_t)n + 1, fmt, ap2);
	va_end(ap2);
	if (c->n_diags == c->cap_diags) {
		c->cap_diags = c->cap_diags ? 2 * c->cap_diags : 16;
		c->diags = sph_realloc(c->diags, (size_t)c->cap_diags * sizeof(*c->diags),
				       "config messages");
	}
	c->diags[c->n_diags] = (struct diag){ .origin = origin,
					      .line = line,
					      .col = col,
					      .seq = c->n_diags,
					      .warning = warning,
					      .msg = msg };
	c->n_diags++;
	if (!warning)
		c->n_errors++;
}

static void error_origin(struct ctx *c, int origin, int line, int col, const char *fmt, ...)
	SPH_PRINTF(5, 6);
static void error_at(struct ctx *c, const struct cnode *at, const char *fmt, ...) SPH_PRINTF(3, 4);
static void warning_at(struct ctx *c, const struct cnode *at, const char *fmt, ...)
	SPH_PRINTF(3, 4);

static void error_origin(struct ctx *c, int origin, int line, int col, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	diag_add(c, origin, line, col, false, fmt, ap);
	va_end(ap);
}

static void error_at(struct ctx *c, const struct cnode *at, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	diag_add(c, at->origin, at->line, at->col, false, fmt, ap);
	va_end(ap);
}

static void warning_at(struct ctx *c, const struct cnode *at, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	diag_add(c, at->origin, at->line, at->col, true, fmt, ap);
	va_end(ap);
}

static int diag_cmp(const void *pa, const void *pb)
{
	const struct diag *a = pa, *b = pb;
	if (a->origin != b->origin)
		return a->origin < b->origin ? -1 : 1;
	if (a->line != b->line)
		return a->line < b->line ? -1 : 1;
	if (a->col != b->col)
		return a->col < b->col ? -1 : 1;
	return a->seq < b->seq ? -1 : a->seq > b->seq;
}

/* Prints the messages, file positions first in order, then the overrides in command-line
 * order. */
static void diags_print(struct ctx *c)
{
	if (c->n_diags > 1)
		qsort(c->diags, (size_t)c->n_diags, sizeof(*c->diags), diag_cmp);
	for (int i = 0; i < c->n_diags; i++) {
		const struct diag *d = &c->diags[i];
		const char *sev = d->warning ? "warning" : "error";
		if (d->origin > 0)
			fprintf(stderr, "--set %s: %s: %s\n", c->over[d->origin - 1].text, sev,
				d->msg);
		else if (d->line > 0)
			fprintf(stderr, "%s:%d:%d: %s: %s\n", c->path, d->line, d->col, sev,
				d->msg);
		else
			fprintf(stderr, "%s: %s: %s\n", c->path, sev, d->msg);
	}
	fflush(stderr);
}

static void diags_free(struct ctx *c)
{
	for (int i = 0; i < c->n_diags; i++)
		free(c->diags[i].msg);
	free(c->diags);
}

static void mark_ok(struct ctx *c, const void *field)
{
	size_t off = (size_t)((const char *)field - (const char *)c->cfg);
	SPH_ASSERT(off < sizeof(c->ok));
	c->ok[off] = 1;
}

static bool field_ok(const struct ctx *c, const void *field)
{
	return c->ok[(size_t)((const char *)field - (const char *)c->cfg)];
}

/* ---------------------------------------------------------------------------------------- */
/* Parsing                                                                                   */
/* ---------------------------------------------------------------------------------------- */

/* Builds the tree of the one document in `p`; nodes get `origin` (0 for the file). Returns the
 * root, NULL for an empty stream, or NULL with *failed set after reporting a syntax error. */
static struct cnode *tree_parse(struct ctx *c, yaml_parser_t *p, int origin, const char *what,
				bool *failed)
{
	struct cnode *stack[TREE_MAX_DEPTH];
	int depth = 0, docs = 0;
	struct cnode *root = NULL;

	*failed = false;
	for (;;) {
		yaml_event_t ev;
		if (!yaml_parser_parse(p, &ev)) {
			error_origin(c, origin, (int)p->problem_mark.line + 1,
				     (int)p->problem_mark.column + 1, "%s%s", what,
				     p->problem ? p->problem : "invalid YAML");
			goto out_fail;
		}
		int line = (int)ev.start_mark.line + 1, col = (int)ev.start_mark.column + 1;
		struct cnode *n = NULL;
		switch (ev.type) {
		case YAML_STREAM_END_EVENT:
			yaml_event_delete(&ev);
			return root;
		case YAML_DOCUMENT_START_EVENT:
			if (++docs > 1) {
				error_origin(c, origin, line, col,
					     "%sonly one YAML document is allowed", what);
				yaml_event_delete(&ev);
				goto out_fail;
			}
			break;
		case YAML_ALIAS_EVENT:
			error_origin(c, origin, line, col, "%saliases (*%s) are not supported",
				     what, (const char *)ev.data.alias.anchor);
			n = node_scalar(origin, line, col, "", 0, true);
			break;
		case YAML_SCALAR_EVENT:
			n = node_scalar(origin, line, col, (const char *)ev.data.scalar.value,
					ev.data.scalar.length,
					ev.data.scalar.style == YAML_PLAIN_SCALAR_STYLE);
			break;
		case YAML_SEQUENCE_START_EVENT:
			n = node_new(CNODE_SEQUENCE, origin, line, col);
			break;
		case YAML_MAPPING_START_EVENT:
			n = node_new(CNODE_MAPPING, origin, line, col);
			break;
		case YAML_SEQUENCE_END_EVENT:
		case YAML_MAPPING_END_EVENT:
			depth--;
			break;
		default:
			break;
		}
		yaml_event_delete(&ev);
		if (!n)
			continue;
		if (depth == 0) {
			root = n;
		} else {
			struct cnode *parent = stack[depth - 1];
			if (parent->type == CNODE_MAPPING && parent->n % 2 == 0 &&
			    n->type != CNODE_SCALAR)
				error_origin(c, origin, line, col, "%smapping keys must be scalars",
					     what);
			node_append(parent, n);
		}
		if (n->type != CNODE_SCALAR) {
			if (depth == TREE_MAX_DEPTH) {
				error_origin(c, origin, line, col, "%snested deeper than %d levels",
					     what, TREE_MAX_DEPTH);
				goto out_fail;
			}
			stack[depth++] = n;
		}
	}

out_fail:
	node_free(root);
	*failed = true;
	return NULL;
}

static struct cnode *parse_file(struct ctx *c, bool *failed)
{
	if (c->text) {
		yaml_parser_t p;
		if (!yaml_parser_initialize(&p))
			log_fatal(SPH_EXIT_IO, "out of memory initialising the YAML parser");
		yaml_parser_set_input_string(&p, (const unsigned char *)c->text, strlen(c->text));
		struct cnode *root = tree_parse(c, &p, 0, "", failed);
		yaml_parser_delete(&p);
		return root;
	}

	FILE *f = fopen(c->path, "rb");
	if (!f) {
		error_origin(c, 0, 0, 0, "cannot open: %s", strerror(errno));
		*failed = true;
		return NULL;
	}
	yaml_parser_t p;
	if (!yaml_parser_initialize(&p))
		log_fatal(SPH_EXIT_IO, "out of memory initialising the YAML parser");
	yaml_parser_set_input_file(&p, f);
	struct cnode *root = tree_parse(c, &p, 0, "", failed);
	yaml_parser_delete(&p);
	fclose(f);
	return root;
}

/* ---------------------------------------------------------------------------------------- */
/* Overrides                                                                                 */
/* ---------------------------------------------------------------------------------------- */

static bool is_index(const char *s, size_t len)
{
	if (len == 0 || len > 9)
		return false;
	for (size_t i = 0; i < len; i++)
		if (!isdigit((unsigned char)s[i]))
			return false;
	return true;
}

/* Grafts override number `k` ("a.b.c=value") onto the tree. Missing mappings on the way are
 * made (a list when the next component is an index); an index equal to the length of a list
 * appends to it. The value and every node made here carry the override as their origin. */
static void override_apply(struct ctx *c, int k)
{
	const char *text = c->over[k].text;
	int origin = k + 1;
	const char *eq = strchr(text, '=');
	if (!eq || eq == text) {
		error_origin(c, origin, 0, 0, "expected KEY=VALUE, as in --set time.end=0.5");
		return;
	}
	size_t klen = (size_t)(eq - text);
	bool empty = text[0] == '.' || eq[-1] == '.';
	for (size_t i = 0; i + 1 < klen; i++)
		empty = empty || (text[i] == '.' && text[i + 1] == '.');
	if (empty) {
		error_origin(c, origin, 0, 0, "empty component in key '%.*s'", (int)klen, text);
		return;
	}

	const char *value = eq + 1;
	yaml_parser_t p;
	if (!yaml_parser_initialize(&p))
		log_fatal(SPH_EXIT_IO, "out of memory initialising the YAML parser");
	yaml_parser_set_input_string(&p, (const unsigned char *)value, strlen(value));
	bool failed;
	struct cnode *v = tree_parse(c, &p, origin, "cannot parse the value: ", &failed);
	yaml_parser_delete(&p);
	if (failed)
		return;
	if (!v)
		v = node_scalar(origin, 0, 0, "", 0, true);

	struct cnode *n = c->root;
	for (const char *s = text;;) {
		const char *dot = memchr(s, '.', (size_t)(eq - s));
		size_t len = dot ? (size_t)(dot - s) : (size_t)(eq - s);
		struct cnode **slot = NULL;
		if (n->type == CNODE_MAPPING) {
			for (int i = 0; i + 1 < n->n && !slot; i += 2)
				if (key_is(n->items[i], s, len))
					slot = &n->items[i + 1];
			if (!slot) {
				node_append(n, node_scalar(origin, 0, 0, s, len, true));
				node_append(n, NULL);
				slot = &n->items[n->n - 1];
			}
		} else if (n->type == CNODE_SEQUENCE) {
			int idx = -1;
			if (is_index(s, len))
				idx = atoi(s);
			if (idx < 0 || idx > n->n) {
				error_origin(
					c, origin, 0, 0,
					"'%.*s' is a list of %d: expected an index from 0 to %d, "
					"got '%.*s'",
					(int)(s - text - 1), text, n->n, n->n, (int)len, s);
				goto out_free_value;
			}
			if (idx == n->n)
				node_append(n, NULL);
			slot = &n->items[idx];
		} else {
			error_origin(c, origin, 0, 0, "cannot set '%.*s': '%.*s' is not a mapping",
				     (int)klen, text, (int)(s - text - 1), text);
			goto out_free_value;
		}

		if (!dot) {
			node_free(*slot);
			*slot = v;
			return;
		}
		if (!*slot || node_is_null(*slot)) {
			const char *next = dot + 1;
			const char *next_dot = memchr(next, '.', (size_t)(eq - next));
			size_t next_len =
				next_dot ? (size_t)(next_dot - next) : (size_t)(eq - next);
			node_free(*slot);
			*slot = node_new(is_index(next, next_len) ? CNODE_SEQUENCE : CNODE_MAPPING,
					 origin, 0, 0);
		}
		n = *slot;
		s = dot + 1;
	}

out_free_value:
	node_free(v);
}

/* ---------------------------------------------------------------------------------------- */
/* Validation                                                                                */
/* ---------------------------------------------------------------------------------------- */

static void bounds_text(const struct cfg_entry *e, char *buf, size_t size)
{
	char lo[32], hi[32];
	fmt_double(lo, sizeof(lo), e->min);
	fmt_double(hi, sizeof(hi), e->max);
	bool has_lo = e->flags & (CFG_GT | CFG_GE), has_hi = e->flags & (CFG_LT | CFG_LE);
	if (has_lo && has_hi)
		snprintf(buf, size, "in %c%s, %s%c", e->flags & CFG_GT ? '(' : '[', lo, hi,
			 e->flags & CFG_LT ? ')' : ']');
	else if (has_lo)
		snprintf(buf, size, "%s %s", e->flags & CFG_GT ? ">" : ">=", lo);
	else if (has_hi)
		snprintf(buf, size, "%s %s", e->flags & CFG_LT ? "<" : "<=", hi);
	else
		buf[0] = '\0';
}

static bool in_bounds(const struct cfg_entry *e, double v)
{
	if ((e->flags & CFG_GT) && !(v > e->min))
		return false;
	if ((e->flags & CFG_GE) && !(v >= e->min))
		return false;
	if ((e->flags & CFG_LT) && !(v < e->max))
		return false;
	if ((e->flags & CFG_LE) && !(v <= e->max))
		return false;
	return true;
}

static int check_bounds(struct ctx *c, const struct cfg_entry *e, const char *key,
			const struct cnode *n, double v)
{
	if (in_bounds(e, v))
		return 0;
	char b[96], t[64];
	bounds_text(e, b, sizeof(b));
	error_at(c, n, "%s must be %s, got %s", key, b, node_text(n, t, sizeof(t)));
	return -1;
}

static int read_number(struct ctx *c, const struct cfg_entry *e, const char *key,
		       const struct cnode *n, double *out)
{
	char d[80];
	if (n->type != CNODE_SCALAR || node_is_null(n) || !parse_double(n->text, n->len, out)) {
		error_at(c, n, "%s: expected a number, got %s", key,
			 node_describe(n, d, sizeof(d)));
		return -1;
	}
	return check_bounds(c, e, key, n, *out);
}

static int read_vector(struct ctx *c, const struct cfg_entry *e, const char *key,
		       const struct cnode *n, double *out)
{
	char d[80];
	if (n->type != CNODE_SEQUENCE || (c->dim ? n->n != c->dim : (n->n < 2 || n->n > 3))) {
		char want[32];
		if (c->dim)
			snprintf(want, sizeof(want), "%d", c->dim);
		else
			snprintf(want, sizeof(want), "2 or 3");
		if (n->type == CNODE_SEQUENCE)
			snprintf(d, sizeof(d), "a list of %d", n->n);
		else
			node_describe(n, d, sizeof(d));
		error_at(c, n, "%s: expected a list of %s numbers, got %s", key, want, d);
		return -1;
	}
	double v[3] = { 0, 0, 0 };
	int bad = 0;
	for (int i = 0; i < n->n; i++) {
		char ikey[200];
		snprintf(ikey, sizeof(ikey), "%s[%d]", key, i);
		if (read_number(c, e, ikey, n->items[i], &v[i]))
			bad = -1;
	}
	if (!bad)
		memcpy(out, v, sizeof(v));
	return bad;
}

/* Reads node `n` as entry `e` (full key `key`) into `field`. Returns 0, or -1 after reporting
 * why not; the field is written only when the value is valid. */
static int entry_read(struct ctx *c, const struct cfg_entry *e, const char *key,
		      const struct cnode *n, void *field)
{
	char d[80], h[96];
	bool scalar = n->type == CNODE_SCALAR && !node_is_null(n);

	switch (e->type) {
	case CFG_DOUBLE: {
		double v;
		if (read_number(c, e, key, n, &v))
			return -1;
		*(double *)field = v;
		return 0;
	}
	case CFG_INT: {
		int v;
		if (!scalar || !parse_int(n->text, n->len, &v)) {
			error_at(c, n, "%s: expected an integer, got %s", key,
				 node_describe(n, d, sizeof(d)));
			return -1;
		}
		if (check_bounds(c, e, key, n, v))
			return -1;
		*(int *)field = v;
		return 0;
	}
	case CFG_BOOL: {
		int v;
		if (!scalar || !parse_bool(n->text, n->len, &v)) {
			error_at(c, n, "%s: expected true or false, got %s", key,
				 node_describe(n, d, sizeof(d)));
			return -1;
		}
		*(int *)field = v;
		return 0;
	}
	case CFG_ENUM: {
		int v = scalar ? enum_index(e->choices, n->text, n->len) : -1;
		if (v < 0) {
			char list[128] = "";
			struct hint hint = { 0 };
			for (int i = 0; e->choices[i]; i++) {
				size_t l = strlen(list);
				snprintf(list + l, sizeof(list) - l, "%s%s", i ? ", " : "",
					 e->choices[i]);
				if (scalar)
					hint_consider(&hint, n->text, e->choices[i],
						      strlen(e->choices[i]));
			}
			error_at(c, n, "%s must be one of %s; got %s%s", key, list,
				 node_describe(n, d, sizeof(d)), hint_text(&hint, h, sizeof(h)));
			return -1;
		}
		*(int *)field = v;
		return 0;
	}
	case CFG_STRING:
		if (n->type != CNODE_SCALAR || node_is_null(n)) {
			error_at(c, n, "%s: expected a string, got %s", key,
				 node_describe(n, d, sizeof(d)));
			return -1;
		}
		if (n->len == 0) {
			error_at(c, n, "%s must not be empty", key);
			return -1;
		}
		if (strlen(n->text) != n->len) {
			error_at(c, n, "%s must not hold NUL characters", key);
			return -1;
		}
		if (n->len >= e->size) {
			error_at(c, n, "%s is too long (%zu characters, at most %zu)", key, n->len,
				 e->size - 1);
			return -1;
		}
		memset(field, 0, e->size);
		memcpy(field, n->text, n->len);
		return 0;
	case CFG_VECTOR:
		return read_vector(c, e, key, n, field);
	}
	return -1;
}

/* Stores the default of `e` into `field`. Returns 0, or -1 when no default can be made. */
static int entry_default(struct ctx *c, const struct cfg_entry *e, int block, void *field)
{
	if (e->def_fn)
		return e->def_fn(c->cfg, block, field);
	SPH_ASSERT(e->def);
	size_t len = strlen(e->def);
	switch (e->type) {
	case CFG_DOUBLE:
		*(double *)field = strtod(e->def, NULL);
		break;
	case CFG_INT:
		*(int *)field = atoi(e->def);
		break;
	case CFG_BOOL: {
		int v = 0;
		bool ok = parse_bool(e->def, len, &v);
		SPH_ASSERT(ok);
		(void)ok;
		*(int *)field = v;
		break;
	}
	case CFG_ENUM: {
		int v = enum_index(e->choices, e->def, len);
		SPH_ASSERT(v >= 0);
		*(int *)field = v;
		break;
	}
	case CFG_STRING:
		SPH_ASSERT(len < e->size);
		memset(field, 0, e->size);
		memcpy(field, e->def, len);
		break;
	case CFG_VECTOR: {
		double *v = field, x = strtod(e->def, NULL);
		int dim = c->dim ? c->dim : 3;
		for (int i = 0; i < 3; i++)
			v[i] = i < dim && (!(e->flags & CFG_DEF_LAST_AXIS) || i == dim - 1) ? x : 0;
		break;
	}
	}
	return 0;
}

/* Reads entry `e` from `map` (`prefix` names the map in messages, "" at the top level), or
 * applies its default. `shape` is the block's shape (-1 when unknown or not a block). */
static void entry_load(struct ctx *c, const struct cfg_entry *e, struct cnode *map,
		       const char *prefix, int block, int shape, void *field)
{
	char key[160];
	snprintf(key, sizeof(key), "%s%s%s", prefix, *prefix ? "." : "", e->key);
	struct cnode *k = NULL;
	const struct cnode *where = NULL;
	struct cnode *v = tree_lookup(map, e->key, &k, &where);
	unsigned need = e->flags & (CFG_BOX | CFG_SPHERE);

	if (v && need && shape >= 0 && !(need & shape_flag(shape))) {
		error_at(c, k, "'%s' does not apply to shape '%s'", key, shape_names[shape]);
		return;
	}
	if (v) {
		if (entry_read(c, e, key, v, field) == 0)
			mark_ok(c, field);
		return;
	}
	if (!where)
		return;
	if (need) {
		if (shape >= 0 && (need & shape_flag(shape)))
			error_at(c, where, "missing key '%s' (required for shape '%s')", key,
				 shape_names[shape]);
		return;
	}
	if (e->flags & CFG_REQUIRED) {
		error_at(c, where, "missing required key '%s'", key);
		return;
	}
	if (entry_default(c, e, block, field) == 0)
		mark_ok(c, field);
	else
		error_at(c, where, "cannot make a default for '%s': set it explicitly", key);
}

/* What the dotted key `full` (its first `len` bytes) is in the section tables: a key with a
 * value, a mapping that holds keys, or unknown. */
enum key_kind { KEY_UNKNOWN, KEY_LEAF, KEY_SECTION };

static enum key_kind schema_classify(const char *full, size_t len)
{
	for (size_t s = 0; s < N_OF(sections); s++) {
		for (size_t i = 0; i < sections[s].n_entries; i++) {
			const char *key = sections[s].entries[i].key;
			if (strncmp(key, full, len) != 0)
				continue;
			if (key[len] == '\0')
				return KEY_LEAF;
			if (key[len] == '.')
				return KEY_SECTION;
		}
	}
	return KEY_UNKNOWN;
}

/* Offers every key valid right below `path` ("" for the top level) as a hint for `name`. */
static void schema_hint(struct hint *h, const char *path, const char *name)
{
	size_t plen = strlen(path);
	for (size_t s = 0; s < N_OF(sections); s++) {
		for (size_t i = 0; i < sections[s].n_entries; i++) {
			const char *key = sections[s].entries[i].key;
			if (plen && (strncmp(key, path, plen) != 0 || key[plen] != '.'))
				continue;
			const char *child = key + (plen ? plen + 1 : 0);
			hint_consider(h, name, child, strcspn(child, "."));
		}
	}
	if (!plen)
		hint_consider(h, name, BLOCKS_KEY, strlen(BLOCKS_KEY));
}

/* Reports a duplicate of key `i` of `map` (an earlier key with the same text). */
static bool key_duplicate(struct ctx *c, const struct cnode *map, int i, const char *full)
{
	const struct cnode *k = map->items[i];
	for (int j = 0; j < i; j += 2) {
		const struct cnode *o = map->items[j];
		if (o->type == CNODE_SCALAR && o->len == k->len &&
		    memcmp(o->text, k->text, k->len) == 0) {
			if (o->origin == 0)
				error_at(c, k, "duplicate key '%s' (first defined at line %d)",
					 full, o->line);
			else
				error_at(c, k, "duplicate key '%s'", full);
			return true;
		}
	}
	return false;
}

/* Reports unknown, duplicate and misplaced keys of a top-level mapping at `path`. */
static void check_keys(struct ctx *c, const struct cnode *map, const char *path)
{
	char d[80], h[96];
	for (int i = 0; i + 1 < map->n; i += 2) {
		const struct cnode *k = map->items[i], *v = map->items[i + 1];
		if (k->type != CNODE_SCALAR)
			continue; /* reported by the parser */
		char full[256];
		int n = snprintf(full, sizeof(full), "%s%s%s", path, *path ? "." : "", k->text);
		if (n < 0 || (size_t)n >= sizeof(full) || strlen(k->text) != k->len) {
			error_at(c, k, "unknown key '%s'", node_text(k, d, sizeof(d)));
			continue;
		}
		/* "eos.type: x" inside physics would pass the schema but never be looked up */
		if (strchr(k->text, '.')) {
			error_at(c, k,
				 "unknown key '%s': nest the mapping instead of writing dots in "
				 "a key",
				 node_text(k, d, sizeof(d)));
			continue;
		}
		if (key_duplicate(c, map, i, full))
			continue;
		if (!*path && strcmp(k->text, BLOCKS_KEY) == 0)
			continue;
		switch (schema_classify(full, strlen(full))) {
		case KEY_LEAF:
			break;
		case KEY_SECTION:
			if (v->type == CNODE_MAPPING)
				check_keys(c, v, full);
			else if (!node_is_null(v))
				error_at(c, v, "%s: expected a mapping, got %s", full,
					 node_describe(v, d, sizeof(d)));
			break;
		case KEY_UNKNOWN: {
			struct hint hint = { 0 };
			schema_hint(&hint, path, k->text);
			if (*path)
				error_at(c, k, "unknown key '%s' in '%s'%s", k->text, path,
					 hint_text(&hint, h, sizeof(h)));
			else
				error_at(c, k, "unknown key '%s' at the top level%s", k->text,
					 hint_text(&hint, h, sizeof(h)));
			break;
		}
		}
	}
}

static void check_block_keys(struct ctx *c, const struct cnode *map, const char *path)
{
	char d[80], h[96];
	for (int i = 0; i + 1 < map->n; i += 2) {
		const struct cnode *k = map->items[i];
		if (k->type != CNODE_SCALAR)
			continue;
		char full[256];
		snprintf(full, sizeof(full), "%s.%s", path, node_text(k, d, sizeof(d)));
		if (key_duplicate(c, map, i, full))
			continue;
		bool known = false;
		struct hint hint = { 0 };
		for (size_t j = 0; j < N_OF(block_entries) && !known; j++) {
			known = strlen(block_entries[j].key) == k->len &&
				strcmp(block_entries[j].key, k->text) == 0;
			hint_consider(&hint, k->text, block_entries[j].key,
				      strlen(block_entries[j].key));
		}
		if (!known)
			error_at(c, k, "unknown key '%s' in '%s'%s", node_text(k, d, sizeof(d)),
				 path, hint_text(&hint, h, sizeof(h)));
	}
}

static void load_block(struct ctx *c, int i, struct cnode *item)
{
	struct config_block *b = &c->cfg->blocks[i];
	char path[32];
	snprintf(path, sizeof(path), BLOCKS_KEY ".%d", i);
	check_block_keys(c, item, path);
	b->line = item->line;
	b->col = item->col;
	int shape = -1;
	for (size_t j = 0; j < N_OF(block_entries); j++) {
		const struct cfg_entry *e = &block_entries[j];
		void *field = (char *)b + e->offset;
		entry_load(c, e, item, path, i, shape, field);
		if (e->offset == offsetof(struct config_block, shape) && field_ok(c, field))
			shape = (int)b->shape;
	}
}

static void load_blocks(struct ctx *c)
{
	char d[80];
	struct cnode *k = NULL;
	const struct cnode *where = NULL;
	struct cnode *list = tree_lookup(c->root, BLOCKS_KEY, &k, &where);
	if (!list) {
		error_at(c, c->root, "missing required key '" BLOCKS_KEY "'");
		return;
	}
	if (list->type != CNODE_SEQUENCE) {
		error_at(c, list, BLOCKS_KEY ": expected a list of blocks, got %s",
			 node_describe(list, d, sizeof(d)));
		return;
	}
	int n = list->n;
	if (n > CONFIG_MAX_BLOCKS) {
		error_at(c, list, "too many blocks (%d, at most %d)", n, CONFIG_MAX_BLOCKS);
		n = CONFIG_MAX_BLOCKS;
	}
	c->cfg->n_blocks = n;
	bool kinds_known = true, fluid = false;
	for (int i = 0; i < n; i++) {
		struct cnode *item = list->items[i];
		if (item->type != CNODE_MAPPING) {
			error_at(c, item, BLOCKS_KEY ".%d: expected a mapping, got %s", i,
				 node_describe(item, d, sizeof(d)));
			kinds_known = false;
			continue;
		}
		c->block_nodes[i] = item;
		load_block(c, i, item);
		if (!field_ok(c, &c->cfg->blocks[i].kind))
			kinds_known = false;
		else if (c->cfg->blocks[i].kind == CONFIG_BLOCK_FLUID)
			fluid = true;
	}
	if (kinds_known && !fluid)
		error_at(c, list, "no fluid block: at least one block needs kind 'fluid'");
}

/* ---------------------------------------------------------------------------------------- */
/* Cross-checks                                                                              */
/* ---------------------------------------------------------------------------------------- */

/* The value node of `key` below `map`, or `fallback` when the value came from a default. */
static const struct cnode *value_node(struct cnode *map, const char *key,
				      const struct cnode *fallback)
{
	struct cnode *k = NULL;
	const struct cnode *where = NULL;
	const struct cnode *v = tree_lookup(map, key, &k, &where);
	return v ? v : fallback;
}

static void check_block_scene(struct ctx *c, int i, bool domain_ok, bool spacing_ok)
{
	const struct config *cfg = c->cfg;
	const struct config_block *b = &cfg->blocks[i];
	struct cnode *item = c->block_nodes[i];
	int dim = c->dim;
	char label[CONFIG_NAME_LEN + 40], x[32], y[32];

	if (!item || !field_ok(c, &b->kind) || !field_ok(c, &b->shape))
		return;
	if (field_ok(c, b->name))
		snprintf(label, sizeof(label), "block '%s' (" BLOCKS_KEY ".%d)", b->name, i);
	else
		snprintf(label, sizeof(label), BLOCKS_KEY ".%d", i);

	double thin;
	int thin_axis = 0;
	if (b->shape == CONFIG_SHAPE_BOX) {
		if (!field_ok(c, b->min) || !field_ok(c, b->max))
			return;
		const struct cnode *nmin = value_node(item, "min", item);
		const struct cnode *nmax = value_node(item, "max", item);
		for (int a = 0; a < dim; a++) {
			if (!(b->max[a] > b->min[a])) {
				fmt_double(x, sizeof(x), b->max[a]);
				fmt_double(y, sizeof(y), b->min[a]);
				error_at(c, nmax,
					 BLOCKS_KEY ".%d.max must be greater than " BLOCKS_KEY
						    ".%d.min on axis %c (%s <= %s)",
					 i, i, axis_names[a], x, y);
				return;
			}
		}
		if (domain_ok) {
			for (int a = 0; a < dim; a++) {
				if (b->min[a] < cfg->domain_min[a]) {
					fmt_double(x, sizeof(x), b->min[a]);
					fmt_double(y, sizeof(y), cfg->domain_min[a]);
					error_at(c, nmin,
						 "%s is outside the domain on axis %c: min %s < "
						 "domain min %s",
						 label, axis_names[a], x, y);
					break;
				}
				if (b->max[a] > cfg->domain_max[a]) {
					fmt_double(x, sizeof(x), b->max[a]);
					fmt_double(y, sizeof(y), cfg->domain_max[a]);
					error_at(c, nmax,
						 "%s is outside the domain on axis %c: max %s > "
						 "domain max %s",
						 label, axis_names[a], x, y);
					break;
				}
			}
		}
		thin = b->max[0] - b->min[0];
		for (int a = 1; a < dim; a++) {
			if (b->max[a] - b->min[a] < thin) {
				thin = b->max[a] - b->min[a];
				thin_axis = a;
			}
		}
	} else {
		if (!field_ok(c, b->center) || !field_ok(c, &b->radius))
			return;
		const struct cnode *ncenter = value_node(item, "center", item);
		if (domain_ok) {
			for (int a = 0; a < dim; a++) {
				if (b->center[a] - b->radius < cfg->domain_min[a]) {
					fmt_double(x, sizeof(x), b->center[a] - b->radius);
					fmt_double(y, sizeof(y), cfg->domain_min[a]);
					error_at(c, ncenter,
						 "%s is outside the domain on axis %c: center - "
						 "radius "
						 "%s < domain min %s",
						 label, axis_names[a], x, y);
					break;
				}
				if (b->center[a] + b->radius > cfg->domain_max[a]) {
					fmt_double(x, sizeof(x), b->center[a] + b->radius);
					fmt_double(y, sizeof(y), cfg->domain_max[a]);
					error_at(c, ncenter,
						 "%s is outside the domain on axis %c: center + "
						 "radius "
						 "%s > domain max %s",
						 label, axis_names[a], x, y);
					break;
				}
			}
		}
		thin = 2 * b->radius;
		thin_axis = -1;
	}

	if (!spacing_ok)
		return;
	fmt_double(x, sizeof(x), thin);
	/* With a relative tolerance: [10, 10.1] is one spacing of 0.1 although 10.1 - 10 is
	 * 0.09999999999999964 in floating point. */
	const double tol = 1.0 - 1e-9;
	if (thin < cfg->spacing * tol) {
		fmt_double(y, sizeof(y), cfg->spacing);
		if (thin_axis >= 0)
			error_at(
				c, item,
				"%s is %s thick on axis %c, less than one lattice spacing (%s): it "
				"would create no particles",
				label, x, axis_names[thin_axis], y);
		else
			error_at(c, item,
				 "%s has diameter %s, less than one lattice spacing (%s): it would "
				 "create no particles",
				 label, x, y);
		return;
	}
	if (b->kind != CONFIG_BLOCK_SOLID || !field_ok(c, &cfg->support_factor))
		return;
	double h = cfg->support_factor * cfg->spacing;
	if (thin < h * tol) {
		fmt_double(y, sizeof(y), h);
		if (thin_axis >= 0)
			warning_at(
				c, item,
				"solid %s is %s thick on axis %c, thinner than the kernel support "
				"h = %s: fluid may leak through it",
				label, x, axis_names[thin_axis], y);
		else
			warning_at(c, item,
				   "solid %s has diameter %s, less than the kernel support h = %s: "
				   "fluid may leak through it",
				   label, x, y);
	}
}

/* Checks between keys, made only on values that passed their own checks. */
static void check_scene(struct ctx *c)
{
	const struct config *cfg = c->cfg;
	int dim = c->dim;
	char x[32], y[32];
	if (!dim)
		return;

	bool domain_ok = field_ok(c, cfg->domain_min) && field_ok(c, cfg->domain_max);
	for (int a = 0; a < dim && domain_ok; a++) {
		if (!(cfg->domain_max[a] > cfg->domain_min[a])) {
			fmt_double(x, sizeof(x), cfg->domain_max[a]);
			fmt_double(y, sizeof(y), cfg->domain_min[a]);
			error_at(c, value_node(c->root, "domain.max", c->root),
				 "domain.max must be greater than domain.min on axis %c (%s <= %s)",
				 axis_names[a], x, y);
			domain_ok = false;
		}
	}

	bool spacing_ok = field_ok(c, &cfg->spacing);
	if (domain_ok && spacing_ok) {
		int amin = 0;
		for (int a = 1; a < dim; a++)
			if (cfg->domain_max[a] - cfg->domain_min[a] <
			    cfg->domain_max[amin] - cfg->domain_min[amin])
				amin = a;
		double ext = cfg->domain_max[amin] - cfg->domain_min[amin];
		if (cfg->spacing > ext) {
			fmt_double(x, sizeof(x), cfg->spacing);
			fmt_double(y, sizeof(y), ext);
			error_at(c, value_node(c->root, "particles.spacing", c->root),
				 "particles.spacing (%s) is larger than the smallest domain extent "
				 "(%s on axis %c)",
				 x, y, axis_names[amin]);
		}
	}

	for (int i = 0; i < cfg->n_blocks; i++)
		check_block_scene(c, i, domain_ok, spacing_ok);

	/* A periodic axis needs three cells, so that a cell's neighbours on either side of the
	 * seam are different cells. */
	if (domain_ok && spacing_ok && field_ok(c, &cfg->periodic) &&
	    field_ok(c, &cfg->support_factor)) {
		const double h = cfg->support_factor * cfg->spacing;
		for (int a = 0; a < dim; a++) {
			if (!(cfg->periodic & (1 << a)))
				continue;
			const double ext = cfg->domain_max[a] - cfg->domain_min[a];
			if (ext < 3.0 * h) {
				fmt_double(x, sizeof(x), ext);
				fmt_double(y, sizeof(y), 3.0 * h);
				error_at(c, value_node(c->root, "domain.periodic", c->root),
					 "periodic axis %c is %s long, less than 3 kernel supports "
					 "(%s)",
					 axis_names[a], x, y);
			}
		}
		if (dim == 2 && (cfg->periodic & 4))
			error_at(c, value_node(c->root, "domain.periodic", c->root),
				 "axis z cannot be periodic in 2D");
	}
	if (field_ok(c, &cfg->periodic) && field_ok(c, &cfg->verlet_skin) && cfg->periodic &&
	    cfg->verlet_skin > 0.0)
		error_at(c, value_node(c->root, "solver.verlet_skin", c->root),
			 "solver.verlet_skin does not work with periodic axes yet (a particle that "
			 "wraps around would leave its list); set it to 0 or domain.periodic to "
			 "none");
	if (field_ok(c, &cfg->density) && cfg->density == CONFIG_DENSITY_CONTINUITY &&
	    field_ok(c, &cfg->loop) && cfg->loop == CONFIG_LOOP_FUSED)
		error_at(c, value_node(c->root, "solver.loop", c->root),
			 "solver.loop fused fuses the density summation into the force pass; "
			 "physics.density.method continuity already needs one pass (use two_pass)");
	if (field_ok(c, &cfg->density) && cfg->density == CONFIG_DENSITY_SUMMATION &&
	    field_ok(c, &cfg->diffusion) && cfg->diffusion != CONFIG_DIFFUSION_NONE)
		error_at(c, value_node(c->root, "physics.density.diffusion", c->root),
			 "physics.density.diffusion is a term of the continuity equation: it needs "
			 "physics.density.method continuity");
	if (field_ok(c, &cfg->xsph_epsilon) && field_ok(c, &cfg->shifting_coefficient) &&
	    cfg->xsph_epsilon > 0.0 && cfg->shifting_coefficient > 0.0)
		error_at(c, value_node(c->root, "physics.shifting.coefficient", c->root),
			 "physics.xsph and physics.shifting both correct how particles move: "
			 "switch one of them off");
	/* Measured (docs/accuracy.md): the fused loop's density prediction diverged at
	 * time.safety 0.5 on both 2D validation cases, and at 0.25 still water was 9-14 %
	 * off (diverged with Wendland kernels); at 0.1 it matched two_pass. */
	if (field_ok(c, &cfg->loop) && cfg->loop == CONFIG_LOOP_FUSED &&
	    field_ok(c, &cfg->dt_safety) && cfg->dt_safety > 0.1 && cfg->dt_fixed == 0.0)
		warning_at(c, value_node(c->root, "time.safety", c->root),
			   "solver.loop fused above time.safety 0.1 was inaccurate (0.25) or "
			   "diverged (0.5) in our measurements (docs/accuracy.md)");
	/* Measured on tests/data/tiny_dam_2d.yaml with walls h thick (docs/physics.md): at
	 * support_factor 6 the muller and cubic_spline kernels let 27 and 5 of 200 fluid
	 * particles through the floor within 1 s (pairing instability), wendland_c4 none. */
	if (field_ok(c, &cfg->support_factor) && field_ok(c, &cfg->kernel) &&
	    cfg->support_factor > 4.0 &&
	    (cfg->kernel == CONFIG_KERNEL_MULLER || cfg->kernel == CONFIG_KERNEL_CUBIC_SPLINE)) {
		fmt_double(x, sizeof(x), cfg->support_factor);
		warning_at(c, value_node(c->root, "particles.support_factor", c->root),
			   "particles.support_factor %s with the %s kernel: above 4 the fluid "
			   "clumped (pairing instability) and leaked through walls in our "
			   "measurements, wendland_c4 did not (docs/physics.md)",
			   x, kernel_names[cfg->kernel]);
	}
	/* The Adami wall pass runs between the density and the force pass, which the fused
	 * loop does in one traversal. */
	if (field_ok(c, &cfg->loop) && cfg->loop == CONFIG_LOOP_FUSED &&
	    field_ok(c, &cfg->wall_model) && cfg->wall_model == CONFIG_WALL_ADAMI)
		error_at(
			c, value_node(c->root, "physics.wall.model", c->root),
			"physics.wall.model adami needs solver.loop two_pass: the wall pressure is "
			"extrapolated between the density and the force pass, which the fused loop "
			"does in one traversal");
	if (field_ok(c, &cfg->eos) && cfg->eos == CONFIG_EOS_TAIT &&
	    field_ok(c, &cfg->eos_sound_speed) && field_ok(c, &cfg->eos_max_speed) &&
	    cfg->eos_sound_speed == 0 && cfg->eos_max_speed == 0)
		error_at(c, value_node(c->root, "physics.eos.sound_speed", c->root),
			 "physics.eos.sound_speed is 0, which derives it from "
			 "physics.eos.max_speed, but that is 0 too");
}

/* ---------------------------------------------------------------------------------------- */
/* config_load                                                                               */
/* ---------------------------------------------------------------------------------------- */

static void validate(struct ctx *c)
{
	check_keys(c, c->root, "");
	for (size_t s = 0; s < N_OF(sections); s++) {
		for (size_t i = 0; i < sections[s].n_entries; i++) {
			const struct cfg_entry *e = &sections[s].entries[i];
			void *field = (char *)c->cfg + e->offset;
			entry_load(c, e, c->root, "", -1, -1, field);
			if (field == &c->cfg->dimension && field_ok(c, field))
				c->dim = c->cfg->dimension;
		}
	}
	load_blocks(c);
	check_scene(c);
}

/* config_load and config_load_string: `text` NULL reads the file `path`. */
static int load_config(struct config *cfg, const char *path, const char *text,
		       const struct config_override *over, int n_over)
{
	struct ctx *c = sph_calloc(1, sizeof(*c), "config loader");
	c->path = path;
	c->text = text;
	c->over = over;
	c->cfg = cfg;
	memset(cfg, 0, sizeof(*cfg));

	if (strlen(path) >= sizeof(cfg->path)) {
		error_origin(c, 0, 0, 0, "the %s is too long (at most %zu characters)",
			     text ? "name" : "path", sizeof(cfg->path) - 1);
		goto out_print;
	}
	memcpy(cfg->path, path, strlen(path));

	bool failed;
	c->root = parse_file(c, &failed);
	if (failed)
		goto out_print;
	if (!c->root)
		c->root = node_new(CNODE_MAPPING, 0, 1, 1);
	if (c->root->type != CNODE_MAPPING) {
		char d[80];
		error_at(c, c->root, "expected a mapping of keys at the top level, got %s",
			 node_describe(c->root, d, sizeof(d)));
		goto out_print;
	}
	for (int k = 0; k < n_over; k++)
		override_apply(c, k);
	validate(c);

out_print:
	diags_print(c);
	int n_errors = c->n_errors;
	node_free(c->root);
	diags_free(c);
	free(c);
	return n_errors;
}

int config_load(struct config *cfg, const char *path, const struct config_override *over,
		int n_over)
{
	return load_config(cfg, path, NULL, over, n_over);
}

int config_load_string(struct config *cfg, const char *name, const char *text,
		       const struct config_override *over, int n_over)
{
	SPH_ASSERT(text);
	return load_config(cfg, name, text, over, n_over);
}

/* ---------------------------------------------------------------------------------------- */
/* config_diff                                                                               */
/* ---------------------------------------------------------------------------------------- */

static bool entry_equal(const struct cfg_entry *e, const void *fa, const void *fb)
{
	switch (e->type) {
	case CFG_DOUBLE:
	case CFG_VECTOR:
		/* bit patterns: 0 and -0 differ, and a restart is exact only with equal bits */
		return memcmp(fa, fb, e->size) == 0;
	case CFG_INT:
	case CFG_BOOL:
	case CFG_ENUM:
		return *(const int *)fa == *(const int *)fb;
	case CFG_STRING:
		return strncmp(fa, fb, e->size) == 0;
	}
	return false;
}

/* Counts one differing key, recording its name while there is room. */
static void diff_add(int *n, char (*keys)[128], int max_keys, const char *fmt, ...)
	SPH_PRINTF(4, 5);

static void diff_add(int *n, char (*keys)[128], int max_keys, const char *fmt, ...)
{
	if (*n < max_keys) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(keys[*n], sizeof(keys[*n]), fmt, ap);
		va_end(ap);
	}
	(*n)++;
}

int config_diff(const struct config *a, const struct config *b, int ignore_restartable,
		char (*keys)[128], int max_keys)
{
	int n = 0;
	SPH_ASSERT(keys || max_keys <= 0);
	for (size_t s = 0; s < N_OF(sections); s++) {
		for (size_t i = 0; i < sections[s].n_entries; i++) {
			const struct cfg_entry *e = &sections[s].entries[i];
			if (ignore_restartable && (e->flags & CFG_RESTARTABLE))
				continue;
			const char *fa = (const char *)a + e->offset;
			const char *fb = (const char *)b + e->offset;
			if (!entry_equal(e, fa, fb))
				diff_add(&n, keys, max_keys, "%s", e->key);
		}
	}
	int nb = a->n_blocks < b->n_blocks ? a->n_blocks : b->n_blocks;
	SPH_ASSERT(nb >= 0 && nb <= CONFIG_MAX_BLOCKS);
	for (int k = 0; k < nb; k++) {
		for (size_t j = 0; j < N_OF(block_entries); j++) {
			const struct cfg_entry *e = &block_entries[j];
			if (ignore_restartable && (e->flags & CFG_RESTARTABLE))
				continue;
			if (!entry_equal(e, (const char *)&a->blocks[k] + e->offset,
					 (const char *)&b->blocks[k] + e->offset))
				diff_add(&n, keys, max_keys, BLOCKS_KEY ".%d.%s", k, e->key);
		}
	}
	if (a->n_blocks != b->n_blocks)
		diff_add(&n, keys, max_keys, BLOCKS_KEY);
	return n;
}

/* ---------------------------------------------------------------------------------------- */
/* Writing: resolved YAML and the Markdown reference                                        */
/* ---------------------------------------------------------------------------------------- */

static void emit_string(struct sbuf *b, const char *s)
{
	sbuf_printf(b, "\"");
	for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
		if (*p == '"' || *p == '\\')
			sbuf_printf(b, "\\%c", *p);
		else if (*p < 0x20 || *p == 0x7f)
			sbuf_printf(b, "\\x%02x", *p);
		else
			sbuf_printf(b, "%c", *p);
	}
	sbuf_printf(b, "\"");
}

static void emit_value(struct sbuf *b, const struct cfg_entry *e, const void *field, int dim)
{
	char x[32];
	switch (e->type) {
	case CFG_DOUBLE:
		fmt_double(x, sizeof(x), *(const double *)field);
		sbuf_printf(b, "%s", x);
		break;
	case CFG_INT:
		sbuf_printf(b, "%d", *(const int *)field);
		break;
	case CFG_BOOL:
		sbuf_printf(b, "%s", *(const int *)field ? "true" : "false");
		break;
	case CFG_ENUM: {
		int v = *(const int *)field, n = 0;
		while (e->choices[n])
			n++;
		SPH_ASSERT(v >= 0 && v < n);
		sbuf_printf(b, "%s", v >= 0 && v < n ? e->choices[v] : "?");
		break;
	}
	case CFG_STRING:
		emit_string(b, field);
		break;
	case CFG_VECTOR: {
		const double *v = field;
		sbuf_printf(b, "[");
		for (int i = 0; i < dim; i++) {
			fmt_double(x, sizeof(x), v[i]);
			sbuf_printf(b, "%s%s", i ? ", " : "", x);
		}
		sbuf_printf(b, "]");
		break;
	}
	}
}

/* Number of leading dotted components that `a` and `b` (each `na`, `nb` bytes) share. */
static int common_components(const char *a, size_t na, const char *b, size_t nb)
{
	int n = 0;
	size_t i = 0;
	for (;;) {
		size_t la = strcspn(a + i, "."), lb = strcspn(b + i, ".");
		if (i + la > na)
			la = na - i;
		if (i + lb > nb)
			lb = nb - i;
		if (i >= na || i >= nb || la != lb || memcmp(a + i, b + i, la) != 0)
			return n;
		n++;
		i += la + 1;
	}
}

char *config_resolved_yaml(const struct config *cfg)
{
	struct sbuf b = { 0 };
	int dim = cfg->dimension;
	SPH_ASSERT(dim >= 2 && dim <= 3);
	if (dim < 1 || dim > 3)
		dim = 3;

	/* No file name in the text: the same scene gives the same text (and so bitwise the same
	 * snapshots) wherever its file lives, and a restart's text equals the original's. */
	sbuf_printf(&b, "# sph-run resolved config: every key, defaults filled in\n");

	/* The mapping headers already written are the components of `open`. */
	const char *open = "";
	size_t open_len = 0;
	for (size_t s = 0; s < N_OF(sections); s++) {
		for (size_t i = 0; i < sections[s].n_entries; i++) {
			const struct cfg_entry *e = &sections[s].entries[i];
			const char *leaf = strrchr(e->key, '.');
			size_t plen = leaf ? (size_t)(leaf - e->key) : 0;
			leaf = leaf ? leaf + 1 : e->key;
			int keep = common_components(open, open_len, e->key, plen);
			int depth = 0;
			for (size_t j = 0; j < plen; j += strcspn(e->key + j, ".") + 1) {
				size_t clen = strcspn(e->key + j, ".");
				if (depth >= keep)
					sbuf_printf(&b, "%*s%.*s:\n", 2 * depth, "", (int)clen,
						    e->key + j);
				depth++;
			}
			open = e->key;
			open_len = plen;
			sbuf_printf(&b, "%*s%s: ", 2 * depth, "", leaf);
			emit_value(&b, e, (const char *)cfg + e->offset, dim);
			sbuf_printf(&b, "\n");
		}
	}

	sbuf_printf(&b, BLOCKS_KEY ":%s\n", cfg->n_blocks ? "" : " []");
	for (int i = 0; i < cfg->n_blocks; i++) {
		const struct config_block *blk = &cfg->blocks[i];
		bool first = true;
		for (size_t j = 0; j < N_OF(block_entries); j++) {
			const struct cfg_entry *e = &block_entries[j];
			unsigned need = e->flags & (CFG_BOX | CFG_SPHERE);
			if (need && !(need & shape_flag((int)blk->shape)))
				continue;
			sbuf_printf(&b, "  %s %s: ", first ? "-" : " ", e->key);
			emit_value(&b, e, (const char *)blk + e->offset, dim);
			sbuf_printf(&b, "\n");
			first = false;
		}
	}
	return b.s;
}

static void md_type(struct sbuf *b, const struct cfg_entry *e)
{
	switch (e->type) {
	case CFG_DOUBLE:
		sbuf_printf(b, "number");
		break;
	case CFG_INT:
		sbuf_printf(b, "integer");
		break;
	case CFG_BOOL:
		sbuf_printf(b, "bool");
		break;
	case CFG_ENUM:
		sbuf_printf(b, "one of");
		for (int i = 0; e->choices[i]; i++)
			sbuf_printf(b, "%s `%s`", i ? "," : "", e->choices[i]);
		break;
	case CFG_STRING:
		sbuf_printf(b, "string (at most %zu characters)", e->size - 1);
		break;
	case CFG_VECTOR:
		sbuf_printf(b, "list of `dimension` numbers");
		break;
	}
}

static void md_default(struct sbuf *b, const struct cfg_entry *e)
{
	unsigned need = e->flags & (CFG_BOX | CFG_SPHERE);
	if (need)
		sbuf_printf(b, "required for `%s`", need & CFG_BOX ? "box" : "sphere");
	else if (e->flags & CFG_REQUIRED)
		sbuf_printf(b, "required");
	else if (e->def_doc)
		sbuf_printf(b, "%s", e->def_doc);
	else if (e->type == CFG_VECTOR && (e->flags & CFG_DEF_LAST_AXIS))
		sbuf_printf(b, "`%s` on the last axis (y in 2D, z in 3D), 0 on the others", e->def);
	else if (e->type == CFG_VECTOR)
		sbuf_printf(b, "`%s` on every axis", e->def);
	else
		sbuf_printf(b, "`%s`", e->def);
}

static void md_table(struct sbuf *b, const struct cfg_entry *entries, size_t n, const char *prefix)
{
	sbuf_printf(b, "| key | type | default | bounds | units | on restart | description |\n");
	sbuf_printf(b, "|---|---|---|---|---|---|---|\n");
	for (size_t i = 0; i < n; i++) {
		const struct cfg_entry *e = &entries[i];
		char bounds[96];
		bounds_text(e, bounds, sizeof(bounds));
		const char *bt = strncmp(bounds, "in ", 3) == 0 ? bounds + 3 : bounds;
		sbuf_printf(b, "| `%s%s` | ", prefix, e->key);
		md_type(b, e);
		sbuf_printf(b, " | ");
		md_default(b, e);
		sbuf_printf(b, " | %s | %s | %s | %s |\n", *bt ? bt : "", e->units ? e->units : "",
			    e->flags & CFG_RESTARTABLE ? "may change" : "fixed", e->doc);
	}
	sbuf_printf(b, "\n");
}

char *config_reference_markdown(void)
{
	struct sbuf b = { 0 };
	sbuf_printf(
		&b,
		"# sph-run configuration reference\n"
		"\n"
		"<!-- Generated by `sph-run --config-reference` (`make docs`) from the schema "
		"tables in src/config.c. Do not edit by hand. -->\n"
		"\n"
		"A run is described by one YAML file: a few top-level sections of keys and a "
		"list of particle blocks. SI units throughout. Every key below is checked: an "
		"unknown or misspelt key is an error, never silently ignored. Keys without a "
		"default are required. A complete example (a 2D dam break with a falling "
		"drop):\n"
		"\n"
		"```yaml\n%s```\n"
		"\n"
		"Vectors are flow lists with exactly `dimension` components (`[x, y]` in 2D, "
		"`[x, y, z]` in 3D). Booleans are `true`/`false`, `yes`/`no` or `on`/`off`. "
		"Numbers must be finite (`nan`, `inf` and trailing garbage such as `1.0abc` are "
		"rejected). Bounds are written `> 0`, `>= 0`, or as intervals such as `(0, 1]` "
		"(a parenthesis excludes the end, a bracket includes it).\n"
		"\n"
		"## Overrides: `--set`\n"
		"\n"
		"`sph-run --set KEY=VALUE config.yaml` changes one key before validation; it "
		"may be repeated. KEY is a dotted path (`time.end`, `physics.eos.type`); an "
		"integer component indexes the block list (`blocks.0.radius`, and the index one "
		"past the end appends a block). VALUE is YAML: a scalar or a flow list, e.g. "
		"`--set time.end=0.5`, `--set domain.max=[4,3]`, `--set physics.eos.type=linear`. "
		"Missing sections are created. Overrides are validated exactly like the file.\n"
		"\n"
		"## Errors\n"
		"\n"
		"Every problem is reported at once, sorted by position, one per line, and "
		"nothing is run or written:\n"
		"\n"
		"```\n"
		"config.yaml:7:5: error: unknown key 'sound_sped' in 'physics.eos' (did you mean "
		"'sound_speed'?)\n"
		"config.yaml:12:8: error: time.end must be > 0, got -1\n"
		"--set time.dt=abc: error: time.dt: expected a number, got 'abc'\n"
		"```\n"
		"\n"
		"Line and column point at the offending key (unknown, duplicate or inapplicable "
		"keys), at the offending value (wrong type, out of range), or at the mapping "
		"that lacks a required key. A YAML syntax error is reported alone. Problems "
		"that do not stop the run (a solid block thinner than the kernel support) are "
		"printed as `warning:` instead.\n"
		"\n"
		"The checks between keys: `domain.max` > `domain.min` on every axis; "
		"`particles.spacing` no larger than the smallest domain extent; each block "
		"inside the domain, a box with `max` > `min`, and at least one lattice spacing "
		"thick; at least one fluid block; at most %d blocks.\n"
		"\n"
		"## Restart\n"
		"\n"
		"`sph-run --restart FILE.h5` continues a run from a checkpoint with the config "
		"stored in it. Given a config as well "
		"(`sph-run --restart FILE.h5 CONFIG.yaml`), only the keys marked *may change* "
		"in the column \"on restart\" below may differ from the stored config (the end "
		"time, the output and checkpoint settings, the "
		"wall-time limit); any other difference is an error that lists each changed "
		"key, since the restarted run would not continue the same simulation.\n"
		"\n",
		config_example, CONFIG_MAX_BLOCKS);

	for (size_t s = 0; s < N_OF(sections); s++) {
		sbuf_printf(&b, "## %s\n\n", sections[s].title);
		if (*sections[s].doc)
			sbuf_printf(&b, "%s\n\n", sections[s].doc);
		md_table(&b, sections[s].entries, sections[s].n_entries, "");
	}
	sbuf_printf(
		&b,
		"## `blocks`\n"
		"\n"
		"Required: a list of 1 to %d blocks, each a region filled with particles on the "
		"lattice of spacing `particles.spacing`. Keys marked for one shape are errors "
		"with the other (`radius` does not apply to a box).\n"
		"\n",
		CONFIG_MAX_BLOCKS);
	md_table(&b, block_entries, N_OF(block_entries), BLOCKS_KEY ".<i>.");
	b.s[--b.len] = '\0'; /* one newline at the end */
	return b.s;
}
