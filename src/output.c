/* output.c: the output folder of a run: resolved config, HDF5 snapshots, their XDMF index
 * and the diagnostics table. The layout is described in docs/output.md.
 *
 * Snapshot datasets are driven by particles_fields[]: every field flagged PARTICLES_OUTPUT is
 * written by output_snapshot(), read back by output_snapshot_read() and listed in
 * snapshots.xmf, so no list of datasets is kept here. Files are written under a temporary
 * name, synced and renamed, so a crash never leaves a half-written file under a final name. */
#include "output.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <limits.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>

#include "log.h"
#include "run.h"

#ifndef SPH_VERSION
#define SPH_VERSION "unknown"
#endif

#define OUTPUT_PATH_LEN (CONFIG_PATH_LEN + 64)
/* Rows per HDF5 chunk: large enough to keep the per-chunk overhead small, small enough that a
 * vector chunk (3 doubles a row) stays well under a MiB. */
#define OUTPUT_CHUNK_ROWS 16384

static const char diag_name[] = "diagnostics.csv";
static const char config_name[] = "config.resolved.yaml";
static const char xmf_name[] = "snapshots.xmf";
static const char diag_header[] = "time,step,dt,dt_limit,kinetic_energy,potential_energy,"
				  "max_density_error,max_speed,lost\n";

/* ---- small helpers ------------------------------------------------------------------------ */

static int path_join(char *buf, size_t size, const char *dir, const char *name)
{
	int n = snprintf(buf, size, "%s/%s", dir, name);
	if (n < 0 || (size_t)n >= size) {
		log_error("%s/%s: path too long", dir, name);
		return -1;
	}
	return 0;
}

/* A snapshot number's file name; `suffix` is "" or ".tmp". */
static void snapshot_name(char *buf, size_t size, int number, const char *suffix)
{
	snprintf(buf, size, "snapshot_%04d.h5%s", number, suffix);
}

/* Create `path` and its missing parents, like mkdir -p. */
static int mkdir_p(const char *path)
{
	char buf[OUTPUT_PATH_LEN];
	size_t len = strlen(path);
	if (len == 0) {
		log_error("output directory: empty path");
		return -1;
	}
	if (len >= sizeof buf) {
		log_error("%s: path too long", path);
		return -1;
	}
	memcpy(buf, path, len + 1);
	for (size_t i = 1; i <= len; i++) {
		if (buf[i] != '/' && buf[i] != '\0')
			continue;
		char c = buf[i];
		buf[i] = '\0';
		if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
			log_error("%s: cannot create directory: %s", buf, strerror(errno));
			return -1;
		}
		buf[i] = c;
	}
	struct stat st;
	if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode)) {
		log_error("%s: not a directory", path);
		return -1;
	}
	return 0;
}

/* Make a rename in `dir` durable. File systems that cannot sync a directory say EINVAL. */
static int sync_dir(const char *dir)
{
	int fd = open(dir, O_RDONLY | O_DIRECTORY);
	if (fd < 0) {
		log_error("%s: cannot open directory: %s", dir, strerror(errno));
		return -1;
	}
	int rc = 0;
	if (fsync(fd) != 0 && errno != EINVAL) {
		log_error("%s: cannot sync directory: %s", dir, strerror(errno));
		rc = -1;
	}
	close(fd);
	return rc;
}

static int sync_file(const char *path)
{
	int fd = open(path, O_RDONLY);
	if (fd < 0) {
		log_error("%s: cannot open: %s", path, strerror(errno));
		return -1;
	}
	int rc = 0;
	if (fsync(fd) != 0) {
		log_error("%s: cannot sync: %s", path, strerror(errno));
		rc = -1;
	}
	close(fd);
	return rc;
}

/* Move the finished `tmp` to `path` in `dir`, durably. */
static int commit_file(const char *dir, const char *tmp, const char *path)
{
	if (sync_file(tmp))
		return -1;
	if (rename(tmp, path) != 0) {
		log_error("%s: cannot rename to %s: %s", tmp, path, strerror(errno));
		return -1;
	}
	return sync_dir(dir);
}

/* Write `len` bytes of `text` to dir/name through dir/name.tmp. */
static int write_file_atomic(const char *dir, const char *name, const char *text, size_t len)
{
	char path[OUTPUT_PATH_LEN], tmp[OUTPUT_PATH_LEN + 8];
	if (path_join(path, sizeof path, dir, name))
		return -1;
	snprintf(tmp, sizeof tmp, "%s.tmp", path);

	FILE *f = fopen(tmp, "w");
	if (!f) {
		log_error("%s: cannot create: %s", tmp, strerror(errno));
		return -1;
	}
	if (fwrite(text, 1, len, f) != len || fflush(f) != 0) {
		log_error("%s: cannot write: %s", tmp, strerror(errno));
		fclose(f);
		goto out_unlink;
	}
	if (fclose(f) != 0) {
		log_error("%s: cannot close: %s", tmp, strerror(errno));
		goto out_unlink;
	}
	if (commit_file(dir, tmp, path))
		goto out_unlink;
	return 0;

out_unlink:
	unlink(tmp);
	return -1;
}

/* Whether `name` is PREFIX<digits>.h5 or PREFIX<digits>.h5.tmp; the number goes to *number
 * (when not NULL), negated for a .tmp file. */
static int numbered_file(const char *name, const char *prefix, long *number)
{
	const size_t n = strlen(prefix);
	if (strncmp(name, prefix, n) != 0)
		return 0;
	const char *s = name + n;
	size_t digits = strspn(s, "0123456789");
	if (digits == 0 || digits > 9)
		return 0;
	const int tmp = strcmp(s + digits, ".h5.tmp") == 0;
	if (!tmp && strcmp(s + digits, ".h5") != 0)
		return 0;
	if (number) {
		*number = strtol(s, NULL, 10);
		if (tmp)
			*number = -1 - *number;
	}
	return 1;
}

/* Whether `name` is a file that sph-run writes into an output folder (or the temporary it
 * writes first). Only these are counted as earlier output and removed by --overwrite. */
static int is_own_file(const char *name)
{
	static const char *const fixed[] = { diag_name, config_name, xmf_name };
	for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) {
		size_t n = strlen(fixed[i]);
		if (strncmp(name, fixed[i], n) == 0 &&
		    (name[n] == '\0' || strcmp(name + n, ".tmp") == 0))
			return 1;
	}
	return numbered_file(name, "snapshot_", NULL) || numbered_file(name, "checkpoint_", NULL);
}

/* Count (and if `remove`, delete) sph-run's files in `dir`. The first one found is named in
 * `first`. Returns the count, or -1 on error. */
static long own_files(const char *dir, int remove, char *first, size_t first_size)
{
	DIR *d = opendir(dir);
	if (!d) {
		log_error("%s: cannot read directory: %s", dir, strerror(errno));
		return -1;
	}
	long count = 0;
	struct dirent *e;
	while ((errno = 0, e = readdir(d))) {
		if (!is_own_file(e->d_name))
			continue;
		if (count == 0 && first)
			snprintf(first, first_size, "%s", e->d_name);
		count++;
		if (!remove)
			continue;
		char path[OUTPUT_PATH_LEN];
		if (path_join(path, sizeof path, dir, e->d_name))
			goto out_close;
		if (unlink(path) != 0) {
			log_error("%s: cannot remove: %s", path, strerror(errno));
			goto out_close;
		}
	}
	if (errno != 0) {
		log_error("%s: cannot read directory: %s", dir, strerror(errno));
		goto out_close;
	}
	closedir(d);
	return count;

out_close:
	closedir(d);
	return -1;
}

