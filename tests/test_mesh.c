/* test_mesh.c: triangle meshes (src/mesh.c) and mesh blocks (src/scene.c) against independent
 * references: a box mesh fills exactly the lattice points of the box shape (faces whose
 * diagonals pass through lattice lines included), meshed spheres, cylinders and tori hold
 * their volume / dx^3 within 1 %, a convex mesh's inside is the intersection of its faces'
 * half-spaces, a box's distance is the analytic one; STL (binary and ASCII) and OBJ of one mesh
 * give the same particles; every malformed file is refused naming its line or byte. */
#include "test_util.h"

#include <math.h>

#include "mesh.h"
#include "scene.h"

static const double pi = 3.14159265358979323846;

/* A mesh being built: vertices and triangles (counter-clockwise seen from outside). */
struct tmesh {
	int nv, nt;
	double v[40000][3];
	int t[80000][3];
};

static int tm_vert(struct tmesh *m, double x, double y, double z)
{
	assert_true(m->nv < 40000);
	m->v[m->nv][0] = x;
	m->v[m->nv][1] = y;
	m->v[m->nv][2] = z;
	return m->nv++;
}

static void tm_tri(struct tmesh *m, int a, int b, int c)
{
	assert_true(m->nt < 80000);
	m->t[m->nt][0] = a;
	m->t[m->nt][1] = b;
	m->t[m->nt][2] = c;
	m->nt++;
}

static struct tmesh *tm_new(void)
{
	struct tmesh *m = calloc(1, sizeof *m);
	assert_non_null(m);
	return m;
}

