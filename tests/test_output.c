/* test_output.c: the output folder: snapshot round trip bit for bit (also across the writer's
 * and reader's blocks), the chunk checksum against HDF5's, header, refusal of a folder that
 * holds earlier output, overwrite, atomic writes, the XDMF index, diagnostics. */
#include "test_util.h"

#include <dirent.h>
#include <math.h>
#include <sys/stat.h>

#include <hdf5.h>
#include <omp.h>

#include "log.h"
#include "output.h"
#include "particles.h"
#include "run.h"

static const char yaml_text[] = "dimension: 2\noutput:\n  dir: somewhere\n";

/* xorshift64*: arbitrary bit patterns, the same on every run. */
static uint64_t rng_next(uint64_t *s)
{
	*s ^= *s >> 12;
	*s ^= *s << 25;
	*s ^= *s >> 27;
	return *s * 2685821657736338717ull;
}

/* Every allocated component of every field holds arbitrary bits; kinds are mixed, not sorted,
 * and the particles beyond n_active (lost) are fluid. */
static void fill_particles(struct particles *p, uint64_t seed)
{
	uint64_t s = seed;
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		const size_t sz = particles_type_size(f->type);
		for (int c = 0; c < f->components; c++) {
			char *d = particles_field_ptr(p, f, c);
			for (size_t j = 0; d && j < p->n; j++) {
				uint64_t bits = rng_next(&s);
				memcpy(d + j * sz, &bits, sz);
			}
		}
	}
	p->n_fluid = p->n_solid = 0;
	for (size_t j = 0; j < p->n; j++) {
		p->kind[j] = j < p->n_active && rng_next(&s) % 3 == 0 ? PARTICLES_SOLID
								      : PARTICLES_FLUID;
		if (j < p->n_active)
			*(p->kind[j] == PARTICLES_SOLID ? &p->n_solid : &p->n_fluid) += 1;
	}
}

static struct run *make_run(const char *dir, int dim, size_t n, size_t n_active, uint64_t seed)
{
	struct run *r = calloc(1, sizeof *r);
	assert_non_null(r);
	snprintf(r->cfg.output_dir, sizeof r->cfg.output_dir, "%s", dir);
	r->cfg.dimension = dim;
	const double lo[3] = { -1.0, 0.0, dim == 3 ? -0.5 : 0.0 };
	const double hi[3] = { 3.0, 2.0, dim == 3 ? 0.5 : 0.0 };
	memcpy(r->cfg.domain_min, lo, sizeof lo);
	memcpy(r->cfg.domain_max, hi, sizeof hi);
	particles_init(&r->parts, dim, n, PARTICLES_MOD_FUSED);
	r->parts.n_active = n_active;
	fill_particles(&r->parts, seed);
	r->time = 0.125;
	r->step = 4242;
	r->dt = 1.0 / 3.0;
	r->lost_total = n - n_active;
	r->resolved_yaml = sph_strdup(yaml_text);
	return r;
}

static void free_run(struct run *r)
{
	output_free(r);
	particles_free(&r->parts);
	free(r->resolved_yaml);
	free(r);
}

static char *join(const char *dir, const char *name)
{
	char *s = malloc(strlen(dir) + strlen(name) + 2);
	sprintf(s, "%s/%s", dir, name);
	return s;
}

static int exists(const char *dir, const char *name)
{
	char *path = join(dir, name);
	struct stat st;
	int e = stat(path, &st) == 0;
	free(path);
	return e;
}

