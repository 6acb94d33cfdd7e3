/* output.c: the output folder of a run: taking it over (fresh, or resumed from a checkpoint),
 * the resolved config and the diagnostics table. The layout is described in docs/output.md;
 * snapshots and their XDMF index are in output_snapshot.c (read back in output_read.c),
 * checkpoints in output_checkpoint.c, the file system and HDF5 helpers in output_fs.c and
 * output_h5.c (output_internal.h lists what these files share). Files are written under a
 * temporary name, synced and renamed, so a crash never leaves a half-written file under a
 * final name. */
#include "output.h"

#include <dirent.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "log.h"
#include "output_internal.h"
#include "run.h"

/* The columns of diagnostics.csv (docs/output.md): one table for its header and its rows. */
enum diag_type { DIAG_DOUBLE, DIAG_INT64, DIAG_UINT64, DIAG_TEXT };
#define DIAG_COLUMN(name, field, type)                                                             \
	{                                                                                          \
		name, offsetof(struct output_diag_row, field), type                                \
	}
static const struct {
	const char *name;
	size_t offset;
	enum diag_type type;
} diag_columns[] = {
	DIAG_COLUMN("time", time, DIAG_DOUBLE),
	DIAG_COLUMN("step", step, DIAG_INT64),
	DIAG_COLUMN("dt", dt, DIAG_DOUBLE),
	DIAG_COLUMN("dt_limit", dt_limit, DIAG_TEXT),
	DIAG_COLUMN("kinetic_energy", kinetic, DIAG_DOUBLE),
	DIAG_COLUMN("potential_energy", potential, DIAG_DOUBLE),
	DIAG_COLUMN("internal_energy", internal, DIAG_DOUBLE),
	DIAG_COLUMN("total_energy", total, DIAG_DOUBLE),
	DIAG_COLUMN("max_density_error", max_density_error, DIAG_DOUBLE),
	DIAG_COLUMN("max_compression", max_compression, DIAG_DOUBLE),
	DIAG_COLUMN("max_speed", max_speed, DIAG_DOUBLE),
	DIAG_COLUMN("lost", lost, DIAG_UINT64),
};
#define DIAG_N_COLUMNS (sizeof diag_columns / sizeof diag_columns[0])

/* The header line, "time,step,...\n", in `buf`; returns its length. */
static size_t diag_header(char *buf, size_t size)
{
	size_t len = 0;
	for (size_t i = 0; i < DIAG_N_COLUMNS; i++)
		len += (size_t)snprintf(buf + len, size - len, "%s%s", diag_columns[i].name,
					i + 1 < DIAG_N_COLUMNS ? "," : "\n");
	return len;
}

/* Write one row: doubles with %.17g, so that they read back bit for bit. */
static int diag_row(FILE *f, const struct output_diag_row *row)
{
	int rc = 0;
	for (size_t i = 0; i < DIAG_N_COLUMNS && rc >= 0; i++) {
		const char *field = (const char *)row + diag_columns[i].offset;
		const char *sep = i + 1 < DIAG_N_COLUMNS ? "," : "\n";
		switch (diag_columns[i].type) {
		case DIAG_DOUBLE:
			rc = fprintf(f, "%.17g%s", *(const double *)field, sep);
			break;
		case DIAG_INT64:
			rc = fprintf(f, "%" PRId64 "%s", *(const int64_t *)field, sep);
			break;
		case DIAG_UINT64:
			rc = fprintf(f, "%" PRIu64 "%s", *(const uint64_t *)field, sep);
			break;
		case DIAG_TEXT: {
			const char *t = *(const char *const *)field;
			rc = fprintf(f, "%s%s", t ? t : "", sep);
			break;
		}
		}
	}
	return rc < 0 ? -1 : 0;
}

/* ---- init, diagnostics, free --------------------------------------------------------------- */

/* The time of the last complete row of the diagnostics table in `dir` (a row cut short by a
 * kill does not count); -INFINITY when it holds no row or cannot be read. */
static double output_diag_last_time(const char *dir)
{
	char path[OUTPUT_PATH_LEN], buf[8192];
	if (output_fs_path_join(path, sizeof path, dir, OUTPUT_DIAG_NAME))
		return -INFINITY;
	FILE *f = fopen(path, "rb");
	if (!f)
		return -INFINITY;
	size_t got = 0;
	long end = -1;
	if (fseek(f, 0, SEEK_END) == 0 && (end = ftell(f)) >= 0) {
		const long from = end > (long)sizeof buf - 1 ? end - (long)sizeof buf + 1 : 0;
		if (fseek(f, from, SEEK_SET) == 0)
			got = fread(buf, 1, sizeof buf - 1, f);
	}
	fclose(f);
	buf[got] = '\0';
	char *last_nl = strrchr(buf, '\n');
	if (!last_nl)
		return -INFINITY;
	*last_nl = '\0';
	char *nl = strrchr(buf, '\n');
	const char *line = nl ? nl + 1 : buf;
	/* Column 0 is the time (diag_columns); the header's "time" does not convert. */
	char *stop;
	const double t = strtod(line, &stop);
	return stop != line && *stop == ',' ? t : -INFINITY;
}

