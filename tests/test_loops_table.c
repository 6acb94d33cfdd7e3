/* test_loops_table.c: every combination the neighbour-loop layer can run (loop scheme,
 * dimension, kernel, viscosity, density method and diffusion, XSPH or shifting, cells or
 * Verlet lists, walls) against one O(N^2) brute force of all the terms, written from the
 * formulas of docs/physics.md (not from loops_body.h); the term counters checked from what ran
 * (a term that is off ran over no pair, a term that is on over some); the passes of the
 * Adami walls and of Akinci's surface tension on the same layer, with cells and lists, against
 * their formulas (walls.h, surface.h); and the loops of every
 * combination run on two threads where they are parallel, bitwise equal to one thread. */
#include "test_util.h"

#include <math.h>
#include <omp.h>

#include "log.h"
#include "run.h"
#include "surface.h"
#include "walls.h"

/* One combination of the table. */
struct combo {
	int dim;
	enum config_loop loop;
	int kernel;
	enum config_viscosity visc;
	int density; /* 0 summation, 1 continuity, 2 + Molteni, 3 + Fourtakas */
	int reg;     /* 0 none, 1 XSPH, 2 shifting, 3 transport velocity */
	int lists;
	int walls;
	int adami;    /* physics.wall.model: adami */
	int surface;  /* physics.surface_tension.model: akinci */
	int noslip;   /* physics.wall.no_slip (with adami) */
	int corr;     /* physics.pressure_form: corrected (1), with physics.corrected_surface (2) */
	int periodic; /* every axis periodic (with lists: seam lists, verlet.h) */
};

static double urand(void)
{
	return (double)rand() / ((double)RAND_MAX + 1.0);
}

/* A small closed tank, walls 3 spacings thick on three sides, the fluid block's particles
 * then scattered over the whole domain with random velocities (and, for continuity, random
 * densities): every neighbour case and every term is exercised. */
static struct run *combo_run(const struct combo *t, unsigned seed)
{
	struct config c;
	struct config_block *b = test_config_defaults(&c, t->dim);
	for (int d = 0; d < t->dim; d++) {
		c.domain_min[d] = 0.0;
		/* periodic: every axis three cells of the lists' side h (1 + skin) at least */
		c.domain_max[d] = d == 0 || t->periodic ? 1.0 : 0.8;
	}
	c.spacing = t->dim == 3 ? 0.1 : 0.05;
	for (int d = 0; d < t->dim; d++) {
		b->min[d] = 3.0 * c.spacing;
		b->max[d] = b->min[d] + (t->dim == 3 ? 0.4 : 0.5);
	}
	if (t->walls)
		for (int w = 0; w < 3; w++) {
			struct config_block *s = &c.blocks[c.n_blocks++];
			s->kind = CONFIG_BLOCK_SOLID;
			s->shape = CONFIG_SHAPE_BOX;
			for (int d = 0; d < t->dim; d++) {
				s->min[d] = c.domain_min[d];
				s->max[d] = c.domain_max[d];
			}
			if (w == 0)
				s->max[t->dim - 1] = 3.0 * c.spacing;
			else if (w == 1)
				s->max[0] = 3.0 * c.spacing;
			else
				s->min[0] = c.domain_max[0] - 3.0 * c.spacing;
		}
	c.loop = t->loop;
	c.kernel = (enum config_kernel)t->kernel;
	c.viscosity = t->visc;
	c.viscosity_mu = 0.5;
	c.viscosity_alpha = 0.5;
	c.viscosity_beta = 1.0;
	c.eos_clamp_negative = 0;
	c.body_force[0] = 0.7; /* g and the body force both enter */
	if (t->density) {
		c.density = CONFIG_DENSITY_CONTINUITY;
		c.diffusion = t->density == 2   ? CONFIG_DIFFUSION_MOLTENI
			      : t->density == 3 ? CONFIG_DIFFUSION_FOURTAKAS
						: CONFIG_DIFFUSION_NONE;
		c.diffusion_delta = 0.1;
	}
	if (t->reg == 1)
		c.xsph_epsilon = 0.5;
	else if (t->reg == 2) {
		c.shifting_coefficient = 2.0;
		c.shifting_threshold = 0.6;
		/* half the kernels with the delta+ pair weight */
		c.shifting_repulsion = t->kernel % 2 ? 0.2 : 0.0;
	} else if (t->reg == 3)
		c.transport_background = 3.0e4;
	c.verlet_skin = t->lists ? 0.2 : 0.0;
	c.periodic = t->periodic ? (1 << t->dim) - 1 : 0;
	if (t->adami)
		c.wall_model = CONFIG_WALL_ADAMI;
	c.wall_no_slip = t->noslip;
	if (t->corr)
		c.pressure_form = CONFIG_PRESSURE_CORRECTED;
	if (t->corr == 2) /* the scattered particles fall on both sides of it */
		c.corrected_surface = 0.75;
	if (t->surface) {
		c.surface_tension = CONFIG_SURFACE_AKINCI;
		c.surface_tension_coefficient = 0.05;
	}
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 2);
	struct particles *P = &r->parts;
	srand(seed);
	for (size_t i = 0; i < P->n; i++) {
		if (P->kind[i] != PARTICLES_FLUID)
			continue;
		for (int d = 0; d < t->dim; d++) {
			const double lo = c.domain_min[d], hi = c.domain_max[d];
			P->x[d][i] = lo + 0.02 + (hi - lo - 0.04) * urand();
			P->v[d][i] = urand() - 0.5;
		}
		if (t->density)
			P->rho[i] = 1000.0 * (1.0 + 0.02 * (urand() - 0.5));
		/* transport velocity: some v~ - v of a last drift (a solid's stays 0) */
		for (int d = 0; d < t->dim && t->reg == 3; d++)
			P->tv[d][i] = 0.1 * (urand() - 0.5);
	}
	return r;
}

