/* test_loops.c: the linked-cell traversals against an O(N^2) brute force, momentum
 * conservation of the pair forces, bitwise determinism across thread counts, and the
 * agreement of the fused loop with two_pass. */
#include "test_util.h"

#include <math.h>
#include <omp.h>

#include "log.h"
#include "neighbours.h"
#include "run.h"

/* A box of fluid (and optionally walls) in a closed domain, built without YAML. */
static void make_config(struct config *c, int dim, int walls, enum config_loop loop)
{
	struct config_block *b = test_config_defaults(c, dim);
	for (int d = 0; d < dim; d++) {
		c->domain_min[d] = -0.3;
		c->domain_max[d] = d == 0 ? 1.3 : 1.0;
	}
	c->spacing = dim == 3 ? 0.1 : 0.05;
	c->loop = loop;
	for (int d = 0; d < dim; d++) {
		b->min[d] = c->domain_min[d] + 3.0 * c->spacing;
		b->max[d] = b->min[d] + 0.6;
	}
	if (walls) {
		/* A floor and two side walls (x), each 3 spacings thick (>= h). */
		const double t = 3.0 * c->spacing;
		for (int w = 0; w < 3; w++) {
			struct config_block *b2 = &c->blocks[c->n_blocks++];
			b2->kind = CONFIG_BLOCK_SOLID;
			b2->shape = CONFIG_SHAPE_BOX;
			for (int d = 0; d < dim; d++) {
				b2->min[d] = c->domain_min[d];
				b2->max[d] = c->domain_max[d];
			}
			if (w == 0)
				b2->max[dim - 1] = c->domain_min[dim - 1] + t;
			else if (w == 1)
				b2->max[0] = c->domain_min[0] + t;
			else
				b2->min[0] = c->domain_max[0] - t;
		}
	}
}

static double urand(void)
{
	return (double)rand() / ((double)RAND_MAX + 1.0);
}

/* Scatter the fluid randomly over the whole domain, some exactly on cell faces and on the
 * domain's lower edge, so that every neighbour-range case is exercised. */
static void scatter(struct run *r, unsigned seed)
{
	struct particles *P = &r->parts;
	srand(seed);
	for (size_t i = 0; i < P->n; i++) {
		if (P->kind[i] != PARTICLES_FLUID)
			continue;
		for (int d = 0; d < P->dim; d++) {
			const double lo = r->cfg.domain_min[d], hi = r->cfg.domain_max[d];
			double x = lo + (hi - lo) * urand();
			const int mode = rand() % 8;
			if (mode == 0) /* on a cell face */
				x = r->cells.origin[d] +
				    r->cells.size[d] * (double)(rand() % r->cells.n[d]);
			else if (mode == 1) /* on the domain's lower edge */
				x = lo;
			P->x[d][i] = x;
			P->v[d][i] = urand() - 0.5;
		}
	}
}

/* Brute-force density and acceleration, straight from the formulas in loops.c's header, for
 * any kernel family and viscosity model, with the minimum image across periodic axes. */
static void pair_vector(const struct run *r, size_t a, size_t b, double dv[3], double *r2)
{
	const struct particles *P = &r->parts;
	*r2 = 0.0;
	for (int d = 0; d < P->dim; d++) {
		dv[d] = P->x[d][a] - P->x[d][b];
		if (r->cfg.periodic & (1 << d)) {
			const double len = r->cfg.domain_max[d] - r->cfg.domain_min[d];
			if (dv[d] > 0.5 * len)
				dv[d] -= len;
			else if (dv[d] < -0.5 * len)
				dv[d] += len;
		}
		*r2 += dv[d] * dv[d];
	}
}

static void brute_force(const struct run *r, double *rho, double *acc)
{
	const struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const int dim = P->dim, kt = K->type;
	const size_t n = P->n_active;
	const double hs = 0.5 * K->h, eta2 = 0.01 * hs * hs;
	for (size_t a = 0; a < n; a++) {
		double s = 0.0;
		for (size_t b = 0; b < n; b++) {
			double dv[3], r2;
			pair_vector(r, a, b, dv, &r2);
			if (r2 < K->h2)
				s += P->m[b] * kernel_w(K, kt, r2);
		}
		rho[a] = s;
	}
	for (size_t a = 0; a < n; a++) {
		double f[3] = { 0, 0, 0 };
		for (size_t b = 0; b < n; b++) {
			double dv[3], r2;
			pair_vector(r, a, b, dv, &r2);
			if (r2 >= K->h2 || r2 == 0.0)
				continue;
			const double rr = sqrt(r2), F = kernel_f(K, kt, rr);
			const double pa = eos_pressure(&r->k.eos, rho[a], P->kind[a] != 0);
			const double pb = eos_pressure(&r->k.eos, rho[b], P->kind[b] != 0);
			double vdotx = 0.0;
			for (int d = 0; d < dim; d++)
				vdotx += (P->v[d][a] - P->v[d][b]) * dv[d];
			for (int d = 0; d < dim; d++) {
				f[d] += -P->m[b] * (pa + pb) * r->k.p_factor / (rho[a] * rho[b]) *
					F * dv[d];
				const double dvel = P->v[d][b] - P->v[d][a];
				if (r->k.visc == CONFIG_VISCOSITY_MULLER)
					f[d] += r->k.mu * P->m[b] * dvel / (rho[a] * rho[b]) *
						kernel_lap(K, kt, rr);
				else if (r->k.visc == CONFIG_VISCOSITY_MORRIS)
					f[d] += r->k.mu * P->m[b] * dvel / (rho[a] * rho[b]) *
						(-2.0 * F * r2 / (r2 + eta2));
				else if (r->k.visc == CONFIG_VISCOSITY_ARTIFICIAL && vdotx < 0.0) {
					const double mu = hs * vdotx / (r2 + eta2);
					const double pi =
						(-r->k.av_alpha_c * mu + r->k.av_beta * mu * mu) /
						(0.5 * (rho[a] + rho[b]));
					f[d] += -P->m[b] * pi * F * dv[d];
				}
			}
		}
		for (int d = 0; d < dim; d++)
			acc[3 * a + d] = f[d] + r->k.g[d];
	}
}

static void check_brute_force_with(int dim, int walls, int kernel, int visc, int periodic)
{
	struct config c;
	make_config(&c, dim, walls, CONFIG_LOOP_TWO_PASS);
	c.eos_clamp_negative = 0; /* negative pressures too */
	c.kernel = (enum config_kernel)kernel;
	c.viscosity = (enum config_viscosity)visc;
	c.viscosity_alpha = 0.5;
	c.viscosity_beta = 1.0;
	c.periodic = periodic;
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 2);
	scatter(r, 7u + (unsigned)dim + 3u * (unsigned)kernel + 11u * (unsigned)visc);
	run_forces(r);
	const size_t n = r->parts.n_active;
	assert_true(n > 100);
	assert_int_equal(r->stats.last_viscosity, visc);
	double *rho = malloc(n * sizeof *rho), *acc = malloc(3 * n * sizeof *acc);
	brute_force(r, rho, acc);
	double amax = 0.0;
	for (size_t i = 0; i < 3 * n; i++)
		amax = fmax(amax, fabs(acc[i]));
	double worst_rho = 0.0, worst_a = 0.0;
	for (size_t a = 0; a < n; a++) {
		/* A wall particle with no fluid in reach is not summed (test_loops_far_walls_skipped) */
		int fluid_near = r->parts.kind[a] == PARTICLES_FLUID;
		for (size_t b = 0; b < n && !fluid_near; b++) {
			double dv[3], r2;
			pair_vector(r, a, b, dv, &r2);
			fluid_near = r->parts.kind[b] == PARTICLES_FLUID && r2 < r->k.kern.h2;
		}
		if (fluid_near)
			worst_rho = fmax(worst_rho, fabs(r->parts.rho[a] - rho[a]) / rho[a]);
		if (r->parts.kind[a] != PARTICLES_FLUID)
			continue;
		for (int d = 0; d < dim; d++)
			worst_a = fmax(worst_a, fabs(r->parts.a[d][a] - acc[3 * a + d]) / amax);
	}
	printf("    dim %d walls %d kernel %d viscosity %d periodic %d: %zu particles, "
	       "worst rel. error rho %.1e, a %.1e\n",
	       dim, walls, kernel, visc, periodic, n, worst_rho, worst_a);
	assert_true(worst_rho <= 1e-12);
	assert_true(worst_a <= 1e-10);
	free(rho);
	free(acc);
	run_free(r);
	free(r);
}

static void check_brute_force(int dim, int walls)
{
	check_brute_force_with(dim, walls, CONFIG_KERNEL_MULLER, CONFIG_VISCOSITY_MULLER, 0);
}

/* Every kernel with every viscosity model, in 2D and 3D. */
static void test_loops_brute_force_modules(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++)
		for (int k = 0; k < 4; k++)
			for (int v = 0; v < 4; v++)
				check_brute_force_with(dim, 1, k, v, 0);
}

/* Periodic axes: neighbours across the seam, against the minimum-image brute force. */
static void test_loops_brute_force_periodic(void **s)
{
	(void)s;
	check_brute_force_with(2, 0, CONFIG_KERNEL_WENDLAND_C2, CONFIG_VISCOSITY_MORRIS, 1);
	check_brute_force_with(2, 0, CONFIG_KERNEL_CUBIC_SPLINE, CONFIG_VISCOSITY_ARTIFICIAL, 3);
	check_brute_force_with(2, 1, CONFIG_KERNEL_MULLER, CONFIG_VISCOSITY_MULLER, 1);
	check_brute_force_with(3, 0, CONFIG_KERNEL_WENDLAND_C4, CONFIG_VISCOSITY_MULLER, 7);
	check_brute_force_with(3, 0, CONFIG_KERNEL_MULLER, CONFIG_VISCOSITY_ARTIFICIAL, 2);
}

