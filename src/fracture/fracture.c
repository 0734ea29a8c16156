/* fracture.c — breaking rule and cascade of the paper's Sec. II.D (steps 3-5):
 * cached spring forces k(|r|-a) and node residuals F_alpha (eq. 3), per-tile maxima
 * of the metric and the residual (the largest force and residual of the lattice), a
 * top-2 per row (Y,Z) and per plane Z for the gap rule's second force, and one
 * cascade loop driven by a decision function:
 * certified (local windows, accepted when the max residual is far below the
 * decision gap) or fast (accepted when a local a-posteriori bound on the force
 * error of every competing spring is below tol_decision*F_c); docs/fracture.md. */
#include "fracture.h"

#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lattice/stencil.h"
#include "core/progress.h"

/* What the cascade loop remembers between decisions (part of a checkpoint taken
 * inside a cascade: frac_cascade_save). */
typedef struct cascade_ctx {
    int have_box, w;    /* certified: the current window around the last break, half-width w */
    int blo[3], bhi[3];
    size_t last;        /* last broken spring */
    size_t fix_tile;    /* fast: the competitor tile the last fixing window was for */
    size_t fix_src;     /* fast: and the tile of its largest residual term */
    int fix_w, n_fix;   /* fast: its margin, and fixing windows since the last break or global solve */
} cascade_ctx;

struct frac_state {
    lattice *lat;
    relax_solver *solver;
    frac_options opt;
    int sx, sy, sz;        /* node counts per axis */
    size_t nn, nslots;
    double *force;         /* nslots: signed force k(|r|-a); 0 for broken/invalid */
    double *res;           /* nn: |F_alpha| */
    double *row_m1, *row_m2; /* sz*sy: top-2 metrics per row (Y,Z) of spring origins (certified only) */
    size_t *row_s1, *row_s2;
    double *pl_m1, *pl_m2; /* sz: top-2 per plane */
    size_t *pl_s1, *pl_s2;
    double *save_pos, *save_force; /* verify mode */
    /* fast rule: tiles of FRAC_TILE^3 nodes with the max metric (and its spring,
     * lowest id on ties) of the springs starting in them and the max residual of
     * their nodes; R_bg: max residual left by the last global solve (it bounds the
     * residual of every node no window solve has touched since) */
    int ntx, nty, ntz;
    size_t ntiles;
    double *tile_m, *tile_r;
    size_t *tile_s;
    double *tile_w; /* amp_shell x decay, by tile distance (tile_error) */
    double *tile_rr; /* ntz nty: max tile_r of each tile row, as of the last tile_rows_max (tile_error's pruning) */
    double *tile_a; /* ntz: the depth factor of the shell term of a tile layer (tile_error) */
    int *tile_kx, *tile_ky; /* ntx^2, nty^2: tile distance k per axis pair (wrapped, conservative, on periodic lattices) */
    double R_bg;
    /* periodic lattices only (periodic = 0 on free ones): the periods' generalised gradient
     * G = dE/dL + sum_i (X_i/N_x) dE/dx_i (x; likewise y), the gradient along the uniform
     * strain of the layer (relax.c's reduced coordinates), kept from the cached node
     * gradients (grad, its x and y components), mom (the sum), dEdL (the seam
     * springs' part), G0 (G after the last global solve); R_per: |G - G0| per node of
     * the section (the units of lattice_period_residual) */
    int periodic;
    double *grad; /* 3 nn: dE/dx per node, the vectors whose norms res holds (fast windows start from it) */
    double mom[2], dEdL[2], G0[2], G0_keep[2];
    double R_per;
    frac_stats st;
    /* the cascade in progress: its loop state, whether frac_cascade_restore set it
     * (the next frac_cascade continues it), and the hook called after each break */
    cascade_ctx cc;
    int cc_resume;
    frac_pause_fn pause;
    void *pause_ctx;
};

#define FRAC_TILE 4
#define FRAC_DUMP_K 64 /* tile distances in a calibration line (farther ones are counted in the last) */
/* The node distance between two tiles k tiles apart along an axis: the gap
 * between their nearest nodes (0 for the same tile). */
static inline int tile_gap_k(int k) { return k ? (k - 1) * FRAC_TILE + 1 : 0; }

/* The tile distance k along an axis of s nodes between tiles i and j: |i - j| on a
 * free axis; on a periodic one the largest k whose gap tile_gap_k(k) does not exceed
 * the true minimal periodic node gap between the two tiles (brute force over their
 * nodes: with s not a multiple of FRAC_TILE the last tile is short, and the gap across
 * the seam is then not a multiple of the tile size). So the wrapped estimate never
 * uses a larger distance (a smaller weight) than the true one. */
static int tile_axis_k(int i, int j, int s, int periodic)
{
    if (!periodic)
        return i > j ? i - j : j - i;
    int gmin = s;
    const int i1 = (i + 1) * FRAC_TILE < s ? (i + 1) * FRAC_TILE : s, j1 = (j + 1) * FRAC_TILE < s ? (j + 1) * FRAC_TILE : s;
    for (int a = i * FRAC_TILE; a < i1; a++)
        for (int b = j * FRAC_TILE; b < j1; b++) {
            int g = a > b ? a - b : b - a;
            if (s - g < g)
                g = s - g;
            if (g < gmin)
                gmin = g;
        }
    return gmin == 0 ? 0 : 1 + (gmin - 1) / FRAC_TILE;
}

static inline size_t node_at(const frac_state *f, int X, int Y, int Z)
{
    return (size_t)X + (size_t)f->sx * ((size_t)Y + (size_t)f->sy * (size_t)Z);
}

static inline double metric_of(const frac_state *f, double force)
{
    return f->opt.mode == BREAK_MAGNITUDE ? fabs(force) : force;
}

/* a before b: larger metric, ties by the lowest id. A NaN comes first (the lowest
 * id among NaNs): the solvers propagate NaN on purpose, and a cache that passed
 * over one would hide the spring and certify its plane (issue 15). */
static inline int better(double ma, size_t sa, double mb, size_t sb)
{
    if (isnan(ma) || isnan(mb))
        return isnan(ma) && (!isnan(mb) || sa < sb);
    return ma > mb || (ma == mb && sa < sb);
}

