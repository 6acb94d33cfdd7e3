/* kernel.h: smoothing kernels with support radius h, in 2D and 3D.
 *
 * Four families (physics.kernel), each a set of static inline functions that know nothing of
 * particles or cells; the loops instantiate one specialisation per family:
 *   muller        Müller, Charypar & Gross (2003), below
 *   cubic_spline  Monaghan & Lattanzio (1985), Monaghan (1992) eq. 2.6 (smoothing length
 *                 h/2): W = s/hs^d {1 - 3/2 q^2 + 3/4 q^3 (q < 1); 1/4 (2 - q)^3 (q < 2)},
 *                 q = r/hs, s = 10/(7 pi) in 2D, 1/pi in 3D
 *   wendland_c2   Wendland (1995), Dehnen & Aly (2012) table 1: W = s/h^d (1 - q)^4 (1 + 4q),
 *                 q = r/h, s = 7/pi in 2D, 21/(2 pi) in 3D
 *   wendland_c4   W = s/h^d (1 - q)^6 (1 + 6q + 35/3 q^2), s = 9/pi in 2D, 495/(32 pi) in 3D
 * For each: W for the density, F with grad W = F (x_a - x_b) for forces, and a Laplacian for
 * the Müller viscosity: Müller's own for `muller`, else Brookshaw's (1985) -2 F, which has the
 * same exactness for quadratic fields (int r^2 lap W dV = 2 dim; docs/physics.md).
 *
 * The Müller set, Müller, Charypar & Gross (2003), "Particle-based fluid
 * simulation for interactive applications", SCA 2003:
 *
 *   density    poly6      W(r)     = C6 (h^2 - r^2)^3                     (Müller eq. 20)
 *   pressure   spiky      grad W   = -Cs (h - r)^2 r_hat                  (Müller eq. 21)
 *   viscosity  laplacian  lap W(r) = Cv (h - r)                           (Müller eq. 22)
 *
 *   3D: C6 = 315 / (64 pi h^9), Cs = 45 / (pi h^6), Cv = 45 / (pi h^6)  (Müller's constants)
 *   2D: C6 = 4 / (pi h^8),      Cs = 30 / (pi h^5), Cv = 40 / (pi h^5)
 *
 * The 2D constants normalise the same radial shapes over the plane: int W dA = 1 for poly6 and
 * for the spiky kernel 10/(pi h^5) (h - r)^3, and Cv makes the Laplacian estimate
 * sum V_b (f_b - f_a) lap W exact for quadratic f (int r^2 lapW dA = 2 dim), which is the
 * property Müller's 3D constant has. Derivations in docs/physics.md; tests/test_kernel.c
 * checks normalisation on lattices and gradients against finite differences.
 *
 * The functions know nothing of particles, cells or threads; callers guarantee r < h. */
#ifndef SPH_KERNEL_H
#define SPH_KERNEL_H

#include <math.h>

/* The families, numbered as enum config_kernel. */
enum {
	KERNEL_MULLER = 0,
	KERNEL_CUBIC_SPLINE = 1,
	KERNEL_WENDLAND_C2 = 2,
	KERNEL_WENDLAND_C4 = 3,
	KERNEL_N /* the number of families */
};

struct kernel {
	int dim, type;
	double h, h2, inv_h;
	double c_poly6;   /* C6 */
	double c_spiky;   /* Cs, of the gradient */
	double c_visc;    /* Cv, of the Laplacian */
	double c_spiky_w; /* of the spiky kernel value itself (for tests and docs) */
	double c_w, c_f;  /* the other families: W = c_w w(q), F = c_f f(q) */
};

static inline void kernel_init_type(struct kernel *k, int dim, double h, int type);

/* The Müller set (the default family). */
static inline void kernel_init(struct kernel *k, int dim, double h)
{
	kernel_init_type(k, dim, h, KERNEL_MULLER);
}

static inline void kernel_init_type(struct kernel *k, int dim, double h, int type)
{
	const double pi = 3.14159265358979323846;
	k->dim = dim;
	k->type = type;
	k->h = h;
	k->h2 = h * h;
	k->inv_h = 1.0 / h;
	if (dim == 3) {
		k->c_poly6 = 315.0 / (64.0 * pi * pow(h, 9));
		k->c_spiky = 45.0 / (pi * pow(h, 6));
		k->c_spiky_w = 15.0 / (pi * pow(h, 6));
		k->c_visc = 45.0 / (pi * pow(h, 6));
	} else {
		k->c_poly6 = 4.0 / (pi * pow(h, 8));
		k->c_spiky = 30.0 / (pi * pow(h, 5));
		k->c_spiky_w = 10.0 / (pi * pow(h, 5));
		k->c_visc = 40.0 / (pi * pow(h, 5));
	}
	const double hs = 0.5 * h, hd = pow(h, dim);
	switch (type) {
	case KERNEL_CUBIC_SPLINE:
		k->c_w = (dim == 3 ? 1.0 / pi : 10.0 / (7.0 * pi)) / pow(hs, dim);
		k->c_f = k->c_w / (hs * hs);
		break;
	case KERNEL_WENDLAND_C2:
		k->c_w = (dim == 3 ? 21.0 / (2.0 * pi) : 7.0 / pi) / hd;
		k->c_f = -20.0 * k->c_w / k->h2;
		break;
	case KERNEL_WENDLAND_C4:
		k->c_w = (dim == 3 ? 495.0 / (32.0 * pi) : 9.0 / pi) / hd;
		k->c_f = -(56.0 / 3.0) * k->c_w / k->h2;
		break;
	default:
		k->c_w = k->c_f = 0.0;
		break;
	}
}

