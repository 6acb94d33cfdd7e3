/* output_fs.c: the file system side of an output folder: paths and file names, mkdir -p,
 * files written under a temporary name, synced and renamed (so a crash never leaves a
 * half-written file under a final name), and the files in a folder that sph-run wrote. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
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
	static const char *const fixed[] = { OUTPUT_DIAG_NAME, OUTPUT_CONFIG_NAME,
					     OUTPUT_XMF_NAME };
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
 * `first`. Returns the count, or -1 on error. */
long output_fs_own_files(const char *dir, int remove, char *first, size_t first_size)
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