/* max(r, v) that keeps a NaN of either (sticky), for the residual maxima. */
static inline double max_nan(double r, double v) { return isnan(r) ? r : (isnan(v) || v > r ? v : r); }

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
    o->tol_decision = p->elastic.tol_decision;
    /* amplifications of residuals into spring-force errors (docs/fracture.md):
     * kappa <= 2.6 measured for the smooth residual of a global solve. The shell
     * term, calibrated with the verify mode on the springs within 3 eps of the
     * threshold (bench_fast_verify's calibration dump, bench/fit_fast_bound.py,
     * 2026-12-20): the old 2.5 / (1 + d/3), fitted at 16^3, was exceeded by up to
     * 1.61x at 24^3 and 1.56x at 32^3. The worst cases sit 2-3 nodes below the
     * surface with window shells of ~1 eps/A at 9-29 nodes all around: in the thin
     * dried layer the errors of many distant shells add up and decay slowly, and the
     * ratio grows with the lattice. 3 (1 + d/3)^-0.4 leaves 0.67 (24^3, seeds 1-2,
     * 73 209 springs) and 0.71 (32^3, seed 1 to 77 h, 19 129), at a mean estimate
     * 1.9x the old one; faster decays with the same margin at 32^3 (2.5 / (1 + d/16):
     * 0.71 / 0.76) keep less of it far away, where larger lattices put more shells */
    o->amp_global = 3.0;
    o->amp_shell = 3.0;
    /* periodic lattices: the drift R_per of the periods' gradient along the uniform
     * strain since the last global solve (a force per node of the section, as
     * lattice_period_residual), amplified like R_bg — a period error is a uniform
     * strain, as smooth as what a global solve leaves. Assumed, not fitted; checked with
     * the verify mode at 12x12x12 and 16x16x12 (bench/RESULTS.md, 2026-12-20 "fast on
     * periodic lattices"). A term above eps/4 asks for a global solve (decide_fast). */
    o->amp_period = 3.0;
    o->decay_len = 3.0;
    o->decay_pow = 0.4;
    /* the shell term grows with the depth of the spring (2026-12-21, the verify mode at
     * 50^3 itself, DRYFRAC_VERIFY on stretches of a run): with A = 3 alone the worst
     * error/estimate by tile layer Z/4 was 0.72, 0.95, 1.05, 0.89, 1.44, 0.57, 0.90, 1.20
     * (layers 0-7, over the 16x16x50, 24^3 and 32^3 dumps and the 50^3 stretches at 80,
     * 100, 140 and 160 h; at 140 h one decision was wrong beyond eps). Deep in the sample the
     * sources surround a spring in a full space, near the surface in a half space, and
     * there the front is surrounded by many moderate shells whose errors add up (the
     * worst 50^3 springs had ~0.4 eps/A in every tile 5-21 nodes around). x min(2,
     * 1 + 0.25 layer) leaves at most 0.78 on every dump (bench/RESULTS.md; windows to
     * 0.3 eps/A as before: to 0.3 eps/(2A) the 50^3 onset stretch took 7 % longer) */
    o->depth_gain = 0.25;
    o->depth_cap = 2.0;
    /* the cost knobs of the fast rule (none changes what a decision guarantees), from
     * the 50^3 stretch 80.0 -> 80.5 h side by side (bench/RESULTS.md, 2026-12-18):
     * half-width 9 after a break (7 until the window solves got 1.7x cheaper,
     * 2026-12-20: 9 made the onset stretch on 2 threads 7.71 -> 6.94 s, median of
     * three pairs; 11: slower; 5: 1.6x the windows, as dear in all); up to 32
     * fixing windows per decision (8: 3x the global solves; 16 until the window
     * solves got 1.7x cheaper, 2026-12-20: 32 cut the onset stretch's global
     * solves 26 -> 11, 5 % of its time; 64: 7, but slower); windows to 0.3 eps/A
     * (0.1: 1.2x the CG iterations; 0.5: the verify mode saw the estimate exceeded,
     * 1.21x, test_fracture: a smooth CG residual is amplified more than A) */
    o->fast_window0 = 9;
    o->fast_fix_max = 32;
    o->fast_box_frac = 0.3;
    /* windows up to max(window_max_frac of the nodes, 4096 nodes), then a global
     * solve (at 20^3 a quarter of the lattice made 3461 global solves instead of
     * ~900, half of it 1268 but larger, dearer windows: both runs slower) */
    o->fast_window_min = 4096;
    o->window0 = 3;
    o->window_max_frac = 0.1;
    o->method = p->elastic.solver == SOLVER_CG ? RELAX_METHOD_CG : RELAX_METHOD_FAST;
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
    f->grad = calloc(3 * f->nn, sizeof *f->grad);
    f->row_m1 = malloc(nrow * sizeof(double));
    f->row_m2 = malloc(nrow * sizeof(double));
    f->row_s1 = malloc(nrow * sizeof(size_t));
    f->row_s2 = malloc(nrow * sizeof(size_t));
    f->pl_m1 = malloc((size_t)f->sz * sizeof(double));
    f->pl_m2 = malloc((size_t)f->sz * sizeof(double));
    f->pl_s1 = malloc((size_t)f->sz * sizeof(size_t));
    f->pl_s2 = malloc((size_t)f->sz * sizeof(size_t));
    if (!f->force || !f->res || !f->grad || !f->row_m1 || !f->row_m2 || !f->row_s1 || !f->row_s2 || !f->pl_m1 ||
        !f->pl_m2 || !f->pl_s1 || !f->pl_s2) {
        frac_free(f);
        return df_error_set(e, DF_EMEM, "fracture: out of memory for %zu spring slots", (size_t)LAT_NDIR * f->nn);
    }
    f->ntx = (f->sx + FRAC_TILE - 1) / FRAC_TILE;
    f->nty = (f->sy + FRAC_TILE - 1) / FRAC_TILE;
    f->ntz = (f->sz + FRAC_TILE - 1) / FRAC_TILE;
    f->ntiles = (size_t)f->ntx * f->nty * f->ntz;
    f->tile_m = malloc(f->ntiles * sizeof(double));
    f->tile_r = malloc(f->ntiles * sizeof(double));
    f->tile_s = malloc(f->ntiles * sizeof(size_t));
    f->tile_rr = malloc((size_t)f->ntz * f->nty * sizeof(double));
    const int ntmax = f->ntx > f->nty ? (f->ntx > f->ntz ? f->ntx : f->ntz) : (f->nty > f->ntz ? f->nty : f->ntz);
    f->tile_w = malloc((size_t)ntmax * sizeof(double));
    f->tile_a = malloc((size_t)f->ntz * sizeof(double));
    f->tile_kx = malloc((size_t)f->ntx * f->ntx * sizeof(int));
    f->tile_ky = malloc((size_t)f->nty * f->nty * sizeof(int));
    if (!f->tile_m || !f->tile_r || !f->tile_s || !f->tile_rr || !f->tile_w || !f->tile_a || !f->tile_kx || !f->tile_ky) {
        frac_free(f);
        return df_error_set(e, DF_EMEM, "fracture: out of memory for %zu tiles", f->ntiles);
    }
    for (int k = 0; k < ntmax; k++)
        f->tile_w[k] = f->opt.amp_shell * pow(1.0 + (double)tile_gap_k(k) / f->opt.decay_len, -f->opt.decay_pow);
    for (int z = 0; z < f->ntz; z++)
        f->tile_a[z] = fmin(f->opt.depth_cap, 1.0 + f->opt.depth_gain * z);
    const int per = lattice_periodic(lat);
    for (int i = 0; i < f->ntx; i++)
        for (int j = 0; j < f->ntx; j++)
            f->tile_kx[i * f->ntx + j] = tile_axis_k(i, j, f->sx, per);
    for (int i = 0; i < f->nty; i++)
        for (int j = 0; j < f->nty; j++)
            f->tile_ky[i * f->nty + j] = tile_axis_k(i, j, f->sy, per);
    f->periodic = per;
    if (f->opt.verify) {
        f->save_pos = malloc(lattice_n_dof(lat) * sizeof(double));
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
    free(f->grad);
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
    free(f->tile_m);
    free(f->tile_r);
    free(f->tile_s);
    free(f->tile_rr);
    free(f->tile_w);
    free(f->tile_a);
    free(f->tile_kx);
    free(f->tile_ky);
    free(f);
}

/* --- caches ------------------------------------------------------------- */


/* 1 if node (X, Y, Z) of the node array lies in the clip_box'ed box [lo, hi]
 * (on periodic lattices, in its wrapped part too). */
static inline int in_box(const frac_state *f, int X, int Y, int Z, const int lo[3], const int hi[3])
{
    if (Z < lo[2] || Z > hi[2])
        return 0;
    if (!f->periodic)
        return X >= lo[0] && X <= hi[0] && Y >= lo[1] && Y <= hi[1];
    const int dx = X - lo[0] + (X < lo[0] ? f->sx : 0), dy = Y - lo[1] + (Y < lo[1] ? f->sy : 0);
    return dx <= hi[0] - lo[0] && dy <= hi[1] - lo[1];
}

/* Forces of all springs whose origin lies in [lo,hi] (already clipped). */
static void update_forces(frac_state *f, const int lo[3], const int hi[3])
{
    lattice_spring_forces_box(f->lat, lo, hi, f->force);
}

/* |F_alpha| of the nodes in [lo,hi] from the cached forces (eq. 3); with g, the
 * nodes inside the solved box [glo,ghi] take |g_alpha| instead, the gradient the box
 * solve stopped on (the same quantity; it saves the pass over their 18 springs). */
