/* test_run.c: whole runs through the public path (config_load, run_init, run_simulate) on the
 * small dam break of tests/data: the front advances, fluid stays inside the walls, energy is
 * not created, and the snapshots hold what the run computed. */
#include "test_util.h"

#include <math.h>
#include <omp.h>

#include "log.h"
#include "output.h"
#include "progress.h"
#include "run.h"
#include "scene.h"

/* The tiny dam break to `end` with the loop `loop`, snapshots every `snap`, and up to two more
 * overrides (NULL: none). */
static struct run *load_run_with(const char *outdir, const char *end, const char *loop,
				 const char *snap, const char *extra1, const char *extra2)
{
	char o_end[64], o_loop[64], o_snap[64];
	snprintf(o_end, sizeof o_end, "time.end=%s", end);
	snprintf(o_loop, sizeof o_loop, "solver.loop=%s", loop);
	snprintf(o_snap, sizeof o_snap, "output.snapshot_interval=%s", snap);
	const struct config_override over[] = {
		{ o_end }, { o_loop }, { o_snap }, { extra1 }, { extra2 }
	};
	const int n = 3 + (extra1 != NULL) + (extra1 && extra2);
	struct config *cfg = calloc(1, sizeof *cfg);
	assert_int_equal(config_load(cfg, "tests/data/tiny_dam_2d.yaml", over, n), 0);
	snprintf(cfg->output_dir, sizeof cfg->output_dir, "%s", outdir);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, cfg, 2);
	free(cfg);
	return r;
}

static struct run *load_run(const char *outdir, const char *end, const char *loop, const char *snap)
{
	return load_run_with(outdir, end, loop, snap, NULL, NULL);
}

/* The dam break to 0.3 s: the front advances, no fluid enters a wall, energy is only
 * dissipated. `density`, `diffusion`: physics.density overrides, or NULL. */
static void check_dam_break_with(const char *loop, const char *density, const char *diffusion)
{
	char *dir = test_tmpdir("run");
	struct run *r = load_run_with(dir, "0.3", loop, "0.1", density, diffusion);
	log_quiet = 1;
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	log_quiet = 0;
	const int nsnap = r->snapshot_count;
	assert_int_equal(nsnap, 4); /* 0, 0.1, 0.2, 0.3 s */
	assert_int_equal(r->lost_total, 0);
	run_free(r);
	free(r);

	double front[4], e0 = 0.0;
	for (int k = 0; k < nsnap; k++) {
		char path[4200];
		snprintf(path, sizeof path, "%s/snapshot_%04d.h5", dir, k);
		struct output_header h;
		struct particles p;
		assert_int_equal(output_snapshot_read(path, &h, &p, NULL), 0);
		assert_true(fabs(h.time - 0.1 * k) < 1e-12);
		front[k] = -1e9;
		double ymin = 1e9, xmin = 1e9, xmax = -1e9, ep = 0.0, ek = 0.0;
		for (size_t i = 0; i < p.n; i++) {
			if (p.kind[i] != PARTICLES_FLUID)
				continue;
			front[k] = fmax(front[k], p.x[0][i]);
			xmin = fmin(xmin, p.x[0][i]);
			xmax = fmax(xmax, p.x[0][i]);
			ymin = fmin(ymin, p.x[1][i]);
			ep += p.m[i] * 9.81 * (p.x[1][i] + 0.15);
			ek += 0.5 * p.m[i] * (p.v[0][i] * p.v[0][i] + p.v[1][i] * p.v[1][i]);
		}
		if (k == 0)
			e0 = ep;
		printf("    %s t = %.1f s: front x = %.3f m, fluid in x [%.4f, %.4f], y >= %.4f, "
		       "E = %.2f J (E0 = %.2f J)\n",
		       loop, h.time, front[k], xmin, xmax, ymin, ek + ep, e0);
		/* No fluid inside a wall: the walls start at x = 0, x = 2 and y = 0. */
		assert_true(xmin > 0.0 && xmax < 2.0 && ymin > 0.0);
		/* Energy is only dissipated (viscosity), never created. */
		assert_true(ek + ep <= e0 * (1.0 + 1e-9));
		particles_free(&p);
	}
	/* The surge front advances every snapshot. */
	for (int k = 1; k < nsnap; k++)
		assert_true(front[k] > front[k - 1] + 0.02);
	test_rm_rf(dir);
}

static void check_dam_break(const char *loop)
{
	check_dam_break_with(loop, NULL, NULL);
}

