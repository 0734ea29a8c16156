/* netstats.c — the statistics of one cross-section network (network.c) as
 * polygons.tsv reports them, and the lattice of a run read from its params.ini
 * (the lateral boundary included). Definitions in docs/polygons.md. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analysis/network.h"

void net_section_stats(const net_section *s, net_stats *st)
{
    memset(st, 0, sizeof *st);
    st->n_cells = s->n_cells;
    double W = 0, wa = 0, wa2 = 0, wn = 0, wn2 = 0, w6 = 0;
    for (int c = 0; c < s->n_cells; c++) {
        const net_cell *cl = &s->cells[c];
        if (cl->touches_side) {
            st->n_side++;
            continue;
        }
        st->n_counted++;
        st->n_hist[cl->n < NET_NHIST - 1 ? cl->n : NET_NHIST - 1]++;
        W += cl->weight;
        wa += cl->weight * (double)cl->area;
        wa2 += cl->weight * (double)cl->area * (double)cl->area;
        wn += cl->weight * cl->n;
        wn2 += cl->weight * (double)cl->n * cl->n;
        w6 += cl->n == 6 ? cl->weight : 0;
    }
    if (W > 0) {
        st->area_mean = wa / W;
        st->area_sd = sqrt(fmax(0, wa2 / W - st->area_mean * st->area_mean));
        st->area_norm_var = st->area_sd * st->area_sd / (st->area_mean * st->area_mean);
        st->n_mean = wn / W;
        st->n_var = fmax(0, wn2 / W - st->n_mean * st->n_mean);
        st->p6 = w6 / W;
    }
    st->n_junc = s->n_junc;
    int nY = 0, nT = 0;
    for (int j = 0; j < s->n_junc; j++) {
        const net_junction *J = &s->junc[j];
        if (J->degree != 3) {
            st->n_deg4p++;
            continue;
        }
        st->n_deg3++;
        double big = 360.0 - J->angle[0] - J->angle[1];
        int y = 1;
        for (int t = 0; t < 3; t++)
            y &= fabs(J->angle[t] - 120.0) <= 20.0;
        nY += y;
        nT += fabs(big - 180.0) <= 20.0;
    }
    if (s->n_junc) {
        st->frac_Y = (double)nY / s->n_junc;
        st->frac_T = (double)nT / s->n_junc;
    }
    double area = (double)s->sx * s->sy;
    if (s->n_cells)
        st->sqrtA_L = sqrt(area / s->n_cells) * s->len_boundary / area;
    double total = s->len_boundary + s->len_dangling + s->len_inner_loops;
    if (total > 0)
        st->frac_bounding = s->len_boundary / total;
}

int net_read_run(const char *ini_path, df_params *p, net_boundary *bxy, df_error *e)
{
    static const char *const KEYS[] = {"lattice.N_x", "lattice.N_y", "lattice.N_z", "lattice.L_x",
                                 "lattice.L_y", "lattice.L_z", "time.t_end_h"};
    params_default(p);
    *bxy = NET_FREE;
    FILE *f = fopen(ini_path, "r");
    if (!f)
        return df_error_set(e, DF_EINPUT, "cannot open '%s'", ini_path);
    char line[1024], sect[64] = "";
    int rc = DF_OK;
    while (fgets(line, sizeof line, f) && !rc) {
        char key[64], val[128], full[200];
        if (sscanf(line, " [%63[^]]]", sect) == 1 || sscanf(line, " %63[A-Za-z_] = %127s", key, val) != 2)
            continue;
        snprintf(full, sizeof full, "%s.%s", sect, key);
        if (!strcmp(full, "lattice.boundary_xy")) {
            if (!strcmp(val, "periodic"))
                *bxy = NET_PERIODIC;
            else if (strcmp(val, "free"))
                rc = df_error_set(e, DF_EINPUT, "%s: lattice.boundary_xy = '%s': must be free or periodic", ini_path, val);
            continue;
        }
        for (size_t k = 0; k < sizeof KEYS / sizeof *KEYS; k++)
            if (!strcmp(full, KEYS[k])) {
                snprintf(full, sizeof full, "%s=%s", KEYS[k], val);
                rc = params_set(p, full, e);
            }
    }
    fclose(f);
    return rc ? rc : params_validate(p, e);
}
