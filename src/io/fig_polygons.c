/* fig_polygons.c — the polygon figures of issue 14 from `dryfrac polygons`
 * output: polygon_map (one cross-section, cells coloured by their number of
 * sides), polygon_hist (sides, A/<A>, junction angles on that section) and
 * polygon_depth (cell area, sides, Y/T junctions, spreads against depth). */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "core/outdir.h"
#include "core/tsv.h"
#include "figures.h"


/* first data row of the map: its plane and depth; 0 if absent or not a map */
static int figp_map_plane(const char *path, int *Z, double *z)
{
    static const char *const COLS[] = {"Z", "z_cm", "X", "Y", "cell", "n"};
    tsv *t;
    int col[6], got = 0;
    long Zl = 0;
    if (tsv_open(path, "", &t, NULL))
        return 0;
    int ok = !tsv_cols(t, COLS, 6, col, NULL) && !tsv_next(t, &got, NULL) && got &&
             !tsv_int(t, col[0], 0, 1000000, &Zl, NULL) && !tsv_num(t, col[1], z, NULL);
    tsv_free(t);
    *Z = (int)Zl;
    return ok;
}

static int figp_has_net(const char *path)
{
    tsv *t;
    int c;
    if (tsv_open(path, "", &t, NULL))
        return 0;
    /* the columns right after sqrt_area_times_length, plotted by number */
    int ok = !tsv_col(t, "sqrt_area_times_length", &c, NULL) && c + 4 < tsv_ncols(t);
    static const char *const NET[] = {"net_cells", "net_counted", "net_side", "net_area_mean_cm2"};
    for (int k = 0; ok && k < 4; k++)
        ok = !strcmp(tsv_name(t, c + 1 + k), NET[k]);
    tsv_free(t);
    return ok;
}

/* Whether some section of polygons.tsv has counted cells, and some has junctions: the
 * depth panels plot only such rows, and gnuplot fails on a panel without a point ("all
 * points y value undefined", a 6^3 run after dryfrac polygons); without them the depth
 * figure is not drawn. */
static int figp_has_counted(const char *path)
{
    tsv *t;
    int cc, cj, got = 0, cells = 0, junctions = 0;
    if (tsv_open(path, "", &t, NULL))
        return 0;
    if (!tsv_col(t, "net_counted", &cc, NULL) && !tsv_col(t, "junctions", &cj, NULL))
        while (!(cells && junctions) && !tsv_next(t, &got, NULL) && got) {
            double nc, nj;
            cells |= !tsv_num_or_nan(t, cc, &nc, NULL) && nc > 0;
            junctions |= !tsv_num_or_nan(t, cj, &nj, NULL) && nj > 0;
        }
    tsv_free(t);
    return cells && junctions;
}

static int figp_script(const char *fd, const char *name, const char *body, const char *dir, int Z, double z, int *made,
                       df_error *e)
{
    char gp[64], esc[1024];
    snprintf(gp, sizeof gp, "%s.gp", name);
    FILE *f = outdir_open(fd, gp, "w", e);
    if (!f)
        return -1;
    fprintf(f, "set encoding utf8\nset datafile separator '\\t'\nZ = %d\nzcm = %.6g\nrun = '%s'\n%s", Z, z,
            fig_title_esc(dir, esc, sizeof esc), body);
    if (outdir_close(f, gp, e) || fig_run_gnuplot(fd, name, e))
        return -1;
    (*made)++;
    return 0;
}

static const char *MAP_GP =
    "set terminal pngcairo enhanced size 800,760 font 'DejaVu Sans,10'\nset output 'polygon_map.png'\n"
    "set title sprintf('%s: cross-section z = %.3g cm (Z = %d), cells by number of sides n', run, zcm, Z)\n"
    "set size ratio -1\nunset key\nset autoscale xfix\nset autoscale yfix\nset xlabel 'X [nodes]'\nset ylabel 'Y [nodes]'\n"
    "set cbrange [-2.5:10.5]\nset cbtics ('outline' -2, 'side cell' -1, '0' 0, '2' 2, '4' 4, '6' 6, '8' 8, '10' 10)\n"
    "set palette defined (-2.5 'black', -1.5 'black', -1.5 'grey80', -0.5 'grey80', -0.5 '#fbb4c4', 2.5 '#fbb4c4', "
    "2.5 '#6a3d9a', 3.5 '#6a3d9a', 3.5 '#1f78b4', 4.5 '#1f78b4', 4.5 '#a6cee3', 5.5 '#a6cee3', 5.5 '#33a02c', "
    "6.5 '#33a02c', 6.5 '#ffff99', 7.5 '#ffff99', 7.5 '#ff7f00', 8.5 '#ff7f00', 8.5 '#e31a1c', 10.5 '#e31a1c')\n"
    "set cblabel 'n'\n"
    "plot '../polygon_map.tsv' skip 1 using 3:4:(int($8) ? -2 : int($7) ? -1 : $6) with image\n";

