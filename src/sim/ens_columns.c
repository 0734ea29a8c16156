/* ens_columns.c — column statistics of an ensemble (issue 14: column size against
 * depth, particle diameter and drying-front speed): from each finished member's
 * polygons.tsv (`dryfrac polygons`, the planar-network columns, docs/polygons.md)
 * and front.tsv, per sweep value and cross-section Z the mean and standard error
 * over the members of the cell count, cell area, sides, hexagon fraction, Y and T
 * junction fractions, area spread and sqrt(A) x crack length per area, and of the
 * drying front at that depth: the time it passed, its speed, and sqrt(A) x speed
 * (the product experiments find roughly constant: Goehring, Mahadevan & Morris,
 * PNAS 2009). Written to ensemble_columns.tsv; plotted by fig_ensemble.c. */
#include "sim/ens_columns.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/ensstats.h"
#include "core/outdir.h"
#include "core/tsv.h"

/* polygons.tsv columns averaged (net_counted: the interior cells of the section) */
static const char *const COL_POLY[] = {"Z", "z_cm", "net_counted", "net_area_mean_cm2", "net_sides_mean", "net_p6",
                                       "frac_Y", "frac_T", "net_area_cv", "net_sqrtA_L"};
#define N_POLY ((int)(sizeof COL_POLY / sizeof *COL_POLY))
/* the output metrics: the polygons.tsv columns from net_counted on, then the front's */
static const char *const OUT_NAME[] = {"cells", "area_cm2", "sides", "p6", "frac_Y", "frac_T", "area_cv", "sqrtA_L",
                                       "t_front_h", "v_front_cm_h", "sqrtA_v_cm2_h"};
#define N_OUT ((int)(sizeof OUT_NAME / sizeof *OUT_NAME))

typedef struct front {
    double *t, *z;
    size_t n;
} front;

static int read_front(const char *path, front *fr, df_error *e)
{
    static const char *const COLS[] = {"t_h", "z_front_cm"};
    tsv_table t;
    int rc = tsv_table_read(path, COLS, 2, &t, e);
    if (rc)
        return rc;
    fr->n = t.nrow;
    fr->t = malloc((t.nrow + 1) * sizeof *fr->t);
    fr->z = malloc((t.nrow + 1) * sizeof *fr->z);
    if (!fr->t || !fr->z) {
        tsv_table_free(&t);
        return df_error_set(e, DF_EMEM, "out of memory");
    }
    for (size_t r = 0; r < t.nrow; r++) {
        fr->t[r] = TSV_AT(&t, r, 0);
        fr->z[r] = TSV_AT(&t, r, 1);
        if (r && !(fr->t[r] > fr->t[r - 1])) {
            tsv_table_free(&t);
            return df_error_set(e, DF_EINPUT, "%s: data row %zu: t_h = %g does not increase", path, r + 1, fr->t[r]);
        }
    }
    tsv_table_free(&t);
    return DF_OK;
}

/* The first time the front reaches depth z > 0 (linear between the rows) and its
 * speed then: the slope between those two rows (front.tsv holds a row per
 * run.stats_every_h, 1 h by default; a wider difference would reach the bottom of a
 * thin sample); NaN if it never does. */
void ens_columns_front_passage(const double *t, const double *zf, size_t n, double z, double *t_pass, double *v)
{
    *t_pass = *v = NAN;
    if (!(z > 0) || n < 2)
        return;
    for (size_t r = 1; r < n; r++)
        if (zf[r] >= z && zf[r - 1] < z) {
            *t_pass = t[r - 1] + (t[r] - t[r - 1]) * (z - zf[r - 1]) / (zf[r] - zf[r - 1]);
            *v = (zf[r] - zf[r - 1]) / (t[r] - t[r - 1]);
            return;
        }
}

/* One member: per row of its polygons.tsv, Z, z and the N_OUT metrics (vals[row*N_OUT+k]). */
static int read_member(const char *mdir, int **Zs, double **zs, double **vals, size_t *nrow, df_error *e)
{
    char path[4096];
    front fr = {0};
    tsv *t = NULL;
    int rc = outdir_path(path, sizeof path, mdir, "front.tsv", e);
    if (rc || (rc = read_front(path, &fr, e)))
        goto out;
    if ((rc = outdir_path(path, sizeof path, mdir, "polygons.tsv", e)) || (rc = tsv_open(path, "", &t, e)))
        goto out;
    int col[N_POLY], got = 0;
    if ((rc = tsv_cols(t, COL_POLY, N_POLY, col, e)))
        goto out;
    size_t cap = 0;
    *nrow = 0;
    while (!(rc = tsv_next(t, &got, e)) && got) {
        if (*nrow == cap) {
            cap = cap ? 2 * cap : 64;
            int *Z2 = realloc(*Zs, cap * sizeof **Zs);
            double *z2 = realloc(*zs, cap * sizeof **zs), *v2 = realloc(*vals, cap * N_OUT * sizeof **vals);
            if (Z2)
                *Zs = Z2;
            if (z2)
                *zs = z2;
            if (v2)
                *vals = v2;
            if (!Z2 || !z2 || !v2) {
                rc = df_error_set(e, DF_EMEM, "out of memory");
                goto out;
            }
        }
        long Z;
        double x[N_POLY];
        if ((rc = tsv_int(t, col[0], 0, 1000000, &Z, e)))
            goto out;
        for (int k = 1; k < N_POLY && !rc; k++)
            rc = tsv_num_or_nan(t, col[k], &x[k], e);
        if (rc)
            goto out;
        double *v = *vals + *nrow * N_OUT;
        const int has_cells = x[2] > 0;
        v[0] = x[2];
        for (int k = 3; k < N_POLY; k++) /* the cells' statistics: undefined without cells */
            v[k - 2] = has_cells ? x[k] : NAN;
        ens_columns_front_passage(fr.t, fr.z, fr.n, x[1], &v[N_POLY - 2], &v[N_POLY - 1]);
        v[N_POLY] = has_cells && v[1] > 0 ? sqrt(v[1]) * v[N_POLY - 1] : NAN;
        (*Zs)[*nrow] = (int)Z;
        (*zs)[*nrow] = x[1];
        (*nrow)++;
    }
out:
    tsv_free(t);
    free(fr.t);
    free(fr.z);
    return rc;
}

