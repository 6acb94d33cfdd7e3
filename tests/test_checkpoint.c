/* test_checkpoint.c: a run restarted from a checkpoint continues bitwise identically (both
 * loop modes, adaptive dt, another thread count), and every kind of bad checkpoint is
 * refused with a message naming the file and the problem. */
#include "test_util.h"

#include <math.h>
#include <omp.h>
#include <sys/stat.h>

#include <hdf5.h>

#include "log.h"
#include "output.h"
#include "run.h"

static const char *const scene = "tests/data/tiny_dam_2d.yaml";

static void load_config(struct config *cfg, const char *dir, const char *loop)
{
	char o_loop[64], o_dir[4200];
	snprintf(o_loop, sizeof o_loop, "solver.loop=%s", loop);
	snprintf(o_dir, sizeof o_dir, "output.dir=%s", dir);
	const struct config_override over[] = {
		{ "time.end=0.2" },
		{ "checkpoint.every_steps=60" },
		{ "checkpoint.keep=100" },
		{ "output.snapshot_interval=0.05" },
		{ o_loop },
		{ o_dir },
	};
	assert_int_equal(config_load(cfg, scene, over, 6), 0);
}

/* The modules check_exact_restart_with can switch on besides the loop and integrator. */
enum {
	EXACT_NOSLIP = 1,
	EXACT_CONTINUITY = 2,
	EXACT_FOURTAKAS = 4,
	EXACT_MOTION = 8,
	EXACT_CORRECTED = 16,    /* corrected gradient and the delta+ shift */
	EXACT_TRANSPORT = 32,    /* the transport velocity, in a closed box full of water */
	EXACT_CORR_SURFACE = 64, /* corrected with the symmetric form at the free surface */
	EXACT_PERIODIC = 128     /* x periodic, no side walls: the water flows across the seam */
};

/* The final checkpoint of an uninterrupted run equals that of a run restarted from its
 * second checkpoint with one thread instead of two, field by field and bit for bit. */
