/* fig_ensemble.c — the paper's ensemble figures from an ensemble directory's
 * averages (src/sim/ensemble.c): Fig. crack_t (cumulative broken springs per
 * cross section sum_{tau<t} l(z,tau) against z at several times, one panel per
 * sweep value), Fig. crack_d (the same at t_end, log-log, with the fitted power
 * law and its exponent +- standard error) and the mean water mass (Fig. water_s),
 * all with standard-error bars over the seeds; with ensemble_columns.tsv (dryfrac polygons
 * ENSDIR) the column figures: cell area, sides and junctions against depth, column size
 * against the drying front's speed. gnuplot scripts beside the PNGs. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "figures.h"
#include "core/outdir.h"
#include "core/tsv.h"

#define FIGE_MAX 64
/* The column figures leave out the depths where the members have fewer cells than
 * this on average: one cell is the whole section (no closed cracks), two are bands,
 * and their area and sides are not a column's. The table keeps every depth. */
#define FIGE_MIN_CELLS 3.0

static const char *FIGE_TERM = "set terminal pngcairo enhanced size %d,%d font 'DejaVu Sans,12'\n"
                               "set encoding utf8\nset grid\nset key box opaque\n";

typedef struct fige_row {
    char val[64];
    double t, z, mean, sem;
} fige_row;

/* Rows of an ensemble table: the sweep_value column and the columns named t, z
 * (NULL: absent), mean and sem (these may be nan: undefined, as ensemble.c writes it). */
static int fige_read(const char *path, const char *ct, const char *cz, const char *cm, const char *cs, fige_row **out,
                     size_t *n, df_error *e)
{
    *out = NULL;
    *n = 0;
    const char *names[5] = {"sweep_value", ct, cm, cs, cz};
    int nc = cz ? 5 : 4, col[5], got = 0;
    tsv *t;
    int rc = tsv_open(path, "figures: ", &t, e);
    if (rc)
        return rc;
    size_t cap = 0;
    fige_row *r = NULL;
    if ((rc = tsv_cols(t, names, nc, col, e)))
        goto out;
    while (!(rc = tsv_next(t, &got, e)) && got) {
        if (*n + 1 > cap) {
            size_t ncap = cap ? 2 * cap : 256;
            fige_row *nr = realloc(r, ncap * sizeof *nr);
            if (!nr) {
                rc = df_error_set(e, DF_EMEM, "figures: out of memory");
                break;
            }
            r = nr;
            cap = ncap;
        }
        fige_row *x = &r[*n];
        if (strlen(tsv_str(t, col[0])) >= sizeof x->val) {
            rc = tsv_fail(t, col[0], e, "expected at most %zu characters", sizeof x->val - 1);
            break;
        }
        snprintf(x->val, sizeof x->val, "%s", tsv_str(t, col[0]));
        x->z = 0.0;
        if ((rc = tsv_num_or_nan(t, col[1], &x->t, e)) || (rc = tsv_num_or_nan(t, col[2], &x->mean, e)) ||
            (rc = tsv_num_or_nan(t, col[3], &x->sem, e)) || (cz && (rc = tsv_num_or_nan(t, col[4], &x->z, e))))
            break;
        (*n)++;
    }
out:
    tsv_free(t);
    if (rc) {
        free(r);
        *n = 0;
        return rc;
    }
    *out = r;
    return DF_OK;
}

/* Distinct sweep values in order of appearance. */
static int fige_values(const fige_row *r, size_t n, char vals[][64], int max)
{
    int nv = 0;
    for (size_t i = 0; i < n; i++) {
        int k = 0;
        while (k < nv && strcmp(vals[k], r[i].val))
            k++;
        if (k == nv && nv < max)
            snprintf(vals[nv++], 64, "%s", r[i].val);
    }
    return nv;
}

static void fige_label(const char *key, const char *val, char *buf, size_t n)
{
    static const double DG[4] = {0.100, 0.050, 0.030, 0.010};
    static const char L[4] = {'A', 'B', 'C', 'D'};
    if (!strcmp(key, "water.d_g"))
        for (int i = 0; i < 4; i++)
            if (fabs(atof(val) - DG[i]) < 1e-12) {
                snprintf(buf, n, "%c: d_g = %.3f mm", L[i], DG[i]);
                return;
            }
    if (!strcmp(val, "-"))
        snprintf(buf, n, "all members");
    else
        snprintf(buf, n, "%s = %s", key, val);
}