static void test_loops_brute_force_2d(void **s)
{
	(void)s;
	check_brute_force(2, 0);
	check_brute_force(2, 1);
}

static void test_loops_brute_force_3d(void **s)
{
	(void)s;
	check_brute_force(3, 0);
	check_brute_force(3, 1);
}

/* Monaghan's artificial viscosity acts only between approaching particles: two particles
 * moving apart get exactly the accelerations they get without it. */
static void test_loops_artificial_viscosity_separating(void **s)
{
	(void)s;
	double acc[2][2][2];
	for (int approach = 0; approach <= 1; approach++)
		for (int av = 0; av <= 1; av++) {
			struct config c;
			make_config(&c, 2, 0, CONFIG_LOOP_TWO_PASS);
			memset(c.gravity, 0, sizeof c.gravity);
			c.viscosity = av ? CONFIG_VISCOSITY_ARTIFICIAL : CONFIG_VISCOSITY_NONE;
			c.viscosity_alpha = 1.0;
			c.viscosity_beta = 2.0;
			c.blocks[0].min[0] = 0.0;
			c.blocks[0].max[0] = 2.0 * c.spacing; /* two particles side by side */
			c.blocks[0].min[1] = 0.0;
			c.blocks[0].max[1] = c.spacing;
			struct run *r = calloc(1, sizeof *r);
			run_init(r, &c, 1);
			assert_int_equal(r->parts.n, 2);
			const double v = approach ? -1.0 : 1.0; /* particle 1 is right of 0 */
			r->parts.v[0][r->parts.id[0] == 0 ? 1 : 0] = v;
			run_forces(r);
			for (size_t i = 0; i < 2; i++)
				acc[approach][av][r->parts.id[i]] = r->parts.a[0][i];
			run_free(r);
			free(r);
		}
	/* separating: bitwise the same; approaching: pushed apart harder */
	assert_true(memcmp(acc[0][0], acc[0][1], sizeof acc[0][0]) == 0);
	assert_true(acc[1][1][1] > acc[1][0][1] && acc[1][1][0] < acc[1][0][0]);
}

/* A viscosity that is off, or whose coefficient is 0, selects an instantiation without any
 * viscous term: the model the force pass ran is recorded per pass. */
static void test_loops_disabled_viscosity_not_computed(void **s)
{
	(void)s;
	const struct {
		enum config_viscosity type;
		double mu, alpha, beta;
		int expect;
	} cases[] = {
		{ CONFIG_VISCOSITY_NONE, 5.0, 1.0, 1.0, CONFIG_VISCOSITY_NONE },
		{ CONFIG_VISCOSITY_MULLER, 0.0, 1.0, 1.0, CONFIG_VISCOSITY_NONE },
		{ CONFIG_VISCOSITY_MORRIS, 0.0, 1.0, 1.0, CONFIG_VISCOSITY_NONE },
		{ CONFIG_VISCOSITY_ARTIFICIAL, 5.0, 0.0, 0.0, CONFIG_VISCOSITY_NONE },
		{ CONFIG_VISCOSITY_MULLER, 0.5, 0.0, 0.0, CONFIG_VISCOSITY_MULLER },
		{ CONFIG_VISCOSITY_ARTIFICIAL, 0.0, 0.1, 0.0, CONFIG_VISCOSITY_ARTIFICIAL },
	};
	for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
		for (int loop = 0; loop <= 1; loop++) {
			struct config c;
			make_config(&c, 2, 1, (enum config_loop)loop);
			c.viscosity = cases[i].type;
			c.viscosity_mu = cases[i].mu;
			c.viscosity_alpha = cases[i].alpha;
			c.viscosity_beta = cases[i].beta;
			struct run *r = calloc(1, sizeof *r);
			run_init(r, &c, 1);
			run_forces(r);
			assert_int_equal(r->stats.last_viscosity, cases[i].expect);
			run_free(r);
			free(r);
		}
}

/* The pressure force of a linear pressure field p = G y at uniform density: `symmetric` gives
 * the acceleration -G / rho0 in the bulk, Müller's form half of it (docs/physics.md). */
static void test_loops_pressure_gradient_consistency(void **s)
{
	(void)s;
	for (int form = 0; form <= 1; form++) {
		for (int kernel = 0; kernel < 4; kernel++) {
			struct config c;
			make_config(&c, 2, 0, CONFIG_LOOP_TWO_PASS);
			memset(c.gravity, 0, sizeof c.gravity);
			c.viscosity = CONFIG_VISCOSITY_NONE;
			c.pressure_form = (enum config_pressure_form)form;
			c.kernel = (enum config_kernel)kernel;
			c.spacing = 0.02;
			struct run *r = calloc(1, sizeof *r);
			run_init(r, &c, 1);
			const double G = 5000.0, rho0 = c.rest_density;
			for (size_t i = 0; i < r->parts.n; i++) {
				r->parts.rho[i] = rho0;
				r->parts.p[i] = G * r->parts.x[1][i];
			}
			loops_force(r);
			/* bulk: more than one support from the block's edges */
			const double lo = c.blocks[0].min[0] + 1.5 * r->k.h;
			const double hi = c.blocks[0].max[0] - 1.5 * r->k.h;
			/* The exact discrete answer: ratio = factor * M, M = -sum_lattice dx^2 F(r) dy^2
			 * (the first moment of the kernel gradient on the lattice; the integral is 1). */
			double M = 0.0;
			const int R = (int)ceil(r->k.h / c.spacing) + 1;
			for (int i = -R; i <= R; i++)
				for (int j = -R; j <= R; j++) {
					const double dx = i * c.spacing, dy = j * c.spacing;
					const double r2 = dx * dx + dy * dy;
					if (r2 > 0.0 && r2 < r->k.kern.h2)
						M -= c.spacing * c.spacing *
						     kernel_f(&r->k.kern, kernel, sqrt(r2)) * dy *
						     dy;
				}
			const double want = (form ? 1.0 : 0.5) * M;
			double sum = 0.0, worst = 0.0;
			size_t n = 0;
			for (size_t i = 0; i < r->parts.n; i++) {
				const double x = r->parts.x[0][i], y = r->parts.x[1][i];
				if (x < lo || x > hi || y < lo || y > hi)
					continue;
				const double ratio = -r->parts.a[1][i] * rho0 / G;
				sum += ratio;
				worst = fmax(worst, fabs(ratio - want));
				n++;
			}
			printf("    %s, kernel %d: a_y / (-G / rho0) = %.4f in the bulk (%zu "
			       "particles; lattice moment M = %.4f)\n",
			       form ? "symmetric" : "muller", kernel, sum / (double)n, n, M);
			assert_true(n > 50);
			assert_true(worst < 1e-9);
			/* and the lattice moment is near its integral, 1 */
			assert_true(fabs(M - 1.0) < 0.1);
			run_free(r);
			free(r);
		}
	}
}

/* The corrected pressure gradient (physics.pressure_form: corrected, Bonet & Lok 1999) of a
 * linear pressure field is exact on a disordered particle set, in the bulk and where the
 * support is cut by the fluid's edge or holds walls, for every kernel, in 2D and 3D; the
 * symmetric form on the same particles is not (the reference this test can fail against). */
static void test_loops_corrected_gradient_linear(void **s)
{
	(void)s;
	for (int combo = 0; combo < 2 * 4; combo++) {
		const int dim = 2 + combo / 4, kernel = combo % 4;
		double worst[2] = { 0.0, 0.0 };
		size_t n_used = 0, n_edge = 0, n_left = 0;
		for (int form = 0; form < 2; form++) {
			struct config c;
			make_config(&c, dim, 1, CONFIG_LOOP_TWO_PASS);
			memset(c.gravity, 0, sizeof c.gravity);
			c.viscosity = CONFIG_VISCOSITY_NONE;
			c.eos_clamp_negative = 0;
			c.kernel = (enum config_kernel)kernel;
			c.pressure_form =
				form ? CONFIG_PRESSURE_CORRECTED : CONFIG_PRESSURE_SYMMETRIC;
			struct run *r = calloc(1, sizeof *r);
			run_init(r, &c, 2);
			struct particles *P = &r->parts;
			/* the fluid moved by up to 0.3 spacings on each axis */
			srand(41u + (unsigned)combo);
			for (size_t i = 0; i < P->n; i++)
				if (P->kind[i] == PARTICLES_FLUID)
					for (int d = 0; d < dim; d++)
						P->x[d][i] += 0.6 * c.spacing * (urand() - 0.5);
			run_forces(r); /* sorts into cells; p and rho then replaced */
			const double G[3] = { 3000.0, -5000.0, 2000.0 }, p0 = 1.0e4;
			for (size_t i = 0; i < P->n_active; i++) {
				P->rho[i] = 1000.0 * (0.95 + 0.1 * urand());
				P->p[i] = p0;
				for (int d = 0; d < dim; d++)
					P->p[i] += G[d] * P->x[d][i];
			}
			loops_force(r);
			for (size_t a = 0; a < P->n_active; a++) {
				if (P->kind[a] != PARTICLES_FLUID)
					continue;
				/* det of M = -sum_b V_b F x_ab (x) x_ab, brute force: the particles
				 * where loops_correct keeps the uncorrected gradient are left out */
				double m[3][3] = { { 0 } };
				for (size_t b = 0; b < P->n_active; b++) {
					double dv[3], r2;
					pair_vector(r, a, b, dv, &r2);
					if (b == a || r2 >= r->k.kern.h2)
						continue;
					const double f = -P->m[b] / P->rho[b] *
							 kernel_f(&r->k.kern, kernel, sqrt(r2));
					for (int i = 0; i < dim; i++)
						for (int j = 0; j < dim; j++)
							m[i][j] += f * dv[i] * dv[j];
				}
				const double det = dim == 2
							   ? m[0][0] * m[1][1] - m[0][1] * m[1][0]
							   : m[0][0] * (m[1][1] * m[2][2] -
									m[1][2] * m[2][1]) -
								     m[0][1] * (m[1][0] * m[2][2] -
										m[1][2] * m[2][0]) +
								     m[0][2] * (m[1][0] * m[2][1] -
										m[1][1] * m[2][0]);
				if (det < 1.01 * LOOPS_CORR_DET_MIN) {
					n_left += form;
					continue;
				}
				double e = 0.0;
				for (int d = 0; d < dim; d++)
					e = fmax(e, fabs(-P->a[d][a] * P->rho[a] - G[d]) / 5000.0);
				worst[form] = fmax(worst[form], e);
				if (form) {
					n_used++;
					/* within a support of the fluid block's faces */
					int edge = 0;
					for (int d = 0; d < dim; d++)
						edge |= P->x[d][a] < c.blocks[0].min[d] + r->k.h ||
							P->x[d][a] > c.blocks[0].max[d] - r->k.h;
					n_edge += (size_t)edge;
				}
			}
			run_free(r);
			free(r);
		}
		printf("    dim %d kernel %d: worst |grad p - G| / |G| symmetric %.2e, corrected "
		       "%.2e (%zu particles, %zu near the edge; %zu with det M < %g left out)\n",
		       dim, kernel, worst[0], worst[1], n_used, n_edge, n_left, LOOPS_CORR_DET_MIN);
		assert_true(n_edge > 20);
		assert_true(n_left * 10 < n_used);
		assert_true(worst[1] < 1e-9);
		assert_true(worst[0] > 1e-2);
	}
}

