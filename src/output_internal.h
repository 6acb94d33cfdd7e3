/* output_internal.h: what the files of the output module share, and nothing outside it uses.
 *
 *   output.c             the output folder: taking it over (fresh or resumed), diagnostics.csv
 *   output_fs.c          file system helpers: paths, names, atomic writes, our files in a folder
 *   output_h5.c          HDF5 helpers: errors, types, attributes, groups, handles closed at once
 *   output_snapshot.c    the snapshot writer and snapshots.xmf
 *   output_read.c        the snapshot reader (also what a checkpoint reader reads)
 *   output_checkpoint.c  checkpoints: write, find, read
 *   output_stream.c      the HDF5 file driver those files are written through
 *
 * Functions here follow output.h: 0 on success, -1 with a message logged on failure, unless
 * said otherwise. */
#ifndef SPH_OUTPUT_INTERNAL_H
#define SPH_OUTPUT_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include <hdf5.h>

#include "config.h"
#include "output.h"
#include "particles.h"

#ifndef SPH_VERSION
#define SPH_VERSION "unknown"
#endif

#define OUTPUT_PATH_LEN (CONFIG_PATH_LEN + 64)

/* The fixed names in an output folder (beside the numbered snapshots and checkpoints). */
#define OUTPUT_DIAG_NAME "diagnostics.csv"
#define OUTPUT_GAUGES_NAME "gauges.csv"
#define OUTPUT_CONFIG_NAME "config.resolved.yaml"
#define OUTPUT_XMF_NAME "snapshots.xmf"

/* ---- output_fs.c -------------------------------------------------------------------------- */

int output_fs_path_join(char *buf, size_t size, const char *dir, const char *name);
void output_fs_snapshot_name(char *buf, size_t size, int number, const char *suffix);
void output_fs_checkpoint_name(char *buf, size_t size, int number, const char *suffix);
int output_fs_mkdir_p(const char *path);
int output_fs_commit(const char *dir, const char *tmp, const char *path);
int output_fs_write_atomic(const char *dir, const char *name, const char *text, size_t len);
int output_fs_numbered(const char *name, const char *prefix, long *number);
long output_fs_own_files(const char *dir, int remove, char *first, size_t first_size,
			 long *checkpoints);
int output_fs_remove_checkpoints(const char *dir, long below, long from);

/* ---- output_h5.c -------------------------------------------------------------------------- */

/* The HDF5 objects a function has open (files, groups, datasets, attributes, dataspaces,
 * datatypes, property lists), recorded as they are opened and closed together, in the reverse
 * order, by output_h5_close_all(): every error path is that one call. Start from
 * `struct output_h5_handles h = { .n = 0 };`. */
#define OUTPUT_H5_MAX_HANDLES 8
struct output_h5_handles {
	hid_t id[OUTPUT_H5_MAX_HANDLES];
	int n;
};

/* Record `id` and return it. A negative id (the open failed) is returned and not recorded, so
 * `(x = output_h5_add(&h, H5Xopen(...))) < 0` tests the open. */
hid_t output_h5_add(struct output_h5_handles *h, hid_t id);

/* Close every recorded handle, the newest first, and leave `h` empty. Returns -1 if a close
 * failed, with HDF5's error stack as that first failure left it (for output_h5_fail). */
int output_h5_close_all(struct output_h5_handles *h);

void output_h5_quiet(void);
void output_h5_fail(const char *path, hid_t obj, const char *what);
hid_t output_h5_file_type(enum particles_type t);
hid_t output_h5_mem_type(enum particles_type t);
hid_t output_h5_string_type(size_t len);
/* The Fletcher-32 checksum of `len` bytes as HDF5's filter (H5Z_FILTER_FLETCHER32) computes
 * it, for chunks that sph-run writes itself (output_snapshot_field_write). */
uint32_t output_h5_fletcher32(const void *data, size_t len);
int output_h5_attr_write(const char *path, hid_t obj, const char *name, hid_t ftype, hid_t mtype,
			 hsize_t count, const void *value);
int output_h5_attr_string(const char *path, hid_t obj, const char *name, const char *value);
int output_h5_attr_read(const char *path, hid_t obj, const char *name, hid_t mtype, hssize_t count,
			void *value);
hid_t output_h5_group_create(const char *path, hid_t file, const char *name);
hid_t output_h5_open_child(const char *path, hid_t parent, const char *name, int dataset);

/* Rows per HDF5 chunk: large enough to keep the per-chunk overhead small, small enough that a
 * vector chunk (3 doubles a row) stays well under a MiB. */
#define OUTPUT_CHUNK_ROWS 16384
/* The writer's chunks go in batches of OUTPUT_BATCH_CHUNKS, in two halves of one buffer (one
 * gathered while the other is written), each chunk in a slot of a vector chunk and its
 * checksum; the reader reads blocks of OUTPUT_BLOCK_ROWS rows through the same buffer. 6.3 MB
 * in all, so that no copy of a whole field is ever held. */
