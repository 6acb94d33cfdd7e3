/* surface.c: the Akinci surface-tension passes (include/surface.h; Akinci, Akinci & Teschner
 * 2013, eqs. 1-6).
 *
 * Two traversals over the cells like loops.c's (neighbours.h): the normals, then the force,
 * which needs every neighbour's normal. Each fluid particle gathers from its fluid neighbours
 * in the fixed order of the cell-sorted arrays and writes only its own values: the result is
 * the same for any thread count. One instantiation per (pass, dimension, kernel family), each
 * with its own parallel loop so that its flags are constants (as in loops.c). */
#include "surface.h"

#include <math.h>

#include "log.h"
#include "neighbours.h"
#include "run.h"

enum {
	SURFACE_NORMALS = 1u << 0, /* the normal pass, else the force pass */
	SURFACE_3D = 1u << 1,
	SURFACE_KERNEL_SHIFT = 8, /* bits 8-9: KERNEL_* */
};
#define SURFACE_KERNEL(f) (((f) >> SURFACE_KERNEL_SHIFT) & 3u)

/* Fluid particle a gathers its normal (eq. 4) or its surface-tension acceleration (eqs. 1-5)
 * from its fluid neighbours. */
static ALWAYS_INLINE void surface_gather(struct run *r, size_t a, const struct neighbours *nr,
					 const unsigned flags)
{
	struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const int kt = (int)SURFACE_KERNEL(flags);
	const int d3 = (flags & SURFACE_3D) != 0;
	const double *restrict x = P->x[0], *restrict y = P->x[1];
	const double *restrict z = d3 ? P->x[2] : P->x[0];
	const double *restrict nx = P->n_surf[0], *restrict ny = P->n_surf[1];
	const double *restrict nz = d3 ? P->n_surf[2] : P->n_surf[0];
	const double *restrict rho = P->rho, *restrict m = P->m;
	const uint8_t *restrict kind = P->kind;
	const double h = K->h, h2 = K->h2;
	const double gamma = r->cfg.surface_tension_coefficient;
	const double two_rho0 = 2.0 * r->cfg.rest_density;
	const double cc = surface_cohesion_norm(d3 ? 3 : 2, h);
	const int normals = (flags & SURFACE_NORMALS) != 0;
	const double nxa = normals ? 0.0 : nx[a], nya = normals ? 0.0 : ny[a];
	const double nza = normals || !d3 ? 0.0 : nz[a];
	const double rhoa = rho[a];
	double sx = 0.0, sy = 0.0, sz = 0.0;

	for (int k = 0; k < nr->n; k++) {
		/* The range's shift moves particle a instead of each b (neighbours.h). */
		const double xa = x[a] - nr->shift[k][0], ya = y[a] - nr->shift[k][1];
		const double za = d3 ? z[a] - nr->shift[k][2] : 0.0;
		for (size_t b = nr->lo[k]; b < nr->hi[k]; b++) {
			if (kind[b] != PARTICLES_FLUID)
				continue;
			const double dx = xa - x[b], dy = ya - y[b];
			const double dz = d3 ? za - z[b] : 0.0;
			const double r2 = dx * dx + dy * dy + dz * dz;
			/* r = 0: the particle itself, or a coincident one, has no direction. */
			if (r2 >= h2 || r2 == 0.0)
				continue;
			const double rr = sqrt(r2);
			if (normals) {
				/* eq. 4: (m_b / rho_b) grad_a W_ab, grad_a W_ab = F x_ab */
				const double s = m[b] / rho[b] * kernel_f(K, kt, rr);
				sx += s * dx;
				sy += s * dy;
				sz += s * dz;
				continue;
			}
			/* eqs. 1, 3, 5 over m_a */
			const double kab = two_rho0 / (rhoa + rho[b]);
			const double coh = -gamma * kab * m[b] * surface_cohesion(cc, h, rr) / rr;
			const double cur = -gamma * kab;
			sx += coh * dx + cur * (nxa - nx[b]);
			sy += coh * dy + cur * (nya - ny[b]);
			if (d3)
				sz += coh * dz + cur * (nza - nz[b]);
		}
	}
	if (normals) {
		P->n_surf[0][a] = h * sx;
		P->n_surf[1][a] = h * sy;
		if (d3)
			P->n_surf[2][a] = h * sz;
	} else {
		P->a[0][a] += sx;
		P->a[1][a] += sy;
		if (d3)
			P->a[2][a] += sz;
	}
}

static ALWAYS_INLINE void surface_cell(struct run *r, size_t ci, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
	const uint8_t *kind = r->parts.kind;
	if (a0 == a1)
		return;
	struct neighbours nr;
	neighbours_of_cell_index(c, ci, (flags & SURFACE_3D) != 0, &nr);
	for (size_t a = a0; a < a1; a++) {
		if (kind[a] == PARTICLES_FLUID)
			surface_gather(r, a, &nr, flags);
		else if (flags & SURFACE_NORMALS)
			for (int d = 0; d < ((flags & SURFACE_3D) ? 3 : 2); d++)
				r->parts.n_surf[d][a] = 0.0;
	}
}

/* The instantiations, one per (pass, dimension, kernel), each with its own parallel loop. */
/* clang-format off */
#define SURFACE_FLAGS_normals SURFACE_NORMALS
#define SURFACE_FLAGS_forces 0u
#define SURFACE_DEF(mode, d, k)                                                                    \
	static void surface_##mode##_##d##_##k(struct run *r)                                      \
	{                                                                                          \
		const size_t nc = r->cells.n_cells;                                                \
		const int par = r->parts.n_active > r->par_min_items / 8;                         \
		_Pragma("omp parallel for schedule(dynamic, 8) if (par)")                         \
		for (size_t ci = 0; ci < nc; ci++)                                                 \
			surface_cell(r, ci, SURFACE_FLAGS_##mode | ((d) == 3 ? SURFACE_3D : 0u) |  \
						    ((unsigned)(k) << SURFACE_KERNEL_SHIFT));      \
	}
#define SURFACE_DEF_K(mode, d)                                                                     \
	SURFACE_DEF(mode, d, 0) SURFACE_DEF(mode, d, 1) SURFACE_DEF(mode, d, 2)                    \
		SURFACE_DEF(mode, d, 3)
SURFACE_DEF_K(normals, 2)
SURFACE_DEF_K(normals, 3)
SURFACE_DEF_K(forces, 2)
SURFACE_DEF_K(forces, 3)

typedef void (*surface_fn)(struct run *r);
#define SURFACE_ROW(mode, d)                                                                       \
	{ surface_##mode##_##d##_0, surface_##mode##_##d##_1, surface_##mode##_##d##_2,            \
	  surface_##mode##_##d##_3 }
static const surface_fn surface_normals_table[2][4] = { SURFACE_ROW(normals, 2),
							SURFACE_ROW(normals, 3) };
static const surface_fn surface_forces_table[2][4] = { SURFACE_ROW(forces, 2),
						       SURFACE_ROW(forces, 3) };
/* clang-format on */

void surface_normals(struct run *r)
{
	surface_normals_table[r->cfg.dimension == 3][r->k.kern.type](r);
	r->stats.normal_passes++;
}

void surface_forces(struct run *r)
{
	surface_forces_table[r->cfg.dimension == 3][r->k.kern.type](r);
	r->stats.surface_passes++;
}
