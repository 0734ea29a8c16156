/* cmd_compare.c — `dryfrac compare DIR_A DIR_B [--alpha-zmin CM] [--alpha-zmax CM]
 * [--min-nodes M]`: are two ensembles of finished runs statistically the same? Per
 * member it computes the break count and onset, the final broken springs per layer, the
 * crack depth, the exponent alpha of the counts vs depth, the cells of three
 * cross-sections and the breaks up to 90/100/120/150 h; per metric it prints both
 * ensembles' means and standard errors, their difference, the z score and a verdict, and
 * a chi^2 test of the whole layer profile (src/analysis/ensstats.c). A DIR is an ensemble
 * directory (ensemble.ini, one sweep value at most) or a directory whose subdirectories
 * are run directories. Reads only; writes the table to stdout.
 * Exit 0: no difference; 1: the ensembles differ; 2: bad input. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "analysis/ensstats.h"
#include "analysis/polygons.h"
#include "cli.h"
#include "core/tsv.h"
#include "core/outdir.h"
#include "sim/ensemble.h"

#define CMP_N_CELLS 3
#define CMP_N_CUTS 4
#define CMP_PATH 4096
/* scalar metrics: total, onset, depth, alpha, cells x3, breaks by t x4 */
#define CMP_N_SCALAR (4 + CMP_N_CELLS + CMP_N_CUTS)

typedef struct cmp_opts {
    double alpha_zmin, alpha_zmax; /* [cm] */
    int min_nodes;                 /* polygons: cells under this many nodes are debris */
    double cell_z[CMP_N_CELLS];    /* cross-sections [cm] */
    double cut_h[CMP_N_CUTS];      /* break counts up to these times [h] */
} cmp_opts;

typedef struct cmp_member {
    char dir[CMP_PATH];
    df_params p;
    double scalar[CMP_N_SCALAR]; /* NaN where undefined for this member */
    double *layer;               /* final broken_cum per layer Z = 0..N_z */
} cmp_member;

typedef struct cmp_ens {
    const char *dir;
    int n;
    cmp_member *m;
} cmp_ens;

static void ens_free(cmp_ens *s)
{
    for (int i = 0; i < s->n; i++)
        free(s->m[i].layer);
    free(s->m);
    s->m = NULL;
    s->n = 0;
}

static int path_join(char *buf, const char *dir, const char *name, df_error *e)
{
    return outdir_path(buf, CMP_PATH, dir, name, e);
}

static int need_file(const char *path, df_error *e)
{
    struct stat st;
    if (stat(path, &st) || !S_ISREG(st.st_mode))
        return df_error_set(e, DF_EINPUT, "compare: missing file '%s'", path);
    return DF_OK;
}

static int cmp_names(const void *x, const void *y)
{
    return strcmp(*(char *const *)x, *(char *const *)y);
}