static void check_exact_restart_with(const char *loop, int leapfrog, double gravity_ramp,
				     double verlet_skin, unsigned mods)
{
	const int noslip = (mods & EXACT_NOSLIP) != 0;
	char *dir = test_tmpdir("ckpt");
	struct config *cfg = calloc(1, sizeof *cfg);
	load_config(cfg, dir, loop);
	if (leapfrog)
		cfg->integrator = CONFIG_INTEGRATOR_LEAPFROG;
	cfg->gravity_ramp = gravity_ramp;
	cfg->verlet_skin = verlet_skin;
	if (noslip) { /* Adami walls with the no-slip velocity (a scratch field, not saved) */
		cfg->wall_model = CONFIG_WALL_ADAMI;
		cfg->wall_no_slip = 1;
	}
	if (mods & EXACT_CONTINUITY) /* the checkpoint holds the density before its advance */
		cfg->density = CONFIG_DENSITY_CONTINUITY;
	if (mods & EXACT_FOURTAKAS)
		cfg->diffusion = CONFIG_DIFFUSION_FOURTAKAS;
	if (mods & EXACT_CORRECTED) {
		cfg->pressure_form = CONFIG_PRESSURE_CORRECTED;
		cfg->shifting_coefficient = 4.0;
		cfg->shifting_speed = CONFIG_SHIFTING_MAX;
		cfg->shifting_repulsion = 0.2;
	}
	if (mods & EXACT_CORR_SURFACE) { /* as make validate's hydrostatic_2d_surface */
		cfg->pressure_form = CONFIG_PRESSURE_CORRECTED;
		cfg->corrected_surface = 0.75;
		cfg->wall_model = CONFIG_WALL_ADAMI;
	}
	if (mods & EXACT_TRANSPORT) {
		/* no free surface (run_simulate refuses one): the fluid fills the tank up to a
		 * lid; u = v~ - v is checkpointed state (the next force pass reads it) */
		cfg->transport_background = 2.0e6;
		cfg->blocks[0].max[0] = 2.0;
		cfg->blocks[0].max[1] = 1.0;
		cfg->domain_max[1] = 1.15;
		cfg->blocks[2].max[1] = cfg->blocks[3].max[1] = 1.0;
		struct config_block *lid = &cfg->blocks[cfg->n_blocks++];
		*lid = cfg->blocks[1];
		lid->min[1] = 1.0;
		lid->max[1] = 1.15;
	}
	if (mods & EXACT_PERIODIC) {
		cfg->periodic = 1;
		cfg->n_blocks = 2; /* the column and the floor, which spans the domain */
	}
	if (mods & EXACT_MOTION) {
		/* the right wall oscillates, the left one rocks (motion.h), in a wider domain;
		 * the restarts fall inside the rocking's ramp */
		cfg->domain_min[0] = -0.4;
		cfg->domain_max[0] = 2.4;
		cfg->domain_max[1] = 2.2;
		cfg->blocks[3].motion = (struct config_motion){ .type = CONFIG_MOTION_OSCILLATE,
								.amplitude = { -0.1, 0.05 },
								.period = 0.15,
								.phase = 0.5 };
		cfg->blocks[2].motion = (struct config_motion){ .type = CONFIG_MOTION_ROTATE,
								.center = { -0.075, 0 },
								.angle = 0.04,
								.period = 0.2,
								.ramp = 0.1 };
	}
	log_quiet = 1;

	omp_set_num_threads(2);
	struct run *a = calloc(1, sizeof *a);
	run_init(a, cfg, 2);
	assert_int_equal(run_simulate(a, 0), SPH_EXIT_OK);
	const int final = a->checkpoint_count - 1;
	assert_true(final >= 3);
	run_free(a);
	free(a);

	char path[4300];
	snprintf(path, sizeof path, "%s/checkpoint_%04d.h5", dir, final);
	struct run *x = calloc(1, sizeof *x);
	assert_int_equal(run_init_restart(x, cfg, 2, path), 0);

	omp_set_num_threads(1);
	snprintf(path, sizeof path, "%s/checkpoint_0001.h5", dir);
	struct run *b = calloc(1, sizeof *b);
	assert_int_equal(run_init_restart(b, cfg, 1, path), 0);
	assert_true(b->step > 0 && b->step < x->step);
	assert_true(b->time < gravity_ramp || gravity_ramp == 0.0); /* restarted inside the ramp */
	/* Verlet lists: restarted between two builds, so the lists are rebuilt from x_build */
	assert_true(verlet_skin == 0.0 || !verlet_moved(b));
	/* periodic: the water has crossed the seam at x = -0.15 by the last checkpoint (to
	 * x > 2: the front running right is at 0.7 m by t = 0.2 s) */
	size_t across = 0;
	for (size_t i = 0; (mods & EXACT_PERIODIC) && i < x->parts.n_active; i++)
		across += x->parts.kind[i] == PARTICLES_FLUID && x->parts.x[0][i] > 2.0;
	assert_true(!(mods & EXACT_PERIODIC) || across > 0);
	const long long restart_step = (long long)b->step;
	/* Newer checkpoints exist: refused without overwrite, nothing changed. */
	assert_int_equal(run_resume(b, 0), SPH_EXIT_USAGE);
	assert_int_equal(run_resume(b, 1), SPH_EXIT_OK);
	run_free(b);
	free(b);

	snprintf(path, sizeof path, "%s/checkpoint_%04d.h5", dir, final);
	struct run *y = calloc(1, sizeof *y);
	assert_int_equal(run_init_restart(y, cfg, 1, path), 0);
	char what[128] = "";
	const int differ = run_compare(x, y, what, sizeof what);
	printf("    %s%s%s%s%s%s%s%s%s%s%s%s: restart at step %lld of %lld: %s\n", loop,
	       leapfrog ? " leapfrog" : "", gravity_ramp > 0.0 ? " gravity_ramp" : "",
	       verlet_skin > 0.0 ? " verlet" : "", noslip ? " adami no-slip" : "",
	       (mods & EXACT_CONTINUITY) ? " continuity" : "",
	       (mods & EXACT_FOURTAKAS) ? " fourtakas" : "",
	       (mods & EXACT_MOTION) ? " moving walls" : "",
	       (mods & EXACT_CORRECTED) ? " corrected + delta+ shift" : "",
	       (mods & EXACT_TRANSPORT) ? " transport velocity" : "",
	       (mods & EXACT_CORR_SURFACE) ? " corrected, symmetric at the surface, adami" : "",
	       (mods & EXACT_PERIODIC) ? " periodic x" : "", restart_step, (long long)x->step,
	       differ ? what : "bitwise identical");
	assert_int_equal(differ, 0);
	log_quiet = 0;
	run_free(x);
	run_free(y);
	free(x);
	free(y);
	free(cfg);
	test_rm_rf(dir);
}

