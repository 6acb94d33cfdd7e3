/* loops_body.h: the one body of the density and force traversals over the linked cells, and
 * the macros that instantiate it (loops_<d>d_k<k>.c, one file per dimension and kernel;
 * dispatched by loops.c).
 *
 * For kernel W (physics.kernel, include/kernel.h) with grad_a W_ab = F(r) x_ab:
 *   density    rho_a = sum_b m_b W(r_ab)                       (Müller et al. 2003, eq. 3)
 *   pressure   a_a  -= sum_b m_b (p_a + p_b) / (2 rho_a rho_b) grad W_ab        (eq. 10)
 *              (physics.pressure_form: symmetric drops the 1/2, see docs/physics.md)
 *              corrected:  a_a -= L_a sum_b m_b (p_b - p_a) / (rho_a rho_b) grad W_ab,
 *                          L_a = (sum_b V_b (x_b - x_a) (x) grad W_ab)^-1 (Bonet & Lok 1999,
 *                          eqs. 24-27): the gradient of a linear field exactly; the
 *                          Laplacian viscosity then times 2 dim / sum_b V_b lap W_ab r^2
 *                          (its second moment; Fatehi & Manzari 2011, trace form)
 *   viscosity  muller:     a_a += mu / rho_a sum_b m_b (v_b - v_a) / rho_b lap W(r_ab) (eq. 14)
 *              morris:     the same with lap W = -2 F r^2 / (r^2 + 0.01 hs^2)
 *                          (Morris, Fox & Zhu 1997, eq. 8, equal viscosities)
 *              artificial: a_a -= sum_b m_b Pi_ab grad W_ab, for v_ab . x_ab < 0:
 *                          Pi_ab = (-alpha c0 mu_ab + beta mu_ab^2) / rho_ab,
 *                          mu_ab = hs v_ab . x_ab / (r^2 + 0.01 hs^2)  (Monaghan 1992, eq. 4.2)
 *   external   a_a  += g + body force
 *   continuity drho_a/dt = sum_b m_b v_ab . grad W_ab, plus with diffusion (delta-SPH)
 *              -2 delta hs c0 sum_b V_b (rho_b - rho_a + hfac g . x_ab) F, fluid b only
 *              (Molteni & Colagrossi 2009; hfac = rho0 / c0^2: Fourtakas et al. 2019)
 *   XSPH       dv_a = eps sum_b 2 m_b / (rho_a + rho_b) (v_b - v_a) W_ab, fluid b only
 *   shifting   grad C_a = sum_b V_b grad W_ab, 0 where sum_b V_b W_ab < threshold; with
 *              repulsion R each pair times 1 + R (W_ab / W(dx))^4 (Sun et al. 2017)
 *   transport  v~_a - v_a from -(p_b / m_a) sum_b (V_a^2 + V_b^2) grad W_ab, and
 *   velocity   a_a += 1 / m_a sum_b (V_a^2 + V_b^2) (A_a + A_b) / 2 . grad W_ab with
 *              A = rho v (x) (v~ - v) (Adami, Hu & Adams 2013, eqs. 8, 13)
 * and the passes of two other modules, whose physics lives in their headers:
 *   Adami walls   p_w from sum_f W, sum_f p_f W, sum_f rho_f x_wf W (walls.h, eq. 27);
 *                 with no-slip v_w = 2 v_wall - sum_f v_f W / sum_f W (walls.h, eqs. 22-23),
 *                 which the force pass's viscous term reads for solid b in place of v_b
 *   surface       n_a = h sum_b V_b grad W_ab; cohesion and curvature (surface.h, eqs. 1-5)
 * with hs = h/2 the smoothing length and rho_ab the mean density. Every pair term but the
 * corrected pressure's is antisymmetric in a and b, so linear momentum is conserved
 * (tests/test_loops.c). */
#ifndef SPH_LOOPS_BODY_H
#define SPH_LOOPS_BODY_H

#include "loops.h"

#include <math.h>
#include <string.h>

#include <omp.h>

#include "log.h"
#include "neighbours.h"
#include "run.h"
#include "surface.h"
#include "walls.h"

/* What an instantiation is specialised on at compile time: the pass, the dimension and the
 * kernel (the optional pair terms are run-time values: struct loops_opts below). */
enum {
	LOOP_DENSITY = 1u << 0, /* accumulate density */
	LOOP_FORCE = 1u << 1,   /* pressure force, viscosity, external forces */
	LOOP_ADAMI = 1u << 2,   /* Adami wall pressure (walls.h): solids from fluid neighbours */
	LOOP_3D = 1u << 3,
	LOOP_INTO_NEXT = 1u << 4, /* density goes to rho_next (fused) instead of rho */
	/* a solid particle's density from its two parts (particles.h, rho_wall): */
	LOOP_FLUID_B = 1u << 5,  /* the fluid neighbours only, and rho_wall added */
	LOOP_SOLID_B = 1u << 6,  /* the solid neighbours only, into rho_wall */
	LOOP_LIST = 1u << 7,     /* neighbours from Verlet lists (verlet.h), not the cells */
	LOOP_NORMALS = 1u << 10, /* Akinci normals (surface.h) */
	LOOP_SURFACE = 1u << 11, /* Akinci cohesion and curvature (surface.h) */
	LOOP_KERNEL_SHIFT = 8,   /* bits 8-9: KERNEL_* */
};
#define LOOP_KERNEL(f) (((f) >> LOOP_KERNEL_SHIFT) & 3u)
/* the kernel's bits hold every kernel family */
_Static_assert(KERNEL_N <= 4, "LOOP_KERNEL has two bits");

/* Candidates tested together (from one or more neighbour ranges) before the pair terms run. */
enum { LOOPS_BLOCK = 256 };

/* The pair terms run LOOPS_LANES pairs at a time in a GCC vector type of that many doubles:
 * lane l of a block's group k takes the block's pair LOOPS_LANES k + l, each lane sums its
 * own pairs in order, and the lanes are added as (l0 + l1) + (l2 + l3) at the end. The
 * lanes are four in every build (SSE2 splits each vector into two halves, AVX2 and AVX-512
 * take one register), so every build does the same operations in the same order and gives
 * the same bits (make test-arch), for any thread count. */
enum { LOOPS_LANES = 4 };
/* Without AVX a 32-byte vector is passed in memory, which GCC warns changes the ABI: these
 * helpers are always inlined, so no call passes one. */
#pragma GCC diagnostic ignored "-Wpsabi"
typedef double loops_v __attribute__((vector_size(LOOPS_LANES * sizeof(double))));
typedef long long loops_mask __attribute__((vector_size(LOOPS_LANES * sizeof(double))));

static ALWAYS_INLINE loops_v loops_splat(double c)
{
	return (loops_v){ c, c, c, c };
}
static ALWAYS_INLINE loops_v loops_load(const double *p)
{
	loops_v v;
	memcpy(&v, p, sizeof v);
	return v;
}
/* a[ib[l]] in lane l */
static ALWAYS_INLINE loops_v loops_gather4(const double *restrict a, const size_t *ib)
{
	return (loops_v){ a[ib[0]], a[ib[1]], a[ib[2]], a[ib[3]] };
}
static ALWAYS_INLINE loops_v loops_pick(const double *a, const int *is)
{
	return (loops_v){ a[is[0]], a[is[1]], a[is[2]], a[is[3]] };
}
/* 1 where particle ib[l] is fluid, else 0 */
static ALWAYS_INLINE loops_v loops_fluid4(const uint8_t *restrict kind, const size_t *ib)
{
	return (loops_v){ kind[ib[0]] == PARTICLES_FLUID, kind[ib[1]] == PARTICLES_FLUID,
			  kind[ib[2]] == PARTICLES_FLUID, kind[ib[3]] == PARTICLES_FLUID };
}
/* v where the comparison m holds, +0 elsewhere; the lanes' sum in their fixed order. Macros,
 * not functions: a function taking a 32-byte vector makes GCC note an ABI change without AVX. */
#define loops_and(v, m) ((loops_v)((loops_mask)(v) & (m)))
#define loops_hsum(v) (((v)[0] + (v)[1]) + ((v)[2] + (v)[3]))

/* Whether neighbour b of kind kb takes part: all, or (LOOP_FLUID_B, LOOP_SOLID_B) one kind;
 * the others are moved outside the support (r^2 = inf), so the pack drops them. */
static ALWAYS_INLINE int loops_kind_ok(const unsigned flags, const uint8_t kb)
{
	if (flags & LOOP_FLUID_B)
		return kb == PARTICLES_FLUID;
	if (flags & LOOP_SOLID_B)
		return kb != PARTICLES_FLUID;
	return 1;
}

/* The optional pair terms of one gather, chosen at run time (run_consts: visc, rate, reg,
 * noslip): each is a loop of its own over a block's packed pairs, entered by one branch per
 * block, so a term that is off costs one predicted branch per block and nothing per pair.
 * noslip: in the Adami pass, the sum of the fluid velocities (loops_term_noslip); in the
 * force pass, the viscous term reads parts.v_noslip instead of parts.v (a copy of the main
 * loop of its own, loops_terms_main's `vw`: as a pointer chosen per gather the force pass
 * with no-slip off ran 0.6 % more instructions, callgrind). */
struct loops_opts {
	unsigned visc, rate, reg, noslip;
	const uint8_t *cells; /* the wall density pass: only the cells marked here (NULL: all) */
	unsigned corr;        /* the force pass: the corrected pressure gradient */
};

/* three vectors: x_a - x_b, a position or velocity in every lane, or a vector's sums */
struct loops_v3 {
	loops_v x, y, z;
};

/* The sums of one gather, one per lane (added in a fixed order at the end), and the lanes
 * each term ran over (loops_stats.term_lanes: what actually ran, for the tests). Each term's
 * loop takes its sums into locals for the block and back (the struct is too large for the
 * compiler to keep in registers as a whole: as fields of it the sums were loaded and stored
 * on every group of lanes). */
struct loops_acc {
	loops_v rho;
	struct loops_v3 press, visc; /* visc: Laplacian or artificial, never both */
	loops_v drho, diff;          /* continuity, diffusion */
	struct loops_v3 rg;          /* XSPH or shifting; in the Adami pass, no-slip: sum v_f W */
	loops_v shep;                /* shifting: the Shepard sum */
	loops_v sw, spw;             /* Adami: sum W, sum p_f W */
	struct loops_v3 srw; /* Adami: sum rho_f x_wf W; in the force pass, sum V_b grad W_ab of
				the corrected form's surface test (no Adami sum runs there) */
	struct loops_v3 srf; /* surface: the normal's sum, or the acceleration; in the force pass,
				the transport velocity's extra stress (no surface term runs there) */
	uint64_t n_adami, n_noslip, n_normals, n_surface;
	uint64_t n_density, n_pressure, n_lap, n_artificial, n_continuity, n_diffusion, n_xsph,
		n_shifting, n_transport;
};

