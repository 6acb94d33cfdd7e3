/* neighbours.h: the neighbour ranges of a cell, shared by every traversal (loops.c and the
 * passes of other modules). A cell's neighbours are index ranges of the cell-sorted particle
 * arrays, each with the shift that brings its particles next to the cell (non-zero only across
 * a periodic seam). Header-only and always inlined: each traversal is instantiated with its
 * flags as constants. A traversal applies a range's shift to its own particle a (x_a - shift)
 * instead of to each neighbour, so the pair loop is the same with or without a seam. */
#ifndef SPH_NEIGHBOURS_H
#define SPH_NEIGHBOURS_H

#include <stddef.h>
#include <stdint.h>
#if (defined(__AVX512F__) && defined(__AVX512VL__)) || defined(__AVX2__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "cells.h"

#define ALWAYS_INLINE inline __attribute__((always_inline))

/* Neighbour ranges of one cell. Without periodic axes each row of up to three adjacent cells
 * is one contiguous range; across a periodic seam along x a row is two (9 rows in 3D). */
enum { NEIGHBOURS_MAX = 18 };
struct neighbours {
	int n;
	size_t lo[NEIGHBOURS_MAX], hi[NEIGHBOURS_MAX];
	double shift[NEIGHBOURS_MAX][3];
};

/* Cell coordinate `i + d` on an axis of `n` cells: the wrapped coordinate and the shift to
 * apply to its particles' positions, or -1 outside a non-periodic axis. */
static ALWAYS_INLINE int neighbours_wrap(int i, int d, int n, int periodic, double len,
					 double *shift)
{
	int j = i + d;
	*shift = 0.0;
	if (j >= 0 && j < n)
		return j;
	if (!periodic)
		return -1;
	*shift = j < 0 ? -len : len;
	return j < 0 ? j + n : j - n;
}

static ALWAYS_INLINE void neighbours_of_cell(const struct cells *c, int ix, int iy, int iz,
					     int dim3, struct neighbours *nr)
{
	nr->n = 0;
	const int nz = dim3 ? 1 : 0;
	for (int dz = -nz; dz <= nz; dz++) {
		double sz = 0.0;
		const int z =
			dim3 ? neighbours_wrap(iz, dz, c->n[2], c->periodic & 4, c->length[2], &sz)
			     : 0;
		if (z < 0)
			continue;
		for (int dy = -1; dy <= 1; dy++) {
			double sy;
			const int y = neighbours_wrap(iy, dy, c->n[1], c->periodic & 2,
						      c->length[1], &sy);
			if (y < 0)
				continue;
			const size_t row =
				((size_t)z * (size_t)c->n[1] + (size_t)y) * (size_t)c->n[0];
			/* x: one contiguous run of cells, plus the wrapped cell of a periodic seam */
			int x0 = ix > 0 ? ix - 1 : 0, x1 = ix + 1 < c->n[0] ? ix + 1 : c->n[0] - 1;
			for (int piece = 0; piece < 2; piece++) {
				double sx = 0.0;
				int a = x0, b = x1;
				if (piece == 1) {
					if (!(c->periodic & 1))
						break;
					if (ix - 1 < 0)
						a = b = neighbours_wrap(ix, -1, c->n[0], 1,
									c->length[0], &sx);
					else if (ix + 1 >= c->n[0])
						a = b = neighbours_wrap(ix, 1, c->n[0], 1,
									c->length[0], &sx);
					else
						break;
				}
				const int k = nr->n++;
				nr->lo[k] = c->start[row + (size_t)a];
				nr->hi[k] = c->start[row + (size_t)b + 1];
				nr->shift[k][0] = sx;
				nr->shift[k][1] = sy;
				nr->shift[k][2] = sz;
			}
		}
	}
}

/* The test of a block of candidates (stage 2 of a gather, loops_body.h; the Verlet list
 * build): the offsets j < n with r2s[j] < h2 (and NaN, as a plain test would
 * keep it), in rising order, into in[]; returns their number. With AVX-512 (make ARCH=native
 * on such a CPU) eight at a time by a compress, with AVX2 or SSE2 (any x86-64) four at a
 * time by a table; otherwise one per step without a branch. Either way the same offsets
 * (make test-arch). The table and AVX-512 ways may write up to 8 entries past the packed ones. */
static ALWAYS_INLINE int neighbours_pack(const double *r2s, int n, double h2, int *in)
{
	int nb = 0, j = 0;
#if defined(__AVX512F__) && defined(__AVX512VL__)
	const __m512d hv = _mm512_set1_pd(h2);
	const __m256i step = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
	for (; j + 8 <= n; j += 8) {
		const __mmask8 m = _mm512_cmp_pd_mask(_mm512_loadu_pd(r2s + j), hv, _CMP_NGE_UQ);
		const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(j), step);
		_mm256_storeu_si256((__m256i *)(void *)(in + nb),
				    _mm256_maskz_compress_epi32(m, idx));
		nb += __builtin_popcount((unsigned)m);
	}
