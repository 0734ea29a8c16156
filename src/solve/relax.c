/* relax.c — equilibrium of the spring network: minimise the elastic energy
 * (eqnEne) until max |F_alpha| (eq. 3) <= tol_force, or the paper's relative
 * energy rule. RELAX_METHOD_CG: Polak-Ribiere(+) nonlinear CG with a secant
 * line search on the directional derivative; RELAX_METHOD_FAST: see newton.c. */
#define _POSIX_C_SOURCE 200809L
#include "solve/relax.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lattice/bigmem.h"
#include "solve/region.h"
#include "solve/relax_impl.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int relax_create(lattice *lat, relax_solver **out, df_error *e)
{
    *out = NULL;
    relax_solver *s = calloc(1, sizeof *s);
    if (!s)
        return df_error_set(e, DF_EMEM, "relax: out of memory");
    s->L = lat;
    size_t n3 = 3 * lattice_n_nodes(lat);
    s->n3 = n3;
    s->ndof = lattice_n_dof(lat);
    /* periodic: reduced period unknowns p = L / psc with the curvature of a node's
     * (the uniform strain of n_x n_y n_z cells costs ~ C (dL/n_x)^2 n_y n_z) */
    s->psc[0] = sqrt((double)lat->sx / ((double)lat->sy * lat->sz));
    s->psc[1] = sqrt((double)lat->sy / ((double)lat->sx * lat->sz));
    double **v[] = {&s->g, &s->gt, &s->d, &s->x0};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        *v[i] = bigmem_alloc(s->ndof * sizeof(double));
        if (!*v[i]) {
            relax_free(s);
            return df_error_set(e, DF_EMEM, "relax: out of memory for %zu nodes", n3 / 3);
        }
    }
    /* the Newton-multigrid workspace too: a solver object owns its memory from the
     * start (the multigrid is built, for the current broken set, by the solves) */
    int rc = newton_prepare(s, e);
    if (rc) {
        relax_free(s);
        return rc;
    }
    *out = s;
    return DF_OK;
}

void relax_free(relax_solver *s)
{
    if (!s)
        return;
    relax_free(s->win);
    lattice_free(s->win_L);
    bigmem_free(s->g0);
    newton_free(s);
    bigmem_free(s->g);
    bigmem_free(s->gt);
    bigmem_free(s->d);
    bigmem_free(s->x0);
    free(s->bw);
    free(s);
}

void relax_notify_break(relax_solver *s, size_t sid)
{
    /* The preconditioner is keyed on the lattice's broken set itself (see
     * newton.c), so nothing needs to be remembered here. */
    (void)s;
    (void)sid;
}

int relax_stop_energy(double E_new, double E_old, double tol)
{
    /* Numerical Recipes frprmn: 2|f_new - f_old| <= ftol (|f_new| + |f_old| + EPS) */
    return 2.0 * fabs(E_new - E_old) <= tol * (fabs(E_new) + fabs(E_old) + 1e-10);
}

/* ---- periodic lattices: the CG runs in reduced coordinates (q, p), positions
 * x_i = q_i + c_i, c_i = (X_i / n_x) psc_x p_x e_x + (Y_i / n_y) psc_y p_y e_y, periods
 * L = psc p: a step in p strains the whole lattice uniformly, as the periods' own
 * mode does, instead of stretching the seam springs only (without it, CG needs
 * ~n_x times more iterations to carry a period change through the lattice). The
 * gradient in (q, p): dE/dq = dE/dx, dE/dp = psc (dE/dL + sum_i (X_i/n_x) dE/dx_i). */

void relax_period_moments(const relax_solver *s, const double *g, double a[2])
{
    const struct lattice *L = s->L;
    a[0] = a[1] = 0.0;
    for (int Z = 0; Z < L->sz; Z++)
        for (int Y = 0; Y < L->sy; Y++)
            for (int X = 0; X < L->sx; X++) {
                const double *gi = g + 3 * lattice_node(L, X, Y, Z);
                a[0] += (double)X / L->sx * gi[0];
                a[1] += (double)Y / L->sy * gi[1];
            }
}

