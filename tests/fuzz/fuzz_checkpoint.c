/* fuzz_checkpoint.c: the checkpoint reader as `sph-run --restart FILE` runs it
 * (output_checkpoint_config, the stored config loaded, run_init_restart), and the snapshot
 * reader (output_snapshot_read) on the same file.
 *
 * HDF5 itself is not what is fuzzed: raw bytes mostly stop in its own checks. The input is a
 * list of edits to one valid checkpoint, made once at start-up by a short run of a small
 * scene (in /dev/shm when there is one). Each edit is an opcode byte and its operands (bytes
 * missing at the end of the input read as 0):
 *
 *   0 PATCH  off:u32 len:u8 bytes   overwrite bytes of the file at off (mod its size)
 *   1 XOR    off:u32 mask:u8        flip bits of one byte: the damage a disk does
 *   2 CUT    size:u32               truncate the file to size (mod its size)
 *   3 ATTR   grp:u8 idx:u8 type:u8 count:u8 value:8   replace the idx-th attribute of
 *            /Checkpoint or /Header by one of another type (int32, int64, uint64, double,
 *            string) and count (scalar, 1, 2 or 3 values)
 *   4 UNATTR grp:u8 idx:u8          delete an attribute
 *   5 UNLINK idx:u8                 delete /Checkpoint, /Header, /Config, /PartType0,1 or a
 *                                   dataset of /Checkpoint
 *   6 RESIZE idx:u8 rows:u16 cols:u8   rewrite a /Checkpoint dataset with another shape
 *   7 POKE   idx:u8 row:u16 byte:u8 value:8   overwrite one value of a /Checkpoint dataset
 *                                   (NaN, huge counts, negative kinds, ...)
 *   8 CONFIG len:u16 bytes          replace /Config by other text
 *   9 RESEAL                        afterwards, recompute ConfigHash and StateChecksum from
 *                                   what the file then holds, so that the edits reach the
 *                                   code behind the checksums (the file's seal, which a
 *                                   restart checks first, is always made anew after edits
 *                                   3-9: they are edits, not damage)
 *
 * Edits 3-9 go through the HDF5 API (the file stays well-formed HDF5); 0-2 are then made to
 * the bytes. What must hold, besides no crash, sanitizer report, leak or HDF5 handle left
 * open: a file that only took byte damage (0-2) is either refused or restarts into exactly
 * the run it was written from, config and state bit for bit (docs/output.md: what guards
 * what). A restart that is accepted also takes one force evaluation. */
#include <errno.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hdf5.h>

#include "fuzz.h"
#include "log.h"
#include "output_internal.h"
#include "run.h"

/* A small 2D scene (about 60 particles) with Verlet lists and leapfrog, so that every
 * checkpointed field is in use; its final checkpoint is the file each input edits. */
static const char fuzz_scene[] = "dimension: 2\n"
				 "domain: {min: [-0.3, -0.3], max: [1.3, 1.3]}\n"
				 "particles: {spacing: 0.1, support_factor: 2.0}\n"
				 "physics:\n"
				 "  eos: {type: tait, sound_speed: 20}\n"
				 "  viscosity: {type: muller, mu: 1.0}\n"
				 "  gravity: [0, -9.81]\n"
				 "solver: {verlet_skin: 0.2}\n"
				 "time: {end: 0.004, integrator: leapfrog}\n"
				 "output: {snapshot_interval: 0}\n"
				 "blocks:\n"
				 "  - {name: water, kind: fluid, shape: box, min: [0, 0], max: [0.4, 0.4]}\n"
				 "  - {name: floor, kind: solid, shape: box, min: [-0.2, -0.2], "
				 "max: [1.2, 0]}\n";

/* What every input shares: the folder, the valid checkpoint's bytes, and the run and config
 * it restarts into. */
static struct {
	char dir[256], path[320];
	unsigned char *image;
	size_t size;
	struct config *cfg;
	struct run *run;
} base;

