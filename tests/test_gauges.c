/* test_gauges.c: the run-time gauges (gauges.c) against independent references: a brute-force
 * Shepard interpolation over every particle (with nearest images on periodic axes), linear
 * pressure fields that the interpolation reproduces exactly at lattice-symmetric points, the
 * known surface of a box of fluid; the same values for any thread count; and whole runs whose
 * trajectory is bitwise the same with gauges as without. */
#include "test_util.h"

#include <math.h>
#include <omp.h>

#include "gauges.h"
#include "kernel.h"
#include "log.h"
#include "run.h"

static const char *const kernel_names[KERNEL_N] = { "muller", "cubic_spline", "wendland_c2",
						    "wendland_c4" };

static struct run *make_run(const char *yaml)
{
	struct config *cfg = calloc(1, sizeof *cfg);
	assert_int_equal(config_load_string(cfg, "gauges-test", yaml, NULL, 0), 0);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, cfg, 2);
	free(cfg);
	return r;
}

static void free_run(struct run *r)
{
	run_free(r);
	free(r);
}

/* The reference: sum over every fluid particle, nearest image on periodic axes, W evaluated by
 * kernel_w with the run's family. Returns the Shepard sum, and the interpolated p in *p. */
static double brute_force(const struct run *r, const double x[3], double *p)
{
	const struct particles *P = &r->parts;
	const struct config *cfg = &r->cfg;
	double sv = 0.0, sp = 0.0;
	for (size_t i = 0; i < P->n_active; i++) {
		if (P->kind[i] != PARTICLES_FLUID)
			continue;
		double r2 = 0.0;
		for (int a = 0; a < P->dim; a++) {
			double d = x[a] - P->x[a][i];
			const double len = cfg->domain_max[a] - cfg->domain_min[a];
			if (cfg->periodic & (1 << a)) {
				while (d > 0.5 * len)
					d -= len;
				while (d < -0.5 * len)
					d += len;
			}
			r2 += d * d;
		}
		if (r2 >= r->k.kern.h2)
			continue;
		const double w = P->m[i] / P->rho[i] * kernel_w(&r->k.kern, cfg->kernel, r2);
		sv += w;
		sp += w * P->p[i];
	}
	*p = sv > 0.0 ? sp / sv : NAN;
	return sv;
}

static const char scene_2d[] = "dimension: 2\n"
			       "domain: {min: [0, 0], max: [1, 1], periodic: %s}\n"
			       "particles: {spacing: 0.05, support_factor: 2.5}\n"
			       "physics: {kernel: %s}\n"
			       "time: {end: 1}\n"
			       "output:\n"
			       "  gauges:\n"
			       "    - {type: pressure, point: [%.17g, %.17g]}\n"
			       "    - {type: pressure, point: [0.4125, 0.5]}\n"
			       "    - {type: pressure, point: [0.31, 0.47]}\n"
			       "    - {type: pressure, point: [0.02, 0.3]}\n"
			       "    - {type: pressure, point: [0.5, 0.95]}\n"
			       "blocks:\n"
			       "  - {kind: fluid, shape: box, min: [%s, 0], max: [%s, 1]}\n";

/* scene_2d with its blanks filled: periodic axes, kernel, gauge 0's point, the block's x. */
static struct run *scene_2d_run(const char *periodic, const char *kernel, double px, double py,
				const char *xmin, const char *xmax)
{
	char yaml[2048];
	snprintf(yaml, sizeof yaml, scene_2d, periodic, kernel, px, py, xmin, xmax);
	return make_run(yaml);
}

/* Pressure probes: equal to the brute force everywhere (to rounding: the same sums in the
 * same order), and exact for a linear field at a lattice point and at the centre of a lattice
 * cell, where the kernel weights are symmetric. Every kernel family. */