static void check_exact_restart(const char *loop, int leapfrog, double gravity_ramp)
{
	check_exact_restart_with(loop, leapfrog, gravity_ramp, 0.0, 0);
}

static void test_checkpoint_exact_two_pass(void **s)
{
	(void)s;
	check_exact_restart("two_pass", 0, 0.0);
	check_exact_restart("two_pass", 1, 0.0);
}

/* Gravity ramped in over 0.15 s, restarted inside the ramp: the ramp is a function of the
 * simulated time alone, so the restarted run is bitwise the uninterrupted one. */
static void test_checkpoint_exact_gravity_ramp(void **s)
{
	(void)s;
	check_exact_restart("two_pass", 1, 0.15);
}

static void test_checkpoint_exact_fused(void **s)
{
	(void)s;
	check_exact_restart("fused", 0, 0.0);
	check_exact_restart("fused", 1, 0.0);
}

/* Verlet lists: the restart rebuilds the cells and lists of the last build from the
 * checkpointed build positions, and goes on bitwise. */
static void test_checkpoint_exact_verlet(void **s)
{
	(void)s;
	check_exact_restart_with("two_pass", 0, 0.0, 0.3, 0);
	check_exact_restart_with("fused", 1, 0.0, 0.3, 0);
	/* across a periodic seam: seam lists, and positions wrapped only at the builds */
	check_exact_restart_with("two_pass", 1, 0.0, 0.3, EXACT_PERIODIC);
	check_exact_restart_with("two_pass", 0, 0.0, 0.3, EXACT_PERIODIC | EXACT_CONTINUITY);
}

/* Adami walls with the no-slip velocity: the wall velocities are scratch, extrapolated anew
 * before every force pass, so a restart continues bitwise (cells, and Verlet lists). */
static void test_checkpoint_exact_noslip(void **s)
{
	(void)s;
	check_exact_restart_with("two_pass", 1, 0.0, 0.0, EXACT_NOSLIP);
	check_exact_restart_with("two_pass", 0, 0.0, 0.3, EXACT_NOSLIP);
}

/* Continuity density: the checkpoint holds the density before the advance over the step
 * that led to it, which the restart's first force evaluation does, as the uninterrupted
 * run's did (run.h: density_step). Both integrators, with and without diffusion and lists. */
static void test_checkpoint_exact_continuity(void **s)
{
	(void)s;
	check_exact_restart_with("two_pass", 0, 0.0, 0.0, EXACT_CONTINUITY);
	check_exact_restart_with("two_pass", 1, 0.0, 0.0, EXACT_CONTINUITY | EXACT_FOURTAKAS);
	check_exact_restart_with("two_pass", 0, 0.0, 0.3, EXACT_CONTINUITY);
	check_exact_restart_with("two_pass", 1, 0.0, 0.0, EXACT_CONTINUITY | EXACT_NOSLIP);
}

