/* output_checkpoint.c: checkpoint_NNNN.h5, a snapshot plus a /Checkpoint group with what a
 * restart needs to continue bit for bit (docs/output.md, docs/batch.md): written, found and
 * read back. */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "log.h"
#include "output_internal.h"
#include "progress.h"
#include "run.h"

uint64_t output_checkpoint_config_hash(const char *text)
{
	return output_hash(OUTPUT_HASH_SEED, text, text ? strlen(text) : 0);
}

/* The value of run-state field `sf` of `r` as the 64 bits the checksum covers: integers
 * widened (signed ones sign-extended), doubles by bit pattern. */
static uint64_t state_bits(const struct run *r, const struct run_state_field *sf)
{
	const void *field = (const char *)r + sf->offset;
	uint64_t u = 0;
	switch (sf->type) {
	case RUN_STATE_INT:
		u = (uint64_t)(int64_t) * (const int *)field;
		break;
	case RUN_STATE_INT64:
		u = (uint64_t) * (const int64_t *)field;
		break;
	case RUN_STATE_UINT64:
		u = *(const uint64_t *)field;
		break;
	case RUN_STATE_SIZE:
		u = (uint64_t) * (const size_t *)field;
		break;
	case RUN_STATE_DOUBLE:
		memcpy(&u, field, sizeof u);
		break;
	}
	return u;
}

uint64_t output_checkpoint_state_hash(const struct run *r)
{
	uint64_t h = OUTPUT_HASH_SEED;
	for (int i = 0; i < run_state_n_fields; i++) {
		const struct run_state_field *sf = &run_state_fields[i];
		if (!run_state_on(r, sf))
			continue;
		unsigned char le[8];
		const uint64_t u = state_bits(r, sf);
		for (int b = 0; b < 8; b++)
			le[b] = (unsigned char)(u >> (8 * b));
		h = output_hash(h, sf->name, strlen(sf->name) + 1);
		h = output_hash(h, le, sizeof le);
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
		return write ? output_h5_attr_write(path, g, sf->name, H5T_STD_I32LE,
						    H5T_NATIVE_INT, 1, field)
			     : output_h5_attr_read(path, g, sf->name, H5T_NATIVE_INT, 1, field);
	case RUN_STATE_INT64:
		return write ? output_h5_attr_write(path, g, sf->name, H5T_STD_I64LE,
						    H5T_NATIVE_INT64, 1, field)
			     : output_h5_attr_read(path, g, sf->name, H5T_NATIVE_INT64, 1, field);
	case RUN_STATE_UINT64:
		return write ? output_h5_attr_write(path, g, sf->name, H5T_STD_U64LE,
						    H5T_NATIVE_UINT64, 1, field)
			     : output_h5_attr_read(path, g, sf->name, H5T_NATIVE_UINT64, 1, field);
	case RUN_STATE_SIZE: {
		uint64_t v = *(size_t *)field;
		if (write)
			return output_h5_attr_write(path, g, sf->name, H5T_STD_U64LE,
						    H5T_NATIVE_UINT64, 1, &v);
		if (output_h5_attr_read(path, g, sf->name, H5T_NATIVE_UINT64, 1, &v))
			return -1;
		*(size_t *)field = (size_t)v;
		return 0;
	}
	case RUN_STATE_DOUBLE:
		return write ? output_h5_attr_write(path, g, sf->name, H5T_IEEE_F64LE,
						    H5T_NATIVE_DOUBLE, 1, field)
			     : output_h5_attr_read(path, g, sf->name, H5T_NATIVE_DOUBLE, 1, field);
	}
	return -1;
}

/* /Checkpoint: every PARTICLES_CHECKPOINT field of a module that is on, of all particles
 * (lost ones too) in memory order, which the next cell sort starts from; the run-state table
 * as attributes; the format version and the config's fingerprint; and `Complete` written
 * last of all. A module's switch is a scene key that a restart may not change, so a field
 * left out (its module off) is one the restart does not read either. */
int output_checkpoint_group_write(const char *path, hid_t file, const struct run *r, char *buf)
{
	const struct particles *p = &r->parts;
	int rc = -1;
	hid_t g = output_h5_group_create(path, file, "Checkpoint");
	if (g < 0)
		return -1;
	for (int i = 0; i < particles_n_fields; i++) {
		const struct particles_field *f = &particles_fields[i];
		if ((f->flags & PARTICLES_CHECKPOINT) && particles_field_on(p->modules, f) &&
		    output_snapshot_field_write(path, g, p, f, -1, p->n, NULL, buf))
			goto out;
	}
	for (int i = 0; i < run_state_n_fields; i++)
		if (run_state_on(r, &run_state_fields[i]) &&
		    state_attr(path, g, &run_state_fields[i], (struct run *)r, 1))
			goto out;
	const int format = OUTPUT_CHECKPOINT_FORMAT, complete = 1;
	const uint64_t hash = output_checkpoint_config_hash(r->resolved_yaml);
	const uint64_t state = output_checkpoint_state_hash(r);
	if (output_h5_attr_write(path, g, "FormatVersion", H5T_STD_I32LE, H5T_NATIVE_INT, 1,
				 &format) ||
	    output_h5_attr_write(path, g, "ConfigHash", H5T_STD_U64LE, H5T_NATIVE_UINT64, 1,
				 &hash) ||
	    output_h5_attr_write(path, g, "StateChecksum", H5T_STD_U64LE, H5T_NATIVE_UINT64, 1,
				 &state) ||
	    output_h5_attr_string(path, g, "CodeVersion", SPH_VERSION))
		goto out;
	/* Flushed before `Complete` exists: a reader that sees it sees everything else. */
	if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) {
		output_h5_fail(path, -1, "cannot flush file");
		goto out;
	}
	if (output_h5_attr_write(path, g, "Complete", H5T_STD_I32LE, H5T_NATIVE_INT, 1, &complete))
		goto out;
	rc = 0;
