/* fracture.c — breaking rule and cascade of the paper's Sec. II.D (steps 3-5):
 * cached spring forces k(|r|-a) and node residuals F_alpha (eq. 3), a two-level
 * priority structure (top-2 per row (Y,Z), per plane Z), and the fast cascade:
 * local window solves around each break, accepted when the max residual is far
 * below the decision gap, grown or finished globally otherwise (docs/fracture.md). */
#include "fracture.h"

#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/progress.h"

struct frac_state {
    lattice *lat;
    relax_solver *solver;
    frac_options opt;
    int sx, sy, sz;        /* node counts per axis */
    size_t nn, nslots;
    double *force;         /* nslots: signed force k(|r|-a); 0 for broken/invalid */
    double *res;           /* nn: |F_alpha| */
    double *plane_res;     /* sz: max res per plane */
    double *row_m1, *row_m2; /* sz*sy: top-2 metrics per row (Y,Z) of spring origins */
    size_t *row_s1, *row_s2;
    double *pl_m1, *pl_m2; /* sz: top-2 per plane */
    size_t *pl_s1, *pl_s2;
    double *save_pos, *save_force; /* verify mode */
    frac_stats st;
};

static inline size_t node_at(const frac_state *f, int X, int Y, int Z)
{
    return (size_t)X + (size_t)f->sx * ((size_t)Y + (size_t)f->sy * (size_t)Z);
}

static inline double metric_of(const frac_state *f, double force)
{
    return f->opt.mode == BREAK_MAGNITUDE ? fabs(force) : force;
}

static inline int better(double ma, size_t sa, double mb, size_t sb)
{
    return ma > mb || (ma == mb && sa < sb);
}

static inline void top2_insert(double m, size_t s, double *m1, size_t *s1, double *m2, size_t *s2)
{
    if (better(m, s, *m1, *s1)) {
        *m2 = *m1;
        *s2 = *s1;
        *m1 = m;
        *s1 = s;
    } else if (better(m, s, *m2, *s2)) {
        *m2 = m;
        *s2 = s;
    }
}

void frac_options_from_params(frac_options *o, const df_params *p)
{
    memset(o, 0, sizeof *o);
    o->mode = p->fracture.mode;
    o->relax = p->elastic.relax;
    o->stop = p->elastic.stop;
    o->F_c = p->elastic.F_c;
    o->tol_force = p->elastic.tol_force;
    o->tol_energy = p->elastic.tol_energy;
    o->max_iter = p->elastic.max_iter;
    o->safety_c = 0.1;
    o->window0 = 3;
    o->window_max_frac = 0.1;
    o->method = RELAX_METHOD_FAST;
}

int frac_create(lattice *lat, relax_solver *solver, const frac_options *opt, frac_state **out, df_error *e)
{
    *out = NULL;
    frac_state *f = calloc(1, sizeof *f);
    if (!f)
        return df_error_set(e, DF_EMEM, "fracture: out of memory");
    f->lat = lat;
    f->solver = solver;
    f->opt = *opt;
    if (f->opt.window0 < 1)
        f->opt.window0 = 1;
    lattice_dims(lat, &f->sx, &f->sy, &f->sz);
    f->nn = lattice_n_nodes(lat);
    f->nslots = lattice_n_slots(lat);
    /* the id layout we rely on (lattice.h: sid = d*n_nodes + node, node X-fastest) */
    if (f->nn != (size_t)f->sx * f->sy * f->sz || f->nslots != LAT_NDIR * f->nn ||
        lattice_node(lat, 1, 0, 0) != 1 || lattice_node(lat, 0, 1, 0) != (size_t)f->sx ||
        lattice_node(lat, 0, 0, 1) != (size_t)f->sx * f->sy ||
        lattice_spring_id(lat, 0, 0, 1, 2) != 2 * f->nn + (size_t)f->sx * f->sy) {
        free(f);
        return df_error_set(e, DF_ENUM, "fracture: unexpected lattice node/spring numbering");
    }
    size_t nrow = (size_t)f->sz * f->sy;
    f->force = calloc(f->nslots, sizeof *f->force);
    f->res = calloc(f->nn, sizeof *f->res);
    f->plane_res = calloc((size_t)f->sz, sizeof(double));
    f->row_m1 = malloc(nrow * sizeof(double));
    f->row_m2 = malloc(nrow * sizeof(double));
    f->row_s1 = malloc(nrow * sizeof(size_t));
    f->row_s2 = malloc(nrow * sizeof(size_t));
    f->pl_m1 = malloc((size_t)f->sz * sizeof(double));
    f->pl_m2 = malloc((size_t)f->sz * sizeof(double));
    f->pl_s1 = malloc((size_t)f->sz * sizeof(size_t));
    f->pl_s2 = malloc((size_t)f->sz * sizeof(size_t));
    if (!f->force || !f->res || !f->plane_res || !f->row_m1 || !f->row_m2 || !f->row_s1 || !f->row_s2 || !f->pl_m1 ||
        !f->pl_m2 || !f->pl_s1 || !f->pl_s2) {
        frac_free(f);
        return df_error_set(e, DF_EMEM, "fracture: out of memory for %zu spring slots", (size_t)LAT_NDIR * f->nn);
    }
    if (f->opt.verify) {
        f->save_pos = malloc(3 * f->nn * sizeof(double));
        f->save_force = malloc(f->nslots * sizeof(double));
        if (!f->save_pos || !f->save_force) {
            frac_free(f);
            return df_error_set(e, DF_EMEM, "fracture: out of memory (verify buffers)");
        }
    }
    frac_refresh(f);
    *out = f;
    return DF_OK;
}