/* The box [lo, hi] as 12 triangles, each face split along a diagonal. */
static struct tmesh *tm_box(const double lo[3], const double hi[3])
{
	struct tmesh *m = tm_new();
	for (int k = 0; k < 8; k++)
		tm_vert(m, k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]);
	static const int quads[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
					 { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
	for (int f = 0; f < 6; f++) {
		tm_tri(m, quads[f][0], quads[f][1], quads[f][2]);
		tm_tri(m, quads[f][0], quads[f][2], quads[f][3]);
	}
	return m;
}

/* A sphere: the icosahedron subdivided `level` times, its vertices on the sphere. */
static struct tmesh *tm_sphere(const double c[3], double r, int level)
{
	struct tmesh *m = tm_new();
	const double g = (1.0 + sqrt(5.0)) / 2.0;
	static const int ico[20][3] = { { 0, 11, 5 },  { 0, 5, 1 },  { 0, 1, 7 },  { 0, 7, 10 },
					{ 0, 10, 11 }, { 1, 5, 9 },  { 5, 11, 4 }, { 11, 10, 2 },
					{ 10, 7, 6 },  { 7, 1, 8 },  { 3, 9, 4 },  { 3, 4, 2 },
					{ 3, 2, 6 },   { 3, 6, 8 },  { 3, 8, 9 },  { 4, 9, 5 },
					{ 2, 4, 11 },  { 6, 2, 10 }, { 8, 6, 7 },  { 9, 8, 1 } };
	const double p[12][3] = { { -1, g, 0 }, { 1, g, 0 }, { -1, -g, 0 }, { 1, -g, 0 },
				  { 0, -1, g }, { 0, 1, g }, { 0, -1, -g }, { 0, 1, -g },
				  { g, 0, -1 }, { g, 0, 1 }, { -g, 0, -1 }, { -g, 0, 1 } };
	for (int k = 0; k < 12; k++)
		tm_vert(m, p[k][0], p[k][1], p[k][2]);
	for (int k = 0; k < 20; k++)
		tm_tri(m, ico[k][0], ico[k][1], ico[k][2]);
	for (int l = 0; l < level; l++) {
		/* each triangle into four; an edge's midpoint made once (looked up by its ends) */
		const int nt = m->nt;
		int(*old)[3] = malloc((size_t)nt * sizeof *old);
		/* (b, midpoint) of the edges (a, b > a): up to 8 per a, at mid[8 a .. 8 a + 7] */
		int(*mid)[2] = malloc((size_t)m->nv * 8 * sizeof *mid);
		int *nmid = calloc((size_t)m->nv, sizeof *nmid);
		memcpy(old, m->t, (size_t)nt * sizeof *old);
		m->nt = 0;
		for (int t = 0; t < nt; t++) {
			int w[3];
			for (int e = 0; e < 3; e++) {
				const int a = old[t][e], b = old[t][(e + 1) % 3];
				const int lo = a < b ? a : b, hi = a < b ? b : a;
				int(*row)[2] = mid + 8 * lo, k = 0;
				while (k < nmid[lo] && row[k][0] != hi)
					k++;
				if (k == nmid[lo]) {
					assert_true(k < 8);
					row[k][0] = hi;
					row[k][1] = tm_vert(m, (m->v[a][0] + m->v[b][0]) / 2,
							    (m->v[a][1] + m->v[b][1]) / 2,
							    (m->v[a][2] + m->v[b][2]) / 2);
					nmid[lo]++;
				}
				w[e] = row[k][1];
			}
			tm_tri(m, old[t][0], w[0], w[2]);
			tm_tri(m, old[t][1], w[1], w[0]);
			tm_tri(m, old[t][2], w[2], w[1]);
			tm_tri(m, w[0], w[1], w[2]);
		}
		free(old);
		free(mid);
		free(nmid);
	}
	for (int k = 0; k < m->nv; k++) {
		const double n = sqrt(m->v[k][0] * m->v[k][0] + m->v[k][1] * m->v[k][1] +
				      m->v[k][2] * m->v[k][2]);
		for (int d = 0; d < 3; d++)
			m->v[k][d] = c[d] + r * m->v[k][d] / n;
	}
	return m;
}

/* A cylinder along z: n segments around, end caps as fans from their centres. */
static struct tmesh *tm_cylinder(const double c[3], double r, double len, int n)
{
	struct tmesh *m = tm_new();
	const int bot = tm_vert(m, c[0], c[1], c[2] - len / 2);
	const int top = tm_vert(m, c[0], c[1], c[2] + len / 2);
	for (int k = 0; k < n; k++)
		for (int s = 0; s < 2; s++)
			tm_vert(m, c[0] + r * cos(2 * pi * k / n), c[1] + r * sin(2 * pi * k / n),
				c[2] + (s ? len / 2 : -len / 2));
	for (int k = 0; k < n; k++) {
		const int a = 2 + 2 * k, b = 2 + 2 * ((k + 1) % n);
		tm_tri(m, bot, b, a);
		tm_tri(m, top, a + 1, b + 1);
		tm_tri(m, a, b, b + 1);
		tm_tri(m, a, b + 1, a + 1);
	}
	return m;
}

/* A torus about z: tube radius r around the circle of radius R, nu x nv quads. */
static struct tmesh *tm_torus(const double c[3], double R, double r, int nu, int nv)
{
	struct tmesh *m = tm_new();
	for (int i = 0; i < nu; i++)
		for (int j = 0; j < nv; j++) {
			const double u = 2 * pi * i / nu, w = 2 * pi * j / nv;
			tm_vert(m, c[0] + (R + r * cos(w)) * cos(u),
				c[1] + (R + r * cos(w)) * sin(u), c[2] + r * sin(w));
		}
	for (int i = 0; i < nu; i++)
		for (int j = 0; j < nv; j++) {
			const int a = i * nv + j, b = ((i + 1) % nu) * nv + j,
				  e = ((i + 1) % nu) * nv + (j + 1) % nv, f = i * nv + (j + 1) % nv;
			tm_tri(m, a, b, e);
			tm_tri(m, a, e, f);
		}
	return m;
}

static void put_le32(FILE *f, uint32_t u)
{
	const unsigned char b[4] = { (unsigned char)u, (unsigned char)(u >> 8),
				     (unsigned char)(u >> 16), (unsigned char)(u >> 24) };
	fwrite(b, 1, 4, f);
}

static void put_float(FILE *f, double x)
{
	const float v = (float)x;
	uint32_t u;
	memcpy(&u, &v, 4);
	put_le32(f, u);
}

/* The mesh as binary STL (float coordinates: the meshes here are given in floats). */
static void tm_write_stl_binary(const struct tmesh *m, const char *path)
{
	FILE *f = fopen(path, "wb");
	assert_non_null(f);
	char header[80] = "binary STL of test_mesh";
	fwrite(header, 1, 80, f);
	put_le32(f, (uint32_t)m->nt);
	for (int t = 0; t < m->nt; t++) {
		for (int d = 0; d < 3; d++)
			put_float(f, 0.0);
		for (int k = 0; k < 3; k++)
			for (int d = 0; d < 3; d++)
				put_float(f, m->v[m->t[t][k]][d]);
		fputc(0, f);
		fputc(0, f);
	}
	fclose(f);
}

static void tm_write_stl_ascii(const struct tmesh *m, const char *path)
{
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fprintf(f, "solid test\n");
	for (int t = 0; t < m->nt; t++) {
		fprintf(f, "  facet normal 0 0 0\n    outer loop\n");
		for (int k = 0; k < 3; k++)
			fprintf(f, "      vertex %.9g %.9g %.9g\n", (float)m->v[m->t[t][k]][0],
				(float)m->v[m->t[t][k]][1], (float)m->v[m->t[t][k]][2]);
		fprintf(f, "    endloop\n  endfacet\n");
	}
	fprintf(f, "endsolid test\n");
	fclose(f);
}

/* OBJ with comments, skipped statements, i/t/n corners and negative (relative) indices. */
static void tm_write_obj(const struct tmesh *m, const char *path)
{
	FILE *f = fopen(path, "w");
	assert_non_null(f);
	fprintf(f, "# test_mesh\nmtllib none.mtl\no thing\n");
	for (int k = 0; k < m->nv; k++)
		fprintf(f, "v %.9g %.9g %.9g\n", (float)m->v[k][0], (float)m->v[k][1],
			(float)m->v[k][2]);
	fprintf(f, "vn 0 0 1\ns off\n");
	for (int t = 0; t < m->nt; t++) {
		if (t % 2)
			fprintf(f, "f %d/1/1 %d//1 %d\n", m->t[t][0] + 1, m->t[t][1] + 1,
				m->t[t][2] + 1);
		else
			fprintf(f, "f %d %d %d # relative\n", m->t[t][0] - m->nv,
				m->t[t][1] - m->nv, m->t[t][2] - m->nv);
	}
	fclose(f);
}

/* A 3D domain [0, 2]^3 at spacing dx with one block, solid (so that shells apply). */
static struct config *mesh_config(double dx)
{
	struct config *c = calloc(1, sizeof *c);
	assert_non_null(c);
	struct config_block *b = test_config_defaults(c, 3);
	for (int d = 0; d < 3; d++) {
		c->domain_min[d] = 0.0;
		c->domain_max[d] = 2.0;
		b->scale[d] = 1.0;
	}
	c->spacing = dx;
	b->kind = CONFIG_BLOCK_SOLID;
	return c;
}

static void set_mesh(struct config_block *b, const char *path)
{
	b->shape = CONFIG_SHAPE_MESH;
	snprintf(b->path, sizeof b->path, "%.900s", path);
}

static void assert_same_particles(const struct particles *p, const struct particles *q)
{
	assert_int_equal(p->n, q->n);
	for (int d = 0; d < 3; d++)
		assert_memory_equal(p->x[d], q->x[d], p->n * sizeof(double));
}

/* A box mesh fills exactly the box shape's lattice points, from each of the three formats:
 * its x faces' diagonals run through lattice lines (y = z at the lattice's half-spacings), so
 * rays along x meet triangle edges and corners; a quarter-turned box is the turned box. */
static void test_mesh_box_is_box(void **state)
{
	(void)state;
	char *dir = test_tmpdir("mesh-box");
	char path[3][512];
	static const char *const ext[3] = { "b.stl", "a.stl", "m.obj" };
	const double lo[3] = { 0.5, 0.5, 0.5 }, hi[3] = { 1.25, 1.25, 1.25 }; /* cubes: y = z */
	struct tmesh *tm = tm_box(lo, hi);
	for (int f = 0; f < 3; f++)
		snprintf(path[f], sizeof path[f], "%.400s/%s", dir, ext[f]);
	tm_write_stl_binary(tm, path[0]);
	tm_write_stl_ascii(tm, path[1]);
	tm_write_obj(tm, path[2]);
	free(tm);

	struct config *c = mesh_config(0.05);
	struct config_block *b = &c->blocks[0];
	for (int d = 0; d < 3; d++) {
		b->min[d] = lo[d];
		b->max[d] = hi[d];
	}
	struct particles want, got;
	scene_create(c, &want);
	assert_int_equal(want.n, 15 * 15 * 15);
	for (int f = 0; f < 3; f++) {
		set_mesh(b, path[f]);
		scene_create(c, &got);
		assert_same_particles(&want, &got);
		particles_free(&got);
	}
	particles_free(&want);

	/* turned by 90 about z ((x, y) -> (-y, x)) and shifted by 2.25 on x: the box [1, 1.75]
	 * x [0.5, 1.25] x [0.5, 1.25]; by 180 about x and y, then -90 about z, likewise */
	b->shape = CONFIG_SHAPE_BOX;
	const double want_lo[3] = { 1.0, 0.5, 0.5 }, want_hi[3] = { 1.75, 1.25, 1.25 };
	for (int d = 0; d < 3; d++) {
		b->min[d] = want_lo[d];
		b->max[d] = want_hi[d];
	}
	scene_create(c, &want);
	set_mesh(b, path[0]);
	b->rotate[2] = 90;
	b->translate[0] = 2.25;
	scene_create(c, &got);
	assert_same_particles(&want, &got);
	particles_free(&got);
	/* Rz(-90) Ry(180) Rx(180) = Rz(-90) Rz(180) = Rz(90) */
	b->rotate[0] = 180;
	b->rotate[1] = 180;
	b->rotate[2] = -90;
	scene_create(c, &got);
	assert_same_particles(&want, &got);
	particles_free(&got);
	particles_free(&want);

	/* a shell of 3 layers, as the box's */
	memset(b->rotate, 0, sizeof b->rotate);
	b->translate[0] = 0;
	b->shell = 3;
	scene_create(c, &got);
	b->shape = CONFIG_SHAPE_BOX;
	for (int d = 0; d < 3; d++) {
		b->min[d] = lo[d];
		b->max[d] = hi[d];
	}
	scene_create(c, &want);
	assert_int_equal(want.n, 15 * 15 * 15 - 9 * 9 * 9);
	assert_same_particles(&want, &got);
	particles_free(&got);
	particles_free(&want);
	free(c);
	test_rm_rf(dir);
}

/* The lattice count of a mesh block, from a binary STL of tm. */
static size_t mesh_count(struct tmesh *tm, double dx, int shell, const char *dir, double *volume)
{
	char path[512];
	snprintf(path, sizeof path, "%.400s/shape.stl", dir);
	tm_write_stl_binary(tm, path);
	struct config *c = mesh_config(dx);
	set_mesh(&c->blocks[0], path);
	c->blocks[0].shell = shell;
	struct mesh m;
	char err[1024];
	assert_int_equal(scene_mesh_load(&c->blocks[0], &m, err, sizeof err), 0);
	*volume = mesh_volume(&m);
	mesh_free(&m);
	const size_t n = scene_count(c, NULL, NULL);
	free(c);
	return n;
}

/* Meshed sphere, cylinder and torus at 25-40 lattice spacings of their radii: the count within
 * 1 % of the analytic volume / dx^3 and of the mesh's own (divergence-theorem) volume; a
 * spherical shell of 4 layers within 1 % of its volume. */
static void test_mesh_volumes(void **state)
{
	(void)state;
	char *dir = test_tmpdir("mesh-vol");
	const double c[3] = { 1.0, 1.0, 1.0 }, dx = 0.01;
	struct {
		const char *name;
		struct tmesh *tm;
		double volume;
		int shell;
	} cases[] = {
		{ "sphere", tm_sphere(c, 0.3, 5), 4.0 / 3.0 * pi * 0.027, 0 },
		{ "cylinder", tm_cylinder(c, 0.25, 0.6, 512), pi * 0.0625 * 0.6, 0 },
		{ "torus", tm_torus(c, 0.5, 0.2, 256, 128), 2 * pi * pi * 0.5 * 0.04, 0 },
		{ "sphere shell", tm_sphere(c, 0.4, 5),
		  4.0 / 3.0 * pi * (0.064 - pow(0.4 - 4 * dx, 3)), 4 },
	};
	for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
		double mesh_v;
		const size_t n = mesh_count(cases[k].tm, dx, cases[k].shell, dir, &mesh_v);
		const double want = cases[k].volume / (dx * dx * dx);
		printf("    %-12s %zu particles, analytic %.0f (%+.3f %%)", cases[k].name, n, want,
		       100 * ((double)n / want - 1));
		if (!cases[k].shell) /* the mesh's volume is the ball's, not the shell's */
			printf(", mesh volume %.0f (%+.3f %%)", mesh_v / (dx * dx * dx),
			       100 * ((double)n * dx * dx * dx / mesh_v - 1));
		printf("\n");
		assert_true(fabs((double)n - want) < 0.01 * want);
		if (!cases[k].shell)
			assert_true(fabs((double)n * dx * dx * dx - mesh_v) < 0.01 * mesh_v);
		free(cases[k].tm);
	}
	test_rm_rf(dir);
}