/* The whole file, NUL-terminated; *len gets its size. */
static char *slurp(const char *dir, const char *name, size_t *len)
{
	char *path = join(dir, name);
	FILE *f = fopen(path, "rb");
	free(path);
	assert_non_null(f);
	size_t cap = 4096, n = 0;
	char *buf = malloc(cap);
	size_t got;
	while ((got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
		n += got;
		if (cap - n - 1 == 0)
			buf = realloc(buf, cap *= 2);
	}
	fclose(f);
	buf[n] = '\0';
	if (len)
		*len = n;
	return buf;
}

static size_t count_substr(const char *s, const char *needle)
{
	size_t n = 0;
	for (const char *q = s; (q = strstr(q, needle)); q += strlen(needle))
		n++;
	return n;
}

/* Names in `dir`, sorted, one per line. */
static char *listing(const char *dir)
{
	struct dirent **names;
	int n = scandir(dir, &names, NULL, alphasort);
	assert_true(n >= 0);
	char *out = calloc(1, 65536);
	for (int i = 0; i < n; i++) {
		strncat(out, names[i]->d_name, 65536 - strlen(out) - 2);
		strcat(out, "\n");
		free(names[i]);
	}
	free(names);
	return out;
}

static void rm_rf(const char *dir)
{
	char cmd[4200];
	snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
	assert_int_equal(system(cmd), 0);
}

/* Read back `r`'s snapshot `number` and compare it with the run's active particles: the same
 * bits in every output field, fluid first then solid, each in memory order. */
static void check_snapshot(const struct run *r, int number)
{
	char name[64];
	snprintf(name, sizeof name, "snapshot_%04d.h5", number);
	char *path = join(r->cfg.output_dir, name);
	struct output_header h;
	struct particles q;
	char *yaml = NULL;
	assert_int_equal(output_snapshot_read(path, &h, &q, &yaml), 0);
	free(path);

	const struct particles *p = &r->parts;
	assert_memory_equal(&h.time, &r->time, sizeof h.time);
	assert_memory_equal(&h.timestep, &r->dt, sizeof h.timestep);
	assert_int_equal(h.step, r->step);
	assert_int_equal(h.dim, p->dim);
	assert_memory_equal(h.box_min, r->cfg.domain_min, sizeof h.box_min);
	assert_memory_equal(h.box_max, r->cfg.domain_max, sizeof h.box_max);
	assert_int_equal(h.npart[0], p->n_fluid);
	assert_int_equal(h.npart[1], p->n_solid);
	assert_int_equal(h.lost, r->lost_total);
	assert_string_equal(yaml, r->resolved_yaml);
	assert_int_equal(q.n, p->n_active);
	assert_int_equal(q.n_active, p->n_active);
	assert_int_equal(q.dim, p->dim);

	size_t rank[2] = { 0, 0 };
	for (size_t i = 0; i < p->n_active; i++) {
		const int t = p->kind[i];
		const size_t j = t == 0 ? rank[0]++ : p->n_fluid + rank[1]++;
		assert_int_equal(q.kind[j], t);
		for (int k = 0; k < particles_n_fields; k++) {
			const struct particles_field *f = &particles_fields[k];
			const size_t sz = particles_type_size(f->type);
			for (int c = 0; c < f->components; c++) {
				const char *a = particles_field_ptr(p, f, c);
				const char *b = particles_field_ptr(&q, f, c);
				if (!a) {
					assert_null(b);
					continue;
				}
				if (!b) { /* a module's field: snapshots read back without it */
					assert_true(f->module && !(f->flags & PARTICLES_OUTPUT));
					continue;
				}
				if (f->flags & PARTICLES_OUTPUT) {
					assert_memory_equal(a + i * sz, b + j * sz, sz);
				} else if (f->offset != offsetof(struct particles, kind)) {
					static const char zero[8];
					assert_memory_equal(b + j * sz, zero, sz);
				}
			}
		}
	}
	assert_int_equal(rank[0], p->n_fluid);
	assert_int_equal(rank[1], p->n_solid);
	particles_free(&q);
	free(yaml);
}

static void roundtrip(int dim)
{
	char *dir = test_tmpdir("output-roundtrip");
	struct run *r = make_run(dir, dim, 400, 347, 0x9e3779b97f4a7c15ull + (uint64_t)dim);
	assert_int_equal(output_init(r, 0), 0);
	assert_int_equal(output_snapshot(r), 0);
	assert_int_equal(r->snapshot_count, 1);
	check_snapshot(r, 0);
	assert_false(exists(dir, "snapshot_0000.h5.tmp"));
	assert_false(exists(dir, "snapshots.xmf.tmp"));
	free_run(r);
	rm_rf(dir);
	free(dir);
}

static void test_output_snapshot_roundtrip_2d(void **state)
{
	(void)state;
	roundtrip(2);
}

static void test_output_snapshot_roundtrip_3d(void **state)
{
	(void)state;
	roundtrip(3);
}

/* Snapshots and checkpoints go through batches of 8 chunks of 16,384 rows (src/output_internal.h)
 * and the reader through blocks of 16 chunks: with more fluid and more solid particles than a
 * block, kinds mixed irregularly, the snapshot reads back bit for bit, and every dataset of
 * the checkpoint holds every particle, lost ones included, in memory order. At 1 thread and
 * at 2 (one gathers while the other writes) the files are the same byte for byte. */
static void blocks_case(const char *dir, int threads)
{
	const size_t block = 262144, n = 2 * block + 150001, n_active = n - 777;
	struct run *r = make_run(dir, 3, n, n_active, 0x51ab5eedull);
	struct particles *p = &r->parts;
	p->n_fluid = p->n_solid = 0;
	for (size_t j = 0; j < n_active; j++) {
		p->kind[j] = ((j * 2654435761u) >> 9) & 1 ? PARTICLES_SOLID : PARTICLES_FLUID;
		*(p->kind[j] == PARTICLES_SOLID ? &p->n_solid : &p->n_fluid) += 1;
	}
	assert_true(p->n_fluid > block && p->n_solid > block);
	r->cfg.checkpoint_keep = 1;
	omp_set_num_threads(threads);
	assert_int_equal(output_init(r, 0), 0);
	assert_int_equal(output_snapshot(r), 0);
	assert_int_equal(output_checkpoint(r), 0);
	omp_set_num_threads(2);
	check_snapshot(r, 0);
	assert_false(exists(dir, "checkpoint_0000.h5.tmp"));

	char *path = join(dir, "checkpoint_0000.h5");
	hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	assert_true(file >= 0);
	int checked = 0;
	char *buf = malloc(n * 3 * sizeof(double));
	for (int k = 0; k < particles_n_fields; k++) {
		const struct particles_field *f = &particles_fields[k];
		if (!(f->flags & PARTICLES_CHECKPOINT) || !particles_field_on(p->modules, f))
			continue;
		char name[96];
		snprintf(name, sizeof name, "Checkpoint/%s", f->name);
		hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
		assert_true(d >= 0);
		const hid_t mt = f->type == PARTICLES_DOUBLE  ? H5T_NATIVE_DOUBLE
				 : f->type == PARTICLES_INT64 ? H5T_NATIVE_INT64
							      : H5T_NATIVE_UINT8;
		assert_true(H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0);
		H5Dclose(d);
		const size_t sz = particles_type_size(f->type), nc = (size_t)f->components;
		for (size_t c = 0; c < nc; c++) {
			const char *a = particles_field_ptr(p, f, (int)c);
			for (size_t i = 0; i < n; i++) {
				static const char zero[8];
				assert_memory_equal(buf + (i * nc + c) * sz, a ? a + i * sz : zero,
						    sz);
			}
		}
		checked++;
	}
	assert_true(checked >= 4);
	H5Fclose(file);
	free(buf);
	free(path);
	free_run(r);
}

static void test_output_blocks(void **state)
{
	(void)state;
	char *dir[2] = { test_tmpdir("output-blocks-1"), test_tmpdir("output-blocks-2") };
	blocks_case(dir[0], 1);
	blocks_case(dir[1], 2);
	static const char *const names[] = { "snapshot_0000.h5", "checkpoint_0000.h5" };
	for (int i = 0; i < 2; i++) {
		size_t len[2];
		char *bytes[2] = { slurp(dir[0], names[i], &len[0]),
				   slurp(dir[1], names[i], &len[1]) };
		assert_true(len[0] > 20000000);
		assert_int_equal(len[0], len[1]);
		assert_memory_equal(bytes[0], bytes[1], len[0]);
		free(bytes[0]);
		free(bytes[1]);
	}
	for (int i = 0; i < 2; i++) {
		rm_rf(dir[i]);
		free(dir[i]);
	}
}

/* sph-run writes each chunk's Fletcher-32 checksum itself (src/output_h5.c); HDF5 checks it
 * on every read with its own routine, which libhdf5 exports (1.10 and 1.14) though no public
 * header declares it. Both declared here: lengths 0-4100 at every alignment 0-7, around a
 * chunk's size, and all-ones bytes (the largest sums, where a lane or a fold would overflow
 * first). */
uint32_t output_h5_fletcher32(const void *data, size_t len);
uint32_t H5_checksum_fletcher32(const void *data, size_t len);

static void test_output_fletcher32_matches_hdf5(void **state)
{
	(void)state;
	const size_t size = 400000;
	unsigned char *d = malloc(size + 8);
	uint64_t s = 0x243f6a8885a308d3ull;
	for (size_t i = 0; i < size + 8; i++)
		d[i] = (unsigned char)(rng_next(&s) >> 56);
	for (int ones = 0; ones < 2; ones++) {
		if (ones)
			memset(d, 0xff, size + 8);
		for (size_t len = 0; len <= 4100; len++)
			assert_int_equal(output_h5_fletcher32(d + len % 8, len),
					 H5_checksum_fletcher32(d + len % 8, len));
		for (size_t len = 393216 - 9; len <= 393216 + 9; len++)
			assert_int_equal(output_h5_fletcher32(d + 3, len),
					 H5_checksum_fletcher32(d + 3, len));
	}
	free(d);
}

/* A variable-length string attribute (what h5py reads as str). */
static void read_attr_string(hid_t obj, const char *name, char *buf, size_t size)
{
	hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
	assert_true(a >= 0);
	hid_t t = H5Aget_type(a);
	assert_int_equal(H5Tget_class(t), H5T_STRING);
	assert_true(H5Tis_variable_str(t) > 0);
	char *s = NULL;
	assert_true(H5Aread(a, t, &s) >= 0);
	assert_non_null(s);
	assert_true(strlen(s) < size);
	snprintf(buf, size, "%s", s);
	H5free_memory(s);
	H5Tclose(t);
	H5Aclose(a);
}

/* The layout that h5py and ParaView see: header attributes, units, 3-D points in 2-D, only
 * output fields. */
static void test_output_snapshot_layout(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-layout");
	struct run *r = make_run(dir, 2, 200, 180, 7);
	assert_int_equal(output_init(r, 0), 0);
	assert_int_equal(output_snapshot(r), 0);
	char *path = join(dir, "snapshot_0000.h5");
	hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	assert_true(file >= 0);

	hid_t g = H5Gopen2(file, "Header", H5P_DEFAULT);
	assert_true(g >= 0);
	double box[3], mt[2];
	uint64_t total[2];
	int dim;
	hid_t a = H5Aopen(g, "BoxSize", H5P_DEFAULT);
	assert_true(H5Aread(a, H5T_NATIVE_DOUBLE, box) >= 0);
	H5Aclose(a);
	assert_true(box[0] == 4.0 && box[1] == 2.0 && box[2] == 0.0);
	a = H5Aopen(g, "MassTable", H5P_DEFAULT);
	assert_true(H5Aread(a, H5T_NATIVE_DOUBLE, mt) >= 0);
	H5Aclose(a);
	assert_true(mt[0] == 0.0 && mt[1] == 0.0);
	a = H5Aopen(g, "NumPart_Total", H5P_DEFAULT);
	assert_true(H5Aread(a, H5T_NATIVE_UINT64, total) >= 0);
	H5Aclose(a);
	assert_int_equal(total[0], r->parts.n_fluid);
	assert_int_equal(total[1], r->parts.n_solid);
	a = H5Aopen(g, "Dimension", H5P_DEFAULT);
	assert_true(H5Aread(a, H5T_NATIVE_INT, &dim) >= 0);
	H5Aclose(a);
	assert_int_equal(dim, 2);
	char s[256];
	read_attr_string(g, "Code", s, sizeof s);
	assert_string_equal(s, "sph-run");
	read_attr_string(g, "CodeVersion", s, sizeof s);
	assert_true(s[0] != '\0');
	H5Gclose(g);

	g = H5Gopen2(file, "Units", H5P_DEFAULT);
	read_attr_string(g, "Length", s, sizeof s);
	assert_string_equal(s, "m");
	read_attr_string(g, "Time", s, sizeof s);
	assert_string_equal(s, "s");
	read_attr_string(g, "Mass", s, sizeof s);
	assert_string_equal(s, "kg");
	H5Gclose(g);

	/* Every output field of the modules that are on in both groups, with its units; no
	 * other field. */
	for (int t = 0; t < 2; t++) {
		char gname[32];
		snprintf(gname, sizeof gname, "PartType%d", t);
		g = H5Gopen2(file, gname, H5P_DEFAULT);
		assert_true(g >= 0);
		for (int i = 0; i < particles_n_fields; i++) {
			const struct particles_field *f = &particles_fields[i];
			htri_t e = H5Lexists(g, f->name, H5P_DEFAULT);
			assert_int_equal(e > 0, (f->flags & PARTICLES_OUTPUT) &&
							particles_field_on(r->parts.modules, f));
			if (e <= 0)
				continue;
			hid_t d = H5Dopen2(g, f->name, H5P_DEFAULT);
			read_attr_string(d, "Units", s, sizeof s);
			assert_string_equal(s, f->units);
			hid_t sp = H5Dget_space(d);
			hsize_t dims[2] = { 0, 0 };
			int rank = H5Sget_simple_extent_dims(sp, dims, NULL);
			assert_int_equal(rank, f->components == 1 ? 1 : 2);
			assert_int_equal(dims[0], t ? r->parts.n_solid : r->parts.n_fluid);
			if (rank == 2)
				assert_int_equal(dims[1], 3);
			H5Sclose(sp);
			H5Dclose(d);
		}
		/* 2-D positions are stored as 3-D points with z = 0. */
		hid_t d = H5Dopen2(g, "Coordinates", H5P_DEFAULT);
		size_t n = t ? r->parts.n_solid : r->parts.n_fluid;
		double *xyz = malloc(n * 3 * sizeof *xyz);
		assert_true(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, xyz) >= 0);
		for (size_t i = 0; i < n; i++)
			assert_true(xyz[3 * i + 2] == 0.0 && !signbit(xyz[3 * i + 2]));
		free(xyz);
		H5Dclose(d);
		H5Gclose(g);
	}
	H5Fclose(file);
	free(path);
	free_run(r);
	rm_rf(dir);
	free(dir);
}

