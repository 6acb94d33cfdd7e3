/* run.c: the run object's lifecycle and the time loop. */
#include "run.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gauges.h"
#include "log.h"
#include "progress.h"
#include "scene.h"
#include "signals.h"

#ifndef SPH_ARCH
#define SPH_ARCH "portable" /* the -march the Makefile built for (ARCH=) */
#endif
#include "surface.h"
#include "walls.h"

/* Fixed-size blocks for reductions: block sums are formed in parallel, then added in block
 * order, so the result does not depend on the thread count. */
#define RUN_SUM_BLOCK 1024

const struct run_state_field run_state_fields[] = {
	{ "Step", offsetof(struct run, step), RUN_STATE_INT64, 0 },
	{ "Time", offsetof(struct run, time), RUN_STATE_DOUBLE, 0 },
	{ "Timestep", offsetof(struct run, dt), RUN_STATE_DOUBLE, 0 },
	{ "TimestepPrevious", offsetof(struct run, dt_prev), RUN_STATE_DOUBLE, 0 },
	{ "TimestepLimit", offsetof(struct run, dt_limit), RUN_STATE_INT, 0 },
	{ "TimeAnchor", offsetof(struct run, time_anchor), RUN_STATE_DOUBLE, 0 },
	{ "StepAnchor", offsetof(struct run, step_anchor), RUN_STATE_INT64, 0 },
	{ "SnapshotCount", offsetof(struct run, snapshot_count), RUN_STATE_INT, 0 },
	{ "SnapshotInterval", offsetof(struct run, sched[RUN_EVENT_SNAPSHOT].interval),
	  RUN_STATE_DOUBLE, 0 },
	{ "SnapshotSlot", offsetof(struct run, sched[RUN_EVENT_SNAPSHOT].slot), RUN_STATE_INT64,
	  0 },
	{ "DiagnosticsInterval", offsetof(struct run, sched[RUN_EVENT_DIAGNOSTICS].interval),
	  RUN_STATE_DOUBLE, 0 },
	{ "DiagnosticsSlot", offsetof(struct run, sched[RUN_EVENT_DIAGNOSTICS].slot),
	  RUN_STATE_INT64, 0 },
	{ "LastSnapshotTime", offsetof(struct run, last_snapshot_time), RUN_STATE_DOUBLE, 0 },
	{ "LostTotal", offsetof(struct run, lost_total), RUN_STATE_UINT64, 0 },
	{ "CheckpointCount", offsetof(struct run, checkpoint_count), RUN_STATE_INT, 0 },
	{ "CheckpointInterval", offsetof(struct run, sched[RUN_EVENT_CHECKPOINT].interval),
	  RUN_STATE_DOUBLE, 0 },
	{ "CheckpointSlot", offsetof(struct run, sched[RUN_EVENT_CHECKPOINT].slot), RUN_STATE_INT64,
	  0 },
	{ "NumParticles", offsetof(struct run, parts.n), RUN_STATE_SIZE, 0 },
	{ "NumActive", offsetof(struct run, parts.n_active), RUN_STATE_SIZE, 0 },
	{ "NumFluid", offsetof(struct run, parts.n_fluid), RUN_STATE_SIZE, 0 },
	{ "NumSolid", offsetof(struct run, parts.n_solid), RUN_STATE_SIZE, 0 },
	{ "DensityPasses", offsetof(struct run, stats.density_passes), RUN_STATE_UINT64, 0 },
	{ "ForcePasses", offsetof(struct run, stats.force_passes), RUN_STATE_UINT64, 0 },
	{ "FusedPasses", offsetof(struct run, stats.fused_passes), RUN_STATE_UINT64, 0 },
	{ "Pairs", offsetof(struct run, stats.pairs), RUN_STATE_UINT64, 0 },
	{ "GaugesInterval", offsetof(struct run, sched[RUN_EVENT_GAUGES].interval),
	  RUN_STATE_DOUBLE, PARTICLES_MOD_GAUGES },
	{ "GaugesSlot", offsetof(struct run, sched[RUN_EVENT_GAUGES].slot), RUN_STATE_INT64,
	  PARTICLES_MOD_GAUGES },
};
const int run_state_n_fields = (int)(sizeof run_state_fields / sizeof run_state_fields[0]);

int run_state_on(const struct run *r, const struct run_state_field *f)
{
	return !f->module || (particles_modules(&r->cfg) & f->module);
}

static size_t run_state_size(enum run_state_type t)
{
	switch (t) {
	case RUN_STATE_INT:
		return sizeof(int);
	case RUN_STATE_INT64:
		return sizeof(int64_t);
	case RUN_STATE_UINT64:
		return sizeof(uint64_t);
	case RUN_STATE_SIZE:
		return sizeof(size_t);
	case RUN_STATE_DOUBLE:
		return sizeof(double);
	}
	return 0;
}

int run_compare(const struct run *a, const struct run *b, char *what, size_t size)
{
	for (int i = 0; i < run_state_n_fields; i++) {
		const struct run_state_field *f = &run_state_fields[i];
		if (run_state_on(a, f) != run_state_on(b, f) ||
		    (run_state_on(a, f) &&
		     memcmp((const char *)a + f->offset, (const char *)b + f->offset,
			    run_state_size(f->type)))) {
			snprintf(what, size, "state %s", f->name);
			return 1;
		}
	}
	if (a->parts.dim != b->parts.dim) {
		snprintf(what, size, "dimension");
		return 1;
	}
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		if (!(f->flags & PARTICLES_CHECKPOINT))
			continue;
		const size_t bytes = a->parts.n * particles_type_size(f->type);
		for (int c = 0; c < 3; c++) {
			const void *pa = particles_field_ptr(&a->parts, f, c);
			const void *pb = particles_field_ptr(&b->parts, f, c);
			if (pa && pb && memcmp(pa, pb, bytes)) {
				snprintf(what, size, "particle field %s[%d]", f->name, c);
				return 1;
			}
		}
	}
	return 0;
}

/* Derived constants: a function of the config alone, so a restart rebuilds them exactly. */
/* physics.kernel is passed to the kernel module as its family number */
_Static_assert((int)CONFIG_KERNEL_MULLER == KERNEL_MULLER &&
		       (int)CONFIG_KERNEL_CUBIC_SPLINE == KERNEL_CUBIC_SPLINE &&
		       (int)CONFIG_KERNEL_WENDLAND_C2 == KERNEL_WENDLAND_C2 &&
		       (int)CONFIG_KERNEL_WENDLAND_C4 == KERNEL_WENDLAND_C4 &&
		       (int)CONFIG_KERNEL_WENDLAND_C4 + 1 == KERNEL_N,
	       "enum config_kernel and kernel.h's families agree");