/* One block of packed pairs. Offset j of segment s of the candidates is particle
 * seg_b[s] + j - seg_j[s]; seg_x.. hold particle a's position shifted for that segment's
 * range (its periodic image), with LOOPS_LANES slots past the segments for the pairs carried
 * from one block to the next. Stage 3a fills the r-only terms of each packed pair, stage 3b
 * its particle (pb) and segment (psg). */
enum { LOOPS_SEGS = NEIGHBOURS_MAX + 2 };
struct loops_block {
	/* 64-byte aligned, as local arrays are: the vectorised loops then need no peeling */
	_Alignas(64) double r2s[LOOPS_BLOCK];
	_Alignas(64) int in[LOOPS_BLOCK + 8]; /* neighbours_pack may write 8 past the packed */
	_Alignas(64) double pk2[LOOPS_BLOCK + LOOPS_LANES];
	_Alignas(64) double pw[LOOPS_BLOCK + LOOPS_LANES];
	_Alignas(64) double pF[LOOPS_BLOCK + LOOPS_LANES];
	_Alignas(64) double plap[LOOPS_BLOCK + LOOPS_LANES];
	_Alignas(64) double pr[LOOPS_BLOCK + LOOPS_LANES]; /* surface: r */
	_Alignas(64) double pc[LOOPS_BLOCK + LOOPS_LANES]; /* surface: Akinci's C(r) */
	_Alignas(64) size_t pb[LOOPS_BLOCK + LOOPS_LANES];
	_Alignas(64) int psg[LOOPS_BLOCK + LOOPS_LANES];
	int seg_j[LOOPS_SEGS];
	size_t seg_b[LOOPS_SEGS];
	double seg_x[LOOPS_SEGS + LOOPS_LANES], seg_y[LOOPS_SEGS + LOOPS_LANES],
		seg_z[LOOPS_SEGS + LOOPS_LANES];
};

/* The particle arrays a gather reads, taken once per gather. */
struct loops_arrays {
	const double *restrict x, *restrict y, *restrict z;
	const double *restrict vx, *restrict vy, *restrict vz;
	const double *restrict rho, *restrict inv_rho, *restrict p, *restrict m;
	const uint8_t *restrict kind;
};

/* ---- stage 1: candidates and their r^2 (a loop the compiler vectorises, one store per
 * candidate); the ones of the wrong kind at r^2 = inf ---- */

/* r2s[j] for the n listed candidates bl[j], seen from (xa, ya, za). */
static ALWAYS_INLINE void loops_r2_listed(double *restrict r2s, const struct loops_arrays *A,
					  const uint32_t *restrict bl, int n, double xa, double ya,
					  double za, const unsigned flags)
{
	const int d3 = (flags & LOOP_3D) != 0;
	const double *restrict x = A->x, *restrict y = A->y, *restrict z = A->z;
#pragma omp simd
	for (int j = 0; j < n; j++) {
		const size_t b = bl[j];
		const double cx = xa - x[b], cy = ya - y[b];
		const double cz = d3 ? za - z[b] : 0.0;
		const double d2 = cx * cx + cy * cy + cz * cz;
		r2s[j] = loops_kind_ok(flags, A->kind[b]) ? d2 : INFINITY;
	}
}

/* The next at most LOOPS_BLOCK entries of particle a's Verlet list (verlet.h) from entry *k0:
 * one segment without a shift. Returns the number of candidates. */
static ALWAYS_INLINE int loops_stage_list(struct loops_block *B, const struct loops_arrays *A,
					  size_t a, const uint32_t *bl, size_t nl, size_t *k0,
					  const unsigned flags)
{
	const int d3 = (flags & LOOP_3D) != 0;
	const int n = nl - *k0 < LOOPS_BLOCK ? (int)(nl - *k0) : LOOPS_BLOCK;
	const double *restrict x = A->x, *restrict y = A->y, *restrict z = A->z;
	const double xa = x[a], ya = y[a], za = d3 ? z[a] : 0.0;
	bl += *k0;
	*k0 += (size_t)n;
	B->seg_j[0] = 0;
	B->seg_j[1] = n;
	B->seg_b[0] = 0;
	B->seg_x[0] = xa;
	B->seg_y[0] = ya;
	B->seg_z[0] = za;
	loops_r2_listed(B->r2s, A, bl, n, xa, ya, za, flags);
	return n;
}

/* The next at most LOOPS_BLOCK entries of a seam list (verlet.h) from entry *k0 of its
 * segment *kp, which ends at entry *kendp: a block segment for each list segment, particle a
 * moved by the segment's shift as for the range it came from (loops_stage_cells). Returns
 * the number of candidates. */
static ALWAYS_INLINE int loops_stage_seam(struct loops_block *B, const struct loops_arrays *A,
					  const struct cells *c, size_t a, const uint32_t *lst,
					  int *kp, size_t *k0p, size_t *kendp, const unsigned flags)
{
	const int d3 = (flags & LOOP_3D) != 0;
	const int ng = (int)lst[0];
	const uint32_t *const ent = lst + 1 + ng;
	int n = 0, ns = 0, k = *kp;
	size_t k0 = *k0p, kend = *kendp;
	while (k < ng && n < LOOPS_BLOCK) {
		double sh[3];
		neighbours_code_shift(c, verlet_seg_code(lst[1 + k]), sh);
		const double xa = A->x[a] - sh[0], ya = A->y[a] - sh[1];
		const double za = d3 ? A->z[a] - sh[2] : 0.0;
		const size_t room = (size_t)(LOOPS_BLOCK - n);
		const int len = (int)(kend - k0 < room ? kend - k0 : room);
		B->seg_j[ns] = n;
		B->seg_b[ns] = 0;
		B->seg_x[ns] = xa;
		B->seg_y[ns] = ya;
		B->seg_z[ns] = za;
		ns++;
		loops_r2_listed(B->r2s + n, A, ent + k0, len, xa, ya, za, flags);
		n += len;
		k0 += (size_t)len;
		if (k0 == kend && ++k < ng)
			kend += verlet_seg_len(lst[1 + k]);
	}
	B->seg_j[ns] = n; /* the end of the last segment */
	*kp = k;
	*k0p = k0;
	*kendp = kend;
	return n;
}

/* The next candidates of the cell's neighbour ranges from range *k, particle *b0, until the
 * block is full. Returns the number of candidates. */
static ALWAYS_INLINE int loops_stage_cells(struct loops_block *B, const struct loops_arrays *A,
					   size_t a, const struct neighbours *nr, int *kp,
					   size_t *b0p, const unsigned flags)
{
	const int d3 = (flags & LOOP_3D) != 0;
	int n = 0, ns = 0, k = *kp;
	size_t b0 = *b0p;
	while (k < nr->n && n < LOOPS_BLOCK) {
		/* The range's shift moves particle a instead of each b (neighbours.h). */
		const double xa = A->x[a] - nr->shift[k][0], ya = A->y[a] - nr->shift[k][1];
		const double za = d3 ? A->z[a] - nr->shift[k][2] : 0.0;
		const size_t hi = nr->hi[k], room = (size_t)(LOOPS_BLOCK - n);
		const int len = (int)(hi - b0 < room ? hi - b0 : room);
		B->seg_j[ns] = n;
		B->seg_b[ns] = b0;
		B->seg_x[ns] = xa;
		B->seg_y[ns] = ya;
		B->seg_z[ns] = za;
		ns++;
		const double *restrict xb = A->x + b0, *restrict yb = A->y + b0,
				       *restrict zb = A->z + b0;
		const uint8_t *restrict kb = A->kind + b0;
		double *restrict pr2 = B->r2s + n;
#pragma omp simd
		for (int j = 0; j < len; j++) {
			const double cx = xa - xb[j], cy = ya - yb[j];
			const double cz = d3 ? za - zb[j] : 0.0;
			const double d2 = cx * cx + cy * cy + cz * cz;
			pr2[j] = loops_kind_ok(flags, kb[j]) ? d2 : INFINITY;
		}
		n += len;
		b0 += (size_t)len;
		if (b0 == hi && ++k < nr->n)
			b0 = nr->lo[k];
	}
	B->seg_j[ns] = n; /* the end of the last segment */
	*kp = k;
	*b0p = b0;
	return n;
}

/* ---- stage 3a: r^2 of each packed pair (offset in[i - i0] of the block) and the terms
 * that depend on r alone, for the packed pairs [i0, i1), in a loop
 * the compiler vectorises (the square root, the kernel's division and its piecewise select
 * leave the pair loops). F and the Laplacian are 0 at r = 0 (the particle itself, or a
 * coincident one: no direction), which removes every force term of such a pair. `need_w`,
 * `need_f` and `visc` are constants in each copy of the loop (loops_stage_r). ---- */
