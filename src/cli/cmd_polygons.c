/* cmd_polygons.c — `dryfrac polygons DIR [--t-h T] [--z LIST] [-o OUT]`: the
 * cross-sections of a run's crack pattern (or of every member of an ensemble, then
 * their column statistics: ens_columns.c), as connected-component cells
 * (polygons.c: polygons.tsv's first columns, polygon_sides.tsv) and as planar
 * networks (network.c: the further columns of polygons.tsv, cells.tsv,
 * junctions.tsv, network_hist.tsv, polygon_map.tsv), and figures/polygons.png.
 * Everything is computed before the first file is written, so bad input writes
 * nothing. Beyond the paper: its Sec. IV future work; docs/polygons.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "analysis/network.h"
#include "analysis/polygons.h"
#include "cli.h"
#include "core/build_id.h"
#include "core/outdir.h"
#include "io/figures.h"
#include "sim/ens_columns.h"

#define POLY_MAX_Z 4096

typedef struct poly_plane {
    int Z;
    poly_plane_stats cc; /* connected components (the existing columns) */
    net_section *net;
    net_stats st;
} poly_plane;

static int parse_num(const char *flag, const char *s, double lo, double *out, df_error *e)
{
    char *end;
    double v = strtod(s, &end);
    if (!*s || *end || !(v >= lo) || v > 1e12)
        return df_error_set(e, DF_EINPUT, "polygons: %s '%s': must be a number >= %g", flag, s, lo);
    *out = v;
    return DF_OK;
}

/* --z LIST: depths in cm, each mapped to the nearest plane; marks want[Z] */
static int parse_z(const char *list, const df_params *p, unsigned char *want, df_error *e)
{
    const double a0z = p->lattice.L_z / p->lattice.N_z;
    const char *s = list;
    for (;;) {
        char *end;
        double z = strtod(s, &end);
        if (end == s || (*end && *end != ','))
            return df_error_set(e, DF_EINPUT, "polygons: --z '%s': expected comma-separated depths in cm", list);
        if (!isfinite(z) || z < -1e-9 * p->lattice.L_z || z > p->lattice.L_z * (1 + 1e-9))
            return df_error_set(e, DF_EINPUT, "polygons: --z %g cm is outside the sample (0 <= z <= L_z = %g cm)", z,
                                p->lattice.L_z);
        long Z = lround(z / a0z);
        want[Z < 0 ? 0 : Z > p->lattice.N_z ? p->lattice.N_z : Z] = 1;
        if (!*end)
            return DF_OK;
        s = end + 1;
    }
}

static int write_figure(const char *dir, df_error *e)
{
    char fig[4096];
    int rc = outdir_path(fig, sizeof fig, dir, "figures", e);
    if (rc)
        return rc;
    mkdir(fig, 0777);
    FILE *f = outdir_open(fig, "polygons.gp", "w", e);
    if (!f)
        return e->code;
    fprintf(f, "set terminal pngcairo size 1100,450\nset output 'polygons.png'\nset datafile separator '\\t'\n"
               "set multiplot layout 1,2 title 'Column cross-sections (interior cells)'\n"
               "set xlabel 'depth z [cm]'\nset ylabel 'mean cell area [cm^2]'\nset logscale y\n"
               "plot '../polygons.tsv' using 3:($5>0?$6:1/0):7 skip 1 with yerrorlines title 'mean area'\n"
               "unset logscale y\nset ylabel 'mean number of sides'\nset yrange [0:8]\n"
               "plot '../polygons.tsv' using 3:($5>0?$8:1/0):9 skip 1 with yerrorlines title 'sides', 6 dt 2 title 'hexagon'\n"
               "unset multiplot\n");
    if ((rc = outdir_close(f, "polygons.gp", e)))
        return rc;
    return fig_run_gnuplot(fig, "polygons", e);
}

/* the plane of the map: the most counted cells (the shallowest on ties) */
static int map_plane(const poly_plane *pl, int n)
{
    int best = 0;
    for (int i = 1; i < n; i++)
        if (pl[i].st.n_counted > pl[best].st.n_counted)
            best = i;
    return best;
}

