/* boxnewton.c — equilibrium of the free nodes of a window (the others fixed):
 * Newton steps whose linear systems H dx = -g are solved by CG restricted to the
 * box, with the spring Hessian (the clamped Gauss-Newton form: positive
 * semi-definite) frozen per Newton step as one block per spring of the box, in the
 * box-local layout (lattice_hess_blocks_boxlocal). A window after a break is a small perturbation of an
 * equilibrium, so one Newton step nearly always meets the tolerance, and each CG
 * iteration costs one block product — no square root or division — instead of
 * the two to three gradients of a nonlinear-CG line search. The inner CG runs on
 * box-local single-precision vectors stored by component (lat_kernel_blocks_box):
 * its rows vectorise, and each Newton step starts from the double gradient. Falls
 * back to the nonlinear CG (relax_cg_region) when a Newton step does not reduce the
 * residual. Positions of the box only (a window keeps the periods of a periodic
 * lattice fixed; those go to relax_cg_region: the box-local layout does not wrap). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solve/region.h"
#include "solve/relax_impl.h"

#define BOX_NEWTON_MAX 4  /* Newton steps before the fallback */
#define BOX_CG_MAX 2000   /* linear CG iterations per Newton step */

/* The window's inner CG vectors: box-local, by component, single precision
 * (lat_box_len layout; ghosts zero where an input needs them). */
typedef struct box_geom {
    long bx, by;      /* padded row and plane strides */
    int nx, ny, nz;   /* box nodes per axis */
    size_t len;       /* padded nodes */
} box_geom;

static void box_geom_init(box_geom *b, const region *R)
{
    b->nx = R->hi[0] - R->lo[0] + 1;
    b->ny = R->hi[1] - R->lo[1] + 1;
    b->nz = R->hi[2] - R->lo[2] + 1;
    b->bx = b->nx + 2;
    b->by = b->ny + 2;
    b->len = lat_box_len(R->lo, R->hi);
}

static inline size_t box_row(const box_geom *b, int Y, int Z) { return 1 + (size_t)b->bx * ((size_t)(Y + 1) + (size_t)b->by * (Z + 1)); }

/* The vector operations run over the whole padded arrays (3 len floats): the ghost
 * entries of r, p, q and dx are kept zero (box_zero_ghosts after each product), so
 * they add nothing, and the loops are long and unit-stride (row by row, a window's
 * 13-17 nodes left most of the work to the vector loops' scalar remainders). */

/* Sum of x.y over the padded arrays, in a fixed order: float partial sums of
 * blocks of 64, accumulated in double. */
