/* test_motion.c: the prescribed motion of solid blocks (motion.h). Velocities and
 * accelerations against central finite differences of the positions, rigidity, the pose at
 * t = 0, the table's interpolation and every way a table file can be wrong; and a run with
 * moving walls: the same bits for 1 and 2 threads, lists or cells, the walls where the
 * motion puts them, and a moving block that leaves the domain stopped with a clear error. */
#include "test_util.h"

#include <math.h>
#include <omp.h>

#include "log.h"
#include "motion.h"
#include "run.h"

static struct motion_block block_of(const struct config_motion *c, int dim)
{
	struct config cfg;
	memset(&cfg, 0, sizeof cfg);
	test_config_defaults(&cfg, dim);
	cfg.n_blocks = 1;
	cfg.blocks[0].kind = CONFIG_BLOCK_SOLID;
	cfg.blocks[0].motion = *c;
	struct motion m;
	char err[256];
	assert_int_equal(motion_init(&m, &cfg, err, sizeof err), 0);
	assert_true(m.on);
	struct motion_block b = m.blk[0];
	return b; /* no table: nothing to free */
}

/* v and a of motion_point against central differences of x and v over +-eps. */
static void check_derivatives(const struct motion_block *b, int dim, const double x0[3], double t)
{
	const double eps = 1e-6;
	double xm[3], vm[3], am[3], xp[3], vp[3], ap[3], x[3], v[3], a[3];
	motion_point(b, dim, t - eps, x0, xm, vm, am);
	motion_point(b, dim, t + eps, x0, xp, vp, ap);
	motion_point(b, dim, t, x0, x, v, a);
	for (int d = 0; d < dim; d++) {
		const double fv = (xp[d] - xm[d]) / (2 * eps), fa = (vp[d] - vm[d]) / (2 * eps);
		if (fabs(fv - v[d]) > 1e-7 * (1 + fabs(v[d])) ||
		    fabs(fa - a[d]) > 1e-5 * (1 + fabs(a[d])))
			fail_msg("type %d, t = %g, axis %d: v %.12g (differences %.12g), a %.12g "
				 "(differences %.12g)",
				 b->type, t, d, v[d], fv, a[d], fa);
	}
}

static void test_motion_derivatives(void **s)
{
	(void)s;
	const double x0[3] = { 0.3, -0.2, 0.7 };
	struct config_motion osc = { .type = CONFIG_MOTION_OSCILLATE,
				     .amplitude = { 0.05, -0.02, 0.01 },
				     .period = 0.8,
				     .phase = 0.4,
				     .ramp = 1.0 };
	struct config_motion rot = { .type = CONFIG_MOTION_ROTATE,
				     .angle = 0.3,
				     .center = { 0.1, 0.05, -0.1 },
				     .axis = { 1, 2, 2 },
				     .period = 1.3,
				     .phase = 1.1,
				     .ramp = 0.5 };
	for (int dim = 2; dim <= 3; dim++) {
		const struct motion_block bo = block_of(&osc, dim), br = block_of(&rot, dim);
		/* inside the ramp, at its end and after it */
		const double ts[] = { 0.013, 0.37, 0.5 + 1e-3, 0.77, 1.0 + 1e-3, 2.9 };
		for (size_t k = 0; k < sizeof ts / sizeof ts[0]; k++) {
			check_derivatives(&bo, dim, x0, ts[k]);
			check_derivatives(&br, dim, x0, ts[k]);
		}
		osc.ramp = rot.ramp = 0.0; /* no ramp: full speed from t = 0 */
		const struct motion_block bo0 = block_of(&osc, dim), br0 = block_of(&rot, dim);
		check_derivatives(&bo0, dim, x0, 0.21);
		check_derivatives(&br0, dim, x0, 0.21);
		osc.ramp = 1.0;
		rot.ramp = 0.5;
	}
}

/* Every block starts where the scene puts it; a rotation keeps distances to the axis and
 * along it, and turns by the signal's angle. */