static void update_residuals_g(frac_state *f, const int lo[3], const int hi[3], const double *g, const int glo[3],
                               const int ghi[3])
{
    const double *r = lattice_positions_const(f->lat);
    const lat_stencil S = lattice_stencil(f->lat);
    double per[2];
    lattice_periods(f->lat, per);
#pragma omp parallel for schedule(static) if (lat_box_nodes(lo, hi) > LAT_PAR_NODES)
    for (int Z = lo[2]; Z <= hi[2]; Z++)
        for (int Y = lo[1]; Y <= hi[1]; Y++)
            for (int X = lo[0]; X <= hi[0]; X++) {
                size_t a = node_at(f, X, Y, Z);
                if (g && in_box(f, X, Y, Z, glo, ghi)) {
                    const double *q = g + 3 * a;
                    f->res[a] = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
                    f->grad[3 * a] = q[0], f->grad[3 * a + 1] = q[1], f->grad[3 * a + 2] = q[2];
                    continue;
                }
                double F[3] = {0, 0, 0};
                for (int d = 0; d < LAT_NDIR; d++)
                    for (int sgn = 1; sgn >= -1; sgn -= 2) {
                        const int p[3] = {X, Y, Z};
                        int q[3], w[2];
                        if (!lat_st_far(&S, d, sgn, p, q, w))
                            continue;
                        size_t b = node_at(f, q[0], q[1], q[2]);
                        double fs = f->force[(size_t)d * f->nn + (sgn > 0 ? a : b)];
                        if (fs == 0.0)
                            continue;
                        double u0 = r[3 * b] - r[3 * a], u1 = r[3 * b + 1] - r[3 * a + 1], u2 = r[3 * b + 2] - r[3 * a + 2];
                        if (w[0] | w[1]) /* across a periodic seam: the image of b */
                            u0 += w[0] * per[0], u1 += w[1] * per[1];
                        double len = sqrt(u0 * u0 + u1 * u1 + u2 * u2);
                        if (len <= 0)
                            continue;
                        double s = fs / len; /* tension pulls a toward b */
                        F[0] += s * u0;
                        F[1] += s * u1;
                        F[2] += s * u2;
                    }
                f->res[a] = sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
                /* F is the force on a, -dE/dx_a */
                f->grad[3 * a] = -F[0], f->grad[3 * a + 1] = -F[1], f->grad[3 * a + 2] = -F[2];
            }
}

/* periodic: sum over the nodes of [lo,hi] of (X/N_x) dE/dx_x, (Y/N_y) dE/dy_y from the
 * cached node gradients (serial, in node order: the same for any thread count) */
static void moment_box(const frac_state *f, const int lo[3], const int hi[3], double m[2])
{
    m[0] = m[1] = 0.0;
    for (int Z = lo[2]; Z <= hi[2]; Z++)
        for (int Y = lo[1]; Y <= hi[1]; Y++)
            for (int X = lo[0]; X <= hi[0]; X++) {
                const double *q = f->grad + 3 * node_at(f, X, Y, Z);
                m[0] += (double)X / f->sx * q[0];
                m[1] += (double)Y / f->sy * q[1];
            }
}

/* periodic: R_per = |G - G0| per node of the section */
static void period_update(frac_state *f)
{
    const double gx = f->dEdL[0] + f->mom[0] - f->G0[0], gy = f->dEdL[1] + f->mom[1] - f->G0[1];
    const double fx = fabs(gx) / ((double)f->sy * f->sz), fy = fabs(gy) / ((double)f->sx * f->sz);
    f->R_per = isnan(fx) || fx > fy ? fx : fy;
}

static void update_residuals(frac_state *f, const int lo[3], const int hi[3])
{
    update_residuals_g(f, lo, hi, NULL, lo, hi);
}

/* The per-row and per-plane top-2 caches serve the gap rule's second-largest force
 * (certified) only; the largest force and residual come from the tiles. */
static inline int rows_needed(const frac_state *f) { return f->opt.relax == RELAX_CERTIFIED && f->opt.stop == STOP_FORCE; }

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
                    if (m >= m2 || isnan(m))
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
    }
}

/* Tile numbering: t = tx + ntx (ty + nty tz), X-fastest like the nodes. */
static inline size_t tile_index(const frac_state *f, int tx, int ty, int tz)
{
    return (size_t)tx + (size_t)f->ntx * ((size_t)ty + (size_t)f->nty * (size_t)tz);
}

static inline void tile_coords(const frac_state *f, size_t t, int tt[3])
{
    tt[0] = (int)(t % (size_t)f->ntx);
    tt[1] = (int)(t / (size_t)f->ntx % (size_t)f->nty);
    tt[2] = (int)(t / ((size_t)f->ntx * f->nty));
}

/* Node box [lo,hi] of tile t. */
static void tile_box(const frac_state *f, size_t t, int lo[3], int hi[3])
{
    int tt[3], n[3] = {f->sx, f->sy, f->sz};
    tile_coords(f, t, tt);
    for (int i = 0; i < 3; i++) {
        lo[i] = tt[i] * FRAC_TILE;
        hi[i] = lo[i] + FRAC_TILE - 1 < n[i] - 1 ? lo[i] + FRAC_TILE - 1 : n[i] - 1;
    }
}

/* Max metric (spring, lowest id on ties) and max residual of tile t (tile_scan_slow
 * states the NaN rule). */
static void tile_scan_slow(frac_state *f, size_t t);

/* The same maximum by a scan in increasing spring id (direction, then node: slot =
 * d nn + node), where the first of equal metrics is the lowest id, so a strictly
 * larger metric alone replaces the leader and each row's maximum can be taken
 * first, without branches. A NaN anywhere: tile_scan_slow, whose NaN rule stands. */
static void tile_scan(frac_state *f, size_t t)
{
    int lo[3], hi[3];
    tile_box(f, t, lo, hi);
    const int x0 = lo[0], x1 = hi[0], y0 = lo[1], y1 = hi[1], z0 = lo[2], z1 = hi[2];
    const int mag = f->opt.mode == BREAK_MAGNITUDE;
    double m1 = -INFINITY, rmax = 0;
    size_t s1 = SIZE_MAX;
    int nan_seen = 0;
    for (int d = 0; d < LAT_NDIR; d++)
        for (int Z = z0; Z <= z1; Z++)
            for (int Y = y0; Y <= y1; Y++) {
                const size_t base = (size_t)d * f->nn + node_at(f, 0, Y, Z);
                const double *fr = f->force + base;
                double rm = -INFINITY;
                for (int X = x0; X <= x1; X++) {
                    const double m = mag ? fabs(fr[X]) : fr[X];
                    nan_seen |= m != m;
                    rm = m > rm ? m : rm;
                }
                if (rm > m1)
                    for (int X = x0; X <= x1; X++) {
                        const double m = mag ? fabs(fr[X]) : fr[X];
                        if (m > m1) {
                            m1 = m;
                            s1 = base + (size_t)X;
                        }
                    }
            }
    for (int Z = z0; Z <= z1 && !nan_seen; Z++)
        for (int Y = y0; Y <= y1; Y++) {
            const double *r = f->res + node_at(f, 0, Y, Z);
            for (int X = x0; X <= x1; X++) {
                nan_seen |= r[X] != r[X];
                rmax = r[X] > rmax ? r[X] : rmax;
            }
        }
    if (nan_seen) {
        tile_scan_slow(f, t);
        return;
    }
    f->tile_m[t] = m1;
    f->tile_s[t] = s1;
    f->tile_r[t] = rmax;
}

/* The reference scan (node by node, better()'s order): used when a force or a
 * residual of the tile is NaN, which it keeps (NaN wins), so that the decision
 * sees it and the cascade fails instead of passing over a spring the solver lost. */
static void tile_scan_slow(frac_state *f, size_t t)
{
    int lo[3], hi[3];
    tile_box(f, t, lo, hi);
    const int x0 = lo[0], x1 = hi[0], y0 = lo[1], y1 = hi[1], z0 = lo[2], z1 = hi[2];
    double m1 = -INFINITY, rmax = 0;
    size_t s1 = SIZE_MAX;
    for (int Z = z0; Z <= z1; Z++)
        for (int Y = y0; Y <= y1; Y++) {
            size_t n0 = node_at(f, 0, Y, Z);
            for (int X = x0; X <= x1; X++) {
                double r = f->res[n0 + (size_t)X];
                if (r > rmax || isnan(r))
                    rmax = isnan(rmax) ? rmax : r;
            }
            for (int d = 0; d < LAT_NDIR; d++) {
                size_t base = (size_t)d * f->nn + n0;
                for (int X = x0; X <= x1; X++) {
                    double m = metric_of(f, f->force[base + (size_t)X]);
                    if (isnan(m1))
                        continue;
                    if (isnan(m) || better(m, base + (size_t)X, m1, s1)) {
                        m1 = m;
                        s1 = base + (size_t)X;
                    }
                }
            }
        }
    f->tile_m[t] = m1;
    f->tile_s[t] = s1;
    f->tile_r[t] = rmax;
}

