/* test_extremes.c: the knobs at their limits; the run either stays correct or stops with the
 * cause named (issue 5 part 3; the long ones are in make validate). */
#include "test_util.h"

#include <math.h>

#include "log.h"
#include "run.h"

static void base_config(struct config *c, double lo, double hi)
{
	memset(c, 0, sizeof *c);
	snprintf(c->path, sizeof c->path, "test");
	c->dimension = 2;
	c->domain_min[0] = c->domain_min[1] = lo;
	c->domain_max[0] = c->domain_max[1] = hi;
	c->spacing = 0.05;
	c->support_factor = 2.5;
	c->rest_density = 1000.0;
	c->eos = CONFIG_EOS_TAIT;
	c->eos_sound_speed = 20.0;
	c->eos_gamma = 7.0;
	c->eos_clamp_negative = 1;
	c->viscosity = CONFIG_VISCOSITY_MULLER;
	c->viscosity_mu = 1.0;
	c->gravity[1] = -9.81;
	c->t_end = 0.05;
	c->dt_safety = 0.25;
	c->dt_max = 1e-3;
	c->snapshot_interval = 0.05;
	c->diagnostics_interval = 0.01;
	c->progress_interval = 10;
	c->checkpoint_keep = 2;
	c->n_blocks = 1;
	c->blocks[0].kind = CONFIG_BLOCK_FLUID;
	c->blocks[0].shape = CONFIG_SHAPE_BOX;
	c->blocks[0].min[0] = c->blocks[0].min[1] = 0.0;
	c->blocks[0].max[0] = c->blocks[0].max[1] = 0.5;
}

/* Coincident particles (r = 0) exert no pressure or viscous force on each other, and every
 * number stays finite. */
static void test_extremes_coincident_particles(void **s)
{
	(void)s;
	struct config c;
	base_config(&c, -1.0, 2.0);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 1);
	for (int d = 0; d < 2; d++) {
		r->parts.x[d][1] = r->parts.x[d][0];
		r->parts.x[d][2] = r->parts.x[d][0];
	}
	run_forces(r);
	assert_int_equal(run_check(r, 10), 0);
	run_free(r);
	free(r);
}

/* A collapsed cluster: every particle in one point is caught by the density guard. */
static void test_extremes_collapsed_cluster(void **s)
{
	(void)s;
	struct config c;
	base_config(&c, -1.0, 2.0);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 1);
	for (size_t i = 0; i < r->parts.n; i++)
		for (int d = 0; d < 2; d++)
			r->parts.x[d][i] = 0.25 + 1e-4 * (double)(i % 7) * (d ? 1 : -1);
	run_forces(r);
	fflush(stderr);
	assert_true(run_check(r, 3) > 0);
	run_free(r);
	free(r);
}

/* A domain smaller than one kernel support is one cell: the run works. */
static void test_extremes_domain_of_one_cell(void **s)
{
	(void)s;
	struct config c;
	base_config(&c, 0.0, 0.1);
	c.blocks[0].max[0] = c.blocks[0].max[1] = 0.1;
	c.gravity[1] = 0.0;
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 1);
	assert_int_equal(r->cells.n_cells, 1);
	assert_int_equal(r->parts.n, 4);
	for (int i = 0; i < 20; i++) {
		run_forces(r);
		assert_int_equal(run_check(r, 10), 0);
		assert_int_equal(run_choose_dt(r, 1e9), 0);
		run_integrate(r);
	}
	run_free(r);
	free(r);
}

/* Particles driven out of the domain at high speed are counted as lost, never dropped
 * silently, and the rest of the run goes on. */
static void test_extremes_driven_out(void **s)
{
	(void)s;
	char *dir = test_tmpdir("driven");
	struct config c;
	base_config(&c, -1.0, 2.0);
	c.blocks[0].velocity[0] = 80.0; /* 4 c0, out of the box within 0.04 s */
	snprintf(c.output_dir, sizeof c.output_dir, "%s/out", dir);
	struct run *r = calloc(1, sizeof *r);
	run_init(r, &c, 1);
	const size_t n = r->parts.n;
	log_quiet = 1;
	fflush(stderr);
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	log_quiet = 0;
	assert_int_equal(r->lost_total, n);
	assert_int_equal(r->parts.n_active, 0);
	run_free(r);
	free(r);
	test_rm_rf(dir);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_extremes_coincident_particles),
		cmocka_unit_test(test_extremes_collapsed_cluster),
		cmocka_unit_test(test_extremes_domain_of_one_cell),
		cmocka_unit_test(test_extremes_driven_out),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