static ALWAYS_INLINE void loops_r_loop(struct loops_block *B, const struct kernel *K, const int kt,
				       int i0, int i1, const int need_w, const int need_f,
				       const unsigned visc, const double eta2, const int cohesion,
				       const double cc)
{
	const double *restrict r2s = B->r2s;
	const int *restrict in = B->in - i0;
	double *restrict pk2 = B->pk2, *restrict pw = B->pw, *restrict pF = B->pF,
			 *restrict plap = B->plap, *restrict pr = B->pr, *restrict pc = B->pc;
	const int need_r = (kernel_w_needs_r(kt) && need_w) || need_f || cohesion;
	const double h = K->h;
#pragma omp simd
	for (int i = i0; i < i1; i++) {
		/* the packed pair's r^2, kept for the pair terms */
		const double r2 = r2s[in[i]];
		pk2[i] = r2;
		const double rr = need_r ? sqrt(r2) : 0.0;
		if (need_w)
			pw[i] = kernel_w_r(K, kt, r2, rr);
		if (need_f) {
			const double F = kernel_f(K, kt, rr);
			pF[i] = r2 > 0.0 ? F : 0.0;
			if (visc == CONFIG_VISCOSITY_MULLER)
				plap[i] = r2 > 0.0 ? kernel_lap(K, kt, rr) : 0.0;
			else if (visc == CONFIG_VISCOSITY_MORRIS) /* Morris et al. 1997, eq. 8 */
				plap[i] = r2 > 0.0 ? -2.0 * F * r2 / (r2 + eta2) : 0.0;
		}
		if (cohesion) {
			pr[i] = rr;
			pc[i] = surface_cohesion(cc, h, rr);
		}
	}
}
/* The copy of loops_r_loop for the run-time choices, one branch per block. */
static ALWAYS_INLINE void loops_stage_r(struct loops_block *B, const struct kernel *K, const int kt,
					int i0, int i1, const int need_w, const int need_f,
					const unsigned visc, const double eta2)
{
#define LOOPS_R(w, f, v) loops_r_loop(B, K, kt, i0, i1, w, f, v, eta2, 0, 0.0)
	if (need_f && need_w) {
		if (visc == CONFIG_VISCOSITY_MULLER)
			LOOPS_R(1, 1, CONFIG_VISCOSITY_MULLER);
		else if (visc == CONFIG_VISCOSITY_MORRIS)
			LOOPS_R(1, 1, CONFIG_VISCOSITY_MORRIS);
		else
			LOOPS_R(1, 1, 0u);
	} else if (need_f) {
		if (visc == CONFIG_VISCOSITY_MULLER)
			LOOPS_R(0, 1, CONFIG_VISCOSITY_MULLER);
		else if (visc == CONFIG_VISCOSITY_MORRIS)
			LOOPS_R(0, 1, CONFIG_VISCOSITY_MORRIS);
		else
			LOOPS_R(0, 1, 0u);
	} else if (need_w)
		LOOPS_R(1, 0, 0u);
	else
		LOOPS_R(0, 0, 0u); /* r^2 only */
#undef LOOPS_R
}

/* ---- stage 3b: each packed pair's particle and segment, [carry, carry + nb); then the
 * last group of lanes filled up to nv with particle a itself at W = F = 0 (every term 0) ----
 */
static ALWAYS_INLINE void loops_index(size_t *restrict pb, int *restrict psg,
				      const int *restrict in, const int *restrict seg_j,
				      const size_t *restrict seg_b, const uint32_t *restrict bl,
				      int nb)
{
	int sg = 0;
	for (int i = 0; i < nb; i++) {
		const int j = in[i];
		/* offsets rise: the segments are passed in order */
		while (j >= seg_j[sg + 1])
			sg++;
		pb[i] = bl ? (size_t)bl[j] : seg_b[sg] + (size_t)(j - seg_j[sg]);
		psg[i] = sg;
	}
}
static ALWAYS_INLINE void loops_stage_index(struct loops_block *B, size_t a, const uint32_t *bl,
					    const int listed, int carry, int nb, int nv)
{
	/* a copy each for lists (`listed`, a constant in each copy of the gather) and ranges */
	if (listed)
		loops_index(B->pb + carry, B->psg + carry, B->in, B->seg_j, B->seg_b, bl, nb);
	else
		loops_index(B->pb + carry, B->psg + carry, B->in, B->seg_j, B->seg_b, NULL, nb);
	for (int i = carry + nb; i < nv; i++) {
		B->pb[i] = a;
		B->psg[i] = 0;
		B->pk2[i] = B->pw[i] = B->pF[i] = B->plap[i] = B->pr[i] = B->pc[i] = 0.0;
	}
}

/* acc += s d, component by component (z in 3D only); a macro, as loops_and: a function
 * taking a 32-byte vector by value makes GCC note an ABI change without AVX */
#define loops_add3(acc, s, d, d3)                                                                  \
	do {                                                                                       \
		(acc)->x += (s) * (d)->x;                                                          \
		(acc)->y += (s) * (d)->y;                                                          \
		if (d3)                                                                            \
			(acc)->z += (s) * (d)->z;                                                  \
	} while (0)

/* x_a - x_b of the lanes of group i: particle a at its segment's shift (the cells' ranges),
 * or, with a Verlet list (`xa` not NULL), at its own position in every lane, splat once per
 * particle */
static ALWAYS_INLINE struct loops_v3 loops_dx_of(const struct loops_block *B,
						 const struct loops_arrays *A, int i,
						 const double *xa, int d3)
{
	const size_t *ib = B->pb + i;
	const int *is = B->psg + i;
	struct loops_v3 d;
	d.x = (xa ? loops_splat(xa[0]) : loops_pick(B->seg_x, is)) - loops_gather4(A->x, ib);
	d.y = (xa ? loops_splat(xa[1]) : loops_pick(B->seg_y, is)) - loops_gather4(A->y, ib);
	if (d3)
		d.z = (xa ? loops_splat(xa[2]) : loops_pick(B->seg_z, is)) -
		      loops_gather4(A->z, ib);
	else
		d.z = loops_splat(0.0);
	return d;
}

/* ---- stage 3c: the pair terms over the lanes [0, nv) of a block, LOOPS_LANES pairs at a
 * time (loops_v: the lanes are the same in every build, see its comment); each term its own
 * loop with its own sums, entered once per block. The sums of each lane are those of the
 * one-loop form before (the same operations in the same order: the same bits). ---- */

/* The terms of the common passes, one group of lanes each: density, pressure and the
 * Laplacian viscosity. loops_terms_main runs those a pass has in one loop, where the
 * gathers they share (m_b, 1 / rho_b, x_ab, v_ab) are loaded once: as separate loops the
 * force pass of the make bench-peer scene ran 16 % more instructions (callgrind). */

/* rho_a = sum_b m_b W_ab (Müller et al. 2003, eq. 3); with all masses equal (m0 > 0) m0 W,
 * without an index or a gather: the same values */
static ALWAYS_INLINE void loops_group_density(loops_v *rho, const struct loops_block *B,
					      const struct loops_arrays *A, int i, double m0)
{
	const loops_v mb = m0 > 0.0 ? loops_splat(m0) : loops_gather4(A->m, B->pb + i);
	*rho += mb * loops_load(B->pw + i);
}

/* pressure: a_a -= sum_b m_b (p_a + p_b) pf / rho_b F x_ab (1 / rho_a applied at the end;
 * Müller et al. 2003, eq. 10, pf = 1/2, or the symmetric form, pf = 1) */
static ALWAYS_INLINE void loops_group_pressure(struct loops_v3 *acc, const struct loops_block *B,
					       const struct loops_arrays *A, int i,
					       const struct loops_v3 *d, int d3, double pa,
					       double pf)
{
	const size_t *ib = B->pb + i;
	const loops_v mb = loops_gather4(A->m, ib);
	const loops_v s = -mb * (pa + loops_gather4(A->p, ib)) * pf *
			  loops_gather4(A->inv_rho, ib) * loops_load(B->pF + i);
	loops_add3(acc, s, d, d3);
}

/* the corrected pressure gradient's sums: sum_b V_b (p_b - p_a) F x_ab (L_a and -1 / rho_a at
 * the end) and the moments M = -sum_b V_b F x_ab (x) x_ab, V_b = m_b / rho_b, whose inverse
 * is L_a (M is symmetric: three sums in 2D, six in 3D); and into gw sum_b V_b F x_ab, from
 * which the symmetric form is had where a particle is near a free surface
 * (physics.corrected_surface, loops_stage_store). gw is summed whether the surface test is on
 * or not: as a copy of the loop of its own it made every other copy's code slower (callgrind:
 * the symmetric form's force pass +1.0 %, against +0.3 % this way) */
static ALWAYS_INLINE void loops_group_pressure_corr(struct loops_v3 *acc, loops_v *mom,
						    const struct loops_block *B,
						    const struct loops_arrays *A, int i,
						    const struct loops_v3 *d, int d3, double pa,
						    struct loops_v3 *gw)
{
	const size_t *ib = B->pb + i;
	const loops_v s =
		loops_gather4(A->m, ib) * loops_gather4(A->inv_rho, ib) * loops_load(B->pF + i);
	loops_add3(acc, s * (loops_gather4(A->p, ib) - pa), d, d3);
	mom[0] -= s * d->x * d->x;
	mom[1] -= s * d->x * d->y;
	mom[2] -= s * d->y * d->y;
	if (d3) {
		mom[3] -= s * d->x * d->z;
		mom[4] -= s * d->y * d->z;
		mom[5] -= s * d->z * d->z;
	}
	loops_add3(gw, s, d, d3);
}

/* Müller (eq. 14) or Morris viscosity: sum_b m_b / rho_b (v_b - v_a) lap W_ab (mu / rho_a at
 * the end); the Laplacian of each pair from stage 3a. v_b from vw when not NULL
 * (parts.v_noslip: a solid b's no-slip velocity, Adami et al. 2012, eq. 23; a fluid b's own),
 * else from A; NULL or not is a constant in each copy of the loop. */
static ALWAYS_INLINE void loops_group_visc_lap(struct loops_v3 *acc, const struct loops_block *B,
					       const struct loops_arrays *A, int i, int d3,
					       const double *va, double *const *vw, loops_v *lapm)
{
	const size_t *ib = B->pb + i;
	const loops_v sv =
		loops_gather4(A->m, ib) * loops_gather4(A->inv_rho, ib) * loops_load(B->plap + i);
	/* corrected: the Laplacian's second moment sum_b V_b lap_ab r^2 (loops_stage_store) */
	if (lapm)
		*lapm += sv * loops_load(B->pk2 + i);
	acc->x += sv * (loops_gather4(vw ? vw[0] : A->vx, ib) - va[0]);
	acc->y += sv * (loops_gather4(vw ? vw[1] : A->vy, ib) - va[1]);
	if (d3)
		acc->z += sv * (loops_gather4(vw ? vw[2] : A->vz, ib) - va[2]);
}

/* v_ab . x_ab of the lanes of group i */
static ALWAYS_INLINE loops_v loops_vdotx(const struct loops_arrays *A, const size_t *ib,
					 const struct loops_v3 *d, const double *va, int d3)
{
	const loops_v vbx = loops_gather4(A->vx, ib), vby = loops_gather4(A->vy, ib);
	const loops_v vbz = d3 ? loops_gather4(A->vz, ib) : loops_splat(0.0);
	return (va[0] - vbx) * d->x + (va[1] - vby) * d->y +
	       (d3 ? (va[2] - vbz) * d->z : loops_splat(0.0));
}

/* Artificial viscosity (Monaghan 1992, eq. 4.2): a_a -= sum_b m_b Pi_ab F x_ab on
 * approaching pairs (v_ab . x_ab < 0): every lane computes Pi_ab and a mask keeps it where
 * that holds. With D = r^2 + 0.01 hs^2, mu_ab = hs v_ab.x_ab / D and
 * -alpha c0 mu + beta mu^2 = hs v.x (beta hs v.x - alpha c0 D) / D^2: one division. */