/* Tiles overlapping the node box [a,b] (clipped). */
static void update_tiles(frac_state *f, const int a[3], const int b[3])
{
    const int t0x = a[0] / FRAC_TILE, t1x = b[0] / FRAC_TILE, t0y = a[1] / FRAC_TILE, t1y = b[1] / FRAC_TILE,
              t0z = a[2] / FRAC_TILE, t1z = b[2] / FRAC_TILE;
    const int nx = t1x - t0x + 1, ny = t1y - t0y + 1, nz = t1z - t0z + 1, n = nx * ny * nz;
#pragma omp parallel for schedule(static) if ((size_t)n * FRAC_TILE * FRAC_TILE * FRAC_TILE > LAT_PAR_NODES)
    for (int i = 0; i < n; i++) {
        int tx = t0x + i % nx, ty = t0y + i / nx % ny, tz = t0z + i / (nx * ny);
        tile_scan(f, tile_index(f, tx, ty, tz));
    }
}

/* Boxes: clipped to the lattice on free lattices. On periodic ones x and y are
 * unwrapped coordinates (a window may pass the seam, lattice_window.c): clip_box
 * clips z, moves the box so that lo is in [0, N) (hi may pass N - 1: the box wraps)
 * and makes a box at least one period wide the whole row [0, N - 1]. */
static void clip_box(const frac_state *f, const int lo[3], const int hi[3], int clo[3], int chi[3])
{
    int s[3] = {f->sx, f->sy, f->sz};
    for (int i = 0; i < 3; i++) {
        if (f->periodic && i < 2) {
            if (hi[i] - lo[i] + 1 >= s[i]) {
                clo[i] = 0;
                chi[i] = s[i] - 1;
            } else {
                int k;
                clo[i] = lat_st_wrap(lo[i], s[i], &k);
                chi[i] = hi[i] - k * s[i];
            }
            continue;
        }
        clo[i] = lo[i] < 0 ? 0 : lo[i];
        chi[i] = hi[i] > s[i] - 1 ? s[i] - 1 : hi[i];
    }
}

/* The pieces of a clip_box'ed box inside the node array: the box itself, or on a
 * periodic lattice, where it wraps, its parts on either side of the seam (up to 2 x 2).
 * Returns their number. */
static int box_pieces(const frac_state *f, const int lo[3], const int hi[3], int plo[4][3], int phi[4][3])
{
    const int s[2] = {f->sx, f->sy};
    int alo[2][2], ahi[2][2], na[2];
    for (int c = 0; c < 2; c++) {
        alo[c][0] = lo[c];
        ahi[c][0] = hi[c];
        na[c] = 1;
        if (f->periodic && hi[c] > s[c] - 1) {
            ahi[c][0] = s[c] - 1;
            alo[c][1] = 0;
            ahi[c][1] = hi[c] - s[c];
            na[c] = 2;
        }
    }
    int n = 0;
    for (int b = 0; b < na[1]; b++)
        for (int a = 0; a < na[0]; a++, n++) {
            plo[n][0] = alo[0][a], phi[n][0] = ahi[0][a];
            plo[n][1] = alo[1][b], phi[n][1] = ahi[1][b];
            plo[n][2] = lo[2], phi[n][2] = hi[2];
        }
    return n;
}

/* After nodes in [lo,hi] (clip_box'ed) moved, or a spring with an end there broke:
 * every force with an end in the box, residuals of the box and its 1-node shell
 * (inside the box from g, the solver's gradient there, when g is given), and the
 * tiles and rows over them. Periodic lattices: the box and its shell wrap across the
 * seam (box_pieces); all forces are updated before any residual, which may read a
 * spring of another piece. The periods' gradient G (R_per) follows the cached node
 * gradients of the updated nodes; its seam springs' part dE/dL is recomputed only
 * when the box reaches a seam (a box off it moves no seam spring). */
static void update_box_g(frac_state *f, const int lo[3], const int hi[3], const double *g)
{
    double t0 = progress_now();
    int lo1[3] = {lo[0] - 1, lo[1] - 1, lo[2] - 1}, hi1[3] = {hi[0] + 1, hi[1] + 1, hi[2] + 1};
    int a[3], b[3], plo[4][3], phi[4][3];
    clip_box(f, lo1, hi1, a, b);
    const int np = box_pieces(f, a, b, plo, phi);
    double m_old[2] = {0, 0}, m[2];
    if (f->periodic)
        for (int k = 0; k < np; k++) {
            moment_box(f, plo[k], phi[k], m);
            m_old[0] += m[0], m_old[1] += m[1];
        }
    for (int k = 0; k < np; k++)
        update_forces(f, plo[k], phi[k]);
    for (int k = 0; k < np; k++)
        update_residuals_g(f, plo[k], phi[k], g, lo, hi);
    if (f->periodic) {
        const lat_stencil S = lattice_stencil(f->lat);
        double m_new[2] = {0, 0};
        for (int k = 0; k < np; k++) {
            moment_box(f, plo[k], phi[k], m);
            m_new[0] += m[0], m_new[1] += m[1];
        }
        f->mom[0] += m_new[0] - m_old[0];
        f->mom[1] += m_new[1] - m_old[1];
        if (!lat_st_box_inside(&S, lo, hi))
            lattice_period_gradient_now(f->lat, f->dEdL);
        period_update(f);
    }
    for (int k = 0; k < np; k++) {
        if (rows_needed(f))
            update_rows(f, plo[k][2], phi[k][2], plo[k][1], phi[k][1]);
        update_tiles(f, plo[k], phi[k]);
    }
    if (rows_needed(f))
        update_planes(f, a[2], b[2]);
    f->st.wall_scan += progress_now() - t0;
}

static void update_box(frac_state *f, const int lo[3], const int hi[3]) { update_box_g(f, lo, hi, NULL); }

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
            f->grad[3 * a] = q[0], f->grad[3 * a + 1] = q[1], f->grad[3 * a + 2] = q[2];
        }
    } else
        update_residuals(f, lo, hi);
    if (f->periodic) {
        moment_box(f, lo, hi, f->mom);
        lattice_period_gradient_now(f->lat, f->dEdL);
        f->G0[0] = f->dEdL[0] + f->mom[0];
        f->G0[1] = f->dEdL[1] + f->mom[1];
        period_update(f);
    }
    if (rows_needed(f)) {
        update_rows(f, 0, f->sz - 1, 0, f->sy - 1);
        update_planes(f, 0, f->sz - 1);
    }
    update_tiles(f, lo, hi);
    f->R_bg = frac_max_residual(f);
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
    double m1 = -INFINITY;
    size_t s1 = SIZE_MAX;
    for (size_t t = 0; t < f->ntiles; t++)
        if (better(f->tile_m[t], f->tile_s[t], m1, s1)) {
            m1 = f->tile_m[t];
            s1 = f->tile_s[t];
        }
    if (metric)
        *metric = m1;
    return s1;
}

double frac_max_residual(const frac_state *f)
{
    double r = 0;
    for (size_t t = 0; t < f->ntiles; t++)
        r = max_nan(r, f->tile_r[t]);
    return r;
}

/* max residual on the shell [lo-1,hi+1] \ [lo,hi] (clip_box'ed; wrapped on periodic lattices). */
static double shell_residual(const frac_state *f, const int lo[3], const int hi[3])
{
    int lo1[3] = {lo[0] - 1, lo[1] - 1, lo[2] - 1}, hi1[3] = {hi[0] + 1, hi[1] + 1, hi[2] + 1};
    int a[3], b[3], plo[4][3], phi[4][3];
    clip_box(f, lo1, hi1, a, b);
    const int np = box_pieces(f, a, b, plo, phi);
    double r = 0;
    for (int k = 0; k < np; k++)
        for (int Z = plo[k][2]; Z <= phi[k][2]; Z++)
            for (int Y = plo[k][1]; Y <= phi[k][1]; Y++)
                for (int X = plo[k][0]; X <= phi[k][0]; X++) {
                    if (in_box(f, X, Y, Z, lo, hi))
                        continue;
                    r = max_nan(r, f->res[node_at(f, X, Y, Z)]);
                }
    return r;
}