/* Continuity density with the dynamic walls, without and with delta-SPH (issue 18 item 6):
 * the density advanced with the velocities its step ended with (run_advance_density). When
 * it was advanced with the velocities the step began with, density and velocity integrated
 * by forward Euler: this run created energy (kinetic 8985 J/m at 0.3 s against 862 with
 * summation), and configs/dam_break_2d.yaml lost fluid through its walls from t = 0.046 s. */
static void test_run_dam_break_continuity(void **s)
{
	(void)s;
	check_dam_break_with("two_pass", "physics.density.method=continuity", NULL);
	check_dam_break_with("two_pass", "physics.density.method=continuity",
			     "physics.density.diffusion=fourtakas");
	check_dam_break_with("two_pass", "physics.density.method=continuity",
			     "time.integrator=leapfrog");
}

static void test_run_dam_break_two_pass(void **s)
{
	(void)s;
	check_dam_break("two_pass");
}

static void test_run_dam_break_fused(void **s)
{
	(void)s;
	check_dam_break("fused");
}

/* A snapshot holds exactly the state of the run at that time. */
static void test_run_snapshot_matches_state(void **s)
{
	(void)s;
	char *dir = test_tmpdir("snap");
	struct run *r = load_run(dir, "0.01", "two_pass", "0.005");
	log_quiet = 1;
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	log_quiet = 0;
	char path[4200];
	snprintf(path, sizeof path, "%s/snapshot_%04d.h5", dir, r->snapshot_count - 1);
	struct output_header h;
	struct particles p;
	char *yaml = NULL;
	assert_int_equal(output_snapshot_read(path, &h, &p, &yaml), 0);
	assert_true(h.time == r->time);
	assert_int_equal(h.step, r->step);
	assert_int_equal(p.n, r->parts.n_active);
	assert_string_equal(yaml, r->resolved_yaml);
	/* Same particles, matched by id, bit for bit. */
	int64_t *where = calloc(r->parts.n, sizeof *where);
	for (size_t i = 0; i < r->parts.n_active; i++)
		where[r->parts.id[i]] = (int64_t)i;
	for (size_t i = 0; i < p.n; i++) {
		const size_t j = (size_t)where[p.id[i]];
		for (int d = 0; d < 2; d++) {
			assert_true(memcmp(&p.x[d][i], &r->parts.x[d][j], sizeof(double)) == 0);
			assert_true(memcmp(&p.v[d][i], &r->parts.v[d][j], sizeof(double)) == 0);
		}
		assert_true(memcmp(&p.rho[i], &r->parts.rho[j], sizeof(double)) == 0);
		assert_true(memcmp(&p.p[i], &r->parts.p[j], sizeof(double)) == 0);
	}
	free(where);
	free(yaml);
	particles_free(&p);
	run_free(r);
	free(r);
	test_rm_rf(dir);
}

/* One particle thrown under gravity: leapfrog is exact for a constant acceleration
 * (x = x0 + v0 t + g t^2 / 2, v = v0 + g t), symplectic Euler is off by g t dt / 2. */
static void test_run_integrators_ballistic(void **s)
{
	(void)s;
	char *dir = test_tmpdir("ballistic");
	char cfgpath[4200];
	snprintf(cfgpath, sizeof cfgpath, "%s/ball.yaml", dir);
	test_write_file(cfgpath,
			"dimension: 2\n"
			"domain: {min: [0, 0], max: [20, 20]}\n"
			"particles: {spacing: 0.1}\n"
			"physics: {viscosity: {type: none}, gravity: [0, -9.81]}\n"
			"time: {end: 1.0, dt: 0.005}\n"
			"output: {snapshot_interval: 0}\n"
			"checkpoint: {at_end: false}\n"
			"blocks: [{kind: fluid, shape: box, min: [1, 10], max: [1.1, 10.1],\n"
			"          velocity: [3, 2]}]\n");
	const double x0 = 1.05, y0 = 10.05, t = 1.0, g = -9.81;
	for (int integ = 0; integ <= 1; integ++) {
		char o_int[64], o_dir[4300];
		snprintf(o_int, sizeof o_int, "time.integrator=%s",
			 integ ? "leapfrog" : "symplectic_euler");
		snprintf(o_dir, sizeof o_dir, "output.dir=%s/out%d", dir, integ);
		const struct config_override over[] = { { o_int }, { o_dir } };
		struct config cfg;
		assert_int_equal(config_load(&cfg, cfgpath, over, 2), 0);
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &cfg, 1);
		assert_int_equal(r->parts.n, 1);
		log_quiet = 1;
		assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
		log_quiet = 0;
		const double ex = fabs(r->parts.x[0][0] - (x0 + 3.0 * t));
		const double ey = fabs(r->parts.x[1][0] - (y0 + 2.0 * t + 0.5 * g * t * t));
		const double ev = fabs(r->parts.v[1][0] - (2.0 + g * t));
		printf("    %s: |x error| = %.2e m, |y error| = %.2e m, |vy error| = %.2e m/s\n",
		       integ ? "leapfrog" : "symplectic_euler", ex, ey, ev);
		assert_true(ex < 1e-12 && ev < 1e-12);
		if (integ)
			assert_true(ey < 1e-11);
		else /* first order: g t dt / 2 = 0.0245 m */
			assert_true(fabs(ey - 0.5 * 9.81 * t * 0.005) < 1e-9);
		run_free(r);
		free(r);
	}
	test_rm_rf(dir);
}