int ens_columns_write(const char *dir, const ens_spec *sp, const unsigned char *use, const char *note, df_error *e)
{
    const int ns = sp->n_seeds;
    int rc = DF_OK, **Zs = calloc((size_t)ns, sizeof *Zs);
    double **zs = calloc((size_t)ns, sizeof *zs), **vals = calloc((size_t)ns, sizeof *vals), *x = malloc((size_t)ns * sizeof *x);
    size_t *nrow = calloc((size_t)ns, sizeof *nrow);
    FILE *f = NULL;
    if (!Zs || !zs || !vals || !x || !nrow) {
        rc = df_error_set(e, DF_EMEM, "out of memory");
        goto out;
    }
    if (!(f = outdir_open(dir, "ensemble_columns.tsv", "w", e))) {
        rc = e ? e->code : DF_EIO;
        goto out;
    }
    int n_used = 0, n_all = ens_n_members(sp);
    for (int i = 0; i < n_all; i++)
        n_used += !use || use[i];
    fprintf(f, "# column statistics of %d seeds per value of %s, from the members' polygons.tsv (planar network,\n"
               "# interior cells) and front.tsv; mean and standard error over the members with cells at Z\n"
               "# (n_members; t_front/v_front: over the members whose front passed z; sqrtA_v = sqrt(area) x v_front)\n",
            ns, sp->sweep_key[0] ? sp->sweep_key : "none");
    if (n_used < n_all)
        fprintf(f, "# partial: %d of the %d members (the finished ones; dryfrac polygons --finished)\n", n_used, n_all);
    if (note)
        fprintf(f, "# %s\n", note);
    fprintf(f, "sweep_value\tZ\tz_cm\tn_members");
    for (int k = 0; k < N_OUT; k++)
        fprintf(f, "\t%s_mean\t%s_sem", OUT_NAME[k], OUT_NAME[k]);
    fprintf(f, "\n");
    for (int kv = 0; kv < sp->n_sweep && !rc; kv++) {
        int first = -1; /* the first member used of this sweep value: the planes of reference */
        for (int s = 0; s < ns && !rc; s++) {
            df_params p;
            char sub[512], mdir[4096];
            nrow[s] = 0;
            if (use && !use[kv * ns + s])
                continue;
            if ((rc = ens_member(sp, kv * ns + s, &p, sub, sizeof sub, e)) ||
                (rc = outdir_path(mdir, sizeof mdir, dir, sub, e)))
                break;
            if ((rc = read_member(mdir, &Zs[s], &zs[s], &vals[s], &nrow[s], e)))
                break;
            if (first < 0)
                first = s;
            else if (nrow[s] != nrow[first] || memcmp(Zs[s], Zs[first], nrow[first] * sizeof **Zs))
                rc = df_error_set(e, DF_EINPUT, "%s/polygons.tsv: other planes than the first seed's: run dryfrac polygons "
                                  "with the same options on every member", mdir);
        }
        const char *val = sp->sweep_key[0] ? sp->sweep_values[kv] : "none";
        for (size_t r = 0; r < (rc || first < 0 ? 0 : nrow[first]); r++) {
            int nm = 0;
            for (int s = 0; s < ns; s++)
                nm += nrow[s] && vals[s][r * N_OUT] > 0;
            fprintf(f, "%s\t%d\t%.17g\t%d", val, Zs[first][r], zs[first][r], nm);
            for (int k = 0; k < N_OUT; k++) {
                int m = 0;
                for (int s = 0; s < ns; s++)
                    if (nrow[s] && isfinite(vals[s][r * N_OUT + k]))
                        x[m++] = vals[s][r * N_OUT + k];
                double mean = NAN, sem = NAN;
                if (m)
                    ensstats_mean_sem(x, m, &mean, &sem);
                fprintf(f, "\t%.10g\t%.10g", mean, sem);
            }
            fprintf(f, "\n");
        }
    }
out:
    if (f) {
        int r = outdir_close(f, "ensemble_columns.tsv", rc ? NULL : e);
        rc = rc ? rc : r;
    }
    for (int s = 0; s < ns && Zs; s++) {
        free(Zs[s]);
        free(zs[s]);
        free(vals[s]);
    }
    free(Zs);
    free(zs);
    free(vals);
    free(x);
    free(nrow);
    return rc;
}