/* With Verlet lists a particle that crossed a periodic face is wrapped only at the next
 * build (verlet.h): the snapshot writes its position wrapped into the domain along the
 * periodic axes and every other coordinate as it stands; without lists (every position
 * already inside) nothing is changed. */
static void test_output_snapshot_wraps_periodic(void **state)
{
	(void)state;
	for (int lists = 0; lists <= 1; lists++) {
		char *dir = test_tmpdir("output-wrap");
		struct run *r = make_run(dir, 2, 300, 300, 7);
		r->verlet.on = lists;
		r->cfg.periodic = 1; /* x in [-1, 3) periodic, y in [0, 2) not */
		struct particles *P = &r->parts;
		uint64_t s = 99;
		size_t across = 0;
		for (size_t i = 0; i < P->n; i++) {
			P->x[0][i] = -1.0 + 4.0 * (double)(rng_next(&s) % 1000) / 1000.0;
			P->x[1][i] = 2.0 * (double)(rng_next(&s) % 1000) / 1000.0;
			if (i % 5 == 0)
				P->x[0][i] = 3.0 + 0.01 * (double)(i % 3);
			else if (i % 7 == 0)
				P->x[0][i] = -1.0 - 0.02;
			if (i % 11 == 0)
				P->x[1][i] = 2.01;
			across += i % 5 == 0 || i % 7 == 0;
		}
		assert_int_equal(output_init(r, 0), 0);
		assert_int_equal(output_snapshot(r), 0);
		char *path = join(dir, "snapshot_0000.h5");
		hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
		assert_true(file >= 0);
		size_t wrapped = 0;
		for (int t = 0; t < 2; t++) {
			char name[64];
			snprintf(name, sizeof name, "PartType%d/Coordinates", t);
			hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
			const size_t n = t ? P->n_solid : P->n_fluid;
			double *xyz = malloc(3 * n * sizeof *xyz);
			assert_true(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
					    xyz) >= 0);
			H5Dclose(d);
			size_t k = 0;
			for (size_t i = 0; i < P->n_active; i++) {
				if (P->kind[i] != t)
					continue;
				const double x = P->x[0][i];
				const double want = !lists     ? x
						    : x >= 3.0 ? x - 4.0
						    : x < -1.0 ? x + 4.0
							       : x;
				assert_true(xyz[3 * k] == want);
				assert_true(xyz[3 * k + 1] == P->x[1][i]);
				assert_true(!lists || (want >= -1.0 && want < 3.0));
				wrapped += want != x;
				k++;
			}
			assert_int_equal(k, n);
			free(xyz);
		}
		printf("    lists %d: %zu of %zu positions across the periodic face, %zu written "
		       "wrapped\n",
		       lists, across, P->n, wrapped);
		assert_int_equal(wrapped, lists ? across : 0);
		H5Fclose(file);
		free(path);
		free_run(r);
		rm_rf(dir);
		free(dir);
	}
}

