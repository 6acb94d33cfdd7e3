/* loops_body.h: the one body of the density and force traversals over the linked cells, and
 * the macros that instantiate it (loops_<d>d_k<k>.c, one file per dimension and kernel;
 * dispatched by loops.c).
 *
 * For kernel W (physics.kernel, include/kernel.h) with grad_a W_ab = F(r) x_ab:
 *   density    rho_a = sum_b m_b W(r_ab)                       (Müller et al. 2003, eq. 3)
 *   pressure   a_a  -= sum_b m_b (p_a + p_b) / (2 rho_a rho_b) grad W_ab        (eq. 10)
 *              (physics.pressure_form: symmetric drops the 1/2, see docs/physics.md)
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
 *   shifting   grad C_a = sum_b V_b grad W_ab, 0 where sum_b V_b W_ab < threshold
 * with hs = h/2 the smoothing length and rho_ab the mean density. Every pair term is
 * antisymmetric in a and b, so linear momentum is conserved (tests/test_loops.c). */
#ifndef SPH_LOOPS_BODY_H
#define SPH_LOOPS_BODY_H

#include "loops.h"

#include <math.h>
#include <string.h>

#include "log.h"
#include "neighbours.h"
#include "run.h"

enum {
	LOOP_DENSITY = 1u << 0, /* accumulate density */
	LOOP_FORCE = 1u << 1,   /* pressure force, viscosity, external forces */
	LOOP_3D = 1u << 3,
	LOOP_INTO_NEXT = 1u << 4, /* density goes to rho_next (fused) instead of rho */
	/* a solid particle's density from its two parts (particles.h, rho_wall): */
	LOOP_FLUID_B = 1u << 5, /* the fluid neighbours only, and rho_wall added */
	LOOP_SOLID_B = 1u << 6, /* the solid neighbours only, into rho_wall */
	LOOP_KERNEL_SHIFT = 8,    /* bits 8-9: KERNEL_* */
	LOOP_VISC_SHIFT = 10,     /* bits 10-11: CONFIG_VISCOSITY_* */
	LOOP_RATE_SHIFT = 12,     /* bits 12-13: LOOPS_RATE_* (continuity density) */
	LOOP_REG_SHIFT = 14,      /* bits 14-15: LOOPS_REG_* (XSPH or shifting) */
};
#define LOOP_KERNEL(f) (((f) >> LOOP_KERNEL_SHIFT) & 3u)
#define LOOP_VISC(f) (((f) >> LOOP_VISC_SHIFT) & 3u)
#define LOOP_RATE(f) (((f) >> LOOP_RATE_SHIFT) & 3u)
#define LOOP_REG(f) (((f) >> LOOP_REG_SHIFT) & 3u)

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

/* The one loop body: particle a gathers from every neighbour b. `flags` is a compile-time
 * constant in each instantiation below, so the branches on it fold away. */