/* physics.corrected_surface: on a lattice with a free surface under gravity's pressure, each
 * fluid particle whose moment matrix (brute force, Jacobi eigenvalues) has lambda_min below
 * the threshold gets the symmetric form's acceleration (rounding apart) and every other one
 * the corrected form's, bit for bit; the surface layer is among the first, the bulk among the
 * second. 2D and 3D, every kernel. */
static void test_loops_corrected_surface_forms(void **s)
{
	(void)s;
	for (int combo = 0; combo < 2 * 4; combo++) {
		const int dim = 2 + combo / 4, kernel = combo % 4;
		double *acc[3] = { NULL, NULL, NULL };
		size_t n = 0, n_sym = 0, n_corr = 0, n_top = 0;
		double worst_sym = 0.0;
		for (int form = 0; form < 3; form++) { /* symmetric, corrected, + surface */
			struct config c;
			make_config(&c, dim, 1, CONFIG_LOOP_TWO_PASS);
			c.kernel = (enum config_kernel)kernel;
			c.viscosity = CONFIG_VISCOSITY_MULLER;
			c.eos_clamp_negative = 0;
			c.pressure_form =
				form ? CONFIG_PRESSURE_CORRECTED : CONFIG_PRESSURE_SYMMETRIC;
			c.corrected_surface = form == 2 ? 0.75 : 0.0;
			struct run *r = calloc(1, sizeof *r);
			run_init(r, &c, 2);
			struct particles *P = &r->parts;
			run_forces(r); /* sorts into cells; p then the hydrostatic column's */
			const double top = c.blocks[0].max[dim - 1];
			for (size_t i = 0; i < P->n_active; i++) {
				P->rho[i] = 1000.0 * (1.0 + 1e-3 * sin(7.0 * P->x[0][i]));
				P->p[i] = 9810.0 * (top - P->x[dim - 1][i]);
			}
			loops_force(r);
			n = P->n_active;
			acc[form] = malloc(3 * n * sizeof(double));
			for (size_t a = 0; a < n; a++)
				for (int d = 0; d < 3; d++)
					acc[form][3 * a + d] = d < dim ? P->a[d][a] : 0.0;
			if (form == 2)
				for (size_t a = 0; a < n; a++) {
					if (P->kind[a] != PARTICLES_FLUID)
						continue;
					double m[3][3] = { { 0 } };
					for (size_t b = 0; b < n; b++) {
						double dv[3], r2;
						pair_vector(r, a, b, dv, &r2);
						if (b == a || r2 >= r->k.kern.h2)
							continue;
						const double f =
							-P->m[b] / P->rho[b] *
							kernel_f(&r->k.kern, kernel, sqrt(r2));
						for (int i = 0; i < dim; i++)
							for (int j = 0; j < dim; j++)
								m[i][j] += f * dv[i] * dv[j];
					}
					const double lmin = test_min_eigen(m, dim);
					const double *want = acc[lmin < 0.75 ? 0 : 1];
					for (int d = 0; d < dim; d++) {
						const double got = acc[2][3 * a + d],
							     w = want[3 * a + d];
						if (lmin < 0.75)
							worst_sym = fmax(worst_sym,
									 fabs(got - w) /
										 (fabs(w) + 9.81));
						else
							assert_true(got == w);
					}
					n_sym += lmin < 0.75;
					n_corr += lmin >= 0.75;
					/* the top layer: always the symmetric form */
					if (P->x[dim - 1][a] > top - 0.75 * c.spacing) {
						assert_true(lmin < 0.75);
						n_top++;
					}
				}
			run_free(r);
			free(r);
		}
		printf("    dim %d kernel %d: %zu fluid particles symmetric (%zu in the top layer, "
		       "worst "
		       "rel. difference %.1e), %zu corrected (bitwise)\n",
		       dim, kernel, n_sym, n_top, worst_sym, n_corr);
		assert_true(n_top > 0 && n_corr > 0 && n_sym > n_top);
		assert_true(worst_sym < 1e-12);
		for (int f = 0; f < 3; f++)
			free(acc[f]);
	}
}

/* The corrected form's viscous term: on a lattice the Laplacian of a quadratic velocity field
 * is exact in the bulk for every kernel and both Laplacian models (Müller, Morris), where the
 * plain sums miss it by their discrete second moment (Morris's regularisation 0.01 hs^2 and
 * the lattice sum); 2D and 3D. */
static void test_loops_corrected_laplacian_quadratic(void **s)
{
	(void)s;
	for (int combo = 0; combo < 2 * 4 * 2; combo++) {
		const int dim = 2 + combo / 8, kernel = (combo / 2) % 4;
		const enum config_viscosity visc =
			combo % 2 ? CONFIG_VISCOSITY_MORRIS : CONFIG_VISCOSITY_MULLER;
		double worst[2] = { 0.0, 0.0 };
		for (int form = 0; form < 2; form++) {
			struct config c;
			make_config(&c, dim, 0, CONFIG_LOOP_TWO_PASS);
			memset(c.gravity, 0, sizeof c.gravity);
			c.spacing = 0.05; /* a bulk more than a support from the faces in 3D too */
			c.viscosity = visc;
			c.viscosity_mu = 1.0;
			c.kernel = (enum config_kernel)kernel;
			c.pressure_form =
				form ? CONFIG_PRESSURE_CORRECTED : CONFIG_PRESSURE_SYMMETRIC;
			struct run *r = calloc(1, sizeof *r);
			run_init(r, &c, 1);
			struct particles *P = &r->parts;
			run_forces(r);
			/* v = (x^2 + 2 y^2, x y, z^2): lap v = (6, 0, 2 in 3D), p uniform */
			for (size_t i = 0; i < P->n_active; i++) {
				const double x = P->x[0][i], y = P->x[1][i],
					     z = dim == 3 ? P->x[2][i] : 0.0;
				P->rho[i] = c.rest_density;
				P->p[i] = 100.0;
				P->v[0][i] = x * x + 2.0 * y * y;
				P->v[1][i] = x * y;
				if (dim == 3)
					P->v[2][i] = z * z;
			}
			loops_force(r);
			const double want[3] = { 6.0, 0.0, 2.0 };
			size_t n = 0;
			for (size_t a = 0; a < P->n_active; a++) {
				int bulk = 1;
				for (int d = 0; d < dim; d++)
					bulk &= P->x[d][a] > c.blocks[0].min[d] + 1.01 * r->k.h &&
						P->x[d][a] < c.blocks[0].max[d] - 1.01 * r->k.h;
				if (!bulk)
					continue;
				n++;
				for (int d = 0; d < dim; d++)
					worst[form] = fmax(
						worst[form],
						fabs(P->a[d][a] * c.rest_density - want[d]) / 6.0);
			}
			assert_true(n >= 1);
			run_free(r);
			free(r);
		}
		printf("    dim %d kernel %d %s: worst |lap v - exact| / 6 in the bulk: plain "
		       "%.2e, "
		       "corrected %.2e\n",
		       dim, kernel, visc == CONFIG_VISCOSITY_MORRIS ? "morris" : "muller", worst[0],
		       worst[1]);
		assert_true(worst[1] < 1e-9);
		assert_true(worst[0] > 1e-4);
	}
}

/* The combinations the config refuses: the corrected form with continuity density unless
 * every axis is periodic or the surface takes the symmetric form (it blew up at free
 * surfaces), the surface threshold without the corrected form, the delta+ weight without a
 * shift. */
static void test_loops_corrected_config(void **s)
{
	(void)s;
	struct config cfg;
	const char *scene = "tests/data/tiny_dam_2d.yaml", *tg = "configs/taylor_green_2d.yaml";
	const struct config_override corr[] = { { "physics.pressure_form=corrected" } };
	assert_int_equal(config_load(&cfg, scene, corr, 1), 0);
	assert_int_equal(cfg.pressure_form, CONFIG_PRESSURE_CORRECTED);
	const struct config_override cont[] = { { "physics.pressure_form=corrected" },
						{ "physics.density.method=continuity" } };
	assert_int_equal(config_load(&cfg, scene, cont, 2), 1);
	assert_int_equal(config_load(&cfg, tg, cont, 2), 0); /* periodic on x and y */
	/* with the symmetric form at the free surface the pair runs there */
	const struct config_override cont_fs[] = { { "physics.pressure_form=corrected" },
						   { "physics.density.method=continuity" },
						   { "physics.corrected_surface=0.75" } };
	assert_int_equal(config_load(&cfg, scene, cont_fs, 3), 0);
	assert_true(cfg.corrected_surface == 0.75);
	/* the threshold alone does nothing: refused */
	const struct config_override fs_only[] = { { "physics.corrected_surface=0.75" } };
	assert_int_equal(config_load(&cfg, scene, fs_only, 1), 1);
	const struct config_override rep[] = { { "physics.shifting.repulsion=0.2" } };
	assert_int_equal(config_load(&cfg, scene, rep, 1), 1);
	const struct config_override rep_ok[] = { { "physics.shifting.repulsion=0.2" },
						  { "physics.shifting.coefficient=4" } };
	assert_int_equal(config_load(&cfg, scene, rep_ok, 2), 0);
	assert_true(cfg.shifting_repulsion == 0.2);
}