out:
	H5Gclose(g);
	return rc;
}

int output_checkpoint(struct run *r)
{
	const char *dir = r->cfg.output_dir;
	char name[64], path[OUTPUT_PATH_LEN], tmp[OUTPUT_PATH_LEN + 8];
	const int number = r->checkpoint_count;
	output_fs_checkpoint_name(name, sizeof name, number, "");
	if (output_fs_path_join(path, sizeof path, dir, name))
		return -1;
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	if (access(path, F_OK) == 0) {
		log_error("%s: already exists; a checkpoint is never replaced", path);
		return -1;
	}
	const double t0 = progress_now();
	/* The stored count is the number of the next checkpoint, so a restart continues the
	 * numbering. */
	r->checkpoint_count++;
	uint64_t npart[OUTPUT_N_TYPES];
	output_snapshot_count(&r->parts, npart);
	if (output_snapshot_file_write(tmp, r, npart, 1) || output_fs_commit(dir, tmp, path)) {
		unlink(tmp);
		r->checkpoint_count--;
		log_error("%s: checkpoint not written; the previous checkpoints are intact", path);
		return -1;
	}
	/* Only now that the new one is durable: keep the newest checkpoint.keep. */
	if (output_fs_remove_checkpoints(dir, number + 1 - r->cfg.checkpoint_keep, LONG_MAX))
		return -1;
	const double sec = progress_now() - t0;
	struct stat st;
	const double mb = stat(path, &st) == 0 ? (double)st.st_size / 1e6 : 0.0;
	log_info("sph-run: checkpoint %s at t = %.6g s, step %lld (%.1f MB in %.2f s, %.0f MB/s)",
		 path, r->time, (long long)r->step, mb, sec, sec > 0.0 ? mb / sec : 0.0);
	return 0;
}

/* Open `path` as a checkpoint: our layout, our format version, complete. The file and the
 * /Checkpoint group go to *out_file and *out_group, recorded in `h` (empty before) for the
 * caller to close; or -1 with the problem logged and nothing left open. */
static int checkpoint_open(const char *path, struct output_h5_handles *h, hid_t *out_file,
			   hid_t *out_group)
{
	output_h5_quiet();
	struct stat st;
	if (stat(path, &st) != 0) {
		log_error("%s: cannot open checkpoint: %s", path, strerror(errno));
		return -1;
	}
	/* Every byte checked before HDF5 parses any: HDF5 1.10 trusts damaged metadata (tests/fuzz
	 * found heap overflows inside it), and the file format checksums none of it. */
	if (output_seal_check(path, 1))
		return -1;
	if (H5Fis_hdf5(path) <= 0) {
		log_error("%s: not a checkpoint: not an HDF5 file, or truncated", path);
		return -1;
	}
	const hid_t file = output_h5_add(h, H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT));
	if (file < 0) {
		output_h5_fail(path, -1, "cannot open checkpoint (truncated or damaged?)");
		return -1;
	}
	if (H5Lexists(file, "Checkpoint", H5P_DEFAULT) <= 0) {
		log_error("%s: not an sph-run checkpoint (no /Checkpoint group)", path);
		goto out_close;
	}
	const hid_t g = output_h5_add(h, H5Gopen2(file, "Checkpoint", H5P_DEFAULT));
	if (g < 0) {
		output_h5_fail(path, file, "cannot open group Checkpoint");
		goto out_close;
	}
	int format = 0, complete = 0;
	if (H5Aexists(g, "Complete") <= 0 ||
	    output_h5_attr_read(path, g, "Complete", H5T_NATIVE_INT, 1, &complete) ||
	    complete != 1) {
		log_error("%s: incomplete checkpoint (the write was interrupted)", path);
		goto out_close;
	}
	if (output_h5_attr_read(path, g, "FormatVersion", H5T_NATIVE_INT, 1, &format))
		goto out_close;
	if (format != OUTPUT_CHECKPOINT_FORMAT) {
		log_error("%s: checkpoint format version %d; this sph-run reads version %d", path,
			  format, OUTPUT_CHECKPOINT_FORMAT);
		goto out_close;
	}
	*out_file = file;
	*out_group = g;
	return 0;

