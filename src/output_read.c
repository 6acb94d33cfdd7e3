/* output_read.c: reading a snapshot back (output_snapshot_read), and the readers of /Config
 * and of particle field datasets that output_checkpoint.c uses too. */
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "output_internal.h"

static int read_header(const char *path, hid_t file, struct output_header *h)
{
	hid_t g = output_h5_open_child(path, file, "Header", 0);
	if (g < 0)
		return -1;
	int rc = output_h5_attr_read(path, g, "Time", H5T_NATIVE_DOUBLE, 1, &h->time) ||
		 output_h5_attr_read(path, g, "Timestep", H5T_NATIVE_DOUBLE, 1, &h->timestep) ||
		 output_h5_attr_read(path, g, "Step", H5T_NATIVE_INT64, 1, &h->step) ||
		 output_h5_attr_read(path, g, "Dimension", H5T_NATIVE_INT, 1, &h->dim) ||
		 output_h5_attr_read(path, g, "BoxMin", H5T_NATIVE_DOUBLE, 3, h->box_min) ||
		 output_h5_attr_read(path, g, "BoxMax", H5T_NATIVE_DOUBLE, 3, h->box_max) ||
		 output_h5_attr_read(path, g, "NumPart_ThisFile", H5T_NATIVE_UINT64, OUTPUT_N_TYPES,
				     h->npart) ||
		 output_h5_attr_read(path, g, "NumLost", H5T_NATIVE_UINT64, 1, &h->lost);
	H5Gclose(g);
	if (rc)
		return -1;
	if (h->dim != 2 && h->dim != 3) {
		log_error("%s:/Header: Dimension is %d, expected 2 or 3", path, h->dim);
		return -1;
	}
	return 0;
}

int output_read_config(const char *path, hid_t file, char **yaml)
{
	int rc = -1;
	struct output_h5_handles h = { .n = 0 };
	hid_t d = output_h5_add(&h, output_h5_open_child(path, file, "Config", 1)), t = -1, mt = -1;
	if (d < 0)
		return -1;
	if ((t = output_h5_add(&h, H5Dget_type(d))) < 0)
		goto out_fail;
	if (H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) > 0) {
		log_error("%s:/Config: not a fixed-length string", path);
		goto out_close;
	}
	size_t len = H5Tget_size(t);
	if (len == 0 || (mt = output_h5_add(&h, output_h5_string_type(len))) < 0)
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
	output_h5_fail(path, file, "cannot read dataset Config");
out_close:
	output_h5_close_all(&h);
	return rc;
}

/* Whether dataset `d` (n > 0 rows of `comps` values of `size` bytes, creation properties
 * `dcpl`, dataspace `space`) is stored as output_snapshot_field_write stores it: chunked,
 * with the Fletcher-32 filter, every chunk present at its full size plus the 4-byte checksum
 * (their total, from one pass over the chunk index). HDF5 1.10 trusts a damaged chunk
 * record's size and reads past its own buffer (found by tests/fuzz: a heap overflow inside
 * H5Dread). */
static int field_layout_ok(hid_t d, hid_t dcpl, hid_t space, uint64_t n, int comps, size_t size)
{
	unsigned flags = 0, config = 0;
	size_t nelem = 0;
	hsize_t chunk[2] = { 0, 0 }, nchunks = 0;
	const int rank = comps == 1 ? 1 : 2;
	if (H5Pget_layout(dcpl) != H5D_CHUNKED || H5Pget_chunk(dcpl, rank, chunk) != rank ||
	    chunk[0] == 0 || (rank == 2 && chunk[1] != (hsize_t)comps) ||
	    H5Pget_filter_by_id2(dcpl, H5Z_FILTER_FLETCHER32, &flags, &nelem, NULL, 0, NULL,
				 &config) < 0 ||
	    H5Dget_num_chunks(d, space, &nchunks) < 0 || nchunks != (n + chunk[0] - 1) / chunk[0])
		return 0;
	return H5Dget_storage_size(d) == nchunks * (chunk[0] * (hsize_t)comps * size + 4);
}

/* Open field `f` in group `g` and check that it holds `n` rows of f->components values.
 * If `p` is not NULL, read it into particles first .. first+n-1 of `p` through `buf`
 * (output_snapshot_buffer). */
