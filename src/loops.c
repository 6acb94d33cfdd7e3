/* loops.c: density and force traversals over the linked cells.
 *
 * Physics after Müller, Charypar & Gross (2003):
 *   density   rho_a = sum_b m_b W_poly6(r_ab)                                   (eq. 3)
 *   pressure  a_a  -= sum_b m_b (p_a + p_b) / (2 rho_a rho_b) grad W_spiky(r_ab)  (eq. 10)
 *   viscosity a_a  += mu / rho_a sum_b m_b (v_b - v_a) / rho_b lap W_visc(r_ab)  (eq. 14)
 *   gravity   a_a  += g
 * Müller's forces are force densities f_a; the acceleration is f_a / rho_a. Both pair terms
 * are antisymmetric in a and b, so linear momentum is conserved (tests/test_loops.c). */
#include "loops.h"

#include <math.h>

#include "log.h"
#include "run.h"

enum {
	LOOP_DENSITY = 1u << 0, /* accumulate density */
	LOOP_FORCE = 1u << 1,   /* pressure force and gravity */
	LOOP_VISC = 1u << 2,    /* Müller viscosity */
	LOOP_3D = 1u << 3,
	LOOP_INTO_NEXT = 1u << 4, /* density goes to rho_next (fused) instead of rho */
};

#define ALWAYS_INLINE inline __attribute__((always_inline))

/* Neighbour ranges of cell (ix, iy, iz): for each of the 3^(dim-1) rows of adjacent cells the
 * particles of the (up to) three consecutive cells form one contiguous index range. */
struct loops_ranges {
	int n;
	size_t lo[9], hi[9];
};

static ALWAYS_INLINE void loops_neighbour_ranges(const struct cells *c, int ix, int iy, int iz,
						  int dim3, struct loops_ranges *nr)
{
	const int x0 = ix > 0 ? ix - 1 : 0, x1 = ix + 1 < c->n[0] ? ix + 1 : c->n[0] - 1;
	const int z0 = dim3 && iz > 0 ? iz - 1 : iz;
	const int z1 = dim3 && iz + 1 < c->n[2] ? iz + 1 : iz;
	const int y0 = iy > 0 ? iy - 1 : 0, y1 = iy + 1 < c->n[1] ? iy + 1 : c->n[1] - 1;
	nr->n = 0;
	for (int z = z0; z <= z1; z++)
		for (int y = y0; y <= y1; y++) {
			const size_t row = ((size_t)z * (size_t)c->n[1] + (size_t)y) * (size_t)c->n[0];
			nr->lo[nr->n] = c->start[row + (size_t)x0];
			nr->hi[nr->n] = c->start[row + (size_t)x1 + 1];
			nr->n++;
		}
}

/* The one loop body: particle a gathers from every neighbour b. `flags` is a compile-time
 * constant in each instantiation below, so the branches on it fold away. */