static ALWAYS_INLINE void loops_group_visc_art(struct loops_v3 *acc, const struct loops_block *B,
					       const struct loops_arrays *A, int i,
					       const struct loops_v3 *d, int d3, const double *va,
					       double rhoa, const struct run_consts *k, double hs,
					       double eta2)
{
	const size_t *ib = B->pb + i;
	const loops_v vdotx = loops_vdotx(A, ib, d, va, d3);
	const loops_v D = loops_load(B->pk2 + i) + eta2, hv = hs * vdotx;
	const loops_v pi = hv * (k->av_beta * hv - k->av_alpha_c * D) /
			   (D * D * (0.5 * (rhoa + loops_gather4(A->rho, ib))));
	const loops_v sa =
		loops_and(-loops_gather4(A->m, ib) * pi * loops_load(B->pF + i), vdotx < 0.0);
	loops_add3(acc, sa, d, d3);
}

/* The terms among density, pressure and viscosity (CONFIG_VISCOSITY_*, a constant in each
 * copy: loops_gather) that a pass has, in one loop over the lanes [0, nv); press (a constant
 * in each copy too): 0 none, 1 the pressure form's symmetric sum, 2 the corrected gradient's
 * sums, each with the viscous term; vw: the no-slip velocities of the viscous term, or NULL
 * (loops_group_visc_lap). */
static ALWAYS_INLINE void loops_terms_main(struct loops_acc *S, const struct loops_block *B,
					   const struct loops_arrays *A, int nv, const double *xa,
					   const double *va, int d3, double pa, double rhoa,
					   const struct run_consts *k, double m0, const int dens,
					   const int press, const unsigned visc, double *const *vw,
					   loops_v *restrict mom)
{
	const double hs = 0.5 * k->kern.h, eta2 = 0.01 * hs * hs;
	const int lap = visc == CONFIG_VISCOSITY_MULLER || visc == CONFIG_VISCOSITY_MORRIS;
	loops_v rho = S->rho;
	struct loops_v3 pr = S->press, vi = S->visc, gw = S->srw;
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		if (dens)
			loops_group_density(&rho, B, A, i, m0);
		if (!press)
			continue;
		/* x_ab once for the group's terms */
		const struct loops_v3 d = loops_dx_of(B, A, i, xa, d3);
		if (press == 2)
			loops_group_pressure_corr(&pr, mom, B, A, i, &d, d3, pa, &gw);
		else
			loops_group_pressure(&pr, B, A, i, &d, d3, pa, k->p_factor);
		if (lap)
			loops_group_visc_lap(&vi, B, A, i, d3, va, vw, press == 2 ? &mom[6] : NULL);
		else if (visc == CONFIG_VISCOSITY_ARTIFICIAL)
			loops_group_visc_art(&vi, B, A, i, &d, d3, va, rhoa, k, hs, eta2);
	}
	S->rho = rho;
	S->press = pr;
	S->visc = vi;
	if (press == 2)
		S->srw = gw;
	if (dens)
		S->n_density += (uint64_t)nv;
	if (press)
		S->n_pressure += (uint64_t)nv;
	if (lap)
		S->n_lap += (uint64_t)nv;
	else if (visc == CONFIG_VISCOSITY_ARTIFICIAL)
		S->n_artificial += (uint64_t)nv;
}

/* continuity: drho_a/dt = sum_b m_b v_ab . grad_a W_ab (Monaghan 1992); with diffusion the
 * delta-SPH term of fluid pairs (Molteni & Colagrossi 2009), less the hydrostatic density
 * difference when hfac != 0 (Fourtakas et al. 2019, linearised) */
static ALWAYS_INLINE void loops_term_rate(struct loops_acc *S, const struct loops_block *B,
					  const struct loops_arrays *A, int nv, const double *xa,
					  int d3, const double *va, double rhoa, unsigned rate,
					  const double *g, double hfac)
{
	loops_v drho = S->drho, diff = S->diff;
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		const size_t *ib = B->pb + i;
		const struct loops_v3 d = loops_dx_of(B, A, i, xa, d3);
		const loops_v mb = loops_gather4(A->m, ib), F = loops_load(B->pF + i);
		drho += mb * F * loops_vdotx(A, ib, &d, va, d3);
		if (rate == LOOPS_RATE_DIFFUSION) {
			const loops_v dr = loops_gather4(A->rho, ib) - rhoa +
					   hfac * (g[0] * d.x + g[1] * d.y +
						   (d3 ? g[2] * d.z : loops_splat(0.0)));
			diff += loops_fluid4(A->kind, ib) * mb * loops_gather4(A->inv_rho, ib) *
				dr * F;
		}
	}
	S->drho = drho;
	S->diff = diff;
	S->n_continuity += (uint64_t)nv;
	if (rate == LOOPS_RATE_DIFFUSION)
		S->n_diffusion += (uint64_t)nv;
}

/* XSPH (Monaghan 1989): dv_a = eps sum_b 2 m_b / (rho_a + rho_b) (v_b - v_a) W_ab, fluid
 * neighbours at r > 0 only */
static ALWAYS_INLINE void loops_term_xsph(struct loops_acc *S, const struct loops_block *B,
					  const struct loops_arrays *A, int nv, int d3,
					  const double *va, double rhoa)
{
	struct loops_v3 rg = S->rg;
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		const size_t *ib = B->pb + i;
		const loops_v s = loops_and(
			loops_fluid4(A->kind, ib) * 2.0 * loops_gather4(A->m, ib) /
				(rhoa + loops_gather4(A->rho, ib)) * loops_load(B->pw + i),
			loops_load(B->pk2 + i) > 0.0);
		rg.x += s * (loops_gather4(A->vx, ib) - va[0]);
		rg.y += s * (loops_gather4(A->vy, ib) - va[1]);
		if (d3)
			rg.z += s * (loops_gather4(A->vz, ib) - va[2]);
	}
	S->rg = rg;
	S->n_xsph += (uint64_t)nv;
}

/* shifting: the Shepard sum sum_b V_b W_ab (the particle itself included) and
 * grad C_a = sum_b V_b grad_a W_ab (Lind et al. 2012) */
static ALWAYS_INLINE void loops_term_shift(struct loops_acc *S, const struct loops_block *B,
					   const struct loops_arrays *A, int nv, const double *xa,
					   int d3, const int rep, const struct run_consts *k)
{
	struct loops_v3 rg = S->rg;
	loops_v shep = S->shep;
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		const size_t *ib = B->pb + i;
		const loops_v mb = loops_gather4(A->m, ib);
		const loops_v w = loops_load(B->pw + i);
		shep += mb / loops_gather4(A->rho, ib) * w;
		const struct loops_v3 d = loops_dx_of(B, A, i, xa, d3);
		loops_v s = mb * loops_gather4(A->inv_rho, ib) * loops_load(B->pF + i);
		if (rep) {
			/* delta+-SPH (Sun et al. 2017): 1 + R (W_ab / W(dx))^4 */
			const loops_v q = w * k->shift_inv_wdx, q2 = q * q;
			s *= 1.0 + k->shift_rep * (q2 * q2);
		}
		loops_add3(&rg, s, &d, d3);
	}
	S->rg = rg;
	S->shep = shep;
	S->n_shifting += (uint64_t)nv;
}

/* The transport-velocity formulation (Adami, Hu & Adams 2013), its two sums over every
 * neighbour (walls too): the background pressure's sum_b (V_a^2 + V_b^2) grad W_ab (eq. 13;
 * -p_b / m_a at the end: a push away from neighbours closer than the mean, zero on a uniform
 * lattice) and the extra stress's sum_b (V_a^2 + V_b^2) (A_a + A_b) / 2 . grad W_ab (eq. 8),
 * A = rho v (x) u with u = v~ - v, so that (A . grad W)_i = rho v_i (u . grad W); a solid's
 * u is 0. va2 = V_a^2, ua = u_a, tv the arrays of u. */
static ALWAYS_INLINE void loops_term_transport(struct loops_acc *S, const struct loops_block *B,
					       const struct loops_arrays *A, int nv,
					       const double *xa, int d3, const double *va,
					       double rhoa, double va2, const double *ua,
					       double *const *tv)
{
	struct loops_v3 rg = S->rg, st = S->srf;
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		const size_t *ib = B->pb + i;
		const struct loops_v3 d = loops_dx_of(B, A, i, xa, d3);
		const loops_v vb = loops_gather4(A->m, ib) * loops_gather4(A->inv_rho, ib);
		const loops_v w = (va2 + vb * vb) * loops_load(B->pF + i);
		loops_add3(&rg, w, &d, d3);
		/* u . x_ab of a and of b (F is in w) */
		loops_v uad = ua[0] * d.x + ua[1] * d.y,
			ubd = loops_gather4(tv[0], ib) * d.x + loops_gather4(tv[1], ib) * d.y;
		if (d3) {
			uad += ua[2] * d.z;
			ubd += loops_gather4(tv[2], ib) * d.z;
		}
		const loops_v sa = 0.5 * w * rhoa * uad;
		const loops_v sb = 0.5 * w * loops_gather4(A->rho, ib) * ubd;
		st.x += sa * va[0] + sb * loops_gather4(A->vx, ib);
		st.y += sa * va[1] + sb * loops_gather4(A->vy, ib);
		if (d3)
			st.z += sa * va[2] + sb * loops_gather4(A->vz, ib);
	}
	S->rg = rg;
	S->srf = st;
	S->n_transport += (uint64_t)nv;
}

/* ---- the passes of other modules over the same stages ---- */

/* Adami, Hu & Adams 2012, eq. 27: a solid particle's sums over its fluid neighbours,
 * sum W, sum p_f W and sum rho_f (x_w - x_f) W (walls.h turns them into p_w) */
static ALWAYS_INLINE void loops_term_adami(struct loops_acc *S, const struct loops_block *B,
					   const struct loops_arrays *A, int nv, const double *xa,
					   int d3)
{
	loops_v sw = S->sw, spw = S->spw;
	struct loops_v3 srw = S->srw;
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		const size_t *ib = B->pb + i;
		const struct loops_v3 d = loops_dx_of(B, A, i, xa, d3);
		const loops_v W = loops_load(B->pw + i);
		const loops_v rw = loops_gather4(A->rho, ib) * W;
		sw += W;
		spw += loops_gather4(A->p, ib) * W;
		loops_add3(&srw, rw, &d, d3);
	}
	S->sw = sw;
	S->spw = spw;
	S->srw = srw;
	S->n_adami += (uint64_t)nv;
}

