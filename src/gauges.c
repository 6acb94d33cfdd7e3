/* gauges.c: run-time gauges, measured from the fluid particles with the run's kernel W.
 *
 * The SPH interpolant of a field A at a point x is sum_b V_b A_b W(x - x_b), V_b = m_b / rho_b
 * (Monaghan 1992, eq. 2.3). A pressure probe divides it by the Shepard sum
 * S(x) = sum_b V_b W(x - x_b) (Shepard 1968), so that a probe near a wall or the free surface,
 * where the kernel is cut off, still reads the pressure of the fluid around it:
 *
 *     p(x) = sum_b V_b p_b W(x - x_b) / S(x)                       (fluid particles b only)
 *
 * S is also the fluid's volume fraction at x: 1 inside, 0 outside and 1/2 at a flat free
 * surface (half of the kernel's support is filled). A height gauge samples S at steps of
 * spacing / 4 up its vertical line (the last axis) from its point and reports where S falls
 * below 1/2 for the first time after it has reached 1/2, linearly interpolated between the
 * two samples that straddle it. (Only after: at a floor S is also about 1/2, since the walls
 * below hold no fluid, and a gauge's point is often on the floor.) It reports the point itself
 * when S never reaches 1/2 (dry), domain.max when it never falls again (the column is full). DualSPHysics' free-surface gauge uses the same idea with a mass sum (Crespo et al.
 * 2015, "DualSPHysics: open-source parallel CFD solver based on SPH", CPC 187).
 *
 * Along a periodic axis the distance to a particle is the nearest image's. Each gauge first
 * collects the fluid particles within h of its point (a probe) or of its line (a height
 * gauge) in one pass in index order, then sums over them: O(N) per gauge and row, against the
 * O(N x neighbours) of every step. */
#include "gauges.h"

#include <math.h>
#include <stdlib.h>

#include "log.h"
#include "run.h"

#define GAUGE_SURFACE 0.5      /* the volume fraction that is the free surface */
#define GAUGE_STEPS_PER_DX 4.0 /* samples of a height gauge per lattice spacing */

/* The particles a gauge reads: their index, and their offset from its point. */
struct gauge_set {
	size_t n, cap;
	size_t *idx;
	double (*dx)[3];
};

static void gauge_set_add(struct gauge_set *s, size_t i, const double d[3])
{
	if (s->n == s->cap) {
		s->cap = s->cap ? 2 * s->cap : 256;
		s->idx = sph_realloc(s->idx, s->cap * sizeof *s->idx, "gauge particles");
		s->dx = sph_realloc(s->dx, s->cap * sizeof *s->dx, "gauge particles");
	}
	s->idx[s->n] = i;
	for (int a = 0; a < 3; a++)
		s->dx[s->n][a] = d[a];
	s->n++;
}

/* The fluid particles whose offset from `point` (nearest image on periodic axes) is within h
 * on every axis but `free`, along which any offset counts (-1: none). */
static void gauge_collect(const struct run *r, const double point[3], int free, struct gauge_set *s)
{
	const struct particles *P = &r->parts;
	const struct config *cfg = &r->cfg;
	const int dim = P->dim;
	const double h = r->k.h, h2 = h * h;
	double len[3] = { 0, 0, 0 };
	for (int a = 0; a < dim; a++)
		if (cfg->periodic & (1 << a))
			len[a] = cfg->domain_max[a] - cfg->domain_min[a];
	s->n = 0;
	for (size_t i = 0; i < P->n_active; i++) {
		if (P->kind[i] != PARTICLES_FLUID)
			continue;
		double d[3] = { 0, 0, 0 }, r2 = 0.0;
		for (int a = 0; a < dim; a++) {
			d[a] = point[a] - P->x[a][i];
			if (len[a] > 0.0)
				d[a] -= len[a] * nearbyint(d[a] / len[a]);
			if (a != free)
				r2 += d[a] * d[a];
		}
		if (r2 < h2)
			gauge_set_add(s, i, d);
	}
}

