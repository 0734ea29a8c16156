/* cmd_polygons.c — `dryfrac polygons DIR [--t-h T] [--min-nodes M]`: polygon
 * statistics of the cross-sections of a run's crack pattern (beyond the paper:
 * its Sec. IV future work). Writes DIR/polygons.tsv, DIR/polygon_sides.tsv and
 * DIR/figures/polygons.png. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "analysis/polygons.h"
#include "cli.h"
#include "io/figures.h"
#include "core/outdir.h"

static int parse_num(const char *flag, const char *s, double lo, double *out, df_error *e)
{
    char *end;
    double v = strtod(s, &end);
    if (!*s || *end || !(v >= lo) || v > 1e12)
        return df_error_set(e, DF_EINPUT, "polygons: %s '%s': must be a number >= %g", flag, s, lo);
    *out = v;
    return DF_OK;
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

int cmd_polygons(int argc, char **argv)
{
    df_error e;
    df_error_clear(&e);
    const char *dir = NULL;
    double t_max = -1, min_nodes = 4, half_thick = 1;
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "-h") || !strcmp(argv[i], "--help")) {
            printf("usage: dryfrac polygons DIR [--t-h T] [--min-nodes M] [--half-thickness H]\n"
                   "  cells of each cross-section Z: components of in-plane springs not cut by a crack,\n"
                   "  a crack being a broken spring with a horizontal component within Z-H..Z+H (default H = 1);\n"
                   "  T: use breaks with t_h <= T (default: all); M: ignore cells under M nodes (default 4)\n");
            return 0;
        }
        if ((!strcmp(argv[i], "--t-h") || !strcmp(argv[i], "--min-nodes") || !strcmp(argv[i], "--half-thickness")) &&
            i + 1 < argc) {
            double *dst = argv[i][2] == 't' ? &t_max : argv[i][2] == 'm' ? &min_nodes : &half_thick;
            if (parse_num(argv[i], argv[i + 1], 0, dst, &e))
                return cli_report(&e);
            i++;
        } else if (argv[i][0] != '-' && !dir)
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
    char path[4096];
    df_params p;
    params_default(&p);
    if (outdir_path(path, sizeof path, dir, "params.ini", &e))
        return cli_report(&e);
    if (!outdir_exists(path)) {
        df_error_set(&e, DF_EINPUT, "polygons: '%s' is not a dryfrac run directory (no params.ini)", dir);
        return cli_report(&e);
    }
    if (params_load_file(&p, path, &e) || params_validate(&p, &e))
        return cli_report(&e);
    if (t_max < 0)
        t_max = p.time.t_end_h; /* all breaks of the run */
    poly_break *br = NULL;
    size_t n_br = 0;
    if (outdir_path(path, sizeof path, dir, "cracks.tsv", &e) || polygons_read_cracks(path, t_max, &br, &n_br, &e))
        return cli_report(&e);
    FILE *fs = outdir_open(dir, "polygons.tsv", "w", &e);
    FILE *fh = fs ? outdir_open(dir, "polygon_sides.tsv", "w", &e) : NULL;
    if (!fs || !fh) {
        if (fs)
            fclose(fs);
        free(br);
        return cli_report(&e);
    }
    double a0x = p.lattice.L_x / p.lattice.N_x, a0y = p.lattice.L_y / p.lattice.N_y, a0z = p.lattice.L_z / p.lattice.N_z;
    fprintf(fs, "t_h\tZ\tz_cm\tn_cells\tn_interior\tmean_area_cm2\tsem_area_cm2\tmean_sides\tsem_sides\t"
                "broken_in_plane\tsqrt_area_times_length\n");
    fprintf(fh, "Z\tz_cm\tsides\tcount\n");
    int rc = DF_OK, any_interior = 0;
    for (int Z = 0; Z <= p.lattice.N_z && !rc; Z++) {
        poly_plane_stats st;
        rc = polygons_plane(p.lattice.N_x, p.lattice.N_y, Z, (int)half_thick, br, n_br, (int)min_nodes, &st, &e);
        if (rc)
            break;
        double cell = a0x * a0y;
        any_interior |= st.n_interior > 0;
        /* isotropic pattern: sqrt(area) x crack length per area is O(1) and depth-independent */
        double len_per_area = (double)st.broken_in_plane * a0x / (p.lattice.L_x * p.lattice.L_y);
        fprintf(fs, "%.17g\t%d\t%.17g\t%d\t%d\t%.17g\t%.17g\t%.17g\t%.17g\t%ld\t%.17g\n", t_max, Z,
                Z * a0z, st.n_cells, st.n_interior, st.mean_area * cell, st.sem_area * cell, st.mean_sides,
                st.sem_sides, st.broken_in_plane, sqrt(st.mean_area * cell) * len_per_area);
        for (int k = 0; k < 16; k++)
            if (st.sides_hist[k])
                fprintf(fh, "%d\t%.17g\t%d\t%d\n", Z, Z * a0z, k, st.sides_hist[k]);
    }
    free(br);
    int rc1 = outdir_close(fs, "polygons.tsv", rc ? NULL : &e), rc2 = outdir_close(fh, "polygon_sides.tsv", rc ? NULL : &e);
    if (rc || rc1 || rc2 || (any_interior && (rc = write_figure(dir, &e))))
        return cli_report(&e);
    if (!any_interior)
        printf("polygons: no closed interior cell in any cross-section: figure skipped\n");
    printf("polygons: %s/polygons.tsv, %s/polygon_sides.tsv, %s/figures/polygons.png\n", dir, dir, dir);
    return 0;
}