/* Member directories of DIR: an ensemble's (ens_member) or DIR's subdirectories, sorted. */
static int list_members(cmp_ens *s, df_error *e)
{
    const char *dir = s->dir;
    struct stat st;
    if (stat(dir, &st) || !S_ISDIR(st.st_mode))
        return df_error_set(e, DF_EINPUT, "compare: '%s' is not a directory", dir);
    if (ens_is_ensemble_dir(dir)) {
        ens_spec *sp = malloc(sizeof *sp);
        if (!sp)
            return df_error_set(e, DF_EMEM, "out of memory");
        int rc = ens_read_spec(dir, sp, e);
        if (!rc && sp->sweep_key[0] && sp->n_sweep > 1)
            rc = df_error_set(e, DF_EINPUT,
                              "compare: '%s' sweeps %s over %d values; compare one value's members "
                              "(e.g. '%s/%s=%s')",
                              dir, sp->sweep_key, sp->n_sweep, dir, sp->sweep_key, sp->sweep_values[0]);
        int n = rc ? 0 : ens_n_members(sp);
        if (!rc && !(s->m = calloc((size_t)n, sizeof *s->m)))
            rc = df_error_set(e, DF_EMEM, "out of memory");
        for (int i = 0; i < n && !rc; i++) {
            df_params p;
            char sub[2048];
            if (!(rc = ens_member(sp, i, &p, sub, sizeof sub, e)) && !(rc = path_join(s->m[i].dir, dir, sub, e)))
                s->n++;
        }
        free(sp);
        return rc;
    }
    char probe[CMP_PATH];
    int rc = path_join(probe, dir, "cracks.tsv", e);
    if (rc)
        return rc;
    if (outdir_exists(probe))
        return df_error_set(e, DF_EINPUT, "compare: '%s' is a single run, not an ensemble (give a directory of runs)",
                            dir);
    DIR *d = opendir(dir);
    if (!d)
        return df_error_set(e, DF_EINPUT, "compare: cannot read directory '%s'", dir);
    char **names = NULL;
    int n = 0, cap = 0;
    struct dirent *de;
    while (!rc && (de = readdir(d))) {
        if (de->d_name[0] == '.')
            continue;
        char sub[CMP_PATH];
        if ((rc = path_join(sub, dir, de->d_name, e)))
            break;
        if (stat(sub, &st) || !S_ISDIR(st.st_mode))
            continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 16;
            char **t = realloc(names, (size_t)cap * sizeof *t);
            if (!t) {
                rc = df_error_set(e, DF_EMEM, "out of memory");
                break;
            }
            names = t;
        }
        if (!(names[n] = malloc(strlen(sub) + 1))) {
            rc = df_error_set(e, DF_EMEM, "out of memory");
            break;
        }
        strcpy(names[n++], sub);
    }
    closedir(d);
    if (!rc && !n)
        rc = df_error_set(e, DF_EINPUT, "compare: '%s' holds no run directories (and no %s)", dir, ENS_SPEC_FILE);
    if (!rc && !(s->m = calloc((size_t)n, sizeof *s->m)))
        rc = df_error_set(e, DF_EMEM, "out of memory");
    if (!rc) {
        qsort(names, (size_t)n, sizeof *names, cmp_names);
        for (int i = 0; i < n; i++)
            snprintf(s->m[i].dir, CMP_PATH, "%s", names[i]);
        s->n = n;
    }
    for (int i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return rc;
}

/* The final rows of depth_stats.tsv (largest t_h): broken_cum and z_cm of every layer. */
static int read_depth(const char *path, const df_params *p, double *cum, double *z, df_error *e)
{
    static const char *const COLS[] = {"t_h", "Z", "z_cm", "broken_cum"};
    int nl = p->lattice.N_z + 1, col[4], got = 0;
    tsv *t;
    int rc = tsv_open(path, "compare: ", &t, e);
    if (rc)
        return rc;
    double tmax = -INFINITY;
    for (int k = 0; k < nl; k++)
        cum[k] = z[k] = NAN;
    if ((rc = tsv_cols(t, COLS, 4, col, e)))
        goto out;
    while (!(rc = tsv_next(t, &got, e)) && got) {
        double th, zc, bc;
        long Z;
        if ((rc = tsv_num(t, col[0], &th, e)) || (rc = tsv_int(t, col[1], 0, nl - 1, &Z, e)) ||
            (rc = tsv_num(t, col[2], &zc, e)) || (rc = tsv_num(t, col[3], &bc, e)))
            break;
        if (bc < 0) {
            rc = tsv_fail(t, col[3], e, "expected broken_cum >= 0, got %g", bc);
            break;
        }
        double tol = 1e-9 * fmax(1.0, fabs(th));
        if (th > tmax + tol) {
            tmax = th;
            for (int j = 0; j < nl; j++)
                cum[j] = z[j] = NAN;
        } else if (th < tmax - tol)
            continue;
        if (!isnan(cum[Z])) {
            rc = tsv_fail(t, col[1], e, "layer Z = %ld twice at t_h = %g", Z, th);
            break;
        }
        cum[Z] = bc;
        z[Z] = zc;
    }
out:
    tsv_free(t);
    if (rc)
        return rc;
    if (isinf(tmax))
        return df_error_set(e, DF_EINPUT, "compare: '%s': no rows", path);
    if (tmax < p->time.t_end_h - 0.5 * p->time.dt_h)
        return df_error_set(e, DF_EINPUT, "compare: '%s': not a finished run (last rows at t_h = %g, t_end_h = %g)", path,
                            tmax, p->time.t_end_h);
    for (int k = 0; k < nl; k++)
        if (isnan(cum[k]))
            return df_error_set(e, DF_EINPUT, "compare: '%s': no row for layer Z = %d at the final t_h = %g", path, k,
                                tmax);
    return DF_OK;
}