/* Moving walls (motion.h): their pose is a function of the time and of the checkpointed
 * scene positions, so a restart places them as the uninterrupted run did; with cells and
 * with Verlet lists (whose moved check counts the walls), dynamic and Adami walls (which
 * read the walls' acceleration), both integrators, and continuity density. */
static void test_checkpoint_exact_motion(void **s)
{
	(void)s;
	check_exact_restart_with("two_pass", 0, 0.0, 0.0, EXACT_MOTION);
	check_exact_restart_with("two_pass", 1, 0.0, 0.3, EXACT_MOTION | EXACT_NOSLIP);
	check_exact_restart_with("fused", 1, 0.0, 0.3, EXACT_MOTION);
	check_exact_restart_with("two_pass", 0, 0.0, 0.0, EXACT_MOTION | EXACT_CONTINUITY);
}

/* The convergent options (physics.pressure_form: corrected, the delta+ shift): nothing of
 * theirs is state, so a restart continues bitwise; both loops and integrators, cells and
 * lists (continuity with the corrected form needs periodic axes or the symmetric form at the
 * surface: test_loops); and that with continuity density, Fourtakas and Adami walls. */
static void test_checkpoint_exact_corrected(void **s)
{
	(void)s;
	check_exact_restart_with("two_pass", 1, 0.0, 0.0, EXACT_CORRECTED);
	check_exact_restart_with("two_pass", 0, 0.0, 0.3, EXACT_CORRECTED);
	check_exact_restart_with("fused", 1, 0.0, 0.0, EXACT_CORRECTED);
	const unsigned fs = EXACT_CORR_SURFACE | EXACT_CONTINUITY | EXACT_FOURTAKAS;
	check_exact_restart_with("two_pass", 1, 0.0, 0.0, fs);
	check_exact_restart_with("two_pass", 0, 0.0, 0.3, fs);
}

static void test_checkpoint_exact_transport(void **s)
{
	(void)s;
	check_exact_restart_with("two_pass", 1, 0.0, 0.0, EXACT_TRANSPORT);
	check_exact_restart_with("two_pass", 0, 0.0, 0.3, EXACT_TRANSPORT);
	check_exact_restart_with("fused", 1, 0.0, 0.0, EXACT_TRANSPORT);
}

/* Tables: every checkpointed field and state entry is compared, so a changed one is found. */
static void test_checkpoint_compare_finds_difference(void **s)
{
	(void)s;
	struct config cfg;
	assert_int_equal(config_load(&cfg, scene, NULL, 0), 0);
	cfg.loop = CONFIG_LOOP_FUSED;
	struct run *a = calloc(1, sizeof *a), *b = calloc(1, sizeof *b);
	run_init(a, &cfg, 1);
	run_init(b, &cfg, 1);
	char what[128];
	assert_int_equal(run_compare(a, b, what, sizeof what), 0);
	b->parts.rho_prev[3] = nextafter(b->parts.rho_prev[3], 0.0);
	assert_int_equal(run_compare(a, b, what, sizeof what), 1);
	assert_string_equal(what, "particle field DensitiesPrevious[0]");
	b->parts.rho_prev[3] = a->parts.rho_prev[3];
	b->dt_prev = 1e-9;
	assert_int_equal(run_compare(a, b, what, sizeof what), 1);
	assert_string_equal(what, "state TimestepPrevious");
	run_free(a);
	run_free(b);
	free(a);
	free(b);
}

/* ---- bad checkpoints ---- */

/* Write one good checkpoint (the end of a short run) and return its path. */
static char *good_checkpoint(const char *dir, struct config *cfg)
{
	load_config(cfg, dir, "two_pass");
	snprintf(cfg->output_dir, sizeof cfg->output_dir, "%s", dir);
	cfg->t_end = 0.01;
	/* a gauge, so that every entry of run_state_fields[] is checkpointed */
	cfg->n_gauges = 1;
	cfg->gauges[0] = (struct config_gauge){ .name = "p",
						.type = CONFIG_GAUGE_PRESSURE,
						.point = { 0.2, 0.05, 0 } };
	cfg->gauges_interval = 0.004;
	struct run *r = calloc(1, sizeof *r);
	log_quiet = 1;
	run_init(r, cfg, 1);
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	log_quiet = 0;
	char *path = malloc(4300);
	snprintf(path, 4300, "%s/checkpoint_%04d.h5", dir, r->checkpoint_count - 1);
	run_free(r);
	free(r);
	return path;
}