/* The sweep key from DIR/ensemble.ini ("" if none). */
static void fige_key(const char *dir, char *key, size_t n)
{
    char path[4096], line[1024];
    key[0] = '\0';
    snprintf(path, sizeof path, "%s/ensemble.ini", dir);
    FILE *f = fopen(path, "r");
    if (!f)
        return;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, "sweep_key = ", 12)) {
            size_t len = strcspn(line + 12, "\r\n");
            if (len >= n)
                len = n - 1;
            memcpy(key, line + 12, len);
            key[len] = '\0';
        }
    fclose(f);
}

/* One curve per sweep value: block k of a .dat file (columns x y dy), colour k + 1. */
static void fige_plot_values(FILE *f, const char *key, char vals[][64], int nv, const char *dat, const char *style)
{
    for (int k = 0; k < nv; k++) {
        char lab[160];
        fige_label(key, vals[k], lab, sizeof lab);
        fprintf(f, "%s'%s' index %d using 1:2:3 with %s lc %d title '%s'", k ? ", \\\n     " : "", dat, k, style, k + 1,
                lab);
    }
    fprintf(f, "\n");
}

/* Block k of a .dat file per sweep value: x (column cx of rows a, or z) y dy from
 * metric rows m (rows in the same order as a), finite values only; with cells (the
 * same rows: cells per member), only the depths with at least FIGE_MIN_CELLS. */
static void fige_dat_metric(FILE *f, char vals[][64], int nv, const fige_row *a, const fige_row *m, const fige_row *cells,
                            size_t n, int x_is_z)
{
    for (int k = 0; k < nv; k++) {
        fprintf(f, "# %s\n", vals[k]);
        /* a depth left out between two drawn ones breaks the line: one blank line
         * (two would start the next index) */
        int drawn = 0, gap = 0;
        for (size_t i = 0; i < n; i++) {
            if (strcmp(m[i].val, vals[k]))
                continue;
            if (cells && !(cells[i].mean >= FIGE_MIN_CELLS)) {
                gap = drawn;
                continue;
            }
            const double x = x_is_z ? m[i].z : a[i].mean;
            if (isfinite(x) && isfinite(m[i].mean)) {
                fprintf(f, "%s%.10g\t%.10g\t%.10g\n", gap ? "\n" : "", x, m[i].mean, isfinite(m[i].sem) ? m[i].sem : 0.0);
                drawn = 1;
                gap = 0;
            }
        }
        fprintf(f, "\n\n");
    }
}

/* The depths of columns_sweep (cm): the planes nearest to them, if within half a plane
 * spacing. */
static const double FIGE_SWEEP_Z[] = {0.05, 0.1, 0.2, 0.4};
#define FIGE_N_SWEEP_Z ((int)(sizeof FIGE_SWEEP_Z / sizeof FIGE_SWEEP_Z[0]))

/* columns_sweep: mean cell area against the sweep value at fixed depths, log-log, one
 * curve per depth: the paper's "dependence of the size of columns on the particle
 * diameter" when the sweep is water.d_g. Only for two or more sweep values that are
 * all positive numbers; depths with fewer than FIGE_MIN_CELLS cells left out. */
