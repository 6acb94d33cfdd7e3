/* loops_3d_k2.c: every pass (loops_body.h: LOOPS_INSTANTIATE) in 3D with kernel
 * 2 (wendland_c2), instantiated from loops_body.h; one file per dimension and kernel so that
 * they compile in parallel. */
#include "loops_body.h"

LOOPS_INSTANTIATE(3, 2)
