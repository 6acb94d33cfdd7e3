/* config.h: the resolved configuration of a run, and the YAML loader that fills it.
 *
 * A config file is parsed by libyaml into a node tree that keeps each node's line and column;
 * command-line overrides (--set key.path=value) are applied to that tree; then the tree is
 * validated against schema tables (key, type, bounds, default, units, one-line doc) and every
 * problem is reported at once as `file:line:col: error: message`. Nothing runs and nothing is
 * written when any problem is found. SI units throughout. */
#ifndef SPH_CONFIG_H
#define SPH_CONFIG_H

#include <stddef.h>

#define CONFIG_MAX_BLOCKS 64
#define CONFIG_MAX_VERTICES 128 /* of a polygon block */
#define CONFIG_MAX_GAUGES 64
#define CONFIG_NAME_LEN 64
#define CONFIG_PATH_LEN 4096
#define CONFIG_FILE_LEN 1024  /* a file block's path, made absolute */
#define CONFIG_MAX_SUBTRACT 8 /* names in a block's subtract list */

enum config_eos { CONFIG_EOS_LINEAR = 0, CONFIG_EOS_TAIT = 1 };
enum config_viscosity {
	CONFIG_VISCOSITY_NONE = 0,
	CONFIG_VISCOSITY_MULLER = 1,
	CONFIG_VISCOSITY_MORRIS = 2,
	CONFIG_VISCOSITY_ARTIFICIAL = 3
};
enum config_kernel {
	CONFIG_KERNEL_MULLER = 0,
	CONFIG_KERNEL_CUBIC_SPLINE = 1,
	CONFIG_KERNEL_WENDLAND_C2 = 2,
	CONFIG_KERNEL_WENDLAND_C4 = 3
};
enum config_loop { CONFIG_LOOP_TWO_PASS = 0, CONFIG_LOOP_FUSED = 1 };
enum config_integrator { CONFIG_INTEGRATOR_SYMPLECTIC_EULER = 0, CONFIG_INTEGRATOR_LEAPFROG = 1 };
enum config_block_kind {
	CONFIG_BLOCK_FLUID = 0,
	CONFIG_BLOCK_SOLID = 1,
	CONFIG_BLOCK_VOID = 2 /* no particles: a region that blocks after it, or `subtract`, cut */
};
enum config_shape {
	CONFIG_SHAPE_BOX = 0,
	CONFIG_SHAPE_SPHERE = 1,
	CONFIG_SHAPE_CYLINDER = 2,
	CONFIG_SHAPE_POLYGON = 3,
	CONFIG_SHAPE_FILE = 4, /* particles read from a file (scene_file.c), not a region */
	CONFIG_SHAPE_MESH = 5  /* a closed triangle mesh from an STL or OBJ file (mesh.c), 3D */
};

/* A list of block names (a block's `subtract`); the unused entries are all zero. */
struct config_names {
	int n;
	char name[CONFIG_MAX_SUBTRACT][CONFIG_NAME_LEN];
};

/* The vertices of a polygon block (2D), in order around it; the unused ones are 0. */
struct config_polygon {
	int n;
	double xy[CONFIG_MAX_VERTICES][2];
};
enum config_flow { CONFIG_FLOW_UNIFORM = 0, CONFIG_FLOW_TAYLOR_GREEN = 1 };

/* Prescribed motion of a solid block (motion.h): none, a sinusoidal translation, a
 * sinusoidal rotation about an axis, or a piecewise-linear translation from a CSV table. */
enum config_motion_type {
	CONFIG_MOTION_NONE = 0,
	CONFIG_MOTION_OSCILLATE = 1,
	CONFIG_MOTION_ROTATE = 2,
	CONFIG_MOTION_TABLE = 3
};
struct config_motion {
	enum config_motion_type type;
	double amplitude[3];        /* oscillate: displacement amplitude, m (half the stroke) */
	double angle;               /* rotate: angular amplitude, rad */
	double center[3];           /* rotate: a point on the axis, m */
	double axis[3];             /* rotate, 3D: the axis' direction (2D: the normal) */
	double period;              /* oscillate, rotate: s */
	double phase;               /* oscillate, rotate: rad */
	double ramp;                /* oscillate, rotate: s over which the amplitude grows */
	char path[CONFIG_FILE_LEN]; /* table: CSV of t and the displacement (absolute) */
};
enum config_pressure_form {
	CONFIG_PRESSURE_MULLER = 0,
	CONFIG_PRESSURE_SYMMETRIC = 1,
	CONFIG_PRESSURE_CORRECTED = 2 /* renormalised gradient (Bonet & Lok 1999) */
};
enum config_shifting_speed { CONFIG_SHIFTING_LOCAL = 0, CONFIG_SHIFTING_MAX = 1 };
enum config_density { CONFIG_DENSITY_SUMMATION = 0, CONFIG_DENSITY_CONTINUITY = 1 };
enum config_diffusion {
	CONFIG_DIFFUSION_NONE = 0,
	CONFIG_DIFFUSION_MOLTENI = 1,
	CONFIG_DIFFUSION_FOURTAKAS = 2
};
enum config_wall_model { CONFIG_WALL_DYNAMIC = 0, CONFIG_WALL_ADAMI = 1 };
enum config_surface_tension { CONFIG_SURFACE_NONE = 0, CONFIG_SURFACE_AKINCI = 1 };