static int fige_columns_sweep(const char *fdir, const char *key, char vals[][64], int nv, const fige_row *area,
                              const fige_row *cells, size_t n, const char *part, int *made, df_error *e)
{
    double x[FIGE_MAX];
    int order[FIGE_MAX];
    if (nv < 2)
        return DF_OK;
    for (int k = 0; k < nv; k++) {
        char *end;
        x[k] = strtod(vals[k], &end);
        if (end == vals[k] || *end || !isfinite(x[k]) || x[k] <= 0)
            return DF_OK;
        order[k] = k;
    }
    for (int a = 1; a < nv; a++) /* ascending x (insertion sort: nv <= FIGE_MAX) */
        for (int b = a; b > 0 && x[order[b]] < x[order[b - 1]]; b--) {
            const int t = order[b];
            order[b] = order[b - 1];
            order[b - 1] = t;
        }
    double dz = INFINITY; /* the plane spacing: the smallest step in z of one value's rows */
    for (size_t i = 1; i < n; i++)
        if (!strcmp(area[i].val, area[i - 1].val) && area[i].z > area[i - 1].z && area[i].z - area[i - 1].z < dz)
            dz = area[i].z - area[i - 1].z;
    if (!isfinite(dz))
        return DF_OK;
    FILE *f = outdir_open(fdir, "col_sweep.dat", "w", e);
    if (!f)
        return DF_EIO;
    int n_blk = 0;
    double zblk[FIGE_N_SWEEP_Z];
    for (int q = 0; q < FIGE_N_SWEEP_Z; q++) {
        int pts = 0;
        double zq = NAN;
        for (int kk = 0; kk < nv; kk++) {
            const int k = order[kk];
            size_t best = n;
            for (size_t i = 0; i < n; i++)
                if (!strcmp(area[i].val, vals[k]) &&
                    (best == n || fabs(area[i].z - FIGE_SWEEP_Z[q]) < fabs(area[best].z - FIGE_SWEEP_Z[q])))
                    best = i;
            if (best == n || fabs(area[best].z - FIGE_SWEEP_Z[q]) > 0.5 * dz * (1 + 1e-9) ||
                !(cells[best].mean >= FIGE_MIN_CELLS) || !isfinite(area[best].mean))
                continue;
            if (!pts)
                fprintf(f, "# z = %.10g cm\n", area[best].z);
            fprintf(f, "%.10g\t%.10g\t%.10g\n", x[k], area[best].mean, isfinite(area[best].sem) ? area[best].sem : 0.0);
            zq = area[best].z;
            pts++;
        }
        if (pts) { /* gnuplot refuses an empty index: only blocks with points */
            fprintf(f, "\n\n");
            zblk[n_blk++] = zq;
        }
    }
    int rc = outdir_close(f, "col_sweep.dat", e);
    if (rc || !n_blk)
        return rc;
    if (!(f = outdir_open(fdir, "columns_sweep.gp", "w", e)))
        return DF_EIO;
    fprintf(f, FIGE_TERM, 900, 650);
    fprintf(f, "set output 'columns_sweep.png'\nset logscale xy\nset key outside right top font ',10'\n"
               "set xlabel '%s'\nset ylabel 'mean cell area [cm^2]'\nset offsets graph 0.05, graph 0.05, 0, 0\n"
               "set title 'Column size against %s at fixed depths (mean ± s.e. over seeds; ≥ %g cells%s)' font ',10'\nplot ",
            strcmp(key, "water.d_g") ? key : "particle diameter d_g [mm]",
            !strcmp(key, "water.d_g") ? "particle diameter" : key[0] ? key : "the sweep value", FIGE_MIN_CELLS, part);
    for (int b = 0; b < n_blk; b++)
        fprintf(f, "%s'col_sweep.dat' index %d using 1:2:3 with yerrorlines pt 7 ps 0.7 lc %d title 'z = %.3g cm'",
                b ? ", \\\n     " : "", b, b + 1, zblk[b]);
    fprintf(f, "\n");
    if (!(rc = outdir_close(f, "columns_sweep.gp", e)) && !(rc = fig_run_gnuplot(fdir, "columns_sweep", e)))
        (*made)++;
    return rc;
}

/* The column figures of issue 14 from ensemble_columns.tsv (dryfrac polygons ENSDIR):
 * columns_area (cell area against depth, log-log), columns_shape (sides, hexagons,
 * Y and T junctions against depth) and columns_front (column size against the
 * drying front's speed, and sqrt(A) x speed against depth), one curve per sweep value;
 * columns_sweep (cell area against a numeric sweep value at fixed depths). */