static void test_motion_pose(void **s)
{
	(void)s;
	const double x0[3] = { 0.3, -0.2, 0.7 };
	struct config_motion osc = { .type = CONFIG_MOTION_OSCILLATE,
				     .amplitude = { 0.05, -0.02, 0.01 },
				     .period = 0.8,
				     .phase = 0.4 };
	struct config_motion rot = { .type = CONFIG_MOTION_ROTATE,
				     .angle = 0.3,
				     .center = { 0.1, 0.05, -0.1 },
				     .axis = { 0, 0, 1 },
				     .period = 1.3,
				     .phase = 0.0 };
	double x[3], v[3], a[3];
	for (int dim = 2; dim <= 3; dim++) {
		const struct motion_block bo = block_of(&osc, dim), br = block_of(&rot, dim);
		motion_point(&bo, dim, 0.0, x0, x, v, a);
		for (int d = 0; d < dim; d++)
			assert_true(x[d] == x0[d]); /* exact: the displacement is A (F(0) - F(0)) */
		motion_point(&br, dim, 0.0, x0, x, v, a);
		for (int d = 0; d < dim; d++)
			assert_true(fabs(x[d] - x0[d]) < 1e-15);
		/* a quarter period: theta = Theta sin(pi / 2) = Theta */
		motion_point(&br, dim, 1.3 / 4, x0, x, v, a);
		const double r0[2] = { x0[0] - 0.1, x0[1] - 0.05 },
			     r1[2] = { x[0] - 0.1, x[1] - 0.05 };
		assert_true(fabs(hypot(r0[0], r0[1]) - hypot(r1[0], r1[1])) < 1e-15);
		const double turned = atan2(r1[1], r1[0]) - atan2(r0[1], r0[0]);
		assert_true(fabs(turned - 0.3) < 1e-14);
		if (dim == 3)
			assert_true(x[2] == x0[2]); /* along the axis: unmoved */
		/* at the extreme of the swing the angular velocity is 0: only the centripetal
		 * term's 0 and the tangential theta'' remain, v = 0 */
		assert_true(fabs(v[0]) < 1e-15 && fabs(v[1]) < 1e-15);
	}
}

static void write_table(const char *path, const char *text)
{
	test_write_file(path, text);
}

static void test_motion_table(void **s)
{
	(void)s;
	char *dir = test_tmpdir("motion");
	char path[4200], err[4400];
	snprintf(path, sizeof path, "%s/t.csv", dir);
	write_table(path, "# a piston table\nt, x, y\n0, 0, 0\n\n1, 0.1, 0\n3, -0.1, 0.2\n");
	struct motion_table tab;
	assert_int_equal(motion_table_read(path, 2, &tab, err, sizeof err), 0);
	assert_int_equal(tab.n, 3);
	double q[3];
	motion_table_at(&tab, 0, 0.5, q);
	assert_true(fabs(q[0] - 0.05) < 1e-15 && fabs(q[1] - 0.1) < 1e-15 && q[2] == 0.0);
	motion_table_at(&tab, 0, 2.0, q);
	assert_true(fabs(q[0] - 0.0) < 1e-15 && fabs(q[1] + 0.1) < 1e-15);
	motion_table_at(&tab, 1, 2.0, q);
	assert_true(fabs(q[0] - 0.1) < 1e-15 && fabs(q[1] - 0.1) < 1e-15);
	motion_table_at(&tab, 0, 1.0, q); /* a row: the segment that starts there */
	assert_true(q[0] == 0.1 && fabs(q[1] + 0.1) < 1e-15);
	motion_table_at(&tab, 0, -1.0, q); /* before the first row: at rest there */
	assert_true(q[0] == 0.0 && q[1] == 0.0);
	motion_table_at(&tab, 0, 7.0, q); /* after the last: at rest there */
	assert_true(q[0] == -0.1 && q[1] == 0.0);
	/* velocity from differences of the displacement inside a segment */
	const double eps = 1e-7;
	double qa[3], qb[3];
	motion_table_at(&tab, 1, 1.7 - eps, qa);
	motion_table_at(&tab, 1, 1.7 + eps, qb);
	motion_table_at(&tab, 1, 1.7, q);
	assert_true(fabs((qb[0] - qa[0]) / (2 * eps) - q[1]) < 1e-7);
	motion_table_free(&tab);

	/* every way the file can be wrong: the message names the file, the line, the cause */
	static const struct {
		const char *text, *expect;
	} bad[] = {
		{ "t, x\n0, 0\n", ":1: 2 columns, expected 3" },
		{ "t, y, x\n0, 0, 0\n", ":1: the header must be 't, x, y', column 2 is 'y'" },
		{ "t, x, y\n0, 0, 0\n0, 1, 1\n", ":3: t = 0 is not after" },
		{ "t, x, y\n0, 0, 0\n1, abc, 0\n", ":3: column x: 'abc' is not a finite number" },
		{ "t, x, y\n0, 0, nan\n", ":2: column y: 'nan' is not a finite number" },
		{ "t, x, y\n0, 0, 0, 4\n", ":2: 4 columns, expected 3" },
		{ "t, x, y\n", ":1: no rows after the header" },
		{ "# only a comment\n", "no header line" },
		{ "t, x, y\n0, 1e999, 0\n", ":2: column x: '1e999' is not a finite number" },
	};
	for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
		write_table(path, bad[k].text);
		err[0] = '\0';
		assert_int_equal(motion_table_read(path, 2, &tab, err, sizeof err), -1);
		if (!strstr(err, bad[k].expect) || !strstr(err, path))
			fail_msg("table %zu: got '%s', expected '%s'", k, err, bad[k].expect);
		assert_null(tab.t);
	}
	snprintf(path, sizeof path, "%s/missing.csv", dir);
	assert_int_equal(motion_table_read(path, 2, &tab, err, sizeof err), -1);
	assert_non_null(strstr(err, "cannot open the motion table"));
	/* 3D needs z */
	snprintf(path, sizeof path, "%s/t.csv", dir);
	write_table(path, "t, x, y\n0, 0, 0\n");
	assert_int_equal(motion_table_read(path, 3, &tab, err, sizeof err), -1);
	assert_non_null(strstr(err, "expected 4 (t, x, y, z)"));
	test_rm_rf(dir);
}