/* Whether `dir` holds a start of this same run that stopped before its first checkpoint: a
 * kill -9, an out-of-memory kill, a node failure or a second SIGINT, after which a batch queue
 * runs the same command again (issue 21). The same run: config.resolved.yaml is this run's
 * resolved config, byte for byte. Unfinished: no checkpoint, and no diagnostics row at
 * time.end (a finished run always writes one). Starting it over from t = 0 recomputes exactly
 * what the folder holds (results do not depend on threads), so it takes no --overwrite. */
static int output_unfinished_start(const struct run *r, const char *dir, long checkpoints)
{
	if (checkpoints > 0)
		return 0;
	char path[OUTPUT_PATH_LEN];
	if (output_fs_path_join(path, sizeof path, dir, OUTPUT_CONFIG_NAME))
		return 0;
	FILE *f = fopen(path, "rb");
	if (!f)
		return 0;
	const char *yaml = r->resolved_yaml ? r->resolved_yaml : "";
	const size_t n = strlen(yaml);
	char *stored = sph_malloc(n + 1, "stored config");
	const size_t got = fread(stored, 1, n + 1, f);
	fclose(f);
	const int same = got == n && memcmp(stored, yaml, n) == 0;
	free(stored);
	return same && output_diag_last_time(dir) < r->cfg.t_end;
}

int output_init(struct run *r, int overwrite)
{
	const char *dir = r->cfg.output_dir;
	char first[256] = "", path[OUTPUT_PATH_LEN];
	output_h5_quiet();
	memset(&r->out, 0, sizeof r->out);

	struct stat st;
	if (stat(dir, &st) == 0) {
		if (!S_ISDIR(st.st_mode)) {
			log_error("%s: output directory is not a directory", dir);
			return -1;
		}
		long checkpoints;
		long n = output_fs_own_files(dir, 0, first, sizeof first, &checkpoints);
		if (n < 0)
			return -1;
		if (n > 0 && !overwrite) {
			if (!output_unfinished_start(r, dir, checkpoints)) {
				log_error("%s: holds output of an earlier run (%s and %ld more); "
					  "--overwrite replaces it, or choose another output "
					  "directory",
					  dir, first, n - 1);
				return OUTPUT_REFUSED;
			}
			log_warn("%s: holds a start of this same run that stopped before its "
				 "first checkpoint; starting it again from t = 0",
				 dir);
		}
		if (n > 0 && output_fs_own_files(dir, 1, NULL, 0, NULL) < 0)
			return -1;
	} else if (output_fs_mkdir_p(dir)) {
		return -1;
	}

	const char *yaml = r->resolved_yaml ? r->resolved_yaml : "";
	if (output_fs_write_atomic(dir, OUTPUT_CONFIG_NAME, yaml, strlen(yaml)))
		return -1;

	if (output_fs_path_join(path, sizeof path, dir, OUTPUT_DIAG_NAME))
		return -1;
	/* "x": never append to or truncate a table that appeared since the check above. */
	FILE *f = fopen(path, "wx");
	if (!f) {
		log_error("%s: cannot create: %s", path, strerror(errno));
		return -1;
	}
	char header[512];
	diag_header(header, sizeof header);
	if (fputs(header, f) < 0 || fflush(f) != 0) {
		log_error("%s: cannot write: %s", path, strerror(errno));
		fclose(f);
		return -1;
	}
	r->out.diag = f;
	r->out.diag_last_step = -1;
	return 0;
}

int output_diagnostics(struct run *r, const struct output_diag_row *row)
{
	FILE *f = r->out.diag;
	if (!f) {
		log_error("%s/%s: not open", r->cfg.output_dir, OUTPUT_DIAG_NAME);
		return -1;
	}
	r->out.diag_last_step = row->step;
	if (diag_row(f, row) || fflush(f) != 0) {
		log_error("%s/%s: cannot write: %s", r->cfg.output_dir, OUTPUT_DIAG_NAME,
			  strerror(errno));
		return -1;
	}
	return 0;
}