/* The fused loop's fields exist only when the fused loop is on. */
/* physics.transport_velocity: refused with XSPH, shifting (both move the particles too) and
 * continuity density; accepted on the periodic Taylor-Green scene with its shift off. */
static void test_loops_transport_config(void **s)
{
	(void)s;
	struct config cfg;
	const char *tg = "configs/taylor_green_2d.yaml";
	const struct config_override on[] = {
		{ "physics.transport_velocity.background_pressure=1e5" },
		{ "physics.shifting.coefficient=0" },
	};
	assert_int_equal(config_load(&cfg, tg, on, 2), 0);
	assert_true(cfg.transport_background == 1e5);
	assert_int_equal(config_load(&cfg, tg, on, 1), 1); /* with the scene's shift */
	const struct config_override xsph[] = { on[0], on[1], { "physics.xsph.epsilon=0.5" } };
	assert_int_equal(config_load(&cfg, tg, xsph, 3), 1);
	const struct config_override cont[] = { on[0],
						on[1],
						{ "physics.density.method=continuity" } };
	assert_int_equal(config_load(&cfg, tg, cont, 3), 1);
	const struct config_override neg[] = {
		{ "physics.transport_velocity.background_pressure=-1" }, on[1]
	};
	assert_int_equal(config_load(&cfg, tg, neg, 2), 1);
}

static void test_loops_fused_fields_only_when_fused(void **s)
{
	(void)s;
	for (int loop = 0; loop <= 1; loop++) {
		struct config c;
		make_config(&c, 2, 1, (enum config_loop)loop);
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &c, 1);
		assert_int_equal(r->parts.rho_prev != NULL, loop);
		assert_int_equal(r->parts.rho_next != NULL, loop);
		assert_int_equal(r->parts.rho_star != NULL, loop);
		run_forces(r);
		run_free(r);
		free(r);
	}
}

/* Wall particles with no fluid within reach are not summed (their density is set to rho0);
 * the fluid's accelerations still equal the brute force with every wall density summed. */
static void test_loops_far_walls_skipped(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++) {
		struct config c;
		make_config(&c, dim, 1, CONFIG_LOOP_TWO_PASS);
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &c, 2);
		run_forces(r); /* the fluid block in place: most of the walls are far from it */
		const size_t n = r->parts.n_active;
		double *rho = malloc(n * sizeof *rho), *acc = malloc(3 * n * sizeof *acc);
		brute_force(r, rho, acc);
		double amax = 0.0;
		for (size_t i = 0; i < 3 * n; i++)
			amax = fmax(amax, fabs(acc[i]));
		size_t skipped = 0, summed = 0;
		for (size_t a = 0; a < n; a++) {
			if (r->parts.kind[a] == PARTICLES_FLUID) {
				for (int d = 0; d < dim; d++)
					assert_true(fabs(r->parts.a[d][a] - acc[3 * a + d]) <=
						    1e-10 * amax);
				continue;
			}
			if (r->parts.rho[a] == c.rest_density && rho[a] != c.rest_density) {
				skipped++;
				/* no fluid particle within the support of a skipped one */
				for (size_t b = 0; b < n; b++) {
					if (r->parts.kind[b] != PARTICLES_FLUID)
						continue;
					double r2 = 0.0;
					for (int d = 0; d < dim; d++)
						r2 += pow(r->parts.x[d][a] - r->parts.x[d][b], 2);
					assert_true(r2 >= r->k.kern.h2);
				}
			} else {
				assert_true(fabs(r->parts.rho[a] - rho[a]) <= 1e-12 * rho[a]);
				summed++;
			}
		}
		printf("    dim %d: %zu wall particles summed, %zu far from the fluid skipped\n",
		       dim, summed, skipped);
		assert_true(skipped > 0 && summed > 0);
		free(rho);
		free(acc);
		run_free(r);
		free(r);
	}
}

/* Without gravity and walls, the pair forces cancel: sum_a m_a a_a = 0 up to rounding, for
 * every kernel and viscosity model, also across periodic seams. */
static void test_loops_momentum(void **s)
{
	(void)s;
	for (int combo = 0; combo < 2 * 16; combo++) {
		const int dim = 2 + combo / 16, kernel = (combo / 4) % 4, visc = combo % 4;
		struct config c;
		make_config(&c, dim, 0, CONFIG_LOOP_TWO_PASS);
		memset(c.gravity, 0, sizeof c.gravity);
		c.kernel = (enum config_kernel)kernel;
		c.viscosity = (enum config_viscosity)visc;
		c.viscosity_alpha = 1.0;
		c.viscosity_beta = 2.0;
		c.periodic = combo % 3 == 0 ? (1 << dim) - 1 : 0;
		c.eos_clamp_negative = 0; /* pressure forces between all scattered particles */
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &c, 2);
		scatter(r, 99);
		run_forces(r);
		double tot[3] = { 0, 0, 0 }, mag = 0.0;
		for (size_t i = 0; i < r->parts.n_active; i++)
			for (int d = 0; d < dim; d++) {
				tot[d] += r->parts.m[i] * r->parts.a[d][i];
				mag += fabs(r->parts.m[i] * r->parts.a[d][i]);
			}
		assert_true(mag > 0.0);
		for (int d = 0; d < dim; d++)
			assert_true(fabs(tot[d]) < 1e-12 * mag);
		printf("    dim %d kernel %d viscosity %d periodic %d: |total force| / sum |f| < "
		       "1e-12\n",
		       dim, kernel, visc, c.periodic);
		run_free(r);
		free(r);
	}
}

/* Run `steps` steps of the scene `c` with `threads` threads, every loop parallel whatever
 * the scene's size (these scenes are smaller than SPH_OMP_MIN_ITEMS). */
static struct run *run_steps_config(const struct config *c, int threads, int steps)
{
	omp_set_num_threads(threads);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, c, threads);
	r->par_min_items = 0;
	for (int i = 0; i < steps; i++) {
		run_forces(r);
		run_choose_dt(r, 1e9);
		run_integrate(r);
	}
	run_forces(r);
	return r;
}

/* Run `steps` steps of a dam-break-like scene with `threads` threads. */
static struct run *run_steps(int dim, enum config_loop loop, int threads, int steps)
{
	struct config c;
	make_config(&c, dim, 1, loop);
	return run_steps_config(&c, threads, steps);
}

static void test_loops_threads_bitwise(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++)
		for (int loop = 0; loop <= 1; loop++)
			for (int verlet = 0; verlet <= 2; verlet++) {
				/* verlet 2: lists with every axis periodic (seam lists) */
				struct config c;
				make_config(&c, dim, 1, (enum config_loop)loop);
				c.verlet_skin = verlet ? 0.2 : 0.0;
				c.periodic = verlet == 2 ? (1 << dim) - 1 : 0;
				struct run *a = run_steps_config(&c, 1, 40);
				struct run *b = run_steps_config(&c, 2, 40);
				/* the traversals did run on two threads */
				assert_int_equal(a->stats.threads_max, 1);
				assert_int_equal(b->stats.threads_max, 2);
				test_assert_runs_identical(a, b);
				if (verlet) /* the lists were reused: fewer builds than steps */
					assert_true(b->verlet.builds >= 1 && b->verlet.builds < 41);
				printf("    dim %d %s%s: 1 and 2 threads bitwise identical\n", dim,
				       loop ? "fused" : "two_pass",
				       verlet == 2 ? ", Verlet lists, periodic"
				       : verlet    ? ", Verlet lists"
						   : "");
				run_free(a);
				run_free(b);
				free(a);
				free(b);
			}
}

/* Move every fluid particle by a random vector of length `len`, but for those within `len`
 * of the domain's faces that are not periodic (they stay in; across a periodic face they
 * move on). */
static void nudge(struct run *r, double len)
{
	struct particles *P = &r->parts;
	for (size_t i = 0; i < P->n_active; i++) {
		int inside = P->kind[i] == PARTICLES_FLUID;
		for (int d = 0; d < P->dim; d++)
			inside &= ((r->cfg.periodic >> d) & 1) ||
				  (P->x[d][i] >= r->cfg.domain_min[d] + len &&
				   P->x[d][i] < r->cfg.domain_max[d] - len);
		if (!inside)
			continue;
		double u[3] = { 0, 0, 0 }, n2 = 0.0;
		while (n2 < 1e-6) {
			n2 = 0.0;
			for (int d = 0; d < P->dim; d++) {
				u[d] = urand() - 0.5;
				n2 += u[d] * u[d];
			}
		}
		for (int d = 0; d < P->dim; d++)
			P->x[d][i] += len * u[d] / sqrt(n2);
	}
}

/* A run of make_config's scene with walls, the cubic spline, and Verlet lists (skin 0.3) or
 * not. */
static struct run *walled_run(int dim, int lists, enum config_loop loop)
{
	struct config c;
	make_config(&c, dim, 1, loop);
	c.kernel = CONFIG_KERNEL_CUBIC_SPLINE;
	c.verlet_skin = lists ? 0.3 : 0.0;
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 2);
	return r;
}

/* The solids' density part from their solid neighbours (loops_wall_density, summed once per
 * run): the brute-force sum over solid neighbours; after steps that sort the particles anew
 * (cells, and lists rebuilt) the very bits a new sum gives, which is what lets it be summed
 * once; and no solid list holds a solid entry (summation density). */