/* x_a - x_b, the nearest image along periodic axes, and its square. */
static double pair_r2(const struct run *r, size_t a, size_t b, double dx[3])
{
	const struct particles *P = &r->parts;
	double r2 = 0.0;
	for (int d = 0; d < 3; d++) {
		dx[d] = d < P->dim ? P->x[d][a] - P->x[d][b] : 0.0;
		if ((r->cfg.periodic >> d) & 1) {
			const double len = r->cfg.domain_max[d] - r->cfg.domain_min[d];
			dx[d] -= len * nearbyint(dx[d] / len);
		}
		r2 += dx[d] * dx[d];
	}
	return r2;
}

/* The expected results of one force evaluation. */
struct expect {
	double *rho;  /* summation: the summed density (all particles) */
	double *drho; /* continuity: drho/dt */
	double *acc;  /* fluid: acceleration, 3 per particle */
	double *reg;  /* fluid: XSPH velocity correction, shifting grad C or the background
			 pressure's acceleration, 3 per particle */
	int *near;    /* 1 where a fluid particle lies within h (solids elsewhere are not summed) */
	size_t n_sym, n_corr; /* corrected_surface: fluid particles given each form */
};

/* The brute force. rho_in: the density the forces read (the summed one, the continuity
 * state, or the fused loop's prediction); pressure p = EOS(rho_in). vw (3 per particle, or
 * NULL): the velocity of a solid b in the viscous Laplacian term (Adami's no-slip velocity);
 * NULL: its own. */