/* One particle block: a shape filled on the lattice of spacing `particles.spacing`. */
struct config_block {
	char name[CONFIG_NAME_LEN];
	enum config_block_kind kind; /* fluid or solid (walls) */
	enum config_shape shape;
	double min[3], max[3]; /* box corners, m */
	double center[3];      /* sphere (circle in 2D) centre, or the cylinder axis' midpoint, m */
	double radius;         /* sphere or cylinder radius, m */
	double axis[3];        /* cylinder axis direction (any length but 0; 3D only) */
	double length;         /* cylinder length along its axis, m */
	struct config_polygon polygon; /* polygon vertices, m (2D only) */
	char path[CONFIG_FILE_LEN];    /* file: CSV or an sph-run snapshot; mesh: STL or OBJ
					  (absolute once loaded) */
	double scale[3], rotate[3], translate[3]; /* mesh: x' = R(rotate, degrees) (scale x)
						     + translate (mesh.h) */
	int shell;                    /* > 0: only the lattice points within shell spacings of
					  the surface (a wall of that many layers); 0: filled */
	struct config_names subtract; /* blocks whose volume this one leaves out */
	double velocity[3];           /* initial velocity, m/s (fluid only) */
	enum config_flow flow;        /* uniform: velocity; taylor_green: amplitude velocity[0] */
	struct config_motion motion;  /* solids: prescribed motion (none: the block stays put) */
	int line, col;                /* where the block starts in the file, for messages */
};

/* What a gauge measures (output.gauges, gauges.c). */
enum config_gauge_type {
	CONFIG_GAUGE_PRESSURE = 0, /* the fluid's pressure interpolated at `point`, Pa */
	CONFIG_GAUGE_HEIGHT = 1    /* the free surface's elevation above `point` (last axis), m */
};

/* One run-time gauge, a row of output.gauges. */
struct config_gauge {
	char name[CONFIG_NAME_LEN]; /* its column in gauges.csv */
	enum config_gauge_type type;
	double point[3]; /* m: the probe point, or the foot of the height gauge's vertical line */
	int line, col;   /* where the gauge starts in the file, for messages */
};

struct config {
	char path[CONFIG_PATH_LEN]; /* the config file as given on the command line */

	int dimension;                       /* 2 or 3 */
	double domain_min[3], domain_max[3]; /* m; particles leaving this box are lost (counted) */
	int periodic; /* bit d set: axis d is periodic (domain.periodic, none .. xyz) */

	/* particles */
	double spacing;        /* lattice spacing dx, m */
	double support_factor; /* kernel support radius h = support_factor * dx */

	/* physics */
	enum config_kernel kernel;
	enum config_pressure_form pressure_form; /* muller: (pa + pb) / 2; symmetric: pa + pb;
						  corrected: L_a (pb - pa) */
	double corrected_surface;    /* corrected: lambda_min(M_a) below which the symmetric form */
	double rest_density;         /* rho0, kg/m^3; particle mass = rho0 * dx^dim */
	enum config_density density; /* summation, or the continuity equation */
	enum config_diffusion diffusion; /* delta-SPH term of the continuity equation */
	double diffusion_delta;          /* its coefficient delta (0.1 typical) */
	double xsph_epsilon;             /* XSPH factor, 0 = off */
	double shifting_coefficient;     /* A of the shifting distance A hs |v| dt, 0 = off */
	double shifting_threshold;       /* Shepard sum below which no shift (free surface) */
	double shifting_repulsion;       /* R of the delta+ pair weight 1 + R (W / W(dx))^4 */
	enum config_shifting_speed shifting_speed; /* |v| of the shifting distance */
	double transport_background; /* transport velocity: background pressure p_b, Pa; 0 off */
	enum config_eos eos;
	double eos_stiffness;   /* linear: p = k (rho - rho0), k in m^2/s^2 */
	double eos_sound_speed; /* tait: c0 in m/s, B = rho0 c0^2 / gamma; 0: 10 * eos_max_speed */
	double eos_max_speed;   /* m/s, the largest speed expected (for a derived c0) */
	double eos_background_pressure; /* Pa, added to every pressure */
	double eos_gamma;               /* tait exponent, 7 for water */
	int eos_clamp_negative; /* bool: clamp p < 0 to 0 (free surfaces, tensile instability) */
	enum config_viscosity viscosity;
	double viscosity_mu;                    /* dynamic viscosity, Pa s (muller, morris) */
	double viscosity_alpha, viscosity_beta; /* artificial viscosity (Monaghan 1992) */
	double body_force[3]; /* constant acceleration besides gravity (channel flows), m/s^2 */
	double gravity[3];    /* m/s^2 */
	double gravity_ramp; /* s; > 0: gravity ramped in smoothly over this time (not body_force) */
	enum config_wall_model wall_model; /* dynamic (EOS of the summed density) or adami */
	int wall_no_slip; /* bool: adami walls give the viscous term Adami's no-slip velocity */
	enum config_surface_tension surface_tension; /* none or akinci */
	double surface_tension_coefficient;          /* Akinci's gamma, docs/physics.md */