static void test_loops_wall_density(void **s)
{
	(void)s;
	for (int combo = 0; combo < 4; combo++) {
		const int dim = 2 + combo % 2, lists = combo / 2;
		struct run *r = walled_run(dim, lists, CONFIG_LOOP_FUSED);
		const struct particles *P = &r->parts;
		const struct kernel *K = &r->k.kern;
		const size_t n = P->n_active;
		assert_non_null(P->rho_wall);
		double worst = 0.0;
		size_t solids = 0;
		for (size_t a = 0; a < n; a++) {
			if (P->kind[a] == PARTICLES_FLUID)
				continue;
			double sum = 0.0;
			for (size_t b = 0; b < n; b++) {
				double dv[3], r2;
				pair_vector(r, a, b, dv, &r2);
				if (P->kind[b] != PARTICLES_FLUID && r2 < K->h2)
					sum += P->m[b] * kernel_w(K, K->type, r2);
			}
			worst = fmax(worst, fabs(P->rho_wall[a] - sum) / sum);
			solids++;
		}
		assert_true(solids > 0 && worst <= 1e-12);
		double *kept = malloc(n * sizeof *kept);
		const uint64_t builds = r->verlet.builds;
		for (int step = 0; step < 3; step++) {
			scatter(r, 71u + (unsigned)step); /* far from the last sort: sorted anew */
			run_forces(r);
		}
		assert_true(!lists || r->verlet.builds == builds + 3);
		memcpy(kept, P->rho_wall, n * sizeof *kept);
		loops_wall_density(r, NULL);
		for (size_t a = 0; a < n; a++)
			assert_true(memcmp(&kept[a], &P->rho_wall[a], sizeof kept[a]) == 0);
		/* only the cells marked (the per-step sum of moving walls, motion_mark): the same
		 * bits in every other cell, marked here, nothing written in the rest */
		size_t near = 0, far = 0;
		uint8_t *mark = calloc(r->cells.n_cells, 1);
		for (size_t ci = 1; ci < r->cells.n_cells; ci += 2)
			mark[ci] = 1;
		for (size_t a = 0; a < n; a++)
			P->rho_wall[a] = -1.0;
		loops_wall_density(r, mark);
		for (size_t ci = 0; ci < r->cells.n_cells; ci++)
			for (size_t a = r->cells.start[ci]; a < r->cells.start[ci + 1]; a++) {
				if (P->kind[a] == PARTICLES_FLUID)
					continue;
				if (mark[ci]) {
					assert_true(memcmp(&kept[a], &P->rho_wall[a],
							   sizeof kept[a]) == 0);
					near++;
				} else {
					assert_true(P->rho_wall[a] == -1.0);
					far++;
				}
			}
		assert_true(near > 0 && far > 0);
		memcpy(P->rho_wall, kept, n * sizeof *kept);
		free(mark);
		size_t solid_entries = 0;
		for (size_t a = 0; lists && a < n; a++)
			for (uint32_t i = 0; P->kind[a] != PARTICLES_FLUID && i < r->verlet.len[a];
			     i++)
				solid_entries += P->kind[r->verlet.list[r->verlet.start[a] + i]] !=
						 PARTICLES_FLUID;
		printf("    dim %d lists %d: %zu solids, worst rel. error %.1e; after 3 sorts "
		       "bitwise a new sum (marked cells only: %zu the same, %zu untouched); solid "
		       "list entries %zu\n",
		       dim, lists, solids, worst, near, far, solid_entries);
		assert_true(solid_entries == 0);
		free(kept);
		run_free(r);
		free(r);
	}
}

/* The density pass with all masses equal (run_consts.m_uniform: no mass read per pair) gives
 * the same bits as the general path, with cells and with lists; and the general path with
 * unequal masses matches the brute force. */
static void test_loops_density_uniform_mass(void **s)
{
	(void)s;
	for (int combo = 0; combo < 4; combo++) {
		const int dim = 2 + combo % 2, lists = combo / 2;
		struct run *r = walled_run(dim, lists, CONFIG_LOOP_TWO_PASS);
		assert_true(r->k.m_uniform > 0.0 && r->k.m_uniform == r->parts.m[0]);
		scatter(r, 5u + (unsigned)combo);
		run_forces(r);
		struct particles *P = &r->parts;
		const size_t n = P->n_active;
		double *rho = malloc(n * sizeof *rho), *acc = malloc(3 * n * sizeof *acc);
		memcpy(rho, P->rho, n * sizeof *rho);
		const double m0 = r->k.m_uniform;
		r->k.m_uniform = 0.0;
		loops_density(r);
		for (size_t a = 0; a < n; a++)
			assert_true(memcmp(&rho[a], &P->rho[a], sizeof rho[a]) == 0);
		/* unequal masses: the general path against the brute force */
		for (size_t a = 0; a < n; a += 3)
			P->m[a] = 1.5 * m0;
		loops_wall_density(r, NULL);
		loops_density(r);
		brute_force(r, rho, acc);
		double worst = 0.0;
		for (size_t a = 0; a < n; a++)
			if (P->kind[a] == PARTICLES_FLUID)
				worst = fmax(worst, fabs(P->rho[a] - rho[a]) / rho[a]);
		printf("    dim %d lists %d: equal masses bitwise the general path; unequal "
		       "masses, worst rel. error %.1e\n",
		       dim, lists, worst);
		assert_true(worst <= 1e-12);
		free(rho);
		free(acc);
		run_free(r);
		free(r);
	}
}

/* Verlet lists (verlet.h): while the particles move less than the trigger, the lists and the
 * cell sort are kept, every pair within h is still found (against the brute force), and the
 * sums are bitwise those of a traversal of the kept cells' ranges; a longer move, or a
 * particle outside the domain, rebuilds them. With every axis periodic (the last four
 * cases) the cells at the seams read seam lists, and particles that crossed a face stay
 * outside, unwrapped, until a build wraps them. */
static void test_loops_verlet_lists(void **s)
{
	(void)s;
	for (int combo = 0; combo < 2 * 4 + 4; combo++) {
		const int periodic = combo >= 8;
		const int dim = periodic ? 2 + combo % 2 : 2 + combo / 4;
		const int kernel = periodic ? 1 + (combo - 8) / 2 : combo % 4;
		struct config c;
		make_config(&c, dim, 1, CONFIG_LOOP_TWO_PASS);
		c.periodic = periodic ? (1 << dim) - 1 : 0;
		c.eos_clamp_negative = 0;
		c.kernel = (enum config_kernel)kernel;
		c.viscosity = combo % 2 ? CONFIG_VISCOSITY_ARTIFICIAL : CONFIG_VISCOSITY_MULLER;
		c.viscosity_alpha = 0.5;
		c.verlet_skin = 0.3;
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &c, 2);
		const double skin = r->verlet.skin;
		assert_true(skin == 0.3 * r->k.h && r->cells.size[0] >= r->k.h + skin);
		scatter(r, 31u + (unsigned)combo);
		run_forces(r); /* moved far from the build: a new sort and lists */
		const uint64_t builds = r->verlet.builds;
		assert_int_equal(builds, 2);
		const size_t n = r->parts.n_active;
		double *rho = malloc(n * sizeof *rho), *acc = malloc(3 * n * sizeof *acc);
		double *rho_l = malloc(n * sizeof *rho_l), *acc_l = malloc(3 * n * sizeof *acc_l);
		double worst_rho = 0.0, worst_a = 0.0;
		size_t seam_lists = 0, outside = 0;
		for (size_t ci = 0; ci < r->cells.n_cells; ci++)
			if (neighbours_seam(&r->cells, ci))
				seam_lists += r->cells.start[ci + 1] - r->cells.start[ci];
		assert_true(periodic ? seam_lists > 0 : seam_lists == 0);
		for (int move = 0; move < 3; move++) {
			/* 3 x 0.14 skin: below the trigger, 0.45 skin */
			nudge(r, 0.14 * skin);
			run_forces(r);
			assert_int_equal(r->verlet.builds, builds);
			brute_force(r, rho, acc);
			double amax = 0.0;
			for (size_t i = 0; i < 3 * n; i++)
				amax = fmax(amax, fabs(acc[i]));
			for (size_t a = 0; a < n; a++) {
				if (r->parts.kind[a] != PARTICLES_FLUID)
					continue;
				worst_rho =
					fmax(worst_rho, fabs(r->parts.rho[a] - rho[a]) / rho[a]);
				for (int d = 0; d < dim; d++)
					worst_a = fmax(worst_a,
						       fabs(r->parts.a[d][a] - acc[3 * a + d]) /
							       amax);
			}
			/* the same passes over the kept cells' ranges instead of the lists */
			for (size_t a = 0; a < n; a++) {
				rho_l[a] = r->parts.rho[a];
				for (int d = 0; d < dim; d++)
					acc_l[3 * a + d] = r->parts.a[d][a];
			}
			r->verlet.on = 0;
			loops_density(r);
			loops_force(r);
			r->verlet.on = 1;
			for (size_t a = 0; a < n; a++) {
				assert_true(memcmp(&rho_l[a], &r->parts.rho[a], sizeof rho_l[a]) ==
					    0);
				for (int d = 0; d < dim; d++)
					assert_true(memcmp(&acc_l[3 * a + d], &r->parts.a[d][a],
							   sizeof acc_l[a]) == 0);
			}
		}
		for (size_t a = 0; a < n; a++)
			for (int d = 0; d < dim; d++)
				outside += !(r->parts.x[d][a] >= c.domain_min[d] &&
					     r->parts.x[d][a] < c.domain_max[d]);
		printf("    dim %d kernel %d%s: lists kept over 3 moves of 0.14 skin, worst rel. "
		       "error rho %.1e, a %.1e; bitwise the cell traversal (%zu particles in seam "
		       "cells, %zu coordinates across a face)\n",
		       dim, kernel, periodic ? " periodic" : "", worst_rho, worst_a, seam_lists,
		       outside);
		assert_true(worst_rho <= 1e-12);
		assert_true(worst_a <= 1e-10);
		/* across a periodic face and not wrapped: the lists kept them */
		assert_true(periodic ? outside > 0 : outside == 0);
		/* one particle 0.5 skin further: rebuilt */
		size_t f = 0;
		while (r->parts.kind[f] != PARTICLES_FLUID)
			f++;
		r->parts.x[0][f] += r->parts.x[0][f] < 0.5 ? 0.5 * skin : -0.5 * skin;
		run_forces(r);
		assert_int_equal(r->verlet.builds, builds + 1);
		/* one outside the domain, far from its build position: rebuilt, and lost, or on
		 * a periodic axis wrapped with every other that crossed a face */
		log_quiet = 1;
		const int64_t id = r->parts.id[f];
		r->parts.x[0][f] = r->cfg.domain_max[0] + 0.01 * skin;
		run_forces(r);
		log_quiet = 0;
		assert_int_equal(r->verlet.builds, builds + 2);
		assert_int_equal(r->lost_total, periodic ? 0 : 1);
		for (size_t a = 0; periodic && a < r->parts.n_active; a++)
			for (int d = 0; d < dim; d++) {
				const double x = r->parts.x[d][a];
				assert_true(x >= c.domain_min[d] && x < c.domain_max[d]);
				if (r->parts.id[a] == id && d == 0) /* 0.01 skin past x = 0 */
					assert_true(fabs(x - c.domain_min[0] - 0.01 * skin) <
						    1e-12);
			}
		free(rho);
		free(acc);
		free(rho_l);
		free(acc_l);
		run_free(r);
		free(r);
	}
}

