/* fig_cracks.c — the paper's crack figures (Figs. typical, force, crack_t,
 * crack_water, crack_p, crack_d) as PNG via gnuplot from a run directory:
 * cracks.tsv, depth_stats.tsv, front.tsv and the springs_<t>/nodes_<t> snapshots.
 * crack_d fits the power law l(z) ~ z^alpha (least squares in log-log). */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "analysis/ensstats.h"
#include "core/params.h"
#include "figures.h"
#include "core/outdir.h"
#include "core/tsv.h"

static const char *FIGC_TERM = "set encoding utf8\nset grid\n";


/* --- the run's tables, through the one TSV reader (core/tsv.c) ------------ */

static const char *const FIGC_DEPTH[] = {"t_h", "Z", "z_cm", "broken_cum", "broken_interval", "energy", "dtheta_dz",
                                         "theta_L"};
static const char *const FIGC_SPRINGS[] = {"X", "Y", "Z", "dX", "dY", "dZ", "force_over_Fc", "broken"};
static const char *const FIGC_NODES[] = {"X", "Y", "Z", "x", "y", "z", "energy"};
static const char *const FIGC_CRACKS[] = {"t_h", "step", "X", "Y", "Z", "dX", "dY", "dZ", "force_over_Fc"};
static const char *const FIGC_FRONT[] = {"t_h", "z_front_cm", "broken_total", "energy", "max_residual"};
#define FIGC_N(cols) ((int)(sizeof cols / sizeof cols[0]))
/* their integer columns (bit i: column i): layer, lattice indices, steps, flags */
#define FIGC_DEPTH_INT 0x2UL
#define FIGC_SPRINGS_INT 0xBFUL
#define FIGC_NODES_INT 0x7UL
#define FIGC_CRACKS_INT 0xFEUL

/* The named columns of dir/name (those of the bits of ints: integers, cast to int
 * below): 1 read, 0 no such file (that figure is skipped), -1 error (a damaged file
 * would give silently wrong figures: DF_EINPUT). */
static int figc_read(const char *dir, const char *name, const char *const *cols, int ncol, unsigned long ints,
                     tsv_table *t, df_error *e)
{
    char path[4096];
    memset(t, 0, sizeof *t);
    if (outdir_path(path, sizeof path, dir, name, e))
        return -1;
    if (!outdir_exists(path))
        return 0;
    df_error sub;
    df_error_clear(&sub);
    if (tsv_table_read_ints(path, cols, ncol, ints, t, &sub))
        return df_error_set(e, sub.code, "figures: %s", sub.msg), -1;
    return 1;
}

#define TV(t, r, c) ((t)->v[(size_t)(r) * (size_t)(t)->ncol + (size_t)(c)])

static FILE *figc_open(const char *fig_dir, const char *name, df_error *e)
{
    return outdir_open(fig_dir, name, "w", e);
}

/* Lattice geometry from params.ini (defaults when absent). */
static int figc_params(const char *dir, df_params *p, df_error *e)
{
    char path[4096];
    params_default(p);
    if (outdir_path(path, sizeof path, dir, "params.ini", e))
        return -1;
    if (outdir_exists(path) && params_load_file(p, path, e))
        return -1;
    return 0;
}

/* depth_stats.tsv as [time][layer] */
typedef struct figc_depth {
    int nt, nz;
    double *t;           /* nt */
    tsv_table tab;      /* rows: t Z z_cm cum inter energy dth theta */
} figc_depth;

static int figc_read_depth(const char *dir, figc_depth *d, df_error *e)
{
    memset(d, 0, sizeof *d);
    int rc = figc_read(dir, "depth_stats.tsv", FIGC_DEPTH, FIGC_N(FIGC_DEPTH), FIGC_DEPTH_INT, &d->tab, e);
    if (rc <= 0)
        return rc;
    int nz = 0;
    while ((size_t)nz < d->tab.nrow && TV(&d->tab, nz, 0) == TV(&d->tab, 0, 0))
        nz++;
    if (nz == 0 || d->tab.nrow % (size_t)nz)
        return 0;
    d->nz = nz;
    d->nt = (int)(d->tab.nrow / (size_t)nz);
    d->t = malloc((size_t)d->nt * sizeof(double));
    if (!d->t)
        return df_error_set(e, DF_EMEM, "figures: out of memory"), -1;
    for (int i = 0; i < d->nt; i++)
        d->t[i] = TV(&d->tab, (size_t)i * nz, 0);
    return 1;
}

