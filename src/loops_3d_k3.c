/* loops_3d_k3.c: every pass (loops_body.h: LOOPS_INSTANTIATE) in 3D with kernel
 * 3 (wendland_c4), instantiated from loops_body.h; one file per dimension and kernel so that
 * they compile in parallel. */
#include "loops_body.h"

LOOPS_INSTANTIATE(3, 3)