static void run_consts_init(struct run_consts *k, const struct config *cfg)
{
	const int dim = cfg->dimension;
	k->h = cfg->support_factor * cfg->spacing;
	kernel_init_type(&k->kern, dim, k->h, (int)cfg->kernel);
	/* c0 given, or 10 times the largest expected speed (Monaghan 1994) */
	const double c0 =
		cfg->eos_sound_speed > 0.0 ? cfg->eos_sound_speed : 10.0 * cfg->eos_max_speed;
	k->eos.type = (int)cfg->eos;
	k->eos.rho0 = cfg->rest_density;
	k->eos.inv_rho0 = 1.0 / cfg->rest_density;
	k->eos.k = cfg->eos_stiffness;
	k->eos.gamma = cfg->eos_gamma;
	k->eos.gamma_is_7 = cfg->eos_gamma == 7.0;
	k->eos.b = cfg->rest_density * c0 * c0 / cfg->eos_gamma;
	k->eos.clamp = cfg->eos_clamp_negative;
	k->eos.p_background = cfg->eos_background_pressure;
	k->sound_speed = cfg->eos == CONFIG_EOS_TAIT ? c0 : sqrt(cfg->eos_stiffness);
	k->mu = 0.0;
	k->visc = CONFIG_VISCOSITY_NONE;
	switch (cfg->viscosity) {
	case CONFIG_VISCOSITY_MULLER:
	case CONFIG_VISCOSITY_MORRIS:
		k->mu = cfg->viscosity_mu;
		k->visc = k->mu > 0.0 ? (int)cfg->viscosity : CONFIG_VISCOSITY_NONE;
		break;
	case CONFIG_VISCOSITY_ARTIFICIAL:
		k->av_alpha_c = cfg->viscosity_alpha * k->sound_speed;
		k->av_beta = cfg->viscosity_beta;
		k->visc = k->av_alpha_c > 0.0 || k->av_beta > 0.0 ? CONFIG_VISCOSITY_ARTIFICIAL
								  : CONFIG_VISCOSITY_NONE;
		break;
	case CONFIG_VISCOSITY_NONE:
		break;
	}
	for (int d = 0; d < 3; d++)
		k->g[d] = d < dim ? cfg->gravity[d] + cfg->body_force[d] : 0.0;
	k->p_factor = cfg->pressure_form == CONFIG_PRESSURE_MULLER ? 0.5 : 1.0;
	k->p_corrected = cfg->pressure_form != CONFIG_PRESSURE_CORRECTED ? 0
			 : cfg->corrected_surface > 0.0                  ? 2
									 : 1;
	k->corr_surface = cfg->corrected_surface;
	const double hs = 0.5 * k->h;
	k->rate = LOOPS_RATE_NONE;
	if (cfg->density == CONFIG_DENSITY_CONTINUITY)
		k->rate = cfg->diffusion != CONFIG_DIFFUSION_NONE && cfg->diffusion_delta > 0.0
				  ? LOOPS_RATE_DIFFUSION
				  : LOOPS_RATE_CONTINUITY;
	k->diffusion_coef = -2.0 * cfg->diffusion_delta * hs * k->sound_speed;
	k->diffusion_hydrostatic = cfg->diffusion == CONFIG_DIFFUSION_FOURTAKAS
					   ? cfg->rest_density / (k->sound_speed * k->sound_speed)
					   : 0.0;
	k->reg = cfg->xsph_epsilon > 0.0           ? LOOPS_REG_XSPH
		 : cfg->shifting_coefficient > 0.0 ? LOOPS_REG_SHIFT
		 : cfg->transport_background > 0.0 ? LOOPS_REG_TRANSPORT
						   : LOOPS_REG_NONE;
	k->tv_pb = k->reg == LOOPS_REG_TRANSPORT ? cfg->transport_background : 0.0;
	k->noslip = walls_no_slip_on(cfg);
	k->xsph_eps = cfg->xsph_epsilon;
	k->shift_a = cfg->shifting_coefficient * hs;
	k->shift_threshold = cfg->shifting_threshold;
	k->shift_rep = k->reg == LOOPS_REG_SHIFT ? cfg->shifting_repulsion : 0.0;
	const double wdx = kernel_w(&k->kern, k->kern.type, cfg->spacing * cfg->spacing);
	k->shift_inv_wdx = wdx > 0.0 ? 1.0 / wdx : 0.0;
}

/* k.m_uniform: the density pass then reads no mass per pair (loops_body.h), with the same
 * sums bit for bit. */
static void run_mass_uniform(struct run *r)
{
	const struct particles *P = &r->parts;
	int same = P->n > 0;
	for (size_t i = 1; i < P->n && same; i++)
		same = memcmp(&P->m[i], &P->m[0], sizeof P->m[0]) == 0;
	r->k.m_uniform = same && P->m[0] > 0.0 ? P->m[0] : 0.0;
}

/* The cells, of side >= h, or h + skin with Verlet lists (verlet.h). */
static void run_neighbours_init(struct run *r)
{
	const struct config *cfg = &r->cfg;
	const double skin = cfg->verlet_skin * r->k.h;
	verlet_init(&r->verlet, skin);
	cells_init(&r->cells, cfg->dimension, cfg->domain_min, cfg->domain_max, r->k.h + skin,
		   cfg->periodic);
}

/* The solid neighbours' part of the solids' summed density, once the first cells of this
 * process exist, and with moving blocks again every step where they change it and fluid is
 * near, unless the Adami pass sets the walls' density (loops.h: loops_wall_density). */
static void run_wall_density(struct run *r)
{
	const int moving = r->motion.on && r->cfg.wall_model != CONFIG_WALL_ADAMI;
	if (moving)
		motion_mark(&r->motion, &r->cells, &r->parts);
	if (!r->wall_summed) {
		loops_wall_density(r, NULL);
		r->wall_summed = 1;
	} else if (moving) {
		loops_wall_density(r, r->motion.resum);
	}
}

/* Sort the particles into cells by their positions (returns the newly lost, as cells_build),
 * and with Verlet lists keep these positions and build the lists from them. With lists the
 * fluid that crossed a periodic face since the last build is wrapped here (verlet.h). */
static size_t run_sort(struct run *r)
{
	struct particles *P = &r->parts;
	for (int d = 0; r->verlet.on && d < P->dim; d++) {
		if (!((r->cfg.periodic >> d) & 1))
			continue;
		double *restrict x = P->x[d];
		const uint8_t *restrict kind = P->kind;
		const double lo = r->cfg.domain_min[d], hi = r->cfg.domain_max[d];
#pragma omp parallel for schedule(static) if (P->n_active > r->par_min_items)
		for (size_t i = 0; i < P->n_active; i++)
			if (kind[i] == PARTICLES_FLUID)
				x[i] = particles_wrap(x[i], lo, hi, hi - lo);
	}
	const size_t lost = cells_build(&r->cells, P);
	if (r->verlet.on) {
		for (int d = 0; d < P->dim; d++)
			memcpy(P->x_build[d], P->x[d], P->n * sizeof *P->x[d]);
		verlet_build(r);
	}
	run_wall_density(r);
	return lost;
}