static int figc_nearest_time(const figc_depth *d, double t)
{
    int best = 0;
    for (int i = 1; i < d->nt; i++)
        if (fabs(d->t[i] - t) < fabs(d->t[best] - t))
            best = i;
    return best;
}

/* --- crack_t: cumulative broken per cross-section vs z at several times ---- */
static int fig_crack_t(const char *dir, const char *fd, const figc_depth *d, const df_params *p, int *made,
                       df_error *e)
{
    FILE *f = figc_open(fd, "crack_t.dat", e);
    if (!f)
        return -1;
    double tend = d->t[d->nt - 1];
    int shown[16], ns = 0;
    for (int k = 1; k <= 10; k++) {
        int i = figc_nearest_time(d, tend * k / 10.0);
        if (ns && shown[ns - 1] == i)
            continue;
        shown[ns++] = i;
    }
    for (int k = 0; k < ns; k++) {
        fprintf(f, "# t = %g h\n", d->t[shown[k]]);
        for (int Z = 0; Z < d->nz; Z++)
            fprintf(f, "%g\t%g\n", TV(&d->tab, (size_t)shown[k] * d->nz + Z, 2),
                    TV(&d->tab, (size_t)shown[k] * d->nz + Z, 3));
        fprintf(f, "\n\n");
    }
    if (outdir_close(f, "crack_t.dat", e))
        return -1;
    if (!(f = figc_open(fd, "crack_t.gp", e)))
        return -1;
    fprintf(f, "set terminal pngcairo enhanced size 900,650 font 'DejaVu Sans,12'\n%s", FIGC_TERM);
    fprintf(f, "set output 'crack_t.png'\nset xlabel 'z [cm]'\nset ylabel 'cumulative broken springs per cross-section'\n");
    char esc[1024];
    fprintf(f, "set title 'Fig. crack\\_t: %s (%dx%dx%d)'\nset xrange [0:%g]\nset key top right\n", fig_title_esc(dir, esc, sizeof esc), p->lattice.N_x,
            p->lattice.N_y, p->lattice.N_z, p->lattice.L_z);
    fprintf(f, "plot ");
    for (int k = 0; k < ns; k++)
        fprintf(f, "%s'crack_t.dat' index %d using 1:2 with linespoints pt 7 ps 0.5 title 't = %g h'", k ? ", \\\n  " : "",
                k, d->t[shown[k]]);
    fprintf(f, "\n");
    if (outdir_close(f, "crack_t.gp", e) || fig_run_gnuplot(fd, "crack_t", e))
        return -1;
    (*made)++;
    return 0;
}

/* --- crack_water: space-time maps with the front line ---------------------- */
static int fig_crack_water(const char *fd, const char *dir, const figc_depth *d, const df_params *p, int *made,
                           df_error *e)
{
    FILE *f = figc_open(fd, "crack_water.dat", e);
    if (!f)
        return -1;
    double emax = 0;
    for (size_t r = 0; r < d->tab.nrow; r++)
        emax = fmax(emax, TV(&d->tab, r, 5));
    if (emax <= 0)
        emax = 1;
    for (int i = 0; i < d->nt; i++) {
        for (int Z = 0; Z < d->nz; Z++) {
            size_t r = (size_t)i * d->nz + Z;
            fprintf(f, "%g\t%g\t%g\t%g\t%g\n", d->t[i], TV(&d->tab, r, 2), TV(&d->tab, r, 6), TV(&d->tab, r, 5) / emax,
                    TV(&d->tab, r, 4));
        }
        fprintf(f, "\n");
    }
    if (outdir_close(f, "crack_water.dat", e))
        return -1;
    char fpath[4096];
    if (outdir_path(fpath, sizeof fpath, dir, "front.tsv", e))
        return -1;
    int have_front = outdir_exists(fpath);
    if (have_front) { /* gnuplot reads it; a damaged front.tsv would draw a wrong front */
        tsv_table fr;
        if (figc_read(dir, "front.tsv", FIGC_FRONT, FIGC_N(FIGC_FRONT), 0, &fr, e) < 0)
            return -1;
        tsv_table_free(&fr);
    }
    if (!(f = figc_open(fd, "crack_water.gp", e)))
        return -1;
    fprintf(f, "set terminal pngcairo enhanced size 900,1200 font 'DejaVu Sans,11'\n%s", FIGC_TERM);
    char esc[1024];
    fprintf(f, "set output 'crack_water.png'\nset multiplot layout 3,1 title 'Fig. crack\\_water: %s'\n", fig_title_esc(dir, esc, sizeof esc));
    fprintf(f, "set xlabel 't [h]'\nset ylabel 'z [cm]'\nset yrange [%g:0] reverse\nset xrange [0:%g]\n", p->lattice.L_z,
            d->t[d->nt - 1]);
    fprintf(f, "set yrange [%g:0]\nset palette gray negative\nunset grid\n", p->lattice.L_z);
    const char *front = have_front ? ", '../front.tsv' using 1:2 every ::1 with lines lw 2 lc rgb 'red' title 'J_V = J_L'" : "";
    fprintf(f, "set title '(a) d{/Symbol q}_L/dz [cm^{-1}]'\nplot 'crack_water.dat' using 1:2:3 with image notitle%s\n",
            front);
    fprintf(f, "set title '(b) elastic energy per layer / max'\nplot 'crack_water.dat' using 1:2:4 with image notitle%s\n",
            front);
    fprintf(f, "set title '(c) broken springs per layer and output interval'\nset cbrange [0:*]\n"
               "plot 'crack_water.dat' using 1:2:5 with image notitle%s\nunset multiplot\n",
            front);
    if (outdir_close(f, "crack_water.gp", e) || fig_run_gnuplot(fd, "crack_water", e))
        return -1;
    (*made)++;
    return 0;
}