/* run_diagnostics against a loop of its own over the particles: kinetic, potential (of the
 * body force along the axes that are not periodic only: issue 19 found -1e-10 J along a
 * periodic one), internal (eos_energy) and the largest compression. */
static void test_run_diagnostics_energies(void **s)
{
	(void)s;
	for (int periodic = 0; periodic < 2; periodic++) {
		struct config cfg;
		struct config_block *b = test_config_defaults(&cfg, 2);
		cfg.domain_max[0] = cfg.domain_max[1] = 1.0;
		cfg.spacing = 0.05;
		cfg.periodic = periodic; /* bit 0: x */
		cfg.gravity[0] = -2.0;
		cfg.eos_clamp_negative = 0;
		b->min[0] = b->min[1] = 0.2;
		b->max[0] = b->max[1] = 0.45;
		b->velocity[0] = 0.5;
		b->velocity[1] = -0.25;
		struct run *r = calloc(1, sizeof *r);
		run_init(r, &cfg, 1);
		const struct particles *P = &r->parts;
		double kin = 0.0, pot = 0.0, inte = 0.0, comp = 0.0;
		for (size_t i = 0; i < P->n_active; i++) {
			const double m = P->m[i], x = P->x[0][i], y = P->x[1][i];
			kin += 0.5 * m * (P->v[0][i] * P->v[0][i] + P->v[1][i] * P->v[1][i]);
			pot += m * (9.81 * y + (periodic ? 0.0 : 2.0 * x));
			inte += m * eos_energy(&r->k.eos, P->rho[i], 0);
			comp = fmax(comp, P->rho[i] / 1000.0 - 1.0);
		}
		struct run_diag d;
		run_diagnostics(r, &d);
		assert_true(P->n_active == 25);
		assert_true(fabs(d.kinetic - kin) <= 1e-12 * kin);
		assert_true(fabs(d.potential - pot) <= 1e-12 * pot);
		assert_true(inte > 0.0 && fabs(d.internal - inte) <= 1e-12 * inte);
		assert_true(d.max_compression == comp);
		run_free(r);
		free(r);
	}
}

/* The ETA from this process's own pace (issue 21: after a restart at t = 0.9 of 1 s, 10 s of
 * wall time for 0.05 s of simulated time leave 10 s, not 10 x 0.05 / 0.95 = 0.5 s). */
static void test_run_progress_eta(void **s)
{
	(void)s;
	assert_true(fabs(progress_eta(10.0, 0.9, 0.95, 1.0) - 10.0) < 1e-9);
	assert_true(fabs(progress_eta(10.0, 0.0, 0.25, 1.0) - 30.0) < 1e-12); /* fresh run */
	assert_true(progress_eta(3.0, 0.5, 0.5, 1.0) == -1.0);                /* nothing yet */
	assert_true(progress_eta(3.0, 0.0, 1.0, 1.0) == 0.0);
}

/* physics.gravity_ramp: the factor (1 - cos(pi t / T)) / 2 at chosen times, 1 from T on, and 1
 * without a ramp. */
static void test_run_gravity_factor(void **s)
{
	(void)s;
	const double T = 0.8;
	assert_true(run_gravity_factor(0.0, T) == 0.0);
	assert_true(run_gravity_factor(-1.0, T) == 0.0);
	assert_true(fabs(run_gravity_factor(0.2, T) - (1.0 - sqrt(0.5)) / 2.0) < 1e-15);
	assert_true(fabs(run_gravity_factor(0.4, T) - 0.5) < 1e-15);
	assert_true(fabs(run_gravity_factor(0.6, T) - (1.0 + sqrt(0.5)) / 2.0) < 1e-15);
	assert_true(run_gravity_factor(0.8, T) == 1.0);
	assert_true(run_gravity_factor(5.0, T) == 1.0);
	assert_true(run_gravity_factor(0.0, 0.0) == 1.0);
	assert_true(run_gravity_factor(0.3, 0.0) == 1.0);
	/* smooth start: f = (pi t / 2T)^2 (1 - (pi t / 2T)^2 / 3 + ...) */
	const double t = 1e-3, w = 3.14159265358979323846 / T;
	assert_true(fabs(run_gravity_factor(t, T) / (0.25 * w * w * t * t) - 1.0) < 2e-6);
}

