/* surface.c: the Akinci surface-tension passes (include/surface.h; Akinci, Akinci & Teschner
 * 2013, eqs. 1-6).
 *
 * Two traversals of the loop layer (src/loops_body.h, passes `normals` and `surface`: cells
 * or Verlet lists, the staged candidate test, four lanes): the normals, then the force, which
 * needs every neighbour's normal. Each fluid particle gathers from its fluid neighbours in the
 * fixed order of the cell-sorted arrays and writes only its own values: the result is the
 * same for any thread count. */
#include "surface.h"

#include "loops.h"
#include "run.h"

void surface_normals(struct run *r)
{
	loops_surface_normals(r);
	r->stats.normal_passes++;
}

void surface_forces(struct run *r)
{
	loops_surface_forces(r);
	r->stats.surface_passes++;
}