static void brute_force(const struct run *r, const double *rho_in, const double *vw,
			struct expect *e)
{
	const struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const struct run_consts *k = &r->k;
	const int kt = K->type, dim = P->dim;
	const size_t n = P->n_active;
	const double hs = 0.5 * K->h, eta2 = 0.01 * hs * hs, c0 = k->sound_speed;
	e->n_sym = e->n_corr = 0;
	for (size_t a = 0; a < n; a++) {
		const int fa = P->kind[a] == PARTICLES_FLUID;
		const double pa = eos_pressure(&k->eos, rho_in[a], !fa);
		double rho = 0.0, drho = 0.0, diff = 0.0, shep = 0.0;
		double f[3] = { 0, 0, 0 }, g[3] = { 0, 0, 0 };
		/* corrected pressure: sum_b V_b (p_b - p_a) grad W_ab and the moment matrix
		 * sum_b V_b (x_b - x_a) (x) grad W_ab (Bonet & Lok 1999) */
		double gp[3] = { 0, 0, 0 }, mm[3][3] = { { 0 } };
		double fs[3] = { 0, 0, 0 }; /* and the symmetric form, for corrected_surface */
		double lapm = 0.0; /* and the Laplacian's second moment sum_b V_b lap_ab r^2 */
		/* transport velocity (Adami et al. 2013): V_a, u_a = v~_a - v_a */
		const double va = P->m[a] / rho_in[a];
		double ua[3] = { 0, 0, 0 }, fa3[3] = { 0, 0, 0 }; /* and its extra stress */
		for (int d = 0; d < dim && k->reg == LOOPS_REG_TRANSPORT; d++)
			ua[d] = P->tv[d][a];
		e->near[a] = 0;
		for (size_t b = 0; b < n; b++) {
			double dx[3];
			const double r2 = pair_r2(r, a, b, dx);
			if (r2 >= K->h2)
				continue;
			const int fb = P->kind[b] == PARTICLES_FLUID;
			e->near[a] |= fb;
			const double w = kernel_w(K, kt, r2), mb = P->m[b];
			rho += mb * w;              /* Müller et al. 2003, eq. 3 */
			shep += mb / rho_in[b] * w; /* Shepard sum, self included */
			if (r2 == 0.0)
				continue; /* no direction: no gradient term */
			const double rr = sqrt(r2), F = kernel_f(K, kt, rr);
			double vx = 0.0, gx = 0.0;
			for (int d = 0; d < dim; d++) {
				vx += (P->v[d][a] - P->v[d][b]) * dx[d];
				gx += k->g[d] * dx[d];
			}
			drho += mb * F * vx; /* Monaghan 1992 */
			if (fb) /* delta-SPH, fluid pairs (Molteni & Colagrossi 2009, Fourtakas 2019) */
				diff += mb / rho_in[b] *
					(rho_in[b] - rho_in[a] + k->diffusion_hydrostatic * gx) * F;
			const double pb = eos_pressure(&k->eos, rho_in[b], !fb);
			/* transport velocity: u . grad W of a and b, (V_a^2 + V_b^2) F */
			double uga = 0.0, ugb = 0.0;
			const double vb = mb / rho_in[b], w2f = (va * va + vb * vb) * F;
			for (int d = 0; d < dim && k->reg == LOOPS_REG_TRANSPORT; d++) {
				uga += ua[d] * F * dx[d];
				ugb += P->tv[d][b] * F * dx[d];
			}
			if (k->visc == CONFIG_VISCOSITY_MULLER)
				lapm += mb / rho_in[b] * kernel_lap(K, kt, rr) * r2;
			else if (k->visc == CONFIG_VISCOSITY_MORRIS)
				lapm += mb / rho_in[b] * (-2.0 * F * r2 / (r2 + eta2)) * r2;
			for (int d = 0; d < dim; d++) {
				const double dv = P->v[d][b] - P->v[d][a];
				/* Adami et al. 2012, eq. 23: v_w of a solid b in the viscous term */
				const double dvv = vw && !fb ? vw[3 * b + d] - P->v[d][a] : dv;
				if (k->p_corrected) {
					gp[d] += mb / rho_in[b] * (pb - pa) * F * dx[d];
					fs[d] -= mb * (pa + pb) / (rho_in[a] * rho_in[b]) * F *
						 dx[d];
					for (int j = 0; j < dim; j++)
						mm[d][j] -= mb / rho_in[b] * F * dx[d] * dx[j];
				} else
					f[d] -= mb * (pa + pb) * k->p_factor /
						(rho_in[a] * rho_in[b]) * F * dx[d]; /* eq. 10 */
				if (k->visc == CONFIG_VISCOSITY_MULLER)              /* eq. 14 */
					f[d] += k->mu * mb * dvv / (rho_in[a] * rho_in[b]) *
						kernel_lap(K, kt, rr);
				else if (k->visc ==
					 CONFIG_VISCOSITY_MORRIS) /* Morris 1997, eq. 8 */
					f[d] += k->mu * mb * dvv / (rho_in[a] * rho_in[b]) *
						(-2.0 * F * r2 / (r2 + eta2));
				else if (k->visc == CONFIG_VISCOSITY_ARTIFICIAL && vx < 0.0) {
					const double mu = hs * vx / (r2 + eta2); /* Monaghan 1992 */
					const double pi =
						(-k->av_alpha_c * mu + k->av_beta * mu * mu) /
						(0.5 * (rho_in[a] + rho_in[b]));
					f[d] -= mb * pi * F * dx[d];
				}
				if (k->reg == LOOPS_REG_XSPH && fb) /* Monaghan 1989 */
					g[d] += k->xsph_eps * 2.0 * mb / (rho_in[a] + rho_in[b]) *
						dv * w;
				else if (k->reg == LOOPS_REG_SHIFT) { /* Lind et al. 2012 */
					/* Sun et al. 2017: 1 + R (W_ab / W(dx))^4 */
					const double q =
						w /
						kernel_w(K, kt, r->cfg.spacing * r->cfg.spacing);
					g[d] += mb / rho_in[b] * F * dx[d] *
						(1.0 + r->cfg.shifting_repulsion * pow(q, 4.0));
				} else if (k->reg == LOOPS_REG_TRANSPORT) {
					/* eq. 13: -p_b / m_a sum_b (V_a^2 + V_b^2) grad W_ab */
					g[d] -= k->tv_pb / P->m[a] * w2f * dx[d];
					/* eq. 8, A = rho v (x) u: (A . grad W)_d = rho v_d u . grad W */
					fa3[d] += (va * va + vb * vb) / P->m[a] * 0.5 *
						  (rho_in[a] * P->v[d][a] * uga +
						   rho_in[b] * P->v[d][b] * ugb);
				}
			}
		}
		if (k->p_corrected && r->cfg.corrected_surface > 0.0 &&
		    test_min_eigen(mm, dim) < r->cfg.corrected_surface) {
			/* near a free surface (Marrone et al. 2010): the symmetric form and the
			 * plain Laplacian */
			for (int d = 0; d < dim; d++)
				f[d] += fs[d];
			e->n_sym += (size_t)fa;
		} else if (k->p_corrected) {
			e->n_corr += (size_t)fa;
			/* L gp by Gaussian elimination with partial pivoting; det M from the pivots,
			 * the uncorrected gradient where it is below LOOPS_CORR_DET_MIN */
			double A[3][4], det = 1.0;
			for (int i = 0; i < dim; i++) {
				for (int j = 0; j < dim; j++)
					A[i][j] = mm[i][j];
				A[i][dim] = gp[i];
			}
			for (int c = 0; c < dim; c++) {
				int piv = c;
				for (int i = c + 1; i < dim; i++)
					if (fabs(A[i][c]) > fabs(A[piv][c]))
						piv = i;
				if (piv != c) {
					det = -det;
					for (int j = 0; j <= dim; j++) {
						const double tmp = A[c][j];
						A[c][j] = A[piv][j];
						A[piv][j] = tmp;
					}
				}
				det *= A[c][c];
				for (int i = c + 1; i < dim && A[c][c] != 0.0; i++) {
					const double q = A[i][c] / A[c][c];
					for (int j = c; j <= dim; j++)
						A[i][j] -= q * A[c][j];
				}
			}
			double sol[3] = { gp[0], gp[1], gp[2] };
			/* f holds the viscous terms alone here: the Laplacian's normalised to
			 * 2 dim / its second moment where the gradient is corrected */
			if (det >= LOOPS_CORR_DET_MIN && (k->visc == CONFIG_VISCOSITY_MULLER ||
							  k->visc == CONFIG_VISCOSITY_MORRIS))
				for (int d = 0; d < dim; d++)
					f[d] *= 2.0 * dim / lapm;
			if (det >= LOOPS_CORR_DET_MIN)
				for (int i = dim - 1; i >= 0; i--) {
					double v = A[i][dim];
					for (int j = i + 1; j < dim; j++)
						v -= A[i][j] * sol[j];
					sol[i] = v / A[i][i];
				}
			for (int d = 0; d < dim; d++)
				f[d] -= sol[d] / rho_in[a];
		}
		e->rho[a] = rho;
		e->drho[a] = drho;
		if (fa && k->rate == LOOPS_RATE_DIFFUSION)
			e->drho[a] += -2.0 * r->cfg.diffusion_delta * hs * c0 * diff;
		if (k->reg == LOOPS_REG_SHIFT && shep < k->shift_threshold)
			g[0] = g[1] = g[2] = 0.0; /* near a free surface: not shifted */
		for (int d = 0; d < 3; d++) {
			e->acc[3 * a + d] = d < dim ? f[d] + fa3[d] + k->g[d] : 0.0;
			e->reg[3 * a + d] = g[d];
		}
	}
}