/* The fused loop lags the density by one step: its positions stay within a small fraction
 * of the spacing of the two-pass result over a short run (50 steps = 0.05 s of a collapsing
 * column; measured: 0.0007 spacing in 2D, 0.0001 in 3D). Individual particle paths in a
 * splashing flow diverge later, so the window is kept short. */
#define FUSED_STEPS 50
static void test_loops_fused_matches_two_pass(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++) {
		struct run *a = run_steps(dim, CONFIG_LOOP_TWO_PASS, 2, FUSED_STEPS);
		struct run *b = run_steps(dim, CONFIG_LOOP_FUSED, 2, FUSED_STEPS);
		assert_int_equal(a->parts.n_active, b->parts.n_active);
		/* Same particles in the same cells? Compare by id. */
		const size_t n = a->parts.n;
		double *pos = calloc(3 * n, sizeof *pos);
		for (size_t i = 0; i < n; i++)
			for (int d = 0; d < dim; d++)
				pos[3 * (size_t)a->parts.id[i] + (size_t)d] = a->parts.x[d][i];
		double worst = 0.0;
		for (size_t i = 0; i < n; i++) {
			for (int d = 0; d < dim; d++)
				worst = fmax(worst,
					     fabs(b->parts.x[d][i] -
						  pos[3 * (size_t)b->parts.id[i] + (size_t)d]));
		}
		printf("    dim %d: after %d steps (t = %.4f s) fused vs two_pass: max |dx| = %.3e "
		       "m = %.4f spacing\n",
		       dim, FUSED_STEPS, a->time, worst, worst / a->cfg.spacing);
		assert_true(worst < 0.005 * a->cfg.spacing);
		free(pos);
		run_free(a);
		run_free(b);
		free(a);
		free(b);
	}
}

/* -ffp-contract=off: a*b - c must round a*b before subtracting. A fused multiply-add would
 * return the rounding error of a*b instead of 0. */
static double mul_sub(double a, double b, double c)
{
	return a * b - c;
}

static void test_loops_no_fma_contraction(void **s)
{
	(void)s;
	volatile double a = 1.0 + 0x1p-30, b = 1.0 - 0x1p-30;
	const double c = a * b;
	assert_true(mul_sub(a, b, c) == 0.0);
}

/* ---- continuity density, delta-SPH, XSPH, shifting (docs/physics.md) ---- */

/* A fluid block on a lattice jittered by 10 % of the spacing, with a smooth velocity field,
 * no walls and no gravity: every particle is fluid and every sum is the formula's. */
static struct run *modules_run(int dim, int kernel, void (*tweak)(struct config *))
{
	struct config c;
	make_config(&c, dim, 0, CONFIG_LOOP_TWO_PASS);
	memset(c.gravity, 0, sizeof c.gravity);
	c.kernel = (enum config_kernel)kernel;
	c.viscosity = CONFIG_VISCOSITY_ARTIFICIAL;
	c.viscosity_alpha = 0.1;
	c.eos_clamp_negative = 0;
	c.diffusion_delta = 0.1;
	c.shifting_threshold = 0.95;
	if (tweak)
		tweak(&c);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 2);
	struct particles *P = &r->parts;
	srand(5u + (unsigned)(dim * 4 + kernel));
	for (size_t i = 0; i < P->n; i++)
		for (int d = 0; d < dim; d++) {
			P->x[d][i] += 0.1 * c.spacing * (urand() - 0.5);
			P->v[d][i] =
				sin(3.0 * P->x[(d + 1) % dim][i] + d) + 0.5 * cos(2.0 * P->x[d][i]);
		}
	return r;
}

static void tweak_continuity(struct config *c)
{
	c->density = CONFIG_DENSITY_CONTINUITY;
}

/* brute-force summation density of particle a at positions x + t v */
static double density_at(const struct run *r, size_t a, double t)
{
	const struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	double s = 0.0;
	for (size_t b = 0; b < P->n_active; b++) {
		double r2 = 0.0;
		for (int d = 0; d < P->dim; d++) {
			const double dx =
				(P->x[d][a] + t * P->v[d][a]) - (P->x[d][b] + t * P->v[d][b]);
			r2 += dx * dx;
		}
		if (r2 < K->h2)
			s += P->m[b] * kernel_w(K, K->type, r2);
	}
	return s;
}

/* The continuity rate sum_b m_b v_ab . grad W_ab against its formula, and, for the kernels
 * whose gradient is the derivative of W (not Müller's poly6/spiky pair), against the time
 * derivative of the summation density by central differences: the two are the same sum. */
static void test_loops_continuity_rate(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++)
		for (int k = 0; k < 4; k++) {
			struct run *r = modules_run(dim, k, tweak_continuity);
			run_forces(r);
			const struct particles *P = &r->parts;
			const struct kernel *K = &r->k.kern;
			assert_int_equal(r->stats.continuity_passes, 1);
			/* run_init's, and the rate pass (the step's density pass) */
			assert_int_equal(r->stats.density_passes, 2);
			double worst_formula = 0.0, worst_fd = 0.0, scale = 0.0;
			for (size_t a = 0; a < P->n_active; a++)
				scale = fmax(scale, fabs(P->drho[a]));
			const double eps = 1e-6;
			for (size_t a = 0; a < P->n_active; a += 7) {
				double f = 0.0;
				for (size_t b = 0; b < P->n_active; b++) {
					double dv[3], r2, vx = 0.0;
					pair_vector(r, a, b, dv, &r2);
					if (r2 >= K->h2 || r2 == 0.0)
						continue;
					for (int d = 0; d < dim; d++)
						vx += (P->v[d][a] - P->v[d][b]) * dv[d];
					f += P->m[b] * kernel_f(K, k, sqrt(r2)) * vx;
				}
				worst_formula = fmax(worst_formula, fabs(P->drho[a] - f) / scale);
				if (k != CONFIG_KERNEL_MULLER) {
					const double fd =
						(density_at(r, a, eps) - density_at(r, a, -eps)) /
						(2 * eps);
					worst_fd = fmax(worst_fd, fabs(P->drho[a] - fd) / scale);
				}
			}
			printf("    dim %d kernel %d: drho/dt vs formula %.1e, vs d/dt of the "
			       "summed "
			       "density %.1e%s (of max |drho/dt| %.3g)\n",
			       dim, k, worst_formula, worst_fd,
			       k == CONFIG_KERNEL_MULLER ? " (not compared: spiky is not poly6')"
							 : "",
			       scale);
			assert_true(scale > 0.0);
			assert_true(worst_formula < 1e-12);
			assert_true(worst_fd < 1e-6);
			run_free(r);
			free(r);
		}
}

static void tweak_molteni(struct config *c)
{
	c->density = CONFIG_DENSITY_CONTINUITY;
	c->diffusion = CONFIG_DIFFUSION_MOLTENI;
}

static void tweak_fourtakas(struct config *c)
{
	tweak_molteni(c);
	c->diffusion = CONFIG_DIFFUSION_FOURTAKAS;
	c->gravity[c->dimension - 1] = -9.81;
}

/* The diffusion term alone: drho/dt with it minus drho/dt without it. */
static void diffusion_term(struct run *r, double *dterm)
{
	const size_t n = r->parts.n_active;
	run_forces(r);
	memcpy(dterm, r->parts.drho, n * sizeof *dterm);
	const int rate = r->k.rate;
	r->k.rate = LOOPS_RATE_CONTINUITY;
	run_forces(r);
	r->k.rate = rate;
	for (size_t i = 0; i < n; i++)
		dterm[i] -= r->parts.drho[i];
}

/* delta-SPH (Molteni & Colagrossi 2009): on a random density field the term matches its
 * formula and conserves mass, sum_a V_a D_a = 0 (each pair's terms cancel). Fourtakas et al.
 * 2019: on the hydrostatic density field rho0 (1 + g . x / c0^2) the term vanishes, also at
 * the free surface, where Molteni's does not. */