void frac_free(frac_state *f)
{
    if (!f)
        return;
    free(f->force);
    free(f->res);
    free(f->plane_res);
    free(f->row_m1);
    free(f->row_m2);
    free(f->row_s1);
    free(f->row_s2);
    free(f->pl_m1);
    free(f->pl_m2);
    free(f->pl_s1);
    free(f->pl_s2);
    free(f->save_pos);
    free(f->save_force);
    free(f);
}

/* --- caches ------------------------------------------------------------- */

/* Forces of all springs whose origin lies in [lo,hi] (already clipped). */
static size_t box_nodes(const int lo[3], const int hi[3])
{
    return (size_t)(hi[0] - lo[0] + 1) * (size_t)(hi[1] - lo[1] + 1) * (size_t)(hi[2] - lo[2] + 1);
}

static void update_forces(frac_state *f, const int lo[3], const int hi[3])
{
    lattice_spring_forces_box(f->lat, lo, hi, f->force);
}

/* |F_alpha| of the nodes in [lo,hi] from the cached forces (eq. 3). */
static void update_residuals(frac_state *f, const int lo[3], const int hi[3])
{
    const double *r = lattice_positions_const(f->lat);
#pragma omp parallel for schedule(static) if (box_nodes(lo, hi) > LAT_PAR_NODES)
    for (int Z = lo[2]; Z <= hi[2]; Z++)
        for (int Y = lo[1]; Y <= hi[1]; Y++)
            for (int X = lo[0]; X <= hi[0]; X++) {
                size_t a = node_at(f, X, Y, Z);
                double F[3] = {0, 0, 0};
                for (int d = 0; d < LAT_NDIR; d++)
                    for (int sgn = 1; sgn >= -1; sgn -= 2) {
                        int X2 = X + sgn * LAT_DIR[d][0], Y2 = Y + sgn * LAT_DIR[d][1], Z2 = Z + sgn * LAT_DIR[d][2];
                        if (X2 < 0 || X2 >= f->sx || Y2 < 0 || Y2 >= f->sy || Z2 < 0 || Z2 >= f->sz)
                            continue;
                        size_t b = node_at(f, X2, Y2, Z2);
                        double fs = f->force[(size_t)d * f->nn + (sgn > 0 ? a : b)];
                        if (fs == 0.0)
                            continue;
                        double u0 = r[3 * b] - r[3 * a], u1 = r[3 * b + 1] - r[3 * a + 1], u2 = r[3 * b + 2] - r[3 * a + 2];
                        double len = sqrt(u0 * u0 + u1 * u1 + u2 * u2);
                        if (len <= 0)
                            continue;
                        double s = fs / len; /* tension pulls a toward b */
                        F[0] += s * u0;
                        F[1] += s * u1;
                        F[2] += s * u2;
                    }
                f->res[a] = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
            }
}

