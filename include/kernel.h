/* kernel.h: the smoothing kernels of Müller, Charypar & Gross (2003), "Particle-based fluid
 * simulation for interactive applications", SCA 2003, with support radius h, in 2D and 3D.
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

struct kernel {
	int dim;
	double h, h2;
	double c_poly6; /* C6 */
	double c_spiky; /* Cs, of the gradient */
	double c_visc;  /* Cv, of the Laplacian */
	double c_spiky_w; /* of the spiky kernel value itself (for tests and docs) */
};

static inline void kernel_init(struct kernel *k, int dim, double h)
{
	const double pi = 3.14159265358979323846;
	k->dim = dim;
	k->h = h;
	k->h2 = h * h;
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

#endif