/* One particle falling under a ramped gravity, T = 0.5 s, to t = 1 s: its height follows
 * y0 + g (T^2/4 - T^2/pi^2) + g T/2 (t - T) + g/2 (t - T)^2 (leapfrog, dt = 5 ms, second order),
 * and the body force is not ramped. */
static void test_run_gravity_ramp_free_fall(void **s)
{
	(void)s;
	char *dir = test_tmpdir("ramp");
	char cfgpath[4200], o_dir[4300];
	snprintf(cfgpath, sizeof cfgpath, "%s/ramp.yaml", dir);
	test_write_file(
		cfgpath,
		"dimension: 2\n"
		"domain: {min: [0, 0], max: [20, 20]}\n"
		"particles: {spacing: 0.1}\n"
		"physics: {viscosity: {type: none}, gravity: [0, -9.81], gravity_ramp: 0.5,\n"
		"          body_force: [1, 0]}\n"
		"time: {end: 1.0, dt: 0.005, integrator: leapfrog}\n"
		"output: {snapshot_interval: 0}\n"
		"checkpoint: {at_end: false}\n"
		"blocks: [{kind: fluid, shape: box, min: [1, 10], max: [1.1, 10.1]}]\n");
	snprintf(o_dir, sizeof o_dir, "output.dir=%s/out", dir);
	const struct config_override over[] = { { o_dir } };
	struct config cfg;
	assert_int_equal(config_load(&cfg, cfgpath, over, 1), 0);
	assert_true(cfg.gravity_ramp == 0.5);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &cfg, 1);
	log_quiet = 1;
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	log_quiet = 0;
	const double pi = 3.14159265358979323846, g = -9.81, T = 0.5, t = 1.0;
	const double y = 10.05 + g * (T * T / 4.0 - T * T / (pi * pi)) + g * T / 2.0 * (t - T) +
			 0.5 * g * (t - T) * (t - T);
	const double ey = fabs(r->parts.x[1][0] - y),
		     ev = fabs(r->parts.v[1][0] - g * (t - T / 2.0));
	const double ex = fabs(r->parts.x[0][0] - (1.05 + 0.5 * t * t));
	printf("    ramped fall: y = %.6f m (exact %.6f, unramped %.6f), |y error| = %.2e m, "
	       "|vy error| = %.2e m/s, body force |x error| = %.2e m\n",
	       r->parts.x[1][0], y, 10.05 + 0.5 * g * t * t, ey, ev, ex);
	assert_true(ey < 1e-4 && ev < 1e-4 && ex < 1e-11);
	run_free(r);
	free(r);
	test_rm_rf(dir);
}

/* flow: taylor_green sets u = -U cos(kx) sin(ky), v = U sin(kx) cos(ky) on the lattice. */
static void test_run_taylor_green_initial_field(void **s)
{
	(void)s;
	struct config cfg;
	const struct config_override over[] = { { "particles.spacing=0.05" } };
	assert_int_equal(config_load(&cfg, "configs/taylor_green_2d.yaml", over, 1), 0);
	struct particles p;
	scene_create(&cfg, &p);
	assert_int_equal(p.n, 400);
	const double k = 2.0 * 3.14159265358979323846;
	for (size_t i = 0; i < p.n; i++) {
		const double x = p.x[0][i], y = p.x[1][i];
		assert_true(fabs(p.v[0][i] + cos(k * x) * sin(k * y)) < 1e-15);
		assert_true(fabs(p.v[1][i] - sin(k * x) * cos(k * y)) < 1e-15);
	}
	particles_free(&p);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_run_dam_break_two_pass),
		cmocka_unit_test(test_run_dam_break_continuity),
		cmocka_unit_test(test_run_dam_break_fused),
		cmocka_unit_test(test_run_snapshot_matches_state),
		cmocka_unit_test(test_run_integrators_ballistic),
		cmocka_unit_test(test_run_diagnostics_energies),
		cmocka_unit_test(test_run_progress_eta),
		cmocka_unit_test(test_run_gravity_factor),
		cmocka_unit_test(test_run_gravity_ramp_free_fall),
		cmocka_unit_test(test_run_taylor_green_initial_field),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