static void update_rows(frac_state *f, int Z0, int Z1, int Y0, int Y1)
{
#pragma omp parallel for schedule(static) if ((size_t)(Z1 - Z0 + 1) * (size_t)(Y1 - Y0 + 1) * (size_t)f->sx > LAT_PAR_NODES)
    for (int Z = Z0; Z <= Z1; Z++)
        for (int Y = Y0; Y <= Y1; Y++) {
            double m1 = -INFINITY, m2 = -INFINITY;
            size_t s1 = SIZE_MAX, s2 = SIZE_MAX;
            size_t n0 = node_at(f, 0, Y, Z);
            for (int d = 0; d < LAT_NDIR; d++) {
                size_t base = (size_t)d * f->nn + n0;
                for (int X = 0; X < f->sx; X++) {
                    double m = metric_of(f, f->force[base + (size_t)X]);
                    if (m >= m2)
                        top2_insert(m, base + (size_t)X, &m1, &s1, &m2, &s2);
                }
            }
            size_t row = (size_t)Z * f->sy + (size_t)Y;
            f->row_m1[row] = m1;
            f->row_m2[row] = m2;
            f->row_s1[row] = s1;
            f->row_s2[row] = s2;
        }
}

static void update_planes(frac_state *f, int Z0, int Z1)
{
    for (int Z = Z0; Z <= Z1; Z++) {
        double m1 = -INFINITY, m2 = -INFINITY;
        size_t s1 = SIZE_MAX, s2 = SIZE_MAX;
        for (int Y = 0; Y < f->sy; Y++) {
            size_t row = (size_t)Z * f->sy + (size_t)Y;
            top2_insert(f->row_m1[row], f->row_s1[row], &m1, &s1, &m2, &s2);
            top2_insert(f->row_m2[row], f->row_s2[row], &m1, &s1, &m2, &s2);
        }
        f->pl_m1[Z] = m1;
        f->pl_m2[Z] = m2;
        f->pl_s1[Z] = s1;
        f->pl_s2[Z] = s2;
        double rmax = 0;
        size_t n0 = node_at(f, 0, 0, Z), n1 = n0 + (size_t)f->sx * f->sy;
        for (size_t n = n0; n < n1; n++)
            if (f->res[n] > rmax)
                rmax = f->res[n];
        f->plane_res[Z] = rmax;
    }
}

static void clip_box(const frac_state *f, const int lo[3], const int hi[3], int clo[3], int chi[3])
{
    int s[3] = {f->sx, f->sy, f->sz};
    for (int i = 0; i < 3; i++) {
        clo[i] = lo[i] < 0 ? 0 : lo[i];
        chi[i] = hi[i] > s[i] - 1 ? s[i] - 1 : hi[i];
    }
}

/* After nodes in [lo,hi] moved (or a spring with an end there broke): every
 * force with an end in the box, residuals of the box and its 1-node shell. */
static void update_box(frac_state *f, const int lo[3], const int hi[3])
{
    double t0 = progress_now();
    int lo1[3] = {lo[0] - 1, lo[1] - 1, lo[2] - 1}, hi1[3] = {hi[0] + 1, hi[1] + 1, hi[2] + 1};
    int a[3], b[3];
    clip_box(f, lo1, hi1, a, b);
    update_forces(f, a, b);
    update_residuals(f, a, b);
    update_rows(f, a[2], b[2], a[1], b[1]);
    update_planes(f, a[2], b[2]);
    f->st.wall_scan += progress_now() - t0;
}

/* Full refresh: every force, then every node residual |F_alpha| — from the
 * cached forces, or (g != NULL, after a global solve) from the solver's final
 * gradient g = dE/dr, the quantity the solve was stopped on, which saves a
 * second pass over the springs. */
static void refresh_all(frac_state *f, const double *g)
{
    double t0 = progress_now();
    int lo[3] = {0, 0, 0}, hi[3] = {f->sx - 1, f->sy - 1, f->sz - 1};
    update_forces(f, lo, hi);
    if (g) {
        const size_t nn = f->nn;
#pragma omp parallel for schedule(static)
        for (size_t a = 0; a < nn; a++) {
            const double *q = g + 3 * a;
            f->res[a] = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        }
    } else
        update_residuals(f, lo, hi);
    update_rows(f, 0, f->sz - 1, 0, f->sy - 1);
    update_planes(f, 0, f->sz - 1);
    f->st.wall_scan += progress_now() - t0;
}

