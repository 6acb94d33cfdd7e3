/* run.h: the one object that owns a simulation. No globals: every module takes the run (or
 * the part of it it needs) as an argument. */
#ifndef SPH_RUN_H
#define SPH_RUN_H

#include <stdint.h>

#include "cells.h"
#include "config.h"
#include "eos.h"
#include "kernel.h"
#include "loops.h"
#include "motion.h"
#include "output.h"
#include "particles.h"
#include "verlet.h"

/* Which dt criterion limited the last adaptive step. */
enum run_dt_limit {
	RUN_DT_FIXED,
	RUN_DT_CFL,
	RUN_DT_FORCE,
	RUN_DT_VISCOUS,
	RUN_DT_MAX,
	RUN_DT_OUTPUT,
	RUN_DT_NONE /* no step taken yet */
};

/* Outputs due at multiples of an interval of simulated time: snapshots
 * (output.snapshot_interval), diagnostics rows (output.diagnostics_interval), checkpoints
 * (checkpoint.interval) and gauge rows (output.gauges_interval). */
enum run_event {
	RUN_EVENT_SNAPSHOT,
	RUN_EVENT_DIAGNOSTICS,
	RUN_EVENT_CHECKPOINT,
	RUN_EVENT_GAUGES, /* rows of gauges.csv (output.gauges_interval) */
	RUN_EVENTS
};

/* The next event is due at slot x interval: computed from an integer, so no rounding drifts.
 * The interval is the one the slot counts in; a restart with another interval in the config
 * starts the new grid at the checkpoint's time (run_schedule_resume). */
struct run_schedule {
	double interval; /* s; 0: this event has no interval (snapshots: first and last only) */
	int64_t slot;
};

/* Constants derived once from the config, used by the loops. */
struct run_consts {
	struct kernel kern;
	struct eos eos;
	double h;           /* kernel support radius, m */
	double sound_speed; /* c0 used by the CFL limit, m/s */
	double mu;          /* dynamic viscosity, Pa s (muller, morris) */
	int visc;           /* viscosity model in force (enum config_viscosity; none when its
	                       coefficient is 0, so that nothing is computed for it) */
	double av_alpha_c;  /* artificial viscosity: alpha * c0, m/s */
	double av_beta;
	double g[3];         /* gravity (times the ramp factor at r->time) plus body force, m/s^2 */
	double p_factor;     /* pressure form: 0.5 (muller) or 1 (symmetric, corrected) */
	int p_corrected;     /* pressure form corrected: the renormalised difference form (1), with
			    the symmetric form where lambda_min(M) < corr_surface (2) */
	double corr_surface; /* physics.corrected_surface */
	int rate;            /* enum loops_rate: continuity density, with diffusion or not */
	double diffusion_coef;        /* -2 delta hs c0 (Molteni & Colagrossi 2009), m^2/s */
	double diffusion_hydrostatic; /* fourtakas: rho0 / c0^2, s^2/m^2; molteni: 0 */
	int reg;    /* enum loops_reg: XSPH, shifting or the transport velocity in the force pass */
	int noslip; /* Adami no-slip walls (walls_no_slip_on): v_w in the viscous term */
	double xsph_eps;        /* XSPH epsilon */
	double shift_a;         /* shifting: A hs, the distance is A hs |v| dt |grad C| */
	double shift_threshold; /* shifting: Shepard sum below which a particle is not shifted */
	double shift_rep;       /* shifting: R of the delta+ pair weight (0: the plain shift) */
	double shift_inv_wdx;   /* shifting: 1 / W(dx), the kernel at the lattice spacing */
	double tv_pb;           /* transport velocity: the background pressure p_b, Pa */
	/* the mass of every particle when all are equal (scene.c makes them so), kg; 0 when
	 * they differ (run_mass_uniform) */
	double m_uniform;
};

struct run_diag {
	double kinetic;           /* J (per metre in 2D) */
	double potential;         /* J, of the body force relative to the domain minimum, along the
			     axes that are not periodic (along a periodic one it has none) */
	double internal;          /* J, the equation of state's: sum of m u(rho) (eos_energy) */
	double max_density_error; /* max |rho/rho0 - 1| over fluid */
	double max_compression;   /* max (rho/rho0 - 1, 0) over fluid */
	double max_speed;         /* m/s */
	double max_accel;         /* m/s^2 */
};

/* Wall time spent per phase since the run started, s (make bench reads them). */
struct run_timers {
	double cells;     /* binning and counting sort */
	double density;   /* two_pass density traversal and EOS */
	double force;     /* two_pass force traversal */
	double fused;     /* fused traversal, prediction and EOS */
	double integrate; /* dt choice and kick-drift */
	double output;    /* snapshots and diagnostics */
};

struct run {
	struct config cfg;
	struct run_consts k;
	struct particles parts;
	struct cells cells;
	struct verlet verlet; /* solver.verlet_skin > 0: neighbour lists reused over steps */
	struct motion motion; /* the blocks' prescribed motion (motion.on: some block moves) */
	int wall_summed;      /* parts.rho_wall summed (loops_wall_density) since this process
				 took the run over */
	/* continuity density: the step whose density run_forces has advanced (rho += dt drho/dt
	 * over the step that led there); a checkpoint is always taken before that, so a
	 * restart sets -1 and advances it again, and a second run_forces of a step does not */
	int64_t density_step;