/* Adami et al. 2012, eqs. 27-28 (walls.h) for every solid particle, from the fluid's p and
 * rho as the pass read them; and eqs. 22-23, vw = 2 v_wall - sum_f v_f W / sum_f W (3 per
 * particle; v_wall without fluid in reach). */
static void brute_adami(const struct run *r, double *p, double *rho, double *vw)
{
	const struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	for (size_t w = 0; w < P->n_active; w++) {
		if (P->kind[w] == PARTICLES_FLUID)
			continue;
		double sw = 0.0, spw = 0.0, srw[3] = { 0, 0, 0 }, svw[3] = { 0, 0, 0 };
		for (size_t f = 0; f < P->n_active; f++) {
			double dx[3];
			const double r2 = pair_r2(r, w, f, dx);
			if (P->kind[f] != PARTICLES_FLUID || r2 >= K->h2)
				continue;
			const double W = kernel_w(K, K->type, r2);
			sw += W;
			spw += P->p[f] * W;
			for (int d = 0; d < 3; d++) {
				srw[d] += P->rho[f] * dx[d] * W;
				svw[d] += (d < P->dim ? P->v[d][f] : 0.0) * W;
			}
		}
		for (int d = 0; d < P->dim; d++)
			vw[3 * w + d] = sw > 0.0 ? 2.0 * P->v[d][w] - svw[d] / sw : P->v[d][w];
		p[w] = walls_adami_pressure(&r->k.eos, r->k.g, P->dim, sw, spw, srw);
		rho[w] = sw > 0.0 ? eos_density(&r->k.eos, p[w]) : r->cfg.rest_density;
	}
}

/* Akinci et al. 2013 (surface.h): the normals n_a = h sum_b m_b / rho_b grad W_ab (eq. 4),
 * then the acceleration -gamma sum_b K_ab (m_b C(r) x_ab / r + n_a - n_b) (eqs. 1, 3, 5) of
 * every fluid particle over its fluid neighbours at r > 0, from rho as the passes read it. */
static void brute_surface(const struct run *r, double *nrm, double *acc)
{
	const struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const size_t n = P->n_active;
	const double h = K->h, gamma = r->cfg.surface_tension_coefficient;
	const double cc = surface_cohesion_norm(P->dim, h), rho0 = r->cfg.rest_density;
	for (int pass = 0; pass < 2; pass++)
		for (size_t a = 0; a < n; a++) {
			double sum[3] = { 0, 0, 0 };
			for (size_t b = 0; b < n && P->kind[a] == PARTICLES_FLUID; b++) {
				double dx[3];
				const double r2 = pair_r2(r, a, b, dx);
				if (P->kind[b] != PARTICLES_FLUID || r2 >= K->h2 || r2 == 0.0)
					continue;
				const double rr = sqrt(r2), F = kernel_f(K, K->type, rr);
				const double kab = 2.0 * rho0 / (P->rho[a] + P->rho[b]);
				const double coh = P->m[b] * surface_cohesion(cc, h, rr) / rr;
				for (int d = 0; d < 3; d++) {
					if (pass == 0)
						sum[d] += P->m[b] / P->rho[b] * F * dx[d];
					else
						sum[d] -= gamma * kab *
							  (coh * dx[d] + nrm[3 * a + d] -
							   nrm[3 * b + d]);
				}
			}
			for (int d = 0; d < 3; d++)
				(pass == 0 ? nrm : acc)[3 * a + d] =
					d < P->dim ? (pass == 0 ? h : 1.0) * sum[d] : 0.0;
		}
}