static const char *HIST_GP =
    "set terminal pngcairo enhanced size 1400,450 font 'DejaVu Sans,10'\nset output 'polygon_hist.png'\n"
    "set multiplot layout 1,3 title sprintf('%s: cells not touching the sides (periodic: all) and junctions of z = %.3g cm', run, zcm)\n"
    /* a zero line in each panel: a section without, say, degree-3 junctions still plots */
    "set style fill solid 0.5\nset grid\nunset key\nset ylabel 'count'\nset yrange [0:*]\n"
    "set xlabel 'sides n'\nset xrange [-0.5:15.5]\n"
    "plot '../network_hist.tsv' skip 1 using ($1==Z && strcol(3) eq 'sides' ? $4 : 1/0):6:(1) with boxes, 0 lc rgb 'grey' notitle\n"
    "set xlabel 'A / <A>'\nset xrange [0:4]\n"
    "plot '../network_hist.tsv' skip 1 using ($1==Z && strcol(3) eq 'area_norm' ? $4+0.05 : 1/0):6:(0.1) with boxes, 0 lc rgb 'grey' notitle\n"
    "set xlabel 'angle between neighbouring edges at a degree-3 junction [deg]'\nset xrange [0:360]\n"
    "set arrow 1 from 120, graph 0 to 120, graph 1 nohead dt 2\nset arrow 2 from 180, graph 0 to 180, graph 1 nohead dt 3\n"
    "plot '../network_hist.tsv' skip 1 using ($1==Z && strcol(3) eq 'angle_deg' ? $4+2.5 : 1/0):6:(5) with boxes, 0 lc rgb 'grey' notitle\n"
    "unset multiplot\n";

static const char *DEPTH_GP =
    "set terminal pngcairo enhanced size 1200,900 font 'DejaVu Sans,10'\nset output 'polygon_depth.png'\n"
    "set multiplot layout 2,2 title sprintf('%s: cross-sections as networks against depth (docs/polygons.md)', run)\n"
    "set grid\nset xlabel 'depth z [cm]'\nset key top right\n"
    "set ylabel 'mean cell area [cm^2]'\nset logscale y\n"
    "plot '../polygons.tsv' skip 1 using 3:($13>0 ? $15 : 1/0) with linespoints title 'cells not touching the sides (periodic: all)', 1/0 notitle\n"
    "unset logscale y\nset ylabel 'sides n'\nset yrange [0:10]\n"
    "plot '../polygons.tsv' skip 1 using 3:($13>0 ? $18 : 1/0):19 with yerrorlines title '<n> +- sd', 6 dt 2 title 'hexagons'\n"
    "set yrange [0:1]\nset ylabel 'fraction of the junctions'\n"
    "plot '../polygons.tsv' skip 1 using 3:($21>0 ? $22 : 1/0) with linespoints title 'Y (3 x 120 deg)', "
    "'' skip 1 using 3:($21>0 ? $23 : 1/0) with linespoints title 'T (one 180 deg)', "
    "'' skip 1 using 3:($21>0 ? $24 : 1/0) with linespoints title 'degree >= 4'\n"
    "set yrange [0:*]\nset ylabel ''\n"
    "plot '../polygons.tsv' skip 1 using 3:($13>0 ? $17 : 1/0) with linespoints title 'sigma_A / <A>', "
    "'' skip 1 using 3:($12>1 ? $25 : 1/0) with linespoints title 'sqrt(<A>) x crack length per area', "
    "'' skip 1 using 3:31 with linespoints title 'fraction of the crack length bounding cells'\n"
    "unset multiplot\n";

int fig_polygons(const char *dir, int *made, df_error *e)
{
    char map[4096], tab[4096], fd[4096];
    int Z;
    double z;
    if (outdir_path(map, sizeof map, dir, "polygon_map.tsv", e) || outdir_path(tab, sizeof tab, dir, "polygons.tsv", e) ||
        outdir_path(fd, sizeof fd, dir, "figures", e))
        return -1;
    if (!figp_map_plane(map, &Z, &z) || !figp_has_net(tab))
        return 0; /* no polygon analysis with the network columns: nothing to plot */
    mkdir(fd, 0777);
    if (figp_script(fd, "polygon_map", MAP_GP, dir, Z, z, made, e) ||
        figp_script(fd, "polygon_hist", HIST_GP, dir, Z, z, made, e) ||
        (figp_has_counted(tab) && figp_script(fd, "polygon_depth", DEPTH_GP, dir, Z, z, made, e)))
        return -1;
    return 0;
}