static uint64_t lcg(uint64_t *s)
{
	*s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
	return *s >> 11;
}

static double uniform(uint64_t *s, double a, double b)
{
	return a + (b - a) * (double)lcg(s) / 9007199254740992.0;
}

/* A convex mesh (a sphere, turned by an arbitrary rotation): inside exactly where a point is
 * behind every face's plane, at random points (those within 1e-9 of a plane skipped); and
 * points on the lattice lines through its vertices (rays through vertices and edges). */
static void test_mesh_contains_convex(void **state)
{
	(void)state;
	char *dir = test_tmpdir("mesh-convex");
	char path[512], err[1024];
	snprintf(path, sizeof path, "%.400s/ball.stl", dir);
	struct tmesh *tm = tm_sphere((const double[]){ 0.25, 0.5, 0.75 }, 0.5, 2);
	tm_write_stl_binary(tm, path);
	free(tm);
	struct mesh m;
	const double scale[3] = { 1, 1.5, 0.75 }, rot[3] = { 17, 33, -71 },
		     tr[3] = { 0.1, 0, -0.2 };
	assert_int_equal(mesh_load(&m, path, scale, rot, tr, err, sizeof err), 0);
	double ctr[3] = { 0, 0, 0 };
	for (size_t v = 0; v < m.n_vert; v++)
		for (int d = 0; d < 3; d++)
			ctr[d] += m.vert[v][d] / (double)m.n_vert;
	uint64_t s = 12345;
	int inside = 0, tested = 0;
	for (int k = 0; k < 60000; k++) {
		double q[3];
		if (k < 20000) {
			for (int d = 0; d < 3; d++)
				q[d] = uniform(&s, m.lo[d] - 0.1, m.hi[d] + 0.1);
		} else { /* on the ray through a vertex: its y and z, a random x */
			const size_t v = lcg(&s) % m.n_vert;
			q[0] = uniform(&s, m.lo[0] - 0.1, m.hi[0] + 0.1);
			q[1] = m.vert[v][1];
			q[2] = m.vert[v][2];
		}
		int behind = 1, near = 0;
		for (size_t t = 0; t < m.n_tri; t++) {
			const double *a = m.vert[m.tri[t][0]], *b = m.vert[m.tri[t][1]],
				     *c = m.vert[m.tri[t][2]];
			double e1[3], e2[3], n[3], sq = 0, sc = 0;
			for (int d = 0; d < 3; d++) {
				e1[d] = b[d] - a[d];
				e2[d] = c[d] - a[d];
			}
			n[0] = e1[1] * e2[2] - e1[2] * e2[1];
			n[1] = e1[2] * e2[0] - e1[0] * e2[2];
			n[2] = e1[0] * e2[1] - e1[1] * e2[0];
			const double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
			for (int d = 0; d < 3; d++) {
				sq += n[d] / nn * (q[d] - a[d]);
				sc += n[d] / nn * (ctr[d] - a[d]);
			}
			near |= fabs(sq) < 1e-9;
			behind &= (sq > 0) == (sc > 0);
		}
		if (near)
			continue;
		tested++;
		inside += behind;
		assert_int_equal(mesh_contains(&m, q), behind);
	}
	printf("    %d points (%d inside)\n", tested, inside);
	assert_true(tested > 55000 && inside > 5000);
	mesh_free(&m);
	test_rm_rf(dir);
}

