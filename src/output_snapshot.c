/* output_snapshot.c: snapshot_NNNN.h5 and its XDMF index snapshots.xmf (docs/output.md).
 *
 * Snapshot datasets are driven by particles_fields[]: every field flagged PARTICLES_OUTPUT is
 * written by output_snapshot(), read back by output_snapshot_read() (output_read.c) and listed
 * in snapshots.xmf, so no list of datasets is kept here. A checkpoint is a snapshot file with
 * a /Checkpoint group (output_checkpoint.c). */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <omp.h>

#include "log.h"
#include "output_internal.h"
#include "progress.h"
#include "run.h"

/* ---- snapshot writer ---------------------------------------------------------------------- */

static int write_header(const char *path, hid_t file, const struct run *r,
			const uint64_t npart[OUTPUT_N_TYPES])
{
	hid_t g = output_h5_group_create(path, file, "Header");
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

	int rc = output_h5_attr_write(path, g, "Time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1,
				      &r->time) ||
		 output_h5_attr_write(path, g, "Timestep", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 1,
				      &r->dt) ||
		 output_h5_attr_write(path, g, "Step", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, &step) ||
		 output_h5_attr_write(path, g, "Dimension", H5T_STD_I32LE, H5T_NATIVE_INT, 1,
				      &dim) ||
		 output_h5_attr_write(path, g, "BoxSize", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3,
				      box) ||
		 output_h5_attr_write(path, g, "BoxMin", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3,
				      c->domain_min) ||
		 output_h5_attr_write(path, g, "BoxMax", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3,
				      c->domain_max) ||
		 output_h5_attr_write(path, g, "NumPart_ThisFile", H5T_STD_U64LE, H5T_NATIVE_UINT64,
				      OUTPUT_N_TYPES, npart) ||
		 output_h5_attr_write(path, g, "NumPart_Total", H5T_STD_U64LE, H5T_NATIVE_UINT64,
				      OUTPUT_N_TYPES, npart) ||
		 output_h5_attr_write(path, g, "NumLost", H5T_STD_U64LE, H5T_NATIVE_UINT64, 1,
				      &lost) ||
		 output_h5_attr_write(path, g, "MassTable", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
				      OUTPUT_N_TYPES, mass_table) ||
		 output_h5_attr_write(path, g, "NumFilesPerSnapshot", H5T_STD_I32LE, H5T_NATIVE_INT,
				      1, &nfiles) ||
		 output_h5_attr_string(path, g, "Code", "sph-run") ||
		 output_h5_attr_string(path, g, "CodeVersion", SPH_VERSION);
	H5Gclose(g);
	return rc ? -1 : 0;
}

static int write_units(const char *path, hid_t file)
{
	hid_t g = output_h5_group_create(path, file, "Units");
	if (g < 0)
		return -1;
	int rc = output_h5_attr_string(path, g, "Length", "m") ||
		 output_h5_attr_string(path, g, "Time", "s") ||
		 output_h5_attr_string(path, g, "Mass", "kg");
	H5Gclose(g);
	return rc ? -1 : 0;
}

/* /Config: the resolved config text as a scalar fixed-length string. */
static int write_config(const char *path, hid_t file, const char *yaml)
{
	const char *text = yaml ? yaml : "";
	size_t len = strlen(text);
	int rc = -1;
	struct output_h5_handles h = { .n = 0 };
	hid_t t = output_h5_add(&h, output_h5_string_type(len)), space = -1, d = -1, dcpl = -1;
	if (t < 0 || (space = output_h5_add(&h, H5Screate(H5S_SCALAR))) < 0 ||
	    (dcpl = output_h5_add(&h, H5Pcreate(H5P_DATASET_CREATE))) < 0 ||
	    H5Pset_obj_track_times(dcpl, 0) < 0 ||
	    (d = output_h5_add(&h, H5Dcreate2(file, "Config", t, space, H5P_DEFAULT, dcpl,
					      H5P_DEFAULT))) < 0 ||
	    H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, len ? text : "") < 0)
		output_h5_fail(path, file, "cannot write dataset Config");
	else
		rc = 0;
	output_h5_close_all(&h);
	return rc;
}