/* max |x - y| over max |y| of the particles `use` keeps; NaN when a difference is NaN */
static double rel_err(const double *x, size_t sx, const double *y, size_t sy, size_t n, int comps,
		      const int *use)
{
	double emax = 0.0, ymax = 0.0;
	for (size_t i = 0; i < n; i++)
		for (int c = 0; c < comps; c++)
			if (!use || use[i]) {
				const double yv = y[i * sy + (size_t)c];
				const double xv = x[i * sx + (size_t)c];
				const double e = fabs(xv - yv);
				ymax = fmax(ymax, fabs(yv));
				/* a NaN is an error (fmax would drop it) */
				emax = e > emax || e != e ? e : emax;
			}
	return emax != emax ? emax : ymax > 0.0 ? emax / ymax : emax;
}

/* The terms a combination must run, as counted in loops_stats.term_lanes. */
static int term_on(const struct combo *t, int term)
{
	switch (term) {
	case LOOPS_TERM_DENSITY:
		return t->density == 0;
	case LOOPS_TERM_PRESSURE:
		return 1;
	case LOOPS_TERM_MULLER:
		return t->visc == CONFIG_VISCOSITY_MULLER;
	case LOOPS_TERM_MORRIS:
		return t->visc == CONFIG_VISCOSITY_MORRIS;
	case LOOPS_TERM_ARTIFICIAL:
		return t->visc == CONFIG_VISCOSITY_ARTIFICIAL;
	case LOOPS_TERM_CONTINUITY:
		return t->density != 0;
	case LOOPS_TERM_DIFFUSION:
		return t->density >= 2;
	case LOOPS_TERM_XSPH:
		return t->reg == 1;
	case LOOPS_TERM_SHIFTING:
		return t->reg == 2;
	case LOOPS_TERM_TRANSPORT:
		return t->reg == 3;
	case LOOPS_TERM_ADAMI:
		return t->adami;
	case LOOPS_TERM_NOSLIP:
		return t->noslip;
	case LOOPS_TERM_NORMALS:
	case LOOPS_TERM_SURFACE:
		return t->surface;
	default:
		return -1;
	}
}