/* Events within this fraction of the step of their time count as reached, and a step that
 * would end that close before an event is taken to land on it: rounding in the time (a sum of
 * steps, or k x interval) then never leaves a step of 1e-18 s before an output time. */
#define RUN_EVENT_TOL 1e-6

/* Each event's interval in the config, and its first slot in a fresh run: snapshots and
 * diagnostics from t = 0 on, interval checkpoints from one interval on. */
static const struct {
	size_t interval; /* offsetof(struct config, ...) */
	int64_t first;
	const char *key;
} run_events[RUN_EVENTS] = {
	[RUN_EVENT_SNAPSHOT] = { offsetof(struct config, snapshot_interval), 0,
				 "output.snapshot_interval" },
	[RUN_EVENT_DIAGNOSTICS] = { offsetof(struct config, diagnostics_interval), 0,
				    "output.diagnostics_interval" },
	[RUN_EVENT_CHECKPOINT] = { offsetof(struct config, checkpoint_interval), 1,
				   "checkpoint.interval" },
	[RUN_EVENT_GAUGES] = { offsetof(struct config, gauges_interval), 0,
			       "output.gauges_interval" },
};

static double run_event_interval(const struct config *cfg, enum run_event e)
{
	double v;
	memcpy(&v, (const char *)cfg + run_events[e].interval, sizeof v);
	return v;
}

static double run_event_time(const struct run *r, enum run_event e)
{
	const struct run_schedule *s = &r->sched[e];
	if (s->interval > 0.0)
		return (double)s->slot * s->interval;
	return s->slot == 0 ? 0.0 : INFINITY; /* no interval: slot 0 is t = 0, then none */
}

/* Whether event e is due at the current time (within the tolerance). */
static int run_event_due(const struct run *r, enum run_event e)
{
	return r->time >= run_event_time(r, e) - RUN_EVENT_TOL * r->dt;
}

/* The first slot of `interval`'s grid after time t, or at t when `at` is set, both within
 * `tol`. */
static int64_t run_event_slot(double t, double interval, double tol, int at)
{
	if (!(interval > 0.0))
		return 1;
	/* start below the answer, then count up (one or two steps) */
	double k = floor((t - tol) / interval) - 1.0;
	k = k < 0.0 ? 0.0 : k > 0x1p62 ? 0x1p62 : k;
	int64_t s = (int64_t)k;
	while (at ? (double)s * interval < t - tol : (double)s * interval <= t + tol)
		s++;
	return s;
}

/* Event e was handled at the current time: the next one is the first slot after it. */
static void run_event_done(struct run *r, enum run_event e)
{
	struct run_schedule *s = &r->sched[e];
	s->slot = run_event_slot(r->time, s->interval, RUN_EVENT_TOL * r->dt, 0);
}

static void run_schedule_start(struct run *r)
{
	for (int e = 0; e < RUN_EVENTS; e++) {
		r->sched[e].interval = run_event_interval(&r->cfg, e);
		r->sched[e].slot = run_events[e].first;
	}
}

static void run_schedule_resume(struct run *r)
{
	for (int e = 0; e < RUN_EVENTS; e++) {
		struct run_schedule *s = &r->sched[e];
		const double interval = run_event_interval(&r->cfg, e);
		if (e == RUN_EVENT_GAUGES && r->cfg.n_gauges == 0) {
			s->interval = interval; /* no gauges: not checkpointed, never due */
			s->slot = 0;
			continue;
		}
		if (interval == s->interval)
			continue; /* the checkpoint's grid: the run continues bit for bit */
		/* The new grid, k x interval, from the checkpoint's time on: snapshots and rows
		 * due at that very time are still to come (a checkpoint is written before them),
		 * the checkpoint itself is done. */
		s->interval = interval;
		s->slot = run_event_slot(r->time, interval, RUN_EVENT_TOL * r->dt,
					 e != RUN_EVENT_CHECKPOINT);
		log_info("sph-run: %s changed on restart: the next at t = %.9g s",
			 run_events[e].key, run_event_time(r, e));
	}
}

/* The blocks' motion (motion.h), and a fresh run's moving blocks at their pose at t = 0
 * (their velocity, which the first force evaluation reads). A table that no longer reads is
 * fatal: the config check read it. */
static void run_motion_init(struct run *r)
{
	char err[CONFIG_FILE_LEN + 512];
	if (motion_init(&r->motion, &r->cfg, err, sizeof err))
		log_fatal(SPH_EXIT_IO, "%s", err);
	if (r->motion.on)
		motion_place(&r->motion, &r->parts, 0.0, r->par_min_items);
}

/* The transport velocity's background pressure is a uniform pressure on every particle: at a
 * free surface nothing balances it and the fluid is pushed apart (Adami et al. 2013 apply it
 * to internal flows). A fluid particle whose first summed density is below 0.9 rho0 lacks
 * neighbours on a side (docs/physics.md): the run is refused before anything is written.
 * Returns -1 then, from run_init's density. */
static int run_transport_check(const struct run *r)
{
	const struct particles *P = &r->parts;
	const double lim = 0.9 * r->cfg.rest_density;
	size_t n = 0, first = 0;
	for (size_t i = 0; i < P->n_active; i++)
		if (P->kind[i] == PARTICLES_FLUID && P->rho[i] < lim) {
			if (!n || P->id[i] < P->id[first])
				first = i;
			n++;
		}
	if (!n)
		return 0;
	char pos[128];
	if (P->dim == 3)
		snprintf(pos, sizeof pos, "(%g, %g, %g)", P->x[0][first], P->x[1][first],
			 P->x[2][first]);
	else
		snprintf(pos, sizeof pos, "(%g, %g)", P->x[0][first], P->x[1][first]);
	log_error("%s: physics.transport_velocity is for flows without a free surface, but %zu "
		  "fluid particles have a summed density below 0.9 rho0 (id %lld at %s has %g "
		  "kg/m^3): the background pressure would push them apart; fill the domain, make "
		  "its open axes periodic, or switch it off (nothing was run or written)",
		  r->cfg.path, n, (long long)P->id[first], pos, P->rho[first]);
	return -1;
}

