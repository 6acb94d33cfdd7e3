/* loops.c: the traversals' dispatch: each pass takes its instantiation (loops_body.h) from a
 * table once, never per pair. */
#include "loops_body.h"

/* Counts the optional terms the force instantiation just run computed. */
static void loops_count_terms(struct run *r)
{
	struct loops_stats *st = &r->stats;
	st->last_viscosity = r->k.visc;
	st->continuity_passes += r->k.rate != LOOPS_RATE_NONE;
	st->diffusion_passes += r->k.rate == LOOPS_RATE_DIFFUSION;
	st->xsph_passes += r->k.reg == LOOPS_REG_XSPH;
	st->shifting_passes += r->k.reg == LOOPS_REG_SHIFT;
}

void loops_pressure(struct run *r)
{
	struct particles *P = &r->parts;
	const struct eos *e = &r->k.eos;
	const size_t n = P->n_active;
#pragma omp parallel for schedule(static) if (n > SPH_OMP_MIN_ITEMS)
	for (size_t i = 0; i < n; i++)
		P->p[i] = eos_pressure(e, P->rho[i], P->kind[i] != PARTICLES_FLUID);
}

/* 1 / rho into the reorder scratch (n doubles), read by the force and fused passes and by
 * continuity (loops_body.h); rho is the density those passes see. */
static void loops_inverse_density(struct run *r, const double *rho)
{
	struct particles *P = &r->parts;
	double *inv = P->scratch;
	const size_t n = P->n_active;
#pragma omp parallel for schedule(static) if (n > SPH_OMP_MIN_ITEMS)
	for (size_t i = 0; i < n; i++)
		inv[i] = 1.0 / rho[i];
}

/* The instantiation tables by dimension and kernel (src/loops_<d>d_k<k>.c) */
static const loops_fn *const loops_density_tab[2][4] = {
	{ &loops_density_2_k0, &loops_density_2_k1, &loops_density_2_k2, &loops_density_2_k3 },
	{ &loops_density_3_k0, &loops_density_3_k1, &loops_density_3_k2, &loops_density_3_k3 },
};
static const loops_fn (*const loops_force_tab[2][4])[4][3][3] = {
	{ loops_force_2_k0, loops_force_2_k1, loops_force_2_k2, loops_force_2_k3 },
	{ loops_force_3_k0, loops_force_3_k1, loops_force_3_k2, loops_force_3_k3 },
};
static const loops_fn (*const loops_fused_tab[2][4])[4][1][3] = {
	{ loops_fused_2_k0, loops_fused_2_k1, loops_fused_2_k2, loops_fused_2_k3 },
	{ loops_fused_3_k0, loops_fused_3_k1, loops_fused_3_k2, loops_fused_3_k3 },
};

static const loops_wall_fn *const loops_wall_tab[2][4] = {
	{ &loops_wall_2_k0, &loops_wall_2_k1, &loops_wall_2_k2, &loops_wall_2_k3 },
	{ &loops_wall_3_k0, &loops_wall_3_k1, &loops_wall_3_k2, &loops_wall_3_k3 },
};

void loops_wall_density(struct run *r)
{
	if (r->parts.rho_wall)
		(*loops_wall_tab[r->cfg.dimension == 3][r->k.kern.type])(r);
}

void loops_density(struct run *r)
{
	const int d3 = r->cfg.dimension == 3;
	r->stats.pairs += (*loops_density_tab[d3][r->k.kern.type])(r);
	r->stats.density_passes++;
	loops_pressure(r);
}

void loops_force(struct run *r)
{
	const int d3 = r->cfg.dimension == 3, v = r->k.visc;
	loops_inverse_density(r, r->parts.rho);
	r->stats.pairs += loops_force_tab[d3][r->k.kern.type][0][v][r->k.rate][r->k.reg](r);
	r->stats.force_passes++;
	loops_count_terms(r);
}

void loops_fused(struct run *r)
{
	struct particles *P = &r->parts;
	const int d3 = r->cfg.dimension == 3, v = r->k.visc;
	const size_t n = P->n_active;

	/* Predict the density of the current positions x^n from the two previous ones,
	 * rho* = rho^{n-1} + (dt_{n-1} / dt_{n-2}) (rho^{n-1} - rho^{n-2}): in symplectic Euler
	 * x^n - x^{n-1} = dt v^n, so this is the continuity equation with the previous step's
	 * velocity, an O(dt^2) error instead of the O(dt) of a plain lag (docs/physics.md). */
	const double f = r->dt_prev > 0.0 ? r->dt / r->dt_prev : 0.0;
	const struct eos *e = &r->k.eos;
#pragma omp parallel for schedule(static) if (n > SPH_OMP_MIN_ITEMS)
	for (size_t i = 0; i < n; i++) {
		const double rs = P->rho[i] + f * (P->rho[i] - P->rho_prev[i]);
		P->rho_star[i] = rs;
		P->p[i] = eos_pressure(e, rs, P->kind[i] != PARTICLES_FLUID);
	}

	loops_inverse_density(r, P->rho_star);
	r->stats.pairs += loops_fused_tab[d3][r->k.kern.type][0][v][0][r->k.reg](r);
	r->stats.fused_passes++;
	loops_count_terms(r);
	/* Rotate: the new density becomes the state, the old one the previous. P->p still holds
	 * the predicted pressure: only output needs EOS(rho), so run.c calls loops_pressure when
	 * it writes (not every step). */
	double *t = P->rho_prev;
	P->rho_prev = P->rho;
	P->rho = P->rho_next;
	P->rho_next = t;
}
