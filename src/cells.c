/* cells.c: linked cells and the counting sort of particles by cell. */
#include "cells.h"

#include <math.h>
#include <string.h>

#include "log.h"
#include "particles.h"

void cells_init(struct cells *c, int dim, const double lo[3], const double hi[3], double h,
		int periodic)
{
	memset(c, 0, sizeof *c);
	c->dim = dim;
	c->periodic = periodic & ((1 << dim) - 1);
	c->n_cells = 1;
	for (int d = 0; d < 3; d++) {
		if (d < dim) {
			const double ext = hi[d] - lo[d];
			int n = (int)floor(ext / h);
			if (n < 1)
				n = 1;
			c->n[d] = n;
			c->origin[d] = lo[d];
			c->size[d] = ext / n; /* >= h by construction */
			c->inv_size[d] = n / ext;
			c->length[d] = ext;
			SPH_ASSERT(!(c->periodic & (1 << d)) || n >= 3);
		} else {
			c->n[d] = 1;
			c->origin[d] = 0.0;
			c->size[d] = 1.0;
			c->inv_size[d] = 0.0;
		}
		c->n_cells *= (size_t)c->n[d];
	}
	c->start = sph_calloc(c->n_cells + 2, sizeof *c->start, "cell starts");
	c->fluid_near = sph_calloc(c->n_cells, 1, "cell fluid flags");
}

void cells_free(struct cells *c)
{
	free(c->start);
	free(c->fluid_near);
	free(c->cell_of);
	free(c->perm);
	memset(c, 0, sizeof *c);
}

/* Bin of a position: its cell, or n_cells when outside the domain. */
static size_t cells_bin(const struct cells *c, double *const pos[3], size_t i)
{
	size_t idx = 0, stride = 1;
	for (int d = 0; d < c->dim; d++) {
		const double s = (pos[d][i] - c->origin[d]) * c->inv_size[d];
		/* NaN fails both comparisons and is treated as outside. */
		if (!(s >= 0.0 && s < (double)c->n[d]))
			return c->n_cells;
		size_t k = (size_t)s;
		idx += k * stride;
		stride *= (size_t)c->n[d];
	}
	return idx;
}

/* Cell coordinate i on an axis of n cells, wrapped when periodic; -1 when outside. */
static int cells_wrap(int i, int n, int periodic)
{
	if (i >= 0 && i < n)
		return i;
	return periodic ? (i + n) % n : -1;
}

/* Cell ci and every cell within one of it (periodic axes wrapped) marked 1 in out. */
static void cells_mark_around(const struct cells *c, size_t ci, uint8_t *out)
{
	const int nx = c->n[0], ny = c->n[1], nz = c->n[2];
	const int ix = (int)(ci % (size_t)nx), iy = (int)((ci / (size_t)nx) % (size_t)ny);
	const int iz = (int)(ci / ((size_t)nx * (size_t)ny));
	for (int dz = -1; dz <= 1; dz++) {
		const int z = cells_wrap(iz + dz, nz, c->periodic & 4);
		for (int dy = -1; dy <= 1 && z >= 0; dy++) {
			const int y = cells_wrap(iy + dy, ny, c->periodic & 2);
			for (int dx = -1; dx <= 1 && y >= 0; dx++) {
				const int x = cells_wrap(ix + dx, nx, c->periodic & 1);
				if (x >= 0)
					out[((size_t)z * (size_t)ny + (size_t)y) * (size_t)nx +
					    (size_t)x] = 1;
			}
		}
	}
}

void cells_mark_near(const struct cells *c, const uint8_t *has, uint8_t *near)
{
	memset(near, 0, c->n_cells);
	for (size_t ci = 0; ci < c->n_cells; ci++)
		if (has[ci])
			cells_mark_around(c, ci, near);
}

/* fluid_near: every cell within one cell of a cell holding fluid. */
static void cells_mark_fluid(struct cells *c, const struct particles *p)
{
	memset(c->fluid_near, 0, c->n_cells);
	for (size_t ci = 0; ci < c->n_cells; ci++) {
		int fluid = 0;
		for (size_t i = c->start[ci]; i < c->start[ci + 1] && !fluid; i++)
			fluid = p->kind[i] == PARTICLES_FLUID;
		if (fluid)
			cells_mark_around(c, ci, c->fluid_near);
	}
}

size_t cells_build(struct cells *c, struct particles *p)
{
	return cells_build_at(c, p, p->x);
}

size_t cells_build_at(struct cells *c, struct particles *p, double *const pos[3])
{
	const size_t n = p->n, nb = c->n_cells + 1;
	if (c->cap < n) {
		free(c->cell_of);
		free(c->perm);
		c->cell_of = sph_malloc(n * sizeof *c->cell_of, "cell index");
		c->perm = sph_malloc(n * sizeof *c->perm, "cell permutation");
		c->cap = n;
	}

	size_t newly_lost = 0;
#pragma omp parallel for schedule(static) reduction(+ : newly_lost) if (n > SPH_OMP_MIN_ITEMS)
	for (size_t i = 0; i < n; i++) {
		/* Once lost, always lost: lost particles are frozen outside the domain. */
		size_t b = i < p->n_active ? cells_bin(c, pos, i) : c->n_cells;
		if (b == c->n_cells && i < p->n_active && p->kind[i] == PARTICLES_FLUID)
			newly_lost++;
		c->cell_of[i] = b;
	}

	/* Stable counting sort: serial, O(n + cells), and identical for any thread count. */
	memset(c->start, 0, (nb + 1) * sizeof *c->start);
	for (size_t i = 0; i < n; i++)
		c->start[c->cell_of[i] + 1]++;
	for (size_t b = 0; b < nb; b++)
		c->start[b + 1] += c->start[b];
	for (size_t i = 0; i < n; i++)
		c->perm[c->start[c->cell_of[i]]++] = i;
	/* The scatter advanced start[b] to the end of bin b; shift back. */
	for (size_t b = nb; b > 0; b--)
		c->start[b] = c->start[b - 1];
	c->start[0] = 0;

	particles_permute(p, c->perm);
	p->n_active = c->start[c->n_cells];
	cells_mark_fluid(c, p);
	return newly_lost;
}