/* One combination: a force evaluation against the brute force, and the terms that ran. */
static void check_combo(const struct combo *t, unsigned seed, double *worst)
{
	struct run *r = combo_run(t, seed);
	struct particles *P = &r->parts;
	const size_t n0 = P->n_active;
	const int summation = t->density == 0, fused = t->loop == CONFIG_LOOP_FUSED;
	/* the continuity state before the step (the force pass does not change it), by id */
	double *rho_state = malloc(n0 * sizeof *rho_state);
	for (size_t i = 0; i < n0; i++)
		rho_state[P->id[i]] = P->rho[i];
	uint64_t before[LOOPS_TERM_N];
	memcpy(before, r->stats.term_lanes, sizeof before);
	run_forces(r); /* sorts: compare in the sorted order, by id */
	const size_t n = P->n_active;
	assert_int_equal(n, n0);
	for (int term = 0; term < LOOPS_TERM_N; term++) {
		const uint64_t ran = r->stats.term_lanes[term] - before[term];
		if (term_on(t, term) != (ran > 0))
			fail_msg("term %d ran over %llu lanes, expected %s", term,
				 (unsigned long long)ran, term_on(t, term) ? "some" : "none");
	}
	/* the density the forces read */
	double *rho_in = malloc(n * sizeof *rho_in);
	struct expect e;
	e.rho = malloc(n * sizeof *e.rho);
	e.drho = malloc(n * sizeof *e.drho);
	e.acc = malloc(3 * n * sizeof *e.acc);
	e.reg = malloc(3 * n * sizeof *e.reg);
	e.near = malloc(n * sizeof *e.near);
	if (fused)
		memcpy(rho_in, P->rho_star, n * sizeof *rho_in);
	else if (summation) {
		/* the summed density of the current positions: brute force once for it */
		memcpy(rho_in, P->rho, n * sizeof *rho_in);
		brute_force(r, rho_in, NULL, &e);
		for (size_t a = 0; a < n; a++)
			rho_in[a] = e.near[a] || P->kind[a] == PARTICLES_FLUID
					    ? e.rho[a]
					    : r->cfg.rest_density;
	} else
		for (size_t a = 0; a < n; a++)
			rho_in[a] = rho_state[P->id[a]];
	brute_force(r, rho_in, NULL, &e);
	int *fluid = malloc(n * sizeof *fluid), *summed = malloc(n * sizeof *summed);
	for (size_t a = 0; a < n; a++) {
		fluid[a] = P->kind[a] == PARTICLES_FLUID;
		summed[a] = fluid[a] || e.near[a];
	}
	double err[4] = { 0, 0, 0, 0 }; /* rho or drho, a (Adami: p, rho), reg, normals */
	double *acc = malloc(3 * n * sizeof *acc), *reg = malloc(3 * n * sizeof *reg);
	for (size_t a = 0; a < n; a++)
		for (int d = 0; d < 3; d++) {
			acc[3 * a + d] = d < t->dim ? P->a[d][a] : 0.0;
			reg[3 * a + d] = t->reg && d < t->dim ? P->reg[d][a] : 0.0;
		}
	if (t->surface) {
		/* the surface passes run last, from the density as it is now */
		double *nrm = malloc(3 * n * sizeof *nrm), *sacc = malloc(3 * n * sizeof *sacc);
		double *got = malloc(3 * n * sizeof *got);
		brute_surface(r, nrm, sacc);
		for (size_t a = 0; a < n; a++)
			for (int d = 0; d < 3; d++) {
				got[3 * a + d] = d < t->dim ? P->n_surf[d][a] : 0.0;
				e.acc[3 * a + d] += sacc[3 * a + d];
			}
		err[3] = rel_err(got, 3, nrm, 3, n, t->dim, fluid);
		free(nrm);
		free(sacc);
		free(got);
	}
	if (summation)
		err[0] = rel_err(P->rho, 1, e.rho, 1, n, 1, t->adami ? fluid : summed);
	else
		err[0] = rel_err(P->drho, 1, e.drho, 1, n, 1, NULL);
	if (t->adami) {
		/* the walls' p and rho (and no-slip velocity); the force pass then reads those:
		 * the fluid's accelerations against the brute force with the walls' density from
		 * eq. 28 and, with no-slip, their velocity from eq. 23 in the viscous term */
		double *p = calloc(n, sizeof *p), *rho = calloc(n, sizeof *rho);
		double *vw = calloc(3 * n, sizeof *vw);
		int *solid = calloc(n, sizeof *solid);
		brute_adami(r, p, rho, vw);
		for (size_t a = 0; a < n; a++)
			solid[a] = !fluid[a];
		err[1] = fmax(rel_err(P->p, 1, p, 1, n, 1, solid),
			      rel_err(P->rho, 1, rho, 1, n, 1, solid));
		if (t->noslip) {
			double *got = calloc(3 * n, sizeof *got);
			for (size_t a = 0; a < n; a++)
				for (int d = 0; d < t->dim; d++)
					got[3 * a + d] = P->v_noslip[d][a];
			err[1] = fmax(err[1], rel_err(got, 3, vw, 3, n, t->dim, solid));
			free(got);
		}
		for (size_t a = 0; a < n; a++)
			if (solid[a])
				rho_in[a] = rho[a];
		brute_force(r, rho_in, t->noslip ? vw : NULL, &e);
		err[1] = fmax(err[1], rel_err(acc, 3, e.acc, 3, n, t->dim, fluid));
		free(p);
		free(rho);
		free(vw);
		free(solid);
	} else
		err[1] = rel_err(acc, 3, e.acc, 3, n, t->dim, fluid);
	if (t->reg)
		err[2] = rel_err(reg, 3, e.reg, 3, n, t->dim, fluid);
	/* corrected_surface: the scattered fluid took both forms (without walls it is too
	 * sparse for a full support anywhere) */
	if (t->corr == 2 && t->walls && !(e.n_sym > 0 && e.n_corr > 0))
		fail_msg("corrected_surface: %zu particles symmetric, %zu corrected", e.n_sym,
			 e.n_corr);
	for (int i = 0; i < 4; i++)
		worst[i] = err[i] > worst[i] || err[i] != err[i] ? err[i] : worst[i];
	if (!(err[0] <= 1e-12 && err[1] <= 1e-10 && err[2] <= 1e-10 && err[3] <= 1e-12))
		fail_msg("dim %d %s kernel %d viscosity %d density %d reg %d lists %d walls %d "
			 "adami %d no-slip %d surface %d: rel. errors density %.1e, a (Adami: p, "
			 "rho) %.1e, "
			 "reg %.1e, normals %.1e",
			 t->dim, fused ? "fused" : "two_pass", t->kernel, t->visc, t->density,
			 t->reg, t->lists, t->walls, t->adami, t->noslip, t->surface, err[0],
			 err[1], err[2], err[3]);
	free(rho_state);
	free(rho_in);
	free(e.rho);
	free(e.drho);
	free(e.acc);
	free(e.reg);
	free(e.near);
	free(fluid);
	free(summed);
	free(acc);
	free(reg);
	run_free(r);
	free(r);
}

/* The table: every combination the config accepts (fused only with summation density). */
static int combo_next(struct combo *t, int i)
{
	int v = i;
	t->lists = v % 2;
	v /= 2;
	t->reg = v % 3;
	v /= 3;
	t->density = v % 4;
	v /= 4;
	t->visc = (enum config_viscosity)(v % 4);
	v /= 4;
	t->kernel = v % 4;
	v /= 4;
	t->loop = v % 2 ? CONFIG_LOOP_FUSED : CONFIG_LOOP_TWO_PASS;
	v /= 2;
	t->dim = 2 + v % 2;
	v /= 2;
	t->walls = 1;
	t->adami = t->surface = t->noslip = 0;
	if (v > 0)
		return -1;
	return t->loop == CONFIG_LOOP_FUSED && t->density != 0 ? 0 : 1;
}