/* g's tail (dE/dL at fixed x) -> dE/dp; or back (inverse = 1) */
static void per_pull(const relax_solver *s, double *g, int inverse)
{
    double a[2];
    relax_period_moments(s, g, a);
    for (int k = 0; k < 2; k++)
        g[s->n3 + k] = inverse ? g[s->n3 + k] / s->psc[k] - a[k] : s->psc[k] * (g[s->n3 + k] + a[k]);
}

/* the CG's gradient: dE/dx on the region, dE/dp for the periods */
static double cg_grad(const relax_solver *s, const region *R, const double *x, double *g)
{
    double E = lat_kernel(s->L, LAT_OP_GRAD, x, NULL, g, R->lo, R->hi);
    if (R->tail)
        per_pull(s, g, 0);
    return E;
}

/* z = x + t T d: d in (q, p), the step in (x, L) */
static void cg_move(const relax_solver *s, const region *R, const double *x, double t, const double *d, double *z)
{
    region_xpty(R, x, t, d, z);
    if (!R->tail)
        return;
    const struct lattice *L = s->L;
    const double ux = t * s->psc[0] * d[s->n3], uy = t * s->psc[1] * d[s->n3 + 1];
    for (int Z = 0; Z < L->sz; Z++)
        for (int Y = 0; Y < L->sy; Y++)
            for (int X = 0; X < L->sx; X++) {
                double *zi = z + 3 * lattice_node(L, X, Y, Z);
                zi[0] += (double)X / L->sx * ux;
                zi[1] += (double)Y / L->sy * uy;
            }
    z[s->n3] = x[s->n3] + ux;
    z[s->n3 + 1] = x[s->n3 + 1] + uy;
}

/* Polak-Ribiere(+) CG on the free nodes of region R (others fixed; on a periodic
 * lattice the whole-lattice region includes the periods, in reduced coordinates). */