static void copy_file(const char *from, const char *to, long truncate_at)
{
	FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
	assert_non_null(in);
	assert_non_null(out);
	char buf[65536];
	size_t n;
	long total = 0;
	while ((n = fread(buf, 1, sizeof buf, in)) > 0) {
		if (truncate_at >= 0 && total + (long)n > truncate_at)
			n = (size_t)(truncate_at - total);
		fwrite(buf, 1, n, out);
		total += (long)n;
		if (truncate_at >= 0 && total >= truncate_at)
			break;
	}
	fclose(in);
	fclose(out);
}

/* Restart from `path` with stderr captured; returns what was printed. */
static char *try_restart(const char *path, const struct config *cfg)
{
	char errfile[] = "/tmp/sph-test-ckpt-err-XXXXXX";
	int fd = mkstemp(errfile);
	assert_true(fd >= 0);
	fflush(stderr);
	int saved = dup(2);
	dup2(fd, 2);
	char *yaml = NULL;
	int rc = output_checkpoint_config(path, &yaml);
	if (rc == 0) {
		struct run *r = calloc(1, sizeof *r);
		rc = run_init_restart(r, cfg, 1, path);
		if (rc == 0)
			run_free(r);
		free(r);
	}
	free(yaml);
	fflush(stderr);
	dup2(saved, 2);
	close(saved);
	FILE *f = fdopen(fd, "r");
	rewind(f);
	char *text = calloc(1, 8192);
	size_t n = fread(text, 1, 8191, f);
	text[n] = '\0';
	fclose(f);
	unlink(errfile);
	if (rc == 0) {
		free(text);
		return NULL;
	}
	return text;
}

static void expect_refused(const char *path, const struct config *cfg, const char *problem)
{
	char *err = try_restart(path, cfg);
	assert_non_null(err);
	printf("    %s", err);
	assert_non_null(strstr(err, path));
	assert_non_null(strstr(err, problem));
	free(err);
}

/* Modify an attribute of /Checkpoint (or delete it when value is NULL). */
static void set_attr(const char *path, const char *name, const int *ivalue, const uint64_t *u)
{
	hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
	hid_t g = H5Gopen2(f, "Checkpoint", H5P_DEFAULT);
	if (!ivalue && !u) {
		assert_true(H5Adelete(g, name) >= 0);
	} else {
		hid_t a = H5Aopen(g, name, H5P_DEFAULT);
		assert_true(H5Awrite(a, ivalue ? H5T_NATIVE_INT : H5T_NATIVE_UINT64,
				     ivalue ? (const void *)ivalue : (const void *)u) >= 0);
		H5Aclose(a);
	}
	H5Gclose(g);
	H5Fclose(f);
	assert_int_equal(output_checkpoint_seal(path), 0); /* the deeper checks are tested */
}

/* Flip the lowest bit of run-state attribute `sf` of /Checkpoint, through its own type: a
 * value that differs as little as a value can and still reads back without an HDF5 error. */
static void flip_state_attr(const char *path, const struct run_state_field *sf)
{
	hid_t f = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
	hid_t g = H5Gopen2(f, "Checkpoint", H5P_DEFAULT);
	hid_t a = H5Aopen(g, sf->name, H5P_DEFAULT);
	assert_true(a >= 0);
	const hid_t t = sf->type == RUN_STATE_INT      ? H5T_NATIVE_INT
			: sf->type == RUN_STATE_INT64  ? H5T_NATIVE_INT64
			: sf->type == RUN_STATE_DOUBLE ? H5T_NATIVE_DOUBLE
						       : H5T_NATIVE_UINT64;
	unsigned char v[8] = { 0 };
	assert_true(H5Aread(a, t, v) >= 0);
	v[0] ^= 1; /* little-endian x86: the lowest bit of an int, the last of a mantissa */
	assert_true(H5Awrite(a, t, v) >= 0);
	H5Aclose(a);
	H5Gclose(g);
	H5Fclose(f);
	assert_int_equal(output_checkpoint_seal(path), 0); /* the deeper checks are tested */
}