static void test_loops_table_brute_force(void **s)
{
	(void)s;
	double worst[2][4] = { { 0 } };
	int count = 0;
	struct combo t;
	for (int i = 0;; i++) {
		const int ok = combo_next(&t, i);
		if (ok < 0)
			break;
		if (!ok)
			continue;
		check_combo(&t, 100u + (unsigned)i, worst[t.dim - 2]);
		count++;
	}
	/* no walls: every particle fluid, all of them compared */
	for (int dim = 2; dim <= 3; dim++) {
		const struct combo u = { .dim = dim,
					 .loop = CONFIG_LOOP_TWO_PASS,
					 .kernel = CONFIG_KERNEL_WENDLAND_C2,
					 .visc = CONFIG_VISCOSITY_ARTIFICIAL,
					 .density = 3,
					 .reg = 2,
					 .lists = 1 };
		check_combo(&u, 7u, worst[dim - 2]);
		count++;
	}
	/* the corrected pressure gradient, half of the combinations with the symmetric form near
	 * a free surface (corr 2): both loops, every kernel, cells and lists, with summation and
	 * continuity density (Molteni or Fourtakas), walls or none, Adami walls (two_pass) */
	for (int dim = 2; dim <= 3; dim++)
		for (int k = 0; k < 4; k++)
			for (int v = 0; v < 8; v++) {
				const struct combo u = {
					.dim = dim,
					.loop = v & 1 ? CONFIG_LOOP_FUSED : CONFIG_LOOP_TWO_PASS,
					.kernel = k,
					.visc = (enum config_viscosity)((k + v) % 4),
					.density = (v & 1) ? 0 : (v >> 2 & 1) * (2 + k % 2),
					.lists = v >> 1 & 1,
					.walls = !(v & 4) || !(v & 1),
					.adami = !(v & 1) && (k + v) % 3 == 0,
					.corr = 1 + (k + v) % 2,
				};
				check_combo(&u, 700u + (unsigned)(dim * 64 + k * 8 + v),
					    worst[dim - 2]);
				count++;
			}
	/* the transport velocity (summation density only): both loops, every kernel and
	 * viscosity, cells and lists, walls or none, Adami walls (two_pass), the corrected
	 * gradient */
	for (int dim = 2; dim <= 3; dim++)
		for (int k = 0; k < 4; k++)
			for (int v = 0; v < 8; v++) {
				const int fused = v & 1;
				const struct combo u = {
					.dim = dim,
					.loop = fused ? CONFIG_LOOP_FUSED : CONFIG_LOOP_TWO_PASS,
					.kernel = k,
					.visc = (enum config_viscosity)((k + v) % 4),
					.reg = 3,
					.lists = v >> 1 & 1,
					.walls = !(v & 4) || !fused,
					.adami = !fused && (v & 4),
					.corr = (k + v) % 3 == 0,
				};
				check_combo(&u, 1700u + (unsigned)(dim * 64 + k * 8 + v),
					    worst[dim - 2]);
				count++;
			}
	/* the other modules' passes: Adami walls (two_pass only; summation and continuity) and
	 * surface tension (two_pass and fused), every kernel, cells and lists */
	for (int dim = 2; dim <= 3; dim++)
		for (int k = 0; k < 4; k++)
			for (int lists = 0; lists <= 1; lists++)
				for (int v = 0; v < 5; v++) {
					const struct combo u = {
						.dim = dim,
						.loop = v == 3 ? CONFIG_LOOP_FUSED
							       : CONFIG_LOOP_TWO_PASS,
						.kernel = k,
						.visc = CONFIG_VISCOSITY_MULLER,
						.density = v == 1,
						.lists = lists,
						.walls = 1,
						.adami = v < 2 || v == 4,
						.noslip = v == 4,
						.surface = v == 2 || v == 3,
					};
					check_combo(&u,
						    900u +
							    (unsigned)(dim * 64 + k * 8 +
								       lists * 4 + v) +
							    (v == 4 ? 500u : 0u),
						    worst[dim - 2]);
					count++;
				}
	/* every axis periodic, Verlet lists (seam lists: verlet.h) and once cells: the main
	 * terms of both loops, Adami walls with no-slip, surface tension, continuity with
	 * Fourtakas diffusion and the corrected gradient, the transport velocity */
	for (int dim = 2; dim <= 3; dim++)
		for (int v = 0; v < 7; v++) {
			const struct combo u = {
				.dim = dim,
				.loop = v == 1 ? CONFIG_LOOP_FUSED : CONFIG_LOOP_TWO_PASS,
				.kernel = (dim + v) % 4,
				.visc = (enum config_viscosity)(v % 4),
				.density = v == 4 ? 3 : 0,
				.reg = v == 0   ? 2
				       : v == 5 ? 3
						: 0,
				.lists = v != 6,
				.walls = v != 5,
				.adami = v == 2,
				.noslip = v == 2,
				.surface = v == 3,
				.corr = v == 4,
				.periodic = 1,
			};
			check_combo(&u, 2900u + (unsigned)(dim * 64 + v), worst[dim - 2]);
			count++;
		}
	for (int dim = 2; dim <= 3; dim++)
		printf("    %dD: worst rel. error density/rate %.1e, a (Adami: p, rho) %.1e, "
		       "XSPH/shifting %.1e, Akinci normals %.1e\n",
		       dim, worst[dim - 2][0], worst[dim - 2][1], worst[dim - 2][2],
		       worst[dim - 2][3]);
	printf("    %d combinations against the brute force, every term counted where it ran\n",
	       count);
	assert_true(count >= 700);
}

