/* test_scene.c: the lattice filling of blocks (src/scene.c) against independent references:
 * analytic volumes and areas, counts built from a shape's own structure (boxes for polygons
 * made of them), and a brute-force test of every lattice point of the domain with another
 * formula for the same shape. */
#include "test_util.h"

#include <math.h>

#include "log.h"
#include "output.h"
#include "run.h"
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
		scene_block_bounds(&c->blocks[0], NULL, 3, lo, hi);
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

/* A 2D domain [0, 2]^2 at spacing dx with one fluid block of `shape`. */
static struct config *config_2d(double dx, enum config_shape shape)
{
	struct config *c = calloc(1, sizeof *c);
	assert_non_null(c);
	struct config_block *b = test_config_defaults(c, 2);
	c->domain_max[0] = c->domain_max[1] = 2.0;
	c->spacing = dx;
	b->shape = shape;
	return c;
}

static void set_polygon(struct config_block *b, int n, const double (*xy)[2])
{
	b->shape = CONFIG_SHAPE_POLYGON;
	b->polygon.n = n;
	memcpy(b->polygon.xy, xy, (size_t)n * sizeof xy[0]);
}

/* Both configs give the same particles at the same positions, bit for bit. */
static void assert_same_scene(const struct config *a, const struct config *b)
{
	struct particles p, q;
	scene_create(a, &p);
	scene_create(b, &q);
	assert_int_equal(p.n, q.n);
	assert_true(p.n > 0);
	for (int d = 0; d < 2; d++)
		assert_memory_equal(p.x[d], q.x[d], p.n * sizeof p.x[d][0]);
	particles_free(&p);
	particles_free(&q);
}

/* A rectangle given as a polygon (either orientation) is the box: the same lattice points,
 * those on a lower or left edge included and those on an upper or right edge not, also when
 * the edges run through lattice points (0.21 = (10 + 1/2) 0.02). */
static void test_scene_polygon_rectangle_is_box(void **state)
{
	(void)state;
	static const double r[][4] = {
		{ 0.21, 0.21, 1.01, 0.61 }, /* every edge through lattice points */
		{ 0.2, 0.2, 1.0, 0.6 },     /* every edge between them */
		{ 0.137, 0.5, 1.9031, 0.73 },
	};
	for (size_t k = 0; k < sizeof r / sizeof r[0]; k++)
		for (int ccw = 0; ccw < 2; ccw++) {
			struct config *box = config_2d(0.02, CONFIG_SHAPE_BOX);
			box->blocks[0].min[0] = r[k][0];
			box->blocks[0].min[1] = r[k][1];
			box->blocks[0].max[0] = r[k][2];
			box->blocks[0].max[1] = r[k][3];
			struct config *poly = config_2d(0.02, CONFIG_SHAPE_POLYGON);
			const double xy[4][2] = {
				{ r[k][0], r[k][1] },
				{ ccw ? r[k][2] : r[k][0], ccw ? r[k][1] : r[k][3] },
				{ r[k][2], r[k][3] },
				{ ccw ? r[k][0] : r[k][2], ccw ? r[k][3] : r[k][1] }
			};
			set_polygon(&poly->blocks[0], 4, xy);
			assert_same_scene(box, poly);
			free(box);
			free(poly);
		}
}