int relax_cg_region(relax_solver *s, const region *R_in, const relax_options *opt, relax_stats *st, df_error *e)
{
    const lattice *L = s->L;
    region Rq = *R_in, *R = &Rq;
    /* dE/dp as a force per seam node: |dE/dL| / (n_y n_z) near equilibrium (lattice_period_residual) */
    for (int k = 0; k < R->tail; k++)
        Rq.tail_w[k] = R_in->tail_w[k] / s->psc[k];
    double *x = s->L->x, *g = s->g, *gt = s->gt, *d = s->d, *x0 = s->x0;
    long nge = 0, it = 0;
    int rc = DF_OK;
    double E = cg_grad(s, R, x, g);
    nge++;
    double res = region_max_norm(R, g);
    if (!isfinite(E) || !isfinite(res)) {
        rc = df_error_set(e, DF_ENUM, "relax: non-finite energy or force at the start (E = %g)", E);
        goto done;
    }
    const double kdiag = 2.0 * L->k[0] + 4.0 * L->k[3];
    double t_prev = 0.0, gd_prev = 0.0;
    double gg = region_dot(R, g, g);
    region_axpby(R, -1.0, g, 0.0, d);
    int restarted = 0;
    while (!(opt->stop == STOP_FORCE && res <= opt->tol_force) && R->nodes > 0) {
        if (it >= opt->max_iter) {
            rc = df_error_set(e, DF_ENUM, "relax: no convergence in %ld iterations (max residual %.3g > %.3g)", it, res,
                              opt->tol_force);
            break;
        }
        double gd = region_dot(R, g, d);
        if (!(gd < 0.0)) {
            region_axpby(R, -1.0, g, 0.0, d);
            gd = -gg;
        }
        if (gd == 0.0)
            break; /* zero gradient on every free node */
        double tt = t_prev > 0.0 ? t_prev * gd_prev / gd : 1.0 / (kdiag > 0 ? kdiag : 1.0);
        if (!(tt > 0.0) || !isfinite(tt))
            tt = 1.0 / (kdiag > 0 ? kdiag : 1.0);
        region_copy(R, x, x0);
        double t_lo = 0.0, p_lo = gd, t_hi = INFINITY, p_hi = 0.0, Et = E, pt = gd;
        const double tolE = 1e-12 * fabs(E);
        int ok = 0;
        for (int ls = 0; ls < 40; ls++) {
            cg_move(s, R, x0, tt, d, x);
            Et = cg_grad(s, R, x, gt);
            nge++;
            pt = region_dot(R, gt, d);
            if (!isfinite(Et) || !isfinite(pt)) {
                t_hi = tt;
                p_hi = INFINITY;
                tt = 0.5 * (t_lo + tt);
                continue;
            }
            int dec = Et <= E + 1e-4 * tt * gd + tolE;
            if (dec && fabs(pt) <= 0.1 * fabs(gd)) {
                ok = 1;
                break;
            }
            if (dec && pt < 0.0) {
                t_lo = tt;
                p_lo = pt;
            } else {
                t_hi = tt;
                p_hi = pt;
            }
            double tn;
            if (isfinite(t_hi)) {
                if (p_hi > 0.0 && isfinite(p_hi) && p_hi > p_lo)
                    tn = t_lo - p_lo * (t_hi - t_lo) / (p_hi - p_lo);
                else
                    tn = 0.5 * (t_lo + t_hi);
                double w = t_hi - t_lo;
                if (!(tn >= t_lo + 0.05 * w))
                    tn = t_lo + 0.05 * w;
                if (!(tn <= t_hi - 0.05 * w))
                    tn = t_hi - 0.05 * w;
            } else {
                /* still descending: extrapolate by the secant through (0, gd) */
                tn = (p_lo > gd) ? t_lo * gd / (gd - p_lo) : 4.0 * t_lo;
                if (!(tn >= 1.5 * t_lo))
                    tn = 1.5 * t_lo;
                if (tn > 8.0 * t_lo)
                    tn = 8.0 * t_lo;
            }
            tt = tn;
        }
        if (!ok && !(Et < E)) {
            region_copy(R, x0, x);
            if (restarted) {
                /* cannot decrease the energy any more: round-off floor */
                cg_grad(s, R, x, g);
                nge++;
                if (opt->stop == STOP_FORCE)
                    rc = df_error_set(e, DF_ENUM, "relax: line search stalled at max residual %.3g (tol %.3g)", res,
                                      opt->tol_force);
                break;
            }
            /* recompute g at x0 (gt is spoilt), restart along steepest descent */
            E = cg_grad(s, R, x, g);
            nge++;
            gg = region_dot(R, g, g);
            region_axpby(R, -1.0, g, 0.0, d);
            t_prev = 0.0;
            restarted = 1;
            continue;
        }
        restarted = 0;
        it++;
        double E_old = E;
        E = Et;
        double *tmp = g;
        g = gt;
        gt = tmp;
        res = region_max_norm(R, g);
        if (opt->stop == STOP_ENERGY && relax_stop_energy(E, E_old, opt->tol_energy))
            break;
        double gg_new = region_dot(R, g, g), g_gold = region_dot(R, g, gt);
        double beta = (gg_new - g_gold) / gg;
        if (!(beta > 0.0))
            beta = 0.0;
        region_axpby(R, -1.0, g, beta, d);
        gg = gg_new;
        t_prev = tt;
        gd_prev = gd;
    }
done:
    /* keep s->g the gradient at the final point (pointer swap may have moved it) */
    if (g != s->g)
        region_copy(R, g, s->g);
    if (R->tail)
        per_pull(s, s->g, 1); /* back to dE/dL at fixed positions */
    st->energy = E;
    st->max_residual = res;
    st->iterations = it;
    st->gradient_evals = nge;
    return rc;
}

static int solve_region(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e)
{
    double t0 = now_s();
    relax_stats tmp;
    if (!st)
        st = &tmp;
    memset(st, 0, sizeof *st);
    int rc;
    if (opt->method == RELAX_METHOD_FAST && opt->box_newton && !region_is_full(R, s->L))
        rc = relax_newton_box(s, R, opt, st, e);
    else if (opt->method == RELAX_METHOD_FAST)
        rc = relax_newton_region(s, R, opt, st, e);
    else
        rc = relax_cg_region(s, R, opt, st, e);
    st->seconds = now_s() - t0;
    return rc;
}

