/* test_config.c: the YAML config loader: values and defaults, every class of error with its
 * exact `file:line:col` text, --set overrides, the resolved YAML round trip and the generated
 * reference; for restart, the checkpoint keys, config_diff and config_load_string. */
/* realpath() */
#define _XOPEN_SOURCE 700
#include "test_util.h"

#include "config.h"

#include <limits.h>
#include <math.h>
#include <stdbool.h>
#include <sys/stat.h>

/* The temporary folder of this run and the files written into it, removed at the end. */
static char *tmp_dir;
static char tmp_files[96][4200];
static int n_tmp_files;

static int group_setup(void **state)
{
	(void)state;
	tmp_dir = test_tmpdir("config");
	return 0;
}

static int group_teardown(void **state)
{
	(void)state;
	for (int i = 0; i < n_tmp_files; i++)
		unlink(tmp_files[i]);
	rmdir(tmp_dir);
	free(tmp_dir);
	return 0;
}

/* Writes `text` to `name` in the temporary folder; returns the path (valid until the end). */
static const char *write_cfg(const char *name, const char *text)
{
	char path[4200];
	snprintf(path, sizeof(path), "%s/%s", tmp_dir, name);
	int i;
	for (i = 0; i < n_tmp_files; i++)
		if (strcmp(tmp_files[i], path) == 0)
			break;
	if (i == n_tmp_files) {
		assert_true(n_tmp_files < 96);
		snprintf(tmp_files[n_tmp_files++], sizeof(tmp_files[0]), "%s", path);
	}
	test_write_file(tmp_files[i], text);
	return tmp_files[i];
}

/* What config_load printed on stderr, with the config's folder cut off so that messages read
 * `name.yaml:line:col: ...`. */
static char err_text[16384];

/* Runs config_load on `path` (or, with `text`, config_load_string with `path` as the name) with
 * the NULL-terminated overrides `sets`, capturing stderr into err_text. */
static int load_any(struct config *cfg, const char *path, const char *text, const char *const *sets)
{
	struct config_override over[16];
	int n = 0;
	while (sets && sets[n]) {
		over[n].text = sets[n];
		n++;
	}
	fflush(stderr);
	int saved = dup(2);
	FILE *f = tmpfile();
	assert_non_null(f);
	dup2(fileno(f), 2);
	int rc = text ? config_load_string(cfg, path, text, over, n)
		      : config_load(cfg, path, over, n);
	fflush(stderr);
	dup2(saved, 2);
	close(saved);
	rewind(f);
	size_t len = fread(err_text, 1, sizeof(err_text) - 1, f);
	err_text[len] = '\0';
	fclose(f);

	/* cut "<tmp_dir>/" everywhere */
	char prefix[4200];
	snprintf(prefix, sizeof(prefix), "%s/", tmp_dir);
	size_t plen = strlen(prefix);
	char *p;
	while ((p = strstr(err_text, prefix)))
		memmove(p, p + plen, strlen(p + plen) + 1);
	return rc;
}

static int load(struct config *cfg, const char *path, const char *const *sets)
{
	return load_any(cfg, path, NULL, sets);
}

static struct config cfg_a, cfg_b, cfg_c;

/* The resolved YAML of *a loads back to the same config, and path with the one override
 * `set` differs from *a in exactly `key` (for a restart when `restart`). */
static void check_round_trip_and_set(const struct config *a, struct config *b, const char *path,
				     const char *set, int restart, const char *key)
{
	char *yaml = config_resolved_yaml(a);
	assert_int_equal(load_any(b, "resolved", yaml, NULL), 0);
	assert_int_equal(config_diff(a, b, 0, NULL, 0), 0);
	free(yaml);
	char keys[2][128];
	assert_int_equal(load(b, path, (const char *const[]){ set, NULL }), 0);
	assert_int_equal(config_diff(a, b, restart, keys, 2), 1);
	assert_string_equal(keys[0], key);
}

/* A small valid 2D scene. */
static const char valid_2d[] = "dimension: 2\n"
			       "domain:\n"
			       "  min: [0, 0]\n"
			       "  max: [4, 3]\n"
			       "particles:\n"
			       "  spacing: 0.02\n"
			       "time:\n"
			       "  end: 1.5\n"
			       "blocks:\n"
			       "  - name: column\n"
			       "    kind: fluid\n"
			       "    shape: box\n"
			       "    min: [0, 0]\n"
			       "    max: [1, 2]\n"
			       "  - kind: solid\n"
			       "    shape: box\n"
			       "    min: [0, 0]\n"
			       "    max: [4, 0.1]\n";

static void test_config_valid_loads_values_and_defaults(void **state)
{
	(void)state;
	struct config *c = &cfg_a;
	const char *path = write_cfg("valid.yaml", valid_2d);
	assert_int_equal(load(c, path, NULL), 0);
	assert_string_equal(err_text, "");

	assert_string_equal(c->path, path);
	assert_int_equal(c->dimension, 2);
	assert_true(c->domain_min[0] == 0 && c->domain_min[1] == 0 && c->domain_min[2] == 0);
	assert_true(c->domain_max[0] == 4 && c->domain_max[1] == 3 && c->domain_max[2] == 0);
	assert_true(c->spacing == 0.02);
	assert_true(c->support_factor == 2.0);
	assert_true(c->rest_density == 1000);
	assert_int_equal(c->eos, CONFIG_EOS_TAIT);
	assert_true(c->eos_stiffness == 1000);
	assert_true(c->eos_sound_speed == 20);
	assert_true(c->eos_gamma == 7);
	assert_int_equal(c->eos_clamp_negative, 1);
	assert_int_equal(c->viscosity, CONFIG_VISCOSITY_MULLER);
	assert_true(c->viscosity_mu == 0.1);
	assert_true(c->gravity[0] == 0 && c->gravity[1] == -9.81 && c->gravity[2] == 0);
	assert_int_equal(c->loop, CONFIG_LOOP_TWO_PASS);
	assert_true(c->t_end == 1.5);
	assert_true(c->dt_fixed == 0);
	assert_true(c->dt_safety == 0.25);
	assert_true(c->dt_max == 1e-3);
	assert_string_equal(c->output_dir, "out/valid");
	assert_true(c->snapshot_interval == 0.05);
	assert_true(c->diagnostics_interval == 0.01);
	assert_true(c->progress_interval == 10);
	assert_int_equal(c->checkpoint_every_steps, 0);
	assert_true(c->checkpoint_interval == 0);
	assert_true(c->checkpoint_every_wall_minutes == 0);
	assert_int_equal(c->checkpoint_keep, 2);
	assert_int_equal(c->checkpoint_at_end, 1);
	assert_true(c->max_wall_time == 0);

	assert_int_equal(c->n_blocks, 2);
	const struct config_block *b = &c->blocks[0];
	assert_string_equal(b->name, "column");
	assert_int_equal(b->kind, CONFIG_BLOCK_FLUID);
	assert_int_equal(b->shape, CONFIG_SHAPE_BOX);
	assert_true(b->min[0] == 0 && b->min[1] == 0 && b->max[0] == 1 && b->max[1] == 2);
	assert_true(b->velocity[0] == 0 && b->velocity[1] == 0 && b->velocity[2] == 0);
	assert_true(b->radius == 0);
	assert_int_equal(b->line, 10);
	assert_int_equal(b->col, 5);
	assert_string_equal(c->blocks[1].name, "block1");
	assert_int_equal(c->blocks[1].kind, CONFIG_BLOCK_SOLID);
	assert_int_equal(c->blocks[1].line, 15);
}

static void test_config_explicit_values_3d(void **state)
{
	(void)state;
	struct config *c = &cfg_a;
	const char *path = write_cfg(
		"full3d.yml", "dimension: 3\n"
			      "domain: {min: [-1, -2, -3], max: [1, 2, 3]}\n"
			      "particles: {spacing: 0.1, support_factor: 3}\n"
			      "physics:\n"
			      "  kernel: wendland_c4\n"
			      "  rest_density: 998.2\n"
			      "  eos: {type: linear, stiffness: 50, sound_speed: 30, gamma: 1.5,\n"
			      "        clamp_negative: off}\n"
			      "  viscosity: {type: none, mu: 0}\n"
			      "  gravity: [1, 2, 3]\n"
			      "solver: {loop: fused}\n"
			      "time: {end: 2, dt: 1e-4, safety: 1, dt_max: 0.01}\n"
			      "output: {dir: \"my out\", snapshot_interval: 0,\n"
			      "         diagnostics_interval: 0.5, progress_interval: 1}\n"
			      "blocks:\n"
			      "  - {name: ball, kind: fluid, shape: sphere, center: [0, 0, 0],\n"
			      "     radius: 0.5, velocity: [1, 0, -1]}\n");
	assert_int_equal(load(c, path, NULL), 0);
	assert_string_equal(err_text, "");
	assert_int_equal(c->dimension, 3);
	assert_true(c->domain_min[2] == -3 && c->domain_max[2] == 3);
	assert_true(c->support_factor == 3 && c->rest_density == 998.2);
	assert_int_equal(c->eos, CONFIG_EOS_LINEAR);
	assert_true(c->eos_stiffness == 50 && c->eos_sound_speed == 30 && c->eos_gamma == 1.5);
	assert_int_equal(c->eos_clamp_negative, 0);
	assert_int_equal(c->viscosity, CONFIG_VISCOSITY_NONE);
	assert_int_equal(c->kernel, CONFIG_KERNEL_WENDLAND_C4);
	assert_true(c->gravity[0] == 1 && c->gravity[1] == 2 && c->gravity[2] == 3);
	assert_int_equal(c->loop, CONFIG_LOOP_FUSED);
	assert_true(c->dt_fixed == 1e-4 && c->dt_safety == 1 && c->dt_max == 0.01);
	assert_string_equal(c->output_dir, "my out");
	assert_true(c->snapshot_interval == 0);
	assert_int_equal(c->blocks[0].shape, CONFIG_SHAPE_SPHERE);
	assert_true(c->blocks[0].radius == 0.5 && c->blocks[0].velocity[2] == -1);
	assert_true(c->blocks[0].min[0] == 0 && c->blocks[0].max[0] == 0);

	/* 3D default gravity points along -z; an empty section takes every default */
	path = write_cfg("g3.yaml",
			 "dimension: 3\n"
			 "domain: {min: [0, 0, 0], max: [1, 1, 1]}\n"
			 "particles: {spacing: 0.1}\n"
			 "physics:\n"
			 "time: {end: 1}\n"
			 "blocks: [{kind: fluid, shape: box, min: [0, 0, 0], max: [1, 1, 1]}]\n");
	assert_int_equal(load(c, path, NULL), 0);
	assert_string_equal(err_text, "");
	assert_true(c->gravity[0] == 0 && c->gravity[1] == 0 && c->gravity[2] == -9.81);
	assert_string_equal(c->output_dir, "out/g3");
}

