/* loops_3d_k0.c: every instantiation of the traversals in 3D with kernel 0 (muller) and
 * its tables (loops_body.h); one file per dimension and kernel so that they compile in
 * parallel. */
#include "loops_body.h"

/* clang-format off */
LOOPS_INSTANTIATE(3, 0)
/* clang-format on */