/* Adami, Hu & Adams 2012, eq. 22: a solid particle's sum v_f W over its fluid neighbours
 * (walls.h turns it into the no-slip velocity, eq. 23) */
static ALWAYS_INLINE void loops_term_noslip(struct loops_acc *S, const struct loops_block *B,
					    const struct loops_arrays *A, int nv, int d3)
{
	struct loops_v3 svw = S->rg; /* no XSPH or shifting in the Adami pass */
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		const size_t *ib = B->pb + i;
		const loops_v W = loops_load(B->pw + i);
		svw.x += loops_gather4(A->vx, ib) * W;
		svw.y += loops_gather4(A->vy, ib) * W;
		if (d3)
			svw.z += loops_gather4(A->vz, ib) * W;
	}
	S->rg = svw;
	S->n_noslip += (uint64_t)nv;
}

/* Akinci et al. 2013, eq. 4: sum_b (m_b / rho_b) grad_a W_ab (times h at the end) */
static ALWAYS_INLINE void loops_term_normals(struct loops_acc *S, const struct loops_block *B,
					     const struct loops_arrays *A, int nv, const double *xa,
					     int d3)
{
	struct loops_v3 n = S->srf;
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		const size_t *ib = B->pb + i;
		const struct loops_v3 d = loops_dx_of(B, A, i, xa, d3);
		const loops_v s =
			loops_gather4(A->m, ib) / loops_gather4(A->rho, ib) * loops_load(B->pF + i);
		loops_add3(&n, s, &d, d3);
	}
	S->srf = n;
	S->n_normals += (uint64_t)nv;
}

/* Akinci et al. 2013, eqs. 1, 3, 5 over m_a: cohesion -gamma K_ab m_b C(r) x_ab / r and
 * curvature -gamma K_ab (n_a - n_b), K_ab = 2 rho0 / (rho_a + rho_b); pairs at r = 0 (the
 * particle itself, a coincident one, the padding lanes) are masked out */
static ALWAYS_INLINE void loops_term_surface(struct loops_acc *S, const struct loops_block *B,
					     const struct loops_arrays *A, int nv, const double *xa,
					     int d3, const double na[3], double rhoa, double gamma,
					     double two_rho0, const double *const nb[3])
{
	struct loops_v3 f = S->srf;
	for (int i = 0; i < nv; i += LOOPS_LANES) {
		const size_t *ib = B->pb + i;
		const struct loops_v3 d = loops_dx_of(B, A, i, xa, d3);
		const loops_v kab = two_rho0 / (rhoa + loops_gather4(A->rho, ib));
		const loops_v coh = -gamma * kab * loops_gather4(A->m, ib) * loops_load(B->pc + i) /
				    loops_load(B->pr + i);
		const loops_v cur = -gamma * kab;
		const loops_mask on = loops_load(B->pk2 + i) > 0.0;
		f.x += loops_and(coh * d.x + cur * (na[0] - loops_gather4(nb[0], ib)), on);
		f.y += loops_and(coh * d.y + cur * (na[1] - loops_gather4(nb[1], ib)), on);
		if (d3)
			f.z += loops_and(coh * d.z + cur * (na[2] - loops_gather4(nb[2], ib)), on);
	}
	S->srf = f;
	S->n_surface += (uint64_t)nv;
}

/* ---- after the last block: the pairs past a block's last full group of lanes wait for the
 * next block, at the front; the shifted positions of their segments go to the slots past
 * the segments ---- */
static ALWAYS_INLINE void loops_stage_carry(struct loops_block *B, int nv, int rest, int index)
{
	double tmp_x[LOOPS_LANES], tmp_y[LOOPS_LANES], tmp_z[LOOPS_LANES];
	for (int t = 0; t < rest; t++) {
		const int e = nv + t;
		B->pk2[t] = B->pk2[e];
		B->pw[t] = B->pw[e];
		B->pF[t] = B->pF[e];
		B->plap[t] = B->plap[e];
		B->pr[t] = B->pr[e];
		B->pc[t] = B->pc[e];
	}
	if (!index)
		return;
	for (int t = 0; t < rest; t++) {
		const int e = nv + t;
		B->pb[t] = B->pb[e];
		tmp_x[t] = B->seg_x[B->psg[e]];
		tmp_y[t] = B->seg_y[B->psg[e]];
		tmp_z[t] = B->seg_z[B->psg[e]];
		B->psg[t] = LOOPS_SEGS + t;
	}
	for (int t = 0; t < rest; t++) {
		B->seg_x[LOOPS_SEGS + t] = tmp_x[t];
		B->seg_y[LOOPS_SEGS + t] = tmp_y[t];
		B->seg_z[LOOPS_SEGS + t] = tmp_z[t];
	}
}

/* g <- L g, L the inverse of the symmetric moment matrix m = (xx, xy, yy, xz, yz, zz) of the
 * corrected gradient (Bonet & Lok 1999); g is left uncorrected where det m is below
 * LOOPS_CORR_DET_MIN (loops.h). Returns whether it was corrected. */
static ALWAYS_INLINE int loops_correct(const double *m, double *g, int d3)
{
	if (!d3) {
		const double det = m[0] * m[2] - m[1] * m[1];
		if (!(det >= LOOPS_CORR_DET_MIN))
			return 0;
		const double gx = (m[2] * g[0] - m[1] * g[1]) / det;
		const double gy = (m[0] * g[1] - m[1] * g[0]) / det;
		g[0] = gx, g[1] = gy;
		return 1;
	}
	/* the adjugate of [[xx xy xz] [xy yy yz] [xz yz zz]] */
	const double c00 = m[2] * m[5] - m[4] * m[4], c01 = m[4] * m[3] - m[1] * m[5],
		     c02 = m[1] * m[4] - m[2] * m[3], c11 = m[0] * m[5] - m[3] * m[3],
		     c12 = m[1] * m[3] - m[0] * m[4], c22 = m[0] * m[2] - m[1] * m[1];
	const double det = m[0] * c00 + m[1] * c01 + m[3] * c02;
	if (!(det >= LOOPS_CORR_DET_MIN))
		return 0;
	const double gx = (c00 * g[0] + c01 * g[1] + c02 * g[2]) / det;
	const double gy = (c01 * g[0] + c11 * g[1] + c12 * g[2]) / det;
	const double gz = (c02 * g[0] + c12 * g[1] + c22 * g[2]) / det;
	g[0] = gx, g[1] = gy, g[2] = gz;
	return 1;
}

/* The smallest eigenvalue of the symmetric moment matrix m = (xx, xy, yy, xz, yz, zz): in 2D
 * from the quadratic; in 3D by the trigonometric form of the cubic's roots (Smith 1961), cos
 * of (acos(det B / 2) + 2 pi) / 3 with B = (M - q I) / p, q = tr M / 3. Not inlined: it
 * runs once per particle, and inlined into every copy of the loop it made the symmetric
 * form's force pass run 0.3 % more instructions (callgrind, tests/data/tiny_dam_2d.yaml). */
static __attribute__((noinline)) double loops_min_eigen(const double *m, int d3)
{
	if (!d3) {
		const double h = 0.5 * (m[0] - m[2]);
		return 0.5 * (m[0] + m[2]) - sqrt(h * h + m[1] * m[1]);
	}
	const double q = (m[0] + m[2] + m[5]) / 3.0;
	const double off = m[1] * m[1] + m[3] * m[3] + m[4] * m[4];
	const double a = m[0] - q, b = m[2] - q, c = m[5] - q;
	const double p = sqrt((a * a + b * b + c * c + 2.0 * off) / 6.0);
	if (!(p > 0.0))
		return q; /* a multiple of the identity */
	/* det B, B = [[a m1 m3] [m1 b m4] [m3 m4 c]] / p */
	const double det = (a * (b * c - m[4] * m[4]) - m[1] * (m[1] * c - m[4] * m[3]) +
			    m[3] * (m[1] * m[4] - b * m[3])) /
			   (p * p * p);
	const double hr = det < -2.0 ? -1.0 : det > 2.0 ? 1.0 : 0.5 * det;
	const double third_turn = 2.09439510239319549231; /* 2 pi / 3 */
	return q + 2.0 * p * cos(acos(hr) / 3.0 + third_turn);
}