/* Gather `rows` rows of `ncomp` values of `sz` bytes from particle i on (every particle,
 * kind < 0, or those of kind `kind`, in memory order) into `buf`; returns the particle after
 * the last one gathered. A component whose source is NULL (beyond dim) is zero. Inlined with
 * constant ncomp and sz below, so that each copy is a move and the component loop unrolls. */
static inline size_t gather_typed(const unsigned char *kinds, int kind, size_t i, size_t rows,
				  size_t ncomp, size_t sz, const char *const src[3], char *buf)
{
	for (size_t k = 0; k < rows; i++) {
		if (kind >= 0 && kinds[i] != kind)
			continue;
		char *row = buf + k * ncomp * sz;
		for (size_t c = 0; c < ncomp; c++)
			if (src[c])
				memcpy(row + c * sz, src[c] + i * sz, sz);
			else
				memset(row + c * sz, 0, sz);
		k++;
	}
	return i;
}

/* Gather the next `rows` rows of field `f` into `buf` as rows of f->components values, from
 * particle *next on (kind as above); *next is left after the last particle gathered. */
static void gather_rows(const struct particles *p, const struct particles_field *f, int kind,
			size_t *next, size_t rows, char *buf)
{
	const size_t sz = particles_type_size(f->type), ncomp = (size_t)f->components;
	const char *src[3] = { NULL, NULL, NULL };
	for (size_t c = 0; c < ncomp; c++)
		src[c] = particles_field_ptr(p, f, (int)c);
	const unsigned char *kinds = p->kind;
	size_t i = *next;
	if (sz == 8 && ncomp == 3)
		i = gather_typed(kinds, kind, i, rows, 3, 8, src, buf);
	else if (sz == 8 && ncomp == 1)
		i = gather_typed(kinds, kind, i, rows, 1, 8, src, buf);
	else if (sz == 1 && ncomp == 1)
		i = gather_typed(kinds, kind, i, rows, 1, 1, src, buf);
	else
		i = gather_typed(kinds, kind, i, rows, ncomp, sz, src, buf);
	SPH_ASSERT(i <= p->n);
	*next = i;
}

/* Gather the batch of chunks from chunk c on (OUTPUT_BATCH_CHUNKS, fewer at the end) of field
 * `f` (`chunk_rows` rows each, n rows in all) into `out`, one slot of OUTPUT_SLOT_BYTES each,
 * from particle *next on; each padded with zeros to the full chunk, as HDF5 stores an edge
 * chunk, and followed by its Fletcher-32 checksum in this machine's byte order, as HDF5's
 * filter appends it. */
static void gather_batch(const struct particles *p, const struct particles_field *f, int kind,
			 size_t n, size_t chunk_rows, size_t c, const struct output_wrap *wrap,
			 size_t *next, char *out)
{
	const size_t row_bytes = particles_type_size(f->type) * (size_t)f->components;
	const size_t chunk_bytes = chunk_rows * row_bytes;
	for (size_t j = 0; j < OUTPUT_BATCH_CHUNKS && c * chunk_rows < n; j++, c++) {
		char *slot = out + j * OUTPUT_SLOT_BYTES;
		const size_t first = c * chunk_rows;
		const size_t rows = n - first < chunk_rows ? n - first : chunk_rows;
		gather_rows(p, f, kind, next, rows, slot);
		/* the positions along the periodic axes in `wrap`: rows of 3 doubles */
		for (int d = 0; wrap && d < 3; d++) {
			if (!((wrap->axes >> d) & 1))
				continue;
			const double lo = wrap->lo[d], hi = wrap->hi[d];
			for (size_t k = 0; k < rows; k++) {
				double x;
				memcpy(&x, slot + (3 * k + (size_t)d) * sizeof x, sizeof x);
				x = particles_wrap(x, lo, hi, hi - lo);
				memcpy(slot + (3 * k + (size_t)d) * sizeof x, &x, sizeof x);
			}
		}
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
		/* the file's types are little-endian (output_h5_file_type), and a chunk written
		 * whole is not converted by HDF5 */
		if (particles_type_size(f->type) == 8)
			for (size_t k = 0; k < rows * (size_t)f->components; k++) {
				uint64_t w;
				memcpy(&w, slot + 8 * k, 8);
				w = __builtin_bswap64(w);
				memcpy(slot + 8 * k, &w, 8);
			}
#endif
		memset(slot + rows * row_bytes, 0, chunk_bytes - rows * row_bytes);
		const uint32_t sum = output_h5_fletcher32(slot, chunk_bytes);
		memcpy(slot + chunk_bytes, &sum, sizeof sum);
	}
}