void output_free(struct run *r)
{
	struct output *o = &r->out;
	if (o->diag && fclose(o->diag) != 0)
		log_error("%s/%s: cannot close: %s", r->cfg.output_dir, OUTPUT_DIAG_NAME,
			  strerror(errno));
	free(o->snaps);
	memset(o, 0, sizeof *o);
}

/* ---- resume from a checkpoint ------------------------------------------------------------- */

/* Keep the rows of diagnostics.csv for steps up to `step` (the header too), atomically; the
 * step of the last row kept goes to *last (-1: none). */
static int diagnostics_truncate(const char *dir, int64_t step, int64_t *last)
{
	*last = -1;
	char path[OUTPUT_PATH_LEN];
	if (output_fs_path_join(path, sizeof path, dir, OUTPUT_DIAG_NAME))
		return -1;
	char header[512];
	const size_t header_len = diag_header(header, sizeof header);
	FILE *f = fopen(path, "r");
	if (!f) {
		if (errno == ENOENT)
			return output_fs_write_atomic(dir, OUTPUT_DIAG_NAME, header, header_len);
		log_error("%s: cannot open: %s", path, strerror(errno));
		return -1;
	}
	size_t len = 0, cap = 4096;
	char *keep = sph_malloc(cap, "diagnostics"), line[1024];
	int first = 1;
	while (fgets(line, sizeof line, f)) {
		if (!first) {
			/* time,step,...: keep the rows up to the checkpoint's step (its own row,
			 * if written, holds the checkpoint's state) */
			const char *comma = strchr(line, ',');
			const long long row_step = comma ? strtoll(comma + 1, NULL, 10) : -1;
			if (!comma || row_step > step)
				continue;
			*last = row_step;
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
		len = header_len;
		keep = sph_realloc(keep, len + 1, "diagnostics");
		memcpy(keep, header, len);
	}
	const int rc = output_fs_write_atomic(dir, OUTPUT_DIAG_NAME, keep, len);
	free(keep);
	return rc;
}

int output_resume(struct run *r, int overwrite)
{
	const char *dir = r->cfg.output_dir;
	output_h5_quiet();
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
		if (output_fs_numbered(e->d_name, "checkpoint_", &num) &&
		    num >= r->checkpoint_count)
			newer = num;
		if (output_fs_numbered(e->d_name, "snapshot_", &num) && num >= r->snapshot_count)
			later_snapshots++;
	}
	closedir(d);
	if (newer >= 0 && !overwrite) {
		char name[64];
		output_fs_checkpoint_name(name, sizeof name, (int)newer, "");
		log_error("%s: holds newer checkpoints (%s): restart from the newest (--restart "
			  "latest), or add --overwrite to discard them",
			  dir, name);
		return OUTPUT_REFUSED;
	}
	if (output_fs_remove_checkpoints(dir, 0, r->checkpoint_count))
		return -1;
	/* A snapshot at the checkpoint's own time (the last one of a run that reached time.end:
	 * it is written after the final checkpoint) holds the checkpoint's state: it stays, and
	 * the continued run counts it as written. */
	if (later_snapshots) {
		char name[64], path[OUTPUT_PATH_LEN];
		output_fs_snapshot_name(name, sizeof name, r->snapshot_count, "");
		struct output_header h;
		if (output_fs_path_join(path, sizeof path, dir, name) == 0 &&
		    access(path, F_OK) == 0 && output_snapshot_read(path, &h, NULL, NULL) == 0 &&
		    h.time == r->time && h.step == r->step) {
			r->snapshot_count++;
			r->last_snapshot_time = r->time;
			later_snapshots--;
		}
	}
	/* Snapshots written after the checkpoint are recomputed, bit for bit. */
	d = opendir(dir);
	if (!d) {
		log_error("%s: cannot read output directory: %s", dir, strerror(errno));
		return -1;
	}
	while ((e = readdir(d))) {
		long num;
		if (!output_fs_numbered(e->d_name, "snapshot_", &num) ||
		    (num >= 0 && num < r->snapshot_count))
			continue;
		char path[OUTPUT_PATH_LEN];
		if (output_fs_path_join(path, sizeof path, dir, e->d_name) || unlink(path) != 0) {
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
	if (output_fs_write_atomic(dir, OUTPUT_CONFIG_NAME, yaml, strlen(yaml)) ||
	    diagnostics_truncate(dir, r->step, &r->out.diag_last_step))
		return -1;
	char path[OUTPUT_PATH_LEN];
	if (output_fs_path_join(path, sizeof path, dir, OUTPUT_DIAG_NAME))
		return -1;
	FILE *f = fopen(path, "a");
	if (!f) {
		log_error("%s: cannot open: %s", path, strerror(errno));
		return -1;
	}
	r->out.diag = f;
	return 0;
}