static double box_dot(const box_geom *b, const float *x, const float *y)
{
    const size_t N = 3 * b->len;
    double s = 0.0;
    size_t i = 0;
    for (; i + 64 <= N; i += 64) {
        float a[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        for (size_t k = i; k < i + 64; k += 8)
            for (int u = 0; u < 8; u++)
                a[u] += x[k + u] * y[k + u];
        double r = 0.0;
        for (int u = 0; u < 8; u++)
            r += (double)a[u];
        s += r;
    }
    for (; i < N; i++)
        s += (double)x[i] * (double)y[i];
    return s;
}

/* y = y + a x (beta = 1) or y = x + beta y (a = 1), on the padded arrays. */
static void box_axpby(const box_geom *b, float a, const float *restrict x, float beta, float *restrict y)
{
    const size_t N = 3 * b->len;
    for (size_t i = 0; i < N; i++)
        y[i] = a * x[i] + beta * y[i];
}

/* Zero the ghost entries of v (the product writes them: the fixed nodes' share). */
static void box_zero_ghosts(const box_geom *b, float *v)
{
    const size_t plane = (size_t)b->bx * (size_t)b->by;
    for (int c = 0; c < 3; c++) {
        float *w = v + c * b->len;
        memset(w, 0, plane * sizeof *w);
        memset(w + (size_t)(b->nz + 1) * plane, 0, plane * sizeof *w);
        for (int Z = 1; Z <= b->nz; Z++) {
            float *pl = w + (size_t)Z * plane;
            memset(pl, 0, (size_t)b->bx * sizeof *w);
            memset(pl + (size_t)(b->ny + 1) * b->bx, 0, (size_t)b->bx * sizeof *w);
            for (int Y = 1; Y <= b->ny; Y++) {
                pl[(size_t)Y * b->bx] = 0.0f;
                pl[(size_t)Y * b->bx + b->nx + 1] = 0.0f;
            }
        }
    }
}

/* max over the box nodes of |r_i| (ghosts zero; NaN propagates). */
static double box_max_norm(const box_geom *b, const float *r)
{
    double mx = 0.0;
    for (size_t l = 0; l < b->len; l++) {
        double fx = r[l], fy = r[b->len + l], fz = r[2 * b->len + l];
        double f2 = fx * fx + fy * fy + fz * fz;
        if (isnan(f2) || f2 > mx)
            mx = f2;
    }
    return sqrt(mx);
}

/* r = -g on the box nodes (g node by node, the lattice's layout). */
static void box_gather_neg(const struct lattice *L, const region *R, const box_geom *b, const double *g, float *r)
{
    for (int Z = 0; Z < b->nz; Z++)
        for (int Y = 0; Y < b->ny; Y++) {
            const size_t o = box_row(b, Y, Z), i0 = lattice_node(L, R->lo[0], R->lo[1] + Y, R->lo[2] + Z);
            const double *gi = g + 3 * i0;
            for (int t = 0; t < b->nx; t++) {
                r[o + t] = (float)-gi[3 * t];
                r[b->len + o + t] = (float)-gi[3 * t + 1];
                r[2 * b->len + o + t] = (float)-gi[3 * t + 2];
            }
        }
}

/* x = x + dx on the box nodes. */
static void box_scatter_add(const struct lattice *L, const region *R, const box_geom *b, const float *dx, double *x)
{
    for (int Z = 0; Z < b->nz; Z++)
        for (int Y = 0; Y < b->ny; Y++) {
            const size_t o = box_row(b, Y, Z), i0 = lattice_node(L, R->lo[0], R->lo[1] + Y, R->lo[2] + Z);
            double *xi = x + 3 * i0;
            for (int t = 0; t < b->nx; t++) {
                xi[3 * t] += (double)dx[o + t];
                xi[3 * t + 1] += (double)dx[b->len + o + t];
                xi[3 * t + 2] += (double)dx[2 * b->len + o + t];
            }
        }
}

/* Four box vectors (r, p, q = B p, dx) of 3 len floats, the box-local blocks and the
 * product's plane buffer, grown as windows grow. */
static int box_work(relax_solver *s, const region *R, size_t len, df_error *e)
{
    size_t need = 12 * len + lat_box_block_floats(R->lo, R->hi) + lat_box_tmp_floats(R->lo, R->hi);
    if (need <= s->bw_cap)
        return DF_OK;
    float *w = realloc(s->bw, need * sizeof *w);
    if (!w)
        return df_error_set(e, DF_EMEM, "relax: out of memory (window of %zu nodes)", len);
    s->bw = w;
    s->bw_cap = need;
    return DF_OK;
}

int relax_newton_box(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e)
{
    const struct lattice *L = s->L;
    if (L->periodic) /* the box-local layout does not wrap: the CG */
        return relax_cg_region(s, R, opt, st, e);
    double *x = L->x, *g = s->g;
    long nge = 0, it = 0, inner = 0;
    double E = NAN;
    if (opt->g_start) /* the caller's gradient of these positions: one box evaluation less */
        region_copy(R, opt->g_start, g);
    else {
        E = lat_kernel(L, LAT_OP_GRAD, x, NULL, g, R->lo, R->hi);
        nge++;
    }
    double res = region_max_norm(R, g);
    if ((!opt->g_start && !isfinite(E)) || !isfinite(res))
        return df_error_set(e, DF_ENUM, "relax: non-finite energy or force at the start of a window (E = %g)", E);
    box_geom b;
    box_geom_init(&b, R);
    int rc = R->nodes > 0 ? box_work(s, R, b.len, e) : DF_OK;
    if (rc)
        return rc;
    float *r = s->bw, *p = r + 3 * b.len, *q = p + 3 * b.len, *dx = q + 3 * b.len;
    float *Gb = dx + 3 * b.len, *tmp = Gb + lat_box_block_floats(R->lo, R->hi);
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
        /* the linear system to half the tolerance at once: a window is a small
         * perturbation (strains ~1e-3), so the Newton step's nonlinear remainder is far
         * below it and one step nearly always suffices (newton.c's forcing term
         * min(0.1, res) res made two CG runs of a post-break window, the second
         * restarted from scratch: 7 % more window time on the 50^3 onset stretch) */
        const double inner_tol = 0.5 * opt->tol_force;
        memset(r, 0, 3 * b.len * sizeof *r); /* ghosts: the fixed nodes */
        memset(dx, 0, 3 * b.len * sizeof *dx);
        box_gather_neg(L, R, &b, g, r); /* r = -g, dx = 0, p = r */
        memcpy(p, r, 3 * b.len * sizeof *p);
        lattice_hess_blocks_boxlocal(L, x, Gb, R->lo, R->hi);
        double rr = box_dot(&b, r, r);
        /* max_i |r_i|^2 <= rr <= nodes max_i |r_i|^2: the max norm is computed only
         * where the 2-norm cannot decide the test alone */
        const double tol2 = inner_tol * inner_tol, tol2_all = (double)R->nodes * tol2;
        for (int k = 0; k < BOX_CG_MAX; k++) {
            lat_kernel_blocks_box(L, Gb, p, q, tmp, R->lo, R->hi);
            box_zero_ghosts(&b, q);
            double pq = box_dot(&b, p, q);
            if (!(pq > 0.0) || !(rr > 0.0))
                break;
            float alpha = (float)(rr / pq);
            box_axpby(&b, alpha, p, 1.0f, dx);
            box_axpby(&b, -alpha, q, 1.0f, r);
            inner++;
            double rr_new = box_dot(&b, r, r);
            if (rr_new <= tol2 || (rr_new <= tol2_all && box_max_norm(&b, r) <= inner_tol))
                break;
            box_axpby(&b, 1.0f, r, (float)(rr_new / rr), p);
            rr = rr_new;
        }
        box_scatter_add(L, R, &b, dx, x);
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
            for (size_t i = 0; i < 3 * b.len; i++) /* dx = -dx */
                dx[i] = -dx[i];
            box_scatter_add(L, R, &b, dx, x);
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
