/* particles.h: particle state as a struct of arrays.
 *
 * Hot fields (read by the neighbour loops: positions, velocities, density, pressure, mass,
 * kind) are kept apart from cold ones (ids, accelerations, the fused loop's accumulator).
 * Arrays are reordered by cell every step (cells.c), so every field that belongs to a
 * particle must be listed in particles_fields[]: that one table drives the permutation, the
 * snapshot writer and (later) the checkpoint, so a field added there cannot be forgotten. */
#ifndef SPH_PARTICLES_H
#define SPH_PARTICLES_H

#include <stddef.h>
#include <stdint.h>

enum particles_kind { PARTICLES_FLUID = 0, PARTICLES_SOLID = 1 };

struct particles {
	size_t n; /* particles held, fluid and solid; lost ones are at the end (see n_active) */
	size_t n_active; /* particles inside the domain: [0, n_active) take part in the physics */
	size_t n_fluid;  /* fluid particles among the active ones */
	size_t n_solid;  /* solid particles (never lost; they move only with a block's motion) */
	int dim;
	unsigned modules; /* PARTICLES_MOD_* bits of the modules that are on */

	/* hot */
	double *x[3];  /* position, m (x[2] is NULL in 2D) */
	double *v[3];  /* velocity, m/s */
	double *rho;   /* density, kg/m^3 */
	double *p;     /* pressure, Pa */
	double *m;     /* mass, kg */
	uint8_t *kind; /* enum particles_kind */

	/* cold */
	double *a[3];     /* acceleration from the last force evaluation, m/s^2 */
	double *rho_prev; /* fused loop: density of the previous step's positions */
	double *rho_next; /* fused loop scratch: density accumulated by this step's traversal */
	double *rho_star; /* fused loop scratch: density predicted for this step's positions */
	double *drho;     /* continuity density: drho/dt of the last force evaluation */
	double *reg[3];   /* XSPH: the velocity correction (m/s); shifting: grad C (1/m);
			     transport velocity: the background pressure's acceleration (m/s^2);
			     never two of them on together, so they share these arrays */
	int64_t *id;      /* unique, stable id: the index at creation */

	/* surface tension (PARTICLES_MOD_SURFACE): Akinci's normal h sum_b m_b / rho_b grad W_ab,
	 * scratch recomputed every force evaluation */
	double *n_surf[3];

	/* Adami no-slip walls (PARTICLES_MOD_NOSLIP): the velocity the viscous term reads for
	 * each particle, v for fluid, the no-slip v_w = 2 v_wall - v~ for solids (walls.h);
	 * scratch, rewritten by every Adami pass before the force pass */
	double *v_noslip[3];

	/* Verlet lists (PARTICLES_MOD_VERLET): position at the last list build, m */
	double *x_build[3];

	/* solids (PARTICLES_MOD_SOLID): the part of a solid particle's summed density from its
	 * solid neighbours, sum_{b solid} m_b W_ab, kg/m^3. Static solids never move, so it is
	 * summed once (loops_wall_density) and kept through the cell sorts, and with moving
	 * blocks again where they change it (motion_mark); the density loops then sum a solid's
	 * fluid neighbours only. */
	double *rho_wall;

	/* prescribed motion (PARTICLES_MOD_MOTION, motion.h): the block each particle came from
	 * and its position in the scene, from which a moving block's particles are placed at
	 * every step (a pure function of time); static ones keep x == x0 */
	uint8_t *block;
	double *x0[3];

	/* 1 / rho of the density the force pass reads (loops.c, before each force or fused
	 * traversal: one division per particle instead of one per pair) */
	double *inv_rho;
	/* shifting (PARTICLES_MOD_SHIFT): the speed in the shift distance (run_integrate) */
	double *shift_speed;
	/* transport velocity (PARTICLES_MOD_TRANSPORT): v~ - v of the last drift, m/s, the
	 * transport velocity's excess over the momentum velocity (run_integrate), which the next
	 * force pass reads in the extra stress (Adami et al. 2013); 0 for solids */
	double *tv[3];

