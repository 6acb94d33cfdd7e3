/* test_scene.c: the lattice filling of blocks (src/scene.c) against independent references:
 * analytic volumes, counts built from a shape's own structure, and a brute-force test of every
 * lattice point of the domain with another formula for the same shape. */
#include "test_util.h"

#include <math.h>

#include "scene.h"

static const double pi = 3.14159265358979323846;

/* A 3D domain [0, 2]^3 at spacing dx with one fluid cylinder. */
static struct config *cylinder_config(double dx, const double axis[3], double radius, double length)
{
	struct config *c = calloc(1, sizeof *c);
	assert_non_null(c);
	struct config_block *b = test_config_defaults(c, 3);
	for (int d = 0; d < 3; d++) {
		c->domain_min[d] = 0.0;
		c->domain_max[d] = 2.0;
		b->center[d] = 1.0;
		b->axis[d] = axis[d];
	}
	c->spacing = dx;
	b->shape = CONFIG_SHAPE_CYLINDER;
	b->radius = radius;
	b->length = length;
	return c;
}

/* Particle counts of cylinders of three orientations within 1 % of volume / dx^3 at 30
 * lattice spacings of radius (measured: 0.02 % to 0.29 %), and the bounding box holds them. */
static void test_scene_cylinder_volume(void **state)
{
	(void)state;
	static const double axes[][3] = { { 0, 0, 1 }, { 1, 1, 1 }, { 0.3, -0.5, 0.8 } };
	const double dx = 0.01, r = 0.3, len = 0.8;
	for (size_t a = 0; a < sizeof axes / sizeof axes[0]; a++) {
		struct config *c = cylinder_config(dx, axes[a], r, len);
		size_t nf = 0, ns = 0;
		const size_t n = scene_count(c, &nf, &ns);
		const double v = pi * r * r * len / (dx * dx * dx);
		assert_int_equal(nf, n);
		assert_int_equal(ns, 0);
		assert_true(fabs((double)n - v) < 0.01 * v);

		struct particles p;
		scene_create(c, &p);
		double lo[3], hi[3];
		scene_block_bounds(&c->blocks[0], 3, lo, hi);
		for (size_t i = 0; i < p.n; i++)
			for (int d = 0; d < 3; d++)
				assert_true(p.x[d][i] >= lo[d] && p.x[d][i] <= hi[d]);
		particles_free(&p);
		free(c);
	}
}

/* An axis along z: the count is exactly the lattice points of the disc times the lattice
 * planes within the length (neither boundary meets a lattice point here). */
static void test_scene_cylinder_exact_along_z(void **state)
{
	(void)state;
	const double dx = 0.01, r = 0.3, len = 0.8;
	struct config *c = cylinder_config(dx, (const double[]){ 0, 0, 2.5 }, r, len);
	size_t disc = 0, planes = 0;
	for (int i = 0; i < 200; i++)
		for (int j = 0; j < 200; j++) {
			const double x = (i + 0.5) * dx - 1.0, y = (j + 0.5) * dx - 1.0;
			disc += x * x + y * y <= r * r;
		}
	for (int k = 0; k < 200; k++)
		planes += fabs((k + 0.5) * dx - 1.0) <= 0.5 * len;
	assert_int_equal(planes, 80);
	assert_int_equal(scene_count(c, NULL, NULL), disc * planes);
	free(c);
}

/* Every lattice point of the domain, tested with the distance to the axis line as the cross
 * product |e x a| / |a| and the position along it as e.a / |a| (the code projects on the unit
 * axis and subtracts): the same points, up to points within rounding of the surface. */
static void test_scene_cylinder_brute_force(void **state)
{
	(void)state;
	const double dx = 0.02, r = 0.35, len = 0.9, a[3] = { 0.3, -0.5, 0.8 };
	struct config *c = cylinder_config(dx, a, r, len);
	const double na = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
	size_t n = 0;
	for (int i = 0; i < 100; i++)
		for (int j = 0; j < 100; j++)
			for (int k = 0; k < 100; k++) {
				const double e[3] = { (i + 0.5) * dx - 1.0, (j + 0.5) * dx - 1.0,
						      (k + 0.5) * dx - 1.0 };
				const double cx = e[1] * a[2] - e[2] * a[1];
				const double cy = e[2] * a[0] - e[0] * a[2];
				const double cz = e[0] * a[1] - e[1] * a[0];
				const double dist = sqrt(cx * cx + cy * cy + cz * cz) / na;
				const double t = (e[0] * a[0] + e[1] * a[1] + e[2] * a[2]) / na;
				n += dist <= r && fabs(t) <= 0.5 * len;
			}
	const size_t got = scene_count(c, NULL, NULL);
	assert_true(n > 40000);
	assert_true(got + 2 >= n && n + 2 >= got);
	free(c);
}

/* A cylinder and a box overlapping: the box (first) keeps the shared lattice points. */
static void test_scene_cylinder_first_block_wins(void **state)
{
	(void)state;
	struct config *c = cylinder_config(0.02, (const double[]){ 1, 0, 0 }, 0.3, 1.0);
	const size_t alone = scene_count(c, NULL, NULL);
	c->blocks[1] = c->blocks[0];
	c->blocks[0].shape = CONFIG_SHAPE_BOX;
	c->blocks[0].kind = CONFIG_BLOCK_SOLID;
	for (int d = 0; d < 3; d++) {
		c->blocks[0].min[d] = 0.0;
		c->blocks[0].max[d] = d == 0 ? 1.0 : 2.0; /* the lower half along the axis */
	}
	c->n_blocks = 2;
	size_t nf = 0, ns = 0;
	scene_count(c, &nf, &ns);
	assert_int_equal(ns, 100 * 100 * 50);
	assert_int_equal(2 * nf, alone); /* the half of the cylinder above x = 1 */
	free(c);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_scene_cylinder_volume),
		cmocka_unit_test(test_scene_cylinder_exact_along_z),
		cmocka_unit_test(test_scene_cylinder_brute_force),
		cmocka_unit_test(test_scene_cylinder_first_block_wins),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