/* The distance from a box mesh: the analytic distance to the box, inside and outside, up to
 * the cap r. */
static void test_mesh_distance_box(void **state)
{
	(void)state;
	char *dir = test_tmpdir("mesh-dist");
	char path[512], err[1024];
	snprintf(path, sizeof path, "%.400s/box.obj", dir);
	const double lo[3] = { 0.25, 0.5, 0.125 }, hi[3] = { 0.75, 1.5, 0.375 };
	struct tmesh *tm = tm_box(lo, hi);
	tm_write_obj(tm, path);
	free(tm);
	struct mesh m;
	const double one[3] = { 1, 1, 1 }, zero[3] = { 0, 0, 0 };
	assert_int_equal(mesh_load(&m, path, one, zero, zero, err, sizeof err), 0);
	assert_true(fabs(mesh_volume(&m) - 0.125) < 1e-15);
	uint64_t s = 99;
	for (int k = 0; k < 20000; k++) {
		double q[3], out2 = 0, in = INFINITY;
		for (int d = 0; d < 3; d++) {
			q[d] = uniform(&s, lo[d] - 0.3, hi[d] + 0.3);
			const double o = fmax(fmax(lo[d] - q[d], q[d] - hi[d]), 0.0);
			out2 += o * o;
			in = fmin(in, fmin(q[d] - lo[d], hi[d] - q[d]));
		}
		const int is_in = in > 0;
		const double want = fmin(is_in ? in : sqrt(out2), 0.2);
		assert_int_equal(mesh_contains(&m, q), is_in);
		assert_true(fabs(mesh_distance(&m, q, 0.2) - want) < 1e-12);
	}
	mesh_free(&m);
	test_rm_rf(dir);
}