/* Flip one byte inside the first chunk of /Checkpoint/Coordinates. */
static void corrupt_data(const char *path)
{
	hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	hid_t d = H5Dopen2(f, "Checkpoint/Coordinates", H5P_DEFAULT);
	hsize_t offset[2], size;
	haddr_t addr;
	unsigned mask;
	hid_t space = H5Dget_space(d);
	assert_true(H5Dget_chunk_info(d, space, 0, offset, &mask, &addr, &size) >= 0);
	/* addresses count from the end of the user block (the checkpoint's seal) */
	hsize_t user = 0;
	hid_t fcpl = H5Fget_create_plist(f);
	assert_true(H5Pget_userblock(fcpl, &user) >= 0 && user > 0);
	H5Pclose(fcpl);
	addr += user;
	H5Sclose(space);
	H5Dclose(d);
	H5Fclose(f);
	FILE *fp = fopen(path, "r+b");
	assert_non_null(fp);
	fseek(fp, (long)addr + 17, SEEK_SET);
	int c = fgetc(fp);
	fseek(fp, (long)addr + 17, SEEK_SET);
	fputc(c ^ 0x5a, fp);
	fclose(fp);
}

static void test_checkpoint_bad_files(void **s)
{
	(void)s;
	H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
	char *dir = test_tmpdir("badckpt");
	struct config *cfg = calloc(1, sizeof *cfg);
	char *good = good_checkpoint(dir, cfg);
	char *ok = try_restart(good, cfg);
	assert_null(ok);

	/* A field of a module that is off is not written (here the Verlet lists' and the
	 * moving blocks'), so a checkpoint of a run without Verlet lists, like one from a
	 * version before them, has no PositionsAtListBuild: a run with them refuses it. */
	hid_t fo = H5Fopen(good, H5F_ACC_RDONLY, H5P_DEFAULT);
	assert_true(fo >= 0);
	assert_true(H5Lexists(fo, "/Checkpoint/Coordinates", H5P_DEFAULT) > 0);
	assert_true(H5Lexists(fo, "/Checkpoint/PositionsAtListBuild", H5P_DEFAULT) == 0);
	assert_true(H5Lexists(fo, "/Checkpoint/CoordinatesInitial", H5P_DEFAULT) == 0);
	assert_true(H5Lexists(fo, "/Checkpoint/BlockIndices", H5P_DEFAULT) == 0);
	H5Fclose(fo);
	cfg->verlet_skin = 0.2;
	expect_refused(good, cfg, "PositionsAtListBuild");
	cfg->verlet_skin = 0.0;

	char bad[4400];
	struct stat st;
	assert_int_equal(stat(good, &st), 0);

	snprintf(bad, sizeof bad, "%s/truncated.h5", dir);
	copy_file(good, bad, st.st_size / 2);
	expect_refused(bad, cfg, "truncated");

	snprintf(bad, sizeof bad, "%s/notours.h5", dir);
	char snap[4400];
	snprintf(snap, sizeof snap, "%s/snapshot_0000.h5", dir);
	copy_file(snap, bad, -1);
	expect_refused(bad, cfg, "no checkpoint seal: an HDF5 file, but not a checkpoint");

	snprintf(bad, sizeof bad, "%s/text.h5", dir);
	test_write_file(bad, "dimension: 2\n");
	expect_refused(bad, cfg, "not a checkpoint: no sph-run seal");

	snprintf(bad, sizeof bad, "%s/version.h5", dir);
	copy_file(good, bad, -1);
	const int v99 = 99;
	set_attr(bad, "FormatVersion", &v99, NULL);
	expect_refused(bad, cfg, "format version 99");

	snprintf(bad, sizeof bad, "%s/incomplete.h5", dir);
	copy_file(good, bad, -1);
	set_attr(bad, "Complete", NULL, NULL);
	expect_refused(bad, cfg, "incomplete checkpoint");

	snprintf(bad, sizeof bad, "%s/confighash.h5", dir);
	copy_file(good, bad, -1);
	const uint64_t h = 12345;
	set_attr(bad, "ConfigHash", NULL, &h);
	expect_refused(bad, cfg, "checksum mismatch");

	/* One damaged byte anywhere: the seal finds it before HDF5 reads the file; resealed
	 * (damage the seal does not see), Fletcher-32 still finds it in a dataset. */
	snprintf(bad, sizeof bad, "%s/checksum.h5", dir);
	copy_file(good, bad, -1);
	corrupt_data(bad);
	expect_refused(bad, cfg, "checksum mismatch (the seal's fnv1a64");
	assert_int_equal(output_checkpoint_seal(bad), 0);
	expect_refused(bad, cfg, "checksum mismatch or damaged data");
	/* the seal itself damaged */
	copy_file(good, bad, -1);
	FILE *fs = fopen(bad, "r+b");
	assert_non_null(fs);
	fseek(fs, 40, SEEK_SET);
	fputc('x', fs);
	fclose(fs);
	expect_refused(bad, cfg, "the checkpoint seal is damaged");
	/* its first byte damaged: no seal, and no HDF5 file from byte 0 either, so the snapshot
	 * reader refuses it too rather than let HDF5 read the damaged file (make fuzz) */
	copy_file(good, bad, -1);
	fs = fopen(bad, "r+b");
	assert_non_null(fs);
	fputc('x', fs);
	fclose(fs);
	expect_refused(bad, cfg, "not a checkpoint: no sph-run seal");
	struct output_header sh;
	struct particles sp;
	assert_int_equal(output_snapshot_read(bad, &sh, &sp, NULL), -1);
	assert_int_equal(output_snapshot_read(good, &sh, &sp, NULL), 0);
	particles_free(&sp);
	assert_int_equal(output_snapshot_read(snap, &sh, &sp, NULL), 0);
	particles_free(&sp);

	snprintf(bad, sizeof bad, "%s/missing.h5", dir);
	expect_refused(bad, cfg, "No such file");

	/* A checkpoint of another dimension than the config. */
	struct config other = *cfg;
	other.dimension = 3;
	char *err = try_restart(good, &other);
	assert_non_null(err);
	assert_non_null(strstr(err, "checkpoint of a 2D scene, config is 3D"));
	free(err);

	free(good);
	free(cfg);
	test_rm_rf(dir);
}