/* --- crack_d: final cumulative count vs z, log-log, power-law fit ---------- */

/* Least squares log l = a + alpha log z over z in [z_peak, deepest z with l >=
 * ENSSTATS_FIT_FRAC * l_peak] (ensstats_peak_range, the ensemble's rule too); returns the
 * number of points used. */
static int figc_fit(const figc_depth *d, double *alpha, double *dalpha, double *z0, double *z1, double *amp)
{
    /* the final profile; nz = N_z + 1 <= 1001 (params.c caps N_z at 1000) */
    double cum[1024];
    const int i = d->nt - 1, nz = d->nz < 1024 ? d->nz : 1024;
    for (int Z = 0; Z < nz; Z++)
        cum[Z] = TV(&d->tab, (size_t)i * d->nz + Z, 3);
    int Zp = 1, Ze = nz - 1; /* no break below the surface: the whole depth, nothing to fit */
    ensstats_peak_range(cum, nz, ENSSTATS_FIT_FRAC, &Zp, &Ze);
    int n = 0;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int Z = Zp; Z <= Ze; Z++) {
        double l = TV(&d->tab, (size_t)i * d->nz + Z, 3), z = TV(&d->tab, (size_t)i * d->nz + Z, 2);
        if (l <= 0 || z <= 0)
            continue;
        double x = log(z), y = log(l);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        n++;
    }
    *z0 = TV(&d->tab, (size_t)i * d->nz + Zp, 2);
    *z1 = TV(&d->tab, (size_t)i * d->nz + Ze, 2);
    if (n < 3) {
        *alpha = NAN;
        *dalpha = NAN;
        *amp = NAN;
        return n;
    }
    double den = n * sxx - sx * sx;
    double b = (n * sxy - sx * sy) / den, a = (sy - b * sx) / n, ss = 0;
    for (int Z = Zp; Z <= Ze; Z++) {
        double l = TV(&d->tab, (size_t)i * d->nz + Z, 3), z = TV(&d->tab, (size_t)i * d->nz + Z, 2);
        if (l <= 0 || z <= 0)
            continue;
        double r = log(l) - a - b * log(z);
        ss += r * r;
    }
    *alpha = b;
    *dalpha = sqrt(ss / (n - 2) * n / den);
    *amp = exp(a);
    return n;
}

typedef struct figc_member {
    char subdir[256];
    char label[520];
} figc_member;