	int threads;
	/* loops over fewer items than this (traversals: an eighth of it) run on one thread;
	 * SPH_OMP_MIN_ITEMS, lowered by tests so that small scenes run on several */
	size_t par_min_items;
	struct loops_stats stats;
	struct run_timers timers;
	double wall;                  /* s of wall time run_simulate / run_resume took */
	int64_t step_start;           /* r->step when this process took the run over */
	uint64_t report_passes_start; /* neighbour traversals done before that */

	/* time state */
	int64_t step;
	double time;
	double dt; /* the step about to be / last taken */
	double dt_prev;
	enum run_dt_limit dt_limit;

	/* With a fixed time.dt, time = time_anchor + (step - step_anchor) dt: a product, not a
	 * running sum, so that it does not drift off the output times (set where a step last
	 * landed on one). */
	double time_anchor;
	int64_t step_anchor;

	/* output state */
	int snapshot_count; /* snapshots written so far (next file number) */
	struct run_schedule sched[RUN_EVENTS];
	double last_snapshot_time; /* time of the last snapshot written (-1: none) */
	uint64_t lost_total;       /* fluid particles lost from the domain so far */
	int checkpoint_count;      /* checkpoints written so far (next file number) */
	char *resolved_yaml;       /* config_resolved_yaml(&cfg), written into every HDF5 file */
	struct output out;
};

/* The scalar state of a run that a checkpoint must hold for the run to continue exactly:
 * with particles_fields[] (PARTICLES_CHECKPOINT), the one description of the checkpointed
 * state, driving checkpoint write, read and compare (output_checkpoint.c, tests/test_checkpoint.c). */
enum run_state_type {
	RUN_STATE_INT,
	RUN_STATE_INT64,
	RUN_STATE_UINT64,
	RUN_STATE_SIZE,
	RUN_STATE_DOUBLE
};
struct run_state_field {
	const char *name; /* HDF5 attribute of /Checkpoint */
	size_t offset;    /* offsetof(struct run, ...) */
	enum run_state_type type;
	unsigned module; /* 0: always; else the PARTICLES_MOD_* bit of the module that owns it,
			    and only a run with that module on checkpoints it */
};
extern const struct run_state_field run_state_fields[];
extern const int run_state_n_fields;
/* Whether run r checkpoints field f (its module is on in r->cfg). */
int run_state_on(const struct run *r, const struct run_state_field *f);

/* Compare the checkpointed state of two runs, bit for bit, walking the same tables that
 * checkpoints are written and read by. Returns 0 when identical; else 1, naming the first
 * difference in `what`. */
int run_compare(const struct run *a, const struct run *b, char *what, size_t size);

/* Set up a run from a validated config: derived constants, the scene's particles, cells,
 * and the initial density and pressure. */
void run_init(struct run *r, const struct config *cfg, int threads);
void run_free(struct run *r);

/* Set up a run that continues from the checkpoint `path` under the validated `cfg` (the
 * stored config, or one that differs only in restartable keys). Returns 0, or -1 with a
 * message naming the file and the problem (nothing is left allocated). */
int run_init_restart(struct run *r, const struct config *cfg, int threads, const char *path);

/* The factor on gravity at simulated time t with physics.gravity_ramp = ramp:
 * (1 - cos(pi t / ramp)) / 2 for 0 <= t < ramp, 1 from t = ramp on, and 1 when ramp is 0. A
 * pure function of t, so that a restart continues bitwise identically. */
double run_gravity_factor(double t, double ramp);

/* Sort particles into cells (counting newly lost ones) and evaluate the accelerations of the
 * current state with the configured loop (two_pass or fused). With a gravity ramp, r->k.g is
 * first set from r->time. */
void run_forces(struct run *r);

/* Choose dt (fixed, or adaptive: CFL, force and viscous limits times the safety factor, capped
 * by time.dt_max) and clip it so that the step lands exactly on `t_event`. Returns -1 (with
 * the cause logged) when a fixed dt exceeds the stability limit itself, else 0. */
int run_choose_dt(struct run *r, double t_event);

/* Advance fluid particles by r->dt; time += dt. Symplectic Euler: v += dt a, then x += dt v.
 * Leapfrog (kick-drift-kick): v += dt/2 a, then x += dt v; the caller gives the second half
 * kick, run_kick(r, dt/2), once the forces of the new positions are known. */
void run_integrate(struct run *r);
void run_kick(struct run *r, double dt);

/* Global diagnostics of the current state, summed in a fixed order (bitwise identical for
 * any thread count). */
void run_diagnostics(const struct run *r, struct run_diag *d);

/* Check the state after run_forces: returns the number of fluid particles whose position,
 * velocity, density or acceleration is not finite, whose speed exceeds 50 x the sound speed
 * or whose density exceeds 10 x rest density, and logs up to `max_report` of them. */
size_t run_check(const struct run *r, int max_report);

const char *run_dt_limit_name(enum run_dt_limit l);

/* The whole simulation: output folder, steps, snapshots, diagnostics, progress. Returns a
 * process exit code (enum sph_exit). */
int run_simulate(struct run *r, int overwrite);
/* Continue a run set up by run_init_restart in its output folder (output_resume: files
 * written after the checkpoint are dropped; newer checkpoints only with `overwrite`). */
int run_resume(struct run *r, int overwrite);

/* Write a one-object JSON report of the run (particles, steps, wall time, particle-steps/s,
 * neighbour pairs, time per phase, peak RSS) to `path`; used by make bench. */
int run_report_json(const struct run *r, const char *path);

#endif