out_close:
	output_h5_close_all(h);
	return -1;
}

int output_checkpoint_config(const char *path, char **config_yaml)
{
	struct output_h5_handles h = { .n = 0 };
	hid_t file, g;
	if (checkpoint_open(path, &h, &file, &g))
		return -1;
	int rc = -1;
	char *yaml = NULL;
	uint64_t hash = 0;
	if (output_read_config(path, file, &yaml) ||
	    output_h5_attr_read(path, g, "ConfigHash", H5T_NATIVE_UINT64, 1, &hash))
		goto out;
	if (hash != output_checkpoint_config_hash(yaml)) {
		log_error("%s:/Config: checksum mismatch: the stored config is damaged", path);
		goto out;
	}
	*config_yaml = yaml;
	yaml = NULL;
	rc = 0;
out:
	free(yaml);
	output_h5_close_all(&h);
	return rc;
}

int output_checkpoint_read(const char *path, struct run *r)
{
	struct output_h5_handles h = { .n = 0 };
	hid_t file, g;
	if (checkpoint_open(path, &h, &file, &g))
		return -1;
	int rc = -1, dim = 0;
	char *buf = NULL;
	hid_t hg = output_h5_open_child(path, file, "Header", 0);
	if (hg < 0)
		goto out_close;
	const int bad_dim = output_h5_attr_read(path, hg, "Dimension", H5T_NATIVE_INT, 1, &dim);
	H5Gclose(hg);
	if (bad_dim)
		goto out_close;
	if (dim != r->cfg.dimension) {
		log_error("%s: checkpoint of a %dD scene, config is %dD", path, dim,
			  r->cfg.dimension);
		goto out_close;
	}
	for (int i = 0; i < run_state_n_fields; i++)
		if (run_state_on(r, &run_state_fields[i]) &&
		    state_attr(path, g, &run_state_fields[i], r, 0))
			goto out_close;
	/* The attributes carry no checksum of HDF5's own (the datasets' Fletcher-32 covers only
	 * their data): StateChecksum, over every entry of the table as read, finds a damaged
	 * one before anything is computed from it. */
	uint64_t state = 0;
	if (output_h5_attr_read(path, g, "StateChecksum", H5T_NATIVE_UINT64, 1, &state))
		goto out_close;
	if (state != output_checkpoint_state_hash(r)) {
		log_error("%s:/Checkpoint: run-state checksum mismatch: an attribute (Time, Step, "
			  "...) is damaged",
			  path);
		goto out_close;
	}
	const size_t n = r->parts.n, n_active = r->parts.n_active;
	const size_t n_fluid = r->parts.n_fluid, n_solid = r->parts.n_solid;
	if (n_active > n || n_fluid + n_solid > n || n > ((size_t)1 << 40)) {
		log_error(
			"%s:/Checkpoint: inconsistent particle counts (%zu particles, %zu active)",
			path, n, n_active);
		goto out_close;
	}
	/* Pass 0 checks every dataset's shape, type and layout against the counts, so that
	 * nothing is allocated by a count the datasets do not bear out (make fuzz: a resealed
	 * NumParticles of 10^8 asked for 2.8 GB first); pass 1 reads them. */
	const unsigned modules = particles_modules(&r->cfg);
	for (int pass = 0; pass < 2; pass++) {
		if (pass == 1) {
			particles_init(&r->parts, dim, n, modules);
			r->parts.n_active = n_active;
			r->parts.n_fluid = n_fluid;
			r->parts.n_solid = n_solid;
			buf = output_snapshot_buffer();
		}
		for (int i = 0; i < particles_n_fields; i++) {
			const struct particles_field *f = &particles_fields[i];
			if (!(f->flags & PARTICLES_CHECKPOINT))
				continue;
			/* A field of a module that is off is not written (and was zeros from
			 * versions that wrote it, so it is read if there and ignored). */
			if (!particles_field_on(modules, f) &&
			    H5Lexists(g, f->name, H5P_DEFAULT) <= 0)
				continue;
			if (output_read_field(path, g, "Checkpoint", f, n, pass ? &r->parts : NULL,
					      0, buf))
				goto out_free_particles;
		}
	}
	rc = 0;
	goto out_close;

out_free_particles:
	particles_free(&r->parts);
out_close:
	free(buf);
	output_h5_close_all(&h);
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
		if (!output_fs_numbered(e->d_name, "checkpoint_", &num) || num < 0)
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
		output_fs_checkpoint_name(name, sizeof name, (int)nums[best], "");
		nums[best] = nums[--count];
		if (output_fs_path_join(path, size, dir, name))
			break;
		struct output_h5_handles h = { .n = 0 };
		hid_t file, g;
		if (checkpoint_open(path, &h, &file, &g) == 0) {
			output_h5_close_all(&h);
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