/* The tiny dam with its right wall oscillating and its left wall rocking (a wider domain,
 * so that they stay in it). */
static void moving_config(struct config *cfg, const char *dir, double skin, int adami)
{
	char o_dir[4200];
	snprintf(o_dir, sizeof o_dir, "output.dir=%s", dir);
	const struct config_override over[] = {
		{ "time.end=0.13" }, /* theta = 0.95 Theta at the end: off the scene's pose */
		{ "output.snapshot_interval=0.065" },
		{ "domain.min=[-0.4,-0.15]" },
		{ "domain.max=[2.4,2.2]" },
		{ "blocks.3.motion.type=oscillate" },
		{ "blocks.3.motion.amplitude=[-0.1,0.05]" },
		{ "blocks.3.motion.period=0.08" },
		{ "blocks.3.motion.phase=0.5" },
		{ "blocks.2.motion.type=rotate" },
		{ "blocks.2.motion.center=[-0.075,0]" },
		{ "blocks.2.motion.angle=0.06" },
		{ "blocks.2.motion.period=0.1" },
		{ "blocks.2.motion.ramp=0.03" },
		{ o_dir },
	};
	assert_int_equal(config_load(cfg, "tests/data/tiny_dam_2d.yaml", over,
				     (int)(sizeof over / sizeof over[0])),
			 0);
	cfg->verlet_skin = skin;
	if (adami)
		cfg->wall_model = CONFIG_WALL_ADAMI;
}

static struct run *run_moving(const struct config *cfg, int threads)
{
	omp_set_num_threads(threads);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, cfg, threads);
	r->par_min_items = 8; /* so that the tiny scene runs on every thread */
	assert_int_equal(run_simulate(r, 1), SPH_EXIT_OK);
	return r;
}

/* Summation density with dynamic walls: every particle's density at the final positions
 * against the brute-force sum over all particles (Adami walls take theirs from the fluid:
 * fluid only then), so moved walls are seen by the fluid and by each other. */