/* A folder that holds a run's output is refused and left exactly as it was. */
static void test_output_init_refuses_earlier_output(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-refuse");
	struct run *r = make_run(dir, 2, 100, 100, 1);
	assert_int_equal(output_init(r, 0), 0);
	assert_int_equal(output_snapshot(r), 0);
	const struct output_diag_row row = { .time = 1.0, .step = 1, .dt_limit = "cfl" };
	assert_int_equal(output_diagnostics(r, &row), 0);
	free_run(r);

	static const char *const files[] = { "snapshot_0000.h5", "snapshots.xmf", "diagnostics.csv",
					     "config.resolved.yaml" };
	char *before[4], *list = listing(dir);
	size_t len[4];
	for (int i = 0; i < 4; i++)
		before[i] = slurp(dir, files[i], &len[i]);

	struct run *again = make_run(dir, 3, 50, 50, 2);
	free(again->resolved_yaml);
	again->resolved_yaml = sph_strdup("something: else\n");
	assert_int_equal(output_init(again, 0), OUTPUT_REFUSED);
	assert_null(again->out.table[OUTPUT_DIAG]);

	char *list_after = listing(dir);
	assert_string_equal(list, list_after);
	for (int i = 0; i < 4; i++) {
		size_t n;
		char *now = slurp(dir, files[i], &n);
		assert_int_equal(n, len[i]);
		assert_memory_equal(now, before[i], n);
		free(now);
		free(before[i]);
	}
	free(list);
	free(list_after);

	/* Diagnostics alone also count as earlier output. */
	char *sub = join(dir, "only-diag");
	assert_int_equal(mkdir(sub, 0777), 0);
	char *csv = join(sub, "diagnostics.csv");
	test_write_file(csv, "time\n");
	snprintf(again->cfg.output_dir, sizeof again->cfg.output_dir, "%s", sub);
	assert_int_equal(output_init(again, 0), OUTPUT_REFUSED);
	assert_false(exists(sub, "config.resolved.yaml"));
	free(csv);
	free(sub);

	free_run(again);
	rm_rf(dir);
	free(dir);
}

