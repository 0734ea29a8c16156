/* newton.c — RELAX_METHOD_FAST: Newton-Krylov minimisation of eqnEne (placeholder:
 * falls back to CG until the multigrid-preconditioned version lands). */
#include <stdlib.h>

#include "solve/relax_impl.h"

int relax_newton_region(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e)
{
    return relax_cg_region(s, R, opt, st, e);
}

void newton_free(relax_solver *s) { (void)s; }
