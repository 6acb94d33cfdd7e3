/* loops.c: the traversals' dispatch: each pass takes its instantiation (loops_body.h) from a
 * table once, never per pair, and counts what it ran. */
#include "loops_body.h"

/* The passes of each dimension and kernel (src/loops_<d>d_k<k>.c, one file each): a kernel
 * family added to kernel.h needs its two files and its entry in both rows, or the build stops
 * here. */
static const struct loops_passes *const loops_tab_2d[] = { &loops_passes_2_k0, &loops_passes_2_k1,
							   &loops_passes_2_k2, &loops_passes_2_k3 };
static const struct loops_passes *const loops_tab_3d[] = { &loops_passes_3_k0, &loops_passes_3_k1,
							   &loops_passes_3_k2, &loops_passes_3_k3 };
_Static_assert(sizeof loops_tab_2d / sizeof loops_tab_2d[0] == KERNEL_N,
	       "one 2D instantiation file per kernel family");
_Static_assert(sizeof loops_tab_3d / sizeof loops_tab_3d[0] == KERNEL_N,
	       "one 3D instantiation file per kernel family");

static const struct loops_passes *loops_of(const struct run *r)
{
	return (r->cfg.dimension == 3 ? loops_tab_3d : loops_tab_2d)[r->k.kern.type];
}

/* The optional terms of the force and fused passes, from the run's constants (a pass that
 * sums density takes no rate: loops_gather). */
static struct loops_opts loops_opts_of(const struct run *r)
{
	const struct loops_opts o = { (unsigned)r->k.visc,
				      (unsigned)r->k.rate,
				      (unsigned)r->k.reg,
				      (unsigned)r->k.noslip,
				      NULL,
				      (unsigned)r->k.p_corrected };
	return o;
}

/* Adds a pass's counts to the run's, the optional terms' pass counters from what ran. */
static void loops_count(struct run *r, const struct loops_pass_stats *ps)
{
	struct loops_stats *st = &r->stats;
	for (int t = 0; t < LOOPS_TERM_N; t++)
		st->term_lanes[t] += ps->lanes[t];
	if (ps->threads > st->threads_max)
		st->threads_max = ps->threads;
}

static void loops_count_terms(struct run *r, const struct loops_pass_stats *ps)
{
	struct loops_stats *st = &r->stats;
	const uint64_t *l = ps->lanes;
	st->last_viscosity = l[LOOPS_TERM_MULLER]       ? CONFIG_VISCOSITY_MULLER
			     : l[LOOPS_TERM_MORRIS]     ? CONFIG_VISCOSITY_MORRIS
			     : l[LOOPS_TERM_ARTIFICIAL] ? CONFIG_VISCOSITY_ARTIFICIAL
							: CONFIG_VISCOSITY_NONE;
	st->continuity_passes += l[LOOPS_TERM_CONTINUITY] > 0;
	st->diffusion_passes += l[LOOPS_TERM_DIFFUSION] > 0;
	st->xsph_passes += l[LOOPS_TERM_XSPH] > 0;
	st->shifting_passes += l[LOOPS_TERM_SHIFTING] > 0;
	st->transport_passes += l[LOOPS_TERM_TRANSPORT] > 0;
}

void loops_pressure(struct run *r)
{
	struct particles *P = &r->parts;
	const struct eos *e = &r->k.eos;
	const size_t n = P->n_active;
#pragma omp parallel for schedule(static) if (n > r->par_min_items)
	for (size_t i = 0; i < n; i++)
		P->p[i] = eos_pressure(e, P->rho[i], P->kind[i] != PARTICLES_FLUID);
}

/* 1 / rho into inv_rho, read by the force and fused passes and by continuity
 * (loops_body.h); rho is the density those passes see. */
static void loops_inverse_density(struct run *r, const double *rho)
{
	struct particles *P = &r->parts;
	double *inv = P->inv_rho;
	const size_t n = P->n_active;
#pragma omp parallel for schedule(static) if (n > r->par_min_items)
	for (size_t i = 0; i < n; i++)
		inv[i] = 1.0 / rho[i];
}

