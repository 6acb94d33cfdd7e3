/* test_kernel.c: the Müller kernels are normalised in 2D and 3D, and the spiky gradient and
 * the viscosity Laplacian agree with the kernels they are derived from. */
#include "test_util.h"

#include <math.h>

#include "kernel.h"

/* sum_b dx^dim f(r_b) over a lattice around the origin, f one of the kernel shapes. */
enum shape { SHAPE_POLY6, SHAPE_SPIKY, SHAPE_LAP_R2 };

static double lattice_sum(const struct kernel *k, double dx, enum shape s)
{
	const int n = (int)ceil(k->h / dx) + 1;
	const int nz = k->dim == 3 ? n : 0;
	double sum = 0.0;
	for (int i = -n; i <= n; i++)
		for (int j = -n; j <= n; j++)
			for (int l = -nz; l <= nz; l++) {
				const double r2 = (i * i + j * j + l * l) * dx * dx;
				if (r2 >= k->h2)
					continue;
				const double r = sqrt(r2);
				double f = 0.0;
				if (s == SHAPE_POLY6)
					f = kernel_poly6(k, r2);
				else if (s == SHAPE_SPIKY)
					f = kernel_spiky(k, r);
				else
					f = r2 * kernel_visc_lap(k, r);
				sum += f;
			}
	return sum * pow(dx, k->dim);
}

static void check_normalisation(int dim)
{
	struct kernel k;
	kernel_init(&k, dim, 0.37);
	/* A fine lattice approximates the integral: poly6 and spiky integrate to 1, and
	 * int r^2 lapW dV = 2 dim makes the viscosity Laplacian exact for quadratic fields. */
	const double dx = k.h / (dim == 3 ? 40.0 : 200.0);
	const double p6 = lattice_sum(&k, dx, SHAPE_POLY6);
	const double sp = lattice_sum(&k, dx, SHAPE_SPIKY);
	const double lp = lattice_sum(&k, dx, SHAPE_LAP_R2);
	printf("    dim %d: int poly6 = %.6f, int spiky = %.6f, int r^2 lap = %.6f (want %d)\n",
	       dim, p6, sp, lp, 2 * dim);
	assert_true(fabs(p6 - 1.0) < 2e-3);
	assert_true(fabs(sp - 1.0) < 2e-3);
	assert_true(fabs(lp / (2.0 * dim) - 1.0) < 2e-3);

	/* On the particle lattice used by the scenes (h = 2.5 dx) the density sum is within
	 * one percent of one: the rest state starts near rho0. */
	struct kernel k25;
	kernel_init(&k25, dim, 2.5);
	const double lat = lattice_sum(&k25, 1.0, SHAPE_POLY6);
	printf("    dim %d: lattice sum of poly6 at h = 2.5 dx: %.6f\n", dim, lat);
	assert_true(fabs(lat - 1.0) < 1e-2);
}

static void test_kernel_normalisation_2d(void **state)
{
	(void)state;
	check_normalisation(2);
}

static void test_kernel_normalisation_3d(void **state)
{
	(void)state;
	check_normalisation(3);
}

/* grad W_spiky against central differences of W_spiky at random points inside the support. */
static void check_gradient(int dim)
{
	struct kernel k;
	kernel_init(&k, dim, 0.8);
	srand(12345);
	for (int t = 0; t < 200; t++) {
		double q[3] = { 0, 0, 0 }, r2;
		do {
			r2 = 0.0;
			for (int d = 0; d < dim; d++) {
				q[d] = (2.0 * rand() / RAND_MAX - 1.0) * k.h;
				r2 += q[d] * q[d];
			}
		} while (r2 >= 0.95 * 0.95 * k.h2 || r2 < 0.01 * k.h2);
		const double r = sqrt(r2), g = kernel_spiky_grad(&k, r);
		const double eps = 1e-6 * k.h;
		for (int d = 0; d < dim; d++) {
			double qp[3] = { q[0], q[1], q[2] }, qm[3] = { q[0], q[1], q[2] };
			qp[d] += eps;
			qm[d] -= eps;
			double rp = 0, rm = 0;
			for (int e = 0; e < dim; e++) {
				rp += qp[e] * qp[e];
				rm += qm[e] * qm[e];
			}
			const double fd =
				(kernel_spiky(&k, sqrt(rp)) - kernel_spiky(&k, sqrt(rm))) /
				(2.0 * eps);
			const double an = g * q[d];
			const double scale = k.c_spiky * k.h2;
			assert_true(fabs(fd - an) < 1e-6 * scale);
		}
	}
}

static void test_kernel_gradient_2d(void **state)
{
	(void)state;
	check_gradient(2);
}

static void test_kernel_gradient_3d(void **state)
{
	(void)state;
	check_gradient(3);
}

/* The kernels vanish at the support radius, and poly6 is smooth there. */
static void test_kernel_compact_support(void **state)
{
	(void)state;
	for (int dim = 2; dim <= 3; dim++) {
		struct kernel k;
		kernel_init(&k, dim, 1.3);
		assert_true(kernel_poly6(&k, k.h2) == 0.0);
		assert_true(kernel_spiky(&k, k.h) == 0.0);
		assert_true(kernel_spiky_grad(&k, k.h) == 0.0);
		assert_true(kernel_visc_lap(&k, k.h) == 0.0);
		assert_true(kernel_poly6(&k, 0.0) > kernel_poly6(&k, 0.25 * k.h2));
	}
}

/* Every family: W integrates to 1, the Brookshaw Laplacian to 2 dim, F matches central
 * differences of W, and W is non-negative and vanishes at h. */