/* Steps of a combination on `threads` threads, with the loops parallel at any size. */
static struct run *combo_steps(const struct combo *t, int threads, int steps)
{
	omp_set_num_threads(threads);
	struct run *r = combo_run(t, 3u);
	r->par_min_items = 0;
	for (int i = 0; i < steps; i++) {
		run_forces(r);
		run_choose_dt(r, 1e9);
		run_integrate(r);
	}
	run_forces(r);
	return r;
}

/* Every optional term on one and on two threads: the same bits, and two threads did run. */
static void test_loops_table_threads(void **s)
{
	(void)s;
	const struct combo cases[] = {
		{ 2, CONFIG_LOOP_TWO_PASS, 2, CONFIG_VISCOSITY_ARTIFICIAL, 3, 2, 0, 1, 0, 0, 0, 0,
		  0 },
		{ 2, CONFIG_LOOP_TWO_PASS, 1, CONFIG_VISCOSITY_MORRIS, 2, 1, 1, 1, 0, 0, 0, 0, 0 },
		{ 2, CONFIG_LOOP_FUSED, 3, CONFIG_VISCOSITY_MULLER, 0, 2, 1, 1, 0, 0, 0, 0, 0 },
		{ 3, CONFIG_LOOP_FUSED, 0, CONFIG_VISCOSITY_ARTIFICIAL, 0, 1, 0, 1, 0, 0, 0, 0, 0 },
		{ 3, CONFIG_LOOP_TWO_PASS, 2, CONFIG_VISCOSITY_MULLER, 1, 0, 1, 1, 0, 0, 0, 0, 0 },
		/* Adami walls and surface tension, with lists */
		{ 2, CONFIG_LOOP_TWO_PASS, 1, CONFIG_VISCOSITY_MULLER, 0, 0, 1, 1, 1, 1, 0, 0, 0 },
		{ 3, CONFIG_LOOP_FUSED, 2, CONFIG_VISCOSITY_MORRIS, 0, 0, 1, 1, 0, 1, 0, 0, 0 },
		/* Adami walls with the no-slip velocity: lists (2D), cells (3D) */
		{ 2, CONFIG_LOOP_TWO_PASS, 1, CONFIG_VISCOSITY_MORRIS, 0, 0, 1, 1, 1, 0, 1, 0, 0 },
		{ 3, CONFIG_LOOP_TWO_PASS, 3, CONFIG_VISCOSITY_MULLER, 1, 0, 0, 1, 1, 0, 1, 0, 0 },
		/* the corrected pressure gradient: two_pass with continuity and the delta+ shift
		 * (kernel 1: combo_run's R = 0.2), fused with lists */
		{ 2, CONFIG_LOOP_TWO_PASS, 1, CONFIG_VISCOSITY_MORRIS, 2, 2, 0, 1, 0, 0, 0, 1, 0 },
		{ 3, CONFIG_LOOP_FUSED, 3, CONFIG_VISCOSITY_MULLER, 0, 0, 1, 1, 0, 0, 0, 1, 0 },
		/* with the symmetric form near the surface: two_pass with continuity, Fourtakas and
		 * Adami walls (2D, cells), fused with lists (3D) */
		{ 2, CONFIG_LOOP_TWO_PASS, 1, CONFIG_VISCOSITY_MULLER, 3, 0, 0, 1, 1, 0, 0, 2, 0 },
		{ 3, CONFIG_LOOP_FUSED, 2, CONFIG_VISCOSITY_MORRIS, 0, 0, 1, 1, 0, 0, 0, 2, 0 },
		/* the transport velocity: two_pass with Adami walls and cells, fused with lists */
		{ 2, CONFIG_LOOP_TWO_PASS, 2, CONFIG_VISCOSITY_MORRIS, 0, 3, 0, 1, 1, 0, 0, 0, 0 },
		{ 3, CONFIG_LOOP_FUSED, 1, CONFIG_VISCOSITY_MULLER, 0, 3, 1, 1, 0, 0, 0, 0, 0 },
		/* every axis periodic with lists: Adami walls with no-slip and surface tension
		 * (2D), fused (3D) */
		{ 2, CONFIG_LOOP_TWO_PASS, 1, CONFIG_VISCOSITY_MULLER, 0, 0, 1, 1, 1, 1, 1, 0, 1 },
		{ 3, CONFIG_LOOP_FUSED, 2, CONFIG_VISCOSITY_MORRIS, 0, 2, 1, 1, 0, 0, 0, 0, 1 },
	};

	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
		struct run *a = combo_steps(&cases[i], 1, 12);
		struct run *b = combo_steps(&cases[i], 2, 12);
		assert_int_equal(a->stats.threads_max, 1);
		assert_int_equal(b->stats.threads_max, 2);
		test_assert_runs_identical(a, b);
		printf("    case %zu: 1 and 2 threads bitwise identical (2 threads ran)\n", i);
		run_free(a);
		run_free(b);
		free(a);
		free(b);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_loops_table_brute_force),
		cmocka_unit_test(test_loops_table_threads),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
