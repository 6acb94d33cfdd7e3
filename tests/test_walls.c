/* test_walls.c: the Adami wall pass (src/walls.c) against an O(N^2) brute force of eq. 27,
 * the hydrostatic pressure it extrapolates into a floor, its absence with the dynamic model,
 * the fused-loop config error, and bitwise determinism across thread counts; the no-slip
 * velocity (eqs. 22-23) against a brute force, its mirror of a uniform flow along a wall, its
 * absence when off, its config errors, and bitwise determinism with it on. */
#include "test_util.h"

#include <math.h>
#include <omp.h>

#include "log.h"
#include "run.h"
#include "walls.h"

#define H_LEVEL 0.5 /* m, the free surface of the test water */
#define G 9.81

/* Water of depth H_LEVEL over a floor 3 spacings thick, across the whole width; the last axis
 * is vertical. `periodic` makes the horizontal axes periodic (no side edges). */
static void make_config_dx(struct config *c, int dim, int kernel, int periodic,
			   enum config_wall_model model, double dx)
{
	test_config_defaults(c, dim);
	c->spacing = dx;
	const double t = 3.0 * c->spacing;
	for (int d = 0; d < dim; d++) {
		c->domain_min[d] = d == dim - 1 ? -t : 0.0;
		c->domain_max[d] = 1.0; /* periodic axes need 3 cells: 1 m >= 3 h */
	}
	c->periodic = periodic ? (dim == 3 ? 3 : 1) : 0;
	c->kernel = (enum config_kernel)kernel;
	c->gravity[dim - 1] = -G;
	c->wall_model = model;
	c->n_blocks = 2;
	for (int i = 0; i < 2; i++) {
		struct config_block *b = &c->blocks[i];
		b->kind = i ? CONFIG_BLOCK_SOLID : CONFIG_BLOCK_FLUID;
		b->shape = CONFIG_SHAPE_BOX;
		for (int d = 0; d < dim; d++) {
			b->min[d] = c->domain_min[d];
			b->max[d] = c->domain_max[d];
		}
		b->min[dim - 1] = i ? -t : 0.0;
		b->max[dim - 1] = i ? 0.0 : H_LEVEL;
	}
}

static void make_config(struct config *c, int dim, int kernel, int periodic,
			enum config_wall_model model)
{
	make_config_dx(c, dim, kernel, periodic, model, dim == 3 ? 0.1 : 0.05);
}

static double urand(void)
{
	return (double)rand() / ((double)RAND_MAX + 1.0);
}

/* The fluid's hydrostatic field p = rho0 g (H - y) (times 1 + noise), rho = EOS^-1(p). */
static void set_hydrostatic(struct run *r, double noise)
{
	struct particles *P = &r->parts;
	const int v = P->dim - 1;
	for (size_t i = 0; i < P->n_active; i++) {
		if (P->kind[i] != PARTICLES_FLUID)
			continue;
		const double depth = H_LEVEL - P->x[v][i];
		P->p[i] = 1000.0 * G * depth * (1.0 + noise * (urand() - 0.5));
		P->rho[i] = eos_density(&r->k.eos, P->p[i]);
	}
}

/* Eq. 27 straight from the formula, over every fluid particle (minimum image across periodic
 * axes), for solid particle w; and eqs. 22-23, v_w = 2 v_wall - sum_f v_f W / sum_f W, into
 * vw (v_wall where no fluid is in reach). */
static void brute_wall(const struct run *r, size_t w, double *p, double *rho, double vw[3])
{
	const struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	double sw = 0.0, spw = 0.0, srw[3] = { 0, 0, 0 }, svw[3] = { 0, 0, 0 };
	for (size_t f = 0; f < P->n_active; f++) {
		if (P->kind[f] != PARTICLES_FLUID)
			continue;
		double dv[3] = { 0, 0, 0 }, r2 = 0.0;
		for (int d = 0; d < P->dim; d++) {
			dv[d] = P->x[d][w] - P->x[d][f];
			if (r->cfg.periodic & (1 << d)) {
				const double len = r->cfg.domain_max[d] - r->cfg.domain_min[d];
				if (dv[d] > 0.5 * len)
					dv[d] -= len;
				else if (dv[d] < -0.5 * len)
					dv[d] += len;
			}
			r2 += dv[d] * dv[d];
		}
		if (r2 >= K->h2)
			continue;
		const double W = kernel_w(K, K->type, r2);
		sw += W;
		spw += P->p[f] * W;
		for (int d = 0; d < P->dim; d++) {
			srw[d] += P->rho[f] * dv[d] * W;
			svw[d] += P->v[d][f] * W;
		}
	}
	for (int d = 0; d < P->dim; d++)
		vw[d] = sw > 0.0 ? 2.0 * P->v[d][w] - svw[d] / sw : P->v[d][w];
	if (sw == 0.0) {
		*p = 0.0;
		*rho = 1000.0;
		return;
	}
	double gr = 0.0;
	for (int d = 0; d < P->dim; d++)
		gr += r->k.g[d] * srw[d];
	*p = fmax((spw + gr) / sw, 0.0);
	*rho = eos_density(&r->k.eos, *p);
}