/* A pass without optional terms: the walls' own density, and the passes of other modules
 * (walls.h, surface.h). */
static void loops_other(struct run *r, loops_fn fn)
{
	const struct loops_opts o = { 0u, 0u, 0u, 0u, NULL, 0u };
	struct loops_pass_stats ps;
	fn(r, &o, &ps);
	loops_count(r, &ps);
}

void loops_wall_density(struct run *r, const uint8_t *cells)
{
	if (!r->parts.rho_wall)
		return;
	const struct loops_opts o = { 0u, 0u, 0u, 0u, cells, 0u };
	struct loops_pass_stats ps;
	loops_of(r)->wall(r, &o, &ps);
	loops_count(r, &ps);
}

void loops_adami(struct run *r)
{
	/* with no-slip, the pass also extrapolates the fluid velocity (walls.h, eqs. 22-23) */
	const struct loops_opts o = { 0u, 0u, 0u, (unsigned)r->k.noslip, NULL, 0u };
	struct loops_pass_stats ps;
	loops_of(r)->adami(r, &o, &ps);
	loops_count(r, &ps);
}

void loops_surface_normals(struct run *r)
{
	loops_other(r, loops_of(r)->normals);
}

void loops_surface_forces(struct run *r)
{
	loops_other(r, loops_of(r)->surface);
}

void loops_density(struct run *r)
{
	const struct loops_opts o = { 0u, 0u, 0u, 0u, NULL, 0u };
	struct loops_pass_stats ps;
	r->stats.pairs += loops_of(r)->density(r, &o, &ps);
	r->stats.density_passes++;
	loops_count(r, &ps);
}

void loops_rate(struct run *r)
{
	const struct loops_opts o = { 0u, (unsigned)r->k.rate, 0u, 0u, NULL, 0u };
	struct loops_pass_stats ps;
	loops_inverse_density(r, r->parts.rho);
	r->stats.pairs += loops_of(r)->rate(r, &o, &ps);
	r->stats.density_passes++;
	loops_count(r, &ps);
	loops_count_terms(r, &ps);
}

void loops_force(struct run *r)
{
	struct loops_opts o = loops_opts_of(r);
	o.rate = 0u; /* loops_rate's */
	struct loops_pass_stats ps;
	loops_inverse_density(r, r->parts.rho);
	r->stats.pairs += loops_of(r)->force(r, &o, &ps);
	r->stats.force_passes++;
	loops_count(r, &ps);
	loops_count_terms(r, &ps);
}

void loops_fused(struct run *r)
{
	struct particles *P = &r->parts;
	const size_t n = P->n_active;

	/* Predict the density of the current positions x^n from the two previous ones,
	 * rho* = rho^{n-1} + (dt_{n-1} / dt_{n-2}) (rho^{n-1} - rho^{n-2}): in symplectic Euler
	 * x^n - x^{n-1} = dt v^n, so this is the continuity equation with the previous step's
	 * velocity, an O(dt^2) error instead of the O(dt) of a plain lag (docs/physics.md). */
	const double f = r->dt_prev > 0.0 ? r->dt / r->dt_prev : 0.0;
	const struct eos *e = &r->k.eos;
#pragma omp parallel for schedule(static) if (n > r->par_min_items)
	for (size_t i = 0; i < n; i++) {
		const double rs = P->rho[i] + f * (P->rho[i] - P->rho_prev[i]);
		P->rho_star[i] = rs;
		P->p[i] = eos_pressure(e, rs, P->kind[i] != PARTICLES_FLUID);
	}

	loops_inverse_density(r, P->rho_star);
	const struct loops_opts o = loops_opts_of(r);
	struct loops_pass_stats ps;
	r->stats.pairs += loops_of(r)->fused(r, &o, &ps);
	r->stats.fused_passes++;
	loops_count(r, &ps);
	loops_count_terms(r, &ps);
}

void loops_rotate_density(struct run *r)
{
	struct particles *P = &r->parts;
	double *t = P->rho_prev;
	P->rho_prev = P->rho;
	P->rho = P->rho_next;
	P->rho_next = t;
}