static int write_tables(const char *out, const df_params *p, double t_max, const poly_plane *pl, int n, df_error *e)
{
    const double a0 = p->lattice.L_x / p->lattice.N_x, a0z = p->lattice.L_z / p->lattice.N_z, cell = a0 * a0;
    static const char *const NAME[6] = {"polygons.tsv", "polygon_sides.tsv", "cells.tsv", "junctions.tsv", "network_hist.tsv",
                                  "polygon_map.tsv"};
    FILE *f[6] = {0};
    int rc = DF_OK;
    for (int k = 0; k < 6 && !rc; k++)
        if (!(f[k] = outdir_open(out, NAME[k], "w", e)))
            rc = e->code;
    if (rc) {
        for (int k = 0; k < 6; k++)
            if (f[k])
                fclose(f[k]);
        return rc;
    }
    fprintf(f[0], "t_h\tZ\tz_cm\tn_cells\tn_interior\tmean_area_cm2\tsem_area_cm2\tmean_sides\tsem_sides\t"
                  "broken_in_plane\tsqrt_area_times_length\tnet_cells\tnet_counted\tnet_side\tnet_area_mean_cm2\t"
                  "net_area_sd_cm2\tnet_area_cv\tnet_sides_mean\tnet_sides_sd\tnet_p6\tjunctions\tfrac_Y\tfrac_T\t"
                  "frac_deg4\tnet_sqrtA_L\tlen_boundary_cm\tlen_dangling_cm\tn_dangling\tlen_inner_loops_cm\tn_inner_loops\tfrac_bounding\teuler\t"
                  "components\tgaps_closed\tlen_closed_cm\n");
    fprintf(f[1], "Z\tz_cm\tsides\tcount\n");
    fprintf(f[2], "Z\tz_cm\tcell\tarea_cm2\tn\tperimeter_cm\ttouches_side\tweight\n");
    fprintf(f[3], "Z\tz_cm\tx_cm\ty_cm\tdegree\tn_cells\tangle1_deg\tangle2_deg\tangle3_deg\n");
    fprintf(f[4], "Z\tz_cm\tquantity\tbin_lo\tbin_hi\tcount\n");
    fprintf(f[5], "Z\tz_cm\tX\tY\tcell\tn\ttouches_side\tboundary\n");
    for (int i = 0; i < n; i++) {
        const poly_plane *q = &pl[i];
        const net_section *s = q->net;
        const net_stats *st = &q->st;
        double z = q->Z * a0z;
        /* isotropic pattern: sqrt(area) x crack length per area is O(1) and depth-independent */
        double len_per_area = (double)q->cc.broken_in_plane * a0 / (p->lattice.L_x * p->lattice.L_y);
        fprintf(f[0], "%.17g\t%d\t%.17g\t%d\t%d\t%.17g\t%.17g\t%.17g\t%.17g\t%ld\t%.17g", t_max, q->Z, z, q->cc.n_cells,
                q->cc.n_interior, q->cc.mean_area * cell, q->cc.sem_area * cell, q->cc.mean_sides, q->cc.sem_sides,
                q->cc.broken_in_plane, sqrt(q->cc.mean_area * cell) * len_per_area);
        fprintf(f[0], "\t%d\t%d\t%d\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%d\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%d\t%.17g\t%d\t%.17g\t%ld\t%d\t%d\t%.17g\n",
                st->n_cells, st->n_counted, st->n_side, st->area_mean * cell, st->area_sd * cell,
                st->area_mean > 0 ? st->area_sd / st->area_mean : 0.0, st->n_mean, sqrt(st->n_var), st->p6, st->n_junc,
                st->frac_Y, st->frac_T, st->n_junc ? (double)st->n_deg4p / st->n_junc : 0.0, st->sqrtA_L,
                s->len_boundary * a0, s->len_dangling * a0, s->n_dangling, s->len_inner_loops * a0, s->n_inner_loops, st->frac_bounding, s->euler, s->components, s->n_closed,
                s->len_closed * a0);
        for (int k = 0; k < 16; k++)
            if (q->cc.sides_hist[k])
                fprintf(f[1], "%d\t%.17g\t%d\t%d\n", q->Z, z, k, q->cc.sides_hist[k]);
        int ahist[51] = {0}, nhist[NET_NHIST] = {0}, ghist[72] = {0};
        for (int c = 0; c < s->n_cells; c++) {
            const net_cell *cl = &s->cells[c];
            fprintf(f[2], "%d\t%.17g\t%d\t%.17g\t%d\t%.17g\t%d\t%.17g\n", q->Z, z, c, cl->area * cell, cl->n,
                    cl->perimeter * a0, cl->touches_side, cl->weight);
            if (cl->touches_side || st->area_mean <= 0)
                continue;
            int b = (int)(cl->area / st->area_mean * 10);
            ahist[b < 50 ? b : 50]++;
            nhist[cl->n < NET_NHIST - 1 ? cl->n : NET_NHIST - 1]++;
        }
        for (int j = 0; j < s->n_junc; j++) {
            const net_junction *J = &s->junc[j];
            fprintf(f[3], "%d\t%.17g\t%.17g\t%.17g\t%d\t%d\t%.17g\t%.17g\t%.17g\n", q->Z, z, J->x * a0, J->y * a0,
                    J->degree, J->n_cells, J->angle[0], J->angle[1], J->angle[2]);
            for (int k = 0; k < 3 && J->degree == 3; k++) {
                int b = (int)(J->angle[k] / 5);
                ghist[b < 71 ? b : 71]++;
            }
        }
        for (int k = 0; k < NET_NHIST; k++)
            if (nhist[k])
                fprintf(f[4], "%d\t%.17g\tsides\t%d\t%d\t%d\n", q->Z, z, k, k + 1, nhist[k]);
        for (int k = 0; k <= 50; k++)
            if (ahist[k])
                fprintf(f[4], "%d\t%.17g\tarea_norm\t%.17g\t%.17g\t%d\n", q->Z, z, k * 0.1, k < 50 ? (k + 1) * 0.1 : INFINITY,
                        ahist[k]);
        for (int k = 0; k < 72; k++)
            if (ghist[k])
                fprintf(f[4], "%d\t%.17g\tangle_deg\t%d\t%d\t%d\n", q->Z, z, 5 * k, 5 * k + 5, ghist[k]);
    }
    /* the map: every node of one plane, its cell, and whether its right or upper
     * neighbour (wrapping if periodic) lies in another cell (a one-node outline) */
    const net_section *m = pl[map_plane(pl, n)].net;
    for (int Y = 0; Y < m->sy; Y++)
        for (int X = 0; X < m->sx; X++) {
            int c = m->label[Y * m->sx + X], edge = 0;
            for (int d = 0; d < 2; d++) {
                int X2 = X + (d == 0), Y2 = Y + (d == 1);
                if (m->bxy == NET_PERIODIC) {
                    X2 = (X2 + m->sx) % m->sx;
                    Y2 = (Y2 + m->sy) % m->sy;
                } else if (X2 < 0 || Y2 < 0 || X2 >= m->sx || Y2 >= m->sy)
                    continue;
                edge |= m->label[Y2 * m->sx + X2] != c;
            }
            fprintf(f[5], "%d\t%.17g\t%d\t%d\t%d\t%d\t%d\t%d\n", m->Z, m->Z * a0z, X, Y, c, m->cells[c].n,
                    m->cells[c].touches_side, edge);
        }
    for (int k = 0; k < 6; k++) {
        int r = outdir_close(f[k], NAME[k], rc ? NULL : e);
        rc = rc ? rc : r;
    }
    return rc;
}