static int fige_columns(const char *dir, const char *fdir, const char *key, int *made, df_error *e)
{
    static const char *const MET[] = {"area_cm2", "sides", "p6", "frac_Y", "frac_T", "v_front_cm_h", "sqrtA_v_cm2_h", "cells"};
    enum { M_AREA, M_SIDES, M_P6, M_Y, M_T, M_V, M_AV, M_CELLS, M_N };
    static const char *const DAT[M_N] = {"col_area.dat", "col_sides.dat", "col_p6.dat", "col_Y.dat", "col_T.dat", "col_front.dat",
                                         "col_av.dat", "col_cells.dat"};
    char path[8192];
    if (outdir_path(path, sizeof path, dir, "ensemble_columns.tsv", e))
        return DF_EINPUT;
    if (!outdir_exists(path))
        return DF_OK;
    if (mkdir(fdir, 0777) && errno != EEXIST)
        return df_error_set(e, DF_EIO, "figures: cannot create %s: %s", fdir, strerror(errno));
    /* a partial ensemble (polygons --finished): its titles say how many members */
    char part[96] = "";
    FILE *hf = fopen(path, "r");
    if (hf) {
        char line[512];
        int used, all;
        while (fgets(line, sizeof line, hf) && line[0] == '#')
            if (sscanf(line, "# partial: %d of the %d members", &used, &all) == 2)
                snprintf(part, sizeof part, "; partial: %d of %d members", used, all);
        fclose(hf);
    }
    fige_row *r[M_N] = {NULL};
    size_t n[M_N] = {0};
    int rc = DF_OK;
    for (int k = 0; k < M_N && !rc; k++) {
        char cm[64], cs[64];
        snprintf(cm, sizeof cm, "%s_mean", MET[k]);
        snprintf(cs, sizeof cs, "%s_sem", MET[k]);
        rc = fige_read(path, "Z", "z_cm", cm, cs, &r[k], &n[k], e);
    }
    char vals[FIGE_MAX][64];
    const int nv = rc ? 0 : fige_values(r[0], n[0], vals, FIGE_MAX);
    for (int k = 0; k < M_N && !rc; k++) {
        FILE *f = outdir_open(fdir, DAT[k], "w", e);
        if (!f) {
            rc = DF_EIO;
            break;
        }
        /* col_front.dat: sqrt(area) against the front speed; the others against z */
        if (k == M_V) {
            fige_row *sq = malloc((n[M_AREA] + 1) * sizeof *sq);
            if (!sq) {
                fclose(f);
                rc = df_error_set(e, DF_EMEM, "figures: out of memory");
                break;
            }
            for (size_t i = 0; i < n[M_AREA]; i++) {
                sq[i] = r[M_AREA][i];
                sq[i].mean = r[M_AREA][i].mean > 0 ? sqrt(r[M_AREA][i].mean) : NAN;
                sq[i].sem = r[M_AREA][i].mean > 0 ? 0.5 * r[M_AREA][i].sem / sq[i].mean : NAN;
            }
            fige_dat_metric(f, vals, nv, r[M_V], sq, r[M_CELLS], n[M_AREA], 0);
            free(sq);
        } else
            fige_dat_metric(f, vals, nv, r[k], r[k], k == M_CELLS ? NULL : r[M_CELLS], n[k], 1);
        rc = outdir_close(f, DAT[k], e);
    }
    FILE *f = NULL;
    if (!rc && !(f = outdir_open(fdir, "columns_area.gp", "w", e)))
        rc = DF_EIO;
    if (!rc) {
        fprintf(f, FIGE_TERM, 900, 650);
        fprintf(f, "set output 'columns_area.png'\nset logscale xy\nset key outside right top font ',10'\n"
                   "set xlabel 'depth z [cm]'\nset ylabel 'mean cell area [cm^2]'\n"
                   "set title 'Cell area against depth (interior cells; mean ± s.e. over seeds; depths with ≥ %g cells%s)' font ',10'\nplot ",
                FIGE_MIN_CELLS, part);
        fige_plot_values(f, key, vals, nv, "col_area.dat", "yerrorlines pt 7 ps 0.6");
        rc = outdir_close(f, "columns_area.gp", e);
        if (!rc && !(rc = fig_run_gnuplot(fdir, "columns_area", e)))
            (*made)++;
    }
    if (!rc && !(f = outdir_open(fdir, "columns_shape.gp", "w", e)))
        rc = DF_EIO;
    if (!rc) {
        fprintf(f, FIGE_TERM, 1400, 1000);
        fprintf(f, "set output 'columns_shape.png'\nset multiplot layout 2,2 title 'Column cross-sections against depth "
                   "(planar network, interior cells; mean ± s.e. over seeds; depths with ≥ %g cells%s)'\nset xlabel 'depth z [cm]'\n"
                   "set key top right font ',9'\n", FIGE_MIN_CELLS, part);
        static const char *const YL[4] = {"mean number of sides <n>", "fraction of hexagons P(n = 6)",
                                          "fraction of Y-like junctions (3 angles 120° ± 20°)",
                                          "fraction of T-like junctions (an angle 180° ± 20°)"};
        const int mk[4] = {M_SIDES, M_P6, M_Y, M_T};
        for (int q = 0; q < 4; q++) {
            fprintf(f, "set ylabel '%s'\n%splot ", YL[q], q == 0 ? "set yrange [0:8]\n" : "set yrange [0:1]\n");
            fige_plot_values(f, key, vals, nv, DAT[mk[q]], "yerrorlines pt 7 ps 0.5");
        }
        fprintf(f, "unset multiplot\n");
        rc = outdir_close(f, "columns_shape.gp", e);
        if (!rc && !(rc = fig_run_gnuplot(fdir, "columns_shape", e)))
            (*made)++;
    }
    if (!rc && !(f = outdir_open(fdir, "columns_front.gp", "w", e)))
        rc = DF_EIO;
    if (!rc) {
        fprintf(f, FIGE_TERM, 1400, 600);
        fprintf(f, "set output 'columns_front.png'\nset multiplot layout 1,2 title 'Column size and the drying front "
                   "(front.tsv: the depth where vapour and liquid fluxes are equal; depths with ≥ %g cells%s)'\nset key top right font ',9'\n"
                   "set logscale xy\nset xlabel 'front speed v at depth z [cm/h]'\nset ylabel 'sqrt(mean cell area) [cm]'\n"
                   "set title 'column size against front speed (constant product: a line of slope -1)'\nplot ", FIGE_MIN_CELLS,
                part);
        fige_plot_values(f, key, vals, nv, "col_front.dat", "yerrorbars pt 7 ps 0.6");
        fprintf(f, "unset logscale xy\nset logscale x\nset xlabel 'depth z [cm]'\nset ylabel 'sqrt(A) v [cm^2/h]'\n"
                   "set title 'sqrt(A) x front speed against depth'\nplot ");
        fige_plot_values(f, key, vals, nv, "col_av.dat", "yerrorlines pt 7 ps 0.6");
        fprintf(f, "unset multiplot\n");
        rc = outdir_close(f, "columns_front.gp", e);
        if (!rc && !(rc = fig_run_gnuplot(fdir, "columns_front", e)))
            (*made)++;
    }
    if (!rc)
        rc = fige_columns_sweep(fdir, key, vals, nv, r[M_AREA], r[M_CELLS], n[M_AREA], part, made, e);
    for (int k = 0; k < M_N; k++)
        free(r[k]);
    return rc;
}