void frac_refresh(frac_state *f) { refresh_all(f, NULL); }

static void global_top2(const frac_state *f, double *m1, size_t *s1, double *m2, size_t *s2)
{
    *m1 = *m2 = -INFINITY;
    *s1 = *s2 = SIZE_MAX;
    for (int Z = 0; Z < f->sz; Z++) {
        top2_insert(f->pl_m1[Z], f->pl_s1[Z], m1, s1, m2, s2);
        top2_insert(f->pl_m2[Z], f->pl_s2[Z], m1, s1, m2, s2);
    }
}

size_t frac_top(const frac_state *f, double *metric)
{
    double m1, m2;
    size_t s1, s2;
    global_top2(f, &m1, &s1, &m2, &s2);
    if (metric)
        *metric = m1;
    return s1;
}

double frac_max_residual(const frac_state *f)
{
    double r = 0;
    for (int Z = 0; Z < f->sz; Z++)
        if (f->plane_res[Z] > r)
            r = f->plane_res[Z];
    return r;
}

/* max residual on the shell [lo-1,hi+1] \ [lo,hi] (clipped). */
static double shell_residual(const frac_state *f, const int lo[3], const int hi[3])
{
    int lo1[3] = {lo[0] - 1, lo[1] - 1, lo[2] - 1}, hi1[3] = {hi[0] + 1, hi[1] + 1, hi[2] + 1};
    int a[3], b[3];
    clip_box(f, lo1, hi1, a, b);
    double r = 0;
    for (int Z = a[2]; Z <= b[2]; Z++)
        for (int Y = a[1]; Y <= b[1]; Y++)
            for (int X = a[0]; X <= b[0]; X++) {
                if (X >= lo[0] && X <= hi[0] && Y >= lo[1] && Y <= hi[1] && Z >= lo[2] && Z <= hi[2])
                    continue;
                double v = f->res[node_at(f, X, Y, Z)];
                if (v > r)
                    r = v;
            }
    return r;
}

double frac_metric(const frac_state *f, size_t sid) { return metric_of(f, f->force[sid]); }
double frac_force(const frac_state *f, size_t sid) { return f->force[sid]; }
const frac_stats *frac_get_stats(const frac_state *f) { return &f->st; }
void frac_reset_stats(frac_state *f) { memset(&f->st, 0, sizeof f->st); }

/* --- solves --------------------------------------------------------------- */

static void fill_relax_opt(const frac_state *f, double tol, relax_options *ro)
{
    ro->method = f->opt.method;
    ro->stop = f->opt.stop;
    ro->tol_force = tol;
    ro->tol_energy = f->opt.tol_energy;
    ro->max_iter = f->opt.max_iter;
}

int frac_relax_global(frac_state *f, double tol, relax_stats *st, df_error *e)
{
    relax_options ro;
    relax_stats rs;
    fill_relax_opt(f, tol, &ro);
    double t0 = progress_now();
    int rc = relax_solve(f->solver, &ro, &rs, e);
    f->st.wall_global += progress_now() - t0;
#ifdef FRAC_DEBUG
    {
        double pr[4];
        relax_last_profile(f->solver, pr);
        fprintf(stderr, "  global tol %.3g: %.2f ms, %ld it, %ld inner, %ld evals, res %.3g | mg %.2f V %.2f Hv %.2f ls %.2f ms\n", tol,
                1e3 * (progress_now() - t0), rs.iterations, relax_last_inner_iterations(f->solver), rs.gradient_evals,
                rs.max_residual, 1e3 * pr[0], 1e3 * pr[1], 1e3 * pr[2], 1e3 * pr[3]);
    }
#endif
    if (rc)
        return rc;
    f->st.iterations += rs.iterations;
    if (st)
        *st = rs;
    refresh_all(f, relax_gradient(f->solver));
    return DF_OK;
}