	/* solver */
	enum config_loop loop;
	double verlet_skin; /* solver.verlet_skin: fraction of h; 0: cells every step */

	/* time */
	enum config_integrator integrator;
	double t_end;     /* s */
	double dt_fixed;  /* s; 0 selects adaptive dt */
	double dt_safety; /* dimensionless factor on the adaptive limits */
	double dt_max;    /* s; upper bound on adaptive dt */

	/* output */
	char output_dir[CONFIG_PATH_LEN];
	double snapshot_interval;    /* s of simulated time; 0 writes only first and last */
	double diagnostics_interval; /* s of simulated time */
	double progress_interval;    /* s of wall time between log lines when not on a TTY */
	double gauges_interval;      /* s of simulated time between rows of gauges.csv */
	int n_gauges;                /* output.gauges: 0 (none) .. CONFIG_MAX_GAUGES */
	struct config_gauge gauges[CONFIG_MAX_GAUGES];

	/* checkpoint: when one is written (any trigger that is on), how many are kept */
	int checkpoint_every_steps;           /* steps between them, >= 0; 0 (default) off */
	double checkpoint_interval;           /* s of simulated time, >= 0; 0 (default) off */
	double checkpoint_every_wall_minutes; /* minutes of wall clock, >= 0; 0 (default) off */
	int checkpoint_keep;                  /* >= 1, default 2: the newest `keep` are kept */
	int checkpoint_at_end;                /* bool, default true: one when the run ends */

	/* run */
	double max_wall_time; /* s of wall clock, >= 0; 0 (default) no limit: stop cleanly, with a
			       * checkpoint, before it */

	int n_blocks;
	struct config_block blocks[CONFIG_MAX_BLOCKS];
};

/* One --set override as given on the command line ("key.path=value"). */
struct config_override {
	const char *text;
};

/* Load `path`, apply `n_over` overrides, validate. On success returns 0 and fills `cfg`.
 * On failure prints every problem to stderr as `file:line:col: error: ...` (overrides as
 * `--set KEY=VALUE: error: ...`) and returns the number of problems (> 0). Writes nothing.
 * Warnings (`file:line:col: warning: ...`) are printed either way and not counted. Overrides
 * apply in order, so the last of two on one key wins. docs/config.md describes the checks. */
int config_load(struct config *cfg, const char *path, const struct config_override *over,
		int n_over);

/* Exactly like config_load, but parses `text` (NUL-terminated) instead of a file: the resolved
 * config stored in a checkpoint. `name` stands in for the file name in messages
 * (`name:line:col: error: ...`, e.g. "out/run/checkpoint_0003.h5:/Config") and is stored in
 * cfg->path; the default of output.dir is derived from it as from a file name (resolved YAML
 * always holds output.dir, so that default is seldom used). */
int config_load_string(struct config *cfg, const char *name, const char *text,
		       const struct config_override *over, int n_over);
/* config_load_string without overrides that prints its errors but not its warnings: the
 * stored config of a restart that runs another one (whose warnings are printed), so that each
 * warning appears once. */
int config_load_string_quiet(struct config *cfg, const char *name, const char *text);

/* Compares the typed values of every schema key of `a` and `b`, each block's keys as
 * `blocks.N.key` and a different number of blocks as `blocks`; `path` and the blocks' line and
 * column are not compared. Doubles compare by bit pattern (0 and -0 differ: a restart must
 * reproduce the run bit for bit). With `ignore_restartable` set, the keys that may change
 * between a run and its restart (time.end, output.*, checkpoint.*, run.max_wall_time; marked
 * in docs/config.md) are skipped. Writes the dotted names of the first `max_keys` differing
 * keys, in schema order, into `keys` (which may be NULL when max_keys is 0) and returns how
 * many keys differ in all, 0 when none. */
int config_diff(const struct config *a, const struct config *b, int ignore_restartable,
		char (*keys)[128], int max_keys);

/* The resolved config (every key, defaults filled in) as YAML text that config_load accepts
 * back. The caller frees it. */
char *config_resolved_yaml(const struct config *cfg);

/* The Markdown reference of every key, generated from the schema tables (docs/config.md).
 * The caller frees it. */
char *config_reference_markdown(void);

#endif