/* Options of the command line. */
typedef struct poly_cli {
    const char *zlist;
    double t_max, min_nodes, half_thick, gaps;
    int finished_only; /* --finished: an ensemble's finished members only */
} poly_cli;

/* The options the tables were made with, as one line (the member tables carry no comment
 * lines: polygons_options.ini beside them; ensemble_columns.tsv: a # line). */
static void options_line(const poly_cli *c, char *buf, size_t n)
{
    char t[32] = "t_end";
    if (c->t_max >= 0)
        snprintf(t, sizeof t, "%.17g", c->t_max);
    snprintf(buf, n, "dryfrac polygons %s (build %s): t_h = %s, z = %s, min_nodes = %g, half_thickness = %g, close_gaps = %g",
             DF_VERSION, df_build_id(), t, c->zlist ? c->zlist : "all", c->min_nodes, c->half_thick, c->gaps);
}

static int write_options(const char *dst, const poly_cli *c, double t_max, df_error *e)
{
    FILE *f = outdir_open(dst, "polygons_options.ini", "w", e);
    if (!f)
        return e->code;
    fprintf(f, "# dryfrac polygons %s (build %s): the options of the tables beside this file\n[polygons]\nt_h = %.17g\n"
               "z = %s\nmin_nodes = %g\nhalf_thickness = %g\nclose_gaps = %g\n",
            DF_VERSION, df_build_id(), t_max, c->zlist ? c->zlist : "all", c->min_nodes, c->half_thick, c->gaps);
    return outdir_close(f, "polygons_options.ini", e);
}