int relax_solve(relax_solver *s, const relax_options *opt, relax_stats *st, df_error *e)
{
    int lo[3] = {0, 0, 0}, hi[3] = {s->L->sx - 1, s->L->sy - 1, s->L->sz - 1};
    region R;
    region_init(&R, s->L, lo, hi);
    return solve_region(s, &R, opt, st, e);
}

/* The window solver of a periodic lattice's solver s: vectors for ndof unknowns
 * (grown, never shrunk; no multigrid: windows are box solves). */
static int window_solver(relax_solver *s, size_t ndof, df_error *e)
{
    relax_solver *w = s->win;
    if (w && w->cap >= ndof)
        return DF_OK;
    relax_free(w);
    s->win = NULL;
    if (!(w = calloc(1, sizeof *w)))
        return df_error_set(e, DF_EMEM, "relax: out of memory (window solver)");
    w->cap = ndof + ndof / 2;
    double **v[] = {&w->g, &w->gt, &w->d, &w->x0, &w->g0};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!(*v[i] = bigmem_alloc(w->cap * sizeof(double)))) {
            relax_free(w);
            return df_error_set(e, DF_EMEM, "relax: out of memory (window solver of %zu unknowns)", ndof);
        }
    s->win = w;
    return DF_OK;
}

/* A window of a periodic lattice, which may wrap across the seam: solved on its free
 * lattice (the window and a ghost layer at unwrapped positions, lattice_window.c) with
 * the free lattice's box solvers, then written back; the periods stay fixed, as in
 * every window. relax_gradient(s) then holds the window nodes' gradient. */
static int solve_window(relax_solver *s, const int lo[3], const int hi[3], const relax_options *opt, relax_stats *st,
                        df_error *e)
{
    int wlo[3], whi[3];
    int rc = lattice_window_load(&s->win_L, s->L, lo, hi, wlo, whi, e);
    if (rc || (rc = window_solver(s, lattice_n_dof(s->win_L), e)))
        return rc;
    relax_solver *w = s->win;
    w->L = s->win_L;
    w->n3 = w->ndof = lattice_n_dof(s->win_L);
    relax_options o = *opt;
    if (opt->g_start) {
        lattice_window_gather(w->L, s->L, lo, hi, opt->g_start, w->g0);
        o.g_start = w->g0;
    }
    region R;
    region_init(&R, w->L, wlo, whi);
    rc = solve_region(w, &R, &o, st, e);
    lattice_window_store(w->L, s->L, lo, hi, w->g, s->g);
    return rc;
}

int relax_solve_box(relax_solver *s, const int lo[3], const int hi[3], const relax_options *opt, relax_stats *st,
                    df_error *e)
{
    if (s->L->periodic && lattice_window_fits(s->L, lo, hi)) {
        /* x, y as given (unwrapped), z clipped */
        int zlo[3] = {lo[0], lo[1], lo[2] > 0 ? lo[2] : 0}, zhi[3] = {hi[0], hi[1], hi[2] < s->L->sz - 1 ? hi[2] : s->L->sz - 1};
        if (zlo[2] <= zhi[2])
            return solve_window(s, zlo, zhi, opt, st, e);
    }
    region R;
    region_init(&R, s->L, lo, hi);
    return solve_region(s, &R, opt, st, e);
}

const double *relax_gradient(const relax_solver *s) { return s->g; }

double relax_max_residual_box(relax_solver *s, const int lo[3], const int hi[3])
{
    region R;
    region_init(&R, s->L, lo, hi);
    if (R.nodes == 0)
        return 0.0;
    lat_kernel(s->L, LAT_OP_GRAD, s->L->x, NULL, s->gt, R.lo, R.hi);
    return region_max_norm(&R, s->gt);
}

void relax_options_from_params(const df_params *p, relax_options *opt)
{
    opt->method = RELAX_METHOD_FAST;
    opt->stop = p->elastic.stop;
    opt->tol_force = p->elastic.tol_force;
    opt->tol_energy = p->elastic.tol_energy;
    opt->max_iter = p->elastic.max_iter;
    opt->box_newton = 0;
    opt->g_start = NULL;
}