static void fuzz_cleanup(void)
{
	char name[400];
	unlink(base.path);
	snprintf(name, sizeof name, "%s/checkpoint_0000.h5", base.dir);
	unlink(name);
	snprintf(name, sizeof name, "%s/snapshot_0000.h5", base.dir);
	unlink(name);
	snprintf(name, sizeof name, "%s/snapshot_0001.h5", base.dir);
	unlink(name);
	const char *const own[] = { "snapshots.xmf", "diagnostics.csv", "config.resolved.yaml" };
	for (size_t i = 0; i < sizeof own / sizeof own[0]; i++) {
		snprintf(name, sizeof name, "%s/%s", base.dir, own[i]);
		unlink(name);
	}
	rmdir(base.dir);
	if (base.run) {
		run_free(base.run);
		free(base.run);
	}
	free(base.cfg);
	free(base.image);
}

static unsigned char *fuzz_read_file(const char *path, size_t *size)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	fseek(f, 0, SEEK_END);
	const long n = ftell(f);
	rewind(f);
	unsigned char *b = n > 0 ? malloc((size_t)n) : NULL;
	if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
		free(b);
		b = NULL;
	}
	fclose(f);
	*size = b ? (size_t)n : 0;
	return b;
}

static int fuzz_write_file(const char *path, const unsigned char *b, size_t n)
{
	FILE *f = fopen(path, "wb");
	if (!f)
		return -1;
	const int bad = fwrite(b, 1, n, f) != n;
	return fclose(f) || bad ? -1 : 0;
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
	(void)argc;
	(void)argv;
	log_quiet = 1;
	H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
	const char *tmp = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : getenv("TMPDIR");
	snprintf(base.dir, sizeof base.dir, "%s/sph-fuzz-ckpt-XXXXXX", tmp ? tmp : "/tmp");
	if (!mkdtemp(base.dir))
		fuzz_fail("cannot make a temporary folder");
	atexit(fuzz_cleanup);
	char set_dir[300];
	snprintf(set_dir, sizeof set_dir, "output.dir=%s", base.dir);
	const struct config_override over[] = { { set_dir } };
	base.cfg = calloc(1, sizeof *base.cfg);
	struct run *r = calloc(1, sizeof *r);
	if (!base.cfg || !r || config_load_string(base.cfg, "fuzz-scene", fuzz_scene, over, 1))
		fuzz_fail("the harness's scene does not load");
	run_init(r, base.cfg, 1);
	if (run_simulate(r, 0) != SPH_EXIT_OK)
		fuzz_fail("the harness's scene does not run");
	run_free(r);
	free(r);
	char name[400];
	snprintf(name, sizeof name, "%s/checkpoint_0000.h5", base.dir);
	base.image = fuzz_read_file(name, &base.size);
	snprintf(base.path, sizeof base.path, "%s/input.h5", base.dir);
	base.run = calloc(1, sizeof *base.run);
	if (!base.image || !base.run || run_init_restart(base.run, base.cfg, 1, name))
		fuzz_fail("the harness's checkpoint does not restart");
	return 0;
}

/* ---- reading the input ---------------------------------------------------------------- */

struct fuzz_cursor {
	const uint8_t *data;
	size_t size, at;
};

static unsigned fuzz_u8(struct fuzz_cursor *c)
{
	return c->at < c->size ? c->data[c->at++] : 0;
}

static unsigned fuzz_u16(struct fuzz_cursor *c)
{
	const unsigned lo = fuzz_u8(c);
	return lo | fuzz_u8(c) << 8;
}

static uint32_t fuzz_u32(struct fuzz_cursor *c)
{
	const uint32_t lo = fuzz_u16(c);
	return lo | (uint32_t)fuzz_u16(c) << 16;
}

static void fuzz_bytes(struct fuzz_cursor *c, unsigned char *out, size_t n)
{
	for (size_t i = 0; i < n; i++)
		out[i] = (unsigned char)fuzz_u8(c);
}

/* ---- edits through the HDF5 API --------------------------------------------------------- */

static herr_t fuzz_count_attr(hid_t g, const char *name, const H5A_info_t *info, void *n)
{
	(void)g;
	(void)name;
	(void)info;
	++*(hsize_t *)n;
	return 0;
}