void run_init(struct run *r, const struct config *cfg, int threads)
{
	memset(r, 0, sizeof *r);
	r->cfg = *cfg;
	r->threads = threads;
	r->par_min_items = SPH_OMP_MIN_ITEMS;
	run_consts_init(&r->k, cfg);

	scene_create(cfg, &r->parts);
	run_motion_init(r);
	/* the continuity equation starts from the scene's densities (rho0, or a file block's) */
	double *rho_scene = NULL;
	if (cfg->density == CONFIG_DENSITY_CONTINUITY) {
		rho_scene = sph_malloc(r->parts.n * sizeof *rho_scene, "initial density");
		for (size_t i = 0; i < r->parts.n; i++)
			rho_scene[r->parts.id[i]] = r->parts.rho[i];
	}
	run_mass_uniform(r);
	run_neighbours_init(r);
	run_sort(r);
	/* The initial density: the state the first force evaluation (and the fused loop's lagged
	 * density) starts from. */
	loops_density(r);
	loops_pressure(r);
	if (cfg->wall_model == CONFIG_WALL_ADAMI && cfg->loop == CONFIG_LOOP_TWO_PASS)
		walls_pressure(r);
	if (r->parts.rho_prev)
		memcpy(r->parts.rho_prev, r->parts.rho, r->parts.n * sizeof *r->parts.rho);
	/* The continuity equation starts from rest density (or a file block's densities):
	 * summation would leave the deficit of a particle at a free surface in its density (and
	 * pressure) for good. The cell sort has reordered the particles: by id. */
	if (rho_scene) {
		for (size_t i = 0; i < r->parts.n; i++)
			r->parts.rho[i] = rho_scene[r->parts.id[i]];
		free(rho_scene);
		loops_pressure(r);
	}

	r->resolved_yaml = config_resolved_yaml(cfg);
	/* No step taken yet: the first diagnostics row says so, and the fused loop's predictor
	 * starts from rest. */
	r->dt = 0.0;
	r->dt_prev = 0.0;
	r->dt_limit = RUN_DT_NONE;
	r->last_snapshot_time = -1.0;
	run_schedule_start(r);
}

int run_init_restart(struct run *r, const struct config *cfg, int threads, const char *path)
{
	memset(r, 0, sizeof *r);
	r->cfg = *cfg;
	r->threads = threads;
	r->par_min_items = SPH_OMP_MIN_ITEMS;
	run_consts_init(&r->k, cfg);
	r->resolved_yaml = config_resolved_yaml(cfg);
	/* the motion first: a function of the config (its tables read again) */
	char err[CONFIG_FILE_LEN + 512];
	if (motion_init(&r->motion, cfg, err, sizeof err)) {
		log_error("%s: %s", path, err);
		goto fail;
	}
	if (output_checkpoint_read(path, r))
		goto fail;
	run_mass_uniform(r);
	run_neighbours_init(r);
	run_schedule_resume(r);
	r->density_step = -1; /* the checkpoint's density is not advanced yet (run.h) */
	return 0;
fail: /* (a failed checkpoint read frees its particles itself) */
	motion_free(&r->motion);
	free(r->resolved_yaml);
	r->resolved_yaml = NULL;
	return -1;
}

void run_free(struct run *r)
{
	output_free(r);
	particles_free(&r->parts);
	cells_free(&r->cells);
	verlet_free(&r->verlet);
	motion_free(&r->motion);
	free(r->resolved_yaml);
	r->resolved_yaml = NULL;
}

double run_gravity_factor(double t, double ramp)
{
	if (!(ramp > 0.0) || t >= ramp)
		return 1.0;
	if (t <= 0.0)
		return 0.0;
	/* (1 - cos(pi t / T)) / 2, written as sin^2 so that it keeps full precision near 0 */
	const double s = sin(0.5 * 3.14159265358979323846 * t / ramp);
	return s * s;
}

/* physics.gravity_ramp: the gravity of this force evaluation, from the simulated time alone. */
static void run_ramp_gravity(struct run *r)
{
	const double f = run_gravity_factor(r->time, r->cfg.gravity_ramp);
	for (int d = 0; d < r->parts.dim; d++)
		r->k.g[d] = f * r->cfg.gravity[d] + r->cfg.body_force[d];
}

/* The neighbour search for the current positions: the cell sort (and the lists built
 * anew) unless Verlet lists are on and still valid; after a restart, the cells and lists of
 * the checkpoint's build. Returns the fluid particles newly lost from the domain. */
static size_t run_neighbours(struct run *r)
{
	struct particles *P = &r->parts;
	if (!r->verlet.on || verlet_moved(r))
		return run_sort(r);
	if (!r->verlet.built) {
		/* after a restart: the cells and lists of the build the checkpoint's x_build came
		 * from (the particles are still in that sort's order, so this moves none) */
		cells_build_at(&r->cells, P, P->x_build);
		verlet_build(r);
		run_wall_density(r);
	}
	return 0;
}

/* Report the `lost` particles that the sort just moved out of the active range (they are
 * in [n_active, before)), and count them. */
static void run_report_lost(struct run *r, size_t before, size_t lost)
{
	struct particles *P = &r->parts;
	int shown = 0;
	for (size_t i = P->n_active; i < before && shown < 10; i++) {
		if (P->kind[i] != PARTICLES_FLUID)
			continue;
		log_warn("t = %.6g s: particle %lld left the domain at (%g, %g, %g)", r->time,
			 (long long)P->id[i], P->x[0][i], P->x[1][i],
			 P->dim == 3 ? P->x[2][i] : 0.0);
		shown++;
	}
	if (lost > (size_t)shown)
		log_warn("t = %.6g s: %zu more particles left the domain", r->time,
			 lost - (size_t)shown);
	r->lost_total += lost;
	P->n_fluid -= lost;
	if (P->n_fluid == 0)
		log_warn("t = %.6g s: no fluid particle is left in the domain", r->time);
}

/* Continuity density: rho += dt drho/dt over the step that led to the current positions
 * (dt = r->dt, the step taken), with the rate loops_rate just computed at the positions and
 * velocities it reached (symplectic Euler: x^{n+1}, v^{n+1}; leapfrog: x^{n+1}, v^{n+1/2}),
 * for every active particle (walls too: with the dynamic boundary their density follows the
 * fluid's approach, as the fluid's does). The density is then a position-like variable
 * moved with the new velocities, as a summed density is; advanced with the velocities the
 * step started from, density and velocity would integrate by forward Euler, which amplifies
 * every acoustic mode (docs/physics.md). Once per step (r->density_step). */
static void run_advance_density(struct run *r)
{
	struct particles *P = &r->parts;
	if (r->density_step == r->step)
		return;
	r->density_step = r->step;
	double *restrict rho = P->rho;
	const double *restrict drho = P->drho;
	const double dt = r->dt;
#pragma omp parallel for schedule(static) if (P->n_active > r->par_min_items)
	for (size_t i = 0; i < P->n_active; i++)
		rho[i] += dt * drho[i];
}

/* The traversals of one force evaluation, in the order the loop scheme needs. Surface
 * tension adds to the accelerations of either loop (in fused mode from the density just
 * summed for the current positions); its time counts with the loop's. */