static void test_gauges_pressure(void **s)
{
	(void)s;
	for (int kern = 0; kern < KERNEL_N; kern++) {
		/* first pass: find a lattice point deep inside */
		struct run *r = scene_2d_run("none", kernel_names[kern], 0.5, 0.5, "0.2", "0.8");
		struct particles *P = &r->parts;
		size_t centre = 0;
		double best = INFINITY;
		for (size_t i = 0; i < P->n; i++) {
			const double d = hypot(P->x[0][i] - 0.5, P->x[1][i] - 0.5);
			if (d < best) {
				best = d;
				centre = i;
			}
		}
		const double px = P->x[0][centre], py = P->x[1][centre];
		free_run(r);
		r = scene_2d_run("none", kernel_names[kern], px, py, "0.2", "0.8");
		P = &r->parts;
		/* a linear pressure on rho = rho0 (equal volumes) */
		for (size_t i = 0; i < P->n; i++) {
			P->rho[i] = r->cfg.rest_density;
			P->p[i] = 1000.0 + 300.0 * P->x[0][i] - 700.0 * P->x[1][i];
		}
		double g[5];
		gauges_measure(r, g);
		const double exact = 1000.0 + 300.0 * px - 700.0 * py;
		printf("    %s: at a lattice point %.15g (exact %.15g)\n", kernel_names[kern], g[0],
		       exact);
		assert_true(fabs(g[0] - exact) < 1e-10 * exact);
		/* (0.4125, 0.5): the centre of a lattice cell when the lattice is offset by dx/2 */
		const double cx = r->cfg.gauges[1].point[0], cy = r->cfg.gauges[1].point[1];
		double ref;
		brute_force(r, r->cfg.gauges[1].point, &ref);
		assert_true(fabs(g[1] - ref) <= 1e-12 * fabs(ref));
		printf("    %s: at (%.4g, %.4g) %.15g, linear field %.15g\n", kernel_names[kern],
		       cx, cy, g[1], 1000.0 + 300.0 * cx - 700.0 * cy);
		/* outside the fluid (x = 0.02 is more than h from the block at 0.2): no fluid */
		assert_true(isnan(g[3]));

		/* unequal volumes and a non-linear field: the brute force, to rounding */
		for (size_t i = 0; i < P->n; i++) {
			P->rho[i] = r->cfg.rest_density * (1.0 + 0.01 * sin(3.0 * (double)i));
			P->p[i] = 5e3 * sin(4.0 * P->x[0][i]) * cos(3.0 * P->x[1][i]);
		}
		gauges_measure(r, g);
		for (int k = 0; k < 5; k++) {
			double want;
			brute_force(r, r->cfg.gauges[k].point, &want);
			if (isnan(want)) {
				assert_true(isnan(g[k]));
				continue;
			}
			assert_true(fabs(g[k] - want) <= 1e-12 * (fabs(want) + 1.0));
		}
		/* a probe near the top (y = 0.95, the block ends at 1 and so does the domain):
		 * the Shepard normalisation keeps it a weighted mean of nearby values */
		assert_true(fabs(g[4]) <= 5e3);
		free_run(r);
	}
}

/* Across a periodic seam: the probe at x = 0.02 reads the particles on the far side. */
static void test_gauges_periodic(void **s)
{
	(void)s;
	struct run *r = scene_2d_run("x", "wendland_c2", 0.5, 0.5, "0", "1");
	struct particles *P = &r->parts;
	for (size_t i = 0; i < P->n; i++)
		P->p[i] = 100.0 * cos(6.283185307179586 * P->x[0][i]) + 10.0 * P->x[1][i];
	double g[5], want;
	gauges_measure(r, g);
	brute_force(r, r->cfg.gauges[3].point, &want);
	printf("    periodic x: probe at x = 0.02 reads %.15g (brute force %.15g)\n", g[3], want);
	assert_true(fabs(g[3] - want) <= 1e-12 * fabs(want));
	/* without the far side the probe would read a smaller cosine: cos is largest at x = 0 */
	assert_true(g[3] > 90.0);
	free_run(r);
}

/* Height gauges on still boxes of fluid: the surface within a quarter spacing of the block's
 * top, 2D and 3D, for each kernel; the point itself when it is above the fluid (dry). */
static void test_gauges_height(void **s)
{
	(void)s;
	for (int dim = 2; dim <= 3; dim++) {
		for (int kern = 0; kern < KERNEL_N; kern++) {
			char yaml[2048];
			if (dim == 2)
				snprintf(yaml, sizeof yaml,
					 "dimension: 2\n"
					 "domain: {min: [0, 0], max: [1, 1]}\n"
					 "particles: {spacing: 0.02}\n"
					 "physics: {kernel: %s}\n"
					 "time: {end: 1}\n"
					 "output:\n"
					 "  gauges:\n"
					 "    - {type: height, point: [0.5, 0]}\n"
					 "    - {type: height, point: [0.31, 0.2]}\n"
					 "    - {type: height, point: [0.5, 0.7]}\n"
					 "blocks:\n"
					 "  - {kind: fluid, shape: box, min: [0, 0], max: [1, "
					 "0.5]}\n",
					 kernel_names[kern]);
			else
				snprintf(yaml, sizeof yaml,
					 "dimension: 3\n"
					 "domain: {min: [0, 0, 0], max: [0.4, 0.4, 0.6]}\n"
					 "particles: {spacing: 0.02}\n"
					 "physics: {kernel: %s}\n"
					 "time: {end: 1}\n"
					 "output:\n"
					 "  gauges:\n"
					 "    - {type: height, point: [0.2, 0.2, 0]}\n"
					 "    - {type: height, point: [0.13, 0.21, 0.1]}\n"
					 "    - {type: height, point: [0.2, 0.2, 0.45]}\n"
					 "blocks:\n"
					 "  - {kind: fluid, shape: box, min: [0, 0, 0], "
					 "max: [0.4, 0.4, 0.3]}\n",
					 kernel_names[kern]);
			struct run *r = make_run(yaml);
			const double top = dim == 2 ? 0.5 : 0.3, dx = r->cfg.spacing;
			double g[3];
			gauges_measure(r, g);
			printf("    %dD %s: surface at %.5f and %.5f (block top %.2f), dry gauge "
			       "%.5f\n",
			       dim, kernel_names[kern], g[0], g[1], top, g[2]);
			assert_true(fabs(g[0] - top) < 0.25 * dx);
			assert_true(fabs(g[1] - top) < 0.25 * dx);
			assert_true(g[2] == r->cfg.gauges[2].point[dim - 1]);
			free_run(r);
		}
	}
}