/* Every malformed file is refused, its path and the place of the problem in the message. */
static void test_mesh_errors(void **state)
{
	(void)state;
	char *dir = test_tmpdir("mesh-bad");
	char path[512], err[2048];
	const char *facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 "
			    "1 0\nendloop\nendfacet\n";
	char text[2048];
	static const struct {
		const char *name, *text, *want;
	} cases[] = {
		{ "a.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 abc 0\n",
		  ":4: expected a finite number, found 'abc'" },
		{ "b.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n",
		  ":4: expected 'vertex', found the end of the file" },
		{ "c.stl",
		  "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 "
		  "1 0\nvertex 1 1 0\n",
		  ":7: expected 'endloop' (a facet has three vertices), found 'vertex'" },
		{ "d.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\n",
		  ":4: expected a finite number, found 'nan'" },
		{ "e.stl", "solid t\nendsolid t\n", ": no triangles (of non-zero area)" },
		{ "f.stl", "solid t\nfacett\n",
		  ":2: expected 'facet' or 'endsolid', found 'facett'" },
		{ "g.obj", "v 0 0 0\nv 1 x 0\n", ":2: 'x' is not a finite number" },
		{ "h.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n",
		  ":4: vertex 7 does not exist (3 are defined above this face)" },
		{ "i.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n",
		  ":3: a face has at least 3 corners, not 2" },
		{ "j.obj", "v 0 0 0\ncstype bspline\n", ":2: unsupported OBJ statement 'cstype'" },
		{ "k.obj", "v 0 0\n",
		  ":1: a vertex has 3 coordinates (and maybe a weight), not 2" },
		{ "l.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n",
		  ":4: vertex -4 does not exist" },
		{ "m.ply", "ply\n", ": a mesh file ends in .stl or .obj" },
	};
	for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
		snprintf(path, sizeof path, "%.400s/%s", dir, cases[k].name);
		test_write_file(path, cases[k].text);
		struct mesh m;
		assert_int_equal(mesh_read(&m, path, err, sizeof err), -1);
		printf("    %s\n", err);
		assert_non_null(strstr(err, path));
		assert_non_null(strstr(err, cases[k].want));
	}
	snprintf(text, sizeof text, "solid t\n%s%sendsolid t\n", facet, facet);
	snprintf(path, sizeof path, "%.400s/twice.stl", dir);
	test_write_file(path, text);
	struct mesh m;
	assert_int_equal(mesh_read(&m, path, err, sizeof err), 0);
	assert_int_equal(m.n_vert, 3);
	assert_int_equal(m.n_tri, 2);
	mesh_free(&m);

	/* binary: truncated, too long, a NaN corner (byte 84 + 12 for triangle 1's x) */
	struct tmesh *tm = tm_box((const double[]){ 0, 0, 0 }, (const double[]){ 1, 1, 1 });
	snprintf(path, sizeof path, "%.400s/bin.stl", dir);
	tm_write_stl_binary(tm, path);
	assert_int_equal(truncate(path, 84 + 50 * 5 + 20), 0);
	assert_int_equal(mesh_read(&m, path, err, sizeof err), -1);
	printf("    %s\n", err);
	assert_non_null(strstr(err, ": byte 354: binary STL truncated in triangle 6 of the 12"));
	tm_write_stl_binary(tm, path);
	FILE *f = fopen(path, "ab");
	fputs("xyz", f);
	fclose(f);
	assert_int_equal(mesh_read(&m, path, err, sizeof err), -1);
	printf("    %s\n", err);
	assert_non_null(strstr(err, ": byte 684: 3 bytes after the 12 triangles"));
	tm_write_stl_binary(tm, path);
	f = fopen(path, "r+b");
	fseek(f, 84 + 12 + 4, SEEK_SET);
	put_float(f, NAN);
	fclose(f);
	assert_int_equal(mesh_read(&m, path, err, sizeof err), -1);
	printf("    %s\n", err);
	assert_non_null(strstr(err, ": byte 100: coordinate y of corner 1 of triangle 1 is not"));

	/* open: one triangle of the box left out leaves its three edges open */
	tm->nt--;
	tm_write_stl_binary(tm, path);
	assert_int_equal(mesh_read(&m, path, err, sizeof err), 0);
	assert_int_equal(mesh_check_closed(&m, path, err, sizeof err), -1);
	printf("    %s\n", err);
	assert_non_null(strstr(err, ": the mesh is not closed: 3 open edges"));
	mesh_free(&m);
	snprintf(path, sizeof path, "%.400s/missing.stl", dir);
	assert_int_equal(mesh_read(&m, path, err, sizeof err), -1);
	assert_non_null(strstr(err, "No such file"));
	free(tm);
	test_rm_rf(dir);
}