/* The Shepard sum S and the interpolant sum V_b p_b W at `point` + `shift` along `axis`,
 * over the set (offsets from `point`). `type` is a compile-time constant where it is inlined. */
static inline void gauge_sums(const struct run *r, const int type, const struct gauge_set *s,
			      int axis, double shift, double *vol, double *pv)
{
	const struct particles *P = &r->parts;
	const struct kernel *k = &r->k.kern;
	const int dim = P->dim;
	double sv = 0.0, sp = 0.0;
	for (size_t j = 0; j < s->n; j++) {
		double r2 = 0.0;
		for (int a = 0; a < dim; a++) {
			const double d = s->dx[j][a] + (a == axis ? shift : 0.0);
			r2 += d * d;
		}
		if (r2 >= k->h2)
			continue;
		const size_t i = s->idx[j];
		const double vw = P->m[i] / P->rho[i] * kernel_w(k, type, r2);
		sv += vw;
		sp += vw * P->p[i];
	}
	*vol = sv;
	*pv = sp;
}

static inline double gauge_pressure(const struct run *r, const int type, const struct gauge_set *s)
{
	double vol, pv;
	gauge_sums(r, type, s, -1, 0.0, &vol, &pv);
	return vol > 0.0 ? pv / vol : NAN;
}

static inline double gauge_height(const struct run *r, const int type, const struct gauge_set *s,
				  const double point[3])
{
	const struct config *cfg = &r->cfg;
	const int up = r->parts.dim - 1;
	const double dz = cfg->spacing / GAUGE_STEPS_PER_DX, top = cfg->domain_max[up];
	double prev = 0.0, vol, pv;
	int wet = 0;
	for (int64_t k = 0;; k++) {
		const double z = point[up] + (double)k * dz;
		if (z > top)
			return wet ? top : point[up];
		/* the offsets are point - x_b: a sample z - point higher adds that to them */
		gauge_sums(r, type, s, up, z - point[up], &vol, &pv);
		if (vol >= GAUGE_SURFACE) {
			wet = 1;
		} else if (wet) {
			return z - dz + dz * (prev - GAUGE_SURFACE) / (prev - vol);
		}
		prev = vol;
	}
}

static inline double gauge_measure_one(const struct run *r, const int type,
				       const struct config_gauge *g, struct gauge_set *s)
{
	if (g->type == CONFIG_GAUGE_PRESSURE) {
		gauge_collect(r, g->point, -1, s);
		return gauge_pressure(r, type, s);
	}
	gauge_collect(r, g->point, r->parts.dim - 1, s);
	return gauge_height(r, type, s, g->point);
}

/* One instantiation per kernel family: a switch per gauge, never per particle. */
#define GAUGES_FOR_KERNEL(type)                                                                    \
	_Pragma("omp parallel")                                                                    \
	{                                                                                          \
		struct gauge_set s = { 0 };                                                        \
		_Pragma("omp for schedule(dynamic, 1)") for (int gi = 0; gi < cfg->n_gauges; gi++) \
			out[gi] = gauge_measure_one(r, type, &cfg->gauges[gi], &s);                \
		free(s.idx);                                                                       \
		free(s.dx);                                                                        \
	}

void gauges_measure(const struct run *r, double *out)
{
	const struct config *cfg = &r->cfg;
	switch (r->k.kern.type) {
	case KERNEL_CUBIC_SPLINE:
		GAUGES_FOR_KERNEL(KERNEL_CUBIC_SPLINE);
		break;
	case KERNEL_WENDLAND_C2:
		GAUGES_FOR_KERNEL(KERNEL_WENDLAND_C2);
		break;
	case KERNEL_WENDLAND_C4:
		GAUGES_FOR_KERNEL(KERNEL_WENDLAND_C4);
		break;
	default:
		GAUGES_FOR_KERNEL(KERNEL_MULLER);
		break;
	}
}