/* ---- HDF5 helpers ------------------------------------------------------------------------- */

/* HDF5 prints its error stack to stderr by default; we report our own message instead. */
static void hdf5_quiet(void)
{
	H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

static herr_t hdf5_innermost(unsigned n, const H5E_error2_t *e, void *data)
{
	if (n == 0 && e->desc && e->desc[0])
		snprintf(data, 512, "%s", e->desc);
	return 0;
}

/* Log "path:/object: what: cause", the cause being the innermost entry of HDF5's error
 * stack. The next HDF5 call clears that stack, so call this right after the failing one. */
static void hdf5_fail(const char *path, hid_t obj, const char *what)
{
	char cause[512] = "unknown HDF5 error";
	H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, hdf5_innermost, cause);
	H5Eclear2(H5E_DEFAULT);
	char where[256] = "";
	if (obj >= 0 && H5Iget_name(obj, where + 1, sizeof where - 1) > 0)
		where[0] = ':';
	log_error("%s%s: %s: %s", path, where, what, cause);
}

/* File and memory types of a field type. */
static hid_t hdf5_file_type(enum particles_type t)
{
	switch (t) {
	case PARTICLES_DOUBLE:
		return H5T_IEEE_F64LE;
	case PARTICLES_INT64:
		return H5T_STD_I64LE;
	case PARTICLES_UINT8:
		return H5T_STD_U8LE;
	}
	return -1;
}

static hid_t hdf5_mem_type(enum particles_type t)
{
	switch (t) {
	case PARTICLES_DOUBLE:
		return H5T_NATIVE_DOUBLE;
	case PARTICLES_INT64:
		return H5T_NATIVE_INT64;
	case PARTICLES_UINT8:
		return H5T_NATIVE_UINT8;
	}
	return -1;
}

/* A fixed-length string type that holds `len` bytes (HDF5 needs at least one). */
static hid_t hdf5_string_type(size_t len)
{
	hid_t t = H5Tcopy(H5T_C_S1);
	if (t < 0)
		return -1;
	if (H5Tset_size(t, len ? len : 1) < 0 || H5Tset_strpad(t, H5T_STR_NULLPAD) < 0 ||
	    H5Tset_cset(t, H5T_CSET_UTF8) < 0) {
		H5Tclose(t);
		return -1;
	}
	return t;
}

/* Attribute `name` on `obj`: a scalar when count is 1, else a 1-D array of `count`. */
static int attr_write(const char *path, hid_t obj, const char *name, hid_t ftype, hid_t mtype,
		      hsize_t count, const void *value)
{
	char what[128];
	snprintf(what, sizeof what, "cannot write attribute %s", name);
	int rc = 0;
	hid_t a = -1;
	hid_t space = count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, NULL);
	if (space < 0 || (a = H5Acreate2(obj, name, ftype, space, H5P_DEFAULT, H5P_DEFAULT)) < 0 ||
	    H5Awrite(a, mtype, value) < 0) {
		hdf5_fail(path, obj, what);
		rc = -1;
	}
	if (a >= 0 && H5Aclose(a) < 0 && rc == 0) {
		hdf5_fail(path, obj, what);
		rc = -1;
	}
	if (space >= 0)
		H5Sclose(space);
	return rc;
}

/* String attributes are variable-length UTF-8, which h5py reads as str (fixed-length ones
 * come back as bytes). */
static int attr_string(const char *path, hid_t obj, const char *name, const char *value)
{
	hid_t t = H5Tcopy(H5T_C_S1);
	if (t < 0 || H5Tset_size(t, H5T_VARIABLE) < 0 || H5Tset_cset(t, H5T_CSET_UTF8) < 0) {
		hdf5_fail(path, obj, "cannot make a string type");
		if (t >= 0)
			H5Tclose(t);
		return -1;
	}
	int rc = attr_write(path, obj, name, t, t, 1, &value);
	H5Tclose(t);
	return rc;
}

static hid_t group_create(const char *path, hid_t file, const char *name)
{
	/* No modification times in object headers: the same state gives the same bytes. */
	hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
	if (gcpl >= 0)
		H5Pset_obj_track_times(gcpl, 0);
	hid_t g = H5Gcreate2(file, name, H5P_DEFAULT, gcpl >= 0 ? gcpl : H5P_DEFAULT, H5P_DEFAULT);
	if (gcpl >= 0)
		H5Pclose(gcpl);
	if (g < 0) {
		char what[128];
		snprintf(what, sizeof what, "cannot create group %s", name);
		hdf5_fail(path, file, what);
	}
	return g;
}

/* ---- snapshot writer ---------------------------------------------------------------------- */

