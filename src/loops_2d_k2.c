/* loops_2d_k2.c: every pass (loops_body.h: LOOPS_INSTANTIATE) in 2D with kernel
 * 2 (wendland_c2), instantiated from loops_body.h; one file per dimension and kernel so that
 * they compile in parallel. */
#include "loops_body.h"

LOOPS_INSTANTIATE(2, 2)