/* t_h of every row of cracks.tsv. */
static int read_break_times(const char *path, double **t_out, size_t *n_out, df_error *e)
{
    static const char *const COLS[] = {"t_h"};
    tsv_table tab;
    int rc = tsv_table_read(path, COLS, 1, &tab, e);
    *t_out = rc ? NULL : tab.v;
    *n_out = rc ? 0 : tab.nrow;
    return rc;
}

static int same_lattice(const cmp_member *a, const cmp_member *b, df_error *e);

/* Load one member's files and compute its metrics; its lattice must be ref's (if not NULL). */
static int load_member(cmp_member *m, const cmp_member *ref, const cmp_opts *o, df_error *e)
{
    char pp[CMP_PATH], pc[CMP_PATH], pd[CMP_PATH];
    int rc;
    if ((rc = path_join(pp, m->dir, "params.ini", e)) || (rc = path_join(pc, m->dir, "cracks.tsv", e)) ||
        (rc = path_join(pd, m->dir, "depth_stats.tsv", e)) || (rc = need_file(pp, e)) || (rc = need_file(pc, e)) ||
        (rc = need_file(pd, e)))
        return rc;
    params_default(&m->p);
    if ((rc = params_load_file(&m->p, pp, e)) || (rc = params_validate(&m->p, e)) ||
        (ref && (rc = same_lattice(ref, m, e))))
        return rc;
    const lattice_params *L = &m->p.lattice;
    int nl = L->N_z + 1;
    double *z = malloc((size_t)nl * sizeof *z);
    if (!(m->layer = malloc((size_t)nl * sizeof *m->layer)) || !z) {
        free(z);
        return df_error_set(e, DF_EMEM, "out of memory");
    }
    if ((rc = read_depth(pd, &m->p, m->layer, z, e))) {
        free(z);
        return rc;
    }
    double *s = m->scalar;
    s[2] = ensstats_crack_depth(z, m->layer, nl, ENSSTATS_DEPTH_FRAC);
    int n_used;
    rc = ensstats_alpha(z, m->layer, nl, o->alpha_zmin, o->alpha_zmax, ens_fit_power, &s[3], &n_used, e);
    free(z);
    if (rc)
        return rc;
    poly_break *br = NULL;
    size_t n_br = 0;
    if ((rc = polygons_read_cracks(pc, m->p.time.t_end_h, &br, &n_br, e)))
        return rc;
    double a0 = L->L_z / L->N_z;
    for (int k = 0; k < CMP_N_CELLS && !rc; k++) {
        int Z = ensstats_nearest_layer(o->cell_z[k], a0, L->N_z);
        poly_plane_stats st;
        s[4 + k] = NAN;
        if (Z >= 0 && !(rc = polygons_plane(L->N_x, L->N_y, Z, 1, br, n_br, o->min_nodes, &st, e)))
            s[4 + k] = st.n_cells;
    }
    free(br);
    if (rc)
        return rc;
    double *t = NULL;
    size_t nt = 0;
    if ((rc = read_break_times(pc, &t, &nt, e)))
        return rc;
    ensstats_break_times(t, nt, o->cut_h, CMP_N_CUTS, &s[0], &s[1], &s[4 + CMP_N_CELLS]);
    free(t);
    return DF_OK;
}

