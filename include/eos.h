/* eos.h: equations of state p(rho).
 *
 *   linear (Müller et al. 2003, eq. 12, after Desbrun):   p = k (rho - rho0)
 *   Tait   (Monaghan 1994 / Batchelor 1967):               p = B ((rho/rho0)^gamma - 1),
 *          B = rho0 c0^2 / gamma, so that dp/drho = c0^2 at rho0.
 *
 * With clamp, negative pressures become 0: free-surface particles lack neighbours, their
 * summed density falls below rho0, and a negative pressure would pull them into clumps
 * (tensile instability). Solid particles are always clamped: a wall only pushes. A background
 * pressure, added last, is for confined flows (periodic boxes): at a free surface it pushes
 * particles outward. */
#ifndef SPH_EOS_H
#define SPH_EOS_H

#include <math.h>

struct eos {
	int type; /* enum config_eos */
	double rho0, inv_rho0;
	double k;     /* linear stiffness, m^2/s^2 */
	double b;     /* Tait B, Pa */
	double gamma; /* Tait exponent */
	int clamp;
	double p_background; /* Pa, added after the clamp */
	int gamma_is_7;      /* the common case, evaluated by multiplication instead of pow() */
};

static inline double eos_tait(const struct eos *e, double rho)
{
	const double x = rho * e->inv_rho0;
	double xg;
	if (e->gamma_is_7) {
		const double x2 = x * x;
		xg = x2 * x2 * x2 * x;
	} else {
		xg = pow(x, e->gamma);
	}
	return e->b * (xg - 1.0);
}

static inline double eos_linear(const struct eos *e, double rho)
{
	return e->k * (rho - e->rho0);
}

/* Pressure for one particle; `solid` forces the clamp. */
static inline double eos_pressure(const struct eos *e, double rho, int solid)
{
	const double p = e->type == 1 ? eos_tait(e, rho) : eos_linear(e, rho);
	return (((e->clamp || solid) && p < 0.0) ? 0.0 : p) + e->p_background;
}

/* The inverse of eos_pressure where it is invertible (no clamp acting): the density whose
 * pressure is p, background included. Linear: rho = rho0 + (p - p_bg) / k (rho0 when k = 0);
 * Tait: rho = rho0 ((p - p_bg) / B + 1)^(1/gamma), for p - p_bg > -B. Used by the Adami wall
 * model (walls.c) to give wall particles the density of their extrapolated pressure. */
static inline double eos_density(const struct eos *e, double p)
{
	const double q = p - e->p_background;
	if (e->type == 1)
		return e->rho0 * pow(q / e->b + 1.0, 1.0 / e->gamma);
	return e->k > 0.0 ? e->rho0 + q / e->k : e->rho0;
}

/* Specific internal (elastic) energy at rho, J/kg: u = int_rho0^rho p(r) / r^2 dr, the work
 * done compressing a unit mass from rho0 (du = -p d(1/rho); Monaghan 2005, sec. 2.5), with
 * the pressure of eos_pressure (clamp and background included), u(rho0) = 0. With x =
 * rho/rho0:
 *   Tait:       (B/rho0) ((x^(gamma-1) - 1)/(gamma - 1) + 1/x - 1)
 *   linear:     k (ln x + 1/x - 1)
 *   clamped:    0 for x < 1, where the clamped pressure is 0
 *   background: + (p_bg/rho0) (1 - 1/x) */
static inline double eos_energy(const struct eos *e, double rho, int solid)
{
	const double x = rho * e->inv_rho0, xm1 = x - 1.0, inv_x = 1.0 / x;
	double u;
	if (e->type == 1)
		u = e->b * e->inv_rho0 *
		    (expm1((e->gamma - 1.0) * log1p(xm1)) / (e->gamma - 1.0) - xm1 * inv_x);
	else
		u = e->k * (log1p(xm1) - xm1 * inv_x);
	if ((e->clamp || solid) && x < 1.0)
		u = 0.0;
	return u + e->p_background * e->inv_rho0 * xm1 * inv_x;
}

/* Speed of sound at rho: sqrt(dp/drho). */
static inline double eos_sound_speed(const struct eos *e, double rho)
{
	if (e->type == 1) {
		const double x = rho * e->inv_rho0;
		return sqrt(e->b * e->gamma * e->inv_rho0 * pow(x, e->gamma - 1.0));
	}
	return sqrt(e->k);
}

#endif
