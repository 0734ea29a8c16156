/* newton.c — RELAX_METHOD_FAST: inexact Newton minimisation of the elastic
 * energy (eqnEne) with an energy (Armijo) line search; each Newton step solves
 * H dx = -g (H: Gauss-Newton spring Hessian, frozen per Newton step as one
 * single-precision block per spring by lattice_hess_blocks) by conjugate gradients
 * preconditioned with one multigrid V-cycle on the reference stiffness (mg.c). The
 * inner CG runs in single precision on vectors stored by component, the layout of
 * the block product and of the multigrid's fine level: it only has to reduce the
 * residual by NEWTON_ETA; gradients, energies and the line search stay double.
 * Box solves use the plain CG of relax.c.
 *
 * Periodic lattices (3n + 2 unknowns: the positions, then the periods L_x, L_y;
 * docs/periodic.md): the same Newton iteration and line search over all n_dof
 * unknowns, and the inner CG runs in the reduced coordinates of relax.c's CG,
 * x = q + R p, L = S p (R p: the ramp (X/n_x) psc_x p_x e_x + (Y/n_y) psc_y p_y e_y,
 * S = diag(psc)), on the operator T^T H T with H the frozen 3n + 2 block Hessian
 * (lattice_block_residual_dof: the seam springs couple positions and periods) and
 * T = [I R; 0 S]. Why: a step in p is a uniform strain of the layer, which is
 * (nearly) an eigenvector of H, so T^T H T is block-diagonal up to a coupling of
 * rank 2, smooth per layer (the layers' different stiffnesses, free top and bottom,
 * cracks); the preconditioner is block-diagonal accordingly: one V-cycle on the
 * positions' block (mg.c, periods held fixed, null space the three translations) and
 * the exact inverse of the 2x2 periods' block (per_block, two products per Newton
 * step). In the original coordinates a period step would strain the seam springs
 * only and the block preconditioner would see the stiff seam, not the soft uniform
 * strain. The Newton step is the same in either coordinates (T is linear); it goes
 * back through T, loses its mean translation (relax_rigid_mode: 3 modes), and the
 * line search is over (x, L). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "lattice/bigmem.h"
#include "solve/mg.h"
#include "solve/relax_impl.h"

#include <time.h>

static double nt_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

#define NEWTON_ETA 1e-3    /* inner CG: reduce max|r| by this factor per Newton step */
#define NEWTON_KMAX 400    /* inner CG iteration cap */
#define NEWTON_FLOOR 0.7   /* inner CG stops at NEWTON_FLOOR * tol_force at the latest */

int newton_prepare(relax_solver *s, df_error *e)
{
    /* n_dof: the 3n positions, then the periods on periodic lattices */
    if (!s->ndx && !(s->ndx = bigmem_alloc(s->ndof * sizeof(double))))
        return df_error_set(e, DF_EMEM, "relax: out of memory (Newton step)");
    float **v[] = {&s->nr, &s->nz, &s->np, &s->nq, &s->nd, &s->nv};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (!*v[i] && (i < 5 || s->L->periodic) && !(*v[i] = bigmem_alloc(s->ndof * sizeof(float))))
            return df_error_set(e, DF_EMEM, "relax: out of memory (Newton vectors)");
    if (!s->hblk && !(s->hblk = bigmem_alloc(lattice_hess_block_floats(s->L) * sizeof(float))))
        return df_error_set(e, DF_EMEM, "relax: out of memory (frozen Hessian)");
    if (!s->mg)
        return mg_create(s->L, &s->mg, e);
    return DF_OK;
}

/* The zero-energy modes of the lattice, the ones a Newton step is cleaned of
 * (remove_rigid): free sides: the three translations and the three infinitesimal
 * rotations about the centroid; periodic in x and y: the three translations only
 * (a rotation turns the periods' directions, which the energy sees), the periods
 * untouched. Mode k at positions x into m (n_dof values, not normalised). */
int relax_n_rigid_modes(const struct lattice *L) { return L->periodic ? 3 : 6; }