/* Write field `f` of `n` particles as dataset f->name of group `g`: the particles of kind
 * `kind` in memory order, or (kind < 0) the first n particles. Each chunk is gathered into
 * `buf` (output_snapshot_buffer) with its checksum (output_h5_fletcher32) and written as it
 * stands (H5Dwrite_chunk): no copy of the field is held, and HDF5's filter pipeline and
 * chunk cache, which copied and cleared every chunk and summed it 8 bits at a time, are left
 * out. The chunks go in batches of OUTPUT_BATCH_CHUNKS through the two halves of `buf`: with
 * two threads or more, one thread gathers batch b + 1 while the other hands batch b to HDF5
 * (whose write, the kernel's copy into the page cache, was the larger part of the time);
 * HDF5 is called from one thread only, and the file is the same byte for byte. */
int output_snapshot_field_write(const char *path, hid_t g, const struct particles *p,
				const struct particles_field *f, int kind, size_t n,
				const struct output_wrap *wrap, char *buf)
{
	const int ncomp = f->components, rank = ncomp == 1 ? 1 : 2;
	const size_t chunk_rows = n < OUTPUT_CHUNK_ROWS ? n : OUTPUT_CHUNK_ROWS;
	const size_t chunk_bytes = chunk_rows * (size_t)ncomp * particles_type_size(f->type);
	char what[160];
	int rc = -1;
	hsize_t dims[2] = { n, (hsize_t)ncomp };
	struct output_h5_handles h = { .n = 0 };
	hid_t space = -1, dcpl = -1, d = -1;
	snprintf(what, sizeof what, "cannot write dataset %s", f->name);
	if ((space = output_h5_add(&h, H5Screate_simple(rank, dims, NULL))) < 0 ||
	    (dcpl = output_h5_add(&h, H5Pcreate(H5P_DATASET_CREATE))) < 0 ||
	    H5Pset_obj_track_times(dcpl, 0) < 0)
		goto out_fail;
	if (n > 0) {
		/* Chunked with a Fletcher-32 checksum so a damaged file is detected on read. An
		 * empty dataset cannot be chunked with fixed dimensions, and needs no checksum. */
		hsize_t chunk[2] = { chunk_rows, (hsize_t)ncomp };
		if (H5Pset_chunk(dcpl, rank, chunk) < 0 || H5Pset_fletcher32(dcpl) < 0)
			goto out_fail;
	}
	d = output_h5_add(&h, H5Dcreate2(g, f->name, output_h5_file_type(f->type), space,
					 H5P_DEFAULT, dcpl, H5P_DEFAULT));
	if (d < 0)
		goto out_fail;
	const size_t nchunks = n ? (n + chunk_rows - 1) / chunk_rows : 0;
	const size_t nbatch = (nchunks + OUTPUT_BATCH_CHUNKS - 1) / OUTPUT_BATCH_CHUNKS;
	const size_t half = OUTPUT_BATCH_CHUNKS * OUTPUT_SLOT_BYTES;
	size_t next = 0; /* the gathering thread's cursor */
	int failed = 0;  /* set by the writing thread */
	if (nbatch > 0)
		gather_batch(p, f, kind, n, chunk_rows, 0, wrap, &next, buf);
#pragma omp parallel num_threads(2) if (nbatch > 1 && omp_get_max_threads() > 1)
	{
		const int me = omp_get_thread_num(), alone = omp_get_num_threads() == 1;
		for (size_t b = 0; b < nbatch; b++) {
			const size_t c0 = b * OUTPUT_BATCH_CHUNKS, c1 = c0 + OUTPUT_BATCH_CHUNKS;
			if ((alone || me == 0) && !failed) {
				const char *in = buf + (b % 2) * half;
				for (size_t c = c0; c < c1 && c < nchunks && !failed; c++) {
					const hsize_t offset[2] = { c * chunk_rows, 0 };
					failed = H5Dwrite_chunk(d, H5P_DEFAULT, 0, offset,
								chunk_bytes + sizeof(uint32_t),
								in + (c - c0) * OUTPUT_SLOT_BYTES) <
						 0;
				}
			}
			if ((alone || me == 1) && c1 < nchunks)
				gather_batch(p, f, kind, n, chunk_rows, c1, wrap, &next,
					     buf + ((b + 1) % 2) * half);
#pragma omp barrier
		}
	}
	if (failed)
		goto out_fail;
	if (output_h5_attr_string(path, d, "Units", f->units ? f->units : "") ||
	    (f->doc && output_h5_attr_string(path, d, "Description", f->doc)))
		goto out_close;
	rc = 0;
	goto out_close;

out_fail:
	output_h5_fail(path, g, what);
out_close:
	output_h5_close_all(&h);
	return rc;
}