/* A non-convex L, with edges through lattice points, is exactly the two boxes it is made of. */
static void test_scene_polygon_l_shape_is_two_boxes(void **state)
{
	(void)state;
	struct config *boxes = config_2d(0.02, CONFIG_SHAPE_BOX);
	boxes->n_blocks = 2;
	boxes->blocks[1] = boxes->blocks[0];
	const double b0[4] = { 0.21, 0.21, 1.21, 0.61 }, b1[4] = { 0.21, 0.61, 0.61, 1.41 };
	for (int d = 0; d < 2; d++) {
		boxes->blocks[0].min[d] = b0[d];
		boxes->blocks[0].max[d] = b0[d + 2];
		boxes->blocks[1].min[d] = b1[d];
		boxes->blocks[1].max[d] = b1[d + 2];
	}
	struct config *poly = config_2d(0.02, CONFIG_SHAPE_POLYGON);
	const double xy[6][2] = { { 0.21, 0.21 }, { 1.21, 0.21 }, { 1.21, 0.61 },
				  { 0.61, 0.61 }, { 0.61, 1.41 }, { 0.21, 1.41 } };
	set_polygon(&poly->blocks[0], 6, xy);
	/* (the boxes list their points box by box): as many points, each in one of the boxes */
	const size_t nb = scene_count(boxes, NULL, NULL);
	assert_int_equal(nb, 50 * 20 + 20 * 40);
	struct particles p;
	scene_create(poly, &p);
	assert_int_equal(p.n, nb);
	for (size_t i = 0; i < p.n; i++) {
		const double q[3] = { p.x[0][i], p.x[1][i], 0.0 };
		assert_true(scene_block_contains(&boxes->blocks[0], NULL, 2, q) ||
			    scene_block_contains(&boxes->blocks[1], NULL, 2, q));
	}
	particles_free(&p);
	free(boxes);
	free(poly);
}

/* A triangle with vertices off the lattice against a brute-force test of every lattice point
 * of the domain by the signs of three cross products (the same points, up to points within
 * rounding of an edge). */