/* ---- the results of particle a from its sums ---- */
static ALWAYS_INLINE void loops_stage_store(struct run *r, size_t a, const struct loops_acc *S,
					    const loops_v *mom, const struct loops_opts *o,
					    double inv_rhoa, const unsigned flags)
{
	struct particles *P = &r->parts;
	const int d3 = (flags & LOOP_3D) != 0;
	const double *g = r->k.g;
	if (flags & LOOP_ADAMI) {
		/* eqs. 27-28; no fluid in reach (sum W = 0): the background pressure and rho0 */
		const double sw = loops_hsum(S->sw);
		const double srw[3] = { loops_hsum(S->srw.x), loops_hsum(S->srw.y),
					loops_hsum(S->srw.z) };
		/* g - a_w: a wall's own acceleration, that of its block's motion (motion.h; 0
		 * for a static wall, whose a no pass writes) */
		const double gw[3] = { g[0] - P->a[0][a], g[1] - P->a[1][a],
				       d3 ? g[2] - P->a[2][a] : 0.0 };
		const double p = walls_adami_pressure(&r->k.eos, gw, d3 ? 3 : 2, sw,
						      loops_hsum(S->spw), srw);
		P->p[a] = p;
		P->rho[a] = sw > 0.0 ? eos_density(&r->k.eos, p) : r->cfg.rest_density;
		if (o->noslip) {
			/* eqs. 22-23, v_wall the wall particle's own (prescribed) velocity */
			const double svw[3] = { loops_hsum(S->rg.x), loops_hsum(S->rg.y),
						loops_hsum(S->rg.z) };
			for (int d = 0; d < (d3 ? 3 : 2); d++)
				P->v_noslip[d][a] = walls_noslip_velocity(P->v[d][a], sw, svw[d]);
		}
		return;
	}
	if (flags & (LOOP_NORMALS | LOOP_SURFACE)) {
		const double c = (flags & LOOP_NORMALS) ? r->k.kern.h : 1.0;
		double *const *out = (flags & LOOP_NORMALS) ? P->n_surf : P->a;
		const double fx = c * loops_hsum(S->srf.x), fy = c * loops_hsum(S->srf.y),
			     fz = c * loops_hsum(S->srf.z);
		if (flags & LOOP_NORMALS) {
			out[0][a] = fx;
			out[1][a] = fy;
			if (d3)
				out[2][a] = fz;
		} else {
			out[0][a] += fx;
			out[1][a] += fy;
			if (d3)
				out[2][a] += fz;
		}
		return;
	}
	const double rho_sum = loops_hsum(S->rho);
	if (flags & LOOP_SOLID_B)
		P->rho_wall[a] = rho_sum;
	else if (flags & LOOP_DENSITY) {
		const double sum = (flags & LOOP_FLUID_B) ? P->rho_wall[a] + rho_sum : rho_sum;
		if (flags & LOOP_INTO_NEXT)
			P->rho_next[a] = sum;
		else
			P->rho[a] = sum;
	}
	if (o->rate)
		P->drho[a] =
			loops_hsum(S->drho) + (o->rate == LOOPS_RATE_DIFFUSION
						       ? r->k.diffusion_coef * loops_hsum(S->diff)
						       : 0.0);
	if (o->reg) {
		double rgx = loops_hsum(S->rg.x), rgy = loops_hsum(S->rg.y),
		       rgz = loops_hsum(S->rg.z);
		if (o->reg == LOOPS_REG_SHIFT && loops_hsum(S->shep) < r->k.shift_threshold)
			rgx = rgy = rgz = 0.0; /* near a free surface: not shifted (physics.md) */
		/* transport velocity: -p_b / m_a times the background sum (m/s^2) */
		const double c = o->reg == LOOPS_REG_XSPH        ? r->k.xsph_eps
				 : o->reg == LOOPS_REG_TRANSPORT ? -r->k.tv_pb / P->m[a]
								 : 1.0;
		P->reg[0][a] = c * rgx;
		P->reg[1][a] = c * rgy;
		if (d3)
			P->reg[2][a] = c * rgz;
	}
	if (!(flags & LOOP_FORCE))
		return;
	const double mu = r->k.mu;
	/* pressure: the pair sum carries 1/rho_b, the 1/rho_a factor is applied here */
	double fx = loops_hsum(S->press.x) * inv_rhoa, fy = loops_hsum(S->press.y) * inv_rhoa,
	       fz = loops_hsum(S->press.z) * inv_rhoa;
	/* corrected: the Laplacian times 2 dim / sum_b V_b lap_ab r^2, exact for a quadratic
	 * field where the neighbours lie isotropically (1 without the correction) */
	const int lap = o->visc == CONFIG_VISCOSITY_MULLER || o->visc == CONFIG_VISCOSITY_MORRIS;
	double lap_norm = 1.0;
	if (o->corr) {
		/* corrected: a_a = -L_a sum_b V_b (p_b - p_a) grad W_ab / rho_a */
		const double m[6] = { loops_hsum(mom[0]), loops_hsum(mom[1]), loops_hsum(mom[2]),
				      loops_hsum(mom[3]), loops_hsum(mom[4]), loops_hsum(mom[5]) };
		double gp[3] = { fx, fy, fz };
		if (o->corr == 2 && loops_min_eigen(m, d3) < r->k.corr_surface) {
			/* near a free surface (Marrone et al. 2010): the symmetric form, -sum_b V_b
			 * (p_a + p_b) grad W_ab / rho_a = -(the difference sum + 2 p_a sum_b V_b
			 * grad W_ab) / rho_a, and the plain Laplacian */
			const double c = 2.0 * P->p[a] * inv_rhoa;
			fx = -(fx + c * loops_hsum(S->srw.x));
			fy = -(fy + c * loops_hsum(S->srw.y));
			fz = d3 ? -(fz + c * loops_hsum(S->srw.z)) : 0.0;
		} else {
			if (loops_correct(m, gp, d3) && lap)
				lap_norm = (d3 ? 6.0 : 4.0) / loops_hsum(mom[6]);
			fx = -gp[0], fy = -gp[1], fz = -gp[2];
		}
	}
	if (lap) {
		const double c = mu * inv_rhoa * lap_norm;
		fx += c * loops_hsum(S->visc.x);
		fy += c * loops_hsum(S->visc.y);
		fz += c * loops_hsum(S->visc.z);
	} else if (o->visc == CONFIG_VISCOSITY_ARTIFICIAL) {
		fx += loops_hsum(S->visc.x);
		fy += loops_hsum(S->visc.y);
		fz += loops_hsum(S->visc.z);
	}
	if (o->reg == LOOPS_REG_TRANSPORT) {
		/* the extra stress of the transport velocity, over m_a */
		const double c = 1.0 / P->m[a];
		fx += c * loops_hsum(S->srf.x);
		fy += c * loops_hsum(S->srf.y);
		fz += c * loops_hsum(S->srf.z);
	}
	P->a[0][a] = fx + g[0];
	P->a[1][a] = fy + g[1];
	if (d3)
		P->a[2][a] = fz + g[2];
}

/* The gather of particle a from every neighbour b, from the cell's ranges `nr`, from its
 * Verlet list (LOOP_LIST) or (`seam`, in the ranges' copy) from its seam list (verlet.h:
 * segments with a shift each, read as ranges are), in blocks of at most LOOPS_BLOCK
 * candidates: stage 1 their
 * r^2, stage 2 the pack of those inside the support (without a branch: about 85 % of a 3D
 * cell's candidates lie outside), stage 3 the pair terms over the packed ones. The pairs are
 * visited in the order of one loop over the ranges, and lane l takes the particle's pairs
 * l, l + 4, ... however they were split into blocks: lists and cells give the same sums.
 * `flags` (the pass, dimension and kernel) is a compile-time constant in each instantiation;
 * the optional terms `o` are run-time values, one branch per block each. Returns the pairs
 * within the support, and adds the lanes each term ran over to lanes[]. */