/* The number of active particles of each type (fluid 0, solid 1), counted: particles.n_fluid
 * and n_solid do not add up to n_active in the final snapshot of a failed run (a moving wall
 * that left the domain, tests/test_motion.c), which is written for inspection all the same. */
void output_snapshot_count(const struct particles *p, uint64_t npart[OUTPUT_N_TYPES])
{
	for (int t = 0; t < OUTPUT_N_TYPES; t++)
		npart[t] = 0;
	for (size_t i = 0; i < p->n_active; i++) {
		SPH_ASSERT(p->kind[i] < OUTPUT_N_TYPES);
		npart[p->kind[i]]++;
	}
}

char *output_snapshot_buffer(void)
{
	return sph_malloc(OUTPUT_BUFFER_BYTES, "snapshot block buffer");
}

size_t output_write_memory(void)
{
	return OUTPUT_BUFFER_BYTES + ((size_t)2 << 20);
}

/* The field that holds the positions: the XDMF geometry rather than an attribute. */
static int is_position(const struct particles_field *f)
{
	return f->offset == offsetof(struct particles, x);
}

/* /PartType<t>: every output field of the run's modules, for the `n` active particles of
 * kind t; the positions wrapped along the axes of `wrap`. */
static int write_part_type(const char *path, hid_t file, const struct particles *p, int t, size_t n,
			   const struct output_wrap *wrap, char *buf)
{
	char name[32];
	snprintf(name, sizeof name, "PartType%d", t);
	hid_t g = output_h5_group_create(path, file, name);
	if (g < 0)
		return -1;
	int rc = 0;
	for (int i = 0; i < particles_n_fields && rc == 0; i++) {
		const struct particles_field *f = &particles_fields[i];
		if (!(f->flags & PARTICLES_OUTPUT) || !particles_field_on(p->modules, f))
			continue;
		rc = output_snapshot_field_write(path, g, p, f, t, n,
						 wrap->axes && is_position(f) ? wrap : NULL, buf);
	}
	H5Gclose(g);
	return rc;
}

/* Write the whole snapshot file `path` (a temporary name, which must not exist): npart[t]
 * active particles of each type. A checkpoint is a snapshot with a /Checkpoint group, and
 * its seal in the user block that HDF5 leaves at the start. */