/* The run-state attributes (Time, SnapshotSlot, ...) have no HDF5 checksum: StateChecksum
 * covers them, so one flipped bit in any entry of run_state_fields[] is refused rather than
 * restarted into other results. The loop walks the table, so a field added to it is tested
 * too; a deleted StateChecksum is refused as well. */
static void test_checkpoint_state_attr_flip_refused(void **s)
{
	(void)s;
	H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
	char *dir = test_tmpdir("stateflip");
	struct config *cfg = calloc(1, sizeof *cfg);
	char *good = good_checkpoint(dir, cfg);
	assert_null(try_restart(good, cfg));
	char bad[4400];
	snprintf(bad, sizeof bad, "%s/flipped.h5", dir);
	for (int i = 0; i < run_state_n_fields; i++) {
		copy_file(good, bad, -1);
		flip_state_attr(bad, &run_state_fields[i]);
		printf("    %s:", run_state_fields[i].name);
		expect_refused(bad, cfg, "run-state checksum mismatch");
	}
	copy_file(good, bad, -1);
	set_attr(bad, "StateChecksum", NULL, NULL);
	expect_refused(bad, cfg, "no attribute StateChecksum");
	free(good);
	free(cfg);
	test_rm_rf(dir);

	/* A module's run-state fields are checkpointed only when it is on: a run without gauges
	 * writes no GaugesInterval, and its checkpoint restarts. */
	dir = test_tmpdir("stateoff");
	cfg = calloc(1, sizeof *cfg);
	good = good_checkpoint(dir, cfg);
	free(good);
	cfg->n_gauges = 0;
	test_rm_rf(dir);
	dir = test_tmpdir("stateoff");
	snprintf(cfg->output_dir, sizeof cfg->output_dir, "%s", dir);
	struct run *r = calloc(1, sizeof *r);
	log_quiet = 1;
	run_init(r, cfg, 1);
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	log_quiet = 0;
	char path[4400];
	snprintf(path, sizeof path, "%s/checkpoint_%04d.h5", dir, r->checkpoint_count - 1);
	run_free(r);
	free(r);
	hid_t f = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	assert_true(f >= 0);
	assert_int_equal(H5Aexists_by_name(f, "Checkpoint", "GaugesInterval", H5P_DEFAULT), 0);
	assert_true(H5Aexists_by_name(f, "Checkpoint", "SnapshotSlot", H5P_DEFAULT) > 0);
	H5Fclose(f);
	assert_null(try_restart(path, cfg));
	free(cfg);
	test_rm_rf(dir);
}