static void run_traversals(struct run *r)
{
	const double t1 = progress_now();
	const int surface = r->cfg.surface_tension == CONFIG_SURFACE_AKINCI;
	if (r->cfg.loop == CONFIG_LOOP_FUSED) {
		loops_fused(r);
		/* the density just summed (rho_next) becomes the state, the old one the previous;
		 * p stays at the predicted pressure (EOS(rho) only for output) */
		loops_rotate_density(r);
		if (surface) {
			surface_normals(r);
			surface_forces(r);
		}
		r->timers.fused += progress_now() - t1;
		return;
	}
	/* summation: a density pass; continuity: the rate at the new positions and velocities,
	 * and the density advanced with it over the step that led here */
	if (r->k.rate == LOOPS_RATE_NONE) {
		loops_density(r);
	} else {
		loops_rate(r);
		run_advance_density(r);
	}
	loops_pressure(r);
	/* Adami walls: p and rho of the solids from the fluid's, before the force pass reads
	 * them (config_scene.c rejects adami with the fused loop). */
	if (r->cfg.wall_model == CONFIG_WALL_ADAMI)
		walls_pressure(r);
	const double t2 = progress_now();
	loops_force(r);
	if (surface) {
		surface_normals(r);
		surface_forces(r);
	}
	r->timers.density += t2 - t1;
	r->timers.force += progress_now() - t2;
}

void run_forces(struct run *r)
{
	const double t0 = progress_now();
	if (r->cfg.gravity_ramp > 0.0)
		run_ramp_gravity(r);
	/* moving blocks at their pose at this time (the solids' density from each other is
	 * then summed anew: run_wall_density) */
	if (r->motion.on)
		motion_place(&r->motion, &r->parts, r->time, r->par_min_items);
	const size_t before = r->parts.n_active;
	const size_t lost = run_neighbours(r);
	run_wall_density(r);
	if (lost)
		run_report_lost(r, before, lost);
	r->timers.cells += progress_now() - t0;
	run_traversals(r);
}

const char *run_dt_limit_name(enum run_dt_limit l)
{
	switch (l) {
	case RUN_DT_FIXED:
		return "fixed";
	case RUN_DT_CFL:
		return "cfl";
	case RUN_DT_FORCE:
		return "force";
	case RUN_DT_VISCOUS:
		return "viscous";
	case RUN_DT_MAX:
		return "dt_max";
	case RUN_DT_OUTPUT:
		return "output";
	case RUN_DT_NONE:
		return "none";
	}
	return "?";
}

/* Max |v| and max |a| over active fluid particles (max is exact: order does not matter). */
static void run_max_va(const struct run *r, double *vmax, double *amax)
{
	const struct particles *P = &r->parts;
	const int dim = P->dim;
	double v2 = 0.0, a2 = 0.0;
#pragma omp parallel for schedule(static) reduction(max                                            \
						    : v2, a2) if (P->n_active > r->par_min_items)
	for (size_t i = 0; i < P->n_active; i++) {
		if (P->kind[i] != PARTICLES_FLUID)
			continue;
		double sv = 0.0, sa = 0.0;
		for (int d = 0; d < dim; d++) {
			sv += P->v[d][i] * P->v[d][i];
			sa += P->a[d][i] * P->a[d][i];
		}
		if (sv > v2)
			v2 = sv;
		if (sa > a2)
			a2 = sa;
	}
	/* a moving wall's speed counts for the CFL limit too (its a is no force's); a pass of
	 * its own, so that a scene without one pays nothing (a static wall's v is 0) */
	if (r->motion.on) {
#pragma omp parallel for schedule(static) reduction(max : v2) if (P->n_active > r->par_min_items)
		for (size_t i = 0; i < P->n_active; i++) {
			if (P->kind[i] == PARTICLES_FLUID)
				continue;
			double sv = 0.0;
			for (int d = 0; d < dim; d++)
				sv += P->v[d][i] * P->v[d][i];
			if (sv > v2)
				v2 = sv;
		}
	}
	*vmax = sqrt(v2);
	*amax = sqrt(a2);
}

int run_choose_dt(struct run *r, double t_event)
{
	const struct config *cfg = &r->cfg;
	const double h = r->k.h;
	double vmax, amax;
	run_max_va(r, &vmax, &amax);
	/* The stability limits themselves (safety 1), after Monaghan (1992) and Morris et al.
	 * (1997), with the support radius h as the length: docs/physics.md. */
	const double lim_cfl = h / (r->k.sound_speed + vmax);
	const double lim_force = amax > 0.0 ? sqrt(h / amax) : INFINITY;
	const double lim_visc =
		r->k.mu > 0.0 ? 0.125 * h * h * cfg->rest_density / r->k.mu : INFINITY;
	double dt;
	enum run_dt_limit lim;
	int rc = 0;
	if (cfg->dt_fixed > 0.0) {
		dt = cfg->dt_fixed;
		lim = RUN_DT_FIXED;
		const double stable = fmin(lim_cfl, fmin(lim_force, lim_visc));
		if (dt > stable) {
			log_error(
				"t = %.6g s, step %lld: time.dt = %g s exceeds the stability limit "
				"%g s (%s); lower time.dt, or set it to 0 for the adaptive step",
				r->time, (long long)r->step, dt, stable,
				stable == lim_cfl     ? "CFL: h / (c0 + max |v|)"
				: stable == lim_force ? "force: sqrt(h / max |a|)"
						      : "viscous: 0.125 h^2 / nu");
			rc = -1;
		}
	} else {
		const double s = cfg->dt_safety;
		dt = cfg->dt_max;
		lim = RUN_DT_MAX;
		if (s * lim_cfl < dt) {
			dt = s * lim_cfl;
			lim = RUN_DT_CFL;
		}
		if (s * lim_force < dt) {
			dt = s * lim_force;
			lim = RUN_DT_FORCE;
		}
		if (s * lim_visc < dt) {
			dt = s * lim_visc;
			lim = RUN_DT_VISCOUS;
		}
	}
	if (r->time + dt * (1.0 + RUN_EVENT_TOL) >= t_event) {
		dt = t_event - r->time;
		lim = RUN_DT_OUTPUT;
	}
	r->dt_prev = r->dt;
	r->dt = dt;
	r->dt_limit = lim;
	return rc;
}

void run_kick(struct run *r, double dt)
{
	struct particles *P = &r->parts;
	for (int d = 0; d < P->dim; d++) {
		double *restrict v = P->v[d];
		const double *restrict a = P->a[d];
		const uint8_t *restrict kind = P->kind;
#pragma omp parallel for schedule(static) if (P->n_active > r->par_min_items)
		for (size_t i = 0; i < P->n_active; i++)
			if (kind[i] == PARTICLES_FLUID)
				v[i] += dt * a[i];
	}
}