static int same_lattice(const cmp_member *a, const cmp_member *b, df_error *e)
{
    const lattice_params *x = &a->p.lattice, *y = &b->p.lattice;
    const char *key = x->N_x != y->N_x ? "N_x" : x->N_y != y->N_y ? "N_y" : x->N_z != y->N_z ? "N_z" : NULL;
    if (key) {
        int vx = key[2] == 'x' ? x->N_x : key[2] == 'y' ? x->N_y : x->N_z;
        int vy = key[2] == 'x' ? y->N_x : key[2] == 'y' ? y->N_y : y->N_z;
        return df_error_set(e, DF_EINPUT, "compare: different lattices: lattice.%s = %d in '%s', %d in '%s'", key, vx,
                            a->dir, vy, b->dir);
    }
    if (fabs(x->L_z - y->L_z) > 1e-12 * fmax(fabs(x->L_z), fabs(y->L_z)))
        return df_error_set(e, DF_EINPUT, "compare: different lattices: lattice.L_z = %.10g in '%s', %.10g in '%s'",
                            x->L_z, a->dir, y->L_z, b->dir);
    return DF_OK;
}

/* Every member of s; all on ref's lattice (ref NULL: on the first member's). */
static int load_ensemble(cmp_ens *s, const cmp_member *ref, const cmp_opts *o, df_error *e)
{
    int rc = list_members(s, e);
    for (int i = 0; i < s->n && !rc; i++)
        rc = load_member(&s->m[i], ref ? ref : i ? &s->m[0] : NULL, o, e);
    return rc;
}

/* A number as text: "nan", "inf", "-inf" or %.*g. */
static const char *fmt(double v, int prec, char *buf, size_t n)
{
    if (isnan(v))
        snprintf(buf, n, "nan");
    else if (isinf(v))
        snprintf(buf, n, v > 0 ? "inf" : "-inf");
    else
        snprintf(buf, n, "%.*g", prec, v == 0 ? 0.0 : v); /* no "-0" */
    return buf;
}

static void print_row(const char *name, const ensstats_row *r)
{
    char b[6][40];
    printf("%s\t%d\t%s\t%s\t%d\t%s\t%s\t%s\t%s\t%s\n", name, r->n_a, fmt(r->mean_a, 8, b[0], 40),
           fmt(r->sem_a, 6, b[1], 40), r->n_b, fmt(r->mean_b, 8, b[2], 40), fmt(r->sem_b, 6, b[3], 40),
           fmt(r->diff, 8, b[4], 40), fmt(r->z, 4, b[5], 40), r->ok ? "ok" : "DIFF");
}

static int parse_opt(const char *flag, const char *s, double lo, double *out, df_error *e)
{
    char *end;
    double v = strtod(s, &end);
    if (!*s || *end || !(v >= lo) || !isfinite(v))
        return df_error_set(e, DF_EINPUT, "compare: %s '%s': must be a number >= %g", flag, s, lo);
    *out = v;
    return DF_OK;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: dryfrac compare DIR_A DIR_B [--alpha-zmin CM] [--alpha-zmax CM] [--min-nodes M]\n"
            "  compares two ensembles of finished runs; each DIR is an ensemble directory (ensemble.ini,\n"
            "  at most one sweep value) or a directory whose subdirectories are run directories.\n"
            "  Per member: total_breaks and onset_h (breaks with t_h > 0), crack_depth_cm (deepest layer\n"
            "  with >= 5 %% of the largest layer's final count), alpha (slope of log broken_cum vs log z_cm\n"
            "  over CM_min <= z <= CM_max, defaults 0.1 and 1.0), cells_z=0.1/0.3/0.6 (cells of the nearest\n"
            "  cross-section, as dryfrac polygons with min-nodes M, default 4), breaks_by_90h ... 150h, and\n"
            "  layer_Z=k (final broken_cum per layer). stdout: TSV 'metric n_A mean_A sem_A n_B mean_B sem_B\n"
            "  diff z verdict' (sem = std/sqrt(n), diff = B - A, z = diff/sqrt(sem_A^2 + sem_B^2), ok if\n"
            "  |z| <= 2; one run on a side: its sem is the other side's std, a warning says so, and two single\n"
            "  runs are refused); the last row, layer_chi2_dof=D, holds the layer profile's chi^2 in the diff column\n"
            "  and its p-value in the z column (ok if p >= 0.05). Summary line on stderr.\n"
            "  exit: 0 every scalar metric ok and p >= 0.05, 1 the ensembles differ, 2 bad input\n");
}

