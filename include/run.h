/* run.h: the one object that owns a simulation. No globals: every module takes the run (or
 * the part of it it needs) as an argument. */
#ifndef SPH_RUN_H
#define SPH_RUN_H

#include <stdint.h>

#include "cells.h"
#include "config.h"
#include "particles.h"

/* Which dt criterion limited the last adaptive step. */
enum run_dt_limit { RUN_DT_FIXED, RUN_DT_CFL, RUN_DT_FORCE, RUN_DT_VISCOUS, RUN_DT_MAX,
		    RUN_DT_OUTPUT };

/* Constants derived once from the config, used by the loops. */
struct run_consts {
	double h;            /* kernel support radius, m */
	double mass;         /* particle mass, kg */
	double sound_speed;  /* c0 used by the EOS and the CFL limit, m/s */
	double eos_b;        /* Tait B = rho0 c0^2 / gamma, Pa */
};

struct run_diag {
	double kinetic;   /* J (per metre in 2D) */
	double potential; /* J, relative to the domain minimum along gravity */
	double max_density_error; /* max |rho/rho0 - 1| over fluid */
	double max_speed; /* m/s */
	double max_accel; /* m/s^2 */
};

struct run {
	struct config cfg;
	struct run_consts k;
	struct particles parts;
	struct cells cells;

	int threads;

	/* time state */
	int64_t step;
	double time;
	double dt;       /* the step about to be / last taken */
	double dt_prev;
	enum run_dt_limit dt_limit;

	/* output state */
	int snapshot_count;     /* snapshots written so far (next file number) */
	double next_snapshot;   /* simulated time of the next snapshot */
	double next_diagnostics;
	uint64_t lost_total;    /* fluid particles lost from the domain so far */
	char *resolved_yaml;    /* config_resolved_yaml(&cfg), written into every HDF5 file */
};

#endif
