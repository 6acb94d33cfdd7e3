/* loops_3d_k2.c: every instantiation of the traversals in 3D with kernel 2 (wendland_c2) and
 * its tables (loops_body.h); one file per dimension and kernel so that they compile in
 * parallel. */
#include "loops_body.h"

/* clang-format off */
LOOPS_INSTANTIATE(3, 2)
/* clang-format on */