static int write_header(const char *path, hid_t file, const struct run *r,
			const uint64_t npart[OUTPUT_N_TYPES])
{
	hid_t g = group_create(path, file, "Header");
	if (g < 0)
		return -1;
	const struct config *c = &r->cfg;
	double box[3];
	for (int i = 0; i < 3; i++)
		box[i] = c->domain_max[i] - c->domain_min[i];
	const double mass_table[OUTPUT_N_TYPES] = { 0 };
	const int dim = r->parts.dim, nfiles = 1;
	const uint64_t lost = r->lost_total;
	const int64_t step = r->step;

	int rc = attr_write(path, g, "Time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &r->time) ||
		 attr_write(path, g, "Timestep", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1, &r->dt) ||
		 attr_write(path, g, "Step", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, &step) ||
		 attr_write(path, g, "Dimension", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &dim) ||
		 attr_write(path, g, "BoxSize", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, box) ||
		 attr_write(path, g, "BoxMin", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3,
			    c->domain_min) ||
		 attr_write(path, g, "BoxMax", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3,
			    c->domain_max) ||
		 attr_write(path, g, "NumPart_ThisFile", H5T_STD_U64LE, H5T_NATIVE_UINT64,
			    OUTPUT_N_TYPES, npart) ||
		 attr_write(path, g, "NumPart_Total", H5T_STD_U64LE, H5T_NATIVE_UINT64,
			    OUTPUT_N_TYPES, npart) ||
		 attr_write(path, g, "NumLost", H5T_STD_U64LE, H5T_NATIVE_UINT64, 1, &lost) ||
		 attr_write(path, g, "MassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, OUTPUT_N_TYPES,
			    mass_table) ||
		 attr_write(path, g, "NumFilesPerSnapshot", H5T_STD_I32LE, H5T_NATIVE_INT, 1,
			    &nfiles) ||
		 attr_string(path, g, "Code", "sph-run") ||
		 attr_string(path, g, "CodeVersion", SPH_VERSION);
	H5Gclose(g);
	return rc ? -1 : 0;
}

static int write_units(const char *path, hid_t file)
{
	hid_t g = group_create(path, file, "Units");
	if (g < 0)
		return -1;
	int rc = attr_string(path, g, "Length", "m") || attr_string(path, g, "Time", "s") ||
		 attr_string(path, g, "Mass", "kg");
	H5Gclose(g);
	return rc ? -1 : 0;
}

/* /Config: the resolved config text as a scalar fixed-length string. */
static int write_config(const char *path, hid_t file, const char *yaml)
{
	const char *text = yaml ? yaml : "";
	size_t len = strlen(text);
	int rc = -1;
	hid_t t = hdf5_string_type(len), space = -1, d = -1, dcpl = -1;
	if (t < 0 || (space = H5Screate(H5S_SCALAR)) < 0 ||
	    (dcpl = H5Pcreate(H5P_DATASET_CREATE)) < 0 || H5Pset_obj_track_times(dcpl, 0) < 0)
		goto out_fail;
	d = H5Dcreate2(file, "Config", t, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
	if (d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, len ? text : "") < 0)
		goto out_fail;
	rc = 0;
	goto out_close;

out_fail:
	hdf5_fail(path, file, "cannot write dataset Config");
out_close:
	if (dcpl >= 0)
		H5Pclose(dcpl);
	if (d >= 0)
		H5Dclose(d);
	if (space >= 0)
		H5Sclose(space);
	if (t >= 0)
		H5Tclose(t);
	return rc;
}

/* Gather field `f` of the `n` particles idx[0..n) into `buf` as rows of f->components values
 * (vector components beyond dim are zero) and write it as dataset f->name of group `g`. */
static int write_field(const char *path, hid_t g, const struct particles *p,
		       const struct particles_field *f, const size_t *idx, size_t n, char *buf)
{
	const size_t sz = particles_type_size(f->type);
	const int ncomp = f->components;
	for (int c = 0; c < ncomp; c++) {
		const char *src = particles_field_ptr(p, f, c);
		for (size_t i = 0; i < n; i++) {
			char *dst = buf + (i * (size_t)ncomp + (size_t)c) * sz;
			if (src)
				memcpy(dst, src + idx[i] * sz, sz);
			else
				memset(dst, 0, sz);
		}
	}

	char what[160];
	int rc = -1;
	hsize_t dims[2] = { n, (hsize_t)ncomp };
	hid_t space = -1, dcpl = -1, d = -1;
	snprintf(what, sizeof what, "cannot write dataset %s", f->name);
	if ((space = H5Screate_simple(ncomp == 1 ? 1 : 2, dims, NULL)) < 0 ||
	    (dcpl = H5Pcreate(H5P_DATASET_CREATE)) < 0 || H5Pset_obj_track_times(dcpl, 0) < 0)
		goto out_fail;
	if (n > 0) {
		/* Chunked with a Fletcher-32 checksum so a damaged file is detected on read. An
		 * empty dataset cannot be chunked with fixed dimensions, and needs no checksum. */
		hsize_t chunk[2] = { n < OUTPUT_CHUNK_ROWS ? n : OUTPUT_CHUNK_ROWS,
				     (hsize_t)ncomp };
		if (H5Pset_chunk(dcpl, ncomp == 1 ? 1 : 2, chunk) < 0 ||
		    H5Pset_fletcher32(dcpl) < 0)
			goto out_fail;
	}
	d = H5Dcreate2(g, f->name, hdf5_file_type(f->type), space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
	if (d < 0)
		goto out_fail;
	if (n > 0 && H5Dwrite(d, hdf5_mem_type(f->type), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
		goto out_fail;
	if (attr_string(path, d, "Units", f->units ? f->units : "") ||
	    (f->doc && attr_string(path, d, "Description", f->doc)))
		goto out_close;
	rc = 0;
	goto out_close;

out_fail:
	hdf5_fail(path, g, what);
out_close:
	if (d >= 0)
		H5Dclose(d);
	if (dcpl >= 0)
		H5Pclose(dcpl);
	if (space >= 0)
		H5Sclose(space);
	return rc;
}

/* The active particles as snapshots list them: fluid (type 0) first, then solid, each in
 * memory order. Returns the index array (caller frees) and fills npart. */
static size_t *snapshot_index(const struct particles *p, uint64_t npart[OUTPUT_N_TYPES])
{
	size_t *idx = sph_malloc(p->n_active * sizeof *idx, "snapshot index");
	size_t k = 0;
	for (int t = 0; t < OUTPUT_N_TYPES; t++) {
		for (size_t i = 0; i < p->n_active; i++) {
			SPH_ASSERT(p->kind[i] < OUTPUT_N_TYPES);
			if (p->kind[i] == t)
				idx[k++] = i;
		}
		npart[t] = k - (t ? npart[0] : 0);
	}
	return idx;
}

static int write_checkpoint_group(const char *path, hid_t file, const struct run *r);

/* Write the image of the in-memory HDF5 file `file` to `path` (created, never replaced). */
static int write_file_image(const char *path, hid_t file)
{
	const ssize_t size = H5Fget_file_image(file, NULL, 0);
	if (size < 0) {
		hdf5_fail(path, -1, "cannot size the file image");
		return -1;
	}
	char *img = sph_malloc((size_t)size, "file image");
	if (H5Fget_file_image(file, img, (size_t)size) != size) {
		hdf5_fail(path, -1, "cannot copy the file image");
		free(img);
		return -1;
	}
	int rc = -1;
	const int fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0644);
	if (fd < 0) {
		log_error("%s: cannot create: %s", path, strerror(errno));
		goto out_free;
	}
	for (ssize_t done = 0; done < size;) {
		const ssize_t w = write(fd, img + done, (size_t)(size - done));
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0) {
			log_error("%s: cannot write: %s", path,
				  w < 0 ? strerror(errno) : "short write");
			goto out_close;
		}
		done += w;
	}
	rc = 0;
out_close:
	if (close(fd) != 0 && rc == 0) {
		log_error("%s: cannot close: %s", path, strerror(errno));
		rc = -1;
	}
out_free:
	free(img);
	return rc;
}

/* Write the whole snapshot file `path` (a temporary name). `idx` lists the active particles,
 * type 0 first, npart[t] of each. A checkpoint is a snapshot with a /Checkpoint group. */
static int write_snapshot_file(const char *path, const struct run *r, const size_t *idx,
			       const uint64_t npart[OUTPUT_N_TYPES], int checkpoint)
{
	const struct particles *p = &r->parts;
	size_t most = checkpoint ? p->n : 0;
	for (int t = 0; t < OUTPUT_N_TYPES; t++)
		if (npart[t] > most)
			most = npart[t];
	char *buf = sph_malloc(most * 3 * sizeof(double), "snapshot gather buffer");

	/* The file is built in memory (HDF5's core driver, no backing store) and written out
	 * by us in one piece: a full disk or a failing write then surfaces as one write() error
	 * that we handle, instead of an HDF5 file left half-closed (which HDF5 1.10 cannot
	 * recover from, and crashes on at exit). */
	int rc = -1;
	hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
	if (fapl < 0 || H5Pset_fapl_core(fapl, 1 << 20, 0) < 0) {
		hdf5_fail(path, -1, "cannot set up the in-memory file");
		if (fapl >= 0)
			H5Pclose(fapl);
		goto out_free_buf;
	}
	hid_t file = H5Fcreate(path, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
	H5Pclose(fapl);
	if (file < 0) {
		hdf5_fail(path, -1, "cannot create file");
		goto out_free_buf;
	}
	if (write_header(path, file, r, npart) || write_units(path, file) ||
	    write_config(path, file, r->resolved_yaml))
		goto out_close_file;

	size_t first = 0;
	for (int t = 0; t < OUTPUT_N_TYPES; t++) {
		char name[32];
		snprintf(name, sizeof name, "PartType%d", t);
		hid_t g = group_create(path, file, name);
		if (g < 0)
			goto out_close_file;
		for (int i = 0; i < particles_n_fields; i++) {
			const struct particles_field *f = &particles_fields[i];
			if (!(f->flags & PARTICLES_OUTPUT) || !particles_field_on(p->modules, f))
				continue;
			if (write_field(path, g, p, f, idx + first, npart[t], buf)) {
				H5Gclose(g);
				goto out_close_file;
			}
		}
		H5Gclose(g);
		first += npart[t];
	}
	if (checkpoint && write_checkpoint_group(path, file, r))
		goto out_close_file;
	if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) {
		hdf5_fail(path, -1, "cannot flush file");
		goto out_close_file;
	}
	rc = write_file_image(path, file);

out_close_file:
	if (H5Fclose(file) < 0 && rc == 0) {
		hdf5_fail(path, -1, "cannot close file");
		rc = -1;
	}
out_free_buf:
	free(buf);
	return rc;
}

/* ---- snapshots.xmf ------------------------------------------------------------------------ */

static const char *xmf_number_type(enum particles_type t, int *precision)
{
	*precision = (int)particles_type_size(t);
	switch (t) {
	case PARTICLES_DOUBLE:
		return "Float";
	case PARTICLES_INT64:
		return "Int";
	case PARTICLES_UINT8:
		return "UChar";
	}
	return "Float";
}

static void xmf_data_item(FILE *x, const struct particles_field *f, uint64_t n, const char *file,
			  int type)
{
	int prec;
	const char *nt = xmf_number_type(f->type, &prec);
	if (f->components == 1)
		fprintf(x, "        <DataItem Dimensions=\"%" PRIu64 "\"", n);
	else
		fprintf(x, "        <DataItem Dimensions=\"%" PRIu64 " %d\"", n, f->components);
	fprintf(x, " NumberType=\"%s\" Precision=\"%d\" Format=\"HDF\">", nt, prec);
	fprintf(x, "%s:/PartType%d/%s</DataItem>\n", file, type, f->name);
}

/* The field that holds the positions: the XDMF geometry rather than an attribute. */
static int is_position(const struct particles_field *f)
{
	return f->offset == offsetof(struct particles, x);
}

/* One Uniform grid per particle type that has particles: positions from the field stored at
 * particles.x, every other output field as a node attribute. */
static void xmf_grid(FILE *x, const struct output_snap_info *s, int number, unsigned modules)
{
	char file[64];
	snapshot_name(file, sizeof file, number, "");
	fprintf(x,
		"    <Grid Name=\"snapshot_%04d\" GridType=\"Collection\" "
		"CollectionType=\"Spatial\">\n",
		number);
	fprintf(x, "      <Time Value=\"%.17g\"/>\n", s->time);
	for (int t = 0; t < OUTPUT_N_TYPES; t++) {
		const uint64_t n = s->npart[t];
		if (n == 0)
			continue;
		fprintf(x, "      <Grid Name=\"PartType%d\" GridType=\"Uniform\">\n", t);
		fprintf(x,
			"       <Topology TopologyType=\"Polyvertex\" Dimensions=\"%" PRIu64
			"\"/>\n",
			n);
		for (int i = 0; i < particles_n_fields; i++) {
			const struct particles_field *f = &particles_fields[i];
			if ((f->flags & PARTICLES_OUTPUT) && is_position(f)) {
				fprintf(x, "       <Geometry GeometryType=\"XYZ\">\n");
				xmf_data_item(x, f, n, file, t);
				fprintf(x, "       </Geometry>\n");
			}
		}
		for (int i = 0; i < particles_n_fields; i++) {
			const struct particles_field *f = &particles_fields[i];
			if (!(f->flags & PARTICLES_OUTPUT) || is_position(f) ||
			    !particles_field_on(modules, f))
				continue;
			fprintf(x,
				"       <Attribute Name=\"%s\" AttributeType=\"%s\" "
				"Center=\"Node\">\n",
				f->name, f->components == 1 ? "Scalar" : "Vector");
			xmf_data_item(x, f, n, file, t);
			fprintf(x, "       </Attribute>\n");
		}
		fprintf(x, "      </Grid>\n");
	}
	fprintf(x, "    </Grid>\n");
}

/* Rewrite snapshots.xmf over the snapshots recorded in `o`. */
static int write_xmf(const char *dir, const struct output *o)
{
	char *text = NULL;
	size_t len = 0;
	FILE *x = open_memstream(&text, &len);
	if (!x) {
		log_error("%s/%s: cannot build: %s", dir, xmf_name, strerror(errno));
		return -1;
	}
	fprintf(x, "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
		   "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
		   "<!-- Written by sph-run: open this file in ParaView. -->\n"
		   "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
		   "  <Domain>\n"
		   "   <Grid Name=\"Snapshots\" GridType=\"Collection\" "
		   "CollectionType=\"Temporal\">\n");
	for (int i = 0; i < o->n_snaps; i++)
		xmf_grid(x, &o->snaps[i], i, o->modules);
	fprintf(x, "   </Grid>\n  </Domain>\n</Xdmf>\n");
	if (fclose(x) != 0 || !text) {
		log_error("%s/%s: cannot build: %s", dir, xmf_name, strerror(errno));
		free(text);
		return -1;
	}
	int rc = write_file_atomic(dir, xmf_name, text, len);
	free(text);
	return rc;
}

static void snaps_push(struct output *o, const struct output_snap_info *s)
{
	if (o->n_snaps == o->cap_snaps) {
		o->cap_snaps = o->cap_snaps ? 2 * o->cap_snaps : 16;
		o->snaps = sph_realloc(o->snaps, (size_t)o->cap_snaps * sizeof *o->snaps,
				       "snapshot list");
	}
	o->snaps[o->n_snaps++] = *s;
}

/* Snapshots written before this process took over the folder (a continued run starts with
 * snapshot_count > 0): take their time and counts from the files, for snapshots.xmf. */
static int snaps_catch_up(struct run *r)
{
	while (r->out.n_snaps < r->snapshot_count) {
		char name[64], path[OUTPUT_PATH_LEN];
		snapshot_name(name, sizeof name, r->out.n_snaps, "");
		if (path_join(path, sizeof path, r->cfg.output_dir, name))
			return -1;
		struct output_header h;
		if (output_snapshot_read(path, &h, NULL, NULL))
			return -1;
		struct output_snap_info s = { .time = h.time };
		memcpy(s.npart, h.npart, sizeof s.npart);
		snaps_push(&r->out, &s);
	}
	return 0;
}

/* ---- public: init, snapshot, diagnostics, free ---------------------------------------------- */

int output_init(struct run *r, int overwrite)
{
	const char *dir = r->cfg.output_dir;
	char first[256] = "", path[OUTPUT_PATH_LEN];
	hdf5_quiet();
	memset(&r->out, 0, sizeof r->out);

	struct stat st;
	if (stat(dir, &st) == 0) {
		if (!S_ISDIR(st.st_mode)) {
			log_error("%s: output directory is not a directory", dir);
			return -1;
		}
		long n = own_files(dir, 0, first, sizeof first);
		if (n < 0)
			return -1;
		if (n > 0 && !overwrite) {
			log_error("%s: holds output of an earlier run (%s and %ld more); "
				  "--overwrite replaces it, or choose another output directory",
				  dir, first, n - 1);
			return OUTPUT_REFUSED;
		}
		if (n > 0 && own_files(dir, 1, NULL, 0) < 0)
			return -1;
	} else if (mkdir_p(dir)) {
		return -1;
	}

	const char *yaml = r->resolved_yaml ? r->resolved_yaml : "";
	if (write_file_atomic(dir, config_name, yaml, strlen(yaml)))
		return -1;

	if (path_join(path, sizeof path, dir, diag_name))
		return -1;
	/* "x": never append to or truncate a table that appeared since the check above. */
	FILE *f = fopen(path, "wx");
	if (!f) {
		log_error("%s: cannot create: %s", path, strerror(errno));
		return -1;
	}
	if (fputs(diag_header, f) < 0 || fflush(f) != 0) {
		log_error("%s: cannot write: %s", path, strerror(errno));
		fclose(f);
		return -1;
	}
	r->out.diag = f;
	return 0;
}

int output_snapshot(struct run *r)
{
	const struct particles *p = &r->parts;
	const char *dir = r->cfg.output_dir;
	char name[64], path[OUTPUT_PATH_LEN], tmp[OUTPUT_PATH_LEN + 8];

	SPH_ASSERT(p->n_active <= p->n);
	if (snaps_catch_up(r))
		return -1;
	snapshot_name(name, sizeof name, r->snapshot_count, "");
	if (path_join(path, sizeof path, dir, name))
		return -1;
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	if (access(path, F_OK) == 0) {
		log_error("%s: already exists; an earlier snapshot is never replaced", path);
		return -1;
	}

	/* Particles are stored in cell order, kinds mixed: list the fluid ones, then the solid
	 * ones, each in memory order. */
	uint64_t npart[OUTPUT_N_TYPES] = { 0 };
	size_t *idx = snapshot_index(p, npart);
	int rc = write_snapshot_file(tmp, r, idx, npart, 0);
	free(idx);
	if (rc || commit_file(dir, tmp, path)) {
		unlink(tmp);
		return -1;
	}

	struct output_snap_info s = { .time = r->time };
	memcpy(s.npart, npart, sizeof s.npart);
	snaps_push(&r->out, &s);
	r->snapshot_count++;
	r->out.modules = r->parts.modules;
	return write_xmf(dir, &r->out);
}

int output_diagnostics(struct run *r, const struct output_diag_row *row)
{
	FILE *f = r->out.diag;
	if (!f) {
		log_error("%s/%s: not open", r->cfg.output_dir, diag_name);
		return -1;
	}
	if (fprintf(f, "%.17g,%" PRId64 ",%.17g,%s,%.17g,%.17g,%.17g,%.17g,%" PRIu64 "\n",
		    row->time, row->step, row->dt, row->dt_limit ? row->dt_limit : "", row->kinetic,
		    row->potential, row->max_density_error, row->max_speed, row->lost) < 0 ||
	    fflush(f) != 0) {
		log_error("%s/%s: cannot write: %s", r->cfg.output_dir, diag_name, strerror(errno));
		return -1;
	}
	return 0;
}

void output_free(struct run *r)
{
	struct output *o = &r->out;
	if (o->diag && fclose(o->diag) != 0)
		log_error("%s/%s: cannot close: %s", r->cfg.output_dir, diag_name, strerror(errno));
	free(o->snaps);
	memset(o, 0, sizeof *o);
}

/* ---- snapshot reader ---------------------------------------------------------------------- */

static hid_t open_child(const char *path, hid_t parent, const char *name, int dataset)
{
	char what[128];
	htri_t e = H5Lexists(parent, name, H5P_DEFAULT);
	if (e <= 0) {
		snprintf(what, sizeof what, "no %s %s", dataset ? "dataset" : "group", name);
		if (e < 0)
			hdf5_fail(path, parent, what);
		else
			log_error("%s: %s", path, what);
		return -1;
	}
	hid_t id =
		dataset ? H5Dopen2(parent, name, H5P_DEFAULT) : H5Gopen2(parent, name, H5P_DEFAULT);
	if (id < 0) {
		snprintf(what, sizeof what, "cannot open %s", name);
		hdf5_fail(path, parent, what);
	}
	return id;
}

/* Read attribute `name` of `obj`, which must hold exactly `count` values. */
static int attr_read(const char *path, hid_t obj, const char *name, hid_t mtype, hssize_t count,
		     void *value)
{
	char what[128];
	int rc = -1;
	hid_t a = -1, space = -1;
	if (H5Aexists(obj, name) <= 0) {
		snprintf(what, sizeof what, "no attribute %s", name);
		log_error("%s:/Header: %s", path, what);
		return -1;
	}
	snprintf(what, sizeof what, "cannot read attribute %s", name);
	if ((a = H5Aopen(obj, name, H5P_DEFAULT)) < 0 || (space = H5Aget_space(a)) < 0)
		goto out_fail;
	hssize_t n = H5Sget_simple_extent_npoints(space);
	if (n != count) {
		log_error("%s:/Header: attribute %s holds %lld values, expected %lld", path, name,
			  (long long)n, (long long)count);
		goto out_close;
	}
	if (H5Aread(a, mtype, value) < 0)
		goto out_fail;
	rc = 0;
	goto out_close;

out_fail:
	hdf5_fail(path, obj, what);
out_close:
	if (space >= 0)
		H5Sclose(space);
	if (a >= 0)
		H5Aclose(a);
	return rc;
}

static int read_header(const char *path, hid_t file, struct output_header *h)
{
	hid_t g = open_child(path, file, "Header", 0);
	if (g < 0)
		return -1;
	int rc = attr_read(path, g, "Time", H5T_NATIVE_DOUBLE, 1, &h->time) ||
		 attr_read(path, g, "Timestep", H5T_NATIVE_DOUBLE, 1, &h->timestep) ||
		 attr_read(path, g, "Step", H5T_NATIVE_INT64, 1, &h->step) ||
		 attr_read(path, g, "Dimension", H5T_NATIVE_INT, 1, &h->dim) ||
		 attr_read(path, g, "BoxMin", H5T_NATIVE_DOUBLE, 3, h->box_min) ||
		 attr_read(path, g, "BoxMax", H5T_NATIVE_DOUBLE, 3, h->box_max) ||
		 attr_read(path, g, "NumPart_ThisFile", H5T_NATIVE_UINT64, OUTPUT_N_TYPES,
			   h->npart) ||
		 attr_read(path, g, "NumLost", H5T_NATIVE_UINT64, 1, &h->lost);
	H5Gclose(g);
	if (rc)
		return -1;
	if (h->dim != 2 && h->dim != 3) {
		log_error("%s:/Header: Dimension is %d, expected 2 or 3", path, h->dim);
		return -1;
	}
	return 0;
}

static int read_config(const char *path, hid_t file, char **yaml)
{
	int rc = -1;
	hid_t d = open_child(path, file, "Config", 1), t = -1, mt = -1;
	if (d < 0)
		return -1;
	if ((t = H5Dget_type(d)) < 0)
		goto out_fail;
	if (H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) > 0) {
		log_error("%s:/Config: not a fixed-length string", path);
		goto out_close;
	}
	size_t len = H5Tget_size(t);
	if (len == 0 || (mt = hdf5_string_type(len)) < 0)
		goto out_fail;
	char *text = sph_calloc(len + 1, 1, "config text");
	if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, text) < 0) {
		free(text);
		goto out_fail;
	}
	*yaml = text;
	rc = 0;
	goto out_close;