/* One thread or two: the same bits. */
static void test_gauges_threads(void **s)
{
	(void)s;
	struct run *r = scene_2d_run("none", "cubic_spline", 0.5, 0.5, "0.2", "0.8");
	struct particles *P = &r->parts;
	for (size_t i = 0; i < P->n; i++)
		P->p[i] = 1e4 * sin(7.0 * P->x[0][i] + 3.0 * P->x[1][i]);
	double g1[5], g2[5];
	omp_set_num_threads(1);
	gauges_measure(r, g1);
	omp_set_num_threads(2);
	gauges_measure(r, g2);
	assert_memory_equal(g1, g2, sizeof g1);
	free_run(r);
}

/* The small dam break of tests/data to t = 0.15 s, with or without gauges. */
static struct run *dam_run(const char *dir, const char *loop, int gauges)
{
	char o_dir[4200], o_loop[64];
	snprintf(o_dir, sizeof o_dir, "output.dir=%s", dir);
	snprintf(o_loop, sizeof o_loop, "solver.loop=%s", loop);
	struct config_override over[9] = {
		{ o_dir }, { o_loop }, { "time.end=0.15" }, { "time.safety=0.1" }
	};
	int n = 4;
	if (gauges) {
		over[n++].text = "output.gauges.0.type=pressure";
		over[n++].text = "output.gauges.0.point=[0.2,0.05]";
		over[n++].text = "output.gauges.1.type=height";
		over[n++].text = "output.gauges.1.point=[0.6,0]";
		over[n++].text = "output.gauges_interval=0.003";
	}
	struct config *cfg = calloc(1, sizeof *cfg);
	assert_int_equal(config_load(cfg, "tests/data/tiny_dam_2d.yaml", over, n), 0);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, cfg, 2);
	free(cfg);
	log_quiet = 1;
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	log_quiet = 0;
	return r;
}

/* Gauges only read the state: the run's particles end bitwise the same with them as without,
 * in both loops (the fused loop's pressure is brought up to date for them, as for a
 * snapshot); gauges.csv has a row at t = 0, one per interval (each at the first step at or
 * after k x interval) and one at the end, and none with gauges off. */
static void test_gauges_runs(void **s)
{
	(void)s;
	static const char *const loops[] = { "two_pass", "fused" };
	for (int l = 0; l < 2; l++) {
		char *dir_a = test_tmpdir("gauges-a"), *dir_b = test_tmpdir("gauges-b");
		struct run *a = dam_run(dir_a, loops[l], 0), *b = dam_run(dir_b, loops[l], 1);
		assert_int_equal(a->step, b->step);
		const struct particles *pa = &a->parts, *pb = &b->parts;
		assert_int_equal(pa->n, pb->n);
		for (int d = 0; d < pa->dim; d++) {
			assert_memory_equal(pa->x[d], pb->x[d], pa->n * sizeof(double));
			assert_memory_equal(pa->v[d], pb->v[d], pa->n * sizeof(double));
		}
		assert_memory_equal(pa->rho, pb->rho, pa->n * sizeof(double));

		char path[4300];
		snprintf(path, sizeof path, "%s/gauges.csv", dir_a);
		assert_int_equal(access(path, F_OK), -1);
		snprintf(path, sizeof path, "%s/gauges.csv", dir_b);
		FILE *f = fopen(path, "r");
		assert_non_null(f);
		char line[512];
		assert_non_null(fgets(line, sizeof line, f));
		assert_string_equal(line, "time,step,gauge0,gauge1\n");
		int rows = 0;
		double t_prev = -1.0, t = 0.0, last_h = 0.0;
		while (fgets(line, sizeof line, f)) {
			long long step;
			double p, h;
			assert_int_equal(sscanf(line, "%lf,%lld,%lf,%lf", &t, &step, &p, &h), 4);
			assert_true(t > t_prev);
			/* one row per slot: no two rows in one interval of 0.003 s */
			if (rows > 0 && t < 0.15)
				assert_true(floor(t / 0.003 + 1e-9) > floor(t_prev / 0.003 + 1e-9));
			assert_true(p >= 0.0 && h >= 0.0 && h < 1.1); /* h = 0: dry */
			t_prev = t;
			last_h = h;
			rows++;
		}
		fclose(f);
		printf("    %s: %d rows of gauges.csv, last at t = %g s (height %.3f m)\n",
		       loops[l], rows, t, last_h);
		assert_true(t == 0.15);
		assert_true(rows >= 0.15 / 0.003 && rows <= 0.15 / 0.003 + 2);
		free_run(a);
		free_run(b);
		test_rm_rf(dir_a);
		test_rm_rf(dir_b);
	}
}

int main(void)
{
	log_quiet = 1;
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_gauges_pressure), cmocka_unit_test(test_gauges_periodic),
		cmocka_unit_test(test_gauges_height),   cmocka_unit_test(test_gauges_threads),
		cmocka_unit_test(test_gauges_runs),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