static void test_scene_polygon_triangle_brute_force(void **state)
{
	(void)state;
	const double dx = 0.01,
		     t[3][2] = { { 0.1234, 0.2345 }, { 1.8765, 0.4321 }, { 0.7777, 1.9111 } };
	struct config *c = config_2d(dx, CONFIG_SHAPE_POLYGON);
	set_polygon(&c->blocks[0], 3, t);
	size_t n = 0;
	for (int i = 0; i < 200; i++)
		for (int j = 0; j < 200; j++) {
			const double x = (i + 0.5) * dx, y = (j + 0.5) * dx;
			int pos = 0, neg = 0;
			for (int k = 0; k < 3; k++) {
				const double *a = t[k], *b = t[(k + 1) % 3];
				const double o =
					(b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
				pos += o > 0;
				neg += o < 0;
			}
			n += pos == 3 || neg == 3;
		}
	const size_t got = scene_count(c, NULL, NULL);
	assert_true(n > 10000);
	assert_true(got + 2 >= n && n + 2 >= got);
	free(c);
}

/* A non-convex star of 16 corners: particles x dx^2 within 1 % of its (shoelace) area. */
static void test_scene_polygon_star_area(void **state)
{
	(void)state;
	double xy[16][2], area2 = 0.0;
	for (int k = 0; k < 16; k++) {
		const double r = k % 2 ? 0.35 : 0.8, a = 2.0 * pi * k / 16.0 + 0.1;
		xy[k][0] = 1.0 + r * cos(a);
		xy[k][1] = 1.0 + r * sin(a);
	}
	for (int k = 0; k < 16; k++)
		area2 += xy[k][0] * xy[(k + 1) % 16][1] - xy[(k + 1) % 16][0] * xy[k][1];
	const double dx = 0.005;
	struct config *c = config_2d(dx, CONFIG_SHAPE_POLYGON);
	set_polygon(&c->blocks[0], 16, (const double(*)[2])xy);
	const double want = 0.5 * fabs(area2) / (dx * dx);
	const double got = (double)scene_count(c, NULL, NULL);
	assert_true(fabs(got - want) < 0.01 * want);
	free(c);
}

/* ---- shell, subtract, void ---- */

/* A 2D or 3D config [0, 1]^dim at spacing dx with one block (blocks[0], returned). */
static struct config_block *unit_config(struct config *c, int dim, double dx)
{
	struct config_block *b = test_config_defaults(c, dim);
	for (int d = 0; d < dim; d++)
		c->domain_max[d] = b->max[d] = 1.0;
	c->spacing = dx;
	return b;
}

/* A box shell of N layers is exactly the box less the box N spacings inside it; a polygon
 * rectangle's shell is the same points, in the same order. */
static void test_scene_shell_box_exact(void **state)
{
	(void)state;
	for (int dim = 2; dim <= 3; dim++) {
		struct config c;
		struct config_block *b = unit_config(&c, dim, 0.1);
		b->kind = CONFIG_BLOCK_SOLID;
		b->shell = 3;
		size_t nf, ns;
		const size_t want = dim == 2 ? 100 - 16 : 1000 - 64;
		assert_int_equal(scene_count(&c, &nf, &ns), want);
		assert_int_equal(ns, want);
		if (dim == 3)
			continue;
		struct particles p, q;
		scene_create(&c, &p);
		b->shape = CONFIG_SHAPE_POLYGON;
		b->polygon =
			(struct config_polygon){ 4, { { 0, 0 }, { 1, 0 }, { 1, 1 }, { 0, 1 } } };
		scene_create(&c, &q);
		assert_int_equal(p.n, q.n);
		for (int d = 0; d < 2; d++)
			assert_memory_equal(p.x[d], q.x[d], p.n * sizeof(double));
		particles_free(&p);
		particles_free(&q);
	}
}

/* A spherical shell of 5 layers: within 1 % of its volume / dx^3 at 50 spacings of radius. */
static void test_scene_shell_sphere_volume(void **state)
{
	(void)state;
	struct config c;
	struct config_block *b = unit_config(&c, 3, 0.01);
	b->shape = CONFIG_SHAPE_SPHERE;
	b->center[0] = b->center[1] = b->center[2] = 0.5;
	b->radius = 0.5;
	b->shell = 5;
	const double r0 = 0.5, r1 = 0.5 - 5 * 0.01;
	const double v = 4.0 / 3.0 * pi * (r0 * r0 * r0 - r1 * r1 * r1) / 1e-6;
	const size_t n = scene_count(&c, NULL, NULL);
	printf("    spherical shell: %zu particles, volume / dx^3 %.0f\n", n, v);
	assert_true(fabs((double)n - v) < 0.01 * v);
}

/* subtract: a box less a void disc, wherever the disc is listed; the void block makes no
 * particles; a void block first cuts the blocks after it, one after them cuts nothing. */
static void test_scene_subtract_and_void(void **state)
{
	(void)state;
	struct config c;
	struct config_block *box = unit_config(&c, 2, 0.02);
	snprintf(box->name, sizeof box->name, "water");
	box->subtract.n = 1;
	snprintf(box->subtract.name[0], sizeof box->subtract.name[0], "hole");
	c.n_blocks = 2;
	struct config_block *hole = &c.blocks[1];
	memset(hole, 0, sizeof *hole);
	snprintf(hole->name, sizeof hole->name, "hole");
	hole->kind = CONFIG_BLOCK_VOID;
	hole->shape = CONFIG_SHAPE_SPHERE;
	hole->center[0] = 0.4;
	hole->center[1] = 0.6;
	hole->radius = 0.2;
	/* the reference: every lattice point of the unit square outside the disc */
	size_t want = 0;
	for (int i = 0; i < 50; i++)
		for (int j = 0; j < 50; j++) {
			const double x = (i + 0.5) * 0.02 - 0.4, y = (j + 0.5) * 0.02 - 0.6;
			want += x * x + y * y > 0.04;
		}
	size_t nf, ns;
	assert_int_equal(scene_count(&c, &nf, &ns), want);
	assert_true(nf == want && ns == 0);
	struct particles p;
	scene_create(&c, &p);
	for (size_t i = 0; i < p.n; i++)
		assert_true(hypot(p.x[0][i] - 0.4, p.x[1][i] - 0.6) > 0.2);
	particles_free(&p);
	/* the void block first, no subtract: the same points */
	struct config d = c;
	d.blocks[0] = c.blocks[1];
	d.blocks[1] = c.blocks[0];
	d.blocks[1].subtract.n = 0;
	assert_int_equal(scene_count(&d, NULL, NULL), want);
	/* the void block after the box, no subtract: it cuts nothing */
	c.blocks[0].subtract.n = 0;
	assert_int_equal(scene_count(&c, NULL, NULL), 2500);
}

/* ---- blocks of shape file (src/scene_file.c) ---- */

/* A 2D config [0, 1]^2 at dx 0.05 whose block 0 is a fluid file block of `path`. */
static struct config *file_config(const char *path)
{
	struct config *c = calloc(1, sizeof *c);
	assert_non_null(c);
	struct config_block *b = test_config_defaults(c, 2);
	c->domain_max[0] = c->domain_max[1] = 1.0;
	c->spacing = 0.05;
	b->shape = CONFIG_SHAPE_FILE;
	snprintf(b->path, sizeof b->path, "%s", path);
	return c;
}

/* CSV: each row's numbers exactly, in file order, before the next block's lattice points
 * (which a file block does not claim); the mass of a lattice particle; without velocity
 * columns the block's velocity. */
static void test_scene_file_csv(void **state)
{
	(void)state;
	char *dir = test_tmpdir("scene-file");
	char path[512];
	snprintf(path, sizeof path, "%.400s/water.csv", dir);
	test_write_file(path, "# a comment, then the header\n"
			      "rho , x,y, vy,vx\n"
			      "1000.5, 0.1, 0.2, -1, 0.25\n"
			      "\n"
			      "999.25,0.3,0.125,0,1e-3\n"
			      "1001,0.7,0.9,2.5,-0.5\n");
	struct config *c = file_config(path);
	c->n_blocks = 2;
	c->blocks[1].kind = CONFIG_BLOCK_FLUID;
	c->blocks[1].shape = CONFIG_SHAPE_BOX;
	c->blocks[1].max[0] = c->blocks[1].max[1] = 0.5; /* 10 x 10 lattice points */
	struct particles p;
	scene_create(c, &p);
	assert_int_equal(p.n, 3 + 100);
	const double want[3][5] = { { 0.1, 0.2, 0.25, -1, 1000.5 },
				    { 0.3, 0.125, 1e-3, 0, 999.25 },
				    { 0.7, 0.9, -0.5, 2.5, 1001 } };
	for (size_t i = 0; i < 3; i++) {
		assert_true(p.x[0][i] == want[i][0] && p.x[1][i] == want[i][1]);
		assert_true(p.v[0][i] == want[i][2] && p.v[1][i] == want[i][3]);
		assert_true(p.rho[i] == want[i][4]);
		assert_true(p.m[i] == p.m[3] && p.m[i] == c->rest_density * pow(0.05, 2));
		assert_int_equal(p.id[i], (int64_t)i);
		assert_int_equal(p.kind[i], PARTICLES_FLUID);
	}
	assert_true(p.x[0][3] == 0.025 && p.x[1][3] == 0.025); /* the box's first lattice point */
	particles_free(&p);

	/* no velocity columns: the block's velocity; a solid file block: at rest */
	test_write_file(path, "x,y\n0.5,0.5\n0.55,0.5\n");
	c->n_blocks = 1;
	c->blocks[0].velocity[0] = 3.0;
	scene_create(c, &p);
	assert_int_equal(p.n, 2);
	assert_true(p.v[0][0] == 3.0 && p.v[0][1] == 3.0 && p.rho[1] == c->rest_density);
	particles_free(&p);
	c->blocks[0].kind = CONFIG_BLOCK_SOLID;
	size_t nf, ns;
	assert_int_equal(scene_count(c, &nf, &ns), 2);
	assert_true(nf == 0 && ns == 2);
	scene_create(c, &p);
	assert_true(p.v[0][0] == 0.0 && p.kind[1] == PARTICLES_SOLID);
	particles_free(&p);
	free(c);
	test_rm_rf(dir);
}

/* An sph-run snapshot: a fluid file block takes its fluid particles, in the snapshot's
 * order, with their positions, velocities and densities bit for bit. */
static void test_scene_file_snapshot(void **state)
{
	(void)state;
	char *dir = test_tmpdir("scene-snap");
	char o_dir[4200];
	snprintf(o_dir, sizeof o_dir, "output.dir=%s", dir);
	const struct config_override over[] = { { o_dir }, { "time.end=0.05" } };
	struct config *c = calloc(1, sizeof *c);
	assert_int_equal(config_load(c, "tests/data/tiny_dam_2d.yaml", over, 2), 0);
	struct run *r = calloc(1, sizeof *r);
	log_quiet = 1;
	run_init(r, c, 1);
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	run_free(r);
	free(r);
	char path[512];
	assert_true(strlen(dir) < 400);
	snprintf(path, sizeof path, "%.400s/snapshot_%04d.h5", dir, 5);
	struct output_header h;
	struct particles snap, p;
	assert_int_equal(output_snapshot_read(path, &h, &snap, NULL), 0);
	assert_true(h.time == 0.05);

	c->blocks[0].shape = CONFIG_SHAPE_FILE; /* the column, from the snapshot */
	snprintf(c->blocks[0].path, sizeof c->blocks[0].path, "%s", path);
	scene_create(c, &p);
	assert_int_equal(p.n_fluid, snap.n_fluid);
	assert_int_equal(p.n_solid, snap.n_solid); /* the walls, from their boxes again */
	for (size_t i = 0; i < snap.n_fluid; i++) {
		assert_int_equal(snap.kind[i], PARTICLES_FLUID);
		for (int d = 0; d < 2; d++)
			assert_true(p.x[d][i] == snap.x[d][i] && p.v[d][i] == snap.v[d][i]);
		assert_true(p.rho[i] == snap.rho[i] && p.m[i] == snap.m[i]);
	}
	/* a solid file block of the same snapshot: its solid particles */
	c->blocks[0].kind = CONFIG_BLOCK_SOLID;
	size_t nf, ns;
	scene_count(c, &nf, &ns);
	assert_int_equal(ns, 2 * snap.n_solid);
	particles_free(&p);
	particles_free(&snap);
	log_quiet = 0;
	free(c);
	test_rm_rf(dir);
}

/* A file that does not read: the message names the file and its line. */
static void test_scene_file_errors(void **state)
{
	(void)state;
	char *dir = test_tmpdir("scene-bad");
	char path[512], err[2048];
	snprintf(path, sizeof path, "%.400s/bad.csv", dir);
	static const char *const cases[][2] = {
		{ "x,y\n0.1,0.2\n0.3,nan\n", ":3: column y: 'nan' is not a finite number" },
		{ "x,y\n0.1,0.2\n0.3\n", ":3: 1 of the header's 2 fields" },
		{ "x,y\n0.1,0.2,0.4\n", ":2: more fields than the header's 2" },
		{ "x,y,x\n", ":1: column 'x' twice" },
		{ "y,rho\n", ":1: the header must name x, y" },
		{ "x,y,rho\n0.1,0.2,0\n", ":2: rho must be > 0" },
		{ "x,y\n", ": no particle after the header" },
		{ "x,y\n1e999,0\n", ":2: column x: '1e999' is not a finite number" },
	};
	struct config *c = file_config(path);
	for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
		test_write_file(path, cases[k][0]);
		struct scene_points pts;
		assert_int_equal(scene_file_read(&c->blocks[0], 2, &pts, err, sizeof err), -1);
		printf("    %s\n", err);
		assert_non_null(strstr(err, path));
		assert_non_null(strstr(err, cases[k][1]));
	}
	free(c);
	test_rm_rf(dir);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_scene_cylinder_volume),
		cmocka_unit_test(test_scene_cylinder_exact_along_z),
		cmocka_unit_test(test_scene_cylinder_brute_force),
		cmocka_unit_test(test_scene_cylinder_first_block_wins),
		cmocka_unit_test(test_scene_polygon_rectangle_is_box),
		cmocka_unit_test(test_scene_polygon_l_shape_is_two_boxes),
		cmocka_unit_test(test_scene_polygon_triangle_brute_force),
		cmocka_unit_test(test_scene_polygon_star_area),
		cmocka_unit_test(test_scene_shell_box_exact),
		cmocka_unit_test(test_scene_shell_sphere_volume),
		cmocka_unit_test(test_scene_subtract_and_void),
		cmocka_unit_test(test_scene_file_csv),
		cmocka_unit_test(test_scene_file_snapshot),
		cmocka_unit_test(test_scene_file_errors),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