static void check_density_brute(const struct run *r)
{
	const struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const int adami = r->cfg.wall_model == CONFIG_WALL_ADAMI;
	double worst = 0.0;
	size_t checked = 0; /* solids */
	for (size_t i = 0; i < P->n_active; i++) {
		if (adami && P->kind[i] != PARTICLES_FLUID)
			continue;
		double sum = 0.0;
		int fluid_near = 0;
		for (size_t j = 0; j < P->n_active; j++) {
			const double dx = P->x[0][i] - P->x[0][j], dy = P->x[1][i] - P->x[1][j];
			const double r2 = dx * dx + dy * dy;
			if (r2 < K->h2) {
				sum += P->m[j] * kernel_w(K, K->type, r2);
				fluid_near |= P->kind[j] == PARTICLES_FLUID;
			}
		}
		/* (a solid with no fluid in reach is given rho0: loops_body.h) */
		if (fluid_near) {
			worst = fmax(worst, fabs(P->rho[i] - sum) / sum);
			checked += P->kind[i] != PARTICLES_FLUID;
		}
	}
	if (!(worst < 1e-12))
		fail_msg("density against the brute-force sum: worst relative error %.3g", worst);
	assert_true(adami || checked > 0);
}

/* Walls where the motion puts them at the end, their velocity the motion's; the same bits
 * for 1 and 2 threads; the densities the brute-force sums at the moved positions, with cells
 * and with Verlet lists. */
static void test_motion_run(void **s)
{
	(void)s;
	log_quiet = 1;
	char *dir = test_tmpdir("motion_run");
	struct config *cfg = calloc(1, sizeof *cfg);
	for (int adami = 0; adami <= 1; adami++) {
		moving_config(cfg, dir, 0.0, adami);
		struct run *a = run_moving(cfg, 1), *b = run_moving(cfg, 2);
		char what[128] = "";
		if (run_compare(a, b, what, sizeof what))
			fail_msg("1 and 2 threads differ (adami %d): %s", adami, what);
		const struct particles *P = &a->parts;
		size_t moved = 0;
		for (size_t i = 0; i < P->n; i++) {
			const struct motion_block *mb = &a->motion.blk[P->block[i]];
			if (mb->type == CONFIG_MOTION_NONE) {
				if (P->kind[i] == PARTICLES_SOLID)
					assert_true(P->x[0][i] == P->x0[0][i] &&
						    P->x[1][i] == P->x0[1][i]);
				continue;
			}
			double x0[3] = { P->x0[0][i], P->x0[1][i], 0 }, x[3], v[3], acc[3];
			motion_point(mb, 2, a->time, x0, x, v, acc);
			assert_true(x[0] == P->x[0][i] && x[1] == P->x[1][i]);
			assert_true(v[0] == P->v[0][i] && v[1] == P->v[1][i]);
			moved++;
		}
		assert_int_equal(moved, 2 * (3 * 40)); /* two walls of 3 x 40 particles */
		assert_int_equal(P->n_fluid, 200);
		check_density_brute(a);
		/* Verlet lists: the lists' moved check counts the walls, and the solids'
		 * density from each other is summed anew as they move (through the cells) */
		moving_config(cfg, dir, 0.3, adami);
		struct run *c = run_moving(cfg, 2);
		assert_true(c->verlet.builds > 1);
		check_density_brute(c);
		run_free(a);
		run_free(b);
		run_free(c);
		free(a);
		free(b);
		free(c);
	}
	free(cfg);
	test_rm_rf(dir);
	log_quiet = 0;
}

/* A rotation that swings a wall out of the domain: the run stops with exit 4 and names the
 * block (the config check cannot bound a rotation's sweep). */
static void test_motion_leaves_domain(void **s)
{
	(void)s;
	log_quiet = 1;
	char *dir = test_tmpdir("motion_out");
	struct config *cfg = calloc(1, sizeof *cfg);
	moving_config(cfg, dir, 0.0, 0);
	cfg->blocks[2].motion.angle = 1.2; /* the 2 m wall's top swings 1.9 m */
	struct run *r = calloc(1, sizeof *r);
	run_init(r, cfg, 1);
	assert_int_equal(run_simulate(r, 1), SPH_EXIT_NUMERICAL);
	assert_int_equal(r->motion.out_block, 2);
	run_free(r);
	free(r);
	free(cfg);
	test_rm_rf(dir);
	log_quiet = 0;
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_motion_derivatives),   cmocka_unit_test(test_motion_pose),
		cmocka_unit_test(test_motion_table),         cmocka_unit_test(test_motion_run),
		cmocka_unit_test(test_motion_leaves_domain),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
