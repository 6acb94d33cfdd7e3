/* loops.h: the neighbour traversals.
 *
 * One loop body is written once (src/loops_body.h: loops_gather) and instantiated per
 * combination of what a traversal computes (density, forces), the dimension, the kernel
 * family, the viscosity model, the density rate and the motion correction
 * (src/loops_<d>d_k<k>.c, one file per dimension and kernel); the instantiation is taken from
 * a table once per pass (src/loops.c), never per pair. Every particle gathers from its
 * neighbours in a fixed order (cells by index, particles by position in the cell-sorted
 * arrays), so each particle's sums are the same for any thread count or schedule.
 *
 * two_pass: loops_density (rho, then p = EOS(rho)), then loops_force (a).
 * continuity: loops_pressure (p = EOS(rho)), then loops_force, which also computes the
 *           density rate drho/dt (and its delta-SPH diffusion); run_integrate advances rho.
 * fused:    loops_fused: one traversal computes the new density into rho_next and the
 *           acceleration from the density and pressure of the previous step (lagged by one
 *           step, see docs/physics.md), then rho <- rho_next; p is left at the
 *           predicted pressure until loops_pressure is called for output. */
#ifndef SPH_LOOPS_H
#define SPH_LOOPS_H

#include <stdint.h>

struct run;

/* What the force traversal computes besides the acceleration (run_consts.rate, .reg): the
 * density rate of the continuity equation, with or without delta-SPH diffusion; and a
 * regularisation of the particle motion, XSPH or shifting. Each value is an instantiation
 * of its own (nothing of a term that is off is computed). */
enum loops_rate { LOOPS_RATE_NONE = 0, LOOPS_RATE_CONTINUITY = 1, LOOPS_RATE_DIFFUSION = 2 };
enum loops_reg { LOOPS_REG_NONE = 0, LOOPS_REG_XSPH = 1, LOOPS_REG_SHIFT = 2 };

/* Counters of what the loops did since the run started (tests and bench read them). */
struct loops_stats {
	uint64_t density_passes, force_passes, fused_passes;
	/* force traversals (two_pass or fused) that computed each optional term */
	uint64_t continuity_passes, diffusion_passes, xsph_passes, shifting_passes;
	uint64_t pairs;     /* neighbour pairs within the support, counted once per gather side */
	int last_viscosity; /* viscosity model of the last force instantiation (0: none) */

	/* passes of other modules' traversals (0 while the module is off) */
	uint64_t wall_passes;    /* Adami wall-pressure passes (walls.c) */
	uint64_t normal_passes;  /* surface-normal passes (surface.c) */
	uint64_t surface_passes; /* surface-tension force passes (surface.c) */
};

/* Solids (particles.rho_wall): the part of each solid particle's summed density from its
 * solid neighbours, sum_{b solid} m_b W_ab. Solids never move and every cell sort keeps
 * their order among themselves (a stable sort), so this is summed once, after the first
 * sort of a run or restart, and gives the same bits each time; loops_density and
 * loops_fused then sum a solid's fluid neighbours only and add it. Nothing without solids. */
void loops_wall_density(struct run *r);
void loops_density(struct run *r);
void loops_force(struct run *r);
void loops_fused(struct run *r);
/* p = EOS(rho) for every active particle. */
void loops_pressure(struct run *r);

#endif