	/* the cell sort's reorder buffer (not a field: no state survives in it between steps) */
	void *scratch;
};

enum particles_type { PARTICLES_DOUBLE, PARTICLES_INT64, PARTICLES_UINT8 };

/* What a field is for. */
enum {
	PARTICLES_OUTPUT = 1u << 0,     /* written to snapshots */
	PARTICLES_CHECKPOINT = 1u << 1, /* needed to continue a run exactly */
	PARTICLES_SCRATCH = 1u << 2,    /* rewritten before it is read each step (or, with
					   CHECKPOINT, at each cell sort): not reordered */
};

/* Modules that own fields: a field of a module that is off is not allocated (its pointer is
 * NULL), not reordered, and reads as zero in checkpoints. (A module may own run-state fields
 * instead, run.h's run_state_fields[]: those of a module that is off are not checkpointed.) */
enum {
	PARTICLES_MOD_FUSED = 1u << 0,      /* solver.loop: fused */
	PARTICLES_MOD_CONTINUITY = 1u << 1, /* physics.density.method: continuity */
	PARTICLES_MOD_XSPH = 1u << 2,       /* physics.xsph.epsilon > 0 */
	PARTICLES_MOD_SHIFT = 1u << 3,      /* physics.shifting.coefficient > 0 */
	PARTICLES_MOD_NOSLIP = 1u << 4,     /* physics.wall.no_slip (walls_no_slip_on) */
	/* physics.surface_tension.model: akinci */
	PARTICLES_MOD_SURFACE = 1u << 5,
	PARTICLES_MOD_VERLET = 1u << 6, /* solver.verlet_skin > 0 */
	PARTICLES_MOD_SOLID = 1u << 7,  /* a block of kind solid */
	PARTICLES_MOD_GAUGES = 1u << 8, /* output.gauges (run-state fields only) */
	PARTICLES_MOD_MOTION = 1u << 9, /* a block with motion.type other than none */
	/* physics.transport_velocity.background_pressure > 0 */
	PARTICLES_MOD_TRANSPORT = 1u << 10,
};

struct particles_field {
	const char *name; /* HDF5 dataset name, GADGET/SWIFT convention where there is one */
	size_t offset;    /* offsetof(struct particles, first component pointer) */
	int components;   /* 1, or 3 for vectors (x[3], v[3], a[3]): `dim` of them are allocated */
	enum particles_type type;
	unsigned flags;
	const char *units; /* SI units, written as an attribute */
	const char *doc;
	unsigned module; /* 0: always allocated; else the PARTICLES_MOD_* bit that owns it */
};

extern const struct particles_field particles_fields[];
extern const int particles_n_fields;

struct config;
/* The PARTICLES_MOD_* bits of the modules `cfg` switches on. */
unsigned particles_modules(const struct config *cfg);

/* Whether field `f` exists under the module bits `modules`. */
static inline int particles_field_on(unsigned modules, const struct particles_field *f)
{
	return !f->module || (modules & f->module);
}

/* Allocate every field of the modules that are on for `n` particles in `dim` dimensions
 * (zeroed). */
void particles_init(struct particles *p, int dim, size_t n, unsigned modules);
void particles_free(struct particles *p);

/* Pointer to component `c` of field `f` (NULL when that component or the field's module is
 * not allocated). */
void *particles_field_ptr(const struct particles *p, const struct particles_field *f, int c);
size_t particles_type_size(enum particles_type t);

/* Position x across a periodic face of [lo, hi) (length len): in again through the opposite
 * face. Rounding may land a hair outside; such a position is put on the face. */
static inline double particles_wrap(double x, double lo, double hi, double len)
{
	if (x >= hi) {
		x -= len;
		if (!(x >= lo && x < hi))
			x = lo;
	} else if (x < lo) {
		x += len;
		if (!(x >= lo && x < hi))
			x = lo;
	}
	return x;
}

/* Reorder every field so that new index i holds old index perm[i], for i < n. */
void particles_permute(struct particles *p, const size_t *perm);

#endif
