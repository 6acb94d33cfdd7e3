/* output.h: what a run leaves in its output folder.
 *
 *   config.resolved.yaml  the resolved config (every key, defaults filled in)
 *   snapshot_NNNN.h5      particle snapshots, GADGET/SWIFT-like HDF5 (docs/output.md)
 *   snapshots.xmf         XDMF time series over the snapshots, for ParaView
 *   diagnostics.csv       one row of global diagnostics per diagnostics interval
 *   gauges.csv            one row of the gauges (output.gauges) per gauges interval
 *
 * The datasets of a snapshot come from particles_fields[] (every PARTICLES_OUTPUT field), so
 * a field added to the table is written, read back and listed in the XDMF file without a
 * change here. Every function returns 0 on success; on failure it logs a message naming the
 * file and the cause and returns -1 (the caller exits with SPH_EXIT_IO). */
#ifndef SPH_OUTPUT_H
#define SPH_OUTPUT_H

#include <stdint.h>
#include <stdio.h>

#include "particles.h"

struct run;

/* Particle types of a snapshot: the HDF5 groups /PartType0 and /PartType1. */
#define OUTPUT_N_TYPES 2

/* What snapshots.xmf needs to know about one snapshot. */
struct output_snap_info {
	double time;
	uint64_t npart[OUTPUT_N_TYPES];
};

/* The CSV tables of an output folder: diagnostics.csv always, gauges.csv when the config has
 * output.gauges. Both start with the columns time and step. */
enum output_table { OUTPUT_DIAG, OUTPUT_GAUGES, OUTPUT_TABLES };

/* Output state of a run (struct run member `out`). Zeroed, it is a valid "not open" state. */
struct output {
	FILE *table[OUTPUT_TABLES];     /* open for writing (NULL: not open, or no gauges) */
	struct output_snap_info *snaps; /* snapshots 0 .. n_snaps-1, for snapshots.xmf */
	int n_snaps, cap_snaps;
	unsigned modules; /* PARTICLES_MOD_* of the run: which module fields the snapshots hold */
	/* step of the last row in each table (-1: none), so that a continued run does not repeat
	 * the row of its checkpoint's step */
	int64_t last_step[OUTPUT_TABLES];
	/* the snapshots this process wrote: their bytes and the seconds from the temporary file's
	 * creation to its rename (fsync included), for the log line and --report */
	uint64_t snap_bytes;
	double snap_s, snap_mbps_min; /* MB/s = 1e6 bytes/s, the slowest snapshot's */
	int snap_written;
};

/* One row of diagnostics.csv; its columns, in order, are output.c's diag_columns[]. */
struct output_diag_row {
	double time; /* s */
	int64_t step;
	double dt;                /* s: the step that led here (0 before the first) */
	const char *dt_limit;     /* the criterion that limited dt ("cfl", ...), or NULL */
	double kinetic;           /* J (per metre in 2D) */
	double potential;         /* J: of the body force, along non-periodic axes */
	double internal;          /* J: the equation of state's elastic energy */
	double total;             /* J: kinetic + potential + internal */
	double max_density_error; /* max |rho/rho0 - 1| over fluid */
	double max_compression;   /* max (rho/rho0 - 1, 0) over fluid */
	double max_speed;         /* m/s */
	uint64_t lost;            /* fluid particles lost from the domain so far */
};

/* /Header of a snapshot, as written and read back. */
struct output_header {
	double time;     /* s */
	double timestep; /* s, the dt of the last step taken */
	int64_t step;
	int dim;
	double box_min[3], box_max[3];  /* m, the domain */
	uint64_t npart[OUTPUT_N_TYPES]; /* fluid, solid */
	uint64_t lost;
};

/* Create r->cfg.output_dir (and its parents) if needed. If it already holds files of an
 * earlier run (snapshot_*.h5[.tmp], snapshots.xmf, diagnostics.csv, config.resolved.yaml),
 * refuse and write nothing (return OUTPUT_REFUSED: a usage error, not an I/O failure),
 * unless `overwrite`: then remove those files, and only those. Write config.resolved.yaml
 * from r->resolved_yaml, open diagnostics.csv (and gauges.csv) and write the header. */
#define OUTPUT_REFUSED (-2)
int output_init(struct run *r, int overwrite);

/* Write snapshot_NNNN.h5 with NNNN = r->snapshot_count (atomically: a .tmp file, fsync,
 * rename; an existing snapshot is never replaced), increment r->snapshot_count and rewrite
 * snapshots.xmf. Only active particles are written, fluid to /PartType0, solid to
 * /PartType1, each in memory order. */
int output_snapshot(struct run *r);
/* The mean write rate of the snapshots this process wrote, MB/s (0 before the first). */
static inline double output_snapshot_mbps(const struct output *o)
{
	return o->snap_s > 0.0 ? (double)o->snap_bytes / 1e6 / o->snap_s : 0.0;
}

/* Append one row to diagnostics.csv and flush it. */
int output_diagnostics(struct run *r, const struct output_diag_row *row);

/* Append one row to gauges.csv (time, step, then values[i] for each gauge of r->cfg, in
 * config order) and flush it. */
int output_gauges(struct run *r, const double *values);

/* Memory that writing a snapshot or a checkpoint holds besides the run's own, whatever the
 * particle count: the files are streamed to disk (the writer's two batches of chunks, and
 * 2 MiB for the checkpoint seal's 1 MiB read buffer and HDF5's metadata). */
size_t output_write_memory(void);

/* Recompute the seal of checkpoint `path` (its first bytes: size and checksum of the rest,
 * docs/output.md) from what the file now holds: for tests and tools that edit a checkpoint
 * with HDF5 on purpose. Returns 0, or -1 with a message. */
int output_checkpoint_seal(const char *path);

/* Close the tables and release the state. Safe on a zeroed or already freed struct. */
void output_free(struct run *r);

/* Read a snapshot back: the header into `h`; if `p` is not NULL, every PARTICLES_OUTPUT field
 * into `p` (particles_init'ed here with h->dim and all particles, fluid first then solid,
 * kind set from the group, n_active = n; fields that snapshots do not hold are zero); if
 * `config_yaml` is not NULL, the /Config text (the caller frees it). On failure nothing is
 * left allocated. */
int output_snapshot_read(const char *path, struct output_header *h, struct particles *p,
			 char **config_yaml);

/* ---- checkpoints (docs/output.md, docs/batch.md) ---- */

/* Write checkpoint_NNNN.h5, NNNN = r->checkpoint_count: a snapshot plus /Checkpoint with every
 * PARTICLES_CHECKPOINT field of all particles in memory order and the run_state_fields[]
 * table, written under a .tmp name, marked complete last, synced and renamed. Then remove
 * all but the newest cfg.checkpoint_keep. On failure the earlier checkpoints are intact. */
int output_checkpoint(struct run *r);

/* The resolved config text a checkpoint holds, after checking that `path` is a complete
 * checkpoint of our format and that the text matches its fingerprint. */
int output_checkpoint_config(const char *path, char **config_yaml);

/* Read the state of checkpoint `path` into `r` (r->cfg set, r->parts empty). */
int output_checkpoint_read(const char *path, struct run *r);

/* The newest valid checkpoint in `dir`, into `path`. */
int output_checkpoint_latest(const char *dir, char *path, size_t size);

/* Take over the output folder of a restarted run: refuse (OUTPUT_REFUSED) when it holds
 * checkpoints newer than r's unless `overwrite`; remove those and the snapshots written after
 * the checkpoint (they are recomputed identically); keep only the diagnostics rows of
 * earlier steps and append to them. */
int output_resume(struct run *r, int overwrite);

#endif
