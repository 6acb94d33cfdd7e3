/* test_util.h: small helpers shared by the cmocka tests (header-only, static). */
#ifndef SPH_TEST_UTIL_H
#define SPH_TEST_UTIL_H

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "config.h"
#include "run.h"

/* The settings every test scene shares (a config built without YAML): water, Tait c0 = 20,
 * Müller viscosity 0.5 Pa s, gravity -9.81 on the last axis, support 2.5 dx, two_pass,
 * adaptive dt to t = 1 s, one fluid box block (blocks[0], returned) for the caller to place. */
static inline struct config_block *test_config_defaults(struct config *c, int dim)
{
	memset(c, 0, sizeof *c);
	snprintf(c->path, sizeof c->path, "test");
	c->dimension = dim;
	c->support_factor = 2.5;
	c->rest_density = 1000.0;
	c->eos = CONFIG_EOS_TAIT;
	c->eos_sound_speed = 20.0;
	c->eos_gamma = 7.0;
	c->eos_stiffness = 1000.0;
	c->eos_clamp_negative = 1;
	c->viscosity = CONFIG_VISCOSITY_MULLER;
	c->viscosity_mu = 0.5;
	c->gravity[dim - 1] = -9.81;
	c->loop = CONFIG_LOOP_TWO_PASS;
	c->t_end = 1.0;
	c->dt_safety = 0.25;
	c->dt_max = 1e-3;
	c->snapshot_interval = 0.1;
	c->diagnostics_interval = 0.01;
	c->progress_interval = 10;
	c->checkpoint_keep = 2;
	c->n_blocks = 1;
	c->blocks[0].kind = CONFIG_BLOCK_FLUID;
	c->blocks[0].shape = CONFIG_SHAPE_BOX;
	return &c->blocks[0];
}

/* A fresh temporary directory under $TMPDIR (or /tmp); the caller owns the returned buffer. */
static inline char *test_tmpdir(const char *tag)
{
	const char *base = getenv("TMPDIR");
	char *buf = malloc(4096);
	snprintf(buf, 4096, "%s/sph-test-%s-XXXXXX", base ? base : "/tmp", tag);
	if (!mkdtemp(buf)) {
		perror("mkdtemp");
		abort();
	}
	return buf;
}

/* Write `text` to `path` (overwriting). */
static inline void test_write_file(const char *path, const char *text)
{
	FILE *f = fopen(path, "w");
	if (!f) {
		perror(path);
		abort();
	}
	fputs(text, f);
	fclose(f);
}

/* Remove a test's temporary directory and free its name. */
static inline void test_rm_rf(char *dir)
{
	char cmd[4300];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	if (system(cmd) != 0)
		fprintf(stderr, "test: could not remove %s\n", dir);
	free(dir);
}

/* The smallest eigenvalue of the symmetric dim x dim matrix m by Jacobi rotations (not the
 * closed form of loops_min_eigen), for the corrected form's free-surface test. */
static inline double test_min_eigen(double m[3][3], int dim)
{
	double a[3][3];
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			a[i][j] = i < dim && j < dim ? m[i][j] : 0.0;
	for (int sweep = 0; sweep < 50; sweep++) {
		double off = 0.0;
		for (int p = 0; p < dim; p++)
			for (int q = p + 1; q < dim; q++)
				off += a[p][q] * a[p][q];
		if (off < 1e-30)
			break;
		for (int p = 0; p < dim; p++)
			for (int q = p + 1; q < dim; q++) {
				if (a[p][q] == 0.0)
					continue;
				const double th = 0.5 * atan2(2.0 * a[p][q], a[q][q] - a[p][p]);
				const double c = cos(th), s = sin(th);
				for (int k = 0; k < dim; k++) { /* columns p, q */
					const double kp = a[k][p], kq = a[k][q];
					a[k][p] = c * kp - s * kq;
					a[k][q] = s * kp + c * kq;
				}
				for (int k = 0; k < dim; k++) { /* rows p, q */
					const double pk = a[p][k], qk = a[q][k];
					a[p][k] = c * pk - s * qk;
					a[q][k] = s * pk + c * qk;
				}
			}
	}
	double lo = a[0][0];
	for (int i = 1; i < dim; i++)
		lo = a[i][i] < lo ? a[i][i] : lo;
	return lo;
}

/* Two runs hold the same state bit for bit: time, particle counts and every allocated
 * particle field. */
static inline void test_assert_runs_identical(const struct run *a, const struct run *b)
{
	assert_int_equal(a->parts.n, b->parts.n);
	assert_int_equal(a->parts.n_active, b->parts.n_active);
	assert_true(memcmp(&a->time, &b->time, sizeof a->time) == 0);
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		for (int c = 0; c < 3; c++) {
			const void *pa = particles_field_ptr(&a->parts, f, c);
			const void *pb = particles_field_ptr(&b->parts, f, c);
			if (!pa)
				continue;
			assert_true(memcmp(pa, pb, a->parts.n * particles_type_size(f->type)) == 0);
		}
	}
}

#endif