/* checkpoint.keep: only the newest K remain, and `latest` finds the newest. */
static void test_checkpoint_keep_and_latest(void **s)
{
	(void)s;
	char *dir = test_tmpdir("keep");
	struct config *cfg = calloc(1, sizeof *cfg);
	load_config(cfg, dir, "two_pass");
	cfg->checkpoint_keep = 2;
	struct run *r = calloc(1, sizeof *r);
	log_quiet = 1;
	run_init(r, cfg, 1);
	assert_int_equal(run_simulate(r, 0), SPH_EXIT_OK);
	log_quiet = 0;
	const int n = r->checkpoint_count;
	assert_true(n >= 4);
	for (int i = 0; i < n; i++) {
		char path[4300];
		snprintf(path, sizeof path, "%s/checkpoint_%04d.h5", dir, i);
		assert_int_equal(access(path, F_OK) == 0, i >= n - 2);
	}
	char latest[4300], want[4300];
	assert_int_equal(output_checkpoint_latest(dir, latest, sizeof latest), 0);
	snprintf(want, sizeof want, "%s/checkpoint_%04d.h5", dir, n - 1);
	assert_string_equal(latest, want);
	/* A newest file that is not a valid checkpoint is skipped. */
	char fake[4300];
	snprintf(fake, sizeof fake, "%s/checkpoint_%04d.h5", dir, n + 5);
	test_write_file(fake, "garbage");
	fflush(stderr);
	assert_int_equal(output_checkpoint_latest(dir, latest, sizeof latest), 0);
	assert_string_equal(latest, want);
	run_free(r);
	free(r);
	free(cfg);
	test_rm_rf(dir);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_checkpoint_exact_two_pass),
		cmocka_unit_test(test_checkpoint_exact_fused),
		cmocka_unit_test(test_checkpoint_exact_verlet),
		cmocka_unit_test(test_checkpoint_exact_gravity_ramp),
		cmocka_unit_test(test_checkpoint_exact_noslip),
		cmocka_unit_test(test_checkpoint_exact_continuity),
		cmocka_unit_test(test_checkpoint_exact_motion),
		cmocka_unit_test(test_checkpoint_exact_corrected),
		cmocka_unit_test(test_checkpoint_exact_transport),
		cmocka_unit_test(test_checkpoint_compare_finds_difference),
		cmocka_unit_test(test_checkpoint_bad_files),
		cmocka_unit_test(test_checkpoint_state_attr_flip_refused),
		cmocka_unit_test(test_checkpoint_keep_and_latest),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