int output_read_field(const char *path, hid_t g, const char *gname, const struct particles_field *f,
		      uint64_t n, struct particles *p, size_t first, char *buf)
{
	int rc = -1;
	struct output_h5_handles h = { .n = 0 };
	hid_t d = output_h5_add(&h, output_h5_open_child(path, g, f->name, 1)), space = -1;
	if (d < 0)
		return -1;
	if ((space = output_h5_add(&h, H5Dget_space(d))) < 0)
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
	/* The stored type exactly as written: HDF5 would convert any other numeric type on
	 * read, so a damaged datatype message (no checksum guards it in this file format)
	 * would read back as other values (found by tests/fuzz: Kind). */
	const hid_t ft = output_h5_add(&h, H5Dget_type(d));
	if (ft < 0 || H5Tequal(ft, output_h5_file_type(f->type)) <= 0) {
		log_error("%s:/%s/%s: stored with another type than sph-run writes (damaged?)",
			  path, gname, f->name);
		goto out_close;
	}
	/* Stored as written: otherwise the checksum might not be checked, or HDF5 read past
	 * its buffers (field_layout_ok). */
	const hid_t dcpl = n > 0 ? output_h5_add(&h, H5Dget_create_plist(d)) : 0;
	if (n > 0 && (dcpl < 0 || !field_layout_ok(d, dcpl, space, n, f->components,
						   particles_type_size(f->type)))) {
		log_error("%s:/%s/%s: not stored as sph-run writes it (chunked, Fletcher-32): "
			  "damaged?",
			  path, gname, f->name);
		goto out_close;
	}
	/* OUTPUT_BLOCK_ROWS rows at a time (whole chunks): no copy of the field is held */
	const size_t sz = particles_type_size(f->type), ncomp = (size_t)f->components;
	for (size_t row = 0; p && row < n; row += OUTPUT_BLOCK_ROWS) {
		const size_t rows = n - row < OUTPUT_BLOCK_ROWS ? n - row : OUTPUT_BLOCK_ROWS;
		hsize_t start[2] = { row, 0 }, count[2] = { rows, ncomp };
		const hid_t mem = H5Screate_simple(rank, count, NULL);
		const int bad =
			mem < 0 ||
			H5Sselect_hyperslab(space, H5S_SELECT_SET, start, NULL, count, NULL) < 0 ||
			H5Dread(d, output_h5_mem_type(f->type), mem, space, H5P_DEFAULT, buf) < 0;
		if (mem >= 0)
			H5Sclose(mem);
		if (bad)
			goto out_fail;
		for (size_t c = 0; c < ncomp; c++) {
			char *dst = particles_field_ptr(p, f, (int)c);
			if (!dst)
				continue;
			for (size_t i = 0; i < rows; i++)
				memcpy(dst + (first + row + i) * sz, buf + (i * ncomp + c) * sz,
				       sz);
		}
	}
	rc = 0;
	goto out_close;

out_fail:
	output_h5_fail(path, d, "cannot read (checksum mismatch or damaged data)");
out_close:
	output_h5_close_all(&h);
	return rc;
}

/* Check (p == NULL) or read every output field of /PartType<t>, `n` particles, into particles
 * first .. first+n-1 of `p`. */
static int read_part_type(const char *path, hid_t file, int t, uint64_t n, struct particles *p,
			  size_t first, char *buf)
{
	char name[32];
	snprintf(name, sizeof name, "PartType%d", t);
	hid_t g = output_h5_open_child(path, file, name, 0);
	if (g < 0)
		return -1;
	int rc = 0;
	for (int i = 0; i < particles_n_fields && rc == 0; i++) {
		const struct particles_field *f = &particles_fields[i];
		/* a module's field is there only when the module was on */
		if (f->module && H5Lexists(g, f->name, H5P_DEFAULT) <= 0)
			continue;
		if (f->flags & PARTICLES_OUTPUT)
			rc = output_read_field(path, g, name, f, n, p, first, buf);
	}
	H5Gclose(g);
	return rc;
}

/* Check (p == NULL) or read every output field of every particle type. */
static int read_types(const char *path, hid_t file, const struct output_header *h,
		      struct particles *p, char *buf)
{
	size_t first = 0;
	for (int t = 0; t < OUTPUT_N_TYPES; t++) {
		if (read_part_type(path, file, t, h->npart[t], p, first, buf))
			return -1;
		if (p)
			memset(p->kind + first, t, h->npart[t]);
		first += h->npart[t];
	}
	return 0;
}

int output_snapshot_read(const char *path, struct output_header *h, struct particles *p,
			 char **config_yaml)
{
	output_h5_quiet();
	memset(h, 0, sizeof *h);
	if (config_yaml)
		*config_yaml = NULL;
	/* A full read of a sealed file (a checkpoint) checks the seal first, as a restart does;
	 * snapshots carry none (their header reads, for snapshots.xmf, would read every byte). */
	if (p && output_seal_check(path, 0))
		return -1;
	hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
	if (file < 0) {
		output_h5_fail(path, -1, "cannot open file");
		return -1;
	}
	int rc = -1;
	char *buf = NULL;
	if (read_header(path, file, h))
		goto out_close_file;
	if (!p) {
		if (config_yaml && output_read_config(path, file, config_yaml))
			goto out_close_file;
		rc = 0;
		goto out_close_file;
	}
	/* Check every dataset's shape against the header before allocating by its counts. */
	if (read_types(path, file, h, NULL, NULL))
		goto out_close_file;
	const size_t n = h->npart[0] + h->npart[1];
	particles_init(p, h->dim, n, 0);
	p->n_fluid = h->npart[0];
	p->n_solid = h->npart[1];
	buf = output_snapshot_buffer();
	if (read_types(path, file, h, p, buf))
		goto out_free_particles;
	if (config_yaml && output_read_config(path, file, config_yaml))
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