void relax_rigid_mode(const struct lattice *L, const double *x, int k, double *m)
{
    memset(m, 0, sizeof(double) * L->ndof);
    double c[3] = {0, 0, 0};
    for (size_t i = 0; i < L->n; i++)
        for (int q = 0; q < 3; q++)
            c[q] += x[3 * i + q] / (double)L->n;
    for (size_t i = 0; i < L->n; i++) {
        double *mi = m + 3 * i, p[3] = {x[3 * i] - c[0], x[3 * i + 1] - c[1], x[3 * i + 2] - c[2]};
        if (k < 3)
            mi[k] = 1.0;
        else { /* e_a x p, a = k - 3 */
            int a = k - 3, b = (a + 1) % 3, cc = (a + 2) % 3;
            mi[cc] = p[b];
            mi[b] = -p[cc];
        }
    }
}

/* Periodic lattices: the mean translation only (the zero modes there). */
static void remove_translation(const struct lattice *L, double *dx)
{
    double t[3] = {0, 0, 0};
    for (size_t k = 0; k < L->n; k++)
        for (int q = 0; q < 3; q++)
            t[q] += dx[3 * k + q];
    for (size_t k = 0; k < L->n; k++)
        for (int q = 0; q < 3; q++)
            dx[3 * k + q] -= t[q] / (double)L->n;
}

/* Remove the rigid-body part (translation + infinitesimal rotation about the
 * centroid, least squares) of a Newton step dx at positions x: the energy does
 * not see it, and without this the block could drift or tilt from one solve to
 * the next. Per-plane partial sums added in order: thread-count independent.
 * Periodic lattices: the translation only (relax_rigid_mode). */
static void remove_rigid(const struct lattice *L, const double *x, double *dx)
{
    if (L->periodic) {
        remove_translation(L, dx);
        return;
    }
    double part[LAT_MAXROW][16];
    const int sz = L->sz;
    const size_t plane = (size_t)L->sx * L->sy;
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < sz; Z++) {
        double a[16] = {0};
        for (size_t k = Z * plane; k < (Z + 1) * plane; k++) {
            const double *r = x + 3 * k, *d = dx + 3 * k;
            a[0] += 1;
            a[1] += r[0];
            a[2] += r[1];
            a[3] += r[2];
            a[4] += r[0] * r[0];
            a[5] += r[1] * r[1];
            a[6] += r[2] * r[2];
            a[7] += r[0] * r[1];
            a[8] += r[0] * r[2];
            a[9] += r[1] * r[2];
            a[10] += d[0];
            a[11] += d[1];
            a[12] += d[2];
            a[13] += r[1] * d[2] - r[2] * d[1];
            a[14] += r[2] * d[0] - r[0] * d[2];
            a[15] += r[0] * d[1] - r[1] * d[0];
        }
        memcpy(part[Z], a, sizeof a);
    }
    double S[16] = {0};
    for (int Z = 0; Z < sz; Z++)
        for (int q = 0; q < 16; q++)
            S[q] += part[Z][q];
    const double n = S[0], c[3] = {S[1] / n, S[2] / n, S[3] / n}, t[3] = {S[10] / n, S[11] / n, S[12] / n};
    /* centred second moments and torque-like moment b = sum (r - c) x dx */
    double xx = S[4] - n * c[0] * c[0], yy = S[5] - n * c[1] * c[1], zz = S[6] - n * c[2] * c[2];
    double xy = S[7] - n * c[0] * c[1], xz = S[8] - n * c[0] * c[2], yz = S[9] - n * c[1] * c[2];
    double b[3] = {S[13] - (c[1] * S[12] - c[2] * S[11]), S[14] - (c[2] * S[10] - c[0] * S[12]),
                   S[15] - (c[0] * S[11] - c[1] * S[10])};
    double I[9] = {yy + zz, -xy, -xz, -xy, xx + zz, -yz, -xz, -yz, xx + yy};
    double c00 = I[4] * I[8] - I[5] * I[7], c01 = I[5] * I[6] - I[3] * I[8], c02 = I[3] * I[7] - I[4] * I[6];
    double det = I[0] * c00 + I[1] * c01 + I[2] * c02;
    if (!(fabs(det) > 0.0) || !isfinite(det))
        return;
    double Iv[9] = {c00, I[2] * I[7] - I[1] * I[8], I[1] * I[5] - I[2] * I[4],
                    c01, I[0] * I[8] - I[2] * I[6], I[2] * I[3] - I[0] * I[5],
                    c02, I[1] * I[6] - I[0] * I[7], I[0] * I[4] - I[1] * I[3]};
    double w[3];
    for (int r = 0; r < 3; r++)
        w[r] = (Iv[3 * r] * b[0] + Iv[3 * r + 1] * b[1] + Iv[3 * r + 2] * b[2]) / det;
    const size_t nn = L->n;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < nn; k++) {
        const double *r = x + 3 * k;
        double *d = dx + 3 * k;
        double px = r[0] - c[0], py = r[1] - c[1], pz = r[2] - c[2];
        d[0] -= t[0] + (w[1] * pz - w[2] * py);
        d[1] -= t[1] + (w[2] * px - w[0] * pz);
        d[2] -= t[2] + (w[0] * py - w[1] * px);
    }
}