static int relax_box(frac_state *f, const int lo[3], const int hi[3], double tol, df_error *e)
{
    relax_options ro;
    relax_stats rs;
    fill_relax_opt(f, tol, &ro);
    ro.stop = STOP_FORCE;
    double t0 = progress_now();
    int rc = relax_solve_box(f->solver, lo, hi, &ro, &rs, e);
    f->st.wall_box += progress_now() - t0;
#ifdef FRAC_DEBUG
    fprintf(stderr, "  box %dx%dx%d: %.2f ms, %ld it, res %.3g\n", hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1,
            1e3 * (progress_now() - t0), rs.iterations, rs.max_residual);
#endif
    if (rc)
        return rc;
    f->st.relax_box++;
    f->st.iterations += rs.iterations;
    update_box(f, lo, hi);
    return DF_OK;
}

void frac_break_now(frac_state *f, size_t sid)
{
    if (lattice_is_broken(f->lat, sid))
        return;
    lattice_break(f->lat, sid);
    relax_notify_break(f->solver, sid);
    int X, Y, Z, d;
    lattice_spring_ends(f->lat, sid, &X, &Y, &Z, &d);
    int lo[3] = {X < X + LAT_DIR[d][0] ? X : X + LAT_DIR[d][0], Y < Y + LAT_DIR[d][1] ? Y : Y + LAT_DIR[d][1],
                 Z < Z + LAT_DIR[d][2] ? Z : Z + LAT_DIR[d][2]};
    int hi[3] = {X > X + LAT_DIR[d][0] ? X : X + LAT_DIR[d][0], Y > Y + LAT_DIR[d][1] ? Y : Y + LAT_DIR[d][1],
                 Z > Z + LAT_DIR[d][2] ? Z : Z + LAT_DIR[d][2]};
    update_box(f, lo, hi);
}

/* Window of half-width w around spring sid. */
static void window(const frac_state *f, size_t sid, int w, int lo[3], int hi[3])
{
    int X, Y, Z, d;
    lattice_spring_ends(f->lat, sid, &X, &Y, &Z, &d);
    int a[3] = {X, Y, Z}, b[3] = {X + LAT_DIR[d][0], Y + LAT_DIR[d][1], Z + LAT_DIR[d][2]};
    int l[3], h[3];
    for (int i = 0; i < 3; i++) {
        l[i] = (a[i] < b[i] ? a[i] : b[i]) - w;
        h[i] = (a[i] > b[i] ? a[i] : b[i]) + w;
    }
    clip_box(f, l, h, lo, hi);
}