static void test_config_booleans_and_numbers(void **state)
{
	(void)state;
	static const char *const yes[] = { "true", "yes", "on", "True" };
	static const char *const no[] = { "false", "no", "off", "NO" };
	const char *path = write_cfg("bools.yaml", valid_2d);
	char set[64];
	for (int i = 0; i < 4; i++) {
		snprintf(set, sizeof(set), "physics.eos.clamp_negative=%s", no[i]);
		assert_int_equal(load(&cfg_a, path, (const char *const[]){ set, NULL }), 0);
		assert_int_equal(cfg_a.eos_clamp_negative, 0);
		snprintf(set, sizeof(set), "physics.eos.clamp_negative=%s", yes[i]);
		assert_int_equal(load(&cfg_a, path, (const char *const[]){ set, NULL }), 0);
		assert_int_equal(cfg_a.eos_clamp_negative, 1);
	}

	static const char *const bad[] = { "1.0abc", "nan", "inf", ".inf", "1e999", "0x", " 1" };
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		snprintf(set, sizeof(set), "time.end=\"%s\"", bad[i]);
		assert_int_equal(load(&cfg_a, path, (const char *const[]){ set, NULL }), 1);
		char want[160];
		snprintf(want, sizeof(want),
			 "--set %s: error: time.end: expected a number, got '%s'\n", set, bad[i]);
		assert_string_equal(err_text, want);
	}
	assert_int_equal(load(&cfg_a, path, (const char *const[]){ "time.end=.5e1", NULL }), 0);
	assert_true(cfg_a.t_end == 5);
}

static void test_config_cannot_open(void **state)
{
	(void)state;
	char path[4200];
	snprintf(path, sizeof(path), "%s/missing.yaml", tmp_dir);
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text,
			    "missing.yaml: error: cannot open: No such file or directory\n");
}

static void test_config_syntax_error(void **state)
{
	(void)state;
	const char *path = write_cfg("syntax.yaml", "dimension: 2\n"
						    "domain:\n"
						    "  min: [0, 0\n"
						    "  max: [4, 3]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text, "syntax.yaml:4:6: error: did not find expected ',' or ']'\n");

	path = write_cfg("syntax2.yaml", "dimension: 2\n"
					 "time:\n"
					 "  end: 1\n"
					 " dt: 2\n");
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text, "syntax2.yaml:4:2: error: did not find expected key\n");
}