/* ---- the inner CG's vectors: single precision, stored by component (u[c*n + i],
 * the layout of lattice_block_residual and mg_apply_f); reductions per plane in
 * double, added in plane order (thread-count independent) ---- */

static double soa_dot(const struct lattice *L, const float *a, const float *b)
{
    double part[LAT_MAXROW];
    const size_t n = L->n, plane = (size_t)L->sx * L->sy;
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < L->sz; Z++) {
        double s = 0.0;
        for (int c = 0; c < 3; c++) {
            const float *pa = a + c * n + Z * plane, *pb = b + c * n + Z * plane;
            double s4[4] = {0, 0, 0, 0};
            size_t t = 0;
            for (; t + 4 <= plane; t += 4)
                for (int u = 0; u < 4; u++)
                    s4[u] += (double)pa[t + u] * pb[t + u];
            for (; t < plane; t++)
                s4[0] += (double)pa[t] * pb[t];
            s += (s4[0] + s4[1]) + (s4[2] + s4[3]);
        }
        part[Z] = s;
    }
    double s = 0.0;
    for (int Z = 0; Z < L->sz; Z++)
        s += part[Z];
    for (size_t k = 3 * n; k < L->ndof; k++) /* periodic: the periods' entries */
        s += (double)a[k] * b[k];
    return s;
}

/* dx += alpha q, r -= alpha Hq; returns max over nodes of |r| */
static double soa_step(const struct lattice *L, float alpha, const float *q, const float *Hq, float *dx, float *r)
{
    double part[LAT_MAXROW];
    const size_t n = L->n, plane = (size_t)L->sx * L->sy;
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < L->sz; Z++) {
        const size_t i0 = Z * plane;
        for (size_t i = i0; i < i0 + plane; i++) {
            dx[i] += alpha * q[i];
            dx[n + i] += alpha * q[n + i];
            dx[2 * n + i] += alpha * q[2 * n + i];
            r[i] -= alpha * Hq[i];
            r[n + i] -= alpha * Hq[n + i];
            r[2 * n + i] -= alpha * Hq[2 * n + i];
        }
        float mx = 0.0f;
        for (size_t i = i0; i < i0 + plane; i++) {
            float f2 = r[i] * r[i] + r[n + i] * r[n + i] + r[2 * n + i] * r[2 * n + i];
            mx = (f2 > mx || f2 != f2) ? f2 : mx; /* a NaN sticks: the caller sees it */
        }
        part[Z] = mx;
    }
    double mx = 0.0;
    for (int Z = 0; Z < L->sz; Z++)
        if (isnan(part[Z]) || part[Z] > mx)
            mx = part[Z];
    return sqrt(mx);
}

/* q = z + beta q (n_dof: the periods' entries too) */
static void soa_xpby(const struct lattice *L, const float *z, float beta, float *q)
{
    const size_t n3 = L->ndof;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n3; i++)
        q[i] = z[i] + beta * q[i];
}

/* ---- periodic lattices: the inner CG in reduced coordinates (top of the file) ---- */