int cmd_compare(int argc, char **argv)
{
    df_error e;
    df_error_clear(&e);
    cmp_opts o = {.alpha_zmin = 0.1, .alpha_zmax = 1.0, .min_nodes = 4,
                  .cell_z = {0.1, 0.3, 0.6}, .cut_h = {90, 100, 120, 150}};
    const char *dirs[2] = {NULL, NULL};
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        }
        if (!strcmp(a, "--alpha-zmin") || !strcmp(a, "--alpha-zmax") || !strcmp(a, "--min-nodes")) {
            if (i + 1 >= argc) {
                df_error_set(&e, DF_EINPUT, "compare: missing value after %s", a);
                return cli_report(&e);
            }
            double v = 0;
            if (parse_opt(a, argv[++i], 0, &v, &e))
                return cli_report(&e);
            if (a[2] == 'm') {
                if (v != floor(v) || v > 1e9) {
                    df_error_set(&e, DF_EINPUT, "compare: --min-nodes '%s': must be an integer >= 0", argv[i]);
                    return cli_report(&e);
                }
                o.min_nodes = (int)v;
            } else if (!strcmp(a, "--alpha-zmin"))
                o.alpha_zmin = v;
            else
                o.alpha_zmax = v;
        } else if (a[0] == '-') {
            df_error_set(&e, DF_EINPUT, "compare: unknown option '%s' (see dryfrac compare --help)", a);
            return cli_report(&e);
        } else if (!dirs[0])
            dirs[0] = a;
        else if (!dirs[1])
            dirs[1] = a;
        else {
            df_error_set(&e, DF_EINPUT, "compare: unexpected argument '%s' (see dryfrac compare --help)", a);
            return cli_report(&e);
        }
    }
    if (!dirs[1]) {
        df_error_set(&e, DF_EINPUT, "compare: needs two directories DIR_A DIR_B (see dryfrac compare --help)");
        return cli_report(&e);
    }
    if (!(o.alpha_zmax > o.alpha_zmin)) {
        df_error_set(&e, DF_EINPUT, "compare: --alpha-zmax %g must exceed --alpha-zmin %g", o.alpha_zmax, o.alpha_zmin);
        return cli_report(&e);
    }

    cmp_ens A = {.dir = dirs[0]}, B = {.dir = dirs[1]};
    double *va = NULL, *vb = NULL;
    ensstats_row *layers = NULL;
    int rc, status = 0;
    if ((rc = load_ensemble(&A, NULL, &o, &e)) || (rc = load_ensemble(&B, &A.m[0], &o, &e)))
        goto out;
    if (A.n < 2 && B.n < 2) {
        rc = df_error_set(&e, DF_EINPUT, "compare: '%s' and '%s' hold one run each: at least one side needs two "
                          "or more, for a spread to compare against", A.dir, B.dir);
        goto out;
    }
    if (A.n < 2 || B.n < 2)
        fprintf(stderr, "compare: warning: '%s' holds one run; its standard error is the other ensemble's "
                "sample standard deviation (equal spreads assumed)\n", A.n < 2 ? A.dir : B.dir);
    const df_params *pa = &A.m[0].p, *pb = &B.m[0].p;
    int nl = pa->lattice.N_z + 1;
    double a0 = pa->lattice.L_z / pa->lattice.N_z;
    va = malloc((size_t)A.n * sizeof *va);
    vb = malloc((size_t)B.n * sizeof *vb);
    layers = malloc((size_t)nl * sizeof *layers);
    if (!va || !vb || !layers) {
        rc = df_error_set(&e, DF_EMEM, "out of memory");
        goto out;
    }
    if (pa->time.t_end_h != pb->time.t_end_h)
        fprintf(stderr, "compare: warning: time.t_end_h = %g in '%s', %g in '%s'\n", pa->time.t_end_h, A.m[0].dir,
                pb->time.t_end_h, B.m[0].dir);
    fprintf(stderr, "compare: A = %s (%d member%s), B = %s (%d member%s); cross-sections z = %g, %g, %g cm are layers",
            A.dir, A.n, A.n == 1 ? "" : "s", B.dir, B.n, B.n == 1 ? "" : "s", o.cell_z[0], o.cell_z[1], o.cell_z[2]);
    int below = 0;
    for (int k = 0; k < CMP_N_CELLS; k++) {
        int Z = ensstats_nearest_layer(o.cell_z[k], a0, pa->lattice.N_z);
        below |= Z < 0;
        fprintf(stderr, "%s%d", k ? ", " : " Z = ", Z);
    }
    fprintf(stderr, " (a0 = %g cm%s)\n", a0, below ? "; -1: below the sample, cells undefined" : "");

    printf("metric\tn_A\tmean_A\tsem_A\tn_B\tmean_B\tsem_B\tdiff\tz\tverdict\n");
    const char *const first[4] = {"total_breaks", "onset_h", "crack_depth_cm", "alpha"};
    int n_ok = 0;
    for (int k = 0; k < CMP_N_SCALAR; k++) {
        char name[64];
        if (k < 4)
            snprintf(name, sizeof name, "%s", first[k]);
        else if (k < 4 + CMP_N_CELLS)
            snprintf(name, sizeof name, "cells_z=%g", o.cell_z[k - 4]);
        else
            snprintf(name, sizeof name, "breaks_by_%gh", o.cut_h[k - 4 - CMP_N_CELLS]);
        for (int i = 0; i < A.n; i++)
            va[i] = A.m[i].scalar[k];
        for (int i = 0; i < B.n; i++)
            vb[i] = B.m[i].scalar[k];
        ensstats_row r;
        ensstats_compare(va, A.n, vb, B.n, &r);
        print_row(name, &r);
        n_ok += r.ok;
    }
    for (int Z = 0; Z < nl; Z++) {
        char name[64];
        for (int i = 0; i < A.n; i++)
            va[i] = A.m[i].layer[Z];
        for (int i = 0; i < B.n; i++)
            vb[i] = B.m[i].layer[Z];
        ensstats_compare(va, A.n, vb, B.n, &layers[Z]);
        snprintf(name, sizeof name, "layer_Z=%d", Z);
        print_row(name, &layers[Z]);
    }
    double chi2, p;
    int dof;
    ensstats_profile_chi2(layers, nl, &chi2, &dof);
    if ((rc = ensstats_chi2_p(chi2, dof, &p, &e)))
        goto out;
    char b[2][40];
    printf("layer_chi2_dof=%d\t%d\t-\t-\t%d\t-\t-\t%s\t%s\t%s\n", dof, A.n, B.n, fmt(chi2, 6, b[0], 40),
           fmt(p, 4, b[1], 40), p >= ENSSTATS_P_LIMIT ? "ok" : "DIFF");
    if (fflush(stdout) || ferror(stdout)) {
        rc = df_error_set(&e, DF_EIO, "compare: write error on stdout");
        goto out;
    }
    fprintf(stderr, "compare: %d of %d scalar metrics within 2 combined standard errors; layer profile chi2 = %s / dof %d, "
                    "p = %s\n", n_ok, CMP_N_SCALAR, fmt(chi2, 6, b[0], 40), dof, fmt(p, 4, b[1], 40));
    status = n_ok == CMP_N_SCALAR && p >= ENSSTATS_P_LIMIT ? 0 : 1;
out:
    free(va);
    free(vb);
    free(layers);
    ens_free(&A);
    ens_free(&B);
    return rc ? cli_report(&e) : status;
}