double frac_metric(const frac_state *f, size_t sid) { return metric_of(f, f->force[sid]); }
double frac_force(const frac_state *f, size_t sid) { return f->force[sid]; }
double frac_residual(const frac_state *f, size_t node) { return f->res[node]; }
const double *frac_gradient(const frac_state *f, size_t node) { return f->grad + 3 * node; }
const frac_stats *frac_get_stats(const frac_state *f) { return &f->st; }
void frac_reset_stats(frac_state *f) { memset(&f->st, 0, sizeof f->st); }

/* --- a cascade across a checkpoint ----------------------------------------- */

void frac_set_pause(frac_state *f, frac_pause_fn fn, void *ctx)
{
    f->pause = fn;
    f->pause_ctx = ctx;
}

const double *frac_cascade_gradient(const frac_state *f) { return f->grad; }

static int64_t id_or_none(size_t v) { return v == SIZE_MAX ? -1 : (int64_t)v; }

void frac_cascade_save(const frac_state *f, double scal[FRAC_CASCADE_NSCAL], int64_t ints[FRAC_CASCADE_NINT])
{
    const double v[FRAC_CASCADE_NSCAL] = {f->R_bg, f->mom[0], f->mom[1], f->dEdL[0], f->dEdL[1],
                                          f->G0[0], f->G0[1], f->G0_keep[0], f->G0_keep[1]};
    memcpy(scal, v, sizeof v);
    const cascade_ctx *c = &f->cc;
    const int64_t w[FRAC_CASCADE_NINT] = {c->have_box, c->w, c->blo[0], c->blo[1], c->blo[2],
                                          c->bhi[0], c->bhi[1], c->bhi[2], id_or_none(c->last),
                                          id_or_none(c->fix_tile), id_or_none(c->fix_src), c->fix_w, c->n_fix};
    memcpy(ints, w, sizeof w);
}

/* an id in [0, n) or -1 (none) */
static int id_in(int64_t v, size_t n, size_t *out)
{
    if (v == -1) {
        *out = SIZE_MAX;
        return 1;
    }
    if (v < 0 || (uint64_t)v >= (uint64_t)n)
        return 0;
    *out = (size_t)v;
    return 1;
}

int frac_cascade_restore(frac_state *f, const double *grad, const double *scal, const int64_t *ints, df_error *e)
{
    const size_t n3 = 3 * f->nn;
    for (size_t i = 0; i < n3; i++)
        if (!isfinite(grad[i]))
            return df_error_set(e, DF_EINPUT, "cascade state: node gradient %zu is not finite", i);
    for (int i = 0; i < FRAC_CASCADE_NSCAL; i++)
        if (!isfinite(scal[i]))
            return df_error_set(e, DF_EINPUT, "cascade state: scalar %d is not finite", i);
    if (!(scal[0] >= 0))
        return df_error_set(e, DF_EINPUT, "cascade state: R_bg = %g is negative", scal[0]);
    cascade_ctx c;
    memset(&c, 0, sizeof c);
    /* window coordinates: unwrapped on periodic lattices, within a few sizes of the lattice */
    const int64_t lim = 4 * (int64_t)(f->sx + f->sy + f->sz);
    int ok = (ints[0] == 0 || ints[0] == 1) && ints[1] >= 0 && ints[1] <= lim && ints[11] >= 0 && ints[11] <= lim &&
             ints[12] >= 0 && ints[12] <= INT32_MAX;
    for (int i = 2; i < 8; i++)
        ok &= ints[i] >= -lim && ints[i] <= lim;
    ok = ok && id_in(ints[8], f->nslots, &c.last) && id_in(ints[9], f->ntiles, &c.fix_tile) &&
         id_in(ints[10], f->ntiles, &c.fix_src);
    if (!ok)
        return df_error_set(e, DF_EINPUT, "cascade state: the loop's window, spring or tile values are out of range");
    c.have_box = (int)ints[0];
    c.w = (int)ints[1];
    for (int i = 0; i < 3; i++)
        c.blo[i] = (int)ints[2 + i], c.bhi[i] = (int)ints[5 + i];
    c.fix_w = (int)ints[11];
    c.n_fix = (int)ints[12];
    /* the caches as after a global solve that stopped on grad (forces from the positions,
     * residuals from the gradients, every maximum rescanned), then the scalars that are
     * not a function of them: R_bg and the periods' sums as the cascade left them */
    refresh_all(f, grad);
    f->R_bg = scal[0];
    f->mom[0] = scal[1], f->mom[1] = scal[2];
    f->dEdL[0] = scal[3], f->dEdL[1] = scal[4];
    f->G0[0] = scal[5], f->G0[1] = scal[6];
    f->G0_keep[0] = scal[7], f->G0_keep[1] = scal[8];
    if (f->periodic)
        period_update(f);
    f->cc = c;
    f->cc_resume = 1;
    return DF_OK;
}

/* --- solves --------------------------------------------------------------- */

static void fill_relax_opt(const frac_state *f, double tol, relax_options *ro)
{
    ro->method = f->opt.method;
    ro->stop = f->opt.stop;
    ro->tol_force = tol;
    ro->tol_energy = f->opt.tol_energy;
    ro->max_iter = f->opt.max_iter;
    ro->box_newton = 0;
    ro->g_start = NULL;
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
    ro.box_newton = f->opt.relax == RELAX_FAST;
    ro.g_start = ro.box_newton ? f->grad : NULL;
    if (f->opt.box_max_iter > 0)
        ro.max_iter = f->opt.box_max_iter;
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
    int clo[3], chi[3];
    clip_box(f, lo, hi, clo, chi);
    update_box_g(f, clo, chi, relax_gradient(f->solver));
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
    int clo[3], chi[3]; /* periodic: the far end may lie past the seam (N or -1): the box wraps */
    clip_box(f, lo, hi, clo, chi);
    update_box(f, clo, chi);
}

/* Periodic lattices: a window wider than N - 2 nodes in x or y shrinks to N - 2 there,
 * about its centre, so that it can be solved as a window (lattice_window_fits); free
 * lattices: unchanged (boxes are clipped). Unwrapped coordinates in and out. */
static void fit_window(const frac_state *f, int lo[3], int hi[3])
{
    if (!f->periodic)
        return;
    const int s[2] = {f->sx, f->sy};
    for (int c = 0; c < 2; c++)
        if (hi[c] - lo[c] + 1 > s[c] - 2) {
            const int mid = lo[c] + (hi[c] - lo[c]) / 2;
            lo[c] = mid - (s[c] - 2) / 2;
            hi[c] = lo[c] + s[c] - 3;
        }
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
    fit_window(f, l, h);
    clip_box(f, l, h, lo, hi);
}