static void test_loops_density_diffusion(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++) {
		struct run *r = modules_run(dim, CONFIG_KERNEL_WENDLAND_C2, tweak_molteni);
		struct particles *P = &r->parts;
		const size_t n = P->n_active;
		for (size_t i = 0; i < n; i++)
			P->rho[i] = 1000.0 * (1.0 + 0.01 * (urand() - 0.5));
		double *D = malloc(n * sizeof *D);
		diffusion_term(r, D);
		assert_int_equal(r->stats.diffusion_passes, 1);
		const struct kernel *K = &r->k.kern;
		const double hs = 0.5 * K->h, c0 = r->k.sound_speed;
		double total = 0.0, mag = 0.0, worst = 0.0;
		for (size_t a = 0; a < n; a++) {
			double f = 0.0;
			for (size_t b = 0; b < n; b++) {
				double dv[3], r2;
				pair_vector(r, a, b, dv, &r2);
				if (r2 >= K->h2 || r2 == 0.0)
					continue;
				/* psi_ab . grad W_ab with psi = 2 (rho_b - rho_a) x_ba / r^2 */
				f += P->m[b] / P->rho[b] * 2.0 * (P->rho[b] - P->rho[a]) *
				     -kernel_f(K, K->type, sqrt(r2));
			}
			f *= 0.1 * hs * c0;
			worst = fmax(worst, fabs(D[a] - f));
			total += P->m[a] / P->rho[a] * D[a];
			mag += fabs(P->m[a] / P->rho[a] * D[a]);
		}
		printf("    dim %d: Molteni term vs formula %.1e, sum V D / sum |V D| = %.1e\n",
		       dim, worst / (mag / (double)n), total / mag);
		assert_true(mag > 0.0);
		assert_true(worst < 1e-10 * mag);
		assert_true(fabs(total) < 1e-12 * mag);
		run_free(r);
		free(r);

		/* hydrostatic field: Fourtakas vanishes, Molteni does not at the surface */
		for (int variant = 0; variant < 2; variant++) {
			r = modules_run(dim, CONFIG_KERNEL_WENDLAND_C2,
					variant ? tweak_fourtakas : tweak_molteni);
			P = &r->parts;
			const double g = -9.81, rho0 = 1000.0;
			for (size_t i = 0; i < n; i++)
				P->rho[i] = rho0 * (1.0 + g * P->x[dim - 1][i] / (c0 * c0));
			diffusion_term(r, D);
			double dmax = 0.0;
			for (size_t i = 0; i < n; i++)
				dmax = fmax(dmax, fabs(D[i]));
			/* scale: the term a density jump of the hydrostatic difference over h would
			 * give, delta hs c0 (rho0 g h / c0^2) / h */
			const double ref = 0.1 * hs * c0 * rho0 * 9.81 / (c0 * c0);
			printf("    dim %d %s on the hydrostatic field: max |D| = %.2e (scale "
			       "%.2e)\n",
			       dim, variant ? "fourtakas" : "molteni", dmax, ref);
			if (variant)
				assert_true(dmax < 1e-9 * ref);
			else
				assert_true(dmax > 0.1 * ref);
			run_free(r);
			free(r);
		}
		free(D);
	}
}

static void tweak_xsph(struct config *c)
{
	c->xsph_epsilon = 0.5;
}

static void tweak_shift(struct config *c)
{
	c->shifting_coefficient = 2.0;
}

/* XSPH: the correction matches eps sum_b 2 m_b / (rho_a + rho_b) (v_b - v_a) W_ab and
 * conserves momentum, sum_a m_a dv_a = 0. */
static void tweak_transport(struct config *c)
{
	c->transport_background = 1.0e4;
}

static void test_loops_xsph(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++) {
		struct run *r = modules_run(dim, CONFIG_KERNEL_CUBIC_SPLINE, tweak_xsph);
		run_forces(r);
		const struct particles *P = &r->parts;
		const struct kernel *K = &r->k.kern;
		assert_int_equal(r->stats.xsph_passes, 1);
		double tot[3] = { 0, 0, 0 }, mag = 0.0, worst = 0.0;
		for (size_t a = 0; a < P->n_active; a++) {
			for (int d = 0; d < dim; d++) {
				double f = 0.0;
				for (size_t b = 0; b < P->n_active; b++) {
					double dv[3], r2;
					pair_vector(r, a, b, dv, &r2);
					if (r2 < K->h2)
						f += 0.5 * 2.0 * P->m[b] / (P->rho[a] + P->rho[b]) *
						     (P->v[d][b] - P->v[d][a]) *
						     kernel_w(K, K->type, r2);
				}
				worst = fmax(worst, fabs(P->reg[d][a] - f));
				tot[d] += P->m[a] * P->reg[d][a];
				mag += fabs(P->m[a] * P->reg[d][a]);
			}
		}
		printf("    dim %d: XSPH vs formula %.1e m/s, |sum m dv| / sum |m dv| = %.1e\n",
		       dim, worst, fabs(tot[0]) / mag);
		assert_true(mag > 0.0);
		assert_true(worst < 1e-12);
		for (int d = 0; d < dim; d++)
			assert_true(fabs(tot[d]) < 1e-12 * mag);
		run_free(r);
		free(r);
	}
}

/* Shifting: on the regular lattice grad C vanishes inside the block (beyond 2 h of its
 * surface); a particle pushed off its site is shifted back towards it; particles at the free
 * surface (Shepard sum < 0.95) are not shifted. */
/* The particle nearest the centre of a 0.6-wide block b (make_config's fluid). */
static size_t block_centre(const struct particles *P, const struct config_block *b, int dim)
{
	size_t mid = 0;
	double best = 1e30;
	for (size_t i = 0; i < P->n; i++) {
		double d2 = 0.0;
		for (int d = 0; d < dim; d++)
			d2 += pow(P->x[d][i] - (b->min[d] + 0.3), 2);
		if (d2 < best) {
			best = d2;
			mid = i;
		}
	}
	return mid;
}

static void test_loops_shifting(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++) {
		struct config c;
		make_config(&c, dim, 0, CONFIG_LOOP_TWO_PASS);
		c.kernel = CONFIG_KERNEL_WENDLAND_C2;
		tweak_shift(&c);
		c.shifting_threshold = 0.95;
		c.spacing = 0.04; /* 15 per side: an interior beyond h from the surface */
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &c, 2);
		struct particles *P = &r->parts;
		/* the particle nearest the block's centre, pushed by 0.2 dx along x */
		const size_t mid = block_centre(P, &c.blocks[0], dim);
		const int64_t mid_id = P->id[mid];
		run_forces(
			r); /* the lattice: grad C = 0 inside, 0 by the threshold at the surface */
		const double h = r->k.h;
		size_t surface = 0, inside = 0;
		for (size_t i = 0; i < P->n_active; i++) {
			double g2 = 0.0;
			for (int d = 0; d < dim; d++)
				g2 += P->reg[d][i] * P->reg[d][i];
			int interior = 1;
			for (int d = 0; d < dim; d++)
				/* beyond 2 h: the neighbours' own densities are full too */
				interior = interior && P->x[d][i] > c.blocks[0].min[d] + 2 * h &&
					   P->x[d][i] < c.blocks[0].max[d] - 2 * h;
			if (interior) {
				assert_true(sqrt(g2) < 1e-9 / h);
				inside++;
			} else if (g2 == 0.0) {
				surface++;
			}
		}
		for (size_t i = 0; i < P->n_active; i++)
			if (P->id[i] == mid_id)
				P->x[0][i] += 0.2 * c.spacing;
		run_forces(r);
		for (size_t i = 0; i < P->n_active; i++)
			if (P->id[i] == mid_id) {
				printf("    dim %d: %zu interior particles with grad C = 0, %zu at "
				       "the "
				       "surface not shifted; displaced particle grad C = (%.3g, "
				       "%.3g)\n",
				       dim, inside, surface, P->reg[0][i], P->reg[1][i]);
				/* the shift -D grad C points back to -x */
				assert_true(P->reg[0][i] > 0.1 / h);
				for (int d = 1; d < dim; d++)
					assert_true(fabs(P->reg[d][i]) < 1e-6 * P->reg[0][i]);
			}
		assert_true(inside > 0 && surface > 0);
		assert_int_equal(r->stats.shifting_passes, 2);
		run_free(r);
		free(r);
	}
}

/* grad C_x of the particle nearest the block's centre after it is moved 0.2 spacings along
 * x, on the block's lattice squeezed along x by `squeeze` (1: as built), with the delta+ pair
 * weight R (Sun et al. 2017; 0: the plain shift). */
static double shift_restoring(int dim, double rep, double squeeze)
{
	struct config c;
	make_config(&c, dim, 0, CONFIG_LOOP_TWO_PASS);
	c.kernel = CONFIG_KERNEL_WENDLAND_C2;
	tweak_shift(&c);
	c.shifting_threshold = 0.0;
	c.shifting_repulsion = rep;
	c.spacing = 0.04;
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 1);
	struct particles *P = &r->parts;
	const double cx = c.blocks[0].min[0] + 0.3;
	const size_t mid = block_centre(P, &c.blocks[0], dim);
	for (size_t i = 0; i < P->n; i++)
		P->x[0][i] = cx + squeeze * (P->x[0][i] - cx);
	P->x[0][mid] += 0.2 * squeeze * c.spacing;
	const int64_t id = P->id[mid];
	run_forces(r);
	double g = 0.0;
	for (size_t i = 0; i < P->n_active; i++)
		if (P->id[i] == id)
			g = P->reg[0][i];
	run_free(r);
	free(r);
	return g;
}

/* The delta+ pair weight: a displaced particle is pushed back harder, and the harder the
 * closer its neighbours (a lattice squeezed along x, whose concentration is uniform inside),
 * while on the lattice grad C stays 0 (test_loops_table checks the sums themselves). */