static int fig_crack_d(const char *dir, const char *fd, int *made, df_error *e)
{
    figc_member mem[FIG_MAX_SWEEP];
    fig_sweep_row sw[FIG_MAX_SWEEP];
    int nm = 0;
    if (fig_read_sweep(dir, sw, FIG_MAX_SWEEP, &nm, e))
        return -1;
    for (int i = 0; i < nm; i++) {
        snprintf(mem[i].subdir, sizeof mem[i].subdir, "%s", sw[i].subdir);
        snprintf(mem[i].label, sizeof mem[i].label, "%s = %s", sw[i].key, sw[i].value);
    }
    if (!nm) {
        strcpy(mem[0].subdir, ".");
        mem[0].label[0] = '\0';
        nm = 1;
    }
    FILE *f = figc_open(fd, "crack_d.dat", e), *fit = figc_open(fd, "crack_d_fit.tsv", e);
    if (!f || !fit) {
        if (f)
            fclose(f);
        if (fit)
            fclose(fit);
        return -1;
    }
    fprintf(fit, "member\tt_h\talpha\talpha_stderr\tz_from_cm\tz_to_cm\tpoints\tamplitude\n");
    char plots[16384];
    size_t pl = 0;
    int used = 0;
    for (int m = 0; m < nm; m++) {
        char sub[4096];
        if (outdir_path(sub, sizeof sub, dir, mem[m].subdir, e))
            break;
        figc_depth d;
        int rc = figc_read_depth(sub, &d, e);
        if (rc < 0) {
            fclose(f);
            fclose(fit);
            return -1;
        }
        if (rc == 0 || d.nt == 0) {
            free(d.tab.v);
            free(d.t);
            continue;
        }
        int i = d.nt - 1;
        fprintf(f, "# %s t = %g h\n", mem[m].subdir, d.t[i]);
        for (int Z = 1; Z < d.nz; Z++)
            if (TV(&d.tab, (size_t)i * d.nz + Z, 3) > 0)
                fprintf(f, "%g\t%g\n", TV(&d.tab, (size_t)i * d.nz + Z, 2), TV(&d.tab, (size_t)i * d.nz + Z, 3));
        fprintf(f, "\n\n");
        double al, dal, z0, z1, amp;
        int np = figc_fit(&d, &al, &dal, &z0, &z1, &amp);
        fprintf(fit, "%s\t%g\t%.4f\t%.4f\t%g\t%g\t%d\t%.6g\n", mem[m].subdir, d.t[i], al, dal, z0, z1, np, amp);
        char lab[700];
        snprintf(lab, sizeof lab, "%s%s{/Symbol a} = %.2f ± %.2f", mem[m].label, mem[m].label[0] ? ": " : "", al, dal);
        int w = snprintf(plots + pl, sizeof plots - pl, "%s'crack_d.dat' index %d using 1:2 with points pt 7 ps 0.7 lc %d title '%s'",
                         used ? ", \\\n  " : "", used, used + 1, lab);
        if (w > 0 && (size_t)w < sizeof plots - pl)
            pl += (size_t)w;
        if (np >= 3) {
            w = snprintf(plots + pl, sizeof plots - pl,
                         ", (x >= %g && x <= %g) ? %g * x**(%g) : 1/0 with lines lw 2 lc %d notitle", z0, z1, amp, al,
                         used + 1);
            if (w > 0 && (size_t)w < sizeof plots - pl)
                pl += (size_t)w;
        }
        used++;
        free(d.tab.v);
        free(d.t);
    }
    if (outdir_close(f, "crack_d.dat", e) || outdir_close(fit, "crack_d_fit.tsv", e))
        return -1;
    if (!used)
        return 0;
    if (!(f = figc_open(fd, "crack_d.gp", e)))
        return -1;
    fprintf(f, "set terminal pngcairo enhanced size 900,650 font 'DejaVu Sans,12'\n%s", FIGC_TERM);
    fprintf(f, "set output 'crack_d.png'\nset logscale xy\nset xlabel 'z [cm]'\n"
               "set ylabel 'cumulative broken springs per cross-section'\n"
               /* the key below the plot: inside, its sample point read as a data point */
               "set key outside right top box\n"
               "set title 'Fig. crack\\_d: final state, power law fitted from the peak to 10%% of it'\nset samples 400\n");
    fprintf(f, "plot %s\n", plots);
    if (outdir_close(f, "crack_d.gp", e) || fig_run_gnuplot(fd, "crack_d", e))
        return -1;
    (*made)++;
    return 0;
}

/* crack face element of a broken in-plane spring (dual segment through its midpoint) */
static void figc_dual(int X, int Y, int dX, int dY, double *x0, double *y0, double *x1, double *y1)
{
    double mx = X + 0.5 * dX, my = Y + 0.5 * dY;
    double px = -dY, py = dX; /* perpendicular */
    double h = (dX && dY) ? 0.25 : 0.5;
    *x0 = mx - h * px;
    *y0 = my - h * py;
    *x1 = mx + h * px;
    *y1 = my + h * py;
}

