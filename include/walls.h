/* walls.h: the Adami wall boundary (physics.wall.model: adami).
 *
 * Adami, Hu & Adams (2012), "A generalized wall boundary condition for smoothed particle
 * hydrodynamics", J. Comput. Phys. 231, 7057-7075. Each solid particle w with fluid in reach
 * takes the pressure of the fluid around it, extrapolated with the hydrostatic correction
 * (eq. 27), and the density of that pressure from the inverse equation of state (eq. 28):
 *
 *   p_w   = ( sum_f p_f W_wf + (g - a_w) . sum_f rho_f (x_w - x_f) W_wf ) / sum_f W_wf
 *   rho_w = EOS^-1(p_w)
 *
 * over fluid neighbours f only; g is gravity plus the body force (run_consts.g) and a_w the
 * wall particle's acceleration: its block's prescribed motion's (motion.h), 0 for a static
 * wall. As with the dynamic model, p_w is clamped so that a wall only
 * pushes (p_w >= the background pressure); a solid particle with no fluid in reach
 * (sum W = 0) gets p_w = the background pressure (0 without one) and rho_w = rho0.
 *
 * With physics.wall.no_slip the same pass extrapolates the fluid velocity too (eqs. 22-23,
 * walls_noslip_velocity), which the viscous term of fluid-wall pairs then reads in place of
 * the wall's own velocity; the pressure and continuity terms keep the wall's velocity.
 *
 * The pass runs in two_pass mode after loops_density (which sums the fluid's density with the
 * wall particles' mass) and before loops_force, which then sees the walls' p_w and rho_w. */
#ifndef SPH_WALLS_H
#define SPH_WALLS_H

#include "eos.h"

struct run;

/* Eq. 27 from the three sums of a solid particle: sw = sum W, spw = sum p_f W,
 * srw[d] = sum rho_f (x_w - x_f)_d W; g the acceleration of gravity less the wall's, g - a_w. Returns the
 * clamped wall pressure; sum W = 0 gives the pressure of rho0. */
static inline double walls_adami_pressure(const struct eos *e, const double g[3], int dim,
					  double sw, double spw, const double srw[3])
{
	if (!(sw > 0.0))
		return e->p_background;
	double gr = 0.0;
	for (int d = 0; d < dim; d++)
		gr += g[d] * srw[d];
	const double p = (spw + gr) / sw;
	return p > e->p_background ? p : e->p_background;
}

/* Adami et al. 2012, eqs. 22-23, one component: the no-slip velocity of a wall particle
 * whose prescribed velocity is v_wall, from sw = sum_f W_wf and svw = sum_f v_f W_wf over its
 * fluid neighbours. The extrapolated fluid velocity is v~ = svw / sw (eq. 22) and the wall
 * takes v_w = 2 v_wall - v~ (eq. 23), so that the velocity interpolated halfway between the
 * fluid and the wall particle is v_wall: zero relative velocity at the wall surface. No fluid
 * in reach (sw = 0): v_wall. */
static inline double walls_noslip_velocity(double v_wall, double sw, double svw)
{
	return sw > 0.0 ? 2.0 * v_wall - svw / sw : v_wall;
}

struct config;
/* Whether the run uses Adami's no-slip wall velocity in the viscous term
 * (physics.wall.no_slip with the adami model and a Laplacian viscosity with mu > 0; config
 * validation rejects the key elsewhere). */
int walls_no_slip_on(const struct config *cfg);

/* Set p and rho of every active solid particle from the fluid around it (eqs. 27-28), and
 * with no-slip (walls_no_slip_on) parts.v_noslip: v for fluid particles, v_w (eq. 23) for
 * solid ones, the velocity the force pass's viscous term reads. Counts one
 * r->stats.wall_passes. */
void walls_pressure(struct run *r);

#endif