/* The pass against the brute force: 2D and 3D, every kernel family, with and without
 * periodic axes, on a fluid displaced randomly so that no lattice symmetry hides an error. */
static void test_walls_brute_force(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++)
		for (int kernel = 0; kernel < 4; kernel++)
			for (int periodic = 0; periodic <= 1; periodic++) {
				struct config c;
				make_config(&c, dim, kernel, periodic, CONFIG_WALL_ADAMI);
				struct run *r = calloc(1, sizeof *r);
				run_init(r, &c, 2);
				struct particles *P = &r->parts;
				srand(7u + (unsigned)kernel);
				for (size_t i = 0; i < P->n; i++)
					if (P->kind[i] == PARTICLES_FLUID)
						for (int d = 0; d < dim; d++)
							P->x[d][i] +=
								0.3 * c.spacing * (urand() - 0.5);
				cells_build(&r->cells, P);
				set_hydrostatic(r, 0.2);
				walls_pressure(r);
				double worst = 0.0;
				size_t wet = 0;
				for (size_t w = 0; w < P->n_active; w++) {
					if (P->kind[w] == PARTICLES_FLUID)
						continue;
					double p, rho, vw[3];
					brute_wall(r, w, &p, &rho, vw);
					assert_true(fabs(P->p[w] - p) <= 1e-9 * (1.0 + fabs(p)));
					assert_true(fabs(P->rho[w] - rho) <= 1e-12 * rho);
					worst = fmax(worst, fabs(P->p[w] - p));
					wet += p > 0.0;
				}
				assert_true(wet > 10);
				if (kernel == 0 && periodic)
					printf("    %dD: %zu wall particles with fluid pressure, "
					       "max "
					       "|p - brute force| = %.3g Pa\n",
					       dim, wet, worst);
				run_free(r);
				free(r);
			}
}

/* Water at rest carrying the exact hydrostatic pressure: the extrapolated wall pressure is
 * the hydrostatic value at the wall particle's own depth (eq. 27 is exact for a linear p
 * when rho_f = rho0; here rho_f = EOS^-1(p_f), a 0.3 % departure at the floor). */
static void test_walls_hydrostatic(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++)
		for (int kernel = 0; kernel < 4; kernel++) {
			struct config c;
			make_config(&c, dim, kernel, 1, CONFIG_WALL_ADAMI);
			struct run *r = calloc(1, sizeof *r);
			run_init(r, &c, 1);
			set_hydrostatic(r, 0.0);
			walls_pressure(r);
			const struct particles *P = &r->parts;
			double worst = 0.0;
			size_t n = 0;
			for (size_t w = 0; w < P->n_active; w++) {
				if (P->kind[w] == PARTICLES_FLUID || P->p[w] == 0.0)
					continue;
				const double want = 1000.0 * G * (H_LEVEL - P->x[dim - 1][w]);
				worst = fmax(worst, fabs(P->p[w] / want - 1.0));
				n++;
			}
			printf("    %dD kernel %d: %zu wall particles, max |p_w / rho0 g (H - y_w) "
			       "- "
			       "1| = %.4f\n",
			       dim, kernel, n, worst);
			assert_true(n > 10);
			assert_true(worst < 0.02);
			run_free(r);
			free(r);
		}
}

/* With the dynamic model no wall pass runs; with adami one per force evaluation (and one in
 * run_init). */
static void test_walls_off_not_run(void **s)
{
	(void)s;
	for (int model = 0; model <= 1; model++) {
		struct config c;
		make_config(&c, 2, 0, 1, (enum config_wall_model)model);
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &c, 1);
		for (int i = 0; i < 3; i++)
			run_forces(r);
		assert_int_equal(r->stats.wall_passes, model ? 4 : 0);
		assert_int_equal(r->stats.density_passes, 4);
		run_free(r);
		free(r);
	}
}