/* --- crack_p: cross-sections at fixed depths, final state ----------------- */
static int fig_crack_p(const char *dir, const char *fd, const df_params *p, const tsv_table *cr, int *made, df_error *e)
{
    static const double ZS[8] = {0, 0.15, 0.3, 0.45, 0.6, 0.9, 1.2, 1.5};
    double dz = p->lattice.L_z / p->lattice.N_z, ax = p->lattice.L_x / p->lattice.N_x, ay = p->lattice.L_y / p->lattice.N_y;
    FILE *f = figc_open(fd, "crack_p.dat", e);
    if (!f)
        return -1;
    int Zs[8], n = 0;
    double tmax = 0;
    for (size_t r = 0; r < cr->nrow; r++)
        tmax = fmax(tmax, TV(cr, r, 0));
    for (int k = 0; k < 8; k++) {
        int Z = (int)floor(ZS[k] / dz + 0.5);
        if (Z > p->lattice.N_z)
            break;
        Zs[n] = Z;
        fprintf(f, "# z = %g cm (Z = %d)\n", Z * dz, Z);
        int cnt = 0;
        for (size_t r = 0; r < cr->nrow; r++) {
            if ((int)TV(cr, r, 4) != Z || (int)TV(cr, r, 7) != 0)
                continue;
            double x0, y0, x1, y1;
            figc_dual((int)TV(cr, r, 2), (int)TV(cr, r, 3), (int)TV(cr, r, 5), (int)TV(cr, r, 6), &x0, &y0, &x1, &y1);
            fprintf(f, "%g\t%g\t%g\t%g\n", x0 * ax, y0 * ay, (x1 - x0) * ax, (y1 - y0) * ay);
            cnt++;
        }
        if (!cnt)
            fprintf(f, "-1\t-1\t0\t0\n");
        fprintf(f, "\n\n");
        n++;
    }
    if (outdir_close(f, "crack_p.dat", e))
        return -1;
    if (!(f = figc_open(fd, "crack_p.gp", e)))
        return -1;
    char esc[1024];
    fprintf(f, "set terminal pngcairo enhanced size 900,1700 font 'DejaVu Sans,10'\n%s", FIGC_TERM);
    fprintf(f, "set output 'crack_p.png'\nunset grid\nset size ratio -1\n"
               "set multiplot layout 4,2 title 'Fig. crack\\_p: %s, broken in-plane springs (crack traces) up to t = %g h'\n",
            fig_title_esc(dir, esc, sizeof esc), tmax);
    fprintf(f, "set xrange [0:%g]\nset yrange [0:%g]\nset xlabel 'x [cm]'\nset ylabel 'y [cm]'\n", p->lattice.L_x,
            p->lattice.L_y);
    for (int k = 0; k < n; k++)
        fprintf(f, "set title '(%c) z = %.2f cm'\nplot 'crack_p.dat' index %d using 1:2:3:4 with vectors nohead lw 1.5 lc rgb 'black' notitle\n",
                'a' + k, Zs[k] * dz, k);
    fprintf(f, "unset multiplot\n");
    if (outdir_close(f, "crack_p.gp", e) || fig_run_gnuplot(fd, "crack_p", e))
        return -1;
    (*made)++;
    return 0;
}

/* nearest springs_<t>.tsv snapshot time to want; -1 if none */
static double figc_snapshot_time(const char *dir, double want)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    struct dirent *ent;
    double best = -1;
    while ((ent = readdir(d))) {
        const char *nm = ent->d_name;
        size_t len = strlen(nm);
        if (strncmp(nm, "springs_", 8) || len < 13 || strcmp(nm + len - 4, ".tsv"))
            continue;
        char num[64];
        if (len - 12 >= sizeof num)
            continue;
        memcpy(num, nm + 8, len - 12);
        num[len - 12] = '\0';
        char *end;
        double t = strtod(num, &end);
        if (*end || end == num)
            continue;
        if (best < 0 || fabs(t - want) < fabs(best - want))
            best = t;
    }
    closedir(d);
    return best;
}