static const char *const family_names[] = { "muller", "cubic_spline", "wendland_c2",
					    "wendland_c4" };

static void check_family(int dim, int type)
{
	struct kernel k;
	kernel_init_type(&k, dim, 0.41, type);
	const double dx = k.h / (dim == 3 ? 40.0 : 200.0);
	const int n = (int)ceil(k.h / dx) + 1, nz = dim == 3 ? n : 0;
	double w = 0.0, lap = 0.0;
	for (int i = -n; i <= n; i++)
		for (int j = -n; j <= n; j++)
			for (int l = -nz; l <= nz; l++) {
				const double r2 = (i * i + j * j + l * l) * dx * dx;
				if (r2 >= k.h2)
					continue;
				w += kernel_w(&k, type, r2);
				if (r2 > 0.0)
					lap += r2 * kernel_lap(&k, type, sqrt(r2));
			}
	w *= pow(dx, dim);
	lap *= pow(dx, dim);
	printf("    %-12s dim %d: int W = %.6f, int r^2 lap W = %.6f (want %d)\n",
	       family_names[type], dim, w, lap, 2 * dim);
	assert_true(fabs(w - 1.0) < 2e-3);
	assert_true(fabs(lap / (2.0 * dim) - 1.0) < 2e-3);
	assert_true(kernel_w(&k, type, k.h2 * (1.0 - 1e-12)) < 1e-9 * kernel_w(&k, type, 0.0));
	/* The Müller set's gradient is of the spiky kernel, not of poly6 (checked above). */
	for (int t = 1; t < 400 && type != KERNEL_MULLER; t++) {
		const double r = k.h * t / 400.0, eps = 1e-7 * k.h;
		const double fd = (kernel_w(&k, type, (r + eps) * (r + eps)) -
				   kernel_w(&k, type, (r - eps) * (r - eps))) /
				  (2.0 * eps);
		const double an = kernel_f(&k, type, r) * r; /* dW/dr */
		assert_true(kernel_w(&k, type, r * r) >= 0.0);
		assert_true(fabs(fd - an) < 1e-6 * fabs(kernel_f(&k, type, 0.5 * k.h)) * k.h);
	}
}

static void test_kernel_families(void **state)
{
	(void)state;
	for (int dim = 2; dim <= 3; dim++)
		for (int type = 0; type < 4; type++)
			check_family(dim, type);
}

/* The kernel's share of the viscous error (docs/accuracy.md): the SPH Laplacian
 * sum_b V_b (v_b - v_a) lap W_ab of the shear flow v_x = y^2 (exact Laplacian 2) at a particle
 * of the square particle lattice, support h = 2.5 dx, V_b = dx^d: nu_eff / nu = sum / 2. On
 * the lattice that sum is sum_b V_b y_b^2 lap W; the integral is exact (check_family), the
 * lattice sum is not, and how far it is depends on the family. Brookshaw's form
 * (lap W = -2 F) and Morris's (-2 F r^2 / (r^2 + 0.01 hs^2)) are printed; with summed density
 * rho = rho0 S (S = dx^d sum_b W, the lattice's Shepard sum) the viscous acceleration carries
 * a further 1 / S^2 (mu / rho_a, m_b / rho_b), also printed. */
static void test_kernel_lattice_viscosity(void **state)
{
	(void)state;
	double ratio[2][4] = { { 0 } };
	for (int dim = 2; dim <= 3; dim++)
		for (int type = 0; type < 4; type++) {
			struct kernel k;
			const double dx = 1.0;
			kernel_init_type(&k, dim, 2.5 * dx, type);
			const double hs = 0.5 * k.h, eta2 = 0.01 * hs * hs;
			const int n = 3, nz = dim == 3 ? n : 0;
			double lap = 0.0, morris = 0.0, shep = 0.0;
			for (int i = -n; i <= n; i++)
				for (int j = -n; j <= n; j++)
					for (int l = -nz; l <= nz; l++) {
						const double r2 = (double)(i * i + j * j + l * l);
						if (r2 >= k.h2)
							continue;
						shep += kernel_w(&k, type, r2);
						if (r2 == 0.0)
							continue;
						const double rr = sqrt(r2), y2 = (double)(j * j);
						lap += y2 * kernel_lap(&k, type, rr);
						morris += y2 * -2.0 * kernel_f(&k, type, rr) * r2 /
							  (r2 + eta2);
					}
			const double v = pow(dx, dim);
			lap *= 0.5 * v;
			morris *= 0.5 * v;
			shep *= v;
			ratio[dim - 2][type] = morris / (shep * shep);
			printf("    %-12s dim %d, h = 2.5 dx: nu_eff / nu = %.4f (family "
			       "Laplacian), "
			       "%.4f (Morris); Shepard sum %.4f, with 1 / S^2 %.4f\n",
			       family_names[type], dim, lap, morris, shep, morris / (shep * shep));
		}
	/* what docs/accuracy.md reports (Morris's form with summed density, as in the Poiseuille
	 * case): the cubic spline within 2 % of 1 in 2D, Wendland C2 more than 5 % low */
	assert_true(fabs(ratio[0][KERNEL_CUBIC_SPLINE] - 1.0) < 0.02);
	assert_true(ratio[0][KERNEL_WENDLAND_C2] < 0.95);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_kernel_normalisation_2d),
		cmocka_unit_test(test_kernel_normalisation_3d),
		cmocka_unit_test(test_kernel_gradient_2d),
		cmocka_unit_test(test_kernel_gradient_3d),
		cmocka_unit_test(test_kernel_compact_support),
		cmocka_unit_test(test_kernel_families),
		cmocka_unit_test(test_kernel_lattice_viscosity),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