#elif defined(__AVX2__) || defined(__SSE2__)
	/* four at a time: the compare's 4-bit mask picks the packed offsets from a table */
	static const int32_t lut[16][4] = {
		{ 0, 0, 0, 0 }, { 0, 0, 0, 0 }, { 1, 0, 0, 0 }, { 0, 1, 0, 0 },
		{ 2, 0, 0, 0 }, { 0, 2, 0, 0 }, { 1, 2, 0, 0 }, { 0, 1, 2, 0 },
		{ 3, 0, 0, 0 }, { 0, 3, 0, 0 }, { 1, 3, 0, 0 }, { 0, 1, 3, 0 },
		{ 2, 3, 0, 0 }, { 0, 2, 3, 0 }, { 1, 2, 3, 0 }, { 0, 1, 2, 3 },
	};
#if defined(__AVX2__)
	const __m256d hv = _mm256_set1_pd(h2);
#else
	/* the count of a 4-bit mask (x86-64 without POPCNT) */
	static const uint8_t ones[16] = { 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4 };
	const __m128d hv = _mm_set1_pd(h2);
#endif
	for (; j + 4 <= n; j += 4) {
#if defined(__AVX2__)
		const int m = _mm256_movemask_pd(
			_mm256_cmp_pd(_mm256_loadu_pd(r2s + j), hv, _CMP_NGE_UQ));
#else
		/* not >=: NaN is kept, as in the scalar test */
		const int m = _mm_movemask_pd(_mm_cmpnge_pd(_mm_loadu_pd(r2s + j), hv)) |
			      _mm_movemask_pd(_mm_cmpnge_pd(_mm_loadu_pd(r2s + j + 2), hv)) << 2;
#endif
		const __m128i idx = _mm_add_epi32(
			_mm_set1_epi32(j), _mm_loadu_si128((const __m128i *)(const void *)lut[m]));
		_mm_storeu_si128((__m128i *)(void *)(in + nb), idx);
#if defined(__AVX2__)
		nb += __builtin_popcount((unsigned)m);
#else
		nb += ones[m];
#endif
	}
#endif
	for (; j < n; j++) {
		in[nb] = j;
		nb += !(r2s[j] >= h2);
	}
	return nb;
}

/* The cell coordinates of cell index ci. */
static ALWAYS_INLINE void neighbours_cell_xyz(const struct cells *c, size_t ci, int *ix, int *iy,
					      int *iz)
{
	*ix = (int)(ci % (size_t)c->n[0]);
	*iy = (int)((ci / (size_t)c->n[0]) % (size_t)c->n[1]);
	*iz = (int)(ci / ((size_t)c->n[0] * (size_t)c->n[1]));
}

/* Whether cell ci's neighbour ranges cross a periodic seam (it lies at either end of a
 * periodic axis): only then has a range a non-zero shift. */
static ALWAYS_INLINE int neighbours_seam(const struct cells *c, size_t ci)
{
	if (!c->periodic)
		return 0;
	int i[3];
	neighbours_cell_xyz(c, ci, &i[0], &i[1], &i[2]);
	int seam = 0;
	for (int d = 0; d < 3; d++)
		seam |= ((c->periodic >> d) & 1) && (i[d] == 0 || i[d] == c->n[d] - 1);
	return seam;
}

/* A range's shift as a code in [0, NEIGHBOURS_SHIFTS): the sign of each component (-1, 0, 1)
 * in base 3, and back (each component -length, 0 or length: the very values neighbours_wrap
 * gives). */
enum { NEIGHBOURS_SHIFTS = 27 };
static ALWAYS_INLINE uint32_t neighbours_shift_code(const double shift[3])
{
	uint32_t code = 0;
	for (int d = 2; d >= 0; d--)
		code = 3u * code + (uint32_t)((shift[d] > 0.0) - (shift[d] < 0.0) + 1);
	return code;
}
static ALWAYS_INLINE void neighbours_code_shift(const struct cells *c, uint32_t code,
						double shift[3])
{
	for (int d = 0; d < 3; d++, code /= 3u) {
		const uint32_t s = code % 3u;
		shift[d] = s == 1u ? 0.0 : s == 2u ? c->length[d] : -c->length[d];
	}
}

/* neighbours_of_cell for the cell of index ci. */
static ALWAYS_INLINE void neighbours_of_cell_index(const struct cells *c, size_t ci, int d3,
						   struct neighbours *nr)
{
	int ix, iy, iz;
	neighbours_cell_xyz(c, ci, &ix, &iy, &iz);
	neighbours_of_cell(c, ix, iy, iz, d3, nr);
}

#endif