static int figc_copy_springs(const tsv_table *sp, FILE *f, double thr, int ylo, int yhi, int mode, double a[3])
{
    /* mode 0: tension >= thr (3D); 1: compression; 2: broken; y filter if ylo <= yhi */
    int n = 0;
    for (size_t r = 0; r < sp->nrow; r++) {
        int X = (int)TV(sp, r, 0), Y = (int)TV(sp, r, 1), Z = (int)TV(sp, r, 2);
        int dX = (int)TV(sp, r, 3), dY = (int)TV(sp, r, 4), dZ = (int)TV(sp, r, 5);
        double fo = TV(sp, r, 6);
        int br = (int)TV(sp, r, 7);
        if (ylo <= yhi && (Y < ylo || Y > yhi || Y + dY < ylo || Y + dY > yhi))
            continue;
        if ((mode == 0 && (br || fo < thr)) || (mode == 1 && (br || fo > -thr)) || (mode == 2 && !br))
            continue;
        fprintf(f, "%g\t%g\t%g\t%g\t%g\t%g\n", X * a[0], Y * a[1], Z * a[2], dX * a[0], dY * a[1], dZ * a[2]);
        n++;
    }
    if (!n)
        fprintf(f, "-1\t-1\t-1\t0\t0\t0\n");
    fprintf(f, "\n\n");
    return n;
}

/* --- typical: theta_L, springs over 0.4 F_c at ~100 h, broken in 90-100 h -- */
static int fig_typical(const char *dir, const char *fd, const df_params *p, const figc_depth *d, const tsv_table *cr,
                       int *made, df_error *e)
{
    double ts = figc_snapshot_time(dir, 100.0);
    if (ts < 0)
        return 0;
    char name[64];
    snprintf(name, sizeof name, "springs_%g.tsv", ts);
    tsv_table sp;
    int rc = figc_read(dir, name, FIGC_SPRINGS, FIGC_N(FIGC_SPRINGS), FIGC_SPRINGS_INT, &sp, e);
    if (rc <= 0)
        return rc;
    double a[3] = {p->lattice.L_x / p->lattice.N_x, p->lattice.L_y / p->lattice.N_y, p->lattice.L_z / p->lattice.N_z};
    FILE *f = figc_open(fd, "typical.dat", e);
    if (!f) {
        free(sp.v);
        return -1;
    }
    int nt = figc_copy_springs(&sp, f, 0.4, 1, 0, 0, a);
    int nc = figc_copy_springs(&sp, f, 0.4, 1, 0, 1, a);
    free(sp.v);
    /* index 2: broken in [ts-10, ts] h */
    double t0 = ts - 10, t1 = ts;
    int nb = 0;
    for (size_t r = 0; r < cr->nrow; r++) {
        double t = TV(cr, r, 0);
        if (t <= t0 || t > t1)
            continue;
        fprintf(f, "%g\t%g\t%g\t%g\t%g\t%g\n", TV(cr, r, 2) * a[0], TV(cr, r, 3) * a[1], TV(cr, r, 4) * a[2],
                TV(cr, r, 5) * a[0], TV(cr, r, 6) * a[1], TV(cr, r, 7) * a[2]);
        nb++;
    }
    if (!nb)
        fprintf(f, "-1\t-1\t-1\t0\t0\t0\n");
    fprintf(f, "\n\n");
    /* index 3: theta_L on the three visible faces (y = 0, x = L_x, z = 0) */
    int it = figc_nearest_time(d, ts);
    for (int face = 0; face < 3; face++) {
        for (int i = 0; i <= (face == 2 ? p->lattice.N_x : p->lattice.N_x); i++) {
            for (int j = 0; j <= (face == 2 ? p->lattice.N_y : p->lattice.N_z); j++) {
                double x, y, z;
                int Z;
                if (face == 0) { x = i * a[0]; y = 0; Z = j; }
                else if (face == 1) { x = p->lattice.L_x; y = i * a[1]; Z = j; }
                else { x = i * a[0]; y = j * a[1]; Z = 0; }
                if (face == 1 && i > p->lattice.N_y)
                    continue;
                z = Z * a[2];
                fprintf(f, "%g\t%g\t%g\t%g\n", x, y, z, TV(&d->tab, (size_t)it * d->nz + Z, 7));
            }
            fprintf(f, "\n");
        }
        fprintf(f, "\n");
    }
    if (outdir_close(f, "typical.dat", e))
        return -1;
    if (!(f = figc_open(fd, "typical.gp", e)))
        return -1;
    fprintf(f, "set terminal pngcairo enhanced size 1500,560 font 'DejaVu Sans,10'\n%s", FIGC_TERM);
    char esc[1024];
    fprintf(f, "set output 'typical.png'\nset multiplot layout 1,3 title 'Fig. typical: %s (snapshot t = %g h)'\n", fig_title_esc(dir, esc, sizeof esc), ts);
    fprintf(f, "set xrange [0:%g]\nset yrange [0:%g]\nset zrange [%g:0]\nset view 60,30\nset ticslevel 0\n"
               "set xlabel 'x [cm]'\nset ylabel 'y [cm]'\nset zlabel 'z [cm]' rotate\nset xyplane at %g\n",
            p->lattice.L_x, p->lattice.L_y, p->lattice.L_z, p->lattice.L_z);
    fprintf(f, "set title '(a) {/Symbol q}_L at t = %g h'\nset palette rgbformulae 33,13,10\nset cblabel '{/Symbol q}_L'\n"
               "splot 'typical.dat' index 3:5 using 1:2:3:4 with pm3d notitle\nunset colorbox\n",
            d->t[it]);
    fprintf(f, "set title '(b) springs with |force| > 0.4 F_c (%d tensile, %d compressive)'\n"
               "splot 'typical.dat' index 0 using 1:2:3:4:5:6 with vectors nohead lc rgb 'red' title 'tension', \\\n"
               "  'typical.dat' index 1 using 1:2:3:4:5:6 with vectors nohead lc rgb 'blue' title 'compression'\n",
            nt, nc);
    fprintf(f, "set title '(c) springs broken in %g < t < %g h (%d)'\n"
               "splot 'typical.dat' index 2 using 1:2:3:4:5:6 with vectors nohead lc rgb 'black' notitle\nunset multiplot\n",
            t0, t1, nb);
    if (outdir_close(f, "typical.gp", e) || fig_run_gnuplot(fd, "typical", e))
        return -1;
    (*made)++;
    return 0;
}

