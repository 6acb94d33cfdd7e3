/* output_stream.c: the HDF5 file driver that snapshots and checkpoints are written through.
 *
 * HDF5 hands each piece of the file to this driver as it is formed (a chunk of a dataset, the
 * metadata at a flush), and the driver writes it at once with pwrite() to the file it created:
 * no image of the file is held in memory (issue 17, item 4), and the disk works while the next
 * fields are gathered, because every OUTPUT_STREAM_KICK bytes the driver asks the kernel to
 * start writing back what it has (sync_file_range, Linux; elsewhere the final fsync does it
 * all). The caller still fsyncs and renames the finished temporary file (output_fs_commit).
 *
 * A failed system call (a full disk, EFBIG past `ulimit -f`, EIO) is not returned to HDF5: the
 * driver keeps the first errno, drops every later write, and output_stream_finish() reports it.
 * HDF5 (1.10) cannot close a file whose writes failed (it leaves it half-closed and fails again
 * at exit), so it only ever sees writes that succeeded; the caller then removes the temporary
 * file. Reads (HDF5 reads back little or nothing while it writes a new file) go to the file;
 * what lies past its end reads as zeros, as with HDF5's sec2 driver.
 *
 * Built against HDF5 1.10 (bookworm) and 1.14 (trixie: the class carries a version and a
 * value, and hdf5.h brings in H5FDdevelop.h). */
#define _GNU_SOURCE /* sync_file_range */
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "log.h"
#include "output_internal.h"

/* Bytes between two writeback requests: large enough that the requests cost nothing, small
 * enough that the disk starts early. */
#define OUTPUT_STREAM_KICK ((uint64_t)16 << 20)

/* The file as the driver keeps it: HDF5's public part first, as the driver interface asks. */
struct stream_file {
	H5FD_t pub;
	int fd;
	haddr_t eoa, eof;
	uint64_t unkicked; /* bytes written since the last writeback request */
	struct output_stream *s;
};

/* The driver's file-access information: where to report. */
struct stream_fa {
	struct output_stream *s;
};

static void stream_fail(struct output_stream *s, const char *op, int err)
{
	if (s->err == 0) {
		s->err = err ? err : EIO;
		s->op = op;
	}
}

static H5FD_t *stream_open(const char *name, unsigned flags, hid_t fapl, haddr_t maxaddr)
{
	(void)maxaddr;
	const struct stream_fa *fa = H5Pget_driver_info(fapl);
	/* HDF5 first tries the name without the create flags (an existing file to truncate):
	 * this driver never opens an existing file, so that try finds nothing. */
	if (!fa || !(flags & H5F_ACC_CREAT) || !(flags & H5F_ACC_RDWR))
		return NULL;
	const int fd = open(name, O_RDWR | O_CREAT | O_EXCL, 0644);
	if (fd < 0) {
		stream_fail(fa->s, "create", errno);
		return NULL;
	}
	struct stream_file *f = calloc(1, sizeof *f);
	if (!f) {
		close(fd);
		stream_fail(fa->s, "create", ENOMEM);
		return NULL;
	}
	f->fd = fd;
	f->s = fa->s;
	return &f->pub;
}

static herr_t stream_close(H5FD_t *file)
{
	struct stream_file *f = (struct stream_file *)file;
	if (close(f->fd) != 0)
		stream_fail(f->s, "close", errno);
	free(f);
	return 0;
}

static int stream_cmp(const H5FD_t *a, const H5FD_t *b)
{
	/* each open is a file of its own (created, never opened twice) */
	return a < b ? -1 : a > b ? 1 : 0;
}

static herr_t stream_query(const H5FD_t *file, unsigned long *flags)
{
	(void)file;
	/* as HDF5's sec2 driver: metadata and small raw data gathered into larger writes */
	*flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA |
		 H5FD_FEAT_DATA_SIEVE | H5FD_FEAT_AGGREGATE_SMALLDATA;
	return 0;
}

static haddr_t stream_get_eoa(const H5FD_t *file, H5FD_mem_t type)
{
	(void)type;
	return ((const struct stream_file *)file)->eoa;
}

static herr_t stream_set_eoa(H5FD_t *file, H5FD_mem_t type, haddr_t addr)
{
	(void)type;
	((struct stream_file *)file)->eoa = addr;
	return 0;
}

static haddr_t stream_get_eof(const H5FD_t *file, H5FD_mem_t type)
{
	(void)type;
	return ((const struct stream_file *)file)->eof;
}

