/* output_fs.c: the file system side of an output folder: paths and file names, mkdir -p,
 * files written under a temporary name, synced and renamed (so a crash never leaves a
 * half-written file under a final name), and the files in a folder that sph-run wrote. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "log.h"
#include "output_internal.h"

int output_fs_path_join(char *buf, size_t size, const char *dir, const char *name)
{
	int n = snprintf(buf, size, "%s/%s", dir, name);
	if (n < 0 || (size_t)n >= size) {
		log_error("%s/%s: path too long", dir, name);
		return -1;
	}
	return 0;
}

/* A snapshot number's file name; `suffix` is "" or ".tmp". */
void output_fs_snapshot_name(char *buf, size_t size, int number, const char *suffix)
{
	snprintf(buf, size, "snapshot_%04d.h5%s", number, suffix);
}

void output_fs_checkpoint_name(char *buf, size_t size, int number, const char *suffix)
{
	snprintf(buf, size, "checkpoint_%04d.h5%s", number, suffix);
}

/* Create `path` and its missing parents, like mkdir -p. */
int output_fs_mkdir_p(const char *path)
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
int output_fs_commit(const char *dir, const char *tmp, const char *path)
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
int output_fs_write_atomic(const char *dir, const char *name, const char *text, size_t len)
{
	char path[OUTPUT_PATH_LEN], tmp[OUTPUT_PATH_LEN + 8];
	if (output_fs_path_join(path, sizeof path, dir, name))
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
	if (output_fs_commit(dir, tmp, path))
		goto out_unlink;
	return 0;

out_unlink:
	unlink(tmp);
	return -1;
}

/* Whether `name` is PREFIX<digits>.h5 or PREFIX<digits>.h5.tmp; the number goes to *number
 * (when not NULL), negated for a .tmp file. */
int output_fs_numbered(const char *name, const char *prefix, long *number)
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
	static const char *const fixed[] = { OUTPUT_DIAG_NAME, OUTPUT_GAUGES_NAME,
					     OUTPUT_CONFIG_NAME, OUTPUT_XMF_NAME };
	for (size_t i = 0; i < sizeof fixed / sizeof fixed[0]; i++) {
		size_t n = strlen(fixed[i]);
		if (strncmp(name, fixed[i], n) == 0 &&
		    (name[n] == '\0' || strcmp(name + n, ".tmp") == 0))
			return 1;
	}
	return output_fs_numbered(name, "snapshot_", NULL) ||
	       output_fs_numbered(name, "checkpoint_", NULL);
}

/* Count (and if `remove`, delete) sph-run's files in `dir`. The first one found is named in
 * `first`; `checkpoints` (if not NULL) counts the complete checkpoints among them (not the
 * .tmp of one being written). Returns the count, or -1 on error. */
long output_fs_own_files(const char *dir, int remove, char *first, size_t first_size,
			 long *checkpoints)
{
	DIR *d = opendir(dir);
	if (!d) {
		log_error("%s: cannot read directory: %s", dir, strerror(errno));
		return -1;
	}
	long count = 0, num;
	if (checkpoints)
		*checkpoints = 0;
	struct dirent *e;
	while ((errno = 0, e = readdir(d))) {
		if (!is_own_file(e->d_name))
			continue;
		if (checkpoints && output_fs_numbered(e->d_name, "checkpoint_", &num) && num >= 0)
			++*checkpoints;
		if (count == 0 && first)
			snprintf(first, first_size, "%s", e->d_name);
		count++;
		if (!remove)
			continue;
		char path[OUTPUT_PATH_LEN];
		if (output_fs_path_join(path, sizeof path, dir, e->d_name))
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

/* Remove checkpoint files numbered below `below` (keep) or from `from` on (discard). */
int output_fs_remove_checkpoints(const char *dir, long below, long from)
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
		if (!output_fs_numbered(e->d_name, "checkpoint_", &num))
			continue;
		if (num < 0)
			num = -1 - num;
		if (num >= below && num < from)
			continue;
		char path[OUTPUT_PATH_LEN];
		if (output_fs_path_join(path, sizeof path, dir, e->d_name) || unlink(path) != 0) {
			log_error("%s/%s: cannot remove: %s", dir, e->d_name, strerror(errno));
			rc = -1;
		}
	}
	closedir(d);
	return rc;
}

/* ---- the checkpoint seal ------------------------------------------------------------------ */

#define SEAL_MAGIC "sph-run checkpoint seal 1\n"

uint64_t output_hash(uint64_t h, const void *data, size_t n)
{
	const unsigned char *p = data;
	size_t i = 0;
	for (; i + 8 <= n; i += 8) {
		uint64_t w;
		memcpy(&w, p + i, 8);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
		w = __builtin_bswap64(w); /* the words as little-endian, as the files are */
#endif
		h = (h ^ w) * 1099511628211ull;
	}
	for (; i < n; i++)
		h = (h ^ p[i]) * 1099511628211ull;
	return h;
}

