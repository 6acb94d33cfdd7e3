/* test_util.h: small helpers shared by the cmocka tests (header-only, static). */
#ifndef SPH_TEST_UTIL_H
#define SPH_TEST_UTIL_H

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
