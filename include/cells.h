/* cells.h: the linked-cell neighbour structure.
 *
 * The domain box is split into cells of side >= the kernel support h, so every neighbour of
 * a particle lies in its own cell or one of the 3^dim - 1 adjacent ones. Particles are
 * counting-sorted by cell (stable), so a cell is a contiguous index range
 * [start[c], start[c+1]) and neighbours are near in memory. */
#ifndef SPH_CELLS_H
#define SPH_CELLS_H

#include <stddef.h>
#include <stdint.h>

struct particles;

struct cells {
	int dim;
	int n[3];         /* cells per axis (1 on unused axes) */
	double origin[3]; /* domain minimum corner, m */
	double size[3];   /* cell side per axis, m (>= h) */
	double inv_size[3];
	int periodic;     /* bit d: axis d is periodic (at least 3 cells long) */
	double length[3]; /* domain extent per axis, m (the shift across a periodic seam) */
	size_t n_cells;
	size_t *start;       /* n_cells + 2 entries: cell c holds [start[c], start[c+1]); the
	                       extra bin n_cells holds particles outside the domain (lost) */
	uint8_t *fluid_near; /* per cell: 1 when it or an adjacent cell holds a fluid particle;
	                        solid particles elsewhere need no density this step */
	size_t *cell_of;     /* per particle (before sorting): its bin */
	size_t *perm;        /* the sorting permutation */
	size_t cap;          /* particles the per-particle arrays can hold */
};

/* Set up the grid for the domain [lo, hi], support radius h and periodic axes (bit mask). */
void cells_init(struct cells *c, int dim, const double lo[3], const double hi[3], double h,
		int periodic);
void cells_free(struct cells *c);

/* near[ci] = 1 where cell ci or a cell within one of it (the cells a gather in ci visits)
 * has has[] set; 0 elsewhere (both n_cells long). */
void cells_mark_near(const struct cells *c, const uint8_t *has, uint8_t *near);

/* Bin every particle, reorder the particle arrays by bin (stable counting sort) and set
 * p->n_active to the number of particles inside the domain. Returns the number of fluid
 * particles found outside the domain that were still active before this call (newly lost). */
size_t cells_build(struct cells *c, struct particles *p);
/* The same, binning by the positions `pos` instead of p->x (the Verlet lists rebuild the
 * cells of their build positions after a restart: verlet.h). */
size_t cells_build_at(struct cells *c, struct particles *p, double *const pos[3]);

#endif