/* --- force: vertical section 0.4 L_y < y < 0.5 L_y at ~120 h --------------- */
static int fig_force(const char *dir, const char *fd, const df_params *p, const figc_depth *d, int *made, df_error *e)
{
    double ts = figc_snapshot_time(dir, 120.0);
    if (ts < 0)
        return 0;
    char name[64];
    snprintf(name, sizeof name, "springs_%g.tsv", ts);
    tsv_table sp, nd;
    int rc = figc_read(dir, name, FIGC_SPRINGS, FIGC_N(FIGC_SPRINGS), FIGC_SPRINGS_INT, &sp, e);
    if (rc <= 0)
        return rc;
    snprintf(name, sizeof name, "nodes_%g.tsv", ts);
    if ((rc = figc_read(dir, name, FIGC_NODES, FIGC_N(FIGC_NODES), FIGC_NODES_INT, &nd, e)) <= 0) {
        free(sp.v);
        return rc;
    }
    int Nx = p->lattice.N_x, Nz = p->lattice.N_z;
    int ylo = (int)ceil(0.4 * p->lattice.N_y - 1e-9), yhi = (int)floor(0.5 * p->lattice.N_y + 1e-9);
    if (yhi < ylo)
        yhi = ylo;
    double a[3] = {p->lattice.L_x / p->lattice.N_x, p->lattice.L_y / p->lattice.N_y, p->lattice.L_z / Nz};
    FILE *f = figc_open(fd, "force.dat", e);
    if (!f) {
        free(sp.v);
        free(nd.v);
        return -1;
    }
    int ntn = figc_copy_springs(&sp, f, 0.3, ylo, yhi, 0, a);
    int ncn = figc_copy_springs(&sp, f, 0.3, ylo, yhi, 1, a);
    int nbr = figc_copy_springs(&sp, f, 0.3, ylo, yhi, 2, a);
    free(sp.v);
    /* index 3: theta_L and normalised energy density on the x-z section */
    double *Es = calloc((size_t)(Nx + 1) * (Nz + 1), sizeof(double));
    if (!Es) {
        fclose(f);
        free(nd.v);
        return df_error_set(e, DF_EMEM, "figures: out of memory"), -1;
    }
    double emax = 0;
    for (size_t r = 0; r < nd.nrow; r++) {
        int X = (int)TV(&nd, r, 0), Y = (int)TV(&nd, r, 1), Z = (int)TV(&nd, r, 2);
        if (Y < ylo || Y > yhi || X > Nx || Z > Nz)
            continue;
        Es[(size_t)Z * (Nx + 1) + X] += TV(&nd, r, 6) / (yhi - ylo + 1);
    }
    free(nd.v);
    for (size_t i = 0; i < (size_t)(Nx + 1) * (Nz + 1); i++)
        emax = fmax(emax, Es[i]);
    if (emax <= 0)
        emax = 1;
    int it = figc_nearest_time(d, ts);
    for (int X = 0; X <= Nx; X++) {
        for (int Z = 0; Z <= Nz; Z++)
            fprintf(f, "%g\t%g\t%g\t%g\n", X * a[0], Z * a[2], TV(&d->tab, (size_t)it * d->nz + Z, 7),
                    Es[(size_t)Z * (Nx + 1) + X] / emax);
        fprintf(f, "\n");
    }
    free(Es);
    if (outdir_close(f, "force.dat", e))
        return -1;
    if (!(f = figc_open(fd, "force.gp", e)))
        return -1;
    char esc[1024];
    fprintf(f, "set terminal pngcairo enhanced size 900,1500 font 'DejaVu Sans,11'\n%s", FIGC_TERM);
    fprintf(f, "set output 'force.png'\nunset grid\n"
               "set multiplot layout 3,1 title 'Fig. force: %s, section %.3g < y < %.3g cm, t = %g h'\n",
            fig_title_esc(dir, esc, sizeof esc), ylo * a[1], yhi * a[1], ts);
    fprintf(f, "set xrange [0:%g]\nset yrange [%g:0]\nset xlabel 'x [cm]'\nset ylabel 'z [cm]'\nset size ratio -1\n",
            p->lattice.L_x, p->lattice.L_z);
    fprintf(f, "set palette rgbformulae 33,13,10\nset title '(a) {/Symbol q}_L'\n"
               "plot 'force.dat' index 3 using 1:2:3 with image notitle\n");
    fprintf(f, "set title '(b) elastic energy density / max in the section'\n"
               "plot 'force.dat' index 3 using 1:2:4 with image notitle\n");
    fprintf(f, "set title '(c) springs over 0.3 F_c (%d tensile, %d compressive) and broken springs (%d)'\n"
               "set key outside right\n"
               "plot 'force.dat' index 2 using 1:3:4:6 with vectors nohead lw 2 lc rgb '#00a000' title 'broken', \\\n"
               "  'force.dat' index 0 using 1:3:4:6 with vectors nohead lc rgb 'red' title 'tension', \\\n"
               "  'force.dat' index 1 using 1:3:4:6 with vectors nohead lc rgb 'blue' title 'compression'\n"
               "unset multiplot\n",
            ntn, ncn, nbr);
    if (outdir_close(f, "force.gp", e) || fig_run_gnuplot(fd, "force", e))
        return -1;
    (*made)++;
    return 0;
}