/* A mesh block subtracts from a box (a tank with an obstacle cut out) as a box block does. */
static void test_mesh_subtract(void **state)
{
	(void)state;
	char *dir = test_tmpdir("mesh-sub");
	char path[512];
	snprintf(path, sizeof path, "%.400s/obstacle.stl", dir);
	const double lo[3] = { 0.8, 0.6, 0.0 }, hi[3] = { 1.2, 1.4, 0.4 };
	struct tmesh *tm = tm_box(lo, hi);
	tm_write_stl_ascii(tm, path);
	free(tm);
	struct config *c = mesh_config(0.05);
	c->n_blocks = 2;
	struct config_block *w = &c->blocks[0], *o = &c->blocks[1];
	*o = *w;
	w->kind = CONFIG_BLOCK_FLUID;
	w->shape = CONFIG_SHAPE_BOX;
	for (int d = 0; d < 3; d++) {
		w->min[d] = 0.0;
		w->max[d] = 2.0;
		o->min[d] = lo[d];
		o->max[d] = hi[d];
	}
	snprintf(w->name, sizeof w->name, "water");
	snprintf(o->name, sizeof o->name, "obstacle");
	w->subtract.n = 1;
	snprintf(w->subtract.name[0], sizeof w->subtract.name[0], "obstacle");
	o->kind = CONFIG_BLOCK_VOID;
	o->shape = CONFIG_SHAPE_BOX;
	struct particles want, got;
	scene_create(c, &want);
	assert_int_equal(want.n, 40 * 40 * 40 - 8 * 16 * 8);
	set_mesh(o, path);
	scene_create(c, &got);
	assert_same_particles(&want, &got);
	particles_free(&want);
	particles_free(&got);
	free(c);
	test_rm_rf(dir);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_mesh_box_is_box),
		cmocka_unit_test(test_mesh_volumes),
		cmocka_unit_test(test_mesh_contains_convex),
		cmocka_unit_test(test_mesh_distance_box),
		cmocka_unit_test(test_mesh_errors),
		cmocka_unit_test(test_mesh_subtract),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