/* v += R p on a by-component vector: v_x,i += (X_i/n_x) psc_x p_x, v_y,i += (Y_i/n_y) psc_y p_y */
static void per_ramp_add(const relax_solver *s, const float p[2], float *v)
{
    const struct lattice *L = s->L;
    const size_t n = L->n;
    const double ux = s->psc[0] * p[0], uy = s->psc[1] * p[1];
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < L->sz; Z++)
        for (int Y = 0; Y < L->sy; Y++) {
            const size_t i0 = lattice_node(L, 0, Y, Z);
            const float vy = (float)((double)Y / L->sy * uy);
            for (int X = 0; X < L->sx; X++) {
                v[i0 + X] += (float)((double)X / L->sx * ux);
                v[n + i0 + X] += vy;
            }
        }
}

/* a = the ramp's sums of y: sum_i (X_i/n_x) y_x,i, sum_i (Y_i/n_y) y_y,i; per plane, then
 * in plane order (thread-count independent) */
static void per_ramp_dot(const relax_solver *s, const float *y, double a[2])
{
    const struct lattice *L = s->L;
    const size_t n = L->n;
    double part[LAT_MAXROW][2];
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < L->sz; Z++) {
        double ax = 0.0, ay = 0.0;
        for (int Y = 0; Y < L->sy; Y++) {
            const size_t i0 = lattice_node(L, 0, Y, Z);
            double rx = 0.0, ry = 0.0;
            for (int X = 0; X < L->sx; X++) {
                rx += (double)X * y[i0 + X];
                ry += (double)y[n + i0 + X];
            }
            ax += rx;
            ay += (double)Y * ry;
        }
        part[Z][0] = ax;
        part[Z][1] = ay;
    }
    a[0] = a[1] = 0.0;
    for (int Z = 0; Z < L->sz; Z++)
        a[0] += part[Z][0], a[1] += part[Z][1];
    a[0] /= L->sx;
    a[1] /= L->sy;
}

/* Hq = T^T H T q, the reduced Hessian (q: n_dof, the periods' entries p last) */
static void per_hess(relax_solver *s, const float *q, float *Hq)
{
    const size_t n3 = s->n3;
    float *v = s->nv;
    memcpy(v, q, sizeof(float) * n3);
    per_ramp_add(s, q + n3, v);
    v[n3] = (float)(s->psc[0] * q[n3]);
    v[n3 + 1] = (float)(s->psc[1] * q[n3 + 1]);
    lattice_block_residual_dof(s->L, s->hblk, NULL, v, Hq);
    double a[2];
    per_ramp_dot(s, Hq, a);
    Hq[n3] = (float)(s->psc[0] * ((double)Hq[n3] + a[0]));
    Hq[n3 + 1] = (float)(s->psc[1] * ((double)Hq[n3 + 1] + a[1]));
}

/* The periods' 2x2 block of T^T H T (two products) and its inverse into s->pinv: the
 * preconditioner's period part. Not positive definite (a degenerate cracked state):
 * the inverse diagonal of a node's stiffness instead. */
static void per_block(relax_solver *s)
{
    const size_t n3 = s->n3;
    float *ek = s->np, *y = s->nq;
    double D[4];
    for (int k = 0; k < 2; k++) {
        memset(ek, 0, sizeof(float) * s->ndof);
        ek[n3 + k] = 1.0f;
        per_hess(s, ek, y);
        D[2 * k] = y[n3];
        D[2 * k + 1] = y[n3 + 1];
    }
    const double off = 0.5 * (D[1] + D[2]), det = D[0] * D[3] - off * off;
    if (D[0] > 0.0 && D[3] > 0.0 && det > 0.0 && isfinite(det)) {
        s->pinv[0] = D[3] / det;
        s->pinv[1] = s->pinv[2] = -off / det;
        s->pinv[3] = D[0] / det;
    } else {
        const double kd = 2.0 * s->L->k[0] + 4.0 * s->L->k[3];
        s->pinv[0] = s->pinv[3] = 1.0 / (kd > 0 ? kd : 1.0);
        s->pinv[1] = s->pinv[2] = 0.0;
    }
}

