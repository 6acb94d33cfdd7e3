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

static const char *const table_names[OUTPUT_TABLES] = {
	[OUTPUT_DIAG] = OUTPUT_DIAG_NAME,
	[OUTPUT_GAUGES] = OUTPUT_GAUGES_NAME,
};

/* Room for the longest header: the diagnostics' columns, or time, step and every gauge name. */
#define TABLE_HEADER_MAX (512 + CONFIG_MAX_GAUGES * CONFIG_NAME_LEN)

/* Whether the run writes table t. */
static int table_used(const struct config *cfg, enum output_table t)
{
	return t == OUTPUT_DIAG || cfg->n_gauges > 0;
}

/* The header line of table t, "time,step,...\n", in `buf` (TABLE_HEADER_MAX bytes); returns
 * its length. */
static size_t table_header(const struct config *cfg, enum output_table t, char *buf)
{
	const size_t size = TABLE_HEADER_MAX;
	size_t len = 0;
	if (t == OUTPUT_DIAG) {
		for (size_t i = 0; i < DIAG_N_COLUMNS; i++)
			len += (size_t)snprintf(buf + len, size - len, "%s%s", diag_columns[i].name,
						i + 1 < DIAG_N_COLUMNS ? "," : "\n");
		return len;
	}
	len = (size_t)snprintf(buf, size, "time,step");
	for (int i = 0; i < cfg->n_gauges; i++)
		len += (size_t)snprintf(buf + len, size - len, ",%s", cfg->gauges[i].name);
	len += (size_t)snprintf(buf + len, size - len, "\n");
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

	/* "x": never append to or truncate a table that appeared since the check above. */
	char *header = sph_malloc(TABLE_HEADER_MAX, "table header");
	for (int t = 0; t < OUTPUT_TABLES; t++) {
		r->out.last_step[t] = -1;
		if (!table_used(&r->cfg, t))
			continue;
		if (output_fs_path_join(path, sizeof path, dir, table_names[t])) {
			free(header);
			return -1;
		}
		FILE *f = fopen(path, "wx");
		if (!f) {
			log_error("%s: cannot create: %s", path, strerror(errno));
			free(header);
			return -1;
		}
		r->out.table[t] = f;
		const size_t len = table_header(&r->cfg, t, header);
		if (fwrite(header, 1, len, f) != len || fflush(f) != 0) {
			log_error("%s: cannot write: %s", path, strerror(errno));
			free(header);
			return -1;
		}
	}
	free(header);
	return 0;
}

/* A row of r->step was written to table t (rc_row: whether that failed): flush it. */
static int table_append(struct run *r, enum output_table t, int rc_row)
{
	FILE *f = r->out.table[t];
	r->out.last_step[t] = r->step;
	if (rc_row || fflush(f) != 0) {
		log_error("%s/%s: cannot write: %s", r->cfg.output_dir, table_names[t],
			  strerror(errno));
		return -1;
	}
	return 0;
}

static int table_is_open(const struct run *r, enum output_table t)
{
	if (r->out.table[t])
		return 1;
	log_error("%s/%s: not open", r->cfg.output_dir, table_names[t]);
	return 0;
}

int output_diagnostics(struct run *r, const struct output_diag_row *row)
{
	if (!table_is_open(r, OUTPUT_DIAG))
		return -1;
	return table_append(r, OUTPUT_DIAG, diag_row(r->out.table[OUTPUT_DIAG], row));
}

int output_gauges(struct run *r, const double *values)
{
	if (!table_is_open(r, OUTPUT_GAUGES))
		return -1;
	FILE *f = r->out.table[OUTPUT_GAUGES];
	int rc = fprintf(f, "%.17g,%" PRId64, r->time, r->step) < 0;
	for (int i = 0; i < r->cfg.n_gauges && !rc; i++)
		rc = fprintf(f, ",%.17g", values[i]) < 0;
	rc = rc || fputc('\n', f) == EOF;
	return table_append(r, OUTPUT_GAUGES, rc);
}

void output_free(struct run *r)
{
	struct output *o = &r->out;
	for (int t = 0; t < OUTPUT_TABLES; t++)
		if (o->table[t] && fclose(o->table[t]) != 0)
			log_error("%s/%s: cannot close: %s", r->cfg.output_dir, table_names[t],
				  strerror(errno));
	free(o->snaps);
	memset(o, 0, sizeof *o);
}

/* ---- resume from a checkpoint ------------------------------------------------------------- */

/* Keep the rows of table t for steps up to `step` (the header too), atomically; the step of
 * the last row kept goes to *last (-1: none). A table that is missing gets its header. */
static int table_truncate(const struct config *cfg, enum output_table t, int64_t step,
			  int64_t *last)
{
	const char *dir = cfg->output_dir, *name = table_names[t];
	*last = -1;
	char path[OUTPUT_PATH_LEN];
	if (output_fs_path_join(path, sizeof path, dir, name))
		return -1;
	char *header = sph_malloc(TABLE_HEADER_MAX, "table header");
	const size_t header_len = table_header(cfg, t, header);
	FILE *f = fopen(path, "r");
	if (!f) {
		int rc = -1;
		if (errno == ENOENT)
			rc = output_fs_write_atomic(dir, name, header, header_len);
		else
			log_error("%s: cannot open: %s", path, strerror(errno));
		free(header);
		return rc;
	}
	size_t len = 0, cap = 4096, line_cap = 0;
	char *keep = sph_malloc(cap, "table rows"), *line = NULL;
	ssize_t l;
	int first = 1;
	while ((l = getline(&line, &line_cap, f)) > 0) {
		if (line[l - 1] != '\n')
			break; /* a row cut short (a kill or a full disk mid-write) */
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
		if (len + (size_t)l + 1 > cap) {
			cap = 2 * (len + (size_t)l + 1);
			keep = sph_realloc(keep, cap, "table rows");
		}
		memcpy(keep + len, line, (size_t)l);
		len += (size_t)l;
	}
	free(line);
	fclose(f);
	if (first) { /* empty file */
		len = header_len;
		keep = sph_realloc(keep, len + 1, "table rows");
		memcpy(keep, header, len);
	}
	free(header);
	const int rc = output_fs_write_atomic(dir, name, keep, len);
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
	if (output_fs_write_atomic(dir, OUTPUT_CONFIG_NAME, yaml, strlen(yaml)))
		return -1;
	for (int t = 0; t < OUTPUT_TABLES; t++) {
		r->out.last_step[t] = -1;
		if (!table_used(&r->cfg, t))
			continue;
		char path[OUTPUT_PATH_LEN];
		if (table_truncate(&r->cfg, t, r->step, &r->out.last_step[t]) ||
		    output_fs_path_join(path, sizeof path, dir, table_names[t]))
			return -1;
		FILE *f = fopen(path, "a");
		if (!f) {
			log_error("%s: cannot open: %s", path, strerror(errno));
			return -1;
		}
		r->out.table[t] = f;
	}
	return 0;
}
