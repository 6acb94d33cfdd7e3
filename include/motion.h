/* motion.h: prescribed motion of solid blocks (blocks.<i>.motion).
 *
 * A moving block is a rigid body whose pose is a pure function of the simulated time t: each
 * of its particles is at
 *
 *   x(t) = c + R(theta(t)) (x0 - c) + d(t)
 *
 * with x0 its position in the scene, c the centre of rotation, R the rotation by theta about
 * the unit axis u (Rodrigues' formula; in 2D the rotation in the plane) and d the
 * displacement. Its velocity and acceleration follow by differentiation, with
 * r = x - c - d = R (x0 - c):
 *
 *   v = theta' u x r + d'
 *   a = theta'' u x r + theta'^2 u x (u x r) + d''
 *
 * (the tangential and centripetal terms of a rigid rotation). The motion types:
 *
 *   oscillate: d(t) = A (F(t) - F(0)),       theta = 0
 *   rotate:    theta(t) = Theta (F(t) - F(0)), d = 0
 *   table:     d(t) linear between the rows of a CSV table, theta = 0
 *
 * with the signal F(t) = f(t) sin(omega t + phase), omega = 2 pi / T, and the ramp
 * f(t) = (1 - cos(pi t / t_ramp)) / 2 for t < t_ramp, 1 after (f = 1 without a ramp), so
 * that every block starts where the scene puts it. A piston wave-maker of stroke S is
 * `oscillate` with A = S / 2 (Biesel 1951's x = S/2 sin(omega t) once the ramp is over).
 *
 * A pure function of t: the walls of a restarted run are placed at the checkpoint's time
 * from the same x0 and give the same bits as the uninterrupted run's. The positions x0 and
 * the block of each particle are particle fields of their own (PARTICLES_MOD_MOTION). */
#ifndef SPH_MOTION_H
#define SPH_MOTION_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "config.h"

#define MOTION_PI 3.14159265358979323846

/* A piecewise-linear displacement table: n rows of time t[k] (increasing) and d[c][k]. */
struct motion_table {
	size_t n;
	double *t;
	double *d[3];
};

/* One block's motion, derived from its config once (a function of the config alone). */
struct motion_block {
	int type;         /* enum config_motion_type */
	double amp[3];    /* oscillate: A, m */
	double angle;     /* rotate: Theta, rad */
	double center[3]; /* rotate: c, m */
	double axis[3];   /* rotate: the unit axis u (2D: z) */
	double omega;     /* 2 pi / T, rad/s */
	double phase;     /* rad */
	double ramp;      /* s; 0: none */
	double f0;        /* F(0) */
	struct motion_table tab;
};

struct motion {
	int on; /* some block moves: PARTICLES_MOD_MOTION */
	int dim;
	double lo[3], hi[3]; /* the domain, which a moving particle may not leave */
	struct motion_block blk[CONFIG_MAX_BLOCKS];
	/* the first moving particle found outside the domain by the last motion_place: its
	 * block, its id and its position; block -1: none */
	int out_block;
	long long out_id;
	double out_x[3];
	/* per cell (motion_mark): near, a moving particle within one cell, now and at the
	 * last mark; resum, the cells whose solids' density from solid neighbours
	 * (particles.rho_wall) must be summed again */
	size_t n_cells;
	uint8_t *near, *near_prev, *resum;
};

/* The ramp f and its first two derivatives at t (ramp 0: f = 1). */
static inline void motion_ramp(double t, double ramp, double f[3])
{
	if (!(ramp > 0.0) || t >= ramp) {
		f[0] = 1.0;
		f[1] = f[2] = 0.0;
		return;
	}
	if (t <= 0.0) {
		f[0] = f[1] = 0.0;
		f[2] = 0.5 * MOTION_PI * MOTION_PI / (ramp * ramp);
		return;
	}
	const double w = MOTION_PI / ramp, s = sin(0.5 * w * t);
	f[0] = s * s; /* (1 - cos w t) / 2, kept exact near 0 */
	f[1] = 0.5 * w * sin(w * t);
	f[2] = 0.5 * w * w * cos(w * t);
}

/* The signal q = F(t) - F(0) and its first two derivatives, F = f(t) sin(omega t + phase)
 * (the product rule on the ramp f). */
static inline void motion_signal(const struct motion_block *b, double t, double q[3])
{
	double f[3];
	motion_ramp(t, b->ramp, f);
	const double s = sin(b->omega * t + b->phase), c = cos(b->omega * t + b->phase);
	const double w = b->omega;
	q[0] = f[0] * s - b->f0;
	q[1] = f[1] * s + f[0] * w * c;
	q[2] = f[2] * s + 2.0 * f[1] * w * c - f[0] * w * w * s;
}

/* The table's displacement (q[0]), velocity (q[1]) and acceleration (q[2], 0) along axis
 * c at time t: linear between rows; before the first row and after the last, at rest there.
 * At a row's time, the slope of the segment that starts there. */
