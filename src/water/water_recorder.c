/* water_recorder.c — the water field's output files (issue 2 interface):
 * DIR/water_mass.tsv (one row per call) and DIR/water_profiles.tsv (one row per
 * lattice node at multiples of water.profile_every_h). Shared by 'water' and 'run'. */
#include <math.h>
#include <stdlib.h>

#include "core/outdir.h"
#include "water.h"

struct water_recorder {
    FILE *mass, *prof;
    double every_h;
    int N_z;
};

int water_recorder_create(const char *dir, const df_params *p, water_recorder **out, df_error *e)
{
    *out = NULL;
    water_recorder *r = calloc(1, sizeof *r);
    if (!r)
        return df_error_set(e, DF_EMEM, "water recorder: out of memory");
    r->every_h = p->water.profile_every_h;
    r->N_z = p->lattice.N_z;
    r->mass = outdir_open(dir, "water_mass.tsv", "w", e);
    if (!r->mass) {
        free(r);
        return e ? e->code : DF_EIO;
    }
    r->prof = outdir_open(dir, "water_profiles.tsv", "w", e);
    if (!r->prof) {
        fclose(r->mass);
        free(r);
        return e ? e->code : DF_EIO;
    }
    fprintf(r->mass, "t_h\tmass_norm\tevap_kg_m2_s\tevap_ratio\th_top\tevaporated_kg_m2\n");
    fprintf(r->prof, "t_h\tz_cm\ttheta_L\tpsi_m\th\tJ_L\tJ_V\tD_L\tk_L\tk_V\n");
    if (ferror(r->mass) || ferror(r->prof)) {
        water_recorder_close(r, NULL);
        return df_error_set(e, DF_EIO, "water recorder: cannot write headers in %s", dir);
    }
    *out = r;
    return DF_OK;
}

/* 1 if t_h is a multiple of every_h (to within the rounding of k*dt). */
static int water_recorder_due(double t_h, double every_h)
{
    double k = t_h / every_h;
    return fabs(k - nearbyint(k)) < 1e-6;
}

int water_recorder_step(water_recorder *r, const water_model *w, df_error *e)
{
    double t = water_time_h(w), E = water_evap_rate(w);
    fprintf(r->mass, "%.10g\t%.12e\t%.12e\t%.12e\t%.15e\t%.12e\n", t, water_mass_norm(w), E, water_evap_ratio(w),
            water_h_top(w), water_evaporated(w));
    if (water_recorder_due(t, r->every_h)) {
        for (int Z = 0; Z <= r->N_z; Z++) {
            water_node s;
            water_node_state(w, Z, &s);
            /* + 0.0 prints a zero flux as 0, not -0 */
            fprintf(r->prof, "%.10g\t%.10g\t%.12e\t%.12e\t%.15e\t%.12e\t%.12e\t%.12e\t%.12e\t%.12e\n", t, s.z_cm,
                    s.theta_L, s.psi_m, s.h, s.J_L + 0.0, s.J_V + 0.0, s.D_L, s.k_L, s.k_V);
        }
    }
    if (ferror(r->mass) || ferror(r->prof))
        return df_error_set(e, DF_EIO, "water recorder: write error (disk full?)");
    return DF_OK;
}

int water_recorder_close(water_recorder *r, df_error *e)
{
    if (!r)
        return DF_OK;
    int rc = DF_OK;
    if (r->mass && outdir_close(r->mass, "water_mass.tsv", e))
        rc = DF_EIO;
    if (r->prof && outdir_close(r->prof, "water_profiles.tsv", rc ? NULL : e))
        rc = DF_EIO;
    free(r);
    return rc;
}
