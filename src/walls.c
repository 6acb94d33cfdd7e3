/* walls.c: the Adami wall-pressure pass (include/walls.h; Adami, Hu & Adams 2012, eqs. 27-28).
 *
 * A traversal over the cells like loops.c's: every solid particle in a cell with fluid near
 * gathers from the fluid particles of the neighbour cells (neighbours.h), in the fixed order
 * of the cell-sorted arrays, and writes only its own p and rho. No reduction, no atomics: the
 * result is the same for any thread count. One instantiation per (dimension, kernel family),
 * each with its own parallel loop so that its flags are constants (as in loops.c). */
#include "walls.h"

#include <math.h>

#include "log.h"
#include "neighbours.h"
#include "run.h"

enum {
	WALLS_3D = 1u << 0,
	WALLS_KERNEL_SHIFT = 8, /* bits 8-9: KERNEL_* */
};
#define WALLS_KERNEL(f) (((f) >> WALLS_KERNEL_SHIFT) & 3u)

/* Solid particle w gathers the sums of eq. 27 from its fluid neighbours. */
static ALWAYS_INLINE void walls_gather(struct run *r, size_t w, const struct neighbours *nr,
				       const unsigned flags)
{
	struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const int kt = (int)WALLS_KERNEL(flags);
	const double *restrict x = P->x[0], *restrict y = P->x[1];
	const double *restrict z = (flags & WALLS_3D) ? P->x[2] : P->x[0];
	const double *restrict rho = P->rho, *restrict pr = P->p;
	const uint8_t *restrict kind = P->kind;
	const double h2 = K->h2;
	double sw = 0.0, spw = 0.0, srw[3] = { 0.0, 0.0, 0.0 };

	for (int k = 0; k < nr->n; k++) {
		/* The range's shift moves particle w instead of each f (neighbours.h). */
		const double xw = x[w] - nr->shift[k][0], yw = y[w] - nr->shift[k][1];
		const double zw = (flags & WALLS_3D) ? z[w] - nr->shift[k][2] : 0.0;
		for (size_t f = nr->lo[k]; f < nr->hi[k]; f++) {
			if (kind[f] != PARTICLES_FLUID)
				continue;
			const double dx = xw - x[f], dy = yw - y[f];
			const double dz = (flags & WALLS_3D) ? zw - z[f] : 0.0;
			const double r2 = dx * dx + dy * dy + dz * dz;
			if (r2 >= h2)
				continue;
			const double rr = kernel_w_needs_r(kt) ? sqrt(r2) : 0.0;
			const double W = kernel_w_r(K, kt, r2, rr);
			const double rw = rho[f] * W;
			sw += W;
			spw += pr[f] * W;
			srw[0] += rw * dx;
			srw[1] += rw * dy;
			if (flags & WALLS_3D)
				srw[2] += rw * dz;
		}
	}
	const double p =
		walls_adami_pressure(&r->k.eos, r->k.g, (flags & WALLS_3D) ? 3 : 2, sw, spw, srw);
	P->p[w] = p;
	P->rho[w] = sw > 0.0 ? eos_density(&r->k.eos, p) : r->cfg.rest_density;
}

static ALWAYS_INLINE void walls_cell(struct run *r, size_t ci, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
	const uint8_t *kind = r->parts.kind;
	if (a0 == a1)
		return;
	if (!c->fluid_near[ci]) {
		/* no fluid within reach of this cell: the value of an empty sum */
		for (size_t a = a0; a < a1; a++) {
			if (kind[a] == PARTICLES_FLUID)
				continue;
			r->parts.p[a] = r->k.eos.p_background;
			r->parts.rho[a] = r->cfg.rest_density;
		}
		return;
	}
	struct neighbours nr;
	neighbours_of_cell_index(c, ci, (flags & WALLS_3D) != 0, &nr);
	for (size_t a = a0; a < a1; a++)
		if (kind[a] != PARTICLES_FLUID)
			walls_gather(r, a, &nr, flags);
}

/* The instantiations, one per (dimension, kernel), each with its own parallel loop. */
/* clang-format off */
#define WALLS_DEF(d, k)                                                                            \
	static void walls_pressure_##d##_##k(struct run *r)                                        \
	{                                                                                          \
		const size_t nc = r->cells.n_cells;                                                \
		const int par = r->parts.n_active > r->par_min_items / 8;                         \
		_Pragma("omp parallel for schedule(dynamic, 8) if (par)")                         \
		for (size_t ci = 0; ci < nc; ci++)                                                 \
			walls_cell(r, ci, ((d) == 3 ? WALLS_3D : 0u) |                             \
					      ((unsigned)(k) << WALLS_KERNEL_SHIFT));              \
	}
#define WALLS_DEF_K(d) WALLS_DEF(d, 0) WALLS_DEF(d, 1) WALLS_DEF(d, 2) WALLS_DEF(d, 3)
WALLS_DEF_K(2)
WALLS_DEF_K(3)

typedef void (*walls_fn)(struct run *r);
static const walls_fn walls_table[2][4] = {
	{ walls_pressure_2_0, walls_pressure_2_1, walls_pressure_2_2, walls_pressure_2_3 },
	{ walls_pressure_3_0, walls_pressure_3_1, walls_pressure_3_2, walls_pressure_3_3 },
};
/* clang-format on */

void walls_pressure(struct run *r)
{
	walls_table[r->cfg.dimension == 3][r->k.kern.type](r);
	r->stats.wall_passes++;
}