static ALWAYS_INLINE uint64_t loops_gather(struct run *r, size_t a, const struct neighbours *nr,
					   const struct loops_opts *o, uint64_t *lanes,
					   const int seam, const unsigned flags)
{
	const struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const int kt = (int)LOOP_KERNEL(flags);
	const int d3 = (flags & LOOP_3D) != 0, list = (flags & LOOP_LIST) != 0;
	/* with Verlet lists, particle a's entries instead of the cell's ranges `nr`; a seam
	 * list's segments take the place of the ranges (nk of them) */
	const int sl = !list && seam;
	const uint32_t *lst = list || sl ? r->verlet.list + r->verlet.start[a] : NULL;
	const size_t nl = list ? r->verlet.len[a] : 0;
	const int nk = sl ? (int)lst[0] : nr->n;
	const uint32_t *const ent = sl ? lst + 1 + nk : NULL;
	size_t kend = sl && nk > 0 ? verlet_seg_len(lst[1]) : 0;
	/* no-slip walls: the Adami pass's velocity sums; the force pass's viscous velocities */
	const unsigned noslip = (flags & (LOOP_FORCE | LOOP_ADAMI)) ? o->noslip : 0u;
	const struct loops_arrays A = {
		.x = P->x[0],
		.y = P->x[1],
		.z = d3 ? P->x[2] : P->x[0],
		.vx = P->v[0],
		.vy = P->v[1],
		.vz = d3 ? P->v[2] : P->v[0],
		/* the fused loop's forces use the density predicted for the current positions */
		.rho = (flags & LOOP_INTO_NEXT) ? P->rho_star : P->rho,
		/* 1 / rho of every particle (loops_inverse_density, before a pass that needs it):
		 * one division per particle, not per pair, and the same quotient bit for bit */
		.inv_rho = P->inv_rho,
		.p = P->p,
		.m = P->m,
		.kind = P->kind,
	};
	/* the terms this gather runs: viscosity and the motion correction with forces only,
	 * a density rate in the force pass only (its solids' gathers have neither flag) */
	const unsigned visc = (flags & LOOP_FORCE) ? o->visc : 0u;
	const unsigned rate = (flags & LOOP_DENSITY) ? 0u : o->rate;
	const unsigned reg = (flags & LOOP_FORCE) ? o->reg : 0u;
	const unsigned corr = (flags & LOOP_FORCE) ? o->corr : 0u;
	const struct loops_opts e = { visc, rate, reg, noslip, NULL, corr };
	const double h2 = K->h2, hs = 0.5 * K->h, eta2 = 0.01 * hs * hs;
	/* particle a's velocity and (lists) position, splat where used: as vectors held through
	 * the loops they took registers the sums then lacked (SSE2 has 16) */
	const double va[3] = { A.vx[a], A.vy[a], d3 ? A.vz[a] : 0.0 };
	const double pa = (flags & LOOP_FORCE) ? A.p[a] : 0.0;
	const double rhoa = (flags & (LOOP_FORCE | LOOP_SURFACE)) || rate ? A.rho[a] : 1.0;
	const double inv_rhoa = (flags & LOOP_FORCE) ? 1.0 / rhoa : 0.0;
	const int need_w = (flags & (LOOP_DENSITY | LOOP_ADAMI)) || reg == LOOPS_REG_XSPH ||
			   reg == LOOPS_REG_SHIFT;
	const int need_f = (flags & (LOOP_FORCE | LOOP_NORMALS)) || rate;
	const int cohesion = (flags & LOOP_SURFACE) != 0;
	/* surface tension: particle a's normal, the neighbours' normals, the constants */
	const double *const nsurf[3] = { P->n_surf[0], P->n_surf[1], d3 ? P->n_surf[2] : NULL };
	const double na[3] = { cohesion ? nsurf[0][a] : 0.0, cohesion ? nsurf[1][a] : 0.0,
			       cohesion && d3 ? nsurf[2][a] : 0.0 };
	const double cc = cohesion ? surface_cohesion_norm(d3 ? 3 : 2, K->h) : 0.0;
	/* a density sum alone with equal masses reads no particle index (loops_group_density) */
	const double m0 = (flags & LOOP_DENSITY) && !need_f && !reg ? r->k.m_uniform : 0.0;
	const int index = !(m0 > 0.0);
	const loops_v zero = loops_splat(0.0);
	/* with a list, particle a's position (no shift: a seam list is read as ranges are) */
	const double xa_l[3] = { A.x[a], A.y[a], d3 ? A.z[a] : 0.0 };
	/* transport velocity: V_a^2 and u_a (loops_term_transport) */
	const int transport = reg == LOOPS_REG_TRANSPORT;
	const double vola = transport ? A.m[a] * A.inv_rho[a] : 0.0;
	double *const *tv = P->tv;
	const double ua[3] = { transport ? tv[0][a] : 0.0, transport ? tv[1][a] : 0.0,
			       transport && d3 ? tv[2][a] : 0.0 };
	const double *xl = list ? xa_l : NULL;
	struct loops_acc S = { .rho = zero };
	/* the corrected pressure's moments (loops_group_pressure_corr) and the Laplacian's
	 * (loops_group_visc_lap), zero */
	loops_v mom[7] = { zero, zero, zero, zero, zero, zero, zero };
	struct loops_block B;
	uint64_t pairs = 0;
	int carry = 0, k = 0;
	size_t b0 = nr->n > 0 ? nr->lo[0] : 0, k0 = 0;

	while (list ? k0 < nl : k < nk) {
		const uint32_t *bl = list ? lst + k0 : sl ? ent + k0 : NULL;
		/* stage 1: the candidates' r^2 */
		const int n =
			list ? loops_stage_list(&B, &A, a, lst, nl, &k0, flags)
			: sl ? loops_stage_seam(&B, &A, &r->cells, a, lst, &k, &k0, &kend, flags)
			     : loops_stage_cells(&B, &A, a, nr, &k, &b0, flags);
		/* stage 2: the offsets of those inside the support */
		const int nb = neighbours_pack(B.r2s, n, h2, B.in);
		pairs += (uint64_t)nb;
		/* The packed pairs of this block go after the `carry` left from the previous one,
		 * so that lane l takes the particle's pairs l, l + 4, ...; after the last block
		 * the last group is filled up (stage 3b). */
		const int more = list ? k0 < nl : k < nk, tot = carry + nb;
		const int nv = more ? tot / LOOPS_LANES * LOOPS_LANES
				    : (tot + LOOPS_LANES - 1) / LOOPS_LANES * LOOPS_LANES;
		if (cohesion)
			loops_r_loop(&B, K, kt, carry, tot, 0, 0, 0u, eta2, 1, cc);
		else
			loops_stage_r(&B, K, kt, carry, tot, need_w, need_f, visc, eta2);
		if (index)
			loops_stage_index(&B, a, bl, list || sl, carry, nb, nv);
		else
			for (int i = tot; i < nv; i++)
				B.pw[i] = 0.0;
		/* stage 3c: the pair terms; density, pressure and Laplacian viscosity in one
		 * loop (loops_terms_main), each other term a loop of its own */
		if (flags & (LOOP_DENSITY | LOOP_FORCE)) {
			const int dens = (flags & LOOP_DENSITY) != 0;
			const int press = (flags & LOOP_FORCE) != 0;
			/* a copy of the loop per viscosity and pressure form (press: 1 or 2) */
#define LOOPS_MAIN(v, vw, pm)                                                                      \
	loops_terms_main(&S, &B, &A, nv, xl, va, d3, pa, rhoa, &r->k, m0, dens, pm, v, vw, mom)
#define LOOPS_MAIN_VISC(pm)                                                                        \
	do {                                                                                       \
		if ((visc == CONFIG_VISCOSITY_MULLER || visc == CONFIG_VISCOSITY_MORRIS) &&        \
		    noslip)                                                                        \
			LOOPS_MAIN(CONFIG_VISCOSITY_MULLER, P->v_noslip, pm);                      \
		else if (visc == CONFIG_VISCOSITY_MULLER || visc == CONFIG_VISCOSITY_MORRIS)       \
			LOOPS_MAIN(CONFIG_VISCOSITY_MULLER, NULL, pm);                             \
		else if (visc == CONFIG_VISCOSITY_ARTIFICIAL)                                      \
			LOOPS_MAIN(CONFIG_VISCOSITY_ARTIFICIAL, NULL, pm);                         \
		else                                                                               \
			LOOPS_MAIN(CONFIG_VISCOSITY_NONE, NULL, pm);                               \
	} while (0)
			if (corr)
				LOOPS_MAIN_VISC(2);
			else
				LOOPS_MAIN_VISC(press);
#undef LOOPS_MAIN_VISC
#undef LOOPS_MAIN
		}
		if (reg == LOOPS_REG_SHIFT && r->k.shift_rep > 0.0)
			loops_term_shift(&S, &B, &A, nv, xl, d3, 1, &r->k);
		else if (reg == LOOPS_REG_SHIFT)
			loops_term_shift(&S, &B, &A, nv, xl, d3, 0, &r->k);
		else if (reg == LOOPS_REG_XSPH)
			loops_term_xsph(&S, &B, &A, nv, d3, va, rhoa);
		else if (transport)
			loops_term_transport(&S, &B, &A, nv, xl, d3, va, rhoa, vola * vola, ua, tv);
		if (rate)
			loops_term_rate(&S, &B, &A, nv, xl, d3, va, rhoa, rate, r->k.g,
					r->k.diffusion_hydrostatic);
		if (flags & LOOP_ADAMI) {
			loops_term_adami(&S, &B, &A, nv, xl, d3);
			if (noslip)
				loops_term_noslip(&S, &B, &A, nv, d3);
		}
		if (flags & LOOP_NORMALS)
			loops_term_normals(&S, &B, &A, nv, xl, d3);
		if (flags & LOOP_SURFACE)
			loops_term_surface(&S, &B, &A, nv, xl, d3, na, rhoa,
					   r->cfg.surface_tension_coefficient,
					   2.0 * r->cfg.rest_density, nsurf);
		carry = more ? tot - nv : 0;
		loops_stage_carry(&B, nv, carry, index);
	}
	loops_stage_store(r, a, &S, mom, &e, inv_rhoa, flags);
	lanes[LOOPS_TERM_DENSITY] += S.n_density;
	lanes[LOOPS_TERM_PRESSURE] += S.n_pressure;
	lanes[visc == CONFIG_VISCOSITY_MORRIS ? LOOPS_TERM_MORRIS : LOOPS_TERM_MULLER] += S.n_lap;
	lanes[LOOPS_TERM_ARTIFICIAL] += S.n_artificial;
	lanes[LOOPS_TERM_CONTINUITY] += S.n_continuity;
	lanes[LOOPS_TERM_DIFFUSION] += S.n_diffusion;
	lanes[LOOPS_TERM_XSPH] += S.n_xsph;
	lanes[LOOPS_TERM_SHIFTING] += S.n_shifting;
	lanes[LOOPS_TERM_TRANSPORT] += S.n_transport;
	lanes[LOOPS_TERM_ADAMI] += S.n_adami;
	lanes[LOOPS_TERM_NOSLIP] += S.n_noslip;
	lanes[LOOPS_TERM_NORMALS] += S.n_normals;
	lanes[LOOPS_TERM_SURFACE] += S.n_surface;
	return pairs;
}

/* The neighbour ranges of cell ci, where the pass reads the cells (not lists, nor `seam`
 * lists). */
static ALWAYS_INLINE void loops_cell_ranges(const struct run *r, size_t ci, struct neighbours *nr,
					    const int seam, const unsigned flags)
{
	nr->n = 0;
	if (!(flags & LOOP_LIST) && !seam)
		neighbours_of_cell_index(&r->cells, ci, (flags & LOOP_3D) != 0, nr);
}

/* One cell of a traversal. Solid particles take only the density part (summation or
 * continuity), and only where fluid is near: a solid particle whose cell has no fluid in
 * reach is read by no fluid particle this step, so its summed density is set to rho0
 * (pressure 0) and its continuity rate to 0 instead. The fluid's sums are unchanged by this;
 * in a tank most wall particles are far from the water. A solid's summed density is
 * rho_wall (its solid neighbours' part, summed once: loops_wall_cell) plus its fluid
 * neighbours' part, summed here. */
static ALWAYS_INLINE uint64_t loops_cell_of(struct run *r, size_t ci, const struct loops_opts *o,
					    uint64_t *lanes, const int seam, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
	if (a0 == a1)
		return 0;
	struct particles *P = &r->parts;
	const uint8_t *kind = P->kind;
	/* the solids' gather: density (from fluid neighbours) or the plain continuity rate */
	const unsigned solid_flags = (flags & (LOOP_DENSITY | LOOP_3D | LOOP_INTO_NEXT | LOOP_LIST |
					       (3u << LOOP_KERNEL_SHIFT))) |
				     ((flags & LOOP_DENSITY) ? LOOP_FLUID_B : 0u);
	const struct loops_opts so = { 0u,   o->rate ? (unsigned)LOOPS_RATE_CONTINUITY : 0u,
				       0u,   0u,
				       NULL, 0u };
	struct neighbours nr;
	loops_cell_ranges(r, ci, &nr, seam, flags);
	const int near = c->fluid_near[ci];
	uint64_t pairs = 0;
	for (size_t a = a0; a < a1; a++) {
		if (kind[a] == PARTICLES_FLUID) {
			pairs += loops_gather(r, a, &nr, o, lanes, seam, flags);
			continue;
		}
		if (near && ((solid_flags & LOOP_DENSITY) || so.rate)) {
			pairs += loops_gather(r, a, &nr, &so, lanes, seam, solid_flags);
			continue;
		}
		if (solid_flags & LOOP_DENSITY)
			((flags & LOOP_INTO_NEXT) ? P->rho_next : P->rho)[a] = r->cfg.rest_density;
		if (so.rate)
			P->drho[a] = 0.0;
	}
	return pairs;
}

/* Every solid particle of (non-empty) cell ci gathers from its neighbours: the tail of the
 * wall density and Adami passes. */
static ALWAYS_INLINE uint64_t loops_cell_gather_solids(struct run *r, size_t ci,
						       const struct loops_opts *o, uint64_t *lanes,
						       const int seam, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const uint8_t *kind = r->parts.kind;
	struct neighbours nr;
	loops_cell_ranges(r, ci, &nr, seam, flags);
	uint64_t pairs = 0;
	for (size_t a = c->start[ci]; a < c->start[ci + 1]; a++)
		if (kind[a] != PARTICLES_FLUID)
			pairs += loops_gather(r, a, &nr, o, lanes, seam, flags);
	return pairs;
}

/* One cell of the pass that sums the solid neighbours' part of each solid particle's density
 * (rho_wall), through the cells whether or not lists are on; with o->cells only the cells it
 * marks (motion_mark: where moving walls change it and a traversal reads it). */
static ALWAYS_INLINE uint64_t loops_wall_cell(struct run *r, size_t ci, const struct loops_opts *o,
					      uint64_t *lanes, const unsigned flags)
{
	const struct cells *c = &r->cells;
	if (c->start[ci] == c->start[ci + 1] || (o->cells && !o->cells[ci]))
		return 0;
	return loops_cell_gather_solids(r, ci, o, lanes, 0, flags);
}

/* One cell of the Adami pass (walls.h): every solid particle gathers from its fluid
 * neighbours; where the cell has no fluid in reach, the value of the empty sums. With
 * no-slip every particle's viscous velocity (parts.v_noslip) is written: the fluid's own,
 * the solids' from eq. 23 (walls_noslip_velocity). */