int output_snapshot_file_write(const char *path, const struct run *r,
			       const uint64_t npart[OUTPUT_N_TYPES], int checkpoint)
{
	const struct particles *p = &r->parts;
	struct output_stream s;
	if (output_stream_start(&s, path))
		return -1;
	char *buf = output_snapshot_buffer();
	int rc = -1;
	struct output_h5_handles h = { .n = 0 };
	hid_t fcpl = output_h5_add(&h, H5Pcreate(H5P_FILE_CREATE));
	if (fcpl < 0 || (checkpoint && H5Pset_userblock(fcpl, OUTPUT_SEAL_SIZE) < 0)) {
		output_h5_fail(path, -1, "cannot set up the file's user block");
		goto out_close;
	}
	hid_t file = output_h5_add(&h, H5Fcreate(path, H5F_ACC_EXCL, fcpl, s.fapl));
	if (file < 0) {
		if (s.err == 0)
			output_h5_fail(path, -1, "cannot create file");
		goto out_close;
	}
	if (write_header(path, file, r, npart) || write_units(path, file) ||
	    write_config(path, file, r->resolved_yaml))
		goto out_close;
	/* with Verlet lists a particle across a periodic face waits for the next build to be
	 * wrapped (verlet.h); the snapshot shows it wrapped, the checkpoint keeps it as it is */
	struct output_wrap wrap = { .axes = r->verlet.on ? r->cfg.periodic : 0 };
	for (int d = 0; d < 3; d++) {
		wrap.lo[d] = r->cfg.domain_min[d];
		wrap.hi[d] = r->cfg.domain_max[d];
	}
	for (int t = 0; t < OUTPUT_N_TYPES; t++)
		if (write_part_type(path, file, p, t, npart[t], &wrap, buf))
			goto out_close;
	if (checkpoint && output_checkpoint_group_write(path, file, r, buf))
		goto out_close;
	rc = 0;

out_close:
	if (output_h5_close_all(&h) < 0 && rc == 0) {
		output_h5_fail(path, -1, "cannot close file");
		rc = -1;
	}
	free(buf);
	/* a failed write is reported here, whatever HDF5 said after it */
	if (output_stream_finish(&s, path))
		rc = -1;
	if (rc == 0 && checkpoint)
		rc = output_checkpoint_seal(path);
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

/* One Uniform grid per particle type that has particles: positions from the field stored at
 * particles.x, every other output field as a node attribute. */
static void xmf_grid(FILE *x, const struct output_snap_info *s, int number, unsigned modules)
{
	char file[64];
	output_fs_snapshot_name(file, sizeof file, number, "");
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
		log_error("%s/%s: cannot build: %s", dir, OUTPUT_XMF_NAME, strerror(errno));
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
		log_error("%s/%s: cannot build: %s", dir, OUTPUT_XMF_NAME, strerror(errno));
		free(text);
		return -1;
	}
	int rc = output_fs_write_atomic(dir, OUTPUT_XMF_NAME, text, len);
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
		output_fs_snapshot_name(name, sizeof name, r->out.n_snaps, "");
		if (output_fs_path_join(path, sizeof path, r->cfg.output_dir, name))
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

int output_snapshot(struct run *r)
{
	const struct particles *p = &r->parts;
	const char *dir = r->cfg.output_dir;
	char name[64], path[OUTPUT_PATH_LEN], tmp[OUTPUT_PATH_LEN + 8];

	SPH_ASSERT(p->n_active <= p->n);
	if (snaps_catch_up(r))
		return -1;
	output_fs_snapshot_name(name, sizeof name, r->snapshot_count, "");
	if (output_fs_path_join(path, sizeof path, dir, name))
		return -1;
	snprintf(tmp, sizeof tmp, "%s.tmp", path);
	if (access(path, F_OK) == 0) {
		log_error("%s: already exists; an earlier snapshot is never replaced", path);
		return -1;
	}

	/* Particles are stored in cell order, kinds mixed: list the fluid ones, then the solid
	 * ones, each in memory order. */
	const double t0 = progress_now();
	uint64_t npart[OUTPUT_N_TYPES];
	output_snapshot_count(p, npart);
	if (output_snapshot_file_write(tmp, r, npart, 0) || output_fs_commit(dir, tmp, path)) {
		unlink(tmp);
		return -1;
	}
	const double sec = progress_now() - t0;
	struct stat st;
	const uint64_t bytes = stat(path, &st) == 0 ? (uint64_t)st.st_size : 0;
	const double mbps = sec > 0.0 ? (double)bytes / 1e6 / sec : 0.0;
	struct output *o = &r->out;
	o->snap_bytes += bytes;
	o->snap_s += sec;
	o->snap_mbps_min =
		o->snap_written == 0 || mbps < o->snap_mbps_min ? mbps : o->snap_mbps_min;
	o->snap_written++;
	log_info("sph-run: snapshot %s at t = %.6g s (%.1f MB in %.2f s, %.0f MB/s)", path, r->time,
		 (double)bytes / 1e6, sec, mbps);

	struct output_snap_info s = { .time = r->time };
	memcpy(s.npart, npart, sizeof s.npart);
	snaps_push(&r->out, &s);
	r->snapshot_count++;
	r->out.modules = r->parts.modules;
	return write_xmf(dir, &r->out);
}