/* The analysis of one run directory, written to out (a new directory) or to dir. With
 * check = 1 only what is wrong with the input is reported (DF_EINPUT), nothing read
 * beyond params.ini, nothing written: an ensemble checks every member first. */
static int polygons_one(const char *dir, const char *out, const poly_cli *c, int check, df_error *e)
{
    double t_max = c->t_max;
    char path[4096];
    df_params p;
    net_boundary bxy;
    if (outdir_path(path, sizeof path, dir, "params.ini", e))
        return e->code;
    if (!outdir_exists(path))
        return df_error_set(e, DF_EINPUT, "polygons: '%s' is not a dryfrac run directory (no params.ini)", dir);
    if (net_read_run(path, &p, &bxy, e))
        return e->code;
    if (bxy == NET_PERIODIC && (p.lattice.N_x < 3 || p.lattice.N_y < 3))
        return df_error_set(e, DF_EINPUT, "polygons: a periodic run needs N_x, N_y >= 3 (N_x = %d, N_y = %d in %s)",
                            p.lattice.N_x, p.lattice.N_y, path);
    if (p.lattice.N_z + 1 > POLY_MAX_Z)
        return df_error_set(e, DF_EINPUT, "polygons: N_z = %d: at most %d planes", p.lattice.N_z, POLY_MAX_Z - 1);
    unsigned char want[POLY_MAX_Z];
    memset(want, !c->zlist, sizeof want);
    if (c->zlist && parse_z(c->zlist, &p, want, e))
        return e->code;
    if (outdir_path(path, sizeof path, dir, "cracks.tsv", e))
        return e->code;
    if (!outdir_exists(path))
        return df_error_set(e, DF_EINPUT, "polygons: '%s' has no cracks.tsv (not a run directory, or a water-only run)", dir);
    if (out && outdir_exists(out))
        return df_error_set(e, DF_EINPUT, "polygons: -o '%s' exists already: choose a new directory", out);
    if (check)
        return DF_OK;
    if (t_max < 0)
        t_max = p.time.t_end_h; /* all breaks of the run */
    poly_break *br = NULL;
    size_t n_br = 0;
    if (polygons_read_cracks(path, t_max, &br, &n_br, e))
        return e->code;
    poly_plane *pl = calloc((size_t)p.lattice.N_z + 1, sizeof *pl);
    int n = 0, rc = pl ? DF_OK : df_error_set(e, DF_EMEM, "polygons: out of memory");
    net_opts o;
    net_opts_default(&o);
    o.bxy = bxy;
    o.half_thickness = (int)c->half_thick;
    o.min_nodes = (int)c->min_nodes;
    o.close_gaps = (int)c->gaps;
    for (int Z = 0; Z <= p.lattice.N_z && !rc; Z++) {
        if (!want[Z])
            continue;
        poly_plane *q = &pl[n++];
        q->Z = Z;
        if ((rc = net_section_build(p.lattice.N_x, p.lattice.N_y, Z, &o, br, n_br, &q->net, e)))
            break;
        net_section_stats(q->net, &q->st);
        if (bxy == NET_FREE)
            rc = polygons_plane(p.lattice.N_x, p.lattice.N_y, Z, o.half_thickness, br, n_br, o.min_nodes, &q->cc, e);
        else { /* polygons_plane knows no wrap: the existing columns from the network (no cell touches a side) */
            q->cc.Z = Z;
            q->cc.n_cells = q->cc.n_interior = q->st.n_cells;
            q->cc.mean_area = q->st.area_mean;
            q->cc.mean_sides = q->st.n_mean;
            if (q->st.n_counted > 1) {
                q->cc.sem_area = q->st.area_sd / sqrt(q->st.n_counted - 1.0);
                q->cc.sem_sides = sqrt(q->st.n_var / (q->st.n_counted - 1.0));
            }
            q->cc.broken_in_plane = q->net->cut_in_plane;
            memcpy(q->cc.sides_hist, q->st.n_hist, sizeof q->cc.sides_hist);
        }
    }
    free(br);
    int any_interior = 0;
    for (int i = 0; i < n; i++)
        any_interior |= pl[i].cc.n_interior > 0;
    const char *dst = out ? out : dir;
    if (!rc && out)
        rc = outdir_prepare(out, 0, e);
    if (!rc)
        rc = write_tables(dst, &p, t_max, pl, n, e);
    if (!rc)
        rc = write_options(dst, c, t_max, e);
    if (!rc && any_interior)
        rc = write_figure(dst, e);
    for (int i = 0; i < n; i++)
        net_section_free(pl[i].net);
    free(pl);
    if (rc)
        return rc;
    if (!any_interior)
        printf("polygons: no closed interior cell in any cross-section: figure skipped\n");
    printf("polygons: %s/polygons.tsv, polygon_sides.tsv, cells.tsv, junctions.tsv, network_hist.tsv, polygon_map.tsv, "
           "polygons_options.ini%s\n",
           dst, any_interior ? ", figures/polygons.png" : "");
    return DF_OK;
}