static ALWAYS_INLINE uint64_t loops_adami_cell_of(struct run *r, size_t ci,
						  const struct loops_opts *o, uint64_t *lanes,
						  const int seam, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
	struct particles *P = &r->parts;
	const uint8_t *kind = P->kind;
	if (a0 == a1)
		return 0;
	const int dim = (flags & LOOP_3D) ? 3 : 2;
	/* no-slip: a fluid particle's viscous velocity is its own */
	if (o->noslip)
		for (size_t a = a0; a < a1; a++)
			if (kind[a] == PARTICLES_FLUID)
				for (int d = 0; d < dim; d++)
					P->v_noslip[d][a] = P->v[d][a];
	if (!c->fluid_near[ci]) {
		for (size_t a = a0; a < a1; a++)
			if (kind[a] != PARTICLES_FLUID) {
				P->p[a] = r->k.eos.p_background;
				P->rho[a] = r->cfg.rest_density;
				for (int d = 0; o->noslip && d < dim; d++)
					P->v_noslip[d][a] = P->v[d][a];
			}
		return 0;
	}
	return loops_cell_gather_solids(r, ci, o, lanes, seam, flags);
}

/* One cell of a surface-tension pass (surface.h): every fluid particle gathers from its
 * fluid neighbours; solid particles' normals are 0. */
static ALWAYS_INLINE uint64_t loops_surface_cell_of(struct run *r, size_t ci,
						    const struct loops_opts *o, uint64_t *lanes,
						    const int seam, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
	struct particles *P = &r->parts;
	const uint8_t *kind = P->kind;
	if (a0 == a1)
		return 0;
	struct neighbours nr;
	loops_cell_ranges(r, ci, &nr, seam, flags);
	uint64_t pairs = 0;
	for (size_t a = a0; a < a1; a++) {
		if (kind[a] == PARTICLES_FLUID)
			pairs += loops_gather(r, a, &nr, o, lanes, seam, flags);
		else if (flags & LOOP_NORMALS)
			for (int d = 0; d < ((flags & LOOP_3D) ? 3 : 2); d++)
				P->n_surf[d][a] = 0.0;
	}
	return pairs;
}

/* Cells or lists: each pass that reads the lists gets its own copy of the cell loop for them
 * (LOOP_LIST a constant in each), one branch per cell. As one copy with the choice at run
 * time the list traversals ran 8 % longer (measured on the make bench-peer scene). A cell at
 * a periodic seam reads its seam lists (verlet.h) through a third copy, of the ranges' loop
 * (whose pair terms already take a shifted position per segment), in a function of its own,
 * `seam_fn`, called once per seam cell: inlined beside the other two it made GCC compile
 * the lists' copy into 1.9 % more instructions (callgrind, the 3D dam break with lists). The
 * wall density pass always reads the cells. */
#define LOOPS_LISTS_OR_CELLS(cell_of, r, ci, o, lanes, flags, seam_fn)                             \
	(!(r)->verlet.on                    ? cell_of(r, ci, o, lanes, 0, flags)                   \
	 : neighbours_seam(&(r)->cells, ci) ? seam_fn(r, ci, o, lanes)                             \
					    : cell_of(r, ci, o, lanes, 0, (flags) | LOOP_LIST))

/* The instantiations: one per pass, dimension and kernel, the optional terms chosen at run
 * time inside (struct loops_opts). Each holds its own parallel loop, so that the body OpenMP
 * outlines from it sees `flags` as a constant (a parallel region in a shared inline function
 * would be outlined once, with the flags as a run-time value). The lanes of each term and the
 * threads that ran are summed by reductions of integers: the same for any schedule. */
#define LOOPS_FLAGS_density (LOOP_DENSITY)
#define LOOPS_FLAGS_force (LOOP_FORCE)
#define LOOPS_FLAGS_rate 0u /* the continuity rate alone (loops_rate: o->rate) */
#define LOOPS_FLAGS_fused (LOOP_DENSITY | LOOP_INTO_NEXT | LOOP_FORCE)
#define LOOPS_FLAGS_wall (LOOP_DENSITY | LOOP_SOLID_B)
#define LOOPS_FLAGS_adami (LOOP_ADAMI | LOOP_FLUID_B)
#define LOOPS_FLAGS_normals (LOOP_NORMALS | LOOP_FLUID_B)
#define LOOPS_FLAGS_surface (LOOP_SURFACE | LOOP_FLUID_B)
/* Each pass's cell function (LOOPS_CELL_*) and its copy for seam cells (LOOPS_SEAM_*). */
#define LOOPS_CELL_density(...) LOOPS_LISTS_OR_CELLS(loops_cell_of, __VA_ARGS__)
#define LOOPS_CELL_force(...) LOOPS_LISTS_OR_CELLS(loops_cell_of, __VA_ARGS__)
#define LOOPS_CELL_rate(...) LOOPS_LISTS_OR_CELLS(loops_cell_of, __VA_ARGS__)
#define LOOPS_CELL_fused(...) LOOPS_LISTS_OR_CELLS(loops_cell_of, __VA_ARGS__)
#define LOOPS_CELL_wall(r, ci, o, lanes, flags, seam_fn) loops_wall_cell(r, ci, o, lanes, flags)
#define LOOPS_CELL_adami(...) LOOPS_LISTS_OR_CELLS(loops_adami_cell_of, __VA_ARGS__)
#define LOOPS_CELL_normals(...) LOOPS_LISTS_OR_CELLS(loops_surface_cell_of, __VA_ARGS__)
#define LOOPS_CELL_surface(...) LOOPS_LISTS_OR_CELLS(loops_surface_cell_of, __VA_ARGS__)
#define LOOPS_SEAM_density(r, ci, o, lanes, flags) loops_cell_of(r, ci, o, lanes, 1, flags)
#define LOOPS_SEAM_force LOOPS_SEAM_density
#define LOOPS_SEAM_rate LOOPS_SEAM_density
#define LOOPS_SEAM_fused LOOPS_SEAM_density
#define LOOPS_SEAM_adami(r, ci, o, lanes, flags) loops_adami_cell_of(r, ci, o, lanes, 1, flags)
#define LOOPS_SEAM_normals(r, ci, o, lanes, flags) loops_surface_cell_of(r, ci, o, lanes, 1, flags)
#define LOOPS_SEAM_surface LOOPS_SEAM_normals
/* the wall pass reads no lists: its seam copy is never called (LOOPS_CELL_wall), and the
 * compiler drops it */
#define LOOPS_SEAM_wall(r, ci, o, lanes, flags) loops_wall_cell(r, ci, o, lanes, flags)
#define LOOPS_FLAGS_OF(pass, d, k)                                                                 \
	(LOOPS_FLAGS_##pass | ((d) == 3 ? LOOP_3D : 0u) | ((unsigned)(k) << LOOP_KERNEL_SHIFT))
/* clang-format off */
#define LOOPS_SEAM_DEF(pass, d, k)                                                                 \
	static __attribute__((noinline, unused)) uint64_t loops_##pass##_##d##_##k##_seam(         \
		struct run *r, size_t ci, const struct loops_opts *o, uint64_t *lanes)             \
	{                                                                                          \
		return LOOPS_SEAM_##pass(r, ci, o, lanes, LOOPS_FLAGS_OF(pass, d, k));             \
	}
#define LOOPS_DEF(pass, d, k)                                                                      \
	LOOPS_SEAM_DEF(pass, d, k)                                                                 \
	static uint64_t loops_##pass##_##d##_##k(struct run *r, const struct loops_opts *o,        \
						 struct loops_pass_stats *ps)                      \
	{                                                                                          \
		const size_t nc = r->cells.n_cells;                                                \
		const int par = r->parts.n_active > r->par_min_items / 8;                          \
		uint64_t pairs = 0, lanes[LOOPS_TERM_N] = { 0 };                                   \
		int threads = 1;                                                                   \
		_Pragma("omp parallel for schedule(dynamic, 8) reduction(+ : pairs, lanes[:LOOPS_TERM_N]) reduction(max : threads) if (par)") \
		for (size_t ci = 0; ci < nc; ci++) {                                               \
			threads = omp_get_num_threads();                                           \
			pairs += LOOPS_CELL_##pass(r, ci, o, lanes, LOOPS_FLAGS_OF(pass, d, k),    \
						   loops_##pass##_##d##_##k##_seam);               \
		}                                                                                  \
		ps->threads = threads;                                                             \
		for (int t = 0; t < LOOPS_TERM_N; t++)                                             \
			ps->lanes[t] = lanes[t];                                                   \
		return pairs;                                                                      \
	}
/* Every instantiation of one dimension and kernel, and its table entry
 * (src/loops_<d>d_k<k>.c: one file each, so that the eight compile in parallel). */
#define LOOPS_INSTANTIATE(d, k)                                                                    \
	LOOPS_DEF(density, d, k)                                                                   \
	LOOPS_DEF(force, d, k)                                                                     \
	LOOPS_DEF(rate, d, k)                                                                      \
	LOOPS_DEF(fused, d, k)                                                                     \
	LOOPS_DEF(wall, d, k)                                                                      \
	LOOPS_DEF(adami, d, k)                                                                     \
	LOOPS_DEF(normals, d, k)                                                                   \
	LOOPS_DEF(surface, d, k)                                                                   \
	const struct loops_passes loops_passes_##d##_k##k = {                                      \
		loops_density_##d##_##k, loops_force_##d##_##k,   loops_rate_##d##_##k,            \
		loops_fused_##d##_##k,	 loops_wall_##d##_##k,	  loops_adami_##d##_##k,           \
		loops_normals_##d##_##k, loops_surface_##d##_##k };
/* clang-format on */

/* The passes of one dimension and kernel. */
struct loops_pass_stats {
	int threads;                  /* threads that ran the pass */
	uint64_t lanes[LOOPS_TERM_N]; /* lanes each term ran over (loops.h) */
};
typedef uint64_t (*loops_fn)(struct run *r, const struct loops_opts *o,
			     struct loops_pass_stats *ps);
struct loops_passes {
	loops_fn density, force, rate, fused, wall, adami, normals, surface;
};
#define LOOPS_DECLARE(d, k) extern const struct loops_passes loops_passes_##d##_k##k;
LOOPS_DECLARE(2, 0)
LOOPS_DECLARE(2, 1)
LOOPS_DECLARE(2, 2)
LOOPS_DECLARE(2, 3)
LOOPS_DECLARE(3, 0)
LOOPS_DECLARE(3, 1)
LOOPS_DECLARE(3, 2)
LOOPS_DECLARE(3, 3)

#endif
