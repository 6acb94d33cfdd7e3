/* verlet.h: Verlet neighbour lists with a skin (solver.verlet_skin), reused over steps.
 *
 * At a build every particle that needs neighbours (fluid, and solid where fluid is near)
 * gets the list of particles within h + skin of it, in rising index order, found through
 * cells of side >= h + skin (a solid's: fluid only with summation density, loops_cell).
 * The cells, the cell sort and the lists are then kept until some fluid particle has moved
 * more than VERLET_TRIGGER * skin from where it was at the build (or may have left the
 * domain): while no particle moves more than skin / 2, every pair within h is in the lists,
 * and the same cells still hold every pair within h in adjacent cells for the other modules'
 * traversals (walls.c, surface.c). The loops test r < h over a list as they test it over
 * cell ranges, and visit the pairs in rising index order either way, so a step gives the
 * same sums from a list as from the cells of the same sort.
 *
 * What a build saw is the positions at the build, x_build (a checkpointed field): a restart
 * rebuilds the cells and lists from them and continues bitwise as if it had never stopped
 * (tests/test_checkpoint.c).
 *
 * Periodic axes: the particles of a cell at a periodic seam (neighbours_seam) see some
 * candidates across the seam, through a range's shift, so their lists are cut into segments
 * of one shift each, in the order of the cell's ranges: entry 0 holds the number of segments,
 * the next ones each segment's shift code and length (verlet_seg_word), then the segments'
 * entries one after the other. The loops read such a list as they read the cell's ranges,
 * particle a's position shifted per segment, so the sums are again those of the kept cells'
 * traversal; a list elsewhere needs no shift and has no header. A particle that crosses a
 * periodic face is not wrapped while the lists are kept (the shifts of its pairs would change):
 * it stays within VERLET_TRIGGER * skin outside the face, continuous with its neighbours,
 * and the next build wraps it (run.c); a snapshot writes it wrapped (output_snapshot.c). */
#ifndef SPH_VERLET_H
#define SPH_VERLET_H

#include <stddef.h>
#include <stdint.h>

struct run;

/* Rebuild once a fluid particle has moved this fraction of the skin: below 1/2, the bound
 * that keeps every pair within h in the lists, by a margin for rounding. */
#define VERLET_TRIGGER 0.45

/* A build thread's copy of one cell's candidates (verlet.c), room for scratch_cap of them. */
struct verlet_scratch {
	double *x, *y, *z, *r2;
	double *solid; /* 0 for a fluid candidate, inf for a solid one */
	uint32_t *idx;
	int *in;
};

/* A seam list's segment word: the shift code (neighbours_shift_code) above the length. */
#define VERLET_SEG_LEN_BITS 27
#define VERLET_SEG_LEN_MAX ((1u << VERLET_SEG_LEN_BITS) - 1u)
static inline uint32_t verlet_seg_word(uint32_t code, uint32_t len)
{
	return code << VERLET_SEG_LEN_BITS | len;
}
static inline uint32_t verlet_seg_code(uint32_t word)
{
	return word >> VERLET_SEG_LEN_BITS;
}
static inline uint32_t verlet_seg_len(uint32_t word)
{
	return word & VERLET_SEG_LEN_MAX;
}

/* Candidates one pack call takes at most (its counts are int). */
#define VERLET_PACK_MAX (1 << 20)

struct verlet {
	int on;        /* solver.verlet_skin > 0 */
	int built;     /* the lists match the particle order and x_build */
	double skin;   /* m: the lists hold the pairs within h + skin */
	size_t *start; /* per particle: its list is list[start[a] .. start[a] + len[a]) */
	uint32_t *len;
	uint32_t *list;  /* the lists, in one region per thread of the build (verlet.c) */
	size_t cap;      /* particles start[] and len[] can hold */
	size_t list_cap; /* entries list[] can hold */
	uint64_t builds; /* lists built since this process took the run over */
	size_t entries;  /* entries of the current lists */
	struct verlet_scratch *scratch; /* one per build thread */
	int n_scratch;
	size_t scratch_cap;
};

/* Set up (nothing allocated until the first build); skin in m, 0: off. */
void verlet_init(struct verlet *v, double skin);
void verlet_free(struct verlet *v);

/* Whether the particles must be sorted and the lists built anew before the next traversal:
 * a fluid particle moved more than VERLET_TRIGGER * skin from its x_build (or its position
 * is not a number), or one is outside the domain (it may be lost: cells_build decides). A
 * function of x and x_build alone, so a restart decides as the run it continues. */
int verlet_moved(const struct run *r);

/* Build the lists from r->cells and the positions at the build (parts.x_build), which the
 * cells must have been built from. */
void verlet_build(struct run *r);

#endif