out_fail:
	hdf5_fail(path, file, "cannot read dataset Config");
out_close:
	if (mt >= 0)
		H5Tclose(mt);
	if (t >= 0)
		H5Tclose(t);
	H5Dclose(d);
	return rc;
}

/* Open field `f` in group `g` and check that it holds `n` rows of f->components values.
 * If `p` is not NULL, read it into particles first .. first+n-1 of `p` through `buf`. */
static int read_field(const char *path, hid_t g, const char *gname, const struct particles_field *f,
		      uint64_t n, struct particles *p, size_t first, char *buf)
{
	int rc = -1;
	hid_t d = open_child(path, g, f->name, 1), space = -1;
	if (d < 0)
		return -1;
	if ((space = H5Dget_space(d)) < 0)
		goto out_fail;
	const int rank = f->components == 1 ? 1 : 2;
	hsize_t dims[2] = { 0, 0 };
	if (H5Sget_simple_extent_ndims(space) != rank ||
	    H5Sget_simple_extent_dims(space, dims, NULL) != rank || dims[0] != n ||
	    (rank == 2 && dims[1] != (hsize_t)f->components)) {
		log_error("%s:/%s/%s: shape is not %" PRIu64 " x %d as the header says", path,
			  gname, f->name, n, f->components);
		goto out_close;
	}
	if (p && n > 0) {
		if (H5Dread(d, hdf5_mem_type(f->type), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0)
			goto out_fail;
		const size_t sz = particles_type_size(f->type);
		for (int c = 0; c < f->components; c++) {
			char *dst = particles_field_ptr(p, f, c);
			if (!dst)
				continue;
			for (size_t i = 0; i < n; i++)
				memcpy(dst + (first + i) * sz,
				       buf + (i * (size_t)f->components + (size_t)c) * sz, sz);
		}
	}
	rc = 0;
	goto out_close;

out_fail:
	hdf5_fail(path, d, "cannot read (checksum mismatch or damaged data)");
out_close:
	if (space >= 0)
		H5Sclose(space);
	H5Dclose(d);
	return rc;
}

/* Check (p == NULL) or read every output field of every particle type. */
static int read_types(const char *path, hid_t file, const struct output_header *h,
		      struct particles *p, char *buf)
{
	size_t first = 0;
	for (int t = 0; t < OUTPUT_N_TYPES; t++) {
		char name[32];
		snprintf(name, sizeof name, "PartType%d", t);
		hid_t g = open_child(path, file, name, 0);
		if (g < 0)
			return -1;
		for (int i = 0; i < particles_n_fields; i++) {
			const struct particles_field *f = &particles_fields[i];
			/* a module's field is there only when the module was on */
			if (f->module && H5Lexists(g, f->name, H5P_DEFAULT) <= 0)
				continue;
			if ((f->flags & PARTICLES_OUTPUT) &&
			    read_field(path, g, name, f, h->npart[t], p, first, buf)) {
				H5Gclose(g);
				return -1;
			}
		}
		H5Gclose(g);
		if (p)
			memset(p->kind + first, t, h->npart[t]);
		first += h->npart[t];
	}
	return 0;
}

int output_snapshot_read(const char *path, struct output_header *h, struct particles *p,
			 char **config_yaml)
{
	hdf5_quiet();
	memset(h, 0, sizeof *h);
	if (config_yaml)
		*config_yaml = NULL;
	hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	if (file < 0) {
		hdf5_fail(path, -1, "cannot open file");
		return -1;
	}
	int rc = -1;
	char *buf = NULL;
	if (read_header(path, file, h))
		goto out_close_file;
	if (!p) {
		if (config_yaml && read_config(path, file, config_yaml))
			goto out_close_file;
		rc = 0;
		goto out_close_file;
	}
	/* Check every dataset's shape against the header before allocating by its counts. */
	if (read_types(path, file, h, NULL, NULL))
		goto out_close_file;
	const size_t n = h->npart[0] + h->npart[1];
	const size_t most = h->npart[0] > h->npart[1] ? h->npart[0] : h->npart[1];
	particles_init(p, h->dim, n, 0);
	p->n_fluid = h->npart[0];
	p->n_solid = h->npart[1];
	buf = sph_malloc(most * 3 * sizeof(double), "snapshot read buffer");
	if (read_types(path, file, h, p, buf))
		goto out_free_particles;
	if (config_yaml && read_config(path, file, config_yaml))
		goto out_free_particles;
	rc = 0;
	goto out_close_file;

out_free_particles:
	particles_free(p);
out_close_file:
	free(buf);
	H5Fclose(file);
	return rc;
}

/* ---- checkpoints ------------------------------------------------------------------------- */

/* Version of the /Checkpoint layout; a reader accepts only its own. */
#define OUTPUT_CHECKPOINT_FORMAT 1

static void checkpoint_name(char *buf, size_t size, int number, const char *suffix)
{
	snprintf(buf, size, "checkpoint_%04d.h5%s", number, suffix);
}

/* FNV-1a, 64 bit: the stored config text's fingerprint. */
static uint64_t text_hash(const char *s)
{
	uint64_t h = 14695981039346656037ull;
	for (; s && *s; s++) {
		h ^= (unsigned char)*s;
		h *= 1099511628211ull;
	}
	return h;
}

/* An attribute of the run-state table, converted to and from its stored type. */
static int state_attr(const char *path, hid_t g, const struct run_state_field *sf, struct run *r,
		      int write)
{
	void *field = (char *)r + sf->offset;
	switch (sf->type) {
	case RUN_STATE_INT:
		return write ? attr_write(path, g, sf->name, H5T_STD_I32LE, H5T_NATIVE_INT, 1,
					  field)
			     : attr_read(path, g, sf->name, H5T_NATIVE_INT, 1, field);
	case RUN_STATE_INT64:
		return write ? attr_write(path, g, sf->name, H5T_STD_I64LE, H5T_NATIVE_INT64, 1,
					  field)
			     : attr_read(path, g, sf->name, H5T_NATIVE_INT64, 1, field);
	case RUN_STATE_UINT64:
		return write ? attr_write(path, g, sf->name, H5T_STD_U64LE, H5T_NATIVE_UINT64, 1,
					  field)
			     : attr_read(path, g, sf->name, H5T_NATIVE_UINT64, 1, field);
	case RUN_STATE_SIZE: {
		uint64_t v = *(size_t *)field;
		if (write)
			return attr_write(path, g, sf->name, H5T_STD_U64LE, H5T_NATIVE_UINT64, 1,
					  &v);
		if (attr_read(path, g, sf->name, H5T_NATIVE_UINT64, 1, &v))
			return -1;
		*(size_t *)field = (size_t)v;
		return 0;
	}
	case RUN_STATE_DOUBLE:
		return write ? attr_write(path, g, sf->name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1,
					  field)
			     : attr_read(path, g, sf->name, H5T_NATIVE_DOUBLE, 1, field);
	}
	return -1;
}

/* /Checkpoint: every PARTICLES_CHECKPOINT field of all particles (lost ones too) in memory
 * order, which the next cell sort starts from; the run-state table as attributes; the
 * format version and the config's fingerprint; and `Complete` written last of all. */
static int write_checkpoint_group(const char *path, hid_t file, const struct run *r)
{
	const struct particles *p = &r->parts;
	int rc = -1;
	hid_t g = group_create(path, file, "Checkpoint");
	if (g < 0)
		return -1;
	size_t *idx = sph_malloc(p->n * sizeof *idx, "checkpoint index");
	char *buf = sph_malloc(p->n * 3 * sizeof(double), "checkpoint buffer");
	for (size_t i = 0; i < p->n; i++)
		idx[i] = i;
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		if ((f->flags & PARTICLES_CHECKPOINT) && write_field(path, g, p, f, idx, p->n, buf))
			goto out;
	}
	for (int i = 0; i < run_state_n_fields; i++)
		if (state_attr(path, g, &run_state_fields[i], (struct run *)r, 1))
			goto out;
	const int format = OUTPUT_CHECKPOINT_FORMAT, complete = 1;
	const uint64_t hash = text_hash(r->resolved_yaml);
	if (attr_write(path, g, "FormatVersion", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &format) ||
	    attr_write(path, g, "ConfigHash", H5T_STD_U64LE, H5T_NATIVE_UINT64, 1, &hash) ||
	    attr_string(path, g, "CodeVersion", SPH_VERSION))
		goto out;
	/* Flushed before `Complete` exists: a reader that sees it sees everything else. */
	if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) {
		hdf5_fail(path, -1, "cannot flush file");
		goto out;
	}
	if (attr_write(path, g, "Complete", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &complete))
		goto out;
	rc = 0;