/* --overwrite removes our files, and only ours, and starts afresh. */
static void test_output_init_overwrite_replaces(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-overwrite");
	struct run *r = make_run(dir, 2, 100, 90, 3);
	assert_int_equal(output_init(r, 0), 0);
	assert_int_equal(output_snapshot(r), 0);
	assert_int_equal(output_snapshot(r), 0);
	free_run(r);
	char *notes = join(dir, "notes.txt");
	test_write_file(notes, "mine\n");
	char *stale = join(dir, "snapshot_0007.h5.tmp");
	test_write_file(stale, "half a file");
	char *lookalike = join(dir, "snapshot_best.h5");
	test_write_file(lookalike, "not ours");

	struct run *again = make_run(dir, 3, 60, 60, 4);
	free(again->resolved_yaml);
	again->resolved_yaml = sph_strdup("fresh: 1\n");
	assert_int_equal(output_init(again, 1), 0);
	assert_false(exists(dir, "snapshot_0000.h5"));
	assert_false(exists(dir, "snapshot_0001.h5"));
	assert_false(exists(dir, "snapshot_0007.h5.tmp"));
	assert_false(exists(dir, "snapshots.xmf"));
	assert_true(exists(dir, "notes.txt"));
	assert_true(exists(dir, "snapshot_best.h5"));
	char *yaml = slurp(dir, "config.resolved.yaml", NULL);
	assert_string_equal(yaml, "fresh: 1\n");
	free(yaml);
	assert_int_equal(output_snapshot(again), 0);
	check_snapshot(again, 0);
	free_run(again);

	char *csv = slurp(dir, "diagnostics.csv", NULL);
	assert_int_equal(count_substr(csv, "\n"), 1);
	free(csv);
	free(notes);
	free(stale);
	free(lookalike);
	rm_rf(dir);
	free(dir);
}