void run_integrate(struct run *r)
{
	struct particles *P = &r->parts;
	const int dim = P->dim;
	const double dt = r->dt;
	/* Leapfrog's first half kick; its second comes with the next forces (run_loop). */
	const double kick = r->cfg.integrator == CONFIG_INTEGRATOR_LEAPFROG ? 0.5 * dt : dt;
	/* The drift: x += dt (v + dv), with dv the XSPH correction, or x += dt v + ds, with the
	 * shift ds = -A hs |v| dt grad C (Lind et al. 2012), |v| after the kick: the particle's
	 * own speed, or the largest fluid speed (physics.shifting.speed); or with the transport
	 * velocity v~ = v + u, u = kick x the background pressure's acceleration (Adami, Hu &
	 * Adams 2013, eq. 13: v~(t + dt/2) = v(t + dt/2) + dt/2 of it with leapfrog), kept in
	 * parts.tv for the extra stress of the next force pass. */
	const int reg = r->k.reg;
	double *speed = NULL;
	if (reg == LOOPS_REG_SHIFT) {
		speed = P->shift_speed;
		double vmax = 0.0;
#pragma omp parallel for schedule(static) reduction(max : vmax) if (P->n_active > r->par_min_items)
		for (size_t i = 0; i < P->n_active; i++) {
			double v2 = 0.0;
			for (int d = 0; d < dim; d++) {
				const double vn = P->v[d][i] + kick * P->a[d][i];
				v2 += vn * vn;
			}
			speed[i] = P->kind[i] == PARTICLES_FLUID ? sqrt(v2) : 0.0;
			vmax = fmax(vmax, speed[i]);
		}
		/* speed: max, the largest fluid speed for every particle (Xu et al. 2009) */
		if (r->cfg.shifting_speed == CONFIG_SHIFTING_MAX)
			for (size_t i = 0; i < P->n_active; i++)
				speed[i] = vmax;
	}
	for (int d = 0; d < dim; d++) {
		double *restrict x = P->x[d], *restrict v = P->v[d];
		const double *restrict a = P->a[d];
		const double *restrict dv = reg ? P->reg[d] : NULL;
		double *restrict tv = reg == LOOPS_REG_TRANSPORT ? P->tv[d] : NULL;
		const double shift = -r->k.shift_a * dt;
		const uint8_t *restrict kind = P->kind;
		/* with Verlet lists the wrap waits for the next build (run_sort, verlet.h) */
		const int periodic = ((r->cfg.periodic >> d) & 1) && !r->verlet.on;
		const double lo = r->cfg.domain_min[d], hi = r->cfg.domain_max[d], len = hi - lo;
#pragma omp parallel for schedule(static) if (P->n_active > r->par_min_items)
		for (size_t i = 0; i < P->n_active; i++) {
			if (kind[i] != PARTICLES_FLUID)
				continue;
			v[i] += kick * a[i];
			if (reg == LOOPS_REG_XSPH)
				x[i] += dt * (v[i] + dv[i]);
			else if (reg == LOOPS_REG_SHIFT)
				x[i] += dt * v[i] + shift * speed[i] * dv[i];
			else if (reg == LOOPS_REG_TRANSPORT) {
				tv[i] = kick * dv[i];
				x[i] += dt * (v[i] + tv[i]);
			} else
				x[i] += dt * v[i];
			if (periodic)
				x[i] = particles_wrap(x[i], lo, hi, len);
		}
	}
	r->step++;
	r->time = r->dt_limit == RUN_DT_FIXED
			  ? r->time_anchor + (double)(r->step - r->step_anchor) * dt
			  : r->time + dt;
}

void run_diagnostics(const struct run *r, struct run_diag *out)
{
	const struct particles *P = &r->parts;
	const int dim = P->dim;
	const size_t n = P->n_active;
	const size_t nblk = (n + RUN_SUM_BLOCK - 1) / RUN_SUM_BLOCK;
	double *ek = sph_calloc(nblk ? nblk : 1, 3 * sizeof(double), "diagnostics blocks");
	double err = 0.0, comp = 0.0, v2max = 0.0, a2max = 0.0;
	const double inv_rho0 = 1.0 / r->cfg.rest_density;
	/* the body force's potential only along axes that are not periodic */
	double g[3] = { 0.0, 0.0, 0.0 };
	for (int d = 0; d < dim; d++)
		g[d] = (r->cfg.periodic >> d) & 1 ? 0.0 : r->k.g[d];
	const struct eos *eos = &r->k.eos;
#pragma omp parallel for schedule(static) reduction(max : err, comp, v2max, a2max) if (nblk > 4)
	for (size_t b = 0; b < nblk; b++) {
		double kin = 0.0, pot = 0.0, inte = 0.0;
		const size_t i1 = (b + 1) * RUN_SUM_BLOCK < n ? (b + 1) * RUN_SUM_BLOCK : n;
		for (size_t i = b * RUN_SUM_BLOCK; i < i1; i++) {
			if (P->kind[i] != PARTICLES_FLUID)
				continue;
			double v2 = 0.0, a2 = 0.0, gz = 0.0;
			for (int d = 0; d < dim; d++) {
				v2 += P->v[d][i] * P->v[d][i];
				a2 += P->a[d][i] * P->a[d][i];
				gz -= g[d] * (P->x[d][i] - r->cfg.domain_min[d]);
			}
			kin += 0.5 * P->m[i] * v2;
			pot += P->m[i] * gz;
			inte += P->m[i] * eos_energy(eos, P->rho[i], 0);
			const double e = P->rho[i] * inv_rho0 - 1.0;
			if (fabs(e) > err)
				err = fabs(e);
			if (e > comp)
				comp = e;
			if (v2 > v2max)
				v2max = v2;
			if (a2 > a2max)
				a2max = a2;
		}
		ek[3 * b] = kin;
		ek[3 * b + 1] = pot;
		ek[3 * b + 2] = inte;
	}
	double kin = 0.0, pot = 0.0, inte = 0.0;
	for (size_t b = 0; b < nblk; b++) {
		kin += ek[3 * b];
		pot += ek[3 * b + 1];
		inte += ek[3 * b + 2];
	}
	free(ek);
	out->kinetic = kin;
	out->potential = pot;
	out->internal = inte;
	out->max_compression = comp;
	out->max_density_error = err;
	out->max_speed = sqrt(v2max);
	out->max_accel = sqrt(a2max);
}

/* Sane bounds of the state (docs/physics.md): beyond them the run is garbage even while it is
 * finite, and stopping with a clear cause beats a silent NaN later. */
#define RUN_MAX_SPEED_OVER_C 50.0 /* c0 is chosen as 10 x the largest flow speed */
#define RUN_MAX_DENSITY_RATIO 10.0

/* Whether fluid particle i is outside sane bounds; the reason, or NULL. */
static const char *run_insane(const struct particles *P, size_t i, double vmax2, double rho_max)
{
	int finite = isfinite(P->rho[i]) && P->rho[i] > 0.0;
	double v2 = 0.0;
	for (int d = 0; d < P->dim; d++) {
		finite = finite && isfinite(P->x[d][i]) && isfinite(P->v[d][i]) &&
			 isfinite(P->a[d][i]);
		v2 += P->v[d][i] * P->v[d][i];
	}
	return !finite               ? "is not finite"
	       : v2 > vmax2          ? "moves faster than 50 x the sound speed"
	       : P->rho[i] > rho_max ? "is compressed beyond 10 x rest density"
				     : NULL;
}

