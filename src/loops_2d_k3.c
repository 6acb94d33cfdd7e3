/* loops_2d_k3.c: every instantiation of the traversals in 2D with kernel 3 (wendland_c4) and
 * its tables (loops_body.h); one file per dimension and kernel so that they compile in
 * parallel. */
#include "loops_body.h"

/* clang-format off */
LOOPS_INSTANTIATE(2, 3)
/* clang-format on */