/* An ensemble directory: every member checked (finished, a run directory holding the
 * run the ensemble asks for: a member copied in from elsewhere may not) before the
 * first is analysed, then ensemble_columns.tsv over the members (ens_columns.c).
 * With --finished (an ensemble still running, or stopped between sessions) the
 * unfinished members are skipped and named; at least one must have finished. */
static int polygons_ensemble(const char *dir, const poly_cli *c, df_error *e)
{
    ens_spec *sp = malloc(sizeof *sp);
    if (!sp)
        return df_error_set(e, DF_EMEM, "polygons: out of memory");
    int rc = ens_read_spec(dir, sp, e), n_use = 0;
    const int nm = rc ? 0 : ens_n_members(sp);
    unsigned char *use = rc ? NULL : calloc((size_t)nm + 1, 1);
    if (!rc && !use)
        rc = df_error_set(e, DF_EMEM, "polygons: out of memory");
    for (int pass = 0; pass < 2 && !rc; pass++)
        for (int i = 0; i < nm && !rc; i++) {
            df_params p;
            char sub[512], mdir[4096];
            if ((rc = ens_member(sp, i, &p, sub, sizeof sub, e)) || (rc = outdir_path(mdir, sizeof mdir, dir, sub, e)))
                break;
            if (!pass) {
                use[i] = ens_member_state(mdir) == ENS_DONE;
                n_use += use[i];
                if (!use[i] && !c->finished_only)
                    rc = df_error_set(e, DF_EINPUT,
                                      "polygons: ensemble member '%s' has not finished (dryfrac resume %s; or "
                                      "--finished: the finished members only)",
                                      mdir, dir);
                else if (!use[i])
                    printf("polygons: member %s has not finished: skipped\n", sub);
                else if (!(rc = ens_member_params_match(mdir, &p, e)))
                    rc = polygons_one(mdir, NULL, c, 1, e);
            } else if (use[i])
                rc = polygons_one(mdir, NULL, c, 0, e);
        }
    if (!rc && !n_use)
        rc = df_error_set(e, DF_EINPUT, "polygons: no member of the ensemble '%s' has finished yet", dir);
    char note[512];
    options_line(c, note, sizeof note);
    if (!rc)
        rc = ens_columns_write(dir, sp, use, note, e);
    if (!rc)
        printf("polygons: %d of %d members; column statistics in %s/ensemble_columns.tsv\n", n_use, nm, dir);
    free(sp);
    free(use);
    return rc;
}