static double box_volume(const int lo[3], const int hi[3])
{
    return (double)(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
}

/* verify mode: compare the fast decision (break s_fast, yes) against an exact
 * global solve from the same state; restore the state afterwards. */
static int verify_decision(frac_state *f, size_t s_fast, double R_fast, df_error *e)
{
    double *pos = lattice_positions(f->lat);
    memcpy(f->save_pos, pos, 3 * f->nn * sizeof(double));
    memcpy(f->save_force, f->force, f->nslots * sizeof(double));
    frac_stats keep = f->st;
    int rc = frac_relax_global(f, f->opt.tol_force, NULL, e);
    if (rc)
        return rc;
    double m1;
    size_t s1 = frac_top(f, &m1);
    double maxdiff = 0;
    for (size_t i = 0; i < f->nslots; i++) {
        double dd = fabs(f->force[i] - f->save_force[i]);
        if (dd > maxdiff)
            maxdiff = dd;
    }
    keep.verify_checks++;
    if (s1 != s_fast || !(m1 > f->opt.F_c))
        keep.verify_mismatch++;
    if (R_fast > 0 && maxdiff / R_fast > keep.verify_max_amp)
        keep.verify_max_amp = maxdiff / R_fast;
    memcpy(lattice_positions(f->lat), f->save_pos, 3 * f->nn * sizeof(double));
    frac_refresh(f);
    keep.wall_scan = f->st.wall_scan;
    f->st = keep;
    return DF_OK;
}

static int do_break(frac_state *f, size_t sid, frac_break_fn on_break, void *ctx, double *E_before, df_error *e)
{
    int rc;
    if (on_break && (rc = on_break(ctx, sid, f->force[sid], e)))
        return rc;
    if (f->opt.check_energy)
        *E_before = lattice_energy(f->lat);
    frac_break_now(f, sid);
    f->st.breaks++;
    return DF_OK;
}

static void energy_after(frac_state *f, double E_before)
{
    if (!f->opt.check_energy)
        return;
    double E_after = lattice_energy(f->lat);
    f->st.energy_checks++;
    if (!(E_after < E_before))
        f->st.energy_violations++;
}

int frac_cascade(frac_state *f, frac_break_fn on_break, void *ctx, long *n_breaks, df_error *e)
{
    const double Fc = f->opt.F_c, tol = f->opt.tol_force;
    long n = 0;
    int rc;
    double E_before = 0;
    *n_breaks = 0;
    if (f->opt.relax == RELAX_EXACT || f->opt.stop == STOP_ENERGY) {
        /* reference path (and the paper's energy rule): global solve after every break */
        for (;;) {
            double m1;
            size_t s1 = frac_top(f, &m1);
            if (!(m1 > Fc))
                break;
            if ((rc = do_break(f, s1, on_break, ctx, &E_before, e)))
                return rc;
            n++;
            f->st.relax_global++;
            if ((rc = frac_relax_global(f, tol, NULL, e)))
                return rc;
            f->st.inner_global += relax_last_inner_iterations(f->solver);
            energy_after(f, E_before);
        }
        *n_breaks = n;
        return DF_OK;
    }
    int have_box = 0, w = f->opt.window0;
    int blo[3] = {0, 0, 0}, bhi[3] = {0, 0, 0};
    size_t last = SIZE_MAX;
    const double vol_max = f->opt.window_max_frac * (double)f->nn;
    for (;;) {
        double m1, m2;
        size_t s1, s2;
        global_top2(f, &m1, &s1, &m2, &s2);
        double R = frac_max_residual(f);
        int brk = m1 > Fc;
        double target = tol;
        if (brk) {
            double gap = m1 - Fc;
            if (m2 > Fc && m1 - m2 < gap)
                gap = m1 - m2;
            target = fmax(tol, f->opt.safety_c * gap);
        }
#ifdef FRAC_DEBUG
        fprintf(stderr, "casc m1/Fc=%.6f m2/Fc=%.6f R=%.3g target=%.3g shell=%.3g box=%d\n", m1 / Fc, m2 / Fc, R, target,
                have_box ? shell_residual(f, blo, bhi) : -1.0, have_box);
#endif
        if (R > target) {
            /* not certified: grow the window if its boundary is what is too large, else finish globally */
            double sh = have_box ? shell_residual(f, blo, bhi) : 0.0;
            if (have_box && sh > target) {
                /* the boundary residual of a window of half-width w decays ~ w^-2
                 * (measured, docs/fracture.md): jump to the predicted width */
                int w2 = (int)ceil(1.2 * w * sqrt(sh / target));
                if (w2 < 2 * w)
                    w2 = 2 * w;
                int lo[3], hi[3];
                window(f, last, w2, lo, hi);
                if (box_volume(lo, hi) <= vol_max && (lo[0] != blo[0] || lo[1] != blo[1] || lo[2] != blo[2] ||
                                                      hi[0] != bhi[0] || hi[1] != bhi[1] || hi[2] != bhi[2])) {
                    w = w2;
                    memcpy(blo, lo, sizeof lo);
                    memcpy(bhi, hi, sizeof hi);
                    f->st.window_grows++;
                    if ((rc = relax_box(f, blo, bhi, tol, e)))
                        return rc;
                    continue;
                }
            }
            have_box = 0;
            f->st.relax_global++;
            if ((rc = frac_relax_global(f, fmax(tol, 0.5 * target), NULL, e)))
                return rc;
            f->st.inner_global += relax_last_inner_iterations(f->solver);
            continue;
        }
        if (!brk)
            break; /* certified: R <= tol_force and no spring over F_c */
        if (f->opt.verify && (rc = verify_decision(f, s1, R, e)))
            return rc;
        if ((rc = do_break(f, s1, on_break, ctx, &E_before, e)))
            return rc;
        n++;
        last = s1;
        w = f->opt.window0;
        window(f, s1, w, blo, bhi);
        have_box = 1;
        if ((rc = relax_box(f, blo, bhi, tol, e)))
            return rc;
        energy_after(f, E_before);
    }
    *n_breaks = n;
    return DF_OK;
}