static inline void motion_table_at(const struct motion_table *tab, int c, double t, double q[3])
{
	const size_t n = tab->n;
	q[2] = 0.0;
	if (t <= tab->t[0] || n == 1) {
		q[0] = tab->d[c][t <= tab->t[0] ? 0 : n - 1];
		q[1] = t < tab->t[0] || n == 1
			       ? 0.0
			       : (tab->d[c][1] - tab->d[c][0]) / (tab->t[1] - tab->t[0]);
		return;
	}
	if (t >= tab->t[n - 1]) {
		q[0] = tab->d[c][n - 1];
		q[1] = 0.0;
		return;
	}
	size_t lo = 0, hi = n - 1; /* t[lo] <= t < t[hi] */
	while (hi - lo > 1) {
		const size_t mid = lo + (hi - lo) / 2;
		if (tab->t[mid] <= t)
			lo = mid;
		else
			hi = mid;
	}
	const double slope = (tab->d[c][hi] - tab->d[c][lo]) / (tab->t[hi] - tab->t[lo]);
	q[0] = tab->d[c][lo] + slope * (t - tab->t[lo]);
	q[1] = slope;
}

/* The pose of block b at time t for a particle at x0: its position x, velocity v and
 * acceleration a (dim components). */
static inline void motion_point(const struct motion_block *b, int dim, double t, const double x0[3],
				double x[3], double v[3], double a[3])
{
	double d[3][3] = { { 0 } }; /* d[k][c]: the k-th derivative of the displacement */
	double th[3] = { 0, 0, 0 };
	if (b->type == CONFIG_MOTION_TABLE) {
		for (int c = 0; c < dim; c++) {
			double q[3];
			motion_table_at(&b->tab, c, t, q);
			for (int k = 0; k < 3; k++)
				d[k][c] = q[k];
		}
	} else {
		double q[3];
		motion_signal(b, t, q);
		for (int k = 0; k < 3; k++) {
			if (b->type == CONFIG_MOTION_OSCILLATE)
				for (int c = 0; c < dim; c++)
					d[k][c] = b->amp[c] * q[k];
			else
				th[k] = b->angle * q[k];
		}
	}
	double r[3] = { 0, 0, 0 };
	for (int c = 0; c < dim; c++)
		r[c] = x0[c] - b->center[c];
	if (b->type == CONFIG_MOTION_ROTATE) {
		/* Rodrigues: R r = r cos + (u x r) sin + u (u . r)(1 - cos) */
		const double *u = b->axis, cs = cos(th[0]), sn = sin(th[0]);
		const double ur = u[0] * r[0] + u[1] * r[1] + u[2] * r[2];
		const double uxr[3] = { u[1] * r[2] - u[2] * r[1], u[2] * r[0] - u[0] * r[2],
					u[0] * r[1] - u[1] * r[0] };
		double rr[3];
		for (int c = 0; c < 3; c++)
			rr[c] = r[c] * cs + uxr[c] * sn + u[c] * ur * (1.0 - cs);
		for (int c = 0; c < 3; c++)
			r[c] = rr[c];
	}
	/* u x r and u x (u x r) of the rotated r (zero for a translation: theta' = 0) */
	const double *u = b->axis;
	const double w[3] = { u[1] * r[2] - u[2] * r[1], u[2] * r[0] - u[0] * r[2],
			      u[0] * r[1] - u[1] * r[0] };
	const double ww[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
			       u[0] * w[1] - u[1] * w[0] };
	for (int c = 0; c < dim; c++) {
		x[c] = b->type == CONFIG_MOTION_ROTATE ? b->center[c] + r[c] : x0[c] + d[0][c];
		v[c] = th[1] * w[c] + d[1][c];
		a[c] = th[2] * w[c] + th[1] * th[1] * ww[c] + d[2][c];
	}
}

/* Read a motion table (blocks.<i>.motion.path): CSV with a header naming t, x, y (and z in
 * 3D) in that order, then one row per time, times strictly increasing; blank and '#' lines
 * skipped. Returns 0; or -1, nothing allocated and "PATH:LINE: problem" in err. */
int motion_table_read(const char *path, int dim, struct motion_table *tab, char *err, size_t size);
void motion_table_free(struct motion_table *tab);

/* The motion of every block of `cfg` (tables read from their files). Returns 0; or -1 with
 * "block 'NAME': PATH:LINE: problem" in err (nothing left allocated). */
int motion_init(struct motion *m, const struct config *cfg, char *err, size_t size);
void motion_free(struct motion *m);

struct particles;
/* Put every particle of a moving block at its pose at time t: x, v and, for the Adami
 * wall's hydrostatic term, a. Records the first one outside the domain in m->out_*. */
void motion_place(struct motion *m, struct particles *P, double t, size_t par_min_items);

struct cells;
/* After a cell sort: m->resum[ci] = 1 for each cell with fluid near (the only cells whose
 * rho_wall a traversal reads) that has a moving particle within one cell now or had one at
 * the last call. Every other solid's neighbours within reach are the same static
 * particles, in the same order, as when its rho_wall was last summed, which a new sum
 * would give to the same bits: summing only these keeps rho_wall what a sum of all would
 * be, wherever it is read. */
void motion_mark(struct motion *m, const struct cells *c, const struct particles *P);

#endif