/* The inner CG's operator and preconditioner: free lattices, H and one V-cycle;
 * periodic ones, T^T H T and diag(V-cycle, periods' block^-1) */
static void inner_hess(relax_solver *s, const float *q, float *Hq)
{
    if (s->L->periodic)
        per_hess(s, q, Hq);
    else
        lattice_block_residual(s->L, s->hblk, NULL, q, Hq);
}

static void inner_precond(relax_solver *s, const float *r, float *z)
{
    mg_apply_f(s->mg, s->L, r, z);
    if (s->L->periodic) {
        const size_t n3 = s->n3;
        const double r0 = r[n3], r1 = r[n3 + 1];
        z[n3] = (float)(s->pinv[0] * r0 + s->pinv[1] * r1);
        z[n3 + 1] = (float)(s->pinv[2] * r0 + s->pinv[3] * r1);
    }
}

/* periodic: soa_step's update of the periods' entries; returns their residual as a
 * force per node, the outer residual's weighting (region tail_w, lattice_period_residual)
 * in reduced units (dE/dp = psc dE/dL at equilibrium of the positions) */
static double per_step_tail(const relax_solver *s, const region *R, float alpha, const float *q, const float *Hq,
                            float *dx, float *r)
{
    const size_t n3 = s->n3;
    double mx = 0.0;
    for (int k = 0; k < 2; k++) {
        dx[n3 + k] += alpha * q[n3 + k];
        r[n3 + k] -= alpha * Hq[n3 + k];
        double f = fabs(R->tail_w[k] / s->psc[k] * r[n3 + k]);
        if (isnan(f) || f > mx)
            mx = f;
    }
    return mx;
}

/* periodic: r's periods' entries = -(T^T g)_p = -psc (dE/dL + R^T dE/dx), g node by node */
static void per_rhs(const relax_solver *s, const double *g, float *r)
{
    double a[2];
    relax_period_moments(s, g, a);
    for (int k = 0; k < 2; k++)
        r[s->n3 + k] = (float)(-s->psc[k] * (g[s->n3 + k] + a[k]));
}

/* periodic: the step (dq, dp) -> (dx, dL) = T (dq, dp); dx holds dq on entry */
static void per_step_back(const relax_solver *s, const float *dpf, double *dx)
{
    const struct lattice *L = s->L;
    const double ux = s->psc[0] * dpf[0], uy = s->psc[1] * dpf[1];
    for (int Z = 0; Z < L->sz; Z++)
        for (int Y = 0; Y < L->sy; Y++)
            for (int X = 0; X < L->sx; X++) {
                double *di = dx + 3 * lattice_node(L, X, Y, Z);
                di[0] += (double)X / L->sx * ux;
                di[1] += (double)Y / L->sy * uy;
            }
    dx[s->n3] = ux;
    dx[s->n3 + 1] = uy;
}

