/* walls.c: the Adami wall-pressure pass (include/walls.h; Adami, Hu & Adams 2012, eqs. 27-28).
 *
 * The traversal is the loop layer's (src/loops_body.h, pass `adami`: cells or Verlet lists,
 * the staged candidate test, four lanes): every solid particle in a cell with fluid near
 * gathers sum W, sum p_f W and sum rho_f x_wf W from its fluid neighbours, in the fixed order
 * of the cell-sorted arrays, and writes only its own p and rho (walls_adami_pressure). No
 * reduction, no atomics: the result is the same for any thread count. */
#include "walls.h"

#include "loops.h"
#include "run.h"

void walls_pressure(struct run *r)
{
	loops_adami(r);
	r->stats.wall_passes++;
}