/* adami with the fused loop is a config error naming the key. */
static void test_walls_fused_rejected(void **s)
{
	(void)s;
	struct config cfg;
	const struct config_override ok[] = { { "physics.wall.model=adami" } };
	assert_int_equal(config_load(&cfg, "tests/data/tiny_dam_2d.yaml", ok, 1), 0);
	assert_int_equal(cfg.wall_model, CONFIG_WALL_ADAMI);
	const struct config_override bad[] = { { "physics.wall.model=adami" },
					       { "solver.loop=fused" } };
	assert_int_equal(config_load(&cfg, "tests/data/tiny_dam_2d.yaml", bad, 2), 1);
	const struct config_override typo[] = { { "physics.wall.model=adam" } };
	assert_int_equal(config_load(&cfg, "tests/data/tiny_dam_2d.yaml", typo, 1), 1);
}

/* A collapsing column with adami walls: bitwise identical with 1 and 2 threads (fine enough
 * that the passes run in parallel: more than SPH_OMP_MIN_ITEMS / 8 particles). */
static struct run *run_steps(int dim, int threads, int steps, int noslip)
{
	struct config c;
	make_config_dx(&c, dim, 0, 0, CONFIG_WALL_ADAMI, dim == 3 ? 0.05 : 0.02);
	c.blocks[0].max[0] = 0.5; /* a column in the left half: it flows */
	c.wall_no_slip = noslip;
	omp_set_num_threads(threads);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, threads);
	for (int i = 0; i < steps; i++) {
		run_forces(r);
		run_choose_dt(r, 1e9);
		run_integrate(r);
	}
	run_forces(r);
	assert_true(r->parts.n_active > SPH_OMP_MIN_ITEMS / 8);
	return r;
}

static void test_walls_threads_bitwise(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++)
		for (int noslip = 0; noslip <= 1; noslip++) {
			struct run *a = run_steps(dim, 1, 30, noslip),
				   *b = run_steps(dim, 2, 30, noslip);
			/* every field, the no-slip velocities included */
			assert_true(!noslip || a->parts.v_noslip[0]);
			test_assert_runs_identical(a, b);
			assert_int_equal(b->stats.threads_max, 2);
			run_free(a);
			run_free(b);
			free(a);
			free(b);
		}
}

static double urand_sym(void)
{
	return urand() - 0.5;
}

/* Eqs. 22-23 against the brute force: 2D and 3D, every kernel, periodic or not, cells and
 * (without periodic axes) Verlet lists, on displaced fluid with random velocities over walls
 * with random prescribed velocities (the 2 v_wall term); every fluid particle's viscous
 * velocity is its own velocity, bit for bit. */
static void test_walls_noslip_brute_force(void **s)
{
	(void)s;
	double worst = 0.0;
	for (int dim = 2; dim <= 3; dim++)
		for (int kernel = 0; kernel < 4; kernel++)
			for (int variant = 0; variant < 3; variant++) {
				const int periodic = variant == 1, lists = variant == 2;
				struct config c;
				make_config(&c, dim, kernel, periodic, CONFIG_WALL_ADAMI);
				c.wall_no_slip = 1;
				c.verlet_skin = lists ? 0.3 : 0.0;
				struct run *r = calloc(1, sizeof *r);
				run_init(r, &c, 2);
				assert_int_equal(r->verlet.on, lists);
				struct particles *P = &r->parts;
				srand(11u + (unsigned)(kernel + 4 * variant));
				for (size_t i = 0; i < P->n; i++)
					for (int d = 0; d < dim; d++) {
						if (P->kind[i] == PARTICLES_FLUID)
							P->x[d][i] += 0.3 * c.spacing * urand_sym();
						P->v[d][i] = urand_sym();
					}
				/* the cell sort (and with lists their check), density, the wall
				 * pass, forces */
				run_forces(r);
				size_t wet = 0;
				for (size_t w = 0; w < P->n_active; w++) {
					if (P->kind[w] == PARTICLES_FLUID) {
						for (int d = 0; d < dim; d++)
							assert_true(P->v_noslip[d][w] ==
								    P->v[d][w]);
						continue;
					}
					double p, rho, vw[3];
					brute_wall(r, w, &p, &rho, vw);
					for (int d = 0; d < dim; d++) {
						const double e = fabs(P->v_noslip[d][w] - vw[d]);
						if (!(e <= 1e-12))
							fail_msg("%dD kernel %d variant %d: wall "
								 "particle %zu v_w[%d] = %.17g, "
								 "brute force %.17g",
								 dim, kernel, variant, w, d,
								 P->v_noslip[d][w], vw[d]);
						worst = fmax(worst, e);
					}
					wet += p > 0.0;
				}
				assert_true(wet > 10);
				run_free(r);
				free(r);
			}
	printf("    no-slip velocity: max |v_w - brute force| = %.3g m/s (|v| < 1.5 m/s)\n", worst);
}