/* A folder as a start of a run leaves it when killed before its first checkpoint: its
 * resolved config, diagnostics rows up to `rows` (the text after the header), a snapshot and
 * the temporaries of writes it was killed in, and `extra` (a file name, or NULL). */
static void write_start(const char *dir, const char *yaml, const char *rows, const char *extra)
{
	rm_rf(dir);
	assert_int_equal(mkdir(dir, 0777), 0);
	const size_t n = strlen(rows) + 16;
	char *csv = malloc(n);
	assert_non_null(csv);
	snprintf(csv, n, "time,step,dt\n%s", rows);
	const struct {
		const char *name, *text;
	} files[] = {
		{ "config.resolved.yaml", yaml },  { "diagnostics.csv", csv },
		{ "snapshot_0000.h5", "x" },       { "snapshot_0001.h5.tmp", "x" },
		{ "checkpoint_0000.h5.tmp", "x" }, { extra, "x" },
	};
	for (size_t i = 0; i < sizeof files / sizeof files[0] && files[i].name; i++) {
		char *path = join(dir, files[i].name);
		test_write_file(path, files[i].text);
		free(path);
	}
	free(csv);
}

/* The same command after a kill before the first checkpoint starts the run over without
 * --overwrite (issue 21): the same resolved config, no checkpoint, no row at time.end. Any
 * other folder is refused and left as it was. */
static void test_output_init_starts_over_a_killed_start(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-killed-start");
	struct run *r = make_run(dir, 2, 50, 50, 5);
	free(r->resolved_yaml);
	r->resolved_yaml = sph_strdup("run: same\n");
	r->cfg.t_end = 2.0;

	/* Rows up to 1.0 and one cut short by the kill (that it would read 2 does not count). */
	write_start(dir, "run: same\n", "0.5,1,0.1\n1,2,0.1\n2,3", NULL);
	assert_int_equal(output_init(r, 0), 0);
	assert_false(exists(dir, "snapshot_0000.h5"));
	assert_false(exists(dir, "snapshot_0001.h5.tmp"));
	assert_false(exists(dir, "checkpoint_0000.h5.tmp"));
	char *yaml = slurp(dir, "config.resolved.yaml", NULL);
	assert_string_equal(yaml, "run: same\n");
	free(yaml);
	output_free(r);
	/* No row at all (killed at once) starts over too. */
	write_start(dir, "run: same\n", "", NULL);
	assert_int_equal(output_init(r, 0), 0);
	output_free(r);
	/* A long table (more than the tail that is read): its last row decides. */
	const size_t n_rows = 5000;
	char *many = malloc(n_rows * 32);
	assert_non_null(many);
	for (int finished = 0; finished < 2; finished++) {
		size_t len = 0;
		for (size_t i = 1; i <= n_rows; i++)
			len += (size_t)sprintf(many + len, "%.17g,%zu,0.1\n",
					       (finished ? 2.0 : 1.9) * (double)i / (double)n_rows,
					       i);
		write_start(dir, "run: same\n", many, NULL);
		assert_int_equal(output_init(r, 0), finished ? OUTPUT_REFUSED : 0);
		output_free(r);
	}
	free(many);

	static const struct {
		const char *yaml, *rows, *extra;
	} refused[] = {
		{ "run: Same\n", "0.5,1,0.1\n", NULL },        /* another config, by one byte */
		{ "run: same\n\n", "0.5,1,0.1\n", NULL },      /* ... or one byte longer */
		{ "run: same", "0.5,1,0.1\n", NULL },          /* ... or shorter */
		{ "run: same\n", "1,2,0.1\n2,3,0.1\n", NULL }, /* finished: a row at time.end */
		{ "run: same\n", "2.5,3,0.1\n", NULL },        /* ... or after it */
		{ "run: same\n", "0.5,1,0.1\n", "checkpoint_0000.h5" }, /* a checkpoint */
	};
	for (size_t i = 0; i < sizeof refused / sizeof refused[0]; i++) {
		write_start(dir, refused[i].yaml, refused[i].rows, refused[i].extra);
		char *before = listing(dir), *csv = slurp(dir, "diagnostics.csv", NULL);
		assert_int_equal(output_init(r, 0), OUTPUT_REFUSED);
		assert_null(r->out.table[OUTPUT_DIAG]);
		char *after = listing(dir), *csv_after = slurp(dir, "diagnostics.csv", NULL);
		assert_string_equal(before, after);
		assert_string_equal(csv, csv_after);
		free(before);
		free(after);
		free(csv);
		free(csv_after);
	}
	free_run(r);
	rm_rf(dir);
	free(dir);
}

