/* boxnewton.c — equilibrium of the free nodes of a window (the others fixed):
 * Newton steps whose linear systems H dx = -g are solved by CG restricted to the
 * box, with the spring Hessian (the clamped Gauss-Newton form: positive
 * semi-definite) frozen per Newton step as one block per spring of the box
 * (lattice_hess_blocks_box). A window after a break is a small perturbation of an
 * equilibrium, so one Newton step nearly always meets the tolerance, and each CG
 * iteration costs one block product — no square root or division — instead of
 * the two to three gradients of a nonlinear-CG line search. Falls back to the
 * nonlinear CG (relax_cg_region) when a Newton step does not reduce the residual. */
#include <math.h>
#include <string.h>

#include "solve/region.h"
#include "solve/relax_impl.h"

#define BOX_NEWTON_MAX 4  /* Newton steps before the fallback */
#define BOX_CG_MAX 2000   /* linear CG iterations per Newton step */

int relax_newton_box(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e)
{
    const struct lattice *L = s->L;
    double *x = L->x, *g = s->g, *r = s->br, *p = s->bp, *Hp = s->gt, *dx = s->x0;
    long nge = 0, it = 0, inner = 0;
    double E = lat_kernel(L, LAT_OP_GRAD, x, NULL, g, R->lo, R->hi);
    nge++;
    double res = region_max_norm(R, g);
    if (!isfinite(E) || !isfinite(res))
        return df_error_set(e, DF_ENUM, "relax: non-finite energy or force at the start of a window (E = %g)", E);
    int rc = DF_OK;
    while (!(res <= opt->tol_force) && R->nodes > 0) {
        if (it >= BOX_NEWTON_MAX) {
            /* not a small perturbation after all: the robust nonlinear CG finishes */
            relax_stats cst;
            rc = relax_cg_region(s, R, opt, &cst, e);
            it += cst.iterations;
            nge += cst.gradient_evals;
            E = cst.energy;
            res = cst.max_residual;
            break;
        }
        /* the forcing term of newton.c: quadratic convergence, floor half the tolerance */
        const double inner_tol = fmax(0.5 * opt->tol_force, fmin(0.1, res) * res);
        region_axpby(R, -1.0, g, 0.0, r); /* r = -g, dx = 0, p = r */
        region_axpby(R, 0.0, r, 0.0, dx);
        region_copy(R, r, p);
        lattice_hess_blocks_box(L, x, s->bblk, R->lo, R->hi);
        double rr = region_dot(R, r, r);
        for (int k = 0; k < BOX_CG_MAX; k++) {
            /* p is zero outside the box (kept so between solves): the product sees
             * fixed neighbours */
            lat_kernel_blocks(L, s->bblk, p, Hp, R->lo, R->hi);
            double pHp = region_dot(R, p, Hp);
            if (!(pHp > 0.0) || !(rr > 0.0))
                break;
            double alpha = rr / pHp;
            region_axpby(R, alpha, p, 1.0, dx);
            region_axpby(R, -alpha, Hp, 1.0, r);
            inner++;
            if (region_max_norm(R, r) <= inner_tol)
                break;
            double rr_new = region_dot(R, r, r);
            region_axpby(R, 1.0, r, rr_new / rr, p);
            rr = rr_new;
        }
        region_axpby(R, 0.0, r, 0.0, p); /* restore p = 0 on the box */
        region_axpby(R, 1.0, dx, 1.0, x);
        double E_new = lat_kernel(L, LAT_OP_GRAD, x, NULL, g, R->lo, R->hi);
        nge++;
        it++;
        double res_new = region_max_norm(R, g);
        if (!isfinite(E_new) || !isfinite(res_new)) {
            rc = df_error_set(e, DF_ENUM, "relax: non-finite energy or force in a window Newton step");
            break;
        }
        if (!(res_new < res)) {
            /* undo the step and let the nonlinear CG take over */
            region_axpby(R, -1.0, dx, 1.0, x);
            E = lat_kernel(L, LAT_OP_GRAD, x, NULL, g, R->lo, R->hi);
            nge++;
            it = BOX_NEWTON_MAX;
            continue;
        }
        E = E_new;
        res = res_new;
    }
    st->energy = E;
    st->max_residual = res;
    st->iterations = it + inner;
    st->gradient_evals = nge;
    return rc;
}