int relax_newton_region(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e)
{
    struct lattice *L = s->L;
    /* windows: the CG */
    if (!region_is_full(R, L))
        return relax_cg_region(s, R, opt, st, e);
    int rc = newton_prepare(s, e);
    if (rc)
        return rc;
    double t0 = nt_now();
    memset(s->prof, 0, sizeof s->prof);
    if ((rc = mg_update(s->mg, L, e)))
        return rc;
    s->prof[0] += nt_now() - t0;
    const int lo[3] = {0, 0, 0}, hi[3] = {L->sx - 1, L->sy - 1, L->sz - 1};
    double *x = L->x, *g = s->g, *gt = s->gt, *x0 = s->x0;
    float *r = s->nr, *z = s->nz, *q = s->np, *Hq = s->nq, *dxf = s->nd;
    double *dx = s->ndx;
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
        /* floor 0.7 tol: near the solution the step's nonlinear error (~0.2 res^2) is
         * negligible, so the new residual is the inner one; 0.3 tol (before 2026-12-14)
         * overshot by 3-8x and cost ~1 PCG iteration per solve after a break (50^3 onset
         * step: 29.7 s vs 33.9 s, median of 3; same broken springs) */
        double inner_tol = fmax(NEWTON_FLOOR * opt->tol_force, eta_t * res);
        /* the Hessian is fixed during the inner solve: its blocks once per Newton step,
         * then products without square roots on single-precision vectors by component
         * (bench/RESULTS.md, 2026-12-15) */
        t0 = nt_now();
        lattice_hess_blocks(L, x, s->hblk);
        if (L->periodic)
            per_block(s);
        s->prof[2] += nt_now() - t0;
        lattice_vec_to_comp(L, g, -1.0, r);
        if (L->periodic)
            per_rhs(s, g, r);
        memset(dxf, 0, sizeof(float) * s->ndof);
        t0 = nt_now();
        inner_precond(s, r, z);
        s->prof[1] += nt_now() - t0;
        memcpy(q, z, sizeof(float) * s->ndof);
        double rz = soa_dot(L, r, z);
        for (int k = 0; k < NEWTON_KMAX; k++) {
            t0 = nt_now();
            inner_hess(s, q, Hq);
            s->prof[2] += nt_now() - t0;
            nge++;
            double qHq = soa_dot(L, q, Hq);
            if (!(qHq > 0.0) || !(rz > 0.0)) {
                /* negative curvature (compressed springs, exact Hessian) or a degenerate
                 * preconditioner: truncate (Steihaug); on the first iteration take the
                 * preconditioned steepest-descent direction */
                if (k == 0 && rz > 0.0)
                    memcpy(dxf, z, sizeof(float) * s->ndof);
                break;
            }
            double alpha = rz / qHq;
            double rmax = soa_step(L, (float)alpha, q, Hq, dxf, r);
            if (L->periodic) {
                double rp = per_step_tail(s, R, (float)alpha, q, Hq, dxf, r);
                if (isnan(rp) || rp > rmax)
                    rmax = rp;
            }
            inner++;
            if (rmax <= inner_tol)
                break;
            t0 = nt_now();
            inner_precond(s, r, z);
            s->prof[1] += nt_now() - t0;
            double rz_new = soa_dot(L, r, z);
            soa_xpby(L, z, (float)(rz_new / rz), q);
            rz = rz_new;
        }
        lattice_vec_from_comp(L, dxf, dx);
        if (L->periodic)
            per_step_back(s, dxf + s->n3, dx);
        remove_rigid(L, x, dx);
        double gp = region_dot(R, g, dx);
        int ok = 0;
        double Et = E, t = 1.0;
        if (gp < 0.0) {
            region_copy(R, x, x0);
            const double tolE = 1e-12 * fabs(E);
            for (int ls = 0; ls < 30; ls++) {
                region_xpty(R, x0, t, dx, x);
                t0 = nt_now();
                Et = lat_kernel(L, LAT_OP_GRAD, x, NULL, gt, lo, hi);
                s->prof[3] += nt_now() - t0;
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
    bigmem_free(s->nr);
    bigmem_free(s->nz);
    bigmem_free(s->np);
    bigmem_free(s->nq);
    bigmem_free(s->nd);
    bigmem_free(s->nv);
    bigmem_free(s->ndx);
    bigmem_free(s->hblk);
}

int relax_refresh_preconditioner(relax_solver *s, df_error *e)
{
    int rc = newton_prepare(s, e);
    return rc ? rc : mg_rebuild_current(s->mg, s->L, e);
}

void relax_preconditioner_geometry(const relax_solver *s, const double **x, const double **rest, size_t *n_rest)
{
    *x = *rest = NULL;
    *n_rest = (size_t)LAT_NDIR * s->L->sz;
    if (s->mg)
        mg_geometry(s->mg, x, rest);
}

int relax_restore_preconditioner(relax_solver *s, const double *x, const double *rest, df_error *e)
{
    int rc = newton_prepare(s, e);
    return rc ? rc : mg_rebuild_at(s->mg, s->L, x, rest, e);
}

long relax_last_inner_iterations(const relax_solver *s) { return s->last_inner; }


void relax_last_profile(const relax_solver *s, double t[4])
{
    memcpy(t, s->prof, sizeof s->prof);
}