static void test_output_init_creates_parents(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-mkdir");
	char *deep = join(dir, "a/b/c/");
	struct run *r = make_run(deep, 2, 10, 10, 5);
	assert_int_equal(output_init(r, 0), 0);
	assert_true(exists(deep, "config.resolved.yaml"));
	assert_true(exists(deep, "diagnostics.csv"));
	free_run(r);

	/* A file where the folder should be is an error, not a crash. */
	char *file = join(dir, "plain");
	test_write_file(file, "x");
	r = make_run(file, 2, 10, 10, 5);
	assert_int_equal(output_init(r, 0), -1);
	free_run(r);
	free(file);
	free(deep);
	rm_rf(dir);
	free(dir);
}

/* An existing snapshot file is never replaced, and no temporary is left behind. */
static void test_output_snapshot_never_replaces(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-noreplace");
	struct run *r = make_run(dir, 2, 50, 50, 6);
	assert_int_equal(output_init(r, 0), 0);
	assert_int_equal(output_snapshot(r), 0);
	char *path = join(dir, "snapshot_0001.h5");
	test_write_file(path, "someone else's file\n");
	assert_int_equal(output_snapshot(r), -1);
	assert_int_equal(r->snapshot_count, 1);
	char *text = slurp(dir, "snapshot_0001.h5", NULL);
	assert_string_equal(text, "someone else's file\n");
	free(text);
	assert_false(exists(dir, "snapshot_0001.h5.tmp"));
	free(path);
	free_run(r);
	rm_rf(dir);
	free(dir);
}

/* snapshots.xmf: one grid per snapshot, relative HDF5 paths, particle types with no
 * particles left out, well nested. */
static void test_output_xmf_lists_snapshots(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-xmf");
	struct run *r = make_run(dir, 3, 120, 100, 8);
	assert_int_equal(output_init(r, 0), 0);
	for (int i = 0; i < 3; i++) {
		r->time = 0.1 * i;
		if (i == 2)
			memset(r->parts.kind, PARTICLES_FLUID, r->parts.n);
		assert_int_equal(output_snapshot(r), 0);
	}
	char *x = slurp(dir, "snapshots.xmf", NULL);
	assert_int_equal(count_substr(x, "CollectionType=\"Temporal\""), 1);
	assert_int_equal(count_substr(x, "<Grid Name=\"snapshot_"), 3);
	assert_int_equal(count_substr(x, "<Time Value="), 3);
	assert_int_equal(count_substr(x, "<Grid"), count_substr(x, "</Grid>"));
	assert_int_equal(count_substr(x, "<DataItem"), count_substr(x, "</DataItem>"));
	assert_int_equal(count_substr(x, "<Attribute "), count_substr(x, "</Attribute>"));
	assert_non_null(strstr(x, "<Time Value=\"0.20000000000000001\"/>"));
	assert_non_null(strstr(x, ">snapshot_0000.h5:/PartType0/Coordinates</DataItem>"));
	assert_non_null(strstr(x, ">snapshot_0000.h5:/PartType1/Coordinates</DataItem>"));
	assert_non_null(strstr(x, ">snapshot_0002.h5:/PartType0/Velocities</DataItem>"));
	assert_null(strstr(x, "snapshot_0002.h5:/PartType1"));
	assert_null(strstr(x, dir)); /* relative paths: the folder can be moved */
	char dims[64];
	snprintf(dims, sizeof dims, "Dimensions=\"%zu 3\"", r->parts.n_active);
	assert_non_null(strstr(x, dims)); /* snapshot 2: all active particles fluid */
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		char item[128];
		snprintf(item, sizeof item, "snapshot_0001.h5:/PartType0/%s<", f->name);
		/* every output field of the modules that are on, and no other */
		const int on = !f->module || (r->parts.modules & f->module);
		assert_int_equal(strstr(x, item) != NULL, on && (f->flags & PARTICLES_OUTPUT));
	}
	assert_int_equal(count_substr(x, "AttributeType=\"Vector\""), 3 * 2 - 1);
	free(x);
	free_run(r);
	rm_rf(dir);
	free(dir);
}