size_t run_check(const struct run *r, int max_report)
{
	const struct particles *P = &r->parts;
	const double vmax2 = pow(RUN_MAX_SPEED_OVER_C * r->k.sound_speed, 2);
	const double rho_max = RUN_MAX_DENSITY_RATIO * r->cfg.rest_density;
	/* Every step: a parallel count; the ordered report only when something is wrong. */
	size_t bad = 0;
#pragma omp parallel for schedule(static) reduction(+ : bad) if (P->n_active > r->par_min_items)
	for (size_t i = 0; i < P->n_active; i++)
		bad += P->kind[i] == PARTICLES_FLUID && run_insane(P, i, vmax2, rho_max);
	const struct motion *mo = &r->motion;
	if (mo->out_block >= 0) {
		log_error("t = %.6g s, step %lld: block '%s' leaves the domain with its motion "
			  "(particle %lld at (%g, %g, %g)): enlarge domain.min/max or change "
			  "blocks.%d.motion",
			  r->time, (long long)r->step, r->cfg.blocks[mo->out_block].name,
			  mo->out_id, mo->out_x[0], mo->out_x[1], mo->out_x[2], mo->out_block);
		bad++;
	}
	if (!bad || (bad == 1 && mo->out_block >= 0))
		return bad;
	int shown = 0;
	for (size_t i = 0; i < P->n_active && shown < max_report; i++) {
		const char *why =
			P->kind[i] == PARTICLES_FLUID ? run_insane(P, i, vmax2, rho_max) : NULL;
		if (!why)
			continue;
		log_error("t = %.6g s, step %lld: particle %lld %s: x = (%g, %g, %g), "
			  "v = (%g, %g, %g), rho = %g",
			  r->time, (long long)r->step, (long long)P->id[i], why, P->x[0][i],
			  P->x[1][i], P->dim == 3 ? P->x[2][i] : 0.0, P->v[0][i], P->v[1][i],
			  P->dim == 3 ? P->v[2][i] : 0.0, P->rho[i]);
		shown++;
	}
	log_error("%zu particle%s outside sane bounds: the time step may be too large for "
		  "the sound speed (time.dt, time.safety), or the equation of state too soft "
		  "or too stiff",
		  bad, bad == 1 ? "" : "s");
	return bad;
}

static int run_write_diagnostics(struct run *r)
{
	struct run_diag d;
	run_diagnostics(r, &d);
	const struct output_diag_row row = {
		.time = r->time,
		.step = r->step,
		.dt = r->dt,
		.dt_limit = run_dt_limit_name(r->dt_limit),
		.kinetic = d.kinetic,
		.potential = d.potential,
		.internal = d.internal,
		.total = d.kinetic + d.potential + d.internal,
		.max_density_error = d.max_density_error,
		.max_compression = d.max_compression,
		.max_speed = d.max_speed,
		.lost = r->lost_total,
	};
	return output_diagnostics(r, &row);
}

static int run_write_gauges(struct run *r)
{
	double values[CONFIG_MAX_GAUGES];
	gauges_measure(r, values);
	return output_gauges(r, values);
}

/* Snapshots and checkpoints show p = EOS(rho); after a fused pass p holds the predicted
 * pressure the forces used, so it is brought up to date only when something is written. */
static void run_pressure_for_output(struct run *r)
{
	if (r->cfg.loop == CONFIG_LOOP_FUSED)
		loops_pressure(r);
}

/* Whether to stop after this step: a signal, or too little wall time left for another step
 * and a checkpoint. Returns the signal number, -1 for the wall-time limit, or 0. */
static int run_stop_requested(const struct run *r, const struct progress *pg, double now,
			      double checkpoint_cost)
{
	const int sig = signals_pending();
	if (sig)
		return sig;
	const double limit = r->cfg.max_wall_time;
	if (limit <= 0.0)
		return 0;
	const int64_t steps = r->step - pg->step_start;
	const double elapsed = now - pg->wall_start;
	const double step_cost = steps > 0 ? elapsed / (double)steps : 0.0;
	/* Room for two more steps and two checkpoints (the first checkpoint's cost is guessed
	 * as one second), so that the queue's limit is never reached mid-write. */
	const double margin =
		2.0 * step_cost + 2.0 * (checkpoint_cost > 0.0 ? checkpoint_cost : 1.0);
	return elapsed + margin >= limit ? -1 : 0;
}

/* The time loop, shared by a fresh run and a restarted one. Every iteration starts from the
 * state a checkpoint holds: forces, checks, diagnostics and snapshot of the current state,
 * then dt and the kick-drift, then (when due) a checkpoint of the new state. */
static int run_loop(struct run *r, struct progress *pg)
{
	const struct config *cfg = &r->cfg;
	double wall_checkpoint = progress_now(), checkpoint_cost = 0.0;
	for (;;) {
		run_forces(r);
		/* Leapfrog: the second half kick of the last step, with the forces of the new
		 * positions. A checkpoint is taken before it, so a restart does it here too. */
		if (cfg->integrator == CONFIG_INTEGRATOR_LEAPFROG && r->step > 0)
			run_kick(r, 0.5 * r->dt);
		const int done = r->time >= cfg->t_end;
		if (run_check(r, 10)) {
			log_error("numerical failure at t = %.6g s, step %lld: writing a final "
				  "snapshot for inspection",
				  r->time, (long long)r->step);
			run_pressure_for_output(r);
			output_snapshot(r);
			return SPH_EXIT_NUMERICAL;
		}
		const double t_out = progress_now();
		/* (A continued run finds the row and snapshot of its checkpoint's time written
		 * already when the run that wrote the checkpoint got that far.) */
		if (run_event_due(r, RUN_EVENT_DIAGNOSTICS) || done) {
			if (r->step != r->out.last_step[OUTPUT_DIAG] && run_write_diagnostics(r))
				return SPH_EXIT_IO;
			run_event_done(r, RUN_EVENT_DIAGNOSTICS);
		}
		if (cfg->n_gauges > 0 && (run_event_due(r, RUN_EVENT_GAUGES) || done)) {
			if (r->step != r->out.last_step[OUTPUT_GAUGES]) {
				run_pressure_for_output(r);
				if (run_write_gauges(r))
					return SPH_EXIT_IO;
			}
			run_event_done(r, RUN_EVENT_GAUGES);
		}
		if (run_event_due(r, RUN_EVENT_SNAPSHOT) || done) {
			if (r->time != r->last_snapshot_time) {
				run_pressure_for_output(r);
				if (output_snapshot(r))
					return SPH_EXIT_IO;
				r->last_snapshot_time = r->time;
			}
			run_event_done(r, RUN_EVENT_SNAPSHOT);
		}
		r->timers.output += progress_now() - t_out;
		if (done)
			return SPH_EXIT_OK;
		/* Steps land on snapshot times (diagnostics and checkpoints never change the
		 * trajectory). */
		const double t_snap = run_event_time(r, RUN_EVENT_SNAPSHOT);
		const double t_event = t_snap < cfg->t_end ? t_snap : cfg->t_end;
		const double t0 = progress_now();
		if (run_choose_dt(r, t_event)) {
			log_error("numerical failure at t = %.6g s, step %lld: writing a final "
				  "snapshot for inspection",
				  r->time, (long long)r->step);
			run_pressure_for_output(r);
			output_snapshot(r);
			return SPH_EXIT_NUMERICAL;
		}
		run_integrate(r);
		r->timers.integrate += progress_now() - t0;
		if (r->dt_limit == RUN_DT_OUTPUT) {
			r->time = t_event; /* land exactly on the event */
			r->time_anchor = t_event;
			r->step_anchor = r->step;
		}
		progress_update(pg, r);

		/* Checkpoints never change the trajectory: they are taken between steps, and no
		 * step is shortened for them. */
		const double now = progress_now();
		const int stop = run_stop_requested(r, pg, now, checkpoint_cost);
		const int due =
			stop ||
			(cfg->checkpoint_every_steps > 0 &&
			 r->step % cfg->checkpoint_every_steps == 0) ||
			run_event_due(r, RUN_EVENT_CHECKPOINT) ||
			(cfg->checkpoint_every_wall_minutes > 0.0 &&
			 now - wall_checkpoint >= 60.0 * cfg->checkpoint_every_wall_minutes) ||
			(cfg->checkpoint_at_end && r->time >= cfg->t_end);
		if (due) {
			run_event_done(r, RUN_EVENT_CHECKPOINT);
			run_pressure_for_output(r);
			if (output_checkpoint(r))
				return SPH_EXIT_IO;
			wall_checkpoint = progress_now();
			checkpoint_cost = wall_checkpoint - now;
			r->timers.output += checkpoint_cost;
		}
		if (stop) {
			if (stop > 0)
				log_warn("signal %d: stopped at t = %.6g s, step %lld, with a "
					 "checkpoint; "
					 "resubmit with --restart latest",
					 stop, r->time, (long long)r->step);
			else
				log_warn("run.max_wall_time (%g s) nearly reached: stopped at t = "
					 "%.6g s, "
					 "step %lld, with a checkpoint; resubmit with --restart "
					 "latest",
					 cfg->max_wall_time, r->time, (long long)r->step);
			return SPH_EXIT_CHECKPOINTED;
		}
	}
}