int fig_ensemble(const char *dir, int *made, df_error *e)
{
    *made = 0;
    char path[8192], fdir[4096];
    if (outdir_path(path, sizeof path, dir, "ensemble_depth.tsv", e) || outdir_path(fdir, sizeof fdir, dir, "figures", e))
        return DF_EINPUT;
    char key[128];
    fige_key(dir, key, sizeof key);
    if (!outdir_exists(path)) /* not finished: the column figures of its finished members, if polygons made them */
        return fige_columns(dir, fdir, key, made, e);
    mkdir(fdir, 0777);
    fige_row *d = NULL, *m = NULL, *fit = NULL;
    size_t nd = 0, nm = 0, nfit = 0;
    int rc = fige_read(path, "t_h", "z_cm", "mean_broken", "sem_broken", &d, &nd, e);
    if (rc)
        return rc;
    char vals[FIGE_MAX][64];
    int nv = fige_values(d, nd, vals, FIGE_MAX);
    /* times of the depth table */
    double times[32];
    int nt = 0;
    for (size_t i = 0; i < nd && !strcmp(d[i].val, vals[0]); i++) {
        int k = 0;
        while (k < nt && times[k] != d[i].t)
            k++;
        if (k == nt && nt < 32)
            times[nt++] = d[i].t;
    }
    /* data blocks: index k*nt + j = sweep value k, time j (columns z mean sem) */
    FILE *f = outdir_open(fdir, "ensemble_depth.dat", "w", e);
    if (!f) {
        free(d);
        return DF_EIO;
    }
    for (int k = 0; k < nv; k++)
        for (int j = 0; j < nt; j++) {
            fprintf(f, "# %s t_h=%g\n", vals[k], times[j]);
            for (size_t i = 0; i < nd; i++)
                if (!strcmp(d[i].val, vals[k]) && d[i].t == times[j])
                    fprintf(f, "%.10g\t%.10g\t%.10g\n", d[i].z, d[i].mean, d[i].sem);
            fprintf(f, "\n\n");
        }
    if ((rc = outdir_close(f, "ensemble_depth.dat", e)))
        goto out;

    /* crack_t: one panel per sweep value, curves at the table's times */
    if (!(f = outdir_open(fdir, "crack_t.gp", "w", e))) {
        rc = DF_EIO;
        goto out;
    }
    int cols = nv > 1 ? 2 : 1, rows = (nv + cols - 1) / cols;
    fprintf(f, FIGE_TERM, 700 * cols, 500 * rows);
    fprintf(f, "set output 'crack_t.png'\nset multiplot layout %d,%d title 'Fig. crack\\_t: cumulative broken springs per "
               "cross section (mean ± s.e. over seeds)'\n",
            rows, cols);
    fprintf(f, "set xlabel 'z [cm]'\nset ylabel 'broken springs in the cross section'\nset key top right font ',9'\n");
    for (int k = 0; k < nv; k++) {
        char lab[160];
        fige_label(key, vals[k], lab, sizeof lab);
        fprintf(f, "set title '%s'\nplot ", lab);
        for (int j = 0; j < nt; j++) {
            /* early times light blue, late times dark red */
            double u = nt > 1 ? (double)j / (nt - 1) : 1.0;
            int r = (int)(60 + 160 * u), g = (int)(140 - 120 * u), b = (int)(230 - 200 * u);
            fprintf(f, "%s'ensemble_depth.dat' index %d using 1:2:3 with yerrorlines lc rgb '#%02x%02x%02x' pt 7 ps 0.5 "
                       "title 't = %g h'",
                    j ? ", " : "", k * nt + j, r, g, b, times[j]);
        }
        fprintf(f, "\n");
    }
    fprintf(f, "unset multiplot\n");
    if ((rc = outdir_close(f, "crack_t.gp", e)) || (rc = fig_run_gnuplot(fdir, "crack_t", e)))
        goto out;
    (*made)++;

    /* crack_d: final time, log-log, fitted power laws */
    snprintf(path, sizeof path, "%s/ensemble_fit.tsv", dir);
    if (outdir_exists(path) && (rc = fige_read(path, "t_h", NULL, "exponent", "exponent_se", &fit, &nfit, e)))
        goto out;
    /* prefactor and range: re-read the columns 4..6 (prefactor z_min z_max) */
    double fitA[FIGE_MAX], fitlo[FIGE_MAX], fithi[FIGE_MAX];
    for (int k = 0; k < FIGE_MAX; k++)
        fitA[k] = fitlo[k] = fithi[k] = NAN;
    {
        fige_row *tmp = NULL;
        size_t nn = 0;
        if (outdir_exists(path) && !fige_read(path, "prefactor", "z_min_cm", "z_max_cm", "z_max_cm", &tmp, &nn, NULL)) {
            for (size_t i = 0; i < nn && i < FIGE_MAX; i++) {
                fitA[i] = tmp[i].t;
                fitlo[i] = tmp[i].z;
                fithi[i] = tmp[i].mean;
            }
        }
        free(tmp);
    }
    if (!(f = outdir_open(fdir, "crack_d.gp", "w", e))) {
        rc = DF_EIO;
        goto out;
    }
    fprintf(f, FIGE_TERM, 1100, 650);
    fprintf(f, "set output 'crack_d.png'\nset logscale xy\nset format y '10^{%%L}'\nset key outside right top font ',10'\n"
               "set xlabel 'z [cm]'\nset ylabel 'broken springs in the cross section at t = %g h'\n"
               "set title 'Fig. crack\\_d: mean ± s.e. over seeds; lines: power law fitted from the peak to 10%% of it'\n",
            times[nt - 1]);
    fprintf(f, "plot ");
    for (int k = 0; k < nv; k++) {
        char lab[160];
        fige_label(key, vals[k], lab, sizeof lab);
        fprintf(f, "%s'ensemble_depth.dat' index %d using ($1>0 && $2>0 ? $1 : 1/0):2:3 with yerrorbars lc %d pt 7 "
                   "title '%s'",
                k ? ", \\\n     " : "", k * nt + nt - 1, k + 1, lab);
        if ((size_t)k < nfit && isfinite(fit[k].mean) && isfinite(fitA[k]))
            fprintf(f, ", \\\n     (x >= %.6g && x <= %.6g) ? %.6g * x**(%.6g) : 1/0 with lines lc %d dt 2 lw 2 title "
                       "'  exponent %.2f ± %.2f'",
                    fitlo[k], fithi[k], fitA[k], fit[k].mean, k + 1, fit[k].mean, fit[k].sem);
    }
    fprintf(f, "\n");
    if ((rc = outdir_close(f, "crack_d.gp", e)) || (rc = fig_run_gnuplot(fdir, "crack_d", e)))
        goto out;
    (*made)++;

    /* crack_slope: the local slope d ln N / d ln z of the final profiles (a power
     * law is a constant), mean +- s.e. over the seeds (ensemble_slope.tsv) */
    snprintf(path, sizeof path, "%s/ensemble_slope.tsv", dir);
    if (outdir_exists(path)) {
        fige_row *sl = NULL;
        size_t nsl = 0;
        if ((rc = fige_read(path, "Z", "z_cm", "mean_slope", "sem_slope", &sl, &nsl, e)))
            goto out;
        if (!(f = outdir_open(fdir, "ensemble_slope.dat", "w", e))) {
            free(sl);
            rc = DF_EIO;
            goto out;
        }
        for (int k = 0; k < nv; k++) {
            fprintf(f, "# %s\n", vals[k]);
            for (size_t i = 0; i < nsl; i++)
                if (!strcmp(sl[i].val, vals[k]) && isfinite(sl[i].mean) && isfinite(sl[i].sem))
                    fprintf(f, "%.10g\t%.10g\t%.10g\n", sl[i].z, sl[i].mean, sl[i].sem);
            fprintf(f, "\n\n");
        }
        free(sl);
        if ((rc = outdir_close(f, "ensemble_slope.dat", e)))
            goto out;
        if (!(f = outdir_open(fdir, "crack_slope.gp", "w", e))) {
            rc = DF_EIO;
            goto out;
        }
        fprintf(f, FIGE_TERM, 900, 650);
        fprintf(f, "set output 'crack_slope.png'\nset logscale x\nset key outside right top font ',10'\n"
                   "set xlabel 'z [cm]'\nset ylabel 'local slope d ln N / d ln z at t = %g h'\nset yrange [-4:1]\n"
                   "set title 'local exponent of Fig. crack\\_d (mean ± s.e. over seeds; constant = power law)'\nplot ",
                times[nt - 1]);
        fige_plot_values(f, key, vals, nv, "ensemble_slope.dat", "yerrorlines pt 7 ps 0.6");
        if ((rc = outdir_close(f, "crack_slope.gp", e)) || (rc = fig_run_gnuplot(fdir, "crack_slope", e)))
            goto out;
        (*made)++;
    }

    /* water mass */
    snprintf(path, sizeof path, "%s/ensemble_mass.tsv", dir);
    if (outdir_exists(path)) {
        if ((rc = fige_read(path, "t_h", NULL, "mean_mass_norm", "sem_mass_norm", &m, &nm, e)))
            goto out;
        if (!(f = outdir_open(fdir, "ensemble_mass.dat", "w", e))) {
            rc = DF_EIO;
            goto out;
        }
        for (int k = 0; k < nv; k++) {
            for (size_t i = 0; i < nm; i++)
                if (!strcmp(m[i].val, vals[k]))
                    fprintf(f, "%.10g\t%.17g\t%.6g\n", m[i].t, m[i].mean, m[i].sem);
            fprintf(f, "\n\n");
        }
        if ((rc = outdir_close(f, "ensemble_mass.dat", e)))
            goto out;
        if (!(f = outdir_open(fdir, "ensemble_water_s.gp", "w", e))) {
            rc = DF_EIO;
            goto out;
        }
        fprintf(f, FIGE_TERM, 900, 650);
        fprintf(f, "set output 'ensemble_water_s.png'\nset xlabel 't [h]'\nset ylabel 'normalised water mass'\n"
                   "set title 'Fig. water\\_s (ensemble mean ± s.e.; the water field ignores cracks)'\nplot ");
        fige_plot_values(f, key, vals, nv, "ensemble_mass.dat", "yerrorlines pt 0");
        if ((rc = outdir_close(f, "ensemble_water_s.gp", e)) || (rc = fig_run_gnuplot(fdir, "ensemble_water_s", e)))
            goto out;
        (*made)++;
    }
    rc = fige_columns(dir, fdir, key, made, e);
out:
    free(d);
    free(m);
    free(fit);
    return rc;
}
