/* walls.c: the Adami wall pass (include/walls.h; Adami, Hu & Adams 2012, eqs. 22-23 and
 * 27-28).
 *
 * The traversal is the loop layer's (src/loops_body.h, pass `adami`: cells or Verlet lists,
 * the staged candidate test, four lanes): every solid particle in a cell with fluid near
 * gathers sum W, sum p_f W and sum rho_f x_wf W from its fluid neighbours, and with no-slip
 * sum v_f W, in the fixed order of the cell-sorted arrays, and writes only its own p, rho and
 * no-slip velocity (walls_adami_pressure, walls_noslip_velocity). No reduction, no atomics:
 * the result is the same for any thread count. */
#include "walls.h"

#include "config.h"
#include "loops.h"
#include "run.h"

int walls_no_slip_on(const struct config *cfg)
{
	return cfg->wall_model == CONFIG_WALL_ADAMI && cfg->wall_no_slip &&
	       (cfg->viscosity == CONFIG_VISCOSITY_MULLER ||
		cfg->viscosity == CONFIG_VISCOSITY_MORRIS) &&
	       cfg->viscosity_mu > 0.0;
}

void walls_pressure(struct run *r)
{
	loops_adami(r);
	/* the lost particles' entries, which no pass writes: zero, as a restart allocates them,
	 * so that a restarted run holds the same bits in every field */
	struct particles *P = &r->parts;
	if (P->v_noslip[0])
		for (int d = 0; d < P->dim; d++)
			for (size_t i = P->n_active; i < P->n; i++)
				P->v_noslip[d][i] = 0.0;
	r->stats.wall_passes++;
}