static ALWAYS_INLINE uint64_t loops_gather(struct run *r, size_t a, const struct neighbours *nr,
					   const uint32_t *lst, size_t nl, const unsigned flags)
{
	struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const int kt = (int)LOOP_KERNEL(flags);
	const unsigned vt = LOOP_VISC(flags), rate = LOOP_RATE(flags), reg = LOOP_REG(flags);
	const int d3 = (flags & LOOP_3D) != 0;
	const double *restrict x = P->x[0], *restrict y = P->x[1];
	const double *restrict z = d3 ? P->x[2] : P->x[0];
	const double *restrict vx = P->v[0], *restrict vy = P->v[1];
	const double *restrict vz = d3 ? P->v[2] : P->v[0];
	/* The fused loop's forces use the density predicted for the current positions. */
	const double *restrict rho = (flags & LOOP_INTO_NEXT) ? P->rho_star : P->rho;
	/* 1 / rho of every particle, filled by loops_inverse_density before a pass that needs it
	 * (in the reorder scratch, free outside the cell sort): one division per particle, not
	 * per pair, and the same quotient bit for bit */
	const double *restrict inv_rho = (const double *)P->scratch;
	const double *restrict pr = P->p, *restrict m = P->m;
	const uint8_t *restrict kind = P->kind;
	const double h2 = K->h2, pf = r->k.p_factor;
	const double hs = 0.5 * K->h, eta2 = 0.01 * hs * hs;
	const double *g = r->k.g;
	const double hfac = r->k.diffusion_hydrostatic;
	const double av_ac = r->k.av_alpha_c, av_beta = r->k.av_beta;

	const double vxa = vx[a], vya = vy[a], vza = d3 ? vz[a] : 0.0;
	const double pa = (flags & LOOP_FORCE) ? pr[a] : 0.0;
	const double rhoa = (flags & LOOP_FORCE) || rate ? rho[a] : 1.0;
	const double inv_rhoa = (flags & LOOP_FORCE) ? 1.0 / rhoa : 0.0;
	/* the sums, one per lane (added in a fixed order at the end) */
	const loops_v zero = loops_splat(0.0);
	loops_v rho_v = zero, ax_v = zero, ay_v = zero, az_v = zero;
	loops_v vsx_v = zero, vsy_v = zero, vsz_v = zero, avx_v = zero, avy_v = zero, avz_v = zero;
	loops_v drho_v = zero, diff_v = zero;                            /* continuity, diffusion */
	loops_v rgx_v = zero, rgy_v = zero, rgz_v = zero, shep_v = zero; /* XSPH or shifting */
	uint64_t pairs = 0;

	/* In blocks of at most LOOPS_BLOCK candidates, taken from the ranges in order: stage 1
	 * computes r^2 of every candidate (a loop the compiler vectorises, one store per
	 * candidate), stage 2 packs the block offsets of those inside the support without a
	 * branch, stage 3 runs the pair terms over them. Most candidates of the 27 cells lie
	 * outside the support sphere (about 85 % in 3D), so the test runs as straight-line code
	 * and the pair terms never mispredict on it. A block is a list of segments (a range or
	 * the part of one that fits): offset j of segment s is particle seg_b[s] + j - seg_j[s],
	 * and seg_x.. hold particle a's position shifted for that range. The pairs are visited in
	 * the order of one loop over the ranges, with the same offsets, so the sums are the same
	 * bit for bit. */
	enum { SEGS = sizeof nr->lo / sizeof nr->lo[0] + 2 };
	double r2s[LOOPS_BLOCK];
	int in[LOOPS_BLOCK + 8]; /* neighbours_pack may write 8 past the packed ones */
	int seg_j[SEGS];
	/* stage 3a's results per packed candidate: r^2 (pk2), W, F, the viscous Laplacian */
	double pk2[LOOPS_BLOCK + LOOPS_LANES], pw[LOOPS_BLOCK + LOOPS_LANES];
	double pF[LOOPS_BLOCK + LOOPS_LANES], plap[LOOPS_BLOCK + LOOPS_LANES];
	/* stage 3b's: the particle and the segment of each */
	size_t pb[LOOPS_BLOCK + LOOPS_LANES];
	int psg[LOOPS_BLOCK + LOOPS_LANES];
	const int need_w = (flags & LOOP_DENSITY) || reg;
	const int need_f = (flags & LOOP_FORCE) || rate;
	const int need_r = (kernel_w_needs_r(kt) && need_w) || need_f;
	/* A density sum alone, all masses equal: m_b is the same in every lane, so the lanes
	 * add m0 W without the packed pairs' indices (stage 3b) or a gather, the same operations
	 * on the same values as the general path (the same bits). */
	const double m0 = r->k.m_uniform;
	const int dens_m0 = !need_f && !reg && m0 > 0.0;
	size_t seg_b[SEGS];
	/* and LOOPS_LANES - 1 slots for the pairs carried from one block to the next */
	double seg_x[SEGS + LOOPS_LANES], seg_y[SEGS + LOOPS_LANES], seg_z[SEGS + LOOPS_LANES];
	double tmp_x[LOOPS_LANES], tmp_y[LOOPS_LANES], tmp_z[LOOPS_LANES];
	int carry = 0;
	int k = 0;
	size_t b0 = nr->n > 0 ? nr->lo[0] : 0, k0 = 0;
	const uint32_t *bl = lst;
	while (lst ? k0 < nl : k < nr->n) {
		int n = 0, ns = 0;
		if (lst) {
			/* Verlet list (verlet.h): the block is the next LOOPS_BLOCK entries of
			 * particle a's list, one segment without a shift */
			n = nl - k0 < LOOPS_BLOCK ? (int)(nl - k0) : LOOPS_BLOCK;
			bl = lst + k0;
			k0 += (size_t)n;
			const double xa = x[a], ya = y[a], za = d3 ? z[a] : 0.0;
			seg_j[0] = 0;
			seg_b[0] = 0;
			seg_x[0] = xa;
			seg_y[0] = ya;
			seg_z[0] = za;
			ns = 1;
#pragma omp simd
			for (int j = 0; j < n; j++) {
				const size_t b = bl[j];
				const double cx = xa - x[b], cy = ya - y[b];
				const double cz = d3 ? za - z[b] : 0.0;
				const double d2 = cx * cx + cy * cy + cz * cz;
				r2s[j] = loops_kind_ok(flags, kind[b]) ? d2 : INFINITY;
			}
		}
		while (!lst && k < nr->n && n < LOOPS_BLOCK) {
			/* The range's shift moves particle a instead of each b (neighbours.h). */
			const double xa = x[a] - nr->shift[k][0], ya = y[a] - nr->shift[k][1];
			const double za = d3 ? z[a] - nr->shift[k][2] : 0.0;
			const size_t hi = nr->hi[k], room = (size_t)(LOOPS_BLOCK - n);
			const int len = (int)(hi - b0 < room ? hi - b0 : room);
			seg_j[ns] = n;
			seg_b[ns] = b0;
			seg_x[ns] = xa;
			seg_y[ns] = ya;
			seg_z[ns] = za;
			ns++;
			const double *restrict xb = x + b0, *restrict yb = y + b0,
					       *restrict zb = z + b0;
			const uint8_t *restrict kb = kind + b0;
			double *restrict pr2 = r2s + n;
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
		seg_j[ns] = n; /* the end of the last segment */
		const int nb = neighbours_pack(r2s, n, h2, in);
		pairs += (uint64_t)nb;
		/* The packed pairs of this block go after the `carry` left from the previous one
		 * (below), so that lane l takes the particle's pairs l, l + 4, ... however the
		 * candidates were split into blocks (lists and cells give the same sums). */
		const int more = lst ? k0 < nl : k < nr->n, tot = carry + nb;
		const int nv = more ? tot / LOOPS_LANES * LOOPS_LANES
				    : (tot + LOOPS_LANES - 1) / LOOPS_LANES * LOOPS_LANES;
		/* Stage 3a: the terms that depend on r alone (r, W, F, the viscous Laplacian) for
		 * every packed candidate, in a loop the compiler vectorises: the square root, the
		 * kernel's division and its piecewise select leave the pair loop. F and the
		 * Laplacian are 0 at r = 0 (the particle itself, or a coincident one: no
		 * direction), which removes every force term of such a pair. */
		for (int i = 0; i < nb; i++)
			pk2[carry + i] = r2s[in[i]];
#pragma omp simd
		for (int i = carry; i < tot; i++) {
			const double r2 = pk2[i];
			const double rr = need_r ? sqrt(r2) : 0.0;
			if (need_w)
				pw[i] = kernel_w_r(K, kt, r2, rr);
			if (need_f) {
				const double F = kernel_f(K, kt, rr);
				pF[i] = r2 > 0.0 ? F : 0.0;
				if (vt == CONFIG_VISCOSITY_MULLER)
					plap[i] = r2 > 0.0 ? kernel_lap(K, kt, rr) : 0.0;
				else if (vt == CONFIG_VISCOSITY_MORRIS)
					plap[i] = r2 > 0.0 ? -2.0 * F * r2 / (r2 + eta2) : 0.0;
			}
		}
		/* Stage 3b: each packed candidate's particle and segment; after the last block
		 * the last group of lanes is filled up with particle a itself at W = F = 0,
		 * whose every term is 0. */
		if (dens_m0) {
			for (int i = tot; i < nv; i++)
				pw[i] = 0.0;
		} else {
			int sg = 0;
			for (int i = 0; i < nb; i++) {
				const int j = in[i];
				/* offsets rise: the segments are passed in order */
				while (j >= seg_j[sg + 1])
					sg++;
				pb[carry + i] =
					lst ? (size_t)bl[j] : seg_b[sg] + (size_t)(j - seg_j[sg]);
				psg[carry + i] = sg;
			}
			for (int i = tot; i < nv; i++) {
				pb[i] = a;
				psg[i] = 0;
				pk2[i] = pw[i] = pF[i] = plap[i] = 0.0;
			}
		}
		/* Stage 3c: the pair terms, LOOPS_LANES pairs at a time (loops_v: the lanes are
		 * the same in every build, see its comment). */
		if (dens_m0) {
			const loops_v mv = loops_splat(m0);
			for (int i = 0; i < nv; i += LOOPS_LANES)
				rho_v += mv * loops_load(pw + i);
		}
		for (int i = 0; i < (dens_m0 ? 0 : nv); i += LOOPS_LANES) {
			const size_t *ib = pb + i;
			const int *is = psg + i;
			const loops_v xs = lst ? loops_splat(seg_x[0]) : loops_pick(seg_x, is);
			const loops_v ys = lst ? loops_splat(seg_y[0]) : loops_pick(seg_y, is);
			const loops_v zs = !d3 ? zero : lst ? loops_splat(seg_z[0]) : loops_pick(seg_z, is);
			const loops_v dx = xs - loops_gather4(x, ib), dy = ys - loops_gather4(y, ib);
			const loops_v dz = d3 ? zs - loops_gather4(z, ib) : zero;
			const loops_v r2 = loops_load(pk2 + i);
			const loops_v w = need_w ? loops_load(pw + i) : zero;
			const loops_v mb = loops_gather4(m, ib);
			if (flags & LOOP_DENSITY)
				rho_v += mb * w;
			const loops_v rhob = loops_gather4(rho, ib); /* (dropped where unused) */
			if (reg == LOOPS_REG_SHIFT) /* Shepard sum, the particle itself included */
				shep_v += mb / rhob * w;
			if (!need_f)
				continue;
			const loops_v inv_rhob = loops_gather4(inv_rho, ib);
			const loops_v F = loops_load(pF + i);
			const loops_v vbx = loops_gather4(vx, ib), vby = loops_gather4(vy, ib);
			const loops_v vbz = d3 ? loops_gather4(vz, ib) : zero;
			/* v_ab . x_ab: continuity and artificial viscosity */
			const loops_v vdotx =
				(vxa - vbx) * dx + (vya - vby) * dy + (d3 ? (vza - vbz) * dz : zero);
			if (rate) {
				/* drho_a/dt = sum_b m_b v_ab . grad_a W_ab (Monaghan 1992) */
				drho_v += mb * F * vdotx;
				if (rate == LOOPS_RATE_DIFFUSION) {
					/* delta-SPH (Molteni & Colagrossi 2009), fluid pairs
					 * only; hfac != 0 subtracts the hydrostatic density
					 * difference (Fourtakas et al. 2019, linearised). */
					const loops_v dr = rhob - rhoa + hfac * (g[0] * dx + g[1] * dy +
										(d3 ? g[2] * dz : zero));
					diff_v += loops_fluid4(kind, ib) * mb * inv_rhob * dr * F;
				}
			}
			if (reg == LOOPS_REG_XSPH) {
				/* XSPH (Monaghan 1989): fluid neighbours at r > 0 only */
				const loops_v s = loops_and(loops_fluid4(kind, ib) * 2.0 * mb /
								    (rhoa + rhob) * w,
							    r2 > 0.0);
				rgx_v += s * (vbx - vxa);
				rgy_v += s * (vby - vya);
				if (d3)
					rgz_v += s * (vbz - vza);
			} else if (reg == LOOPS_REG_SHIFT) {
				/* grad C_a = sum_b V_b grad_a W_ab (Lind et al. 2012) */
				const loops_v s = mb * inv_rhob * F;
				rgx_v += s * dx;
				rgy_v += s * dy;
				if (d3)
					rgz_v += s * dz;
			}
			if (!(flags & LOOP_FORCE))
				continue;
			const loops_v s = -mb * (pa + loops_gather4(pr, ib)) * pf * inv_rhob * F;
			ax_v += s * dx;
			ay_v += s * dy;
			if (d3)
				az_v += s * dz;
			if (vt == CONFIG_VISCOSITY_MULLER || vt == CONFIG_VISCOSITY_MORRIS) {
				const loops_v sv = mb * inv_rhob * loops_load(plap + i);
				vsx_v += sv * (vbx - vxa);
				vsy_v += sv * (vby - vya);
				if (d3)
					vsz_v += sv * (vbz - vza);
			} else if (vt == CONFIG_VISCOSITY_ARTIFICIAL) {
				/* Pi_ab acts on approaching pairs only (v_ab . x_ab < 0): every lane
				 * computes it and a mask keeps it where that holds. With
				 * D = r^2 + 0.01 hs^2, mu_ab = hs v_ab.x_ab / D and
				 * -alpha c0 mu + beta mu^2 = hs v.x (beta hs v.x - alpha c0 D) / D^2:
				 * one division. */
				const loops_v D = r2 + eta2, hv = hs * vdotx;
				const loops_v pi = hv * (av_beta * hv - av_ac * D) /
						   (D * D * (0.5 * (rhoa + rhob)));
				const loops_v sa = loops_and(-mb * pi * F, vdotx < 0.0);
				avx_v += sa * dx;
				avy_v += sa * dy;
				if (d3)
					avz_v += sa * dz;
			}
		}
		/* The pairs past the last full group wait for the next block, at the front; the
		 * shifted positions of their segments go to the slots past this block's. */
		const int rest = more ? tot - nv : 0;
		for (int t = 0; t < rest; t++) {
			const int e = nv + t;
			pk2[t] = pk2[e];
			pw[t] = pw[e];
			pF[t] = pF[e];
			plap[t] = plap[e];
		}
		for (int t = 0; t < (dens_m0 ? 0 : rest); t++) {
			const int e = nv + t, sl = SEGS + t;
			pb[t] = pb[e];
			tmp_x[t] = seg_x[psg[e]];
			tmp_y[t] = seg_y[psg[e]];
			tmp_z[t] = seg_z[psg[e]];
			psg[t] = sl;
		}
		for (int t = 0; t < (dens_m0 ? 0 : rest); t++) {
			seg_x[SEGS + t] = tmp_x[t];
			seg_y[SEGS + t] = tmp_y[t];
			seg_z[SEGS + t] = tmp_z[t];
		}
		carry = rest;
	}

	const double rho_sum = loops_hsum(rho_v), drho = loops_hsum(drho_v);
	const double diff = loops_hsum(diff_v), shep = loops_hsum(shep_v);
	double rgx = loops_hsum(rgx_v), rgy = loops_hsum(rgy_v), rgz = loops_hsum(rgz_v);
	const double ax = loops_hsum(ax_v), ay = loops_hsum(ay_v), az = loops_hsum(az_v);
	const double vsx = loops_hsum(vsx_v), vsy = loops_hsum(vsy_v), vsz = loops_hsum(vsz_v);
	const double avx = loops_hsum(avx_v), avy = loops_hsum(avy_v), avz = loops_hsum(avz_v);
	if (flags & LOOP_SOLID_B)
		P->rho_wall[a] = rho_sum;
	else if (flags & LOOP_DENSITY) {
		const double sum = (flags & LOOP_FLUID_B) ? P->rho_wall[a] + rho_sum : rho_sum;
		if (flags & LOOP_INTO_NEXT)
			P->rho_next[a] = sum;
		else
			P->rho[a] = sum;
	}
	if (rate)
		P->drho[a] =
			drho + (rate == LOOPS_RATE_DIFFUSION ? r->k.diffusion_coef * diff : 0.0);
	if (reg == LOOPS_REG_SHIFT && shep < r->k.shift_threshold)
		rgx = rgy = rgz = 0.0; /* near a free surface: not shifted (docs/physics.md) */
	if (reg) {
		const double c = reg == LOOPS_REG_XSPH ? r->k.xsph_eps : 1.0;
		P->reg[0][a] = c * rgx;
		P->reg[1][a] = c * rgy;
		if (d3)
			P->reg[2][a] = c * rgz;
	}
	if (flags & LOOP_FORCE) {
		const double mu = r->k.mu;
		/* pressure: the pair sum carries 1/rho_b, the 1/rho_a factor is applied here */
		double fx = ax * inv_rhoa, fy = ay * inv_rhoa, fz = az * inv_rhoa;
		if (vt == CONFIG_VISCOSITY_MULLER || vt == CONFIG_VISCOSITY_MORRIS) {
			fx += mu * inv_rhoa * vsx;
			fy += mu * inv_rhoa * vsy;
			fz += mu * inv_rhoa * vsz;
		} else if (vt == CONFIG_VISCOSITY_ARTIFICIAL) {
			fx += avx;
			fy += avy;
			fz += avz;
		}
		P->a[0][a] = fx + g[0];
		P->a[1][a] = fy + g[1];
		if (d3)
			P->a[2][a] = fz + g[2];
	}
	return pairs;
}

/* One cell of a traversal. Solid particles take only the density part (summation or
 * continuity), and only where fluid is near: a solid particle whose cell has no fluid in
 * reach is read by no fluid particle this step, so its summed density is set to rho0
 * (pressure 0) and its continuity rate to 0 instead. The fluid's sums are unchanged by this;
 * in a tank most wall particles are far from the water. A solid's summed density is
 * rho_wall (its solid neighbours' part, summed once: loops_wall_cell) plus its fluid
 * neighbours' part, summed here. */
static ALWAYS_INLINE uint64_t loops_cell(struct run *r, size_t ci, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
	if (a0 == a1)
		return 0;
	struct particles *P = &r->parts;
	const uint8_t *kind = P->kind;
	const unsigned rate = LOOP_RATE(flags) ? (unsigned)LOOPS_RATE_CONTINUITY : 0u;
	const unsigned solid_flags =
		(flags & (LOOP_DENSITY | LOOP_3D | LOOP_INTO_NEXT | (3u << LOOP_KERNEL_SHIFT))) |
		(rate << LOOP_RATE_SHIFT) | ((flags & LOOP_DENSITY) ? LOOP_FLUID_B : 0u);
	/* with a Verlet list, particle a's entries instead of the cell's ranges (not needed) */
	const struct verlet *vl = &r->verlet;
	const uint32_t *lst = vl->on ? vl->list : NULL;
	struct neighbours nr;
	nr.n = 0;
	if (!lst)
		neighbours_of_cell_index(c, ci, (flags & LOOP_3D) != 0, &nr);
	const int near = c->fluid_near[ci];
	uint64_t pairs = 0;
	for (size_t a = a0; a < a1; a++) {
		const uint32_t *la = lst ? lst + vl->start[a] : NULL;
		const size_t nla = lst ? vl->len[a] : 0;
		if (kind[a] == PARTICLES_FLUID) {
			pairs += loops_gather(r, a, &nr, la, nla, flags);
			continue;
		}
		if (near && ((solid_flags & LOOP_DENSITY) || rate)) {
			pairs += loops_gather(r, a, &nr, la, nla, solid_flags);
			continue;
		}
		if (solid_flags & LOOP_DENSITY)
			((flags & LOOP_INTO_NEXT) ? P->rho_next : P->rho)[a] = r->cfg.rest_density;
		if (rate)
			P->drho[a] = 0.0;
	}
	return pairs;
}

/* One cell of the pass that sums the solid neighbours' part of each solid particle's density
 * (rho_wall), through the cells whether or not lists are on. */
static ALWAYS_INLINE void loops_wall_cell(struct run *r, size_t ci, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const uint8_t *kind = r->parts.kind;
	const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
	if (a0 == a1)
		return;
	struct neighbours nr;
	neighbours_of_cell_index(c, ci, (flags & LOOP_3D) != 0, &nr);
	for (size_t a = a0; a < a1; a++)
		if (kind[a] != PARTICLES_FLUID)
			loops_gather(r, a, &nr, NULL, 0, flags);
}

/* The instantiations: every combination of pass, dimension, kernel, viscosity, density rate
 * (force pass only) and regularisation, picked once per pass from a table. Each holds its own
 * parallel loop, so that the body OpenMP outlines from it sees `flags` as a constant (a
 * parallel region in a shared inline function would be outlined once, with the flags as a
 * run-time value). The name is loops_<pass>_<dim>_<kernel>_<viscosity>_<rate>_<reg>. */
/* clang-format off */
#define LOOPS_FLAGS_density LOOP_DENSITY
#define LOOPS_FLAGS_force LOOP_FORCE
#define LOOPS_FLAGS_fused (LOOP_DENSITY | LOOP_INTO_NEXT | LOOP_FORCE)
#define LOOPS_DEF(mode, d, k, v, c, g)                                                             \
	static uint64_t loops_##mode##_##d##_##k##_##v##_##c##_##g(struct run *r)                  \
	{                                                                                          \
		const size_t nc = r->cells.n_cells;                                                \
		const int par = r->parts.n_active > SPH_OMP_MIN_ITEMS / 8;                         \
		uint64_t pairs = 0;                                                                \
		_Pragma("omp parallel for schedule(dynamic, 8) reduction(+ : pairs) if (par)")    \
		for (size_t ci = 0; ci < nc; ci++)                                                 \
			pairs += loops_cell(r, ci,                                                 \
					    LOOPS_FLAGS_##mode | ((d) == 3 ? LOOP_3D : 0u) |       \
						    ((unsigned)(k) << LOOP_KERNEL_SHIFT) |         \
						    ((unsigned)(v) << LOOP_VISC_SHIFT) |           \
						    ((unsigned)(c) << LOOP_RATE_SHIFT) |           \
						    ((unsigned)(g) << LOOP_REG_SHIFT));            \
		return pairs;                                                                      \
	}
/* Each LOOPS_X_* macro expands `X(args..., i)` for every value i of one axis. */
#define LOOPS_EACH_REG(X, m, d, k, v, c) X(m, d, k, v, c, 0) X(m, d, k, v, c, 1) X(m, d, k, v, c, 2)
#define LOOPS_EACH_RATE(X, m, d, k, v)                                                             \
	LOOPS_EACH_REG(X, m, d, k, v, 0) LOOPS_EACH_REG(X, m, d, k, v, 1)                          \
	LOOPS_EACH_REG(X, m, d, k, v, 2)
#define LOOPS_EACH_VISC(X, Y, m, d, k) Y(X, m, d, k, 0) Y(X, m, d, k, 1) Y(X, m, d, k, 2)       \
	Y(X, m, d, k, 3)
#define LOOPS_RATE0(X, m, d, k, v) LOOPS_EACH_REG(X, m, d, k, v, 0)
typedef uint64_t (*loops_fn)(struct run *r);
typedef void (*loops_wall_fn)(struct run *r);
/* The tables, in the same nesting: [viscosity][rate][reg] */
#define LOOPS_NAME(m, d, k, v, c, g) loops_##m##_##d##_##k##_##v##_##c##_##g,
#define LOOPS_ROW_REG(m, d, k, v, c) { LOOPS_EACH_REG(LOOPS_NAME, m, d, k, v, c) },
#define LOOPS_ROW_RATE(m, d, k, v) { LOOPS_ROW_REG(m, d, k, v, 0) LOOPS_ROW_REG(m, d, k, v, 1)   \
	LOOPS_ROW_REG(m, d, k, v, 2) },
