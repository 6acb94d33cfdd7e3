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
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "log.h"
#include "output_internal.h"
#include "run.h"

static const char diag_header[] = "time,step,dt,dt_limit,kinetic_energy,potential_energy,"
				  "max_density_error,max_speed,lost\n";

/* ---- init, diagnostics, free --------------------------------------------------------------- */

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
		long n = output_fs_own_files(dir, 0, first, sizeof first);
		if (n < 0)
			return -1;
		if (n > 0 && !overwrite) {
			log_error("%s: holds output of an earlier run (%s and %ld more); "
				  "--overwrite replaces it, or choose another output directory",
				  dir, first, n - 1);
			return OUTPUT_REFUSED;
		}
		if (n > 0 && output_fs_own_files(dir, 1, NULL, 0) < 0)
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
	if (fputs(diag_header, f) < 0 || fflush(f) != 0) {
		log_error("%s: cannot write: %s", path, strerror(errno));
		fclose(f);
		return -1;
	}
	r->out.diag = f;
	return 0;
}

int output_diagnostics(struct run *r, const struct output_diag_row *row)
{
	FILE *f = r->out.diag;
	if (!f) {
		log_error("%s/%s: not open", r->cfg.output_dir, OUTPUT_DIAG_NAME);
		return -1;
	}
	if (fprintf(f, "%.17g,%" PRId64 ",%.17g,%s,%.17g,%.17g,%.17g,%.17g,%" PRIu64 "\n",
		    row->time, row->step, row->dt, row->dt_limit ? row->dt_limit : "", row->kinetic,
		    row->potential, row->max_density_error, row->max_speed, row->lost) < 0 ||
	    fflush(f) != 0) {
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

/* Keep the rows of diagnostics.csv for steps before `step` (the header too), atomically. */
static int diagnostics_truncate(const char *dir, int64_t step)
{
	char path[OUTPUT_PATH_LEN];
	if (output_fs_path_join(path, sizeof path, dir, OUTPUT_DIAG_NAME))
		return -1;
	FILE *f = fopen(path, "r");
	if (!f) {
		if (errno == ENOENT)
			return output_fs_write_atomic(dir, OUTPUT_DIAG_NAME, diag_header,
						      strlen(diag_header));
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
	    diagnostics_truncate(dir, r->step))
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