static void test_config_unknown_key_hint(void **state)
{
	(void)state;
	const char *path = write_cfg("unknown.yaml", "dimension: 2\n"
						     "domain: {min: [0, 0], max: [4, 3]}\n"
						     "particles: {spacing: 0.02}\n"
						     "time: {end: 1}\n"
						     "physics:\n"
						     "  eos:\n"
						     "    sound_sped: 20\n"
						     "  viscosty: {mu: 1}\n"
						     "colour: blue\n"
						     "time.end: 2\n"
						     "blocks:\n"
						     "  - kind: fluid\n"
						     "    shape: box\n"
						     "    min: [0, 0]\n"
						     "    max: [1, 1]\n"
						     "    velocty: [0, 0]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 5);
	assert_string_equal(
		err_text,
		"unknown.yaml:7:5: error: unknown key 'sound_sped' in 'physics.eos' (did "
		"you mean 'sound_speed'?)\n"
		"unknown.yaml:8:3: error: unknown key 'viscosty' in 'physics' (did you mean "
		"'viscosity'?)\n"
		"unknown.yaml:9:1: error: unknown key 'colour' at the top level\n"
		"unknown.yaml:10:1: error: unknown key 'time.end': nest the mapping "
		"instead of writing dots in a key\n"
		"unknown.yaml:16:5: error: unknown key 'velocty' in 'blocks.0' (did you "
		"mean 'velocity'?)\n");
}

static void test_config_wrong_type(void **state)
{
	(void)state;
	const char *path = write_cfg("types.yaml", "dimension: 2.5\n"
						   "domain: {min: [0, 0], max: [4, 3]}\n"
						   "particles: {spacing: [1]}\n"
						   "physics:\n"
						   "  eos: {type: tiat, clamp_negative: maybe}\n"
						   "  viscosity: none\n"
						   "time: {end: abc}\n"
						   "output: {dir: {a: b}}\n"
						   "blocks: {kind: fluid}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 8);
	assert_string_equal(
		err_text,
		"types.yaml:1:12: error: dimension: expected an integer, got '2.5'\n"
		"types.yaml:3:22: error: particles.spacing: expected a number, got a list\n"
		"types.yaml:5:15: error: physics.eos.type must be one of linear, tait; got 'tiat' "
		"(did you mean 'tait'?)\n"
		"types.yaml:5:37: error: physics.eos.clamp_negative: expected true or false, got "
		"'maybe'\n"
		"types.yaml:6:14: error: physics.viscosity: expected a mapping, got 'none'\n"
		"types.yaml:7:13: error: time.end: expected a number, got 'abc'\n"
		"types.yaml:8:15: error: output.dir: expected a string, got a mapping\n"
		"types.yaml:9:9: error: blocks: expected a list of blocks, got a mapping\n");
}

static void test_config_out_of_range(void **state)
{
	(void)state;
	const char *path = write_cfg(
		"range.yaml", "dimension: 4\n"
			      "domain: {min: [0, 0], max: [4, 3]}\n"
			      "particles: {spacing: 0, support_factor: 7}\n"
			      "physics: {eos: {gamma: 0.5}}\n"
			      "time: {end: -1, safety: 0, dt: -0.1}\n"
			      "blocks:\n"
			      "  - {kind: fluid, shape: sphere, center: [1, 1], radius: 0}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 8);
	assert_string_equal(
		err_text,
		"range.yaml:1:12: error: dimension must be in [2, 3], got 4\n"
		"range.yaml:3:22: error: particles.spacing must be > 0, got 0\n"
		"range.yaml:3:41: error: particles.support_factor must be in [1, 6], got 7\n"
		"range.yaml:4:24: error: physics.eos.gamma must be >= 1, got 0.5\n"
		"range.yaml:5:13: error: time.end must be > 0, got -1\n"
		"range.yaml:5:25: error: time.safety must be in (0, 1], got 0\n"
		"range.yaml:5:32: error: time.dt must be >= 0, got -0.1\n"
		"range.yaml:7:58: error: blocks.0.radius must be > 0, got 0\n");
}

static void test_config_missing_required(void **state)
{
	(void)state;
	const char *path = write_cfg("missing.yaml", "dimension: 2\n"
						     "domain:\n"
						     "  min: [0, 0]\n"
						     "time:\n"
						     "  dt: 0.1\n"
						     "blocks:\n"
						     "  - name: a\n"
						     "    shape: box\n"
						     "    min: [0, 0]\n"
						     "  - kind: fluid\n"
						     "    shape: sphere\n"
						     "    center: [1, 1]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 6);
	assert_string_equal(
		err_text,
		"missing.yaml:1:1: error: missing required key 'particles.spacing'\n"
		"missing.yaml:3:3: error: missing required key 'domain.max'\n"
		"missing.yaml:5:3: error: missing required key 'time.end'\n"
		"missing.yaml:7:5: error: missing required key 'blocks.0.kind'\n"
		"missing.yaml:7:5: error: missing key 'blocks.0.max' (required for shape "
		"'box')\n"
		"missing.yaml:10:5: error: missing key 'blocks.1.radius' (required for shape "
		"'sphere')\n");

	path = write_cfg("empty.yaml", "");
	assert_int_equal(load(&cfg_a, path, NULL), 6);
	assert_string_equal(err_text,
			    "empty.yaml:1:1: error: missing required key 'dimension'\n"
			    "empty.yaml:1:1: error: missing required key 'domain.min'\n"
			    "empty.yaml:1:1: error: missing required key 'domain.max'\n"
			    "empty.yaml:1:1: error: missing required key 'particles.spacing'\n"
			    "empty.yaml:1:1: error: missing required key 'time.end'\n"
			    "empty.yaml:1:1: error: missing required key 'blocks'\n");
}

static void test_config_duplicate_key(void **state)
{
	(void)state;
	const char *path = write_cfg("dup.yaml", "dimension: 2\n"
						 "domain: {min: [0, 0], max: [4, 3]}\n"
						 "particles: {spacing: 0.02}\n"
						 "time:\n"
						 "  end: 1\n"
						 "  end: 2\n"
						 "blocks:\n"
						 "  - kind: fluid\n"
						 "    shape: box\n"
						 "    kind: solid\n"
						 "    min: [0, 0]\n"
						 "    max: [1, 1]\n"
						 "dimension: 3\n");
	assert_int_equal(load(&cfg_a, path, NULL), 3);
	assert_string_equal(
		err_text,
		"dup.yaml:6:3: error: duplicate key 'time.end' (first defined at line 5)\n"
		"dup.yaml:10:5: error: duplicate key 'blocks.0.kind' (first defined at line "
		"8)\n"
		"dup.yaml:13:1: error: duplicate key 'dimension' (first defined at line 1)\n");
}

static void test_config_vector_length(void **state)
{
	(void)state;
	const char *path =
		write_cfg("vec.yaml", "dimension: 2\n"
				      "domain:\n"
				      "  min: [0, 0]\n"
				      "  max: [4, 3, 1]\n"
				      "particles: {spacing: 0.02}\n"
				      "physics: {gravity: 9.81}\n"
				      "time: {end: 1}\n"
				      "blocks:\n"
				      "  - {kind: fluid, shape: box, min: [0, x], max: [1, 1]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 3);
	assert_string_equal(
		err_text,
		"vec.yaml:4:8: error: domain.max: expected a list of 2 numbers, got a list of 3\n"
		"vec.yaml:6:20: error: physics.gravity: expected a list of 2 numbers, got '9.81'\n"
		"vec.yaml:9:40: error: blocks.0.min[1]: expected a number, got 'x'\n");
}

static void test_config_block_outside_domain(void **state)
{
	(void)state;
	const char *path = write_cfg("outside.yaml", "dimension: 2\n"
						     "domain: {min: [0, 0], max: [4, 3]}\n"
						     "particles: {spacing: 0.02}\n"
						     "time: {end: 1}\n"
						     "blocks:\n"
						     "  - name: column\n"
						     "    kind: fluid\n"
						     "    shape: box\n"
						     "    min: [0, 0]\n"
						     "    max: [1, 3.5]\n"
						     "  - kind: fluid\n"
						     "    shape: sphere\n"
						     "    center: [0.5, 1]\n"
						     "    radius: 0.75\n"
						     "  - kind: fluid\n"
						     "    shape: box\n"
						     "    min: [-1, 0]\n"
						     "    max: [1, 1]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 3);
	assert_string_equal(
		err_text,
		"outside.yaml:10:10: error: block 'column' (blocks.0) is outside the domain "
		"on axis y: max 3.5 > domain max 3\n"
		"outside.yaml:13:13: error: block 'block1' (blocks.1) is outside the domain "
		"on axis x: center - radius -0.25 < domain min 0\n"
		"outside.yaml:17:10: error: block 'block2' (blocks.2) is outside the domain "
		"on axis x: min -1 < domain min 0\n");
}

static void test_config_inconsistent_geometry(void **state)
{
	(void)state;
	const char *path = write_cfg(
		"geom.yaml", "dimension: 2\n"
			     "domain: {min: [0, 0], max: [4, 3]}\n"
			     "particles: {spacing: 0.02}\n"
			     "time: {end: 1}\n"
			     "blocks:\n"
			     "  - {kind: fluid, shape: box, min: [1, 0], max: [0.5, 1]}\n"
			     "  - {kind: fluid, shape: box, min: [0, 0], max: [1, 0.01]}\n"
			     "  - {kind: fluid, shape: sphere, center: [1, 1], radius: 0.005}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 3);
	assert_string_equal(
		err_text,
		"geom.yaml:6:49: error: blocks.0.max must be greater than blocks.0.min on axis x "
		"(0.5 <= 1)\n"
		"geom.yaml:7:5: error: block 'block1' (blocks.1) is 0.01 thick on axis y, less "
		"than "
		"one lattice spacing (0.02): it would create no particles\n"
		"geom.yaml:8:5: error: block 'block2' (blocks.2) has diameter 0.01, less than one "
		"lattice spacing (0.02): it would create no particles\n");

	path = write_cfg("inverted.yaml",
			 "dimension: 2\n"
			 "domain: {min: [0, 3], max: [4, 3]}\n"
			 "particles: {spacing: 0.02}\n"
			 "time: {end: 1}\n"
			 "blocks: [{kind: fluid, shape: box, min: [0, 0], max: [1, 1]}]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text, "inverted.yaml:2:28: error: domain.max must be greater than "
				      "domain.min on axis y (3 <= 3)\n");
}

static void test_config_spacing_too_large(void **state)
{
	(void)state;
	const char *path = write_cfg("spacing.yaml",
				     "dimension: 2\n"
				     "domain: {min: [0, 0], max: [4, 0.5]}\n"
				     "particles: {spacing: 0.6}\n"
				     "time: {end: 1}\n"
				     "blocks: [{kind: fluid, shape: box, min: [0, 0], max: [4, "
				     "0.5]}]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 2);
	assert_string_equal(
		err_text,
		"spacing.yaml:3:22: error: particles.spacing (0.6) is larger than the "
		"smallest domain extent (0.5 on axis y)\n"
		"spacing.yaml:5:10: error: block 'block0' (blocks.0) is 0.5 thick on axis "
		"y, less than one lattice spacing (0.6): it would create no particles\n");
}

static void test_config_shape_inapplicable_key(void **state)
{
	(void)state;
	const char *path = write_cfg("shape.yaml", "dimension: 2\n"
						   "domain: {min: [0, 0], max: [4, 3]}\n"
						   "particles: {spacing: 0.02}\n"
						   "time: {end: 1}\n"
						   "blocks:\n"
						   "  - kind: fluid\n"
						   "    shape: box\n"
						   "    min: [0, 0]\n"
						   "    max: [1, 1]\n"
						   "    radius: 0.5\n"
						   "  - kind: fluid\n"
						   "    shape: sphere\n"
						   "    center: [2, 2]\n"
						   "    radius: 0.5\n"
						   "    max: [1, 1]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 2);
	assert_string_equal(
		err_text,
		"shape.yaml:10:5: error: 'blocks.0.radius' does not apply to shape 'box'\n"
		"shape.yaml:15:5: error: 'blocks.1.max' does not apply to shape 'sphere'\n");
}

/* The cylinder: its keys, and the checks between them, each reported at its place. */
static void test_config_cylinder(void **state)
{
	(void)state;
	const char *path = write_cfg("cyl.yaml", "dimension: 3\n"
						 "domain: {min: [0, 0, 0], max: [2, 2, 2]}\n"
						 "particles: {spacing: 0.02}\n"
						 "time: {end: 1}\n"
						 "blocks:\n"
						 "  - {kind: fluid, shape: cylinder, center: [1, "
						 "1, 1], radius: 0.3, axis: [1, 1, 1], "
						 "length: 0.8}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	assert_int_equal(cfg_a.blocks[0].shape, CONFIG_SHAPE_CYLINDER);
	assert_true(cfg_a.blocks[0].axis[2] == 1.0 && cfg_a.blocks[0].length == 0.8);
	/* the resolved config holds its keys and loads back to the same block */
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_non_null(strstr(yaml, "    axis: [1, 1, 1]\n    length: 0.8\n"));
	assert_int_equal(load_any(&cfg_b, "resolved", yaml, NULL), 0);
	assert_memory_equal(cfg_a.blocks[0].axis, cfg_b.blocks[0].axis,
			    sizeof cfg_a.blocks[0].axis);
	free(yaml);

	path = write_cfg(
		"cylbad.yaml",
		"dimension: 3\n"
		"domain: {min: [0, 0, 0], max: [2, 2, 2]}\n"
		"particles: {spacing: 0.02}\n"
		"time: {end: 1}\n"
		"blocks:\n"
		"  - {kind: fluid, shape: cylinder, center: [1, 1, 1], radius: 0.3, axis: [0, 0, "
		"0], "
		"length: 0.8}\n"
		"  - {kind: fluid, shape: cylinder, center: [1, 1, 1.8], radius: 0.3, axis: [0, 0, "
		"1], "
		"length: 0.8}\n"
		"  - {kind: fluid, shape: cylinder, center: [1, 1, 1], radius: 0.3, length: 0.8}\n"
		"  - {kind: fluid, shape: cylinder, center: [1, 1, 1], radius: 0.3, axis: [0, 1, "
		"0], "
		"length: 0.01}\n"
		"  - {kind: fluid, shape: box, min: [0, 0, 0], max: [1, 1, 1], axis: [0, 1, 0]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 5);
	assert_string_equal(
		err_text,
		"cylbad.yaml:6:74: error: blocks.0.axis is zero: it must give the cylinder's "
		"direction\n"
		"cylbad.yaml:7:44: error: block 'block1' (blocks.1) is outside the domain on axis "
		"z: "
		"its highest point 2.2 > domain max 2\n"
		"cylbad.yaml:8:5: error: missing key 'blocks.2.axis' (required for shape "
		"'cylinder')\n"
		"cylbad.yaml:9:5: error: block 'block3' (blocks.3) has length 0.01, less than one "
		"lattice spacing (0.02): it would create no particles\n"
		"cylbad.yaml:10:63: error: 'blocks.4.axis' does not apply to shape 'box'\n");

	path = write_cfg(
		"cyl2d.yaml",
		"dimension: 2\n"
		"domain: {min: [0, 0], max: [2, 2]}\n"
		"particles: {spacing: 0.02}\n"
		"time: {end: 1}\n"
		"blocks:\n"
		"  - {kind: fluid, shape: cylinder, center: [1, 1], radius: 0.3, axis: [1, 1], "
		"length: 0.8}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text,
			    "cyl2d.yaml:6:26: error: block 'block0' (blocks.0): shape "
			    "'cylinder' is 3D only (in 2D, its cross-section is a box)\n");
}

/* shape: mesh: its keys (scale, rotate, translate with defaults), the file's problems blamed
 * on `path` with the file's own line, the placed mesh's bounds checked against the domain, 3D
 * only, and the mesh keys refused on another shape. */
static void test_config_mesh_block(void **state)
{
	(void)state;
	static const char tet[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
				  "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";
	write_cfg("tet.obj", tet);
	write_cfg("open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\n");
	write_cfg("bad.obj", "v 0 0 0\nf 1 2 3\n");
	const char *head = "dimension: 3\n"
			   "domain: {min: [0, 0, 0], max: [2, 2, 2]}\n"
			   "particles: {spacing: 0.05}\n"
			   "time: {end: 1}\n"
			   "blocks:\n";
	char text[2048];
	snprintf(text, sizeof text,
		 "%s  - {name: tet, kind: fluid, shape: mesh, path: tet.obj, scale: [0.5, 0.5, "
		 "1], translate: [0.5, 0.5, 0.5]}\n",
		 head);
	const char *path = write_cfg("mesh.yaml", text);
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	const struct config_block *b = &cfg_a.blocks[0];
	assert_int_equal(b->shape, CONFIG_SHAPE_MESH);
	assert_true(b->scale[0] == 0.5 && b->scale[2] == 1 && b->rotate[2] == 0 &&
		    b->translate[1] == 0.5);
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_non_null(strstr(yaml, "    scale: [0.5, 0.5, 1]\n    rotate: [0, 0, 0]\n"
				     "    translate: [0.5, 0.5, 0.5]\n"));
	assert_int_equal(load_any(&cfg_b, "/elsewhere/resolved", yaml, NULL), 0);
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 0, NULL, 0), 0);
	free(yaml);

	/* the placed mesh out of the domain; an open mesh; a bad file; mesh keys on a box */
	snprintf(text, sizeof text,
		 "%s  - {kind: fluid, shape: mesh, path: tet.obj, translate: [1.5, 0, 0]}\n"
		 "  - {kind: fluid, shape: mesh, path: open.obj}\n"
		 "  - {kind: fluid, shape: mesh, path: bad.obj}\n"
		 "  - {kind: fluid, shape: mesh, path: tet.obj, scale: [0, 1, 1]}\n"
		 "  - {kind: fluid, shape: box, min: [0, 0, 0], max: [1, 1, 1], rotate: [0, 0, "
		 "90]}\n",
		 head);
	path = write_cfg("meshbad.yaml", text);
	assert_int_equal(load(&cfg_a, path, NULL), 5);
	char *tmp = strdup(err_text);
	printf("%s", tmp);
	assert_non_null(strstr(tmp, "meshbad.yaml:6:38: error: block 'block0' (blocks.0) is "
				    "outside the domain on axis x: its highest point 2.5 > domain "
				    "max 2\n"));
	assert_non_null(strstr(tmp, "meshbad.yaml:7:38: error: block 'block1' (blocks.1): "));
	assert_non_null(strstr(tmp, "open.obj: the mesh is not closed: 4 open edges"));
	assert_non_null(strstr(tmp, "meshbad.yaml:8:38: error: block 'block2' (blocks.2): "));
	assert_non_null(strstr(tmp, "bad.obj:2: vertex 2 does not exist (1 are defined above "
				    "this face)\n"));
	assert_non_null(
		strstr(tmp, "meshbad.yaml:9:55: error: blocks.3.scale[0] must be > 0, got 0"));
	assert_non_null(strstr(tmp, "meshbad.yaml:10:63: error: 'blocks.4.rotate' does not "
				    "apply to shape 'box'\n"));
	free(tmp);

	snprintf(text, sizeof text,
		 "dimension: 2\ndomain: {min: [0, 0], max: [2, 2]}\nparticles: {spacing: "
		 "0.05}\ntime: {end: 1}\nblocks:\n"
		 "  - {kind: fluid, shape: mesh, path: tet.obj}\n");
	path = write_cfg("mesh2d.yaml", text);
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text, "mesh2d.yaml:6:26: error: block 'block0' (blocks.0): shape "
				      "'mesh' is 3D only (in 2D, a polygon)\n");
}

/* The polygon: its vertices round-trip, a --set replaces them, and each mistake is reported
 * at the list. */
/* shape: file: the path is taken relative to the config file's folder and written absolute
 * into the resolved config (which then names the same file from anywhere); the file's
 * problems are blamed on `path` with the file's own line. */
static void test_config_file_block(void **state)
{
	(void)state;
	write_cfg("water.csv", "x,y,vx,vy\n0.5,0.5,1,0\n0.55,0.5,1,0\n");
	write_cfg("far.csv", "x,y\n0.5,1.5\n");
	const char *path = write_cfg(
		"fileblock.yaml", "dimension: 2\n"
				  "domain: {min: [0, 0], max: [2, 1]}\n"
				  "particles: {spacing: 0.05}\n"
				  "time: {end: 1}\n"
				  "blocks:\n"
				  "  - {name: water, kind: fluid, shape: file, path: water.csv}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	char want[4400];
	snprintf(want, sizeof want, "%.4000s/water.csv", tmp_dir);
	char real[PATH_MAX];
	assert_non_null(realpath(want, real));
	assert_string_equal(cfg_a.blocks[0].path, real);
	char *yaml = config_resolved_yaml(&cfg_a);
	snprintf(want, sizeof want, "    shape: file\n    path: \"%.4000s\"\n", real);
	assert_non_null(strstr(yaml, want));
	/* the resolved text names the same file from another folder */
	assert_int_equal(load_any(&cfg_b, "/elsewhere/resolved", yaml, NULL), 0);
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 0, NULL, 0), 0);
	/* as a checkpoint's stored config it loads even when the file is gone: a restart takes
	 * the particles from the checkpoint */
	assert_int_equal(unlink(real), 0);
	assert_int_equal(load_any(&cfg_b, "ckpt.h5:/Config", yaml, NULL), 0);
	assert_int_equal(load(&cfg_b, path, NULL), 1);
	assert_non_null(strstr(err_text, "water.csv: No such file or directory"));
	write_cfg("water.csv", "x,y,vx,vy\n0.5,0.5,1,0\n0.55,0.5,1,0\n");
	free(yaml);
	assert_int_equal(load(&cfg_b, path, (const char *const[]){ "blocks.0.path=far.csv", NULL }),
			 1);
	assert_non_null(strstr(err_text,
			       "--set blocks.0.path=far.csv: error: block 'water' "
			       "(blocks.0) is outside the domain on axis y: particle 1 of "
			       "the file at 1.5 > domain max 1\n"));
	assert_int_equal(
		load(&cfg_b, path, (const char *const[]){ "blocks.0.path=nothing.csv", NULL }), 1);
	assert_non_null(strstr(err_text, "nothing.csv: No such file or directory"));
}

/* shell, subtract and kind void: their own checks; subtract in the resolved text. */
static void test_config_shell_subtract_void(void **state)
{
	(void)state;
	const char *path = write_cfg(
		"cut.yaml",
		"dimension: 2\n"
		"domain: {min: [0, 0], max: [2, 1]}\n"
		"particles: {spacing: 0.05}\n"
		"time: {end: 1}\n"
		"blocks:\n"
		"  - {name: hole, kind: void, shape: sphere, center: [1, 0.5], radius: 0.2}\n"
		"  - {name: tank, kind: solid, shape: box, min: [0, 0], max: [2, 1], shell: 2}\n"
		"  - {name: water, kind: fluid, shape: box, min: [0.1, 0.1], max: [1, 0.5],\n"
		"     subtract: [hole, tank]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	assert_int_equal(cfg_a.blocks[0].kind, CONFIG_BLOCK_VOID);
	assert_int_equal(cfg_a.blocks[1].shell, 2);
	assert_int_equal(cfg_a.blocks[2].subtract.n, 2);
	assert_string_equal(cfg_a.blocks[2].subtract.name[1], "tank");
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_non_null(strstr(yaml, "    shell: 2\n"));
	assert_non_null(strstr(yaml, "    subtract: [\"hole\", \"tank\"]\n"));
	assert_non_null(strstr(yaml, "    subtract: []\n"));
	free(yaml);
	check_round_trip_and_set(&cfg_a, &cfg_b, path, "blocks.2.subtract=[hole]", 0,
				 "blocks.2.subtract");

	write_cfg("pts.csv", "x,y\n0.5,0.5\n");
	path = write_cfg(
		"cutbad.yaml",
		"dimension: 2\n"
		"domain: {min: [0, 0], max: [2, 1]}\n"
		"particles: {spacing: 0.05}\n"
		"time: {end: 1}\n"
		"blocks:\n"
		"  - {name: a, kind: fluid, shape: box, min: [0, 0], max: [1, 1], subtract: [b, "
		"a]}\n"
		"  - {name: b, kind: solid, shape: box, min: [1, 0], max: [2, 1], shell: -1}\n"
		"  - {name: c, kind: fluid, shape: box, min: [1, 0], max: [2, 1], subtract: [b, "
		"b]}\n"
		"  - {name: d, kind: fluid, shape: box, min: [1, 0], max: [2, 1], subtract: b}\n"
		"  - {name: e, kind: void, shape: file, path: pts.csv, shell: 1, subtract: [a]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 7);
	assert_string_equal(
		err_text,
		"cutbad.yaml:6:76: error: block 'a' (blocks.0): subtract names 'a', which is no "
		"other block\n"
		"cutbad.yaml:7:73: error: blocks.1.shell must be >= 0, got -1\n"
		"cutbad.yaml:8:80: error: blocks.2.subtract[1]: 'b' twice\n"
		"cutbad.yaml:9:76: error: blocks.3.subtract: expected a list of at most 8 block "
		"names, got 'b'\n"
		"cutbad.yaml:10:21: error: block 'e' (blocks.4): a file block of kind 'void' would "
		"do nothing (its particles claim no volume)\n"
		"cutbad.yaml:10:62: error: block 'e' (blocks.4): shell does not apply to shape "
		"'file'\n"
		"cutbad.yaml:10:75: error: block 'e' (blocks.4): subtract does not apply to shape "
		"'file'\n");
}

/* blocks.<i>.motion: a sub-mapping of a block, its keys gated by motion.type (each type's own,
 * an error elsewhere, not written out); the resolved text loads back the same; a table path
 * made absolute; --set reaches the sub-keys; every mistake reported where it is. */
static void test_config_motion(void **state)
{
	(void)state;
	write_cfg("piston.csv", "t, x, y\n0, 0, 0\n1, 0.1, 0\n");
	const char *path = write_cfg(
		"motion.yaml",
		"dimension: 2\n"
		"domain: {min: [-1, 0], max: [3, 1]}\n"
		"particles: {spacing: 0.05}\n"
		"time: {end: 1}\n"
		"blocks:\n"
		"  - {name: water, kind: fluid, shape: box, min: [0.2, 0], max: [1, 0.5]}\n"
		"  - name: piston\n"
		"    kind: solid\n"
		"    shape: box\n"
		"    min: [0, 0]\n"
		"    max: [0.2, 0.8]\n"
		"    motion: {type: oscillate, amplitude: [0.05, 0], period: 1.5, ramp: 1}\n"
		"  - name: flap\n"
		"    kind: solid\n"
		"    shape: box\n"
		"    min: [2, 0]\n"
		"    max: [2.1, 0.5]\n"
		"    motion:\n"
		"      type: rotate\n"
		"      center: [2.05, 0]\n"
		"      angle: 0.1\n"
		"      period: 2\n"
		"  - {name: sled, kind: solid, shape: box, min: [1.2, 0], max: [1.4, 0.1],\n"
		"     motion: {type: table, path: piston.csv}}\n"
		"  - {name: floor, kind: solid, shape: box, min: [-1, 0], max: [3, 0.05]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	const struct config_motion *m = &cfg_a.blocks[1].motion;
	assert_int_equal(m->type, CONFIG_MOTION_OSCILLATE);
	assert_true(m->amplitude[0] == 0.05 && m->period == 1.5 && m->ramp == 1.0);
	assert_true(m->angle == 0.0 && m->path[0] == '\0'); /* not its type's: zero */
	assert_int_equal(cfg_a.blocks[2].motion.type, CONFIG_MOTION_ROTATE);
	assert_true(cfg_a.blocks[2].motion.center[0] == 2.05);
	assert_true(cfg_a.blocks[3].motion.path[0] == '/');
	assert_non_null(strstr(cfg_a.blocks[3].motion.path, "/piston.csv"));
	assert_int_equal(cfg_a.blocks[4].motion.type, CONFIG_MOTION_NONE);
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_non_null(strstr(yaml, "    motion:\n      type: oscillate\n      amplitude: "
				     "[0.05, 0]\n      period: 1.5\n      phase: 0\n      ramp: "
				     "1\n  - name: \"flap\""));
	assert_non_null(strstr(yaml, "    motion:\n      type: none\n"));
	assert_null(strstr(yaml, "axis")); /* 3D only */
	free(yaml);
	/* (a scene key: a restart may not change it) */
	check_round_trip_and_set(&cfg_a, &cfg_b, path, "blocks.1.motion.period=2", 1,
				 "blocks.1.motion.period");

	write_cfg("bad.csv", "t, x, y\n0, 0, 0\n0, 1, 0\n");
	path = write_cfg(
		"motionbad.yaml",
		"dimension: 2\n"
		"domain: {min: [0, 0], max: [2, 1]}\n"
		"particles: {spacing: 0.05}\n"
		"time: {end: 1}\n"
		"blocks:\n"
		"  - {name: w, kind: fluid, shape: box, min: [0.5, 0], max: [1, 0.5],\n"
		"     motion: {type: oscillate, amplitude: [0.1, 0], period: 1}}\n"
		"  - {name: a, kind: solid, shape: box, min: [0, 0], max: [0.2, 1],\n"
		"     motion: {type: oscillate, amplitude: [0.1, 0], period: 1, path: x.csv}}\n"
		"  - {name: b, kind: solid, shape: box, min: [1.5, 0], max: [1.6, 1],\n"
		"     motion: {type: rotate, angle: 0.1, period: 0, axis: [0, 1], phse: 1}}\n"
		"  - {name: c, kind: solid, shape: box, min: [1, 0], max: [1.1, 1],\n"
		"     motion: {type: table, path: bad.csv}}\n"
		"  - {name: d, kind: solid, shape: box, min: [1.2, 0], max: [1.3, 1],\n"
		"     motion: {type: oscillate, amplitude: [0, 0], period: 1}}\n"
		"  - {name: e, kind: solid, shape: box, min: [1.3, 0], max: [1.4, 1], motion: "
		"swing}\n"
		"  - {name: f, kind: solid, shape: box, min: [1.4, 0], max: [1.5, 1],\n"
		"     motion: {amplitude: [0.1, 0]}}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 11);
	assert_string_equal(
		err_text,
		"motionbad.yaml:7:21: error: block 'w' (blocks.0): motion applies to solid "
		"blocks only (fluid moves by its own dynamics; a void block has no particles)\n"
		"motionbad.yaml:9:43: error: block 'a' (blocks.1) is outside the domain on axis x: "
		"with its motion, its lowest point -0.1 < domain min 0\n"
		"motionbad.yaml:9:64: error: 'blocks.1.motion.path' does not apply to "
		"motion.type 'oscillate'\n"
		"motionbad.yaml:11:14: error: missing required key 'blocks.2.motion.center'\n"
		"motionbad.yaml:11:49: error: blocks.2.motion.period must be > 0, got 0\n"
		"motionbad.yaml:11:52: error: 'blocks.2.motion.axis' applies in 3D only\n"
		"motionbad.yaml:11:66: error: unknown key 'phse' in 'blocks.2.motion' (did you "
		"mean 'phase'?)\n"
		"motionbad.yaml:13:34: error: block 'c' (blocks.3): bad.csv:3: t = 0 is not after "
		"the row before's 0\n"
		"motionbad.yaml:15:43: error: block 'd' (blocks.4): motion.amplitude is zero: the "
		"block would not move (motion.type none)\n"
		"motionbad.yaml:16:78: error: blocks.5.motion: expected a mapping, got 'swing'\n"
		"motionbad.yaml:18:15: error: 'blocks.6.motion.amplitude' does not apply to "
		"motion.type 'none'\n");
}

/* output.gauges: a list of mappings like the blocks (loader, resolved text, --set, config_diff)
 * with its own checks: names that can head a CSV column, points inside the domain. */
static void test_config_gauges(void **state)
{
	(void)state;
	const char *path = write_cfg(
		"gauges.yaml", "dimension: 2\n"
			       "domain: {min: [0, 0], max: [2, 1]}\n"
			       "particles: {spacing: 0.05}\n"
			       "time: {end: 1}\n"
			       "output:\n"
			       "  gauges_interval: 0.02\n"
			       "  gauges:\n"
			       "    - {name: p_wall, type: pressure, point: [1.95, 0.05]}\n"
			       "    - {type: height, point: [1, 0]}\n"
			       "blocks:\n"
			       "  - {kind: fluid, shape: box, min: [0, 0], max: [0.5, 0.5]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	assert_int_equal(cfg_a.n_gauges, 2);
	assert_string_equal(cfg_a.gauges[0].name, "p_wall");
	assert_string_equal(cfg_a.gauges[1].name, "gauge1");
	assert_int_equal(cfg_a.gauges[1].type, CONFIG_GAUGE_HEIGHT);
	assert_true(cfg_a.gauges[0].point[0] == 1.95 && cfg_a.gauges[1].point[1] == 0.0);
	assert_true(cfg_a.gauges_interval == 0.02);
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_non_null(strstr(yaml, "  gauges_interval: 0.02\n"
				     "  gauges:\n"
				     "    - name: \"p_wall\"\n"
				     "      type: pressure\n"
				     "      point: [1.95, 0.05]\n"
				     "    - name: \"gauge1\"\n"
				     "      type: height\n"
				     "      point: [1, 0]\n"
				     "checkpoint:\n"));
	assert_int_equal(load_any(&cfg_b, "resolved", yaml, NULL), 0);
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 0, NULL, 0), 0);
	free(yaml);

	/* --set appends and edits gauges; config_diff names what changed, and only the
	 * interval may change on restart */
	char keys[4][128];
	assert_int_equal(load(&cfg_b, path,
			      (const char *const[]){ "output.gauges.1.point=[1.5,0]",
						     "output.gauges.2.type=pressure",
						     "output.gauges.2.point=[1,0.2]",
						     "output.gauges_interval=0.5", NULL }),
			 0);
	assert_int_equal(cfg_b.n_gauges, 3);
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 1, keys, 4), 2);
	assert_string_equal(keys[0], "output.gauges.1.point");
	assert_string_equal(keys[1], "output.gauges");
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 0, keys, 4), 3);
	assert_string_equal(keys[0], "output.gauges_interval");
	/* none at all: an empty list, written as such */
	assert_int_equal(load(&cfg_b, path, (const char *const[]){ "output.gauges=[]", NULL }), 0);
	assert_int_equal(cfg_b.n_gauges, 0);
	yaml = config_resolved_yaml(&cfg_b);
	assert_non_null(strstr(yaml, "  gauges: []\n"));
	free(yaml);

	path = write_cfg("gaugesbad.yaml",
			 "dimension: 2\n"
			 "domain: {min: [0, 0], max: [2, 1]}\n"
			 "particles: {spacing: 0.05}\n"
			 "time: {end: 1}\n"
			 "output:\n"
			 "  gauges:\n"
			 "    - {name: a, type: pressure, point: [1, 0.5]}\n"
			 "    - {name: a, type: height, point: [1, 0]}\n"
			 "    - {name: \"p 1\", type: pressure, point: [1, 0.5]}\n"
			 "    - {name: step, type: pressure, point: [1, 0.5]}\n"
			 "    - {type: pressure, point: [2.5, 0.5]}\n"
			 "    - {type: height, point: [1, 1]}\n"
			 "    - {type: level, point: [1, 1], colour: red}\n"
			 "    - {point: [1, 0.5]}\n"
			 "    - [1, 0.5]\n"
			 "blocks:\n"
			 "  - {kind: fluid, shape: box, min: [0, 0], max: [0.5, 0.5]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 9);
	assert_string_equal(
		err_text,
		"gaugesbad.yaml:8:14: error: output.gauges.1.name 'a' is the name of "
		"output.gauges.0 too\n"
		"gaugesbad.yaml:9:14: error: output.gauges.2.name 'p 1': use letters, digits, '_', "
		"'-' and '.' only (it heads a column of gauges.csv)\n"
		"gaugesbad.yaml:10:14: error: output.gauges.3.name 'step' is taken by a column of "
		"gauges.csv\n"
		"gaugesbad.yaml:11:31: error: gauge 'gauge4' (output.gauges.4) is outside the "
		"domain on axis x: point 2.5 > domain max 2\n"
		"gaugesbad.yaml:12:29: error: gauge 'gauge5' (output.gauges.5): a height gauge's "
		"point is the foot of its vertical line, below domain.max on axis y\n"
		"gaugesbad.yaml:13:14: error: output.gauges.6.type must be one of pressure, "
		"height; got 'level'\n"
		"gaugesbad.yaml:13:36: error: unknown key 'colour' in 'output.gauges.6'\n"
		"gaugesbad.yaml:14:7: error: missing required key 'output.gauges.7.type'\n"
		"gaugesbad.yaml:15:7: error: output.gauges.8: expected a mapping, got a list\n");
}

static void test_config_polygon(void **state)
{
	(void)state;
	const char *path = write_cfg(
		"poly.yaml", "dimension: 2\n"
			     "domain: {min: [0, 0], max: [2, 2]}\n"
			     "particles: {spacing: 0.02}\n"
			     "time: {end: 1}\n"
			     "blocks:\n"
			     "  - kind: fluid\n"
			     "    shape: polygon\n"
			     "    vertices: [[0.2, 0.2], [1.2, 0.2], [1.2, 0.6], [0.6, 0.6],\n"
			     "               [0.6, 1.4], [0.2, 1.4]]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	const struct config_polygon *pg = &cfg_a.blocks[0].polygon;
	assert_int_equal(pg->n, 6);
	assert_true(pg->xy[3][0] == 0.6 && pg->xy[5][1] == 1.4 && pg->xy[6][0] == 0.0);
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_non_null(strstr(yaml, "    vertices: [[0.2, 0.2], [1.2, 0.2], [1.2, 0.6], [0.6, "
				     "0.6], [0.6, 1.4], [0.2, 1.4]]\n"));
	assert_int_equal(load_any(&cfg_b, "resolved", yaml, NULL), 0);
	assert_memory_equal(&cfg_a.blocks[0].polygon, &cfg_b.blocks[0].polygon,
			    sizeof cfg_a.blocks[0].polygon);
	free(yaml);
	assert_int_equal(
		load(&cfg_b, path,
		     (const char *const[]){ "blocks.0.vertices=[[0,0],[1,0],[0,1]]", NULL }),
		0);
	assert_int_equal(cfg_b.blocks[0].polygon.n, 3);
	assert_true(cfg_b.blocks[0].polygon.xy[3][0] == 0.0);

	path = write_cfg(
		"polybad.yaml",
		"dimension: 2\n"
		"domain: {min: [0, 0], max: [2, 2]}\n"
		"particles: {spacing: 0.02}\n"
		"time: {end: 1}\n"
		"blocks:\n"
		"  - {kind: fluid, shape: polygon, vertices: [[0, 0], [1, 1], [1, 0], [0, 1]]}\n"
		"  - {kind: fluid, shape: polygon, vertices: [[0, 0], [1, 0]]}\n"
		"  - {kind: fluid, shape: polygon, vertices: [[0, 0], [1, 0], [1, 0], [0, 1]]}\n"
		"  - {kind: fluid, shape: polygon, vertices: [[0, 0], [1, 0], [2, 0]]}\n"
		"  - {kind: fluid, shape: polygon, vertices: [[0, 0], [3, 0], [0, 1]]}\n"
		"  - {kind: fluid, shape: polygon, vertices: [[0, 0], [1, 0], [0, 1, 2]]}\n"
		"  - {kind: fluid, shape: polygon, vertices: [[0, 0], [2, 0], [1, 2], [1, 0]]}\n"
		"  - {kind: fluid, shape: polygon}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 8);
	assert_string_equal(
		err_text,
		"polybad.yaml:6:45: error: blocks.0.vertices: edges 0-1 and 2-3 cross or touch: a "
		"polygon's edges may meet only at their shared corners\n"
		"polybad.yaml:7:45: error: blocks.1.vertices: expected a list of 3 to 128 [x, y] "
		"points, got a list of 2\n"
		"polybad.yaml:8:45: error: blocks.2.vertices: vertices 1 and 2 are the same point\n"
		"polybad.yaml:9:45: error: blocks.3.vertices enclose no area\n"
		"polybad.yaml:10:45: error: block 'block4' (blocks.4) is outside the domain on "
		"axis "
		"x: a vertex 3 > domain max 2\n"
		"polybad.yaml:11:62: error: blocks.5.vertices[2]: expected a point [x, y], got a "
		"list of 3\n"
		"polybad.yaml:12:45: error: blocks.6.vertices: edges 0-1 and 2-3 cross or touch: a "
		"polygon's edges may meet only at their shared corners\n"
		"polybad.yaml:13:5: error: missing key 'blocks.7.vertices' (required for shape "
		"'polygon')\n");

	path = write_cfg("poly3d.yaml",
			 "dimension: 3\n"
			 "domain: {min: [0, 0, 0], max: [2, 2, 2]}\n"
			 "particles: {spacing: 0.02}\n"
			 "time: {end: 1}\n"
			 "blocks:\n"
			 "  - {kind: fluid, shape: box, min: [0, 0, 0], max: [1, 1, 1]}\n"
			 "  - {kind: fluid, shape: polygon, vertices: [[0, 0], [1, 0], [0, 1]]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text, "poly3d.yaml:7:26: error: block 'block1' (blocks.1): shape "
				      "'polygon' is 2D only (a 3D block needs a cylinder, a sphere "
				      "or a box)\n");
}

static void test_config_no_fluid_block(void **state)
{
	(void)state;
	const char *path = write_cfg("nofluid.yaml",
				     "dimension: 2\n"
				     "domain: {min: [0, 0], max: [4, 3]}\n"
				     "particles: {spacing: 0.02}\n"
				     "time: {end: 1}\n"
				     "blocks:\n"
				     "  - {kind: solid, shape: box, min: [0, 0], max: [4, 1]}\n");
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text, "nofluid.yaml:6:3: error: no fluid block: at least one block "
				      "needs kind 'fluid'\n");

	path = write_cfg("noblocks.yaml", "dimension: 2\n"
					  "domain: {min: [0, 0], max: [4, 3]}\n"
					  "particles: {spacing: 0.02}\n"
					  "time: {end: 1}\n"
					  "blocks: []\n");
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	assert_string_equal(err_text,
			    "noblocks.yaml:5:9: error: no fluid block: at least one block "
			    "needs kind 'fluid'\n");
}

static void test_config_too_many_blocks(void **state)
{
	(void)state;
	char text[16384];
	int n = snprintf(text, sizeof(text),
			 "dimension: 2\n"
			 "domain: {min: [0, 0], max: [4, 3]}\n"
			 "particles: {spacing: 0.02}\n"
			 "time: {end: 1}\n"
			 "blocks:\n");
	for (int i = 0; i < CONFIG_MAX_BLOCKS + 1; i++)
		n += snprintf(text + n, sizeof(text) - (size_t)n,
			      "  - {kind: fluid, shape: box, min: [0, 0], max: [1, 1]}\n");
	const char *path = write_cfg("many.yaml", text);
	assert_int_equal(load(&cfg_a, path, NULL), 1);
	char want[128];
	snprintf(want, sizeof(want), "many.yaml:6:3: error: too many blocks (%d, at most %d)\n",
		 CONFIG_MAX_BLOCKS + 1, CONFIG_MAX_BLOCKS);
	assert_string_equal(err_text, want);
}

static void test_config_solid_thin_warning(void **state)
{
	(void)state;
	const char *path =
		write_cfg("thin.yaml", "dimension: 2\n"
				       "domain: {min: [0, 0], max: [4, 3]}\n"
				       "particles: {spacing: 0.02, support_factor: 2.5}\n"
				       "time: {end: 1}\n"
				       "blocks:\n"
				       "  - {kind: fluid, shape: box, min: [0, 0.1], max: [1, 1]}\n"
				       "  - name: floor\n"
				       "    kind: solid\n"
				       "    shape: box\n"
				       "    min: [0, 0]\n"
				       "    max: [4, 0.04]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	assert_string_equal(err_text, "thin.yaml:7:5: warning: solid block 'floor' (blocks.1) is "
				      "0.04 thick on axis y, thinner than the kernel support h = "
				      "0.05: fluid may leak through it\n");
}

/* A check of two keys whose first is a default blames the second: a --set, not the file's
 * first line (issue 19: "file:3:1: warning: solver.loop fused ..."). */
static void test_config_cross_check_blames_the_set(void **state)
{
	(void)state;
	const char *path = write_cfg("blame.yaml", valid_2d);
	const char *const sets[] = { "solver.loop=fused", NULL };
	assert_int_equal(load(&cfg_a, path, sets), 0);
	assert_non_null(strstr(err_text, "--set solver.loop=fused: warning: solver.loop fused "
					 "above time.safety 0.1"));
	assert_null(strstr(err_text, "blame.yaml:"));
	const char *const sets2[] = { "physics.eos.max_speed=0", "physics.eos.sound_speed=0",
				      NULL };
	assert_int_not_equal(load(&cfg_a, path, sets2), 0);
	assert_non_null(strstr(err_text, "--set physics.eos.sound_speed=0: error: "));
}

/* An inviscid scene with the muller kernels (the default) is warned about, with the reason;
 * the same scene with a kernel that conserves energy, or with viscosity, is not. */
static void test_config_inviscid_muller_warning(void **state)
{
	(void)state;
	const char *path = write_cfg("inviscid.yaml", valid_2d);
	const char *const none[] = { "physics.viscosity.type=none", NULL };
	assert_int_equal(load(&cfg_a, path, none), 0);
	assert_non_null(strstr(err_text, "--set physics.viscosity.type=none: warning: "
					 "physics.kernel muller without viscosity does not "
					 "conserve energy"));
	const char *const zero_mu[] = { "physics.viscosity.type=muller", "physics.viscosity.mu=0",
					"physics.kernel=muller", NULL };
	assert_int_equal(load(&cfg_a, path, zero_mu), 0);
	assert_non_null(strstr(err_text, "--set physics.kernel=muller: warning: physics.kernel "
					 "muller without viscosity"));
	const char *const cubic[] = { "physics.viscosity.type=none", "physics.kernel=cubic_spline",
				      NULL };
	assert_int_equal(load(&cfg_a, path, cubic), 0);
	assert_null(strstr(err_text, "conserve energy"));
	const char *const viscous[] = { "physics.viscosity.type=artificial",
					"physics.viscosity.alpha=0.1", NULL };
	assert_int_equal(load(&cfg_a, path, viscous), 0);
	assert_null(strstr(err_text, "conserve energy"));
}

/* Errors of every kind in one file are all reported, in file order. */
static void test_config_many_errors_sorted(void **state)
{
	(void)state;
	const char *path = write_cfg("many_errors.yaml", "dimension: 2\n"
							 "blocks:\n"
							 "  - kind: fluid\n"
							 "    shape: box\n"
							 "    min: [0, 0]\n"
							 "    max: [1, 1]\n"
							 "    radius: 1\n"
							 "domain:\n"
							 "  min: [0, 0]\n"
							 "  max: [4, 3]\n"
							 "particles:\n"
							 "  spacng: 0.02\n"
							 "time:\n"
							 "  end: 0\n"
							 "  safety: x\n"
							 "output:\n"
							 "  progress_interval: 1\n"
							 "  progress_interval: 2\n");
	assert_int_equal(load(&cfg_a, path, (const char *const[]){ "time.dt=-1", NULL }), 7);
	assert_string_equal(
		err_text,
		"many_errors.yaml:7:5: error: 'blocks.0.radius' does not apply to shape 'box'\n"
		"many_errors.yaml:12:3: error: unknown key 'spacng' in 'particles' (did you mean "
		"'spacing'?)\n"
		"many_errors.yaml:12:3: error: missing required key 'particles.spacing'\n"
		"many_errors.yaml:14:8: error: time.end must be > 0, got 0\n"
		"many_errors.yaml:15:11: error: time.safety: expected a number, got 'x'\n"
		"many_errors.yaml:18:3: error: duplicate key 'output.progress_interval' (first "
		"defined at line 17)\n"
		"--set time.dt=-1: error: time.dt must be >= 0, got -1\n");
}

static void test_config_set_overrides(void **state)
{
	(void)state;
	struct config *c = &cfg_a;
	const char *path = write_cfg("over.yaml", valid_2d);
	const char *const sets[] = {
		"time.end=0.5",
		"domain.max=[5,4]",
		"physics.eos.type=linear",
		"physics.viscosity.mu=2",
		"output.dir=out/x=y",
		"blocks.0.max=[2, 2]",
		"blocks.1.kind=fluid",
		/* a third block, built key by key */
		"blocks.2.kind=solid",
		"blocks.2.shape=sphere",
		"blocks.2.center=[3, 2]",
		"blocks.2.radius=0.5",
		NULL,
	};
	assert_int_equal(load(c, path, sets), 0);
	assert_string_equal(err_text, "");
	assert_true(c->t_end == 0.5);
	assert_true(c->domain_max[0] == 5 && c->domain_max[1] == 4 && c->domain_max[2] == 0);
	assert_int_equal(c->eos, CONFIG_EOS_LINEAR);
	assert_true(c->viscosity_mu == 2);
	assert_string_equal(c->output_dir, "out/x=y");
	assert_true(c->blocks[0].max[0] == 2 && c->blocks[0].max[1] == 2);
	assert_int_equal(c->blocks[1].kind, CONFIG_BLOCK_FLUID);
	assert_int_equal(c->n_blocks, 3);
	assert_int_equal(c->blocks[2].shape, CONFIG_SHAPE_SPHERE);
	assert_true(c->blocks[2].radius == 0.5 && c->blocks[2].center[0] == 3);
	assert_string_equal(c->blocks[2].name, "block2");

	/* the last of two overrides of one key wins; sections missing from the file are made */
	assert_int_equal(load(c, path,
			      (const char *const[]){ "time.end=2", "time.end=3",
						     "solver.loop=fused", NULL }),
			 0);
	assert_true(c->t_end == 3);
	assert_int_equal(c->loop, CONFIG_LOOP_FUSED);
}

static void test_config_set_bad_value(void **state)
{
	(void)state;
	const char *path = write_cfg("setbad.yaml", valid_2d);
	const char *const sets[] = {
		"time.dt=abc",
		"domain.max=[4]",
		"physics.eos.type=tiat",
		"blocks.0.radius=1",
		"time.end=[1,",
		"time.safety=",
		"noequals",
		NULL,
	};
	assert_int_equal(load(&cfg_a, path, sets), 7);
	assert_string_equal(
		err_text,
		"--set time.dt=abc: error: time.dt: expected a number, got 'abc'\n"
		"--set domain.max=[4]: error: domain.max: expected a list of 2 numbers, got a list "
		"of 1\n"
		"--set physics.eos.type=tiat: error: physics.eos.type must be one of linear, tait; "
		"got 'tiat' (did you mean 'tait'?)\n"
		"--set blocks.0.radius=1: error: 'blocks.0.radius' does not apply to shape 'box'\n"
		"--set time.end=[1,: error: cannot parse the value: did not find expected node "
		"content\n"
		"--set time.safety=: error: time.safety: expected a number, got nothing\n"
		"--set noequals: error: expected KEY=VALUE, as in --set time.end=0.5\n");
}

static void test_config_set_unknown_key(void **state)
{
	(void)state;
	const char *path = write_cfg("setunknown.yaml", valid_2d);
	const char *const sets[] = {
		"time.ned=1",   "phisics.eos.type=tait", "blocks.7.kind=fluid",
		"time.end.x=1", "blocks.0.radus=1",      "a..b=1",
		NULL,
	};
	assert_int_equal(load(&cfg_a, path, sets), 6);
	assert_string_equal(
		err_text,
		"--set time.ned=1: error: unknown key 'ned' in 'time' (did you mean 'end'?)\n"
		"--set phisics.eos.type=tait: error: unknown key 'phisics' at the top level (did "
		"you mean 'physics'?)\n"
		"--set blocks.7.kind=fluid: error: 'blocks' is a list of 2: expected an index from "
		"0 to 2, got '7'\n"
		"--set time.end.x=1: error: cannot set 'time.end.x': 'time.end' is not a mapping\n"
		"--set blocks.0.radus=1: error: unknown key 'radus' in 'blocks.0' (did you mean "
		"'radius'?)\n"
		"--set a..b=1: error: empty component in key 'a..b'\n");
}

/* Resolved YAML, written out and loaded again, gives the same struct config bit for bit. */
static void roundtrip(const char *name, const char *text, const char *const *sets)
{
	const char *path = write_cfg(name, text);
	assert_int_equal(load(&cfg_a, path, sets), 0);
	char *yaml = config_resolved_yaml(&cfg_a);
	char rname[128];
	snprintf(rname, sizeof(rname), "resolved_%s", name);
	const char *rpath = write_cfg(rname, yaml);
	if (load(&cfg_b, rpath, NULL) != 0)
		fail_msg("resolved YAML of %s does not load:\n%s\n%s", name, err_text, yaml);

	/* the resolved config of the reload is the same text */
	char *yaml2 = config_resolved_yaml(&cfg_b);
	const char *body = strchr(strchr(yaml, '\n') + 1, '\n');
	const char *body2 = strchr(strchr(yaml2, '\n') + 1, '\n');
	assert_string_equal(body, body2);

	memset(cfg_a.path, 0, sizeof(cfg_a.path));
	memset(cfg_b.path, 0, sizeof(cfg_b.path));
	for (int i = 0; i < CONFIG_MAX_BLOCKS; i++) {
		cfg_a.blocks[i].line = cfg_a.blocks[i].col = 0;
		cfg_b.blocks[i].line = cfg_b.blocks[i].col = 0;
	}
	assert_memory_equal(&cfg_a, &cfg_b, sizeof(cfg_a));
	free(yaml);
	free(yaml2);
}

static void test_config_resolved_yaml_roundtrip(void **state)
{
	(void)state;
	roundtrip("rt_valid.yaml", valid_2d, NULL);
	roundtrip(
		"rt_awkward.yaml",
		"dimension: 3\n"
		"domain: {min: [-0.1, -1e-300, 0], max: [0.30000000000000004, 1, 2]}\n"
		"particles: {spacing: 0.0123456789012345678}\n"
		"physics: {gravity: [-0.0, 5e-324, 1.7976931348623157e308],\n"
		"          eos: {clamp_negative: no, type: linear}}\n"
		"time: {end: 0.333333333333333333, dt: 1e-7}\n"
		"output: {dir: \"out/with \\\"quotes\\\" and \\\\ and \\t tab: # not a comment\"}\n"
		"blocks:\n"
		"  - {name: \"drop: one\", kind: fluid, shape: sphere, center: [0.1, 0.5, 1],\n"
		"     radius: 0.1, velocity: [0.1, 0.2, 0.3]}\n"
		"  - {name: 'yes', kind: solid, shape: box, min: [0, 0, 0], max: [0.3, 1, 0.1]}\n",
		NULL);
	roundtrip("rt_sets.yaml", valid_2d,
		  (const char *const[]){ "physics.viscosity.type=none", "time.safety=0.1",
					 "blocks.1.velocity=[0.1, -2.5]", NULL });

	/* -0.0 and the smallest denormal survive with their bits */
	const char *path = write_cfg(
		"rt_bits.yaml", "dimension: 2\n"
				"domain: {min: [0, 0], max: [1, 1]}\n"
				"particles: {spacing: 0.1}\n"
				"physics: {gravity: [-0.0, 5e-324]}\n"
				"time: {end: 1}\n"
				"blocks: [{kind: fluid, shape: box, min: [0, 0], max: [1, 1]}]\n");
	assert_int_equal(load(&cfg_a, path, NULL), 0);
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_non_null(strstr(yaml, "  gravity: [-0, 5e-324]\n"));
	assert_non_null(strstr(yaml, "  viscosity:\n    type: muller\n    mu: 0.1\n"));
	free(yaml);
}

/* Every key of the schema, written out here independently of the tables in config_schema.c. */
static const char *const all_keys[] = {
	"dimension",
	"domain.min",
	"domain.max",
	"particles.spacing",
	"particles.support_factor",
	"physics.rest_density",
	"physics.eos.type",
	"physics.eos.stiffness",
	"physics.eos.sound_speed",
	"physics.eos.gamma",
	"physics.eos.clamp_negative",
	"physics.viscosity.type",
	"physics.viscosity.mu",
	"physics.gravity",
	"solver.loop",
	"time.end",
	"time.dt",
	"time.safety",
	"time.dt_max",
	"output.dir",
	"output.snapshot_interval",
	"output.diagnostics_interval",
	"output.progress_interval",
	"checkpoint.every_steps",
	"checkpoint.interval",
	"checkpoint.every_wall_minutes",
	"checkpoint.keep",
	"checkpoint.at_end",
	"run.max_wall_time",
	"blocks.<i>.name",
	"blocks.<i>.kind",
	"blocks.<i>.shape",
	"blocks.<i>.min",
	"blocks.<i>.max",
	"blocks.<i>.center",
	"blocks.<i>.radius",
	"blocks.<i>.velocity",
};

static void test_config_markdown_mentions_every_key(void **state)
{
	(void)state;
	char *md = config_reference_markdown();
	for (size_t i = 0; i < sizeof(all_keys) / sizeof(all_keys[0]); i++) {
		char row[96];
		snprintf(row, sizeof(row), "| `%s` |", all_keys[i]);
		if (!strstr(md, row))
			fail_msg("docs lack a row for %s", all_keys[i]);
	}
	/* the keys that may change on restart are marked, and only they */
	for (size_t i = 0; i < sizeof(all_keys) / sizeof(all_keys[0]); i++) {
		char row[96];
		snprintf(row, sizeof(row), "| `%s` |", all_keys[i]);
		const char *start = strstr(md, row), *end = strchr(start, '\n');
		const char *mark = strstr(start, "| may change |");
		bool restartable = strcmp(all_keys[i], "time.end") == 0 ||
				   strncmp(all_keys[i], "output.", 7) == 0 ||
				   strncmp(all_keys[i], "checkpoint.", 11) == 0 ||
				   strcmp(all_keys[i], "run.max_wall_time") == 0;
		if (restartable != (mark && mark < end))
			fail_msg("%s should %sbe marked 'may change'", all_keys[i],
				 restartable ? "" : "not ");
	}
	static const char *const choices[] = { "`linear`",   "`tait`",  "`none`",  "`muller`",
					       "`two_pass`", "`fused`", "`fluid`", "`solid`",
					       "`box`",      "`sphere`" };
	for (size_t i = 0; i < sizeof(choices) / sizeof(choices[0]); i++)
		assert_non_null(strstr(md, choices[i]));

	/* and the resolved YAML of a scene with a box and a sphere holds every key */
	assert_int_equal(load(&cfg_a, write_cfg("keys.yaml", valid_2d),
			      (const char *const[]){ "blocks.2={kind: fluid, shape: sphere, "
						     "center: [2, 2], radius: 0.5}",
						     NULL }),
			 0);
	char *yaml = config_resolved_yaml(&cfg_a);
	for (size_t i = 0; i < sizeof(all_keys) / sizeof(all_keys[0]); i++) {
		const char *leaf = strrchr(all_keys[i], '.');
		char line[64];
		snprintf(line, sizeof(line), "%c%s: ", leaf ? ' ' : '\n',
			 leaf ? leaf + 1 : all_keys[i]);
		if (!strstr(yaml, line))
			fail_msg("resolved YAML lacks %s", all_keys[i]);
	}
	free(yaml);
	free(md);
}

/* The example at the top of the reference is a valid config. */
static void test_config_markdown_example_loads(void **state)
{
	(void)state;
	char *md = config_reference_markdown();
	char *start = strstr(md, "```yaml\n");
	assert_non_null(start);
	start += strlen("```yaml\n");
	char *end = strstr(start, "```");
	assert_non_null(end);
	*end = '\0';
	assert_int_equal(load(&cfg_a, write_cfg("example.yaml", start), NULL), 0);
	assert_string_equal(err_text, "");
	assert_int_equal(cfg_a.n_blocks, 3);
	free(md);
}

/* docs/config.md is the generated text (run from the repository root, as `make test` does). */
static void test_config_docs_up_to_date(void **state)
{
	(void)state;
	FILE *f = fopen("docs/config.md", "rb");
	if (!f)
		skip();
	char *md = config_reference_markdown();
	size_t n = strlen(md);
	char *disk = malloc(n + 2);
	size_t got = fread(disk, 1, n + 1, f);
	fclose(f);
	disk[got] = '\0';
	if (got != n || memcmp(disk, md, n) != 0)
		fail_msg("docs/config.md is stale: regenerate it with `make docs`");
	free(disk);
	free(md);
}

/* The checkpoint and run keys: explicit values, and their bounds. */
static void test_config_checkpoint_keys(void **state)
{
	(void)state;
	const char *path = write_cfg("ckpt.yaml", valid_2d);
	assert_int_equal(
		load(&cfg_a, path,
		     (const char *const[]){ "checkpoint={every_steps: 100, interval: 0.25, "
					    "every_wall_minutes: 30, keep: 5, at_end: no}",
					    "run.max_wall_time=3600", NULL }),
		0);
	assert_string_equal(err_text, "");
	assert_int_equal(cfg_a.checkpoint_every_steps, 100);
	assert_true(cfg_a.checkpoint_interval == 0.25);
	assert_true(cfg_a.checkpoint_every_wall_minutes == 30);
	assert_int_equal(cfg_a.checkpoint_keep, 5);
	assert_int_equal(cfg_a.checkpoint_at_end, 0);
	assert_true(cfg_a.max_wall_time == 3600);

	/* the lower bounds themselves are valid */
	assert_int_equal(load(&cfg_a, path,
			      (const char *const[]){ "checkpoint={every_steps: 0, interval: 0, "
						     "every_wall_minutes: 0, keep: 1}",
						     "run.max_wall_time=0", NULL }),
			 0);
	assert_int_equal(cfg_a.checkpoint_keep, 1);

	path = write_cfg("ckpt_bad.yaml",
			 "dimension: 2\n"
			 "domain: {min: [0, 0], max: [4, 3]}\n"
			 "particles: {spacing: 0.02}\n"
			 "time: {end: 1}\n"
			 "checkpoint: {every_steps: -1, interval: -0.5, keep: 0,\n"
			 "             every_wall_minutes: -1, at_end: 2}\n"
			 "run: {max_wall_time: -60}\n"
			 "blocks: [{kind: fluid, shape: box, min: [0, 0], max: [1, 1]}]\n");
	assert_int_equal(load(&cfg_a, path, (const char *const[]){ "checkpoint.keep=1.5", NULL }),
			 6);
	assert_string_equal(
		err_text,
		"ckpt_bad.yaml:5:27: error: checkpoint.every_steps must be >= 0, got -1\n"
		"ckpt_bad.yaml:5:41: error: checkpoint.interval must be >= 0, got -0.5\n"
		"ckpt_bad.yaml:6:34: error: checkpoint.every_wall_minutes must be >= 0, got -1\n"
		"ckpt_bad.yaml:6:46: error: checkpoint.at_end: expected true or false, got '2'\n"
		"ckpt_bad.yaml:7:22: error: run.max_wall_time must be >= 0, got -60\n"
		"--set checkpoint.keep=1.5: error: checkpoint.keep: expected an integer, got "
		"'1.5'\n");
	assert_int_equal(load(&cfg_a, path, NULL), 6);
	assert_string_equal(
		err_text,
		"ckpt_bad.yaml:5:27: error: checkpoint.every_steps must be >= 0, got -1\n"
		"ckpt_bad.yaml:5:41: error: checkpoint.interval must be >= 0, got -0.5\n"
		"ckpt_bad.yaml:5:53: error: checkpoint.keep must be >= 1, got 0\n"
		"ckpt_bad.yaml:6:34: error: checkpoint.every_wall_minutes must be >= 0, got -1\n"
		"ckpt_bad.yaml:6:46: error: checkpoint.at_end: expected true or false, got '2'\n"
		"ckpt_bad.yaml:7:22: error: run.max_wall_time must be >= 0, got -60\n");
}

/* Runs config_diff both ways and checks that each lists exactly `want` (NULL-terminated). */
static void check_diff(const struct config *a, const struct config *b, int ignore,
		       const char *const *want)
{
	char keys[16][128];
	int n_want = 0;
	while (want[n_want])
		n_want++;
	for (int way = 0; way < 2; way++) {
		memset(keys, 0, sizeof(keys));
		int n = way ? config_diff(b, a, ignore, keys, 16)
			    : config_diff(a, b, ignore, keys, 16);
		assert_int_equal(n, n_want);
		for (int i = 0; i < n_want; i++)
			assert_string_equal(keys[i], want[i]);
	}
}

static void test_config_diff(void **state)
{
	(void)state;
	const char *path = write_cfg("diff.yaml", valid_2d);
	assert_int_equal(load(&cfg_a, path, NULL), 0);

	/* the same scene from another file, written another way: path and positions differ */
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_int_equal(load(&cfg_b, write_cfg("diff_resolved.yaml", yaml), NULL), 0);
	free(yaml);
	assert_true(cfg_a.blocks[1].line != cfg_b.blocks[1].line);
	check_diff(&cfg_a, &cfg_b, 0, (const char *const[]){ NULL });
	check_diff(&cfg_a, &cfg_a, 1, (const char *const[]){ NULL });
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 0, NULL, 0), 0);

	/* a physics key, a restartable key and a block key */
	assert_int_equal(load(&cfg_b, path,
			      (const char *const[]){ "physics.eos.sound_speed=30", "time.end=3",
						     "blocks.1.max=[4, 0.2]", NULL }),
			 0);
	check_diff(&cfg_a, &cfg_b, 1,
		   (const char *const[]){ "physics.eos.sound_speed", "blocks.1.max", NULL });
	check_diff(&cfg_a, &cfg_b, 0,
		   (const char *const[]){ "physics.eos.sound_speed", "time.end", "blocks.1.max",
					  NULL });

	/* the count goes on past max_keys; only max_keys names are written */
	char keys[2][128] = { "", "untouched" };
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 0, keys, 1), 3);
	assert_string_equal(keys[0], "physics.eos.sound_speed");
	assert_string_equal(keys[1], "untouched");
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 0, NULL, 0), 3);

	/* every restartable key changed at once: no difference once they are ignored */
	assert_int_equal(
		load(&cfg_b, path,
		     (const char *const[]){
			     "time.end=2", "output.dir=elsewhere", "output.snapshot_interval=0.1",
			     "output.diagnostics_interval=0.02", "output.progress_interval=1",
			     "checkpoint={every_steps: 10, interval: 0.5, "
			     "every_wall_minutes: 20, keep: 3, at_end: false}",
			     "run.max_wall_time=7200", NULL }),
		0);
	check_diff(&cfg_a, &cfg_b, 1, (const char *const[]){ NULL });
	check_diff(&cfg_a, &cfg_b, 0,
		   (const char *const[]){ "time.end", "output.dir", "output.snapshot_interval",
					  "output.diagnostics_interval", "output.progress_interval",
					  "checkpoint.every_steps", "checkpoint.interval",
					  "checkpoint.every_wall_minutes", "checkpoint.keep",
					  "checkpoint.at_end", "run.max_wall_time", NULL });

	/* enums, bools, strings, vectors by their bits (-0 is not 0), the keys of a block (its min
	 * [0, 0] is the 0 a sphere holds there, so no difference) */
	assert_int_equal(load(&cfg_b, path,
			      (const char *const[]){
				      "physics.eos.type=linear", "physics.eos.clamp_negative=false",
				      "physics.gravity=[-0.0, -9.81]",
				      "blocks.0={name: other, kind: solid, shape: sphere, "
				      "center: [0.5, 1], radius: 0.5, velocity: [1, 0]}",
				      "blocks.1.kind=fluid", NULL }),
			 0);
	check_diff(&cfg_a, &cfg_b, 1,
		   (const char *const[]){ "physics.eos.type", "physics.eos.clamp_negative",
					  "physics.gravity", "blocks.0.name", "blocks.0.kind",
					  "blocks.0.shape", "blocks.0.max", "blocks.0.center",
					  "blocks.0.radius", "blocks.0.velocity", "blocks.1.kind",
					  NULL });

	/* a block more: reported as `blocks`, the shared blocks still compared */
	assert_int_equal(load(&cfg_b, path,
			      (const char *const[]){ "blocks.1.name=wall",
						     "blocks.2={kind: fluid, shape: sphere, "
						     "center: [2, 2], radius: 0.5}",
						     NULL }),
			 0);
	check_diff(&cfg_a, &cfg_b, 1, (const char *const[]){ "blocks.1.name", "blocks", NULL });
}

/* load_string of the resolved YAML gives back the same struct config, bit for bit. */
static void test_config_load_string_roundtrip(void **state)
{
	(void)state;
	static const char name[] = "out/scene/checkpoint_0003.h5:/Config";
	const char *path = write_cfg("ls.yaml", valid_2d);
	assert_int_equal(
		load(&cfg_a, path,
		     (const char *const[]){ "blocks.2={kind: fluid, shape: sphere, "
					    "center: [2, 2], radius: 0.5}",
					    "physics.gravity=[0.1, -9.81]", "checkpoint.keep=4",
					    "run.max_wall_time=1800", NULL }),
		0);
	char *yaml = config_resolved_yaml(&cfg_a);
	assert_int_equal(load_any(&cfg_b, name, yaml, NULL), 0);
	assert_string_equal(err_text, "");
	assert_string_equal(cfg_b.path, name);
	assert_int_equal(config_diff(&cfg_a, &cfg_b, 0, NULL, 0), 0);

	/* against the same text loaded from a file, only the path differs (positions too agree) */
	assert_int_equal(load(&cfg_c, write_cfg("ls_resolved.yaml", yaml), NULL), 0);
	assert_int_equal(cfg_b.blocks[2].line, cfg_c.blocks[2].line);
	memset(cfg_b.path, 0, sizeof(cfg_b.path));
	memset(cfg_c.path, 0, sizeof(cfg_c.path));
	assert_memory_equal(&cfg_b, &cfg_c, sizeof(cfg_b));

	/* and against the original, only the path and the blocks' positions */
	memset(cfg_a.path, 0, sizeof(cfg_a.path));
	for (int i = 0; i < CONFIG_MAX_BLOCKS; i++)
		cfg_a.blocks[i].line = cfg_a.blocks[i].col = cfg_b.blocks[i].line =
			cfg_b.blocks[i].col = 0;
	assert_memory_equal(&cfg_a, &cfg_b, sizeof(cfg_a));

	/* overrides apply as with a file */
	assert_int_equal(load_any(&cfg_b, name, yaml, (const char *const[]){ "time.end=9", NULL }),
			 0);
	assert_true(cfg_b.t_end == 9);
	free(yaml);
}

/* Messages from load_string name `name:line:col`; output.dir defaults from the name. */
static void test_config_load_string_errors(void **state)
{
	(void)state;
	static const char name[] = "out/a/checkpoint_0003.h5:/Config";
	assert_int_equal(load_any(&cfg_a, name,
				  "dimension: 2\n"
				  "domain: {min: [0, 0], max: [4, 3]}\n"
				  "particles: {spacing: 0.02}\n"
				  "time: {end: 1, ned: 2}\n"
				  "checkpoint: {keep: 0}\n"
				  "blocks: [{kind: fluid, shape: box, min: [0, 0], max: [1, 1]}]\n",
				  (const char *const[]){ "time.dt=abc", NULL }),
			 3);
	assert_string_equal(err_text,
			    "out/a/checkpoint_0003.h5:/Config:4:16: error: unknown key 'ned' in "
			    "'time' (did you "
			    "mean 'end'?)\n"
			    "out/a/checkpoint_0003.h5:/Config:5:20: error: checkpoint.keep must be "
			    ">= 1, got 0\n"
			    "--set time.dt=abc: error: time.dt: expected a number, got 'abc'\n");

	assert_int_equal(load_any(&cfg_a, name, "dimension: 2\ndomain: [\n", NULL), 1);
	assert_non_null(strstr(err_text, "out/a/checkpoint_0003.h5:/Config:3:1: error: "));
	assert_int_equal(load_any(&cfg_a, name, "", NULL), 6);
	assert_non_null(strstr(err_text, "out/a/checkpoint_0003.h5:/Config:1:1: error: missing "
					 "required key 'dimension'\n"));

	/* without output.dir, the default comes from the name as from a file name */
	static const char scene[] =
		"dimension: 2\n"
		"domain: {min: [0, 0], max: [4, 3]}\n"
		"particles: {spacing: 0.02}\n"
		"time: {end: 1}\n"
		"blocks: [{kind: fluid, shape: box, min: [0, 0], max: [1, 1]}]\n";
	assert_int_equal(load_any(&cfg_a, "configs/dam.yaml", scene, NULL), 0);
	assert_string_equal(cfg_a.path, "configs/dam.yaml");
	assert_string_equal(cfg_a.output_dir, "out/dam");
	assert_int_equal(load_any(&cfg_a, name, scene, NULL), 0);
	assert_string_equal(cfg_a.output_dir, "out/Config");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_config_valid_loads_values_and_defaults),
		cmocka_unit_test(test_config_explicit_values_3d),
		cmocka_unit_test(test_config_booleans_and_numbers),
		cmocka_unit_test(test_config_cannot_open),
		cmocka_unit_test(test_config_syntax_error),
		cmocka_unit_test(test_config_unknown_key_hint),
		cmocka_unit_test(test_config_wrong_type),
		cmocka_unit_test(test_config_out_of_range),
		cmocka_unit_test(test_config_missing_required),
		cmocka_unit_test(test_config_duplicate_key),
		cmocka_unit_test(test_config_vector_length),
		cmocka_unit_test(test_config_block_outside_domain),
		cmocka_unit_test(test_config_inconsistent_geometry),
		cmocka_unit_test(test_config_spacing_too_large),
		cmocka_unit_test(test_config_shape_inapplicable_key),
		cmocka_unit_test(test_config_cylinder),
		cmocka_unit_test(test_config_polygon),
		cmocka_unit_test(test_config_motion),
		cmocka_unit_test(test_config_gauges),
		cmocka_unit_test(test_config_file_block),
		cmocka_unit_test(test_config_mesh_block),
		cmocka_unit_test(test_config_shell_subtract_void),
		cmocka_unit_test(test_config_no_fluid_block),
		cmocka_unit_test(test_config_too_many_blocks),
		cmocka_unit_test(test_config_solid_thin_warning),
		cmocka_unit_test(test_config_cross_check_blames_the_set),
		cmocka_unit_test(test_config_inviscid_muller_warning),
		cmocka_unit_test(test_config_many_errors_sorted),
		cmocka_unit_test(test_config_set_overrides),
		cmocka_unit_test(test_config_set_bad_value),
		cmocka_unit_test(test_config_set_unknown_key),
		cmocka_unit_test(test_config_resolved_yaml_roundtrip),
		cmocka_unit_test(test_config_markdown_mentions_every_key),
		cmocka_unit_test(test_config_markdown_example_loads),
		cmocka_unit_test(test_config_docs_up_to_date),
		cmocka_unit_test(test_config_checkpoint_keys),
		cmocka_unit_test(test_config_diff),
		cmocka_unit_test(test_config_load_string_roundtrip),
		cmocka_unit_test(test_config_load_string_errors),
	};
	return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
