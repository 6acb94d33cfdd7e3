/* loops_2d_k0.c: every instantiation of the traversals in 2D with kernel 0 (muller) and
 * its tables (loops_body.h); one file per dimension and kernel so that they compile in
 * parallel. */
#include "loops_body.h"

/* clang-format off */
LOOPS_INSTANTIATE(2, 0)
/* clang-format on */
