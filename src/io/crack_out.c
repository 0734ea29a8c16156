/* crack_out.c — writers of cracks.tsv, depth_stats.tsv helpers (dtheta_L/dz),
 * the drying front (depth where J_V = J_L, Fig. water_j / crack_water) and the
 * per-spring (eq. 3 forces) / per-node (eqnEne energies) snapshots. */
#include "crack_out.h"

#include <math.h>
#include <stdlib.h>

#include "core/outdir.h"

int crack_out_break(FILE *f, const lattice *lat, size_t sid, double t_h, long step, double force_over_Fc)
{
    int X, Y, Z, d;
    lattice_spring_ends(lat, sid, &X, &Y, &Z, &d);
    return fprintf(f, "%.10g\t%ld\t%d\t%d\t%d\t%d\t%d\t%d\t%.9g\n", t_h, step, X, Y, Z, LAT_DIR[d][0], LAT_DIR[d][1],
                   LAT_DIR[d][2], force_over_Fc) < 0;
}

double crack_out_front_cm(const water_model *w, int N_z, double L_z)
{
    double dz = L_z / N_z, prev = 0;
    for (int Z = 0; Z <= N_z; Z++) {
        water_node nd;
        water_node_state(w, Z, &nd);
        double dv = fabs(nd.J_V) - fabs(nd.J_L);
        if (dv <= 0) {
            if (Z == 0)
                return 0.0;
            return dz * ((Z - 1) + prev / (prev - dv));
        }
        prev = dv;
    }
    return L_z;
}

void crack_out_dtheta_dz(const double *theta, int N_z, double L_z, double *out)
{
    double dz = L_z / N_z;
    for (int Z = 0; Z <= N_z; Z++) {
        if (Z == 0)
            out[Z] = (theta[1] - theta[0]) / dz;
        else if (Z == N_z)
            out[Z] = (theta[N_z] - theta[N_z - 1]) / dz;
        else
            out[Z] = (theta[Z + 1] - theta[Z - 1]) / (2 * dz);
    }
}

int crack_out_snapshot(const char *dir, double t_h, const lattice *lat, const frac_state *fr, double F_c,
                       double thr_over_Fc, df_error *e)
{
    char name[64];
    snprintf(name, sizeof name, "springs_%g.tsv", t_h);
    FILE *f = outdir_open(dir, name, "w", e);
    if (!f)
        return e->code;
    fprintf(f, "X\tY\tZ\tdX\tdY\tdZ\tforce_over_Fc\tbroken\n");
    size_t ns = lattice_n_slots(lat);
    for (size_t sid = 0; sid < ns; sid++) {
        if (!lattice_slot_valid(lat, sid))
            continue;
        int br = lattice_is_broken(lat, sid);
        double fo = frac_force(fr, sid) / F_c;
        if (!br && fabs(fo) < thr_over_Fc)
            continue;
        int X, Y, Z, d;
        lattice_spring_ends(lat, sid, &X, &Y, &Z, &d);
        fprintf(f, "%d\t%d\t%d\t%d\t%d\t%d\t%.6g\t%d\n", X, Y, Z, LAT_DIR[d][0], LAT_DIR[d][1], LAT_DIR[d][2], fo, br);
    }
    int rc = outdir_close(f, name, e);
    if (rc)
        return rc;
    snprintf(name, sizeof name, "nodes_%g.tsv", t_h);
    size_t nn = lattice_n_nodes(lat);
    double *En = malloc(nn * sizeof *En);
    if (!En)
        return df_error_set(e, DF_EMEM, "snapshot: out of memory");
    lattice_node_energy(lat, En);
    f = outdir_open(dir, name, "w", e);
    if (!f) {
        free(En);
        return e->code;
    }
    fprintf(f, "X\tY\tZ\tx\ty\tz\tenergy\n");
    const double *r = lattice_positions_const(lat);
    int sx, sy, sz;
    lattice_dims(lat, &sx, &sy, &sz);
    for (int Z = 0; Z < sz; Z++)
        for (int Y = 0; Y < sy; Y++)
            for (int X = 0; X < sx; X++) {
                size_t n = lattice_node(lat, X, Y, Z);
                fprintf(f, "%d\t%d\t%d\t%.6g\t%.6g\t%.6g\t%.6g\n", X, Y, Z, r[3 * n], r[3 * n + 1], r[3 * n + 2],
                        En[n]);
            }
    free(En);
    return outdir_close(f, name, e);
}