static double box_volume(const int lo[3], const int hi[3])
{
    return (double)(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
}

/* verify mode: compare the fast decision (break s_fast, yes) against an exact
 * global solve from the same state; restore the state afterwards. */
/* verify mode: keep the state (positions, forces, stats, R_bg) and solve it
 * globally to tol; verify_restore puts it back, with the checks recorded in keep. */
static int verify_solve(frac_state *f, double tol, frac_stats *keep, double *R_bg, df_error *e)
{
    f->G0_keep[0] = f->G0[0], f->G0_keep[1] = f->G0[1];
    memcpy(f->save_pos, lattice_positions(f->lat), lattice_n_dof(f->lat) * sizeof(double));
    memcpy(f->save_force, f->force, f->nslots * sizeof(double));
    *keep = f->st;
    *R_bg = f->R_bg;
    return frac_relax_global(f, tol, NULL, e);
}

static void verify_restore(frac_state *f, frac_stats *keep, double R_bg)
{
    memcpy(lattice_positions(f->lat), f->save_pos, lattice_n_dof(f->lat) * sizeof(double));
    frac_refresh(f);
    f->R_bg = R_bg;
    if (f->periodic) { /* the baseline of the periods' term: the last global solve's, as R_bg */
        f->G0[0] = f->G0_keep[0], f->G0[1] = f->G0_keep[1];
        period_update(f);
    }
    keep->wall_scan = f->st.wall_scan;
    f->st = *keep;
}

static int verify_decision(frac_state *f, size_t s_fast, double R_fast, df_error *e)
{
    frac_stats keep;
    double R_bg;
    int rc = verify_solve(f, f->opt.tol_force, &keep, &R_bg, e);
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
    verify_restore(f, &keep, R_bg);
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

/* --- decisions -------------------------------------------------------------
 * One cascade loop (frac_cascade) asks a decision function what to do next in
 * the current state: break the most loaded spring, stop, solve a window, or solve
 * globally. certified and fast are the two implementations. */

typedef enum { DEC_BREAK, DEC_STOP, DEC_BOX, DEC_GLOBAL } dec_action;

typedef struct frac_decision {
    dec_action act;
    size_t sid;         /* DEC_BREAK: the spring */
    double estimate;    /* DEC_BREAK: the error estimate of its force (fast) or the max residual (certified) */
    int lo[3], hi[3];   /* DEC_BOX: the window */
    double tol;         /* DEC_BOX / DEC_GLOBAL: solve tolerance */
    int grow;           /* DEC_BOX: certified window growth (counted in window_grows) */
} frac_decision;


static int box_differs(const int a[3], const int b[3], const int c[3], const int d[3])
{
    return a[0] != c[0] || a[1] != c[1] || a[2] != c[2] || b[0] != d[0] || b[1] != d[1] || b[2] != d[2];
}

/* certified: break when the max residual R is far below the gap that decides the
 * break (R <= max(tol_force, c gap); gap = f1 - F_c, or f1 - f2 when both exceed
 * F_c), so that an exact solve decides alike up to round-off ties; grow the window
 * when its shell is what is too large, else a global solve. */
static int decide_certified(frac_state *f, cascade_ctx *c, frac_decision *dec, df_error *e)
{
    const double Fc = f->opt.F_c, tol = f->opt.tol_force;
    double m1, m2;
    size_t s1, s2;
    global_top2(f, &m1, &s1, &m2, &s2);
    double R = frac_max_residual(f);
    if (lattice_periodic(f->lat)) /* window solves keep the periods: their residual counts too */
        R = max_nan(R, lattice_period_residual_now(f->lat));
    if (isnan(m1) || isnan(R))
        return df_error_set(e, DF_ENUM, "fracture: NaN spring force or node residual (numerical failure)");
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
            c->have_box ? shell_residual(f, c->blo, c->bhi) : -1.0, c->have_box);
#endif
    if (R <= target) {
        dec->act = brk ? DEC_BREAK : DEC_STOP;
        dec->sid = s1;
        dec->estimate = R;
        return DF_OK;
    }
    double sh = c->have_box ? shell_residual(f, c->blo, c->bhi) : 0.0;
    if (c->have_box && sh > target) {
        /* the boundary residual of a window of half-width w decays ~ w^-2
         * (measured, docs/fracture.md): jump to the predicted width */
        int w2 = (int)ceil(1.2 * c->w * sqrt(sh / target));
        if (w2 < 2 * c->w)
            w2 = 2 * c->w;
        int lo[3], hi[3];
        window(f, c->last, w2, lo, hi);
        if (box_volume(lo, hi) <= f->opt.window_max_frac * (double)f->nn && box_differs(lo, hi, c->blo, c->bhi)) {
            c->w = w2;
            memcpy(c->blo, lo, sizeof lo);
            memcpy(c->bhi, hi, sizeof hi);
            dec->act = DEC_BOX;
            memcpy(dec->lo, lo, sizeof lo);
            memcpy(dec->hi, hi, sizeof hi);
            dec->tol = tol;
            dec->grow = 1;
            return DF_OK;
        }
    }
    c->have_box = 0;
    dec->act = DEC_GLOBAL;
    dec->tol = fmax(tol, 0.5 * target);
    return DF_OK;
}

static inline int tile_dk(int i, int j) { return i > j ? i - j : j - i; }

/* The global term of the estimate: amp_global x R_bg, and on a periodic lattice
 * amp_period x the periods' residual R_per. Window solves keep the periods fixed, so
 * the periods are at their optimum only to R_per (docs/periodic.md, "The fast rule on
 * periodic lattices"): a period error strains the layer uniformly, a smooth error
 * like the one a global solve leaves. On free lattices R_per = 0 and the term is the
 * old one bit for bit. */
static inline double fast_bg(const frac_state *f)
{
    double bg = f->opt.amp_global * f->R_bg;
    if (f->R_per != 0.0)
        bg += f->opt.amp_period * f->R_per;
    return bg;
}

/* tile_rr: the largest residual of each tile row (NaNs passed over, as tile_error
 * passes over them); tile_error reads it, so call this after the tiles change. */
static void tile_rows_max(frac_state *f)
{
    const size_t nrow = (size_t)f->ntz * f->nty;
    for (size_t row = 0; row < nrow; row++) {
        const double *r = f->tile_r + row * f->ntx;
        double m = 0;
        for (int x = 0; x < f->ntx; x++)
            m = r[x] > m ? r[x] : m;
        f->tile_rr[row] = m;
    }
}

/* fast: a-posteriori estimate of the force error of the springs of tile t against
 * the exact equilibrium (docs/fracture.md): fast_bg (amp_global x the residual the
 * last global solve left everywhere; periodic: + the periods' term), plus amp_shell
 * x the largest tile residual weighted by its decay (1 + d/decay_len)^-decay_pow with
 * the Chebyshev node distance d between the tiles (window shells: their residual is balanced and acts locally),
 * times the depth factor of tile t's layer (tile_a: min(depth_cap, 1 + depth_gain Z/4)).
 * *src gets the tile of that largest term. */
static double tile_error(const frac_state *f, size_t t, size_t *src)
{
    int tt[3];
    tile_coords(f, t, tt);
    const int tx = tt[0], ty = tt[1], tz = tt[2];
    const double *w = f->tile_w, w0 = w[0];
    double best = 0;
    size_t bs = t;
    size_t u = 0;
    const int *kxt = f->tile_kx + (size_t)tx * f->ntx, *kyt = f->tile_ky + (size_t)ty * f->nty;
    for (int z = 0; z < f->ntz; z++) {
        const int kz = tile_dk(z, tz);
        for (int y = 0; y < f->nty; y++) {
            const int ky = kyt[y], kzy = kz > ky ? kz : ky; /* x, y: wrapped on periodic lattices */
            /* the decay does not grow with the distance and r >= 0: no tile of a row
             * whose largest residual at the row's least distance stays <= best can
             * beat best (exact: rounding is monotone), so the row is passed over */
            if (!(f->tile_rr[(size_t)z * f->nty + y] * w[kzy] > best)) {
                u += (size_t)f->ntx;
                continue;
            }
            for (int x = 0; x < f->ntx; x++, u++) {
                const double r = f->tile_r[u];
                if (!(r * w0 > best)) /* the decay is <= 1; NaN falls through to the caller's check */
                    continue;
                const int kx = kxt[x], k = kzy > kx ? kzy : kx;
                const double v = r * w[k];
                if (v > best) {
                    best = v;
                    bs = u;
                }
            }
        }
    }
    if (src)
        *src = bs;
    return fast_bg(f) + best * f->tile_a[tz];
}

static size_t tile_of_node(const frac_state *f, int X, int Y, int Z)
{
    return tile_index(f, X / FRAC_TILE, Y / FRAC_TILE, Z / FRAC_TILE);
}

/* The bound a decision must meet: tol_decision F_c, less what a solve to
 * tol_force may itself leave (so that the invariant holds at such an equilibrium). */
static double fast_eps(const frac_state *f)
{
    double eps = f->opt.tol_decision * f->opt.F_c - f->opt.amp_global * f->opt.tol_force;
    return eps > 0.25 * f->opt.tol_decision * f->opt.F_c ? eps : 0.25 * f->opt.tol_decision * f->opt.F_c;
}

/* Tolerance of a fast-mode global solve: its residual may use a quarter of the bound. */
static double fast_global_tol(const frac_state *f)
{
    return fmax(f->opt.tol_force, 0.25 * fast_eps(f) / f->opt.amp_global);
}

/* Tolerance of a fast-mode window solve: the residual left inside the window
 * enters the estimate of its own tiles as at most fast_box_frac x eps. */
static double fast_box_tol(const frac_state *f)
{
    return fmax(f->opt.tol_force, f->opt.fast_box_frac * fast_eps(f) / f->opt.amp_shell);
}

double frac_step_tolerance(const frac_state *f)
{
    if (f->opt.relax != RELAX_FAST || f->opt.stop == STOP_ENERGY)
        return f->opt.tol_force;
    double m1 = -INFINITY;
    for (size_t t = 0; t < f->ntiles; t++)
        if (f->tile_m[t] > m1 || isnan(f->tile_m[t]))
            m1 = f->tile_m[t];
    double tol = fast_global_tol(f);
    if (!isfinite(m1))
        return tol;
    /* the next "no break" decision holds if the error stays a quarter of the margin
     * below F_c that the last step left; one dt of drying moves forces far less */
    double margin = f->opt.F_c - m1;
    return fmax(tol, 0.25 * margin / f->opt.amp_global);
}

/* fast: with eps = tol_decision F_c, break the largest estimate f1 (lowest id on ties)
 * when f1 > F_c, its error estimate is <= eps and no other tile can hold a spring
 * whose true force exceeds f1 + eps (M_t + e_t <= f1 + eps); stop when no tile can
 * hold one above F_c + eps. Otherwise reduce the estimate of the worst tile: a window
 * over it and its largest residual source, widened when the same pair fails again,
 * or a global solve when the window would be too large or the global residual is
 * what is too large. Springs within eps of each other may be picked either way:
 * that is the stated resolution of the rule. */
static int decide_fast(frac_state *f, cascade_ctx *c, frac_decision *dec, df_error *e)
{
    const double Fc = f->opt.F_c, eps = fast_eps(f);
    double m1 = -INFINITY, rmax = 0;
    size_t s1 = SIZE_MAX, t1 = 0;
    for (size_t t = 0; t < f->ntiles; t++) {
        if (isnan(f->tile_m[t]) || isnan(f->tile_r[t]))
            return df_error_set(e, DF_ENUM, "fracture: NaN spring force or node residual (numerical failure)");
        if (better(f->tile_m[t], f->tile_s[t], m1, s1)) {
            m1 = f->tile_m[t];
            s1 = f->tile_s[t];
            t1 = t;
        }
        if (f->tile_r[t] > rmax)
            rmax = f->tile_r[t];
    }
    if (isnan(f->R_per))
        return df_error_set(e, DF_ENUM, "fracture: NaN period residual (numerical failure)");
    tile_rows_max(f);
    const int brk = m1 > Fc;
    const double thr = (brk ? m1 : Fc) + eps;
    /* no tile's shell term exceeds amp_shell rmax x its layer's depth factor */
    const double E_bg = fast_bg(f), shell_max = f->opt.amp_shell * rmax;
    const size_t plane = (size_t)f->ntx * f->nty;
    double worst = 0, e1 = 0;
    size_t wt = SIZE_MAX, wsrc = 0;
    for (size_t t = 0; t < f->ntiles; t++) {
        if (!(f->tile_m[t] + E_bg + shell_max * f->tile_a[t / plane] > thr) && !(brk && t == t1))
            continue;
        size_t src;
        double et = tile_error(f, t, &src);
        if (brk && t == t1)
            e1 = et;
        double viol = f->tile_m[t] + et - thr;
        if (viol > worst) {
            worst = viol;
            wt = t;
            wsrc = src;
        }
    }
    if (wt == SIZE_MAX) {
        dec->act = brk ? DEC_BREAK : DEC_STOP;
        dec->sid = s1;
        dec->estimate = e1;
        return DF_OK;
    }
    /* the residual a global solve left is what is too large: only a global solve helps;
     * likewise, on a periodic lattice, a periods' residual whose term exceeds a quarter
     * of eps (only a global solve moves the periods; the cap keeps the share of its
     * less well known amplification small) */
    int need_global = f->tile_m[wt] + E_bg > thr - 0.5 * eps || f->opt.amp_period * f->R_per > 0.25 * eps;
#ifdef FRAC_DEBUG
    fprintf(stderr, "fast: brk %d m1/Fc %.5f worst tile %zu M/Fc %.5f e %.3g (bg %.3g) viol %.3g eps %.3g src %zu fixw %d nfix %d glob %d\n",
            brk, m1 / Fc, wt, f->tile_m[wt] / Fc, tile_error(f, wt, NULL), E_bg, worst, eps, wsrc, c->fix_w, c->n_fix, need_global);
#endif
    if (!need_global) {
        /* the margin doubles only when the same tile fails again from the same
         * source (a new source is a new, usually nearby, shell: keyed by the tile
         * alone, the windows grew to a third of the lattice and went global) */
        if (wt == c->fix_tile && wsrc == c->fix_src)
            c->fix_w *= 2;
        else {
            c->fix_tile = wt;
            c->fix_src = wsrc;
            c->fix_w = f->opt.window0;
        }
        /* the two tiles' bounding box (periodic: the source's image nearest to the
         * tile, through the seam if that is nearer), grown by the margin */
        int lo[3], hi[3], slo[3], shi[3], clo[3], chi[3];
        tile_box(f, wt, lo, hi);
        tile_box(f, wsrc, slo, shi);
        const int per_s[2] = {f->sx, f->sy};
        for (int i = 0; i < 2 && f->periodic; i++) {
            const int d2 = (slo[i] + shi[i]) - (lo[i] + hi[i]); /* twice the centres' distance */
            const int k = d2 > per_s[i] ? -1 : d2 < -per_s[i] ? 1 : 0;
            slo[i] += k * per_s[i], shi[i] += k * per_s[i];
        }
        for (int i = 0; i < 3; i++) {
            clo[i] = slo[i] < lo[i] ? slo[i] : lo[i];
            chi[i] = shi[i] > hi[i] ? shi[i] : hi[i];
            lo[i] = clo[i] - c->fix_w;
            hi[i] = chi[i] + c->fix_w;
        }
        /* periodic: the margin shrinks to fit a period; the two tiles must fit (else
         * a global solve, counted as too large) */
        fit_window(f, lo, hi);
        int inside = 1;
        for (int i = 0; i < 2; i++)
            inside &= lo[i] <= clo[i] && chi[i] <= hi[i];
        clip_box(f, lo, hi, dec->lo, dec->hi);
        const int small = inside &&
                          box_volume(dec->lo, dec->hi) <= fmax(f->opt.window_max_frac * (double)f->nn, f->opt.fast_window_min);
        if (c->n_fix < f->opt.fast_fix_max && small) {
            c->n_fix++;
            dec->act = DEC_BOX;
            dec->tol = fast_box_tol(f);
            dec->grow = 0;
            return DF_OK;
        }
        if (small)
            f->st.global_cap++;
        else
            f->st.global_size++;
    } else
        f->st.global_need++;
    dec->act = DEC_GLOBAL;
    dec->tol = fast_global_tol(f);
    return DF_OK;
}

/* verify mode, calibration line of one spring near the threshold (bench/fit_fast_bound.py):
 * "C act Z f/F_c err/eps estimate/eps bg/eps kmax", then per tile distance k = 0..kmax
 * (tiles k apart, Chebyshev) its node gap d and the max and the sum over those tiles of the pre-solve
 * tile residuals / eps: enough to evaluate any estimate of the form bg + max_k or
 * sum_k of them times a decay, offline, on the same states. */
static void dump_calibration(const frac_state *f, const double *rsv, size_t t, int act, int Z, double f_rel,
                             double err_rel, double est_rel, double bg_rel)
{
    const double eps = f->opt.tol_decision * f->opt.F_c;
    int a[3];
    tile_coords(f, t, a);
    double mx[FRAC_DUMP_K], sm[FRAC_DUMP_K];
    int kmax = 0;
    for (int k = 0; k < FRAC_DUMP_K; k++)
        mx[k] = sm[k] = 0.0;
    size_t u = 0;
    for (int z = 0; z < f->ntz; z++)
        for (int y = 0; y < f->nty; y++)
            for (int x = 0; x < f->ntx; x++, u++) {
                int k = tile_dk(z, a[2]), ky = f->tile_ky[(size_t)a[1] * f->nty + y], kx = f->tile_kx[(size_t)a[0] * f->ntx + x];
                k = k > ky ? k : ky;
                k = k > kx ? k : kx;
                if (k >= FRAC_DUMP_K)
                    k = FRAC_DUMP_K - 1;
                if (rsv[u] > mx[k])
                    mx[k] = rsv[u];
                sm[k] += rsv[u];
                if (k > kmax)
                    kmax = k;
            }
    fprintf(f->opt.verify_dump, "C %d %d %.6g %.6g %.6g %.6g %d", act, Z, f_rel, err_rel, est_rel, bg_rel, kmax);
    for (int k = 0; k <= kmax; k++)
        fprintf(f->opt.verify_dump, " %d %.4g %.4g", tile_gap_k(k), mx[k] / eps, sm[k] / eps);
    fputc('\n', f->opt.verify_dump);
}

/* verify mode, fast rule: from the same state, an exact solve (to 1e-3 tol_force).
 * The decision must be right to the stated bound (eps = tol_decision F_c): a break
 * of spring s1 needs |f_exact(s1) - f(s1)| <= eps and no exact force above
 * f(s1) + eps; a stop needs no exact force above F_c + eps. The estimate is
 * checked where it decides: |f_exact - f| / estimate over the springs within
 * 3 eps of the threshold (verify_max_ratio_comp), and reported, as a diagnostic,
 * over those within 0.3 F_c of it (verify_max_ratio). */
static int verify_fast(frac_state *f, const frac_decision *dec, df_error *e)
{
    const double Fc = f->opt.F_c, eps = f->opt.tol_decision * Fc;
    double *est = malloc(f->ntiles * sizeof *est);
    if (!est)
        return df_error_set(e, DF_EMEM, "fracture: out of memory (verify)");
    double *rsv = f->opt.verify_dump ? malloc(f->ntiles * sizeof *rsv) : NULL;
    if (f->opt.verify_dump && !rsv) {
        free(est);
        return df_error_set(e, DF_EMEM, "fracture: out of memory (verify)");
    }
    tile_rows_max(f);
    for (size_t t = 0; t < f->ntiles; t++) {
        est[t] = tile_error(f, t, NULL);
        if (rsv)
            rsv[t] = f->tile_r[t];
    }
    const double thr = (dec->act == DEC_BREAK ? metric_of(f, f->force[dec->sid]) : Fc) + eps;
    frac_stats keep;
    double R_bg;
    int rc = verify_solve(f, 1e-3 * f->opt.tol_force, &keep, &R_bg, e);
    if (rc) {
        free(est);
        free(rsv);
        return rc;
    }
    double mx;
    frac_top(f, &mx);
    keep.verify_checks++;
    int wrong = mx > thr;
    if (dec->act == DEC_BREAK && fabs(f->force[dec->sid] - f->save_force[dec->sid]) > eps)
        wrong = 1;
    keep.verify_tol_viol += wrong;
    for (size_t sid = 0; sid < f->nslots; sid++) {
        double fo = metric_of(f, f->save_force[sid]);
        if (!(fo > thr - 0.3 * Fc))
            continue;
        double dd = fabs(f->force[sid] - f->save_force[sid]);
        int X, Y, Z, d;
        lattice_spring_ends(f->lat, sid, &X, &Y, &Z, &d);
        double r = dd / est[tile_of_node(f, X, Y, Z)];
        if (fo > thr - 3 * eps) {
            if (r > keep.verify_max_ratio_comp)
                keep.verify_max_ratio_comp = r;
            if (dd > keep.verify_max_err)
                keep.verify_max_err = dd;
        }
#ifdef FRAC_DEBUG
        if (r > 1)
            fprintf(stderr, "verify: sid %zu (%d,%d,%d) d%d f/Fc %.4f err %.3g est %.3g bg %.3g act %d thr/Fc %.4f\n", sid, X,
                    Y, Z, d, fo / Fc, dd, est[tile_of_node(f, X, Y, Z)], f->opt.amp_global * R_bg, dec->act, thr / Fc);
#endif
        if (rsv && fo > thr - 3 * eps)
            dump_calibration(f, rsv, tile_of_node(f, X, Y, Z), dec->act, Z, fo / Fc, dd / eps,
                             est[tile_of_node(f, X, Y, Z)] / eps, f->opt.amp_global * R_bg / eps);
        if (r > keep.verify_max_ratio)
            keep.verify_max_ratio = r;
    }
    free(est);
    free(rsv);
    verify_restore(f, &keep, R_bg);
    return DF_OK;
}

/* A global solve inside a cascade, counted as such. */
static int cascade_global(frac_state *f, double tol, df_error *e)
{
    double t0 = progress_now();
    f->st.relax_global++;
    int rc = frac_relax_global(f, tol, NULL, e);
    f->st.wall_global_cascade += progress_now() - t0;
    if (rc)
        return rc;
    f->st.inner_global += relax_last_inner_iterations(f->solver);
    return DF_OK;
}

/* A window solve that does not converge is finished by a global solve (the run
 * fails only if that fails too). */
static int relax_box_or_global(frac_state *f, const int lo[3], const int hi[3], double tol, double gtol, df_error *e)
{
    /* periodic: windows wrap across the seam (solved on their own free lattice,
     * lattice_window.c); one wider than a period less two nodes is a global solve
     * (fit_window keeps the decisions' windows below that) */
    if (!lattice_window_fits(f->lat, lo, hi))
        return cascade_global(f, gtol, e);
    int rc = relax_box(f, lo, hi, tol, e);
    if (rc != DF_ENUM)
        return rc;
    df_error_clear(e);
    f->st.window_failures++;
    return cascade_global(f, gtol, e);
}

int frac_cascade(frac_state *f, frac_break_fn on_break, void *ctx, long *n_breaks, df_error *e)
{
    const double Fc = f->opt.F_c, tol = f->opt.tol_force;
    long n = 0;
    int rc;
    double E_before = 0;
    *n_breaks = 0;
    if (f->opt.relax == RELAX_EXACT || f->opt.stop == STOP_ENERGY) {
        f->cc_resume = 0; /* the global path keeps no loop state */
        /* reference path (and the paper's energy rule): global solve after every break */
        for (;;) {
            double m1;
            size_t s1 = frac_top(f, &m1);
            if (isnan(m1))
                return df_error_set(e, DF_ENUM, "fracture: NaN spring force (numerical failure)");
            if (!(m1 > Fc))
                break;
            if ((rc = do_break(f, s1, on_break, ctx, &E_before, e)))
                return rc;
            n++;
            if ((rc = cascade_global(f, tol, e)))
                return rc;
            energy_after(f, E_before);
            if (f->pause && (rc = f->pause(f->pause_ctx, e)))
                return rc;
        }
        *n_breaks = n;
        return DF_OK;
    }
    const int fast = f->opt.relax == RELAX_FAST;
    if (!f->cc_resume) {
        memset(&f->cc, 0, sizeof f->cc);
        f->cc.w = f->opt.window0;
        f->cc.last = SIZE_MAX;
        f->cc.fix_tile = SIZE_MAX;
    }
    f->cc_resume = 0;
    cascade_ctx *c = &f->cc;
    for (;;) {
        frac_decision dec;
        memset(&dec, 0, sizeof dec);
        if ((rc = fast ? decide_fast(f, c, &dec, e) : decide_certified(f, c, &dec, e)))
            return rc;
        if (dec.act == DEC_STOP)
            break;
        if (dec.act == DEC_BOX) {
            if (dec.grow)
                f->st.window_grows++;
            else
                f->st.tile_fixes++;
            if ((rc = relax_box_or_global(f, dec.lo, dec.hi, dec.tol, fast ? fast_global_tol(f) : tol, e)))
                return rc;
            continue;
        }
        if (dec.act == DEC_GLOBAL) {
            c->n_fix = 0;
            c->fix_tile = SIZE_MAX;
            if ((rc = cascade_global(f, dec.tol, e)))
                return rc;
            continue;
        }
        /* DEC_BREAK */
        if (f->opt.verify && (rc = fast ? verify_fast(f, &dec, e) : verify_decision(f, dec.sid, dec.estimate, e)))
            return rc;
        if ((rc = do_break(f, dec.sid, on_break, ctx, &E_before, e)))
            return rc;
        n++;
        c->last = dec.sid;
        c->w = fast ? f->opt.fast_window0 : f->opt.window0;
        c->n_fix = 0;
        c->fix_tile = SIZE_MAX;
        window(f, dec.sid, c->w, c->blo, c->bhi);
        c->have_box = 1;
        if ((rc = fast ? relax_box_or_global(f, c->blo, c->bhi, fast_box_tol(f), fast_global_tol(f), e)
                       : relax_box_or_global(f, c->blo, c->bhi, tol, tol, e)))
            return rc;
        energy_after(f, E_before);
        if (f->pause && (rc = f->pause(f->pause_ctx, e)))
            return rc;
    }
    *n_breaks = n;
    return DF_OK;
}