static ALWAYS_INLINE uint64_t loops_gather(struct run *r, size_t a, const struct loops_ranges *nr,
					   const unsigned flags)
{
	struct particles *P = &r->parts;
	const struct kernel *K = &r->k.kern;
	const double *restrict x = P->x[0], *restrict y = P->x[1];
	const double *restrict z = (flags & LOOP_3D) ? P->x[2] : P->x[0];
	const double *restrict vx = P->v[0], *restrict vy = P->v[1];
	const double *restrict vz = (flags & LOOP_3D) ? P->v[2] : P->v[0];
	/* The fused loop's forces use the density predicted for the current positions. */
	const double *restrict rho = (flags & LOOP_INTO_NEXT) ? P->rho_star : P->rho;
	const double *restrict pr = P->p, *restrict m = P->m;
	const double h2 = K->h2;

	const double xa = x[a], ya = y[a], za = (flags & LOOP_3D) ? z[a] : 0.0;
	const double vxa = vx[a], vya = vy[a], vza = (flags & LOOP_3D) ? vz[a] : 0.0;
	const double pa = (flags & LOOP_FORCE) ? pr[a] : 0.0;
	const double inv_rhoa = (flags & LOOP_FORCE) ? 1.0 / rho[a] : 0.0;
	double rho_sum = 0.0, ax = 0.0, ay = 0.0, az = 0.0, vsx = 0.0, vsy = 0.0, vsz = 0.0;
	uint64_t pairs = 0;

	for (int k = 0; k < nr->n; k++) {
		for (size_t b = nr->lo[k]; b < nr->hi[k]; b++) {
			const double dx = xa - x[b], dy = ya - y[b];
			const double dz = (flags & LOOP_3D) ? za - z[b] : 0.0;
			const double r2 = dx * dx + dy * dy + dz * dz;
			if (r2 >= h2)
				continue;
			pairs++;
			if (flags & LOOP_DENSITY)
				rho_sum += m[b] * kernel_poly6(K, r2);
			/* r = 0: the particle itself, or a coincident one, has no direction. */
			if ((flags & (LOOP_FORCE | LOOP_VISC)) && r2 > 0.0) {
				const double rr = sqrt(r2);
				const double inv_rhob = 1.0 / rho[b];
				if (flags & LOOP_FORCE) {
					const double s = -m[b] * (pa + pr[b]) * 0.5 * inv_rhob *
							 kernel_spiky_grad(K, rr);
					ax += s * dx;
					ay += s * dy;
					if (flags & LOOP_3D)
						az += s * dz;
				}
				if (flags & LOOP_VISC) {
					const double s = m[b] * inv_rhob * kernel_visc_lap(K, rr);
					vsx += s * (vx[b] - vxa);
					vsy += s * (vy[b] - vya);
					if (flags & LOOP_3D)
						vsz += s * (vz[b] - vza);
				}
			}
		}
	}

	if (flags & LOOP_DENSITY) {
		if (flags & LOOP_INTO_NEXT)
			P->rho_next[a] = rho_sum;
		else
			P->rho[a] = rho_sum;
	}
	if (flags & (LOOP_FORCE | LOOP_VISC)) {
		const double mu = r->k.mu;
		/* pressure: the pair sum carries 1/rho_b, the 1/rho_a factor is applied here */
		double fx = ax * inv_rhoa, fy = ay * inv_rhoa, fz = az * inv_rhoa;
		if (flags & LOOP_VISC) {
			fx += mu * inv_rhoa * vsx;
			fy += mu * inv_rhoa * vsy;
			fz += mu * inv_rhoa * vsz;
		}
		P->a[0][a] = fx + r->k.g[0];
		P->a[1][a] = fy + r->k.g[1];
		if (flags & LOOP_3D)
			P->a[2][a] = fz + r->k.g[2];
	}
	return pairs;
}

/* One traversal over all cells; solid particles only take the density part, and only where
 * fluid is near: a solid particle whose cell has no fluid in reach is read by no fluid
 * particle this step, so its density is set to rho0 (pressure 0) instead of summed. The
 * fluid's sums are unchanged by this; in a tank most wall particles are far from the water. */
static ALWAYS_INLINE uint64_t loops_traverse(struct run *r, const unsigned flags)
{
	const struct cells *c = &r->cells;
	const uint8_t *kind = r->parts.kind;
	const unsigned solid_flags = flags & (LOOP_DENSITY | LOOP_3D | LOOP_INTO_NEXT);
	uint64_t pairs = 0;

#pragma omp parallel for schedule(dynamic, 8) reduction(+ : pairs) \
	if (r->parts.n_active > SPH_OMP_MIN_ITEMS / 8)
	for (size_t ci = 0; ci < c->n_cells; ci++) {
		const size_t a0 = c->start[ci], a1 = c->start[ci + 1];
		if (a0 == a1)
			continue;
		const int ix = (int)(ci % (size_t)c->n[0]);
		const int iy = (int)((ci / (size_t)c->n[0]) % (size_t)c->n[1]);
		const int iz = (int)(ci / ((size_t)c->n[0] * (size_t)c->n[1]));
		struct loops_ranges nr;
		loops_neighbour_ranges(c, ix, iy, iz, (flags & LOOP_3D) != 0, &nr);
		const int near = c->fluid_near[ci];
		double *rho_out = (flags & LOOP_INTO_NEXT) ? r->parts.rho_next : r->parts.rho;
		for (size_t a = a0; a < a1; a++) {
			if (kind[a] == PARTICLES_FLUID)
				pairs += loops_gather(r, a, &nr, flags);
			else if ((solid_flags & LOOP_DENSITY) && near)
				pairs += loops_gather(r, a, &nr, solid_flags);
			else if (solid_flags & LOOP_DENSITY)
				rho_out[a] = r->cfg.rest_density;
		}
	}
	return pairs;
}

