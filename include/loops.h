/* loops.h: the neighbour traversals.
 *
 * One loop body is written once (src/loops_body.h: loops_gather, in named stages) and
 * instantiated per pass (density, force, continuity rate, fused, wall density, ...), dimension and kernel family
 * (src/loops_<d>d_k<k>.c, one file per dimension and kernel). The optional pair
 * terms (viscosity model, density rate and diffusion, XSPH, shifting or the transport
 * velocity, the no-slip wall velocity of the viscous term) are run-time choices inside them, each a loop of its own over
 * a block of packed pairs, entered by one branch per block. A pass takes its instantiation from a table once (src/loops.c), never per pair.
 * Every particle gathers from its neighbours in a fixed order (cells by index, particles by
 * position in the cell-sorted arrays), so each particle's sums are the same for any thread
 * count or schedule.
 *
 * two_pass: loops_density (rho), loops_pressure (p = EOS(rho)), then loops_force (a).
 * continuity: loops_rate (drho/dt, and its delta-SPH diffusion, at the positions and
 *           velocities the last step reached), then run_forces advances rho over that step,
 *           then loops_pressure and loops_force, as two_pass (docs/physics.md: the rate must
 *           see the new velocities, or density and velocity integrate by forward Euler).
 * fused:    loops_fused: one traversal computes the new density into rho_next and the
 *           acceleration from the density and pressure of the previous step (lagged by one
 *           step, see docs/physics.md), then loops_rotate_density: rho <- rho_next; p is
 *           left at the predicted pressure until loops_pressure is called for output. */
#ifndef SPH_LOOPS_H
#define SPH_LOOPS_H

#include <stdint.h>

struct run;

/* What the force traversal computes besides the acceleration (run_consts.rate, .reg): the
 * density rate of the continuity equation, with or without delta-SPH diffusion; and a
 * regularisation of the particle motion, XSPH, shifting or the transport velocity. A term
 * that is off is not computed (loops_stats.term_lanes counts what ran). */
enum loops_rate { LOOPS_RATE_NONE = 0, LOOPS_RATE_CONTINUITY = 1, LOOPS_RATE_DIFFUSION = 2 };
enum loops_reg {
	LOOPS_REG_NONE = 0,
	LOOPS_REG_XSPH = 1,
	LOOPS_REG_SHIFT = 2,
	LOOPS_REG_TRANSPORT = 3 /* the transport velocity's two sums (loops_term_transport) */
};

/* physics.pressure_form corrected: a particle whose moment matrix M = sum_b V_b (x_b - x_a)
 * (x) grad W_ab has a determinant below this keeps the uncorrected gradient (M is the identity
 * in the bulk of a lattice, det M about 1/2 at a flat free surface and 1/4 in a corner; below
 * 0.1 a particle has few neighbours or they lie nearly on a line, and L = M^-1 would amplify
 * their noise). */
#define LOOPS_CORR_DET_MIN 0.1

/* The pair terms of the traversals, as counted in loops_stats.term_lanes. */
enum loops_term {
	LOOPS_TERM_DENSITY,
	LOOPS_TERM_PRESSURE,
	LOOPS_TERM_MULLER, /* Müller viscosity */
	LOOPS_TERM_MORRIS, /* Morris viscosity */
	LOOPS_TERM_ARTIFICIAL,
	LOOPS_TERM_CONTINUITY,
	LOOPS_TERM_DIFFUSION,
	LOOPS_TERM_XSPH,
	LOOPS_TERM_SHIFTING,
	LOOPS_TERM_TRANSPORT, /* transport velocity: background pressure and extra stress */
	LOOPS_TERM_ADAMI,     /* Adami wall pressure (walls.h) */
	LOOPS_TERM_NOSLIP,    /* Adami no-slip velocity: the wall pass's sum v_f W (walls.h) */
	LOOPS_TERM_NORMALS,   /* Akinci normals (surface.h) */
	LOOPS_TERM_SURFACE,   /* Akinci cohesion and curvature (surface.h) */
	LOOPS_TERM_N
};

/* Counters of what the loops did since the run started (tests and bench read them). */
struct loops_stats {
	uint64_t density_passes, force_passes, fused_passes;
	/* force traversals (two_pass or fused) that computed each optional term */
	uint64_t continuity_passes, diffusion_passes, xsph_passes, shifting_passes,
		transport_passes;
	uint64_t pairs;     /* neighbour pairs within the support, counted once per gather side */
	int last_viscosity; /* viscosity model whose term the last force pass ran (0: none) */
	/* lanes (pairs, and the padding of a particle's last group of four) each pair term ran
	 * over, counted where the term's loop runs: a term that is off stays at 0 */
	uint64_t term_lanes[LOOPS_TERM_N];
	int threads_max; /* the most threads that ran one traversal */

	/* passes of other modules' traversals (0 while the module is off) */
	uint64_t wall_passes;    /* Adami wall-pressure passes (walls.c) */
	uint64_t normal_passes;  /* surface-normal passes (surface.c) */
	uint64_t surface_passes; /* surface-tension force passes (surface.c) */
};

/* Solids (particles.rho_wall): the part of each solid particle's summed density from its
 * solid neighbours, sum_{b solid} m_b W_ab. Static solids never move and every cell sort
 * keeps their order among themselves (a stable sort), so this is summed once (cells NULL:
 * every cell), after the first sort of a run or restart, and gives the same bits each time;
 * loops_density and loops_fused then sum a solid's fluid neighbours only and add it. With
 * moving blocks it is summed again every step in the cells that `cells` marks
 * (motion_mark: fluid near, and a moving particle within reach now or at the last step).
 * Nothing without solids. */
void loops_wall_density(struct run *r, const uint8_t *cells);
void loops_density(struct run *r);
/* The continuity rate P->drho (with its diffusion) of every particle near fluid: a pass of
 * its own (the rate alone, no force), counted as the step's density pass. */
void loops_rate(struct run *r);
/* The accelerations, with every optional term of run_consts but the density rate. */
void loops_force(struct run *r);
void loops_fused(struct run *r);
/* After loops_fused: the density it summed (rho_next) becomes the state rho, the old state
 * rho_prev (the arrays are swapped, nothing is copied). */
void loops_rotate_density(struct run *r);
/* The passes of other modules, over the same traversal layer (their physics and their
 * entry points: walls.h, surface.h): Adami's p and rho of the solids, Akinci's normals and
 * surface-tension accelerations (added to a). */
void loops_adami(struct run *r);
void loops_surface_normals(struct run *r);
void loops_surface_forces(struct run *r);
/* p = EOS(rho) for every active particle. */
void loops_pressure(struct run *r);

#endif