static void seal_text(unsigned char *img, uint64_t size, uint64_t hash)
{
	memset(img, 0, OUTPUT_SEAL_SIZE);
	snprintf((char *)img, OUTPUT_SEAL_SIZE,
		 SEAL_MAGIC "size %" PRIu64 "\nfnv1a64 %016" PRIx64 "\n", size, hash);
}

void output_seal_image(unsigned char *img, size_t size)
{
	seal_text(img, size,
		  output_hash(OUTPUT_HASH_SEED, img + OUTPUT_SEAL_SIZE, size - OUTPUT_SEAL_SIZE));
}

/* Hash of the bytes of `fd` after the seal (and its size); -1 on a read error. */
static int seal_hash_fd(int fd, uint64_t *hash, uint64_t *size)
{
	static const size_t chunk = 1 << 20; /* a multiple of 8: the words stay aligned */
	unsigned char *buf = sph_malloc(chunk, "checkpoint seal");
	uint64_t h = OUTPUT_HASH_SEED, n = OUTPUT_SEAL_SIZE;
	int rc = 0;
	for (;;) {
		const ssize_t got = pread(fd, buf, chunk, (off_t)n);
		if (got < 0 && errno == EINTR)
			continue;
		if (got < 0) {
			rc = -1;
			break;
		}
		if (got == 0)
			break;
		/* a short read in the middle would shift the words: read on to a full chunk */
		size_t have = (size_t)got;
		while (have < chunk) {
			const ssize_t more = pread(fd, buf + have, chunk - have, (off_t)(n + have));
			if (more < 0 && errno == EINTR)
				continue;
			if (more <= 0)
				break;
			have += (size_t)more;
		}
		h = output_hash(h, buf, have);
		n += have;
		if (have < chunk)
			break;
	}
	free(buf);
	*hash = h;
	*size = n;
	return rc;
}

int output_seal_check(const char *path, int required)
{
	const int fd = open(path, O_RDONLY);
	if (fd < 0) {
		log_error("%s: cannot open checkpoint: %s", path, strerror(errno));
		return -1;
	}
	char head[OUTPUT_SEAL_SIZE + 1] = { 0 };
	ssize_t got = pread(fd, head, OUTPUT_SEAL_SIZE, 0);
	uint64_t size = 0, hash = 0, want_size = 0, want_hash = 0;
	int rc = -1;
	const int hdf5_at_0 = got >= 8 && memcmp(head, "\211HDF\r\n\032\n", 8) == 0;
	if (got < (ssize_t)OUTPUT_SEAL_SIZE || strncmp(head, SEAL_MAGIC, strlen(SEAL_MAGIC)) != 0) {
		/* "No seal" is a file that HDF5 starts at byte 0 (a snapshot has no user block).
		 * Any other start is a seal that was damaged: HDF5 would look for its superblock
		 * further on and read the damaged file unchecked. */
		if (!required && hdf5_at_0) {
			rc = 0;
			goto out;
		}
		if (!required)
			log_error(
				"%s: neither an HDF5 file from byte 0 nor a sealed checkpoint: its "
				"seal is damaged, or it is not an sph-run file",
				path);
		else if (hdf5_at_0)
			log_error("%s: no checkpoint seal: an HDF5 file, but not a checkpoint of "
				  "this "
				  "sph-run (format 1 had no seal; this sph-run reads format %d)",
				  path, OUTPUT_CHECKPOINT_FORMAT);
		else
			log_error("%s: not a checkpoint: no sph-run seal, or truncated", path);
		goto out;
	}
	if (sscanf(head + strlen(SEAL_MAGIC), "size %" SCNu64 "\nfnv1a64 %" SCNx64, &want_size,
		   &want_hash) != 2) {
		log_error("%s: the checkpoint seal is damaged", path);
		goto out;
	}
	if (seal_hash_fd(fd, &hash, &size)) {
		log_error("%s: cannot read: %s", path, strerror(errno));
		goto out;
	}
	if (size != want_size) {
		log_error("%s: %" PRIu64 " bytes, the seal says %" PRIu64 ": truncated or damaged",
			  path, size, want_size);
		goto out;
	}
	if (hash != want_hash) {
		log_error("%s: checksum mismatch (the seal's fnv1a64 %016" PRIx64 ", the file's "
			  "%016" PRIx64 "): the file is damaged",
			  path, want_hash, hash);
		goto out;
	}
	rc = 0;
out:
	close(fd);
	return rc;
}

int output_checkpoint_seal(const char *path)
{
	const int fd = open(path, O_RDWR);
	if (fd < 0) {
		log_error("%s: cannot open: %s", path, strerror(errno));
		return -1;
	}
	uint64_t hash = 0, size = 0;
	unsigned char head[OUTPUT_SEAL_SIZE];
	int rc = seal_hash_fd(fd, &hash, &size);
	if (rc == 0) {
		seal_text(head, size, hash);
		rc = pwrite(fd, head, OUTPUT_SEAL_SIZE, 0) == OUTPUT_SEAL_SIZE ? 0 : -1;
	}
	if (rc)
		log_error("%s: cannot reseal: %s", path, strerror(errno));
	close(fd);
	return rc;
}