out:
	free(buf);
	free(idx);
	H5Gclose(g);
	return rc;
}

/* Remove checkpoint files numbered below `below` (keep) or from `from` on (discard). */
static int remove_checkpoints(const char *dir, long below, long from)
{
	DIR *d = opendir(dir);
	if (!d) {
		log_error("%s: cannot read directory: %s", dir, strerror(errno));
		return -1;
	}
	int rc = 0;
	struct dirent *e;
	while ((e = readdir(d))) {
		long num;
		if (!numbered_file(e->d_name, "checkpoint_", &num))
			continue;
		if (num < 0)
			num = -1 - num;
		if (num >= below && num < from)
			continue;
		char path[OUTPUT_PATH_LEN];
		if (path_join(path, sizeof path, dir, e->d_name) || unlink(path) != 0) {
			log_error("%s/%s: cannot remove: %s", dir, e->d_name, strerror(errno));
			rc = -1;
		}
	}
	closedir(d);
	return rc;
}

int output_checkpoint(struct run *r)
{
	const char *dir = r->cfg.output_dir;
	char name[64], path[OUTPUT_PATH_LEN], tmp[OUTPUT_PATH_LEN + 8];
	const int number = r->checkpoint_count;
	checkpoint_name(name, sizeof name, number, "");
	if (path_join(path, sizeof path, dir, name))
		return -1;
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	if (access(path, F_OK) == 0) {
		log_error("%s: already exists; a checkpoint is never replaced", path);
		return -1;
	}
	struct timespec t0, t1;
	clock_gettime(CLOCK_MONOTONIC, &t0);
	/* The stored count is the number of the next checkpoint, so a restart continues the
	 * numbering. */
	r->checkpoint_count++;
	uint64_t npart[OUTPUT_N_TYPES] = { 0 };
	size_t *idx = snapshot_index(&r->parts, npart);
	int rc = write_snapshot_file(tmp, r, idx, npart, 1);
	free(idx);
	if (rc || commit_file(dir, tmp, path)) {
		unlink(tmp);
		r->checkpoint_count--;
		log_error("%s: checkpoint not written; the previous checkpoints are intact", path);
		return -1;
	}
	/* Only now that the new one is durable: keep the newest checkpoint.keep. */
	if (remove_checkpoints(dir, number + 1 - r->cfg.checkpoint_keep, LONG_MAX))
		return -1;
	clock_gettime(CLOCK_MONOTONIC, &t1);
	struct stat st;
	log_info("sph-run: checkpoint %s at t = %.6g s, step %lld (%.1f MiB in %.2f s)", path,
		 r->time, (long long)r->step,
		 stat(path, &st) == 0 ? (double)st.st_size / 1048576.0 : 0.0,
		 (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
	return 0;
}

/* Open `path` as a checkpoint: our layout, our format version, complete. Returns the file
 * and the /Checkpoint group, or -1 with the problem logged. */
static hid_t checkpoint_open(const char *path, hid_t *group)
{
	hdf5_quiet();
	struct stat st;
	if (stat(path, &st) != 0) {
		log_error("%s: cannot open checkpoint: %s", path, strerror(errno));
		return -1;
	}
	if (H5Fis_hdf5(path) <= 0) {
		log_error("%s: not a checkpoint: not an HDF5 file, or truncated", path);
		return -1;
	}
	hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	if (file < 0) {
		hdf5_fail(path, -1, "cannot open checkpoint (truncated or damaged?)");
		return -1;
	}
	if (H5Lexists(file, "Checkpoint", H5P_DEFAULT) <= 0) {
		log_error("%s: not an sph-run checkpoint (no /Checkpoint group)", path);
		goto out_close;
	}
	hid_t g = H5Gopen2(file, "Checkpoint", H5P_DEFAULT);
	if (g < 0) {
		hdf5_fail(path, file, "cannot open group Checkpoint");
		goto out_close;
	}
	int format = 0, complete = 0;
	if (H5Aexists(g, "Complete") <= 0 ||
	    attr_read(path, g, "Complete", H5T_NATIVE_INT, 1, &complete) || complete != 1) {
		log_error("%s: incomplete checkpoint (the write was interrupted)", path);
		goto out_close_group;
	}
	if (attr_read(path, g, "FormatVersion", H5T_NATIVE_INT, 1, &format))
		goto out_close_group;
	if (format != OUTPUT_CHECKPOINT_FORMAT) {
		log_error("%s: checkpoint format version %d; this sph-run reads version %d", path,
			  format, OUTPUT_CHECKPOINT_FORMAT);
		goto out_close_group;
	}
	*group = g;
	return file;

out_close_group:
	H5Gclose(g);
out_close:
	H5Fclose(file);
	return -1;
}

int output_checkpoint_config(const char *path, char **config_yaml)
{
	hid_t g;
	hid_t file = checkpoint_open(path, &g);
	if (file < 0)
		return -1;
	int rc = -1;
	char *yaml = NULL;
	uint64_t hash = 0;
	if (read_config(path, file, &yaml) ||
	    attr_read(path, g, "ConfigHash", H5T_NATIVE_UINT64, 1, &hash))
		goto out;
	if (hash != text_hash(yaml)) {
		log_error("%s:/Config: checksum mismatch: the stored config is damaged", path);
		goto out;
	}
	*config_yaml = yaml;
	yaml = NULL;
	rc = 0;
out:
	free(yaml);
	H5Gclose(g);
	H5Fclose(file);
	return rc;
}

int output_checkpoint_read(const char *path, struct run *r)
{
	hid_t g;
	hid_t file = checkpoint_open(path, &g);
	if (file < 0)
		return -1;
	int rc = -1, dim = 0;
	char *buf = NULL;
	hid_t hg = open_child(path, file, "Header", 0);
	if (hg < 0)
		goto out_close;
	const int bad_dim = attr_read(path, hg, "Dimension", H5T_NATIVE_INT, 1, &dim);
	H5Gclose(hg);
	if (bad_dim)
		goto out_close;
	if (dim != r->cfg.dimension) {
		log_error("%s: checkpoint of a %dD scene, config is %dD", path, dim,
			  r->cfg.dimension);
		goto out_close;
	}
	for (int i = 0; i < run_state_n_fields; i++)
		if (state_attr(path, g, &run_state_fields[i], r, 0))
			goto out_close;
	const size_t n = r->parts.n, n_active = r->parts.n_active;
	const size_t n_fluid = r->parts.n_fluid, n_solid = r->parts.n_solid;
	if (n_active > n || n_fluid + n_solid > n || n > ((size_t)1 << 40)) {
		log_error(
			"%s:/Checkpoint: inconsistent particle counts (%zu particles, %zu active)",
			path, n, n_active);
		goto out_close;
	}
	particles_init(&r->parts, dim, n, particles_modules(&r->cfg));
	r->parts.n_active = n_active;
	r->parts.n_fluid = n_fluid;
	r->parts.n_solid = n_solid;
	buf = sph_malloc(n * 3 * sizeof(double), "checkpoint read buffer");
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		if (!(f->flags & PARTICLES_CHECKPOINT))
			continue;
		/* A field of a module that is off may be missing: written by a version from
		 * before the field existed (its content would be zeros anyway). */
		if (!particles_field_on(r->parts.modules, f) &&
		    H5Lexists(g, f->name, H5P_DEFAULT) <= 0)
			continue;
		if (read_field(path, g, "Checkpoint", f, n, &r->parts, 0, buf))
			goto out_free_particles;
	}
	rc = 0;
	goto out_close;

out_free_particles:
	particles_free(&r->parts);
out_close:
	free(buf);
	H5Gclose(g);
	H5Fclose(file);
	return rc;
}

int output_checkpoint_latest(const char *dir, char *path, size_t size)
{
	DIR *d = opendir(dir);
	if (!d) {
		log_error("%s: cannot read output directory: %s", dir, strerror(errno));
		return -1;
	}
	long *nums = NULL;
	size_t count = 0, cap = 0;
	struct dirent *e;
	while ((e = readdir(d))) {
		long num;
		if (!numbered_file(e->d_name, "checkpoint_", &num) || num < 0)
			continue;
		if (count == cap) {
			cap = cap ? 2 * cap : 16;
			nums = sph_realloc(nums, cap * sizeof *nums, "checkpoint list");
		}
		nums[count++] = num;
	}
	closedir(d);
	int rc = -1;
	/* Newest first; a damaged newest one (never the case with our atomic writes, but a
	 * disk can fail) falls back to the one before. */
	while (count > 0) {
		size_t best = 0;
		for (size_t i = 1; i < count; i++)
			if (nums[i] > nums[best])
				best = i;
		char name[64];
		checkpoint_name(name, sizeof name, (int)nums[best], "");
		nums[best] = nums[--count];
		if (path_join(path, size, dir, name))
			break;
		hid_t g;
		hid_t file = checkpoint_open(path, &g);
		if (file >= 0) {
			H5Gclose(g);
			H5Fclose(file);
			rc = 0;
			break;
		}
		log_warn("%s: skipped; trying an older checkpoint", path);
	}
	if (rc)
		log_error("%s: no valid checkpoint_NNNN.h5 in this folder", dir);
	free(nums);
	return rc;
}

/* Keep the rows of diagnostics.csv for steps before `step` (the header too), atomically. */
static int diagnostics_truncate(const char *dir, int64_t step)
{
	char path[OUTPUT_PATH_LEN];
	if (path_join(path, sizeof path, dir, diag_name))
		return -1;
	FILE *f = fopen(path, "r");
	if (!f) {
		if (errno == ENOENT)
			return write_file_atomic(dir, diag_name, diag_header, strlen(diag_header));
		log_error("%s: cannot open: %s", path, strerror(errno));
		return -1;
	}
	size_t len = 0, cap = 4096;
	char *keep = sph_malloc(cap, "diagnostics"), line[1024];
	int first = 1;
	while (fgets(line, sizeof line, f)) {
		if (!first) {
			/* time,step,...: keep rows of earlier steps */
			const char *comma = strchr(line, ',');
			if (!comma || strtoll(comma + 1, NULL, 10) >= step)
				continue;
		}
		first = 0;
		const size_t l = strlen(line);
		if (len + l + 1 > cap) {
			cap = 2 * (len + l + 1);
			keep = sph_realloc(keep, cap, "diagnostics");
		}
		memcpy(keep + len, line, l);
		len += l;
	}
	fclose(f);
	if (first) { /* empty file */
		len = strlen(diag_header);
		keep = sph_realloc(keep, len + 1, "diagnostics");
		memcpy(keep, diag_header, len);
	}
	const int rc = write_file_atomic(dir, diag_name, keep, len);
	free(keep);
	return rc;
}

int output_resume(struct run *r, int overwrite)
{
	const char *dir = r->cfg.output_dir;
	hdf5_quiet();
	memset(&r->out, 0, sizeof r->out);

	/* Checkpoints newer than ours: restarting from an older one discards a future that was
	 * already computed, which takes --overwrite. */
	DIR *d = opendir(dir);
	if (!d) {
		log_error("%s: cannot read output directory: %s", dir, strerror(errno));
		return -1;
	}
	long newer = -1;
	int later_snapshots = 0;
	struct dirent *e;
	while ((e = readdir(d))) {
		long num;
		if (numbered_file(e->d_name, "checkpoint_", &num) && num >= r->checkpoint_count)
			newer = num;
		if (numbered_file(e->d_name, "snapshot_", &num) && num >= r->snapshot_count)
			later_snapshots++;
	}
	closedir(d);
	if (newer >= 0 && !overwrite) {
		char name[64];
		checkpoint_name(name, sizeof name, (int)newer, "");
		log_error("%s: holds newer checkpoints (%s): restart from the newest (--restart "
			  "latest), or add --overwrite to discard them",
			  dir, name);
		return OUTPUT_REFUSED;
	}
	if (remove_checkpoints(dir, 0, r->checkpoint_count))
		return -1;
	/* Snapshots written after the checkpoint are recomputed, bit for bit. */
	d = opendir(dir);
	if (!d) {
		log_error("%s: cannot read output directory: %s", dir, strerror(errno));
		return -1;
	}
	while ((e = readdir(d))) {
		long num;
		if (!numbered_file(e->d_name, "snapshot_", &num) ||
		    (num >= 0 && num < r->snapshot_count))
			continue;
		char path[OUTPUT_PATH_LEN];
		if (path_join(path, sizeof path, dir, e->d_name) || unlink(path) != 0) {
			log_error("%s/%s: cannot remove: %s", dir, e->d_name, strerror(errno));
			closedir(d);
			return -1;
		}
	}
	closedir(d);
	if (later_snapshots)
		log_info("sph-run: %d snapshots written after the checkpoint will be recomputed",
			 later_snapshots);

	const char *yaml = r->resolved_yaml ? r->resolved_yaml : "";
	if (write_file_atomic(dir, config_name, yaml, strlen(yaml)) ||
	    diagnostics_truncate(dir, r->step))
		return -1;
	char path[OUTPUT_PATH_LEN];
	if (path_join(path, sizeof path, dir, diag_name))
		return -1;
	FILE *f = fopen(path, "a");
	if (!f) {
		log_error("%s: cannot open: %s", path, strerror(errno));
		return -1;
	}
	r->out.diag = f;
	return 0;
}
