/* newton.c — RELAX_METHOD_FAST: inexact Newton minimisation of the elastic
 * energy (eqnEne) with an energy (Armijo) line search; each Newton step solves
 * H dx = -g (H: Gauss-Newton spring Hessian, lattice_hess_vec, matrix-free) by
 * conjugate gradients preconditioned with one multigrid V-cycle on the
 * reference stiffness (mg.c). Box solves use the plain CG of relax.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "solve/mg.h"
#include "solve/relax_impl.h"

#define NEWTON_ETA 1e-3    /* inner CG: reduce max|r| by this factor per Newton step */
#define NEWTON_KMAX 400    /* inner CG iteration cap */

static int ensure(relax_solver *s, df_error *e)
{
    double **v[] = {&s->nr, &s->nz, &s->np, &s->nq, &s->ndx};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!*v[i] && !(*v[i] = calloc(s->n3, sizeof(double))))
            return df_error_set(e, DF_EMEM, "relax: out of memory (Newton vectors)");
    if (!s->mg)
        return mg_create(s->L, &s->mg, e);
    return DF_OK;
}

static int is_full(const region *R, const struct lattice *L)
{
    return R->lo[0] == 0 && R->lo[1] == 0 && R->lo[2] == 0 && R->hi[0] == L->sx - 1 && R->hi[1] == L->sy - 1 &&
           R->hi[2] == L->sz - 1;
}

int relax_newton_region(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e)
{
    struct lattice *L = s->L;
    if (!is_full(R, L))
        return relax_cg_region(s, R, opt, st, e);
    int rc = ensure(s, e);
    if (rc)
        return rc;
    if ((rc = mg_update(s->mg, L, e)))
        return rc;
    const int lo[3] = {0, 0, 0}, hi[3] = {L->sx - 1, L->sy - 1, L->sz - 1};
    double *x = L->x, *g = s->g, *gt = s->gt, *x0 = s->x0;
    double *r = s->nr, *z = s->nz, *q = s->np, *Hq = s->nq, *dx = s->ndx;
    long nge = 0, it = 0, inner = 0;
    double E = lat_kernel(L, LAT_OP_GRAD, x, NULL, g, lo, hi);
    nge++;
    double res = region_max_norm(R, g);
    if (!isfinite(E) || !isfinite(res)) {
        rc = df_error_set(e, DF_ENUM, "relax: non-finite energy or force at the start (E = %g)", E);
        goto done;
    }
    while (!(opt->stop == STOP_FORCE && res <= opt->tol_force)) {
        if (it >= opt->max_iter) {
            rc = df_error_set(e, DF_ENUM, "relax: no convergence in %ld Newton iterations (max residual %.3g > %.3g)", it,
                              res, opt->tol_force);
            break;
        }
        /* inner PCG for H dx = -g */
        /* forcing term: measured, tighter inner solves do not pay (the Newton step's
         * own nonlinear error is ~0.2 res^2 here, from the rotations of bending) */
        double eta_t = fmin(0.1, fmax(NEWTON_ETA, res)); /* loose while far (nonlinear), 1e-3 near */
        double inner_tol = fmax(0.3 * opt->tol_force, eta_t * res);
        long inner0 = inner;
        region_axpby(R, -1.0, g, 0.0, r);
        memset(dx, 0, sizeof(double) * s->n3);
        mg_apply(s->mg, L, r, z);
        region_copy(R, z, q);
        double rz = region_dot(R, r, z);
        for (int k = 0; k < NEWTON_KMAX; k++) {
            lattice_hess_vec(L, x, q, Hq);
            nge++;
            double qHq = region_dot(R, q, Hq);
            if (!(qHq > 0.0) || !(rz > 0.0)) {
                /* negative curvature (compressed springs, exact Hessian) or a degenerate
                 * preconditioner: truncate (Steihaug); on the first iteration take the
                 * preconditioned steepest-descent direction */
                if (k == 0 && rz > 0.0)
                    region_copy(R, z, dx);
                break;
            }
            double alpha = rz / qHq;
            region_axpby(R, alpha, q, 1.0, dx);
            region_axpby(R, -alpha, Hq, 1.0, r);
            inner++;
            if (region_max_norm(R, r) <= inner_tol)
                break;
            mg_apply(s->mg, L, r, z);
            double rz_new = region_dot(R, r, z);
            region_axpby(R, 1.0, z, rz_new / rz, q);
            rz = rz_new;
        }
        double gp = region_dot(R, g, dx);
        int ok = 0;
        double Et = E, t = 1.0;
        if (gp < 0.0) {
            region_copy(R, x, x0);
            const double tolE = 1e-12 * fabs(E);
            for (int ls = 0; ls < 30; ls++) {
                region_xpty(R, x0, t, dx, x);
                Et = lat_kernel(L, LAT_OP_GRAD, x, NULL, gt, lo, hi);
                nge++;
                if (isfinite(Et) && Et <= E + 1e-4 * t * gp + tolE) {
                    ok = 1;
                    break;
                }
                /* quadratic model through E, gp and Et */
                double den = 2.0 * (Et - E - gp * t);
                double tn = (isfinite(Et) && den > 0) ? -gp * t * t / den : 0.5 * t;
                if (!(tn >= 0.1 * t))
                    tn = 0.1 * t;
                if (!(tn <= 0.5 * t))
                    tn = 0.5 * t;
                t = tn;
            }
            if (!ok)
                region_copy(R, x0, x);
        }
        if (!ok) {
            /* Newton direction unusable (round-off floor or a singular mode): finish by CG */
            relax_stats cs;
            if (g != s->g)
                region_copy(R, g, s->g);
            rc = relax_cg_region(s, R, opt, &cs, e);
            nge += cs.gradient_evals;
            it += cs.iterations;
            E = cs.energy;
            res = cs.max_residual;
            g = s->g;
            goto done;
        }
        it++;
        (void)inner0;
        double E_old = E;
        E = Et;
        double *tmp = g;
        g = gt;
        gt = tmp;
        res = region_max_norm(R, g);
        if (opt->stop == STOP_ENERGY && relax_stop_energy(E, E_old, opt->tol_energy))
            break;
    }
done:
    if (g != s->g)
        region_copy(R, g, s->g);
    s->last_inner = inner;
    st->energy = E;
    st->max_residual = res;
    st->iterations = it;
    st->gradient_evals = nge;
    return rc;
}

void newton_free(relax_solver *s)
{
    mg_free(s->mg);
    s->mg = NULL;
    free(s->nr);
    free(s->nz);
    free(s->np);
    free(s->nq);
    free(s->ndx);
}

long relax_last_inner_iterations(const relax_solver *s) { return s->last_inner; }