/* The instantiations: one per (passes, viscosity, dimension) combination in use. */
#define LOOPS_INSTANCE(name, f)                                                                    \
	static uint64_t name(struct run *r)                                                        \
	{                                                                                          \
		return loops_traverse(r, (f));                                                     \
	}
LOOPS_INSTANCE(loops_density_2d, LOOP_DENSITY)
LOOPS_INSTANCE(loops_density_3d, LOOP_DENSITY | LOOP_3D)
LOOPS_INSTANCE(loops_force_2d, LOOP_FORCE)
LOOPS_INSTANCE(loops_force_3d, LOOP_FORCE | LOOP_3D)
LOOPS_INSTANCE(loops_force_visc_2d, LOOP_FORCE | LOOP_VISC)
LOOPS_INSTANCE(loops_force_visc_3d, LOOP_FORCE | LOOP_VISC | LOOP_3D)
LOOPS_INSTANCE(loops_fused_2d, LOOP_DENSITY | LOOP_INTO_NEXT | LOOP_FORCE)
LOOPS_INSTANCE(loops_fused_3d, LOOP_DENSITY | LOOP_INTO_NEXT | LOOP_FORCE | LOOP_3D)
LOOPS_INSTANCE(loops_fused_visc_2d, LOOP_DENSITY | LOOP_INTO_NEXT | LOOP_FORCE | LOOP_VISC)
LOOPS_INSTANCE(loops_fused_visc_3d,
	       LOOP_DENSITY | LOOP_INTO_NEXT | LOOP_FORCE | LOOP_VISC | LOOP_3D)
#undef LOOPS_INSTANCE

void loops_pressure(struct run *r)
{
	struct particles *P = &r->parts;
	const struct eos *e = &r->k.eos;
	const size_t n = P->n_active;
#pragma omp parallel for schedule(static) if (n > SPH_OMP_MIN_ITEMS)
	for (size_t i = 0; i < n; i++)
		P->p[i] = eos_pressure(e, P->rho[i], P->kind[i] != PARTICLES_FLUID);
}

void loops_density(struct run *r)
{
	const int d3 = r->cfg.dimension == 3;
	r->stats.pairs += d3 ? loops_density_3d(r) : loops_density_2d(r);
	r->stats.density_passes++;
	loops_pressure(r);
}

void loops_force(struct run *r)
{
	const int d3 = r->cfg.dimension == 3;
	const int visc = r->k.mu > 0.0;
	uint64_t pairs;
	if (visc)
		pairs = d3 ? loops_force_visc_3d(r) : loops_force_visc_2d(r);
	else
		pairs = d3 ? loops_force_3d(r) : loops_force_2d(r);
	r->stats.pairs += pairs;
	r->stats.force_passes++;
}

void loops_fused(struct run *r)
{
	struct particles *P = &r->parts;
	const int d3 = r->cfg.dimension == 3;
	const int visc = r->k.mu > 0.0;
	const size_t n = P->n_active;

	/* Predict the density of the current positions x^n from the two previous ones,
	 * rho* = rho^{n-1} + (dt_{n-1} / dt_{n-2}) (rho^{n-1} - rho^{n-2}): in symplectic Euler
	 * x^n - x^{n-1} = dt v^n, so this is the continuity equation with the previous step's
	 * velocity, an O(dt^2) error instead of the O(dt) of a plain lag (docs/physics.md). */
	const double f = r->dt_prev > 0.0 ? r->dt / r->dt_prev : 0.0;
	const struct eos *e = &r->k.eos;
#pragma omp parallel for schedule(static) if (n > SPH_OMP_MIN_ITEMS)
	for (size_t i = 0; i < n; i++) {
		const double rs = P->rho[i] + f * (P->rho[i] - P->rho_prev[i]);
		P->rho_star[i] = rs;
		P->p[i] = eos_pressure(e, rs, P->kind[i] != PARTICLES_FLUID);
	}

	uint64_t pairs;
	if (visc)
		pairs = d3 ? loops_fused_visc_3d(r) : loops_fused_visc_2d(r);
	else
		pairs = d3 ? loops_fused_3d(r) : loops_fused_2d(r);
	r->stats.pairs += pairs;
	r->stats.fused_passes++;
	/* Rotate: the new density becomes the state, the old one the previous. */
	double *t = P->rho_prev;
	P->rho_prev = P->rho;
	P->rho = P->rho_next;
	P->rho_next = t;
	loops_pressure(r);
}