int fig_cracks(const char *dir, int *made, df_error *e)
{
    *made = 0;
    char fd[4096], path[4096];
    df_params p;
    if (figc_params(dir, &p, e))
        return e->code;
    if (outdir_path(fd, sizeof fd, dir, "figures", e))
        return e->code;
    /* crack_d also serves a sweep parent directory (DIR/sweep.tsv) */
    if (outdir_path(path, sizeof path, dir, "depth_stats.tsv", e))
        return e->code;
    int single = outdir_exists(path);
    if (outdir_path(path, sizeof path, dir, "sweep.tsv", e))
        return e->code;
    int sweep = outdir_exists(path);
    if (!single && !sweep)
        return DF_OK;
    if (mkdir(fd, 0777) && errno != EEXIST)
        return df_error_set(e, DF_EIO, "cannot create '%s': %s", fd, strerror(errno));
    if (fig_crack_d(dir, fd, made, e))
        return e->code ? e->code : DF_EIO;
    if (!single)
        return DF_OK;
    figc_depth d;
    tsv_table cr;
    int rc = figc_read_depth(dir, &d, e);
    if (rc < 0)
        return e->code;
    if (rc == 0 || d.nt == 0) {
        free(d.tab.v);
        free(d.t);
        return DF_OK;
    }
    if ((rc = figc_read(dir, "cracks.tsv", FIGC_CRACKS, FIGC_N(FIGC_CRACKS), FIGC_CRACKS_INT, &cr, e)) < 0) {
        free(d.tab.v);
        free(d.t);
        return e->code;
    }
    int err = fig_crack_t(dir, fd, &d, &p, made, e) || fig_crack_water(fd, dir, &d, &p, made, e) ||
              (rc > 0 && fig_crack_p(dir, fd, &p, &cr, made, e)) || (rc > 0 && fig_typical(dir, fd, &p, &d, &cr, made, e)) ||
              fig_force(dir, fd, &p, &d, made, e);
    free(cr.v);
    free(d.tab.v);
    free(d.t);
    return err ? (e->code ? e->code : DF_EIO) : DF_OK;
}