#define LOOPS_ROW_RATE0(m, d, k, v) { LOOPS_ROW_REG(m, d, k, v, 0) },
#define LOOPS_ROW_VISC(Y, m, d, k) { Y(m, d, k, 0) Y(m, d, k, 1) Y(m, d, k, 2) Y(m, d, k, 3) },
/* Every instantiation of one dimension and kernel, and its tables (src/loops_<d>d_k<k>.c:
 * one file each, so that the eight compile in parallel). */
#define LOOPS_INSTANTIATE(d, k)                                                                    \
	static void loops_wall_##d##_##k(struct run *r)                                            \
	{                                                                                          \
		const size_t nc = r->cells.n_cells;                                                \
		const int par = r->parts.n_active > SPH_OMP_MIN_ITEMS / 8;                         \
		_Pragma("omp parallel for schedule(dynamic, 8) if (par)")                          \
		for (size_t ci = 0; ci < nc; ci++)                                                 \
			loops_wall_cell(r, ci, LOOP_DENSITY | LOOP_SOLID_B |                       \
						       ((d) == 3 ? LOOP_3D : 0u) |                 \
						       ((unsigned)(k) << LOOP_KERNEL_SHIFT));      \
	}                                                                                          \
	const loops_wall_fn loops_wall_##d##_k##k = loops_wall_##d##_##k;                           \
	LOOPS_DEF(density, d, k, 0, 0, 0)                                                          \
	LOOPS_EACH_VISC(LOOPS_DEF, LOOPS_EACH_RATE, force, d, k)                                   \
	LOOPS_EACH_VISC(LOOPS_DEF, LOOPS_RATE0, fused, d, k)                                       \
	const loops_fn loops_density_##d##_k##k = loops_density_##d##_##k##_0_0_0;                 \
	const loops_fn loops_force_##d##_k##k[1][4][3][3] = {                                      \
		LOOPS_ROW_VISC(LOOPS_ROW_RATE, force, d, k) };                                     \
	const loops_fn loops_fused_##d##_k##k[1][4][1][3] = {                                      \
		LOOPS_ROW_VISC(LOOPS_ROW_RATE0, fused, d, k) };
/* clang-format on */

/* The instantiation tables of each dimension and kernel, [1][viscosity][rate][reg] */
#define LOOPS_DECLARE(d, k)                                                                        \
	extern const loops_wall_fn loops_wall_##d##_k##k;                                          \
	extern const loops_fn loops_density_##d##_k##k;                                            \
	extern const loops_fn loops_force_##d##_k##k[1][4][3][3];                                  \
	extern const loops_fn loops_fused_##d##_k##k[1][4][1][3];
LOOPS_DECLARE(2, 0)
LOOPS_DECLARE(2, 1)
LOOPS_DECLARE(2, 2)
LOOPS_DECLARE(2, 3)
LOOPS_DECLARE(3, 0)
LOOPS_DECLARE(3, 1)
LOOPS_DECLARE(3, 2)
LOOPS_DECLARE(3, 3)

#endif
