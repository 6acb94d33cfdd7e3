/* loops_3d_k0.c: every pass (loops_body.h: LOOPS_INSTANTIATE) in 3D with kernel
 * 0 (muller), instantiated from loops_body.h; one file per dimension and kernel so that
 * they compile in parallel. */
#include "loops_body.h"

LOOPS_INSTANTIATE(3, 0)
