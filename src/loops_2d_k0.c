/* loops_2d_k0.c: every pass (loops_body.h: LOOPS_INSTANTIATE) in 2D with kernel
 * 0 (muller), instantiated from loops_body.h; one file per dimension and kernel so that
 * they compile in parallel. */
#include "loops_body.h"

LOOPS_INSTANTIATE(2, 0)