static int run_execute(struct run *r)
{
	struct progress pg;
	progress_init(&pg, r);
	log_info("sph-run: %zu fluid + %zu solid particles, h = %g m, %d threads, output in %s/",
		 r->parts.n_fluid, r->parts.n_solid, r->k.h, r->threads, r->cfg.output_dir);
	r->step_start = r->step;
	r->report_passes_start =
		r->stats.density_passes + r->stats.force_passes + r->stats.fused_passes;
	const int code = run_loop(r, &pg);
	r->wall = progress_now() - pg.wall_start;
	progress_finish(&pg, r);
	return code;
}

int run_simulate(struct run *r, int overwrite)
{
	if (r->k.reg == LOOPS_REG_TRANSPORT && run_transport_check(r))
		return SPH_EXIT_USAGE;
	const int init = output_init(r, overwrite);
	if (init)
		return init == OUTPUT_REFUSED ? SPH_EXIT_USAGE : SPH_EXIT_IO;
	return run_execute(r);
}

int run_resume(struct run *r, int overwrite)
{
	if (r->cfg.t_end < r->time) {
		log_error("time.end = %g s is before the checkpoint's time %.9g s: a restart "
			  "continues a run, it cannot shorten it (nothing was run or written)",
			  r->cfg.t_end, r->time);
		return SPH_EXIT_USAGE;
	}
	const int init = output_resume(r, overwrite);
	if (init)
		return init == OUTPUT_REFUSED ? SPH_EXIT_USAGE : SPH_EXIT_IO;
	log_info("sph-run: continuing from t = %.6g s, step %lld", r->time, (long long)r->step);
	return run_execute(r);
}

/* Peak resident set size of this process, bytes (Linux /proc; 0 where unavailable). */
static uint64_t run_peak_rss(void)
{
	FILE *f = fopen("/proc/self/status", "r");
	if (!f)
		return 0;
	char line[256];
	uint64_t kb = 0;
	while (fgets(line, sizeof line, f))
		if (sscanf(line, "VmHWM: %" SCNu64, &kb) == 1)
			break;
	fclose(f);
	return kb * 1024;
}

int run_report_json(const struct run *r, const char *path)
{
	const double wall = r->wall;
	FILE *f = fopen(path, "w");
	if (!f) {
		log_error("%s: cannot write the report: %s", path, strerror(errno));
		return -1;
	}
	const struct run_timers *t = &r->timers;
	const double n = (double)r->parts.n_active, steps = (double)(r->step - r->step_start);
	const uint64_t rss = run_peak_rss();
	fprintf(f,
		"{\"config\": \"%s\", \"arch\": \"%s\", \"dimension\": %d, \"loop\": \"%s\", "
		"\"threads\": %d, "
		"\"particles\": %zu, \"fluid\": %zu, \"solid\": %zu, \"steps\": %lld, "
		"\"time\": %.17g, \"wall_s\": %.6g, \"particle_steps_per_s\": %.6g, "
		"\"pairs\": %llu, \"pairs_per_s\": %.6g, \"traversals\": %llu, "
		"\"t_cells_s\": %.6g, \"t_density_s\": %.6g, \"t_force_s\": %.6g, "
		"\"t_fused_s\": %.6g, \"t_integrate_s\": %.6g, \"t_output_s\": %.6g, "
		"\"verlet_skin\": %.6g, \"list_builds\": %llu, \"list_entries\": %zu, "
		"\"peak_rss_bytes\": %llu, \"rss_bytes_per_particle\": %.6g, "
		"\"snapshots_written\": %d, \"snapshot_bytes\": %llu, \"snapshot_write_s\": %.6g, "
		"\"snapshot_mb_per_s\": %.6g, \"snapshot_mb_per_s_min\": %.6g}\n",
		r->cfg.path, SPH_ARCH, r->cfg.dimension,
		r->cfg.loop == CONFIG_LOOP_FUSED ? "fused" : "two_pass", r->threads,
		r->parts.n_active, r->parts.n_fluid, r->parts.n_solid,
		(long long)(r->step - r->step_start), r->time, wall,
		wall > 0 ? n * steps / wall : 0.0, (unsigned long long)r->stats.pairs,
		wall > 0 ? (double)r->stats.pairs / wall : 0.0,
		(unsigned long long)(r->stats.density_passes + r->stats.force_passes +
				     r->stats.fused_passes - r->report_passes_start),
		t->cells, t->density, t->force, t->fused, t->integrate, t->output,
		r->cfg.verlet_skin, (unsigned long long)r->verlet.builds, r->verlet.entries,
		(unsigned long long)rss, n > 0 ? (double)rss / n : 0.0, r->out.snap_written,
		(unsigned long long)r->out.snap_bytes, r->out.snap_s, output_snapshot_mbps(&r->out),
		r->out.snap_mbps_min);
	if (fclose(f)) {
		log_error("%s: cannot write the report: %s", path, strerror(errno));
		return -1;
	}
	return 0;
}