/* A run that takes over a folder at snapshot_count > 0 lists the earlier snapshots too. */
static void test_output_xmf_includes_earlier_snapshots(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-xmf-continue");
	struct run *r = make_run(dir, 2, 40, 40, 9);
	assert_int_equal(output_init(r, 0), 0);
	assert_int_equal(output_snapshot(r), 0);
	assert_int_equal(output_snapshot(r), 0);
	free_run(r);

	r = make_run(dir, 2, 40, 40, 10);
	r->snapshot_count = 2;
	assert_int_equal(output_snapshot(r), 0);
	char *x = slurp(dir, "snapshots.xmf", NULL);
	assert_int_equal(count_substr(x, "<Grid Name=\"snapshot_"), 3);
	assert_non_null(strstr(x, "snapshot_0002.h5:/PartType0/Coordinates"));
	free(x);
	free_run(r);
	rm_rf(dir);
	free(dir);
}

static void test_output_diagnostics_rows(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-diag");
	struct run *r = make_run(dir, 2, 10, 10, 11);
	assert_int_equal(output_init(r, 0), 0);
	for (int i = 0; i < 5; i++) {
		const struct output_diag_row row = {
			.time = 0.1 * i,
			.step = 10 * i,
			.dt = 1.0 / 7.0,
			.dt_limit = "cfl",
			.kinetic = 0.5,
			.potential = -2.5,
			.internal = 1.25,
			.total = -0.75,
			.max_density_error = 0.01,
			.max_compression = 0.25,
			.max_speed = 3.0,
			.lost = (uint64_t)i,
		};
		assert_int_equal(output_diagnostics(r, &row), 0);
	}
	/* Rows are flushed as they are written. */
	char *csv = slurp(dir, "diagnostics.csv", NULL);
	assert_int_equal(count_substr(csv, "\n"), 6);
	static const char header[] = "time,step,dt,dt_limit,kinetic_energy,potential_energy,"
				     "internal_energy,total_energy,max_density_error,"
				     "max_compression,max_speed,lost\n";
	assert_int_equal(strncmp(csv, header, sizeof header - 1), 0);
	const char *last = strstr(csv, "\n0.40000000000000002,40,");
	assert_non_null(last);
	double dt = strtod(strchr(last + 1, ',') + 4, NULL);
	assert_true(dt == 1.0 / 7.0);
	assert_non_null(strstr(last, ",cfl,0.5,-2.5,1.25,-0.75,0.01,0.25,3,4\n"));
	free(csv);
	free_run(r);
	rm_rf(dir);
	free(dir);
}

static void test_output_read_reports_bad_files(void **state)
{
	(void)state;
	char *dir = test_tmpdir("output-read");
	struct output_header h;
	struct particles q;
	char *missing = join(dir, "nothing.h5");
	assert_int_equal(output_snapshot_read(missing, &h, &q, NULL), -1);
	char *text = join(dir, "text.h5");
	test_write_file(text, "not hdf5\n");
	assert_int_equal(output_snapshot_read(text, &h, &q, NULL), -1);

	/* A valid HDF5 file without our header. */
	char *empty = join(dir, "empty.h5");
	hid_t f = H5Fcreate(empty, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
	assert_true(f >= 0);
	H5Fclose(f);
	assert_int_equal(output_snapshot_read(empty, &h, &q, NULL), -1);
	free(missing);
	free(text);
	free(empty);
	rm_rf(dir);
	free(dir);
}

int main(void)
{
	log_quiet = 1;
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_output_snapshot_roundtrip_2d),
		cmocka_unit_test(test_output_snapshot_roundtrip_3d),
		cmocka_unit_test(test_output_blocks),
		cmocka_unit_test(test_output_fletcher32_matches_hdf5),
		cmocka_unit_test(test_output_snapshot_layout),
		cmocka_unit_test(test_output_snapshot_wraps_periodic),
		cmocka_unit_test(test_output_init_refuses_earlier_output),
		cmocka_unit_test(test_output_init_overwrite_replaces),
		cmocka_unit_test(test_output_init_starts_over_a_killed_start),
		cmocka_unit_test(test_output_init_creates_parents),
		cmocka_unit_test(test_output_snapshot_never_replaces),
		cmocka_unit_test(test_output_xmf_lists_snapshots),
		cmocka_unit_test(test_output_xmf_includes_earlier_snapshots),
		cmocka_unit_test(test_output_diagnostics_rows),
		cmocka_unit_test(test_output_read_reports_bad_files),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
