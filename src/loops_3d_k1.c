/* loops_3d_k1.c: every pass (loops_body.h: LOOPS_INSTANTIATE) in 3D with kernel
 * 1 (cubic_spline), instantiated from loops_body.h; one file per dimension and kernel so that
 * they compile in parallel. */
#include "loops_body.h"

LOOPS_INSTANTIATE(3, 1)