/* A fluid at rest in a lattice moving uniformly at U along a wall at rest: every wall
 * particle with fluid in reach takes -U (the mirror, eq. 23), the others 0 (their own
 * velocity); the normal component stays 0. */
static void test_walls_noslip_mirror(void **s)
{
	(void)s;
	const double U = 0.37;
	for (int dim = 2; dim <= 3; dim++)
		for (int kernel = 0; kernel < 4; kernel++) {
			struct config c;
			make_config(&c, dim, kernel, 1, CONFIG_WALL_ADAMI);
			c.wall_no_slip = 1;
			struct run *r = calloc(1, sizeof *r);
			run_init(r, &c, 1);
			struct particles *P = &r->parts;
			for (size_t i = 0; i < P->n; i++)
				if (P->kind[i] == PARTICLES_FLUID)
					P->v[0][i] = U;
			walls_pressure(r);
			size_t wet = 0, dry = 0;
			for (size_t w = 0; w < P->n_active; w++) {
				if (P->kind[w] == PARTICLES_FLUID)
					continue;
				double p, rho, vw[3];
				brute_wall(r, w, &p, &rho, vw);
				const int near =
					P->x[dim - 1][w] > -2.0 * c.spacing; /* h = 2.5 dx */
				if (near) {
					assert_true(fabs(P->v_noslip[0][w] + U) <= 1e-14 * U);
					wet++;
				} else if (vw[0] == 0.0) {
					assert_true(P->v_noslip[0][w] == 0.0);
					dry++;
				}
				for (int d = 1; d < dim; d++)
					assert_true(P->v_noslip[d][w] == 0.0);
			}
			assert_true(wet > 10);
			assert_true(dry > 0);
			run_free(r);
			free(r);
		}
}

/* Off (the default, or the dynamic model): nothing allocated, no velocity sum run; on: the
 * sums run in every wall pass. The key needs adami walls and a Laplacian viscosity. */
static void test_walls_noslip_off_and_config(void **s)
{
	(void)s;
	for (int on = 0; on <= 1; on++) {
		struct config c;
		make_config(&c, 2, 1, 1, CONFIG_WALL_ADAMI);
		c.wall_no_slip = on;
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &c, 1);
		run_forces(r);
		assert_int_equal(r->parts.v_noslip[0] != NULL, on);
		assert_int_equal(r->k.noslip, on);
		assert_int_equal(r->stats.term_lanes[LOOPS_TERM_NOSLIP] > 0, on);
		assert_int_equal(r->stats.term_lanes[LOOPS_TERM_ADAMI] > 0, 1);
		run_free(r);
		free(r);
	}
	struct config cfg;
	const char *scene = "tests/data/tiny_dam_2d.yaml";
	const struct config_override ok[] = { { "physics.wall.model=adami" },
					      { "physics.wall.no_slip=true" } };
	assert_int_equal(config_load(&cfg, scene, ok, 2), 0);
	assert_int_equal(cfg.wall_no_slip, 1);
	const struct config_override morris[] = { { "physics.wall.model=adami" },
						  { "physics.wall.no_slip=true" },
						  { "physics.viscosity.type=morris" } };
	assert_int_equal(config_load(&cfg, scene, morris, 3), 0);
	const struct config_override dynamic[] = { { "physics.wall.no_slip=true" } };
	assert_int_equal(config_load(&cfg, scene, dynamic, 1), 1);
	const struct config_override art[] = { { "physics.wall.model=adami" },
					       { "physics.wall.no_slip=true" },
					       { "physics.viscosity.type=artificial" } };
	assert_int_equal(config_load(&cfg, scene, art, 3), 1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_walls_brute_force),
		cmocka_unit_test(test_walls_hydrostatic),
		cmocka_unit_test(test_walls_off_not_run),
		cmocka_unit_test(test_walls_fused_rejected),
		cmocka_unit_test(test_walls_threads_bitwise),
		cmocka_unit_test(test_walls_noslip_brute_force),
		cmocka_unit_test(test_walls_noslip_mirror),
		cmocka_unit_test(test_walls_noslip_off_and_config),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