static herr_t stream_get_handle(H5FD_t *file, hid_t fapl, void **handle)
{
	(void)fapl;
	*handle = &((struct stream_file *)file)->fd;
	return 0;
}

static herr_t stream_read(H5FD_t *file, H5FD_mem_t type, hid_t dxpl, haddr_t addr, size_t size,
			  void *buf)
{
	(void)type;
	(void)dxpl;
	struct stream_file *f = (struct stream_file *)file;
	unsigned char *out = buf;
	size_t done = 0;
	while (done < size && f->s->err == 0) {
		const ssize_t got = pread(f->fd, out + done, size - done, (off_t)(addr + done));
		if (got < 0 && errno == EINTR)
			continue;
		if (got < 0)
			stream_fail(f->s, "read", errno);
		if (got <= 0)
			break;
		done += (size_t)got;
	}
	memset(out + done, 0, size - done);
	return 0;
}

static herr_t stream_write(H5FD_t *file, H5FD_mem_t type, hid_t dxpl, haddr_t addr, size_t size,
			   const void *buf)
{
	(void)type;
	(void)dxpl;
	struct stream_file *f = (struct stream_file *)file;
	const unsigned char *in = buf;
	size_t done = 0;
	while (done < size && f->s->err == 0) {
		const ssize_t w = pwrite(f->fd, in + done, size - done, (off_t)(addr + done));
		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0) {
			stream_fail(f->s, "write", w < 0 ? errno : ENOSPC);
			break;
		}
		done += (size_t)w;
	}
	if (f->s->err)
		return 0;
	if (addr + size > f->eof)
		f->eof = addr + size;
	f->unkicked += size;
	if (f->unkicked >= OUTPUT_STREAM_KICK) {
		f->unkicked = 0;
#ifdef SYNC_FILE_RANGE_WRITE
		/* start the writeback of what is written so far; the final fsync waits for it
		 * and reports its errors, so this request's own result does not matter */
		(void)sync_file_range(f->fd, 0, 0, SYNC_FILE_RANGE_WRITE);
#endif
	}
	return 0;
}

static herr_t stream_truncate(H5FD_t *file, hid_t dxpl, hbool_t closing)
{
	(void)dxpl;
	(void)closing;
	struct stream_file *f = (struct stream_file *)file;
	if (f->s->err == 0 && f->eoa != f->eof) {
		if (ftruncate(f->fd, (off_t)f->eoa) != 0)
			stream_fail(f->s, "truncate", errno);
		else
			f->eof = f->eoa;
	}
	return 0;
}

static const H5FD_class_t stream_class = {
#if H5_VERSION_GE(1, 14, 0)
	.version = H5FD_CLASS_VERSION,
	/* in the range HDF5 leaves to drivers that are not registered with The HDF Group */
	.value = (H5FD_class_value_t)(H5_VFD_RESERVED + 101),
#endif
	.name = "sph-run-stream",
	.maxaddr = (haddr_t)INT64_MAX,
	.fc_degree = H5F_CLOSE_WEAK,
	.fapl_size = sizeof(struct stream_fa),
	.open = stream_open,
	.close = stream_close,
	.cmp = stream_cmp,
	.query = stream_query,
	.get_eoa = stream_get_eoa,
	.set_eoa = stream_set_eoa,
	.get_eof = stream_get_eof,
	.get_handle = stream_get_handle,
	.read = stream_read,
	.write = stream_write,
	.truncate = stream_truncate,
	.fl_map = H5FD_FLMAP_DICHOTOMY,
};

int output_stream_start(struct output_stream *s, const char *path)
{
	*s = (struct output_stream){ .fapl = -1, .driver = -1 };
	const struct stream_fa fa = { .s = s };
	if ((s->driver = H5FDregister(&stream_class)) < 0 ||
	    (s->fapl = H5Pcreate(H5P_FILE_ACCESS)) < 0 ||
	    H5Pset_driver(s->fapl, s->driver, &fa) < 0) {
		output_h5_fail(path, -1, "cannot set up the file driver");
		output_stream_finish(s, path);
		return -1;
	}
	return 0;
}

int output_stream_finish(struct output_stream *s, const char *path)
{
	if (s->fapl >= 0)
		H5Pclose(s->fapl);
	if (s->driver >= 0)
		H5FDunregister(s->driver);
	s->fapl = s->driver = -1;
	if (s->err) {
		log_error("%s: cannot %s: %s", path, s->op, strerror(s->err));
		return -1;
	}
	return 0;
}