/* The idx-th (mod count) member of group `g` or attribute of object `g`, into `name`. */
static int fuzz_nth(hid_t g, unsigned idx, int attribute, char *name, size_t size)
{
	hsize_t n = 0;
	if (attribute) {
		/* (counted by iterating: H5Oget_info's signature differs between 1.10 and 1.12) */
		if (H5Aiterate2(g, H5_INDEX_NAME, H5_ITER_INC, NULL, fuzz_count_attr, &n) < 0)
			return -1;
	} else {
		H5G_info_t info;
		if (H5Gget_info(g, &info) < 0)
			return -1;
		n = info.nlinks;
	}
	if (n == 0)
		return -1;
	const hsize_t i = idx % n;
	const ssize_t len = attribute ? H5Aget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i,
							   name, size, H5P_DEFAULT)
				      : H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i,
							   name, size, H5P_DEFAULT);
	return len > 0 && (size_t)len < size ? 0 : -1;
}

static void fuzz_edit_attr(hid_t file, struct fuzz_cursor *c, int replace)
{
	const char *gname = fuzz_u8(c) & 1 ? "Header" : "Checkpoint";
	const unsigned idx = fuzz_u8(c), type = fuzz_u8(c) % 5, count = fuzz_u8(c) % 4;
	unsigned char value[8] = { 0 };
	if (replace)
		fuzz_bytes(c, value, sizeof value);
	char name[128];
	hid_t g = H5Gopen2(file, gname, H5P_DEFAULT);
	if (g < 0)
		return;
	if (fuzz_nth(g, idx, 1, name, sizeof name) == 0 && H5Adelete(g, name) >= 0 && replace) {
		const hid_t types[] = { H5T_STD_I32LE, H5T_STD_I64LE, H5T_STD_U64LE,
					H5T_IEEE_F64LE };
		hid_t t = type < 4 ? H5Tcopy(types[type]) : H5Tcopy(H5T_C_S1);
		if (type == 4)
			H5Tset_size(t, sizeof value);
		const hsize_t dims = count;
		hid_t space = count ? H5Screate_simple(1, &dims, NULL) : H5Screate(H5S_SCALAR);
		unsigned char buf[3 * sizeof value];
		for (unsigned k = 0; k < 3; k++)
			memcpy(buf + k * sizeof value, value, sizeof value);
		hid_t a = H5Acreate2(g, name, t, space, H5P_DEFAULT, H5P_DEFAULT);
		if (a >= 0) {
			/* the value's bytes as the file type's own (the sizes differ: bytes) */
			H5Awrite(a, t, buf);
			H5Aclose(a);
		}
		H5Sclose(space);
		H5Tclose(t);
	}
	H5Gclose(g);
}

static void fuzz_unlink(hid_t file, struct fuzz_cursor *c)
{
	const unsigned idx = fuzz_u8(c);
	const char *const top[] = { "Checkpoint", "Header", "Config", "PartType0", "PartType1" };
	if (idx % 8 < 5) {
		H5Ldelete(file, top[idx % 8], H5P_DEFAULT);
		return;
	}
	char name[128];
	hid_t g = H5Gopen2(file, "Checkpoint", H5P_DEFAULT);
	if (g >= 0 && fuzz_nth(g, idx / 8, 0, name, sizeof name) == 0)
		H5Ldelete(g, name, H5P_DEFAULT);
	if (g >= 0)
		H5Gclose(g);
}

/* Rewrite /Checkpoint's idx-th dataset as `rows` x `cols` of its own type, its old values
 * repeated; or, resize == 0, overwrite `nbytes` bytes of one value. */