/* poly6 W for squared distance r2 < h^2. */
static inline double kernel_poly6(const struct kernel *k, double r2)
{
	const double d = k->h2 - r2;
	return k->c_poly6 * d * d * d;
}

/* Spiky kernel value (used by tests only: the loops need its gradient). */
static inline double kernel_spiky(const struct kernel *k, double r)
{
	const double d = k->h - r;
	return k->c_spiky_w * d * d * d;
}

/* Spiky gradient as a factor g such that grad_a W(x_a - x_b) = g * (x_a - x_b), for 0 < r < h:
 * g = -Cs (h - r)^2 / r. */
static inline double kernel_spiky_grad(const struct kernel *k, double r)
{
	const double d = k->h - r;
	return -k->c_spiky * d * d / r;
}

/* Viscosity-kernel Laplacian for r < h. */
static inline double kernel_visc_lap(const struct kernel *k, double r)
{
	return k->c_visc * (k->h - r);
}

/* ---- the family-generic interface; `type` is a compile-time constant at every call in the
 * loops, so each instantiation keeps only its own branch ---- */

/* W for squared distance r2 < h^2 at distance r = sqrt(r2) (unused by the Müller set). */
static inline double kernel_w_r(const struct kernel *k, const int type, double r2, double r)
{
	switch (type) {
	case KERNEL_CUBIC_SPLINE: {
		/* both pieces, then a select: neighbours fall on either side of q = 1 at random,
		 * so a branch here would mispredict about every other pair */
		const double q = 2.0 * r * k->inv_h, t = 2.0 - q;
		const double inner = 1.0 - 1.5 * q * q + 0.75 * q * q * q, outer = 0.25 * t * t * t;
		return k->c_w * (q < 1.0 ? inner : outer);
	}
	case KERNEL_WENDLAND_C2: {
		const double q = r * k->inv_h, t = 1.0 - q, t2 = t * t;
		return k->c_w * t2 * t2 * (1.0 + 4.0 * q);
	}
	case KERNEL_WENDLAND_C4: {
		const double q = r * k->inv_h, t = 1.0 - q, t3 = t * t * t;
		return k->c_w * t3 * t3 * (1.0 + 6.0 * q + (35.0 / 3.0) * q * q);
	}
	default:
		return kernel_poly6(k, r2);
	}
}

/* Whether the family's W needs r (a square root) and not only r^2. */
static inline int kernel_w_needs_r(const int type)
{
	return type != KERNEL_MULLER;
}

static inline double kernel_w(const struct kernel *k, const int type, double r2)
{
	return kernel_w_r(k, type, r2, kernel_w_needs_r(type) ? sqrt(r2) : 0.0);
}

/* F with grad_a W(x_a - x_b) = F (x_a - x_b), for 0 < r < h. */
static inline double kernel_f(const struct kernel *k, const int type, double r)
{
	switch (type) {
	case KERNEL_CUBIC_SPLINE: {
		/* dW/dr / r, with the 1/r folded in: c_w/hs^2 (-3 + 9/4 q) for q < 1; both pieces
		 * and a select, as in kernel_w_r (q > 0 here, so the division is finite) */
		const double q = 2.0 * r * k->inv_h, t = 2.0 - q;
		const double inner = k->c_f * (-3.0 + 2.25 * q), outer = -k->c_f * 0.75 * t * t / q;
		return q < 1.0 ? inner : outer;
	}
	case KERNEL_WENDLAND_C2: {
		const double t = 1.0 - r * k->inv_h;
		return k->c_f * t * t * t;
	}
	case KERNEL_WENDLAND_C4: {
		const double q = r * k->inv_h, t = 1.0 - q, t2 = t * t;
		return k->c_f * t2 * t2 * t * (1.0 + 5.0 * q);
	}
	default:
		return kernel_spiky_grad(k, r);
	}
}

/* The Laplacian used by the Müller viscosity, for 0 < r < h. */
static inline double kernel_lap(const struct kernel *k, const int type, double r)
{
	return type == KERNEL_MULLER ? kernel_visc_lap(k, r) : -2.0 * kernel_f(k, type, r);
}

#endif