static void test_loops_shifting_repulsion(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++) {
		const double plain = shift_restoring(dim, 0.0, 1.0),
			     rep = shift_restoring(dim, 0.2, 1.0);
		const double plain_sq = shift_restoring(dim, 0.0, 0.7),
			     rep_sq = shift_restoring(dim, 0.2, 0.7);
		printf("    dim %d: restoring grad C_x plain %.4g, R = 0.2 %.4g (x %.3f); squeezed "
		       "to 0.7 dx: %.4g, %.4g (x %.3f)\n",
		       dim, plain, rep, rep / plain, plain_sq, rep_sq, rep_sq / plain_sq);
		assert_true(plain > 0.0 && rep > plain);
		assert_true(rep_sq / plain_sq > rep / plain);
		/* R = 0 is the plain shift bit for bit */
		assert_true(shift_restoring(dim, 0.0, 1.0) == plain);
	}
}

/* A periodic box filled with fluid on the lattice (every axis periodic: no surface), no
 * gravity, with the transport velocity's background pressure pb (0: off). */
static struct run *transport_run(int dim, int kernel, double pb)
{
	struct config c;
	struct config_block *b = test_config_defaults(&c, dim);
	c.spacing = dim == 3 ? 0.1 : 0.05;
	for (int d = 0; d < dim; d++) {
		c.domain_min[d] = b->min[d] = 0.0;
		c.domain_max[d] = b->max[d] = 1.0;
	}
	c.periodic = (1 << dim) - 1;
	memset(c.gravity, 0, sizeof c.gravity);
	c.kernel = (enum config_kernel)kernel;
	c.viscosity = CONFIG_VISCOSITY_MORRIS;
	c.eos_clamp_negative = 0;
	c.transport_background = pb;
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 1);
	return r;
}

/* The transport velocity (Adami, Hu & Adams 2013): its background pressure's acceleration is
 * zero on the uniform lattice (each particle's neighbours in pairs opposite) for every kernel;
 * a particle moved 0.2 spacings along x is pushed back, along -x only; and while u = v~ - v
 * is still 0 (the first evaluation) the extra stress adds nothing: the accelerations are
 * those without the module, bit for bit. */
static void test_loops_transport_lattice(void **s)
{
	(void)s;
	const double pb = 1.0e5;
	for (int dim = 2; dim <= 3; dim++)
		for (int k = 0; k < 4; k++) {
			struct run *r = transport_run(dim, k, pb),
				   *off = transport_run(dim, k, 0.0);
			struct particles *P = &r->parts, *Q = &off->parts;
			srand(11u + (unsigned)k);
			for (size_t i = 0; i < P->n; i++)
				for (int d = 0; d < dim; d++)
					P->v[d][i] = Q->v[d][i] = urand() - 0.5;
			run_forces(r);
			run_forces(off);
			/* the scale of one pair's push: pb / rho0 V |grad W| at the spacing */
			const double sp = r->cfg.spacing;
			const double scale =
				pb / 1000.0 * pow(sp, dim) * fabs(kernel_f(&r->k.kern, k, sp)) * sp;
			double worst = 0.0;
			for (size_t i = 0; i < P->n_active; i++)
				for (int d = 0; d < dim; d++) {
					worst = fmax(worst, fabs(P->reg[d][i]));
					assert_true(P->a[d][i] == Q->a[d][i]);
				}
			assert_true(worst < 1e-11 * scale);
			/* the particle nearest the centre, moved by 0.2 dx along x */
			size_t mid = 0;
			double best = 1e30;
			for (size_t i = 0; i < P->n; i++) {
				double d2 = 0.0;
				for (int d = 0; d < dim; d++)
					d2 += pow(P->x[d][i] - 0.5, 2);
				if (d2 < best)
					best = d2, mid = i;
			}
			const int64_t id = P->id[mid];
			P->x[0][mid] += 0.2 * r->cfg.spacing;
			run_forces(r);
			for (size_t i = 0; i < P->n_active; i++)
				if (P->id[i] == id) {
					printf("    dim %d kernel %d: lattice max |a_b| %.1e (pair "
					       "scale %.3g); moved particle a_b = (%.4g, %.2g)\n",
					       dim, k, worst, scale, P->reg[0][i], P->reg[1][i]);
					assert_true(P->reg[0][i] < -0.1 * scale);
					for (int d = 1; d < dim; d++)
						assert_true(fabs(P->reg[d][i]) <
							    1e-9 * fabs(P->reg[0][i]));
				}
			assert_int_equal(r->stats.transport_passes, 2);
			assert_int_equal(off->stats.transport_passes, 0);
			run_free(r);
			run_free(off);
			free(r);
			free(off);
		}
}

/* Continuity: a force evaluation after a step advances the density over that step with the
 * rate at the positions and velocities the step reached (the rate it computes), once: a
 * second force evaluation of the same step leaves it. */
static void test_loops_continuity_advance(void **s)
{
	(void)s;
	struct run *r = modules_run(2, CONFIG_KERNEL_WENDLAND_C2, tweak_fourtakas);
	struct particles *P = &r->parts;
	const size_t n = P->n;
	double *rho0 = malloc(n * sizeof *rho0), *after = malloc(n * sizeof *after);
	for (size_t i = 0; i < n; i++)
		rho0[P->id[i]] = P->rho[i] = 1000.0 * (1.0 + 0.01 * sin((double)P->id[i]));
	r->step = 1; /* as after a step of dt */
	r->dt = 1e-4;
	run_forces(r);
	for (size_t i = 0; i < P->n_active; i++) {
		assert_true(P->rho[i] == rho0[P->id[i]] + r->dt * P->drho[i]);
		after[P->id[i]] = P->rho[i];
	}
	run_forces(r);
	for (size_t i = 0; i < P->n_active; i++)
		assert_true(P->rho[i] == after[P->id[i]]);
	free(rho0);
	free(after);
	run_free(r);
	free(r);
}

/* A module that is off allocates nothing and computes nothing: its fields are NULL (not in
 * snapshots, particles_field_ptr) and no traversal counted it. */
static void test_loops_modules_off_cost_nothing(void **s)
{
	(void)s;
	void (*tweaks[])(struct config *) = { NULL,       tweak_continuity, tweak_molteni,
					      tweak_xsph, tweak_shift,      tweak_transport };
	for (int t = 0; t < 6; t++) {
		struct run *r = modules_run(2, CONFIG_KERNEL_WENDLAND_C2, tweaks[t]);
		run_forces(r);
		run_forces(r);
		const struct particles *P = &r->parts;
		const int cont = t == 1 || t == 2, diff = t == 2, xsph = t == 3, shift = t == 4;
		const int transport = t == 5;
		assert_int_equal(P->drho != NULL, cont);
		assert_int_equal(P->reg[0] != NULL, xsph || shift || transport);
		assert_int_equal(P->tv[0] != NULL, transport);
		assert_int_equal(r->stats.transport_passes, 2 * transport);
		assert_int_equal(r->stats.continuity_passes, 2 * cont);
		assert_int_equal(r->stats.diffusion_passes, 2 * diff);
		assert_int_equal(r->stats.xsph_passes, 2 * xsph);
		assert_int_equal(r->stats.shifting_passes, 2 * shift);
		/* run_init's, then one per force evaluation: the summation or, for continuity,
		 * the rate pass */
		assert_int_equal(r->stats.density_passes, 3);
		run_free(r);
		free(r);
	}
}

static void tweak_all(struct config *c)
{
	tweak_fourtakas(c);
	tweak_shift(c);
}

/* The new terms keep runs bitwise identical for 1 and 2 threads, with walls and gravity. */
static void test_loops_modules_threads_bitwise(void **s)
{
	(void)s;
	void (*tweaks[])(struct config *) = { tweak_all, tweak_xsph };
	for (int dim = 2; dim <= 3; dim++)
		for (int t = 0; t < 2; t++) {
			struct config c;
			make_config(&c, dim, 1, CONFIG_LOOP_TWO_PASS);
			c.kernel = CONFIG_KERNEL_WENDLAND_C2;
			c.diffusion_delta = 0.1;
			c.shifting_threshold = 0.95;
			tweaks[t](&c);
			struct run *a = run_steps_config(&c, 1, 30);
			struct run *b = run_steps_config(&c, 2, 30);
			assert_int_equal(a->stats.threads_max, 1);
			assert_int_equal(b->stats.threads_max, 2);
			test_assert_runs_identical(a, b);
			run_free(a);
			run_free(b);
			free(a);
			free(b);
		}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_loops_brute_force_2d),
		cmocka_unit_test(test_loops_brute_force_3d),
		cmocka_unit_test(test_loops_brute_force_modules),
		cmocka_unit_test(test_loops_brute_force_periodic),
		cmocka_unit_test(test_loops_artificial_viscosity_separating),
		cmocka_unit_test(test_loops_disabled_viscosity_not_computed),
		cmocka_unit_test(test_loops_far_walls_skipped),
		cmocka_unit_test(test_loops_fused_fields_only_when_fused),
		cmocka_unit_test(test_loops_pressure_gradient_consistency),
		cmocka_unit_test(test_loops_corrected_gradient_linear),
		cmocka_unit_test(test_loops_corrected_laplacian_quadratic),
		cmocka_unit_test(test_loops_corrected_config),
		cmocka_unit_test(test_loops_corrected_surface_forms),
		cmocka_unit_test(test_loops_transport_config),
		cmocka_unit_test(test_loops_momentum),
		cmocka_unit_test(test_loops_threads_bitwise),
		cmocka_unit_test(test_loops_wall_density),
		cmocka_unit_test(test_loops_density_uniform_mass),
		cmocka_unit_test(test_loops_verlet_lists),
		cmocka_unit_test(test_loops_fused_matches_two_pass),
		cmocka_unit_test(test_loops_no_fma_contraction),
		cmocka_unit_test(test_loops_continuity_rate),
		cmocka_unit_test(test_loops_continuity_advance),
		cmocka_unit_test(test_loops_density_diffusion),
		cmocka_unit_test(test_loops_xsph),
		cmocka_unit_test(test_loops_shifting),
		cmocka_unit_test(test_loops_shifting_repulsion),
		cmocka_unit_test(test_loops_transport_lattice),
		cmocka_unit_test(test_loops_modules_off_cost_nothing),
		cmocka_unit_test(test_loops_modules_threads_bitwise),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