static void fuzz_edit_dataset(hid_t file, struct fuzz_cursor *c, int resize)
{
	const unsigned idx = fuzz_u8(c);
	const unsigned rows = fuzz_u16(c) % 1024, cols = resize ? fuzz_u8(c) % 5 : fuzz_u8(c);
	unsigned char value[8] = { 0 };
	if (!resize)
		fuzz_bytes(c, value, sizeof value);
	char name[128];
	hid_t g = H5Gopen2(file, "Checkpoint", H5P_DEFAULT);
	if (g < 0)
		return;
	hid_t d = -1, t = -1, space = -1;
	unsigned char *buf = NULL;
	if (fuzz_nth(g, idx, 0, name, sizeof name) || (d = H5Dopen2(g, name, H5P_DEFAULT)) < 0 ||
	    (t = H5Dget_type(d)) < 0 || (space = H5Dget_space(d)) < 0)
		goto out;
	const size_t tsize = H5Tget_size(t);
	const hssize_t n = H5Sget_simple_extent_npoints(space);
	if (tsize == 0 || tsize > 64 || n <= 0 || n > (1 << 20))
		goto out;
	buf = calloc((size_t)n, tsize);
	if (!buf || H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
		goto out;
	if (!resize) {
		/* the row-th element, from its (cols mod size)-th byte on */
		const size_t skip = cols % tsize, at = (rows % (size_t)n) * tsize + skip;
		const size_t len = tsize - skip < sizeof value ? tsize - skip : sizeof value;
		memcpy(buf + at, value, len);
		H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
		goto out;
	}
	hid_t dcpl = H5Dget_create_plist(d);
	H5Dclose(d);
	d = -1;
	H5Ldelete(g, name, H5P_DEFAULT);
	const hsize_t dims[2] = { rows, cols };
	const size_t total = (size_t)rows * (cols ? cols : 1);
	hid_t nspace = H5Screate_simple(cols ? 2 : 1, dims, NULL);
	unsigned char *nbuf = calloc(total ? total : 1, tsize);
	for (size_t i = 0; nbuf && i < total; i++)
		memcpy(nbuf + i * tsize, buf + (i % (size_t)n) * tsize, tsize);
	/* the old chunked, checksummed layout, unless it cannot hold the new shape */
	hid_t nd = H5Dcreate2(g, name, t, nspace, H5P_DEFAULT, dcpl, H5P_DEFAULT);
	if (nd < 0)
		nd = H5Dcreate2(g, name, t, nspace, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
	if (nd >= 0 && nbuf && total > 0)
		H5Dwrite(nd, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, nbuf);
	if (nd >= 0)
		H5Dclose(nd);
	free(nbuf);
	H5Sclose(nspace);
	H5Pclose(dcpl);
out:
	free(buf);
	if (space >= 0)
		H5Sclose(space);
	if (t >= 0)
		H5Tclose(t);
	if (d >= 0)
		H5Dclose(d);
	H5Gclose(g);
}

static void fuzz_edit_config(hid_t file, struct fuzz_cursor *c)
{
	const unsigned len = fuzz_u16(c) % 4096;
	char *text = calloc(len + 1, 1);
	if (!text)
		return;
	fuzz_bytes(c, (unsigned char *)text, len);
	/* the stored string type (padding, character set), with the new length */
	hid_t old = H5Dopen2(file, "Config", H5P_DEFAULT);
	hid_t t = old >= 0 ? H5Dget_type(old) : H5Tcopy(H5T_C_S1), space = H5Screate(H5S_SCALAR);
	if (old >= 0)
		H5Dclose(old);
	H5Ldelete(file, "Config", H5P_DEFAULT);
	/* (a type that does not take the new size is not written from the shorter buffer) */
	const int sized = H5Tset_size(t, len ? len : 1) >= 0 && H5Tget_size(t) == (len ? len : 1);
	hid_t d = sized ? H5Dcreate2(file, "Config", t, space, H5P_DEFAULT, H5P_DEFAULT,
				     H5P_DEFAULT)
			: -1;
	if (d >= 0) {
		H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, text);
		H5Dclose(d);
	}
	H5Sclose(space);
	H5Tclose(t);
	free(text);
}

/* ConfigHash and StateChecksum recomputed from what the file holds (as the reader reads it),
 * the way a writer would have written them. */
static void fuzz_reseal(hid_t file)
{
	hid_t g = H5Gopen2(file, "Checkpoint", H5P_DEFAULT);
	if (g < 0)
		return;
	char *yaml = NULL;
	if (output_read_config(base.path, file, &yaml) == 0) {
		const uint64_t hash = output_checkpoint_config_hash(yaml);
		H5Adelete(g, "ConfigHash");
		output_h5_attr_write(base.path, g, "ConfigHash", H5T_STD_U64LE, H5T_NATIVE_UINT64, 1,
				     &hash);
		free(yaml);
	}
	struct run *r = calloc(1, sizeof *r);
	int ok = r != NULL;
	for (int i = 0; ok && i < run_state_n_fields; i++) {
		const struct run_state_field *sf = &run_state_fields[i];
		uint64_t v = 0;
		const hid_t mt = sf->type == RUN_STATE_INT      ? H5T_NATIVE_INT
				 : sf->type == RUN_STATE_INT64  ? H5T_NATIVE_INT64
				 : sf->type == RUN_STATE_DOUBLE ? H5T_NATIVE_DOUBLE
							: H5T_NATIVE_UINT64;
		ok = output_h5_attr_read(base.path, g, sf->name, mt, 1, &v) == 0;
		if (sf->type == RUN_STATE_SIZE)
			*(size_t *)((char *)r + sf->offset) = (size_t)v;
		else
			memcpy((char *)r + sf->offset,
			       &v, sf->type == RUN_STATE_INT ? sizeof(int) : sizeof v);
	}
	if (ok) {
		const uint64_t state = output_checkpoint_state_hash(r);
		H5Adelete(g, "StateChecksum");
		output_h5_attr_write(base.path, g, "StateChecksum", H5T_STD_U64LE,
				     H5T_NATIVE_UINT64, 1, &state);
	}
	free(r);
	H5Gclose(g);
}

/* ---- one input ---------------------------------------------------------------------------- */

/* Whether every HDF5 object the library code opened has been closed again. */
static void fuzz_check_closed(const char *after)
{
	const ssize_t open = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
	if (open != 0) {
		fprintf(stderr, "fuzz: %zd HDF5 objects left open after %s\n", open, after);
		fuzz_fail("HDF5 handles leaked");
	}
}

/* The restart as main.c's --restart runs it, on base.path; returns 0 when it was accepted,
 * with the restarted run in *out (the caller frees it). */
static int fuzz_restart(struct run **out, struct config *stored)
{
	char *yaml = NULL, name[400];
	if (output_checkpoint_config(base.path, &yaml))
		return -1;
	snprintf(name, sizeof name, "%s:/Config", base.path);
	const int bad_config = config_load_string(stored, name, yaml, NULL, 0);
	free(yaml);
	if (bad_config)
		return -1;
	/* main.c: the restart continues in the checkpoint's folder */
	memcpy(stored->output_dir, base.dir, strlen(base.dir) + 1);
	struct run *r = calloc(1, sizeof *r);
	if (!r)
		fuzz_fail("out of memory");
	if (run_init_restart(r, stored, 1, base.path)) {
		free(r);
		return -1;
	}
	*out = r;
	return 0;
}

/* The operands of edit `op` that start at c->at: their length (as far as the input goes). */
static size_t fuzz_operands(unsigned op, const struct fuzz_cursor *c)
{
	const size_t left = c->size - c->at, at = c->at;
	size_t len = 0;
	switch (op) {
	case 0:
		len = 5 + (left > 4 ? c->data[at + 4] % 16 : 0);
		break;
	case 1:
		len = 5;
		break;
	case 2:
		len = 4;
		break;
	case 3:
	case 7:
		len = 12;
		break;
	case 4:
		len = 2;
		break;
	case 5:
		len = 1;
		break;
	case 6:
		len = 4;
		break;
	case 8:
		len = 2 + (left > 1 ? (c->data[at] | (size_t)c->data[at + 1] << 8) % 4096 : 0);
		break;
	}
	return len < left ? len : left;
}

/* The next edit: its opcode, and a cursor over its operands alone. */
static unsigned fuzz_next(struct fuzz_cursor *c, struct fuzz_cursor *args)
{
	const unsigned op = fuzz_u8(c) % 10;
	const size_t len = fuzz_operands(op, c);
	*args = (struct fuzz_cursor){ c->data + c->at, len, 0 };
	c->at += len;
	return op;
}

/* Edits 3-9, through HDF5, on base.path holding `image`; returns whether there was one. */
static int fuzz_edit_file(const uint8_t *data, size_t size, const unsigned char *image,
			  size_t n)
{
	struct fuzz_cursor c = { data, size, 0 }, a;
	int any = 0, reseal = 0;
	while (c.at < c.size) {
		const unsigned op = fuzz_next(&c, &a);
		if (op <= 2)
			continue;
		if (!any && fuzz_write_file(base.path, image, n))
			fuzz_fail("cannot write the input file");
		any = 1;
		hid_t file = H5Fopen(base.path, H5F_ACC_RDWR, H5P_DEFAULT);
		if (file < 0)
			break;
		switch (op) {
		case 3:
		case 4:
			fuzz_edit_attr(file, &a, op == 3);
			break;
		case 5:
			fuzz_unlink(file, &a);
			break;
		case 6:
		case 7:
			fuzz_edit_dataset(file, &a, op == 6);
			break;
		case 8:
			fuzz_edit_config(file, &a);
			break;
		default:
			reseal = 1;
		}
		H5Fclose(file);
	}
	if (reseal) {
		hid_t file = H5Fopen(base.path, H5F_ACC_RDWR, H5P_DEFAULT);
		if (file >= 0) {
			fuzz_reseal(file);
			H5Fclose(file);
		}
	}
	/* An edit through HDF5 is no damage: the file's seal is made anew, so that the edits
	 * reach the checks behind it (byte damage, edits 0-2, comes after and is not). */
	if (any && output_checkpoint_seal(base.path))
		fuzz_fail("cannot reseal the input file");
	return any;
}

/* Edits 0-2 on the bytes `image` (n of them; CUT shortens n). */
static void fuzz_edit_bytes(const uint8_t *data, size_t size, unsigned char *image, size_t *n)
{
	struct fuzz_cursor c = { data, size, 0 }, a;
	while (c.at < c.size) {
		const unsigned op = fuzz_next(&c, &a);
		if (op > 2 || *n == 0)
			continue;
		const uint32_t off = fuzz_u32(&a);
		if (op == 2) {
			*n = off % *n;
		} else if (op == 1) {
			image[off % *n] ^= (unsigned char)fuzz_u8(&a);
		} else {
			const unsigned len = fuzz_u8(&a) % 16;
			for (unsigned k = 0; k < len; k++)
				image[(off + k) % *n] = (unsigned char)fuzz_u8(&a);
		}
	}
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	unsigned char *image = malloc(base.size);
	if (!image)
		fuzz_fail("out of memory");
	memcpy(image, base.image, base.size);
	size_t n = base.size;
	const int semantic = fuzz_edit_file(data, size, image, n);
	if (semantic) {
		free(image);
		image = fuzz_read_file(base.path, &n);
		if (!image)
			fuzz_fail("cannot read the edited file back");
	}
	fuzz_check_closed("the harness's edits");
	fuzz_edit_bytes(data, size, image, &n);
	if (fuzz_write_file(base.path, image, n))
		fuzz_fail("cannot write the input file");
	free(image);

	struct config *stored = calloc(1, sizeof *stored);
	struct run *r = NULL;
	if (!stored)
		fuzz_fail("out of memory");
	if (fuzz_restart(&r, stored) == 0) {
		if (!semantic) {
			/* only byte damage, and accepted: it must be the run it was written from */
			char what[128], keys[1][128];
			if (config_diff(base.cfg, stored, 0, keys, 1)) {
				fprintf(stderr, "fuzz: config key %s differs\n", keys[0]);
				fuzz_fail("a damaged checkpoint restarted with another config");
			}
			if (run_compare(base.run, r, what, sizeof what)) {
				fprintf(stderr, "fuzz: %s differs\n", what);
				fuzz_fail("a damaged checkpoint restarted into another state");
			}
		}
		run_forces(r);
		run_check(r, 0);
		run_free(r);
		free(r);
	}
	free(stored);
	fuzz_check_closed("the restart");
	struct output_header h;
	struct particles p;
	char *yaml = NULL;
	if (output_snapshot_read(base.path, &h, &p, &yaml) == 0) {
		particles_free(&p);
		free(yaml);
	}
	fuzz_check_closed("the snapshot reader");
	return 0;
}