int cmd_polygons(int argc, char **argv)
{
    df_error e;
    df_error_clear(&e);
    const char *dir = NULL, *zlist = NULL, *out = NULL;
    double t_max = -1, min_nodes = 4, half_thick = 1, gaps = 0;
    int finished_only = 0;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            printf("usage: dryfrac polygons DIR [--t-h T] [--z LIST] [-o OUT] [--min-nodes M] [--half-thickness H] [--close-gaps G]\n"
                   "                        [--finished]\n"
                   "  cells of each cross-section Z: components of in-plane springs not cut by a crack,\n"
                   "  a crack being a broken spring with a horizontal component within Z-H..Z+H (default H = 1);\n"
                   "  and the section as a planar network (junctions, edges, dangling cracks; docs/polygons.md);\n"
                   "  T: use breaks with t_h <= T (default: all); LIST: depths in cm, e.g. 0.1,0.5 (default: every plane);\n"
                   "  M: cells under M nodes are debris (default 4); OUT: write there (a new directory) instead of DIR;\n"
                   "  G: extend crack tips straight ahead by up to G a0 to meet another crack (default 0: off);\n"
                   "  DIR an ensemble (dryfrac ensemble): every finished member in place, then DIR/ensemble_columns.tsv,\n"
                   "  per sweep value and plane the members' mean and standard error of cells, area, sides, junctions\n"
                   "  and the drying front's passage time and speed (dryfrac figures DIR plots it);\n"
                   "  --finished: an ensemble still running or stopped: its finished members only (the others named)\n");
            return 0;
        }
        int has_val = i + 1 < argc;
        if ((!strcmp(argv[i], "--t-h") || !strcmp(argv[i], "--min-nodes") || !strcmp(argv[i], "--half-thickness") ||
             !strcmp(argv[i], "--close-gaps")) &&
            has_val) {
            double *dst = argv[i][2] == 't' ? &t_max : argv[i][2] == 'm' ? &min_nodes : argv[i][2] == 'h' ? &half_thick : &gaps;
            if (parse_num(argv[i], argv[i + 1], 0, dst, &e))
                return cli_report(&e);
            i++;
        } else if (!strcmp(argv[i], "--z") && has_val)
            zlist = argv[++i];
        else if (!strcmp(argv[i], "-o") && has_val)
            out = argv[++i];
        else if (!strcmp(argv[i], "--finished"))
            finished_only = 1;
        else if (argv[i][0] != '-' && !dir)
            dir = argv[i];
        else {
            df_error_set(&e, DF_EINPUT, "polygons: unexpected argument '%s' (see dryfrac polygons --help)", argv[i]);
            return cli_report(&e);
        }
    }
    if (!dir) {
        df_error_set(&e, DF_EINPUT, "polygons: missing DIR");
        return cli_report(&e);
    }
    poly_cli c = {zlist, t_max, min_nodes, half_thick, gaps, finished_only};
    if (ens_is_ensemble_dir(dir)) {
        if (out) {
            df_error_set(&e, DF_EINPUT, "polygons: -o is for one run; an ensemble's members are analysed in place");
            return cli_report(&e);
        }
        return polygons_ensemble(dir, &c, &e) ? cli_report(&e) : 0;
    }
    if (finished_only) {
        df_error_set(&e, DF_EINPUT, "polygons: --finished is for an ensemble directory; '%s' is one run", dir);
        return cli_report(&e);
    }
    return polygons_one(dir, out, &c, 0, &e) ? cli_report(&e) : 0;
}