#define OUTPUT_BATCH_CHUNKS 8
#define OUTPUT_SLOT_BYTES (OUTPUT_CHUNK_ROWS * 3 * sizeof(double) + sizeof(double))
#define OUTPUT_BUFFER_BYTES (2 * OUTPUT_BATCH_CHUNKS * OUTPUT_SLOT_BYTES)
#define OUTPUT_BLOCK_ROWS (2 * OUTPUT_BATCH_CHUNKS * OUTPUT_CHUNK_ROWS)

/* ---- output_snapshot.c -------------------------------------------------------------------- */

/* The periodic axes (bits) along which a snapshot writes the positions wrapped into
 * [lo, hi): those a particle may have crossed since the Verlet lists' build (verlet.h). */
struct output_wrap {
	int axes;
	double lo[3], hi[3];
};
int output_snapshot_field_write(const char *path, hid_t g, const struct particles *p,
				const struct particles_field *f, int kind, size_t n,
				const struct output_wrap *wrap, char *buf);
/* The buffer output_snapshot_field_write and output_read_field go through,
 * OUTPUT_BUFFER_BYTES (caller frees). */
char *output_snapshot_buffer(void);
void output_snapshot_count(const struct particles *p, uint64_t npart[OUTPUT_N_TYPES]);
int output_snapshot_file_write(const char *path, const struct run *r,
			       const uint64_t npart[OUTPUT_N_TYPES], int checkpoint);

/* ---- output_stream.c ---------------------------------------------------------------------- */

/* A new file written through HDF5 straight to its descriptor, nothing held in memory: start,
 * H5Fcreate(path, H5F_ACC_EXCL, fcpl, s.fapl) (the file must not exist), write, close every
 * HDF5 handle of the file, finish. A failed system call is kept in `err` (and `op`) rather
 * than given to HDF5, which then sees every later write succeed; finish reports it. */
struct output_stream {
	hid_t fapl, driver; /* the file-access list to create the file with, and its driver */
	int err;            /* the first errno of a failed create, write, read, truncate, close */
	const char *op;     /* which of those */
};
int output_stream_start(struct output_stream *s, const char *path);
/* Release the driver; -1 with "path: cannot <op>: <errno text>" logged if a call failed. */
int output_stream_finish(struct output_stream *s, const char *path);

/* ---- output_read.c ------------------------------------------------------------------------ */

int output_read_config(const char *path, hid_t file, char **yaml);
int output_read_field(const char *path, hid_t g, const char *gname, const struct particles_field *f,
		      uint64_t n, struct particles *p, size_t first, char *buf);

/* ---- output_checkpoint.c ------------------------------------------------------------------ */

/* Version of the /Checkpoint layout; a reader accepts only its own. 2: the output schedule as
 * interval and slot, StateChecksum, and the seal (below). */
#define OUTPUT_CHECKPOINT_FORMAT 2

/* `buf` from output_snapshot_buffer() */
int output_checkpoint_group_write(const char *path, hid_t file, const struct run *r, char *buf);

/* The checksums of a checkpoint's /Checkpoint attributes (output_hash): ConfigHash, over
 * the stored config text, and StateChecksum, over every run_state_fields[] entry of `r` (its
 * name and its value widened to 64 bits, in table order; a field added to the table is
 * covered without a change here). */
uint64_t output_checkpoint_config_hash(const char *text);
uint64_t output_checkpoint_state_hash(const struct run *r);

/* The checksum of checkpoints (their seal, ConfigHash, StateChecksum): FNV-1a over 8-byte
 * little-endian words, then the tail's bytes, continued from `h` (OUTPUT_HASH_SEED to start).
 * Each step is a bijection of the state for a given word, so two inputs of one length that
 * differ within one word always hash differently: one damaged byte is always found, more
 * with a chance of about 2^-64. */
#define OUTPUT_HASH_SEED 14695981039346656037ull
uint64_t output_hash(uint64_t h, const void *data, size_t n);

/* A checkpoint's first OUTPUT_SEAL_SIZE bytes are an HDF5 user block (which HDF5, h5py and
 * ParaView skip) holding a text seal: the file's size and a checksum of every byte after the
 * seal, checked before HDF5 reads any of it (docs/output.md, "What guards what"). */
#define OUTPUT_SEAL_SIZE 512
/* Write the seal of the `size`-byte file image `img` into its first OUTPUT_SEAL_SIZE bytes. */
void output_seal_image(unsigned char *img, size_t size);
/* 0 when `path` carries a seal that matches its size and bytes, or (unless `required`)
 * none at all; else -1, with a message. */
int output_seal_check(const char *path, int required);

#endif
