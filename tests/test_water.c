/* test_water.c — the drying solver (eqnP with the evaporation boundary law):
 * water budget for the paper's diameters A-D, no evaporation when the air is
 * in equilibrium with the saturated surface, the evaporation law and its unit
 * conversion, stage 1 (J_L linear in z), fluxes against D_L of eqnDL, and
 * deterministic replay (same trajectory whatever the output times). */
#include <math.h>
#include <string.h>

#include "check.h"
#include "water/campbell.h"
#include "water/water.h"

#define E_P_SI (0.01 * 1e-3 * 1e4 / 3600.0) /* 0.01 g cm^-2 h^-1 = 2.7778e-5 kg m^-2 s^-1 */

static water_model *make(const df_params *p)
{
    water_model *w = NULL;
    df_error e;
    df_error_clear(&e);
    int rc = water_create(p, &w, &e);
    CHECK(rc == DF_OK, "water_create: %s", e.msg);
    return w;
}

static int advance(water_model *w, double t_h)
{
    df_error e;
    df_error_clear(&e);
    int rc = water_advance(w, t_h, &e);
    CHECK(rc == DF_OK, "advance to %g h: %s", t_h, e.msg);
    return rc;
}

int main(void)
{
    df_params p;
    params_default(&p);
    CHECK_CLOSE(E_P_SI, 2.7777777777777777e-5, 1e-15, 0);

    /* --- water budget: column + cumulative evaporation = initial, every dt, A-D --- */
    const double dgs[] = {0.100, 0.050, 0.030, 0.010};
    double evap_stage1[4], t_stage1[4];
    for (int d = 0; d < 4; d++) {
        p.water.d_g = dgs[d];
        water_model *w = make(&p);
        if (!w)
            break;
        double M0 = water_initial_mass(w), worst = 0;
        t_stage1[d] = -1;
        CHECK_CLOSE(M0, 1e3 * 0.5 * 0.025, 1e-14, 0); /* rho_L theta_S L_z [kg m^-2] */
        for (int k = 1; k <= 2000; k++) {
            if (advance(w, k * 0.1))
                break;
            double dev = fabs(water_column_mass(w) + water_evaporated(w) - M0) / M0;
            worst = fmax(worst, dev);
            if (t_stage1[d] < 0 && water_evap_ratio(w) < 0.9) { /* end of the constant-rate stage */
                t_stage1[d] = k * 0.1;
                evap_stage1[d] = water_evaporated(w);
            }
        }
        printf("d_g = %.3f mm: max |column + evaporated - initial| / initial = %.3g; E/E_p < 0.9 from t = %.1f h "
               "(evaporated %.4f kg/m^2); mass_norm(200 h) = %.6f\n",
               dgs[d], worst, t_stage1[d], evap_stage1[d], water_mass_norm(w));
        CHECK(worst <= 1e-10, "budget d_g = %g: %g", dgs[d], worst);
        CHECK(water_evaporated(w) > 0.1 * M0, "d_g = %g: water did evaporate (%g kg/m^2)", dgs[d], water_evaporated(w));
        water_free(w);
    }
    /* paper: the larger d_g, the more water evaporates in the constant-rate stage */
    for (int d = 0; d + 1 < 4; d++)
        CHECK(evap_stage1[d] > evap_stage1[d + 1], "stage-1 evaporation: d_g = %g gives %g <= %g for d_g = %g", dgs[d],
              evap_stage1[d], evap_stage1[d + 1], dgs[d + 1]);
    p.water.d_g = 0.05;

    /* --- the evaporation law at t = 0 and its SI conversion --- */
    {
        water_model *w = make(&p);
        campbell c;
        campbell_init(&c, &p.water);
        double h0 = campbell_h(&c, c.psi_m0);
        CHECK_CLOSE(water_h_top(w), h0, 1e-15, 0);
        CHECK_CLOSE(water_evap_rate(w), E_P_SI * (h0 - 0.5) / (1 - 0.5), 1e-14, 0);
        CHECK_CLOSE(water_evap_ratio(w), (h0 - 0.5) / 0.5, 1e-14, 0);
        CHECK_CLOSE(water_mass_norm(w), 1.0, 1e-15, 0);
        /* cannot go back in time */
        df_error e;
        advance(w, 1.0);
        CHECK(water_advance(w, 0.5, &e) == DF_EINPUT, "backwards advance rejected");
        water_free(w);
    }

    /* --- limit: air in equilibrium with the saturated surface (h_a = h(psi_m0)):
     *     E = 0, nothing evaporates, the column keeps its water --- */
    {
        df_params q = p;
        campbell c;
        campbell_init(&c, &q.water);
        q.water.h_a = campbell_h(&c, c.psi_m0);
        water_model *w = make(&q);
        double M0 = water_initial_mass(w);
        for (int k = 1; k <= 100; k++)
            advance(w, k * 2.0);
        CHECK(water_evap_rate(w) == 0.0, "E = %g", water_evap_rate(w));
        CHECK(fabs(water_evaporated(w)) <= 1e-15 * M0, "evaporated %g", water_evaporated(w));
        CHECK_CLOSE(water_column_mass(w), M0, 1e-14, 0);
        CHECK_CLOSE(water_mass_norm(w), 1.0, 1e-14, 0);
        water_free(w);
    }

    /* --- stage 1 (t = 10 h): J_L nearly linear in z, from -E at the top to 0 at the bottom;
     *     vapour flux negligible --- */
    {
        water_model *w = make(&p);
        for (int k = 1; k <= 100; k++)
            advance(w, k * 0.1);
        double E = water_evap_rate(w), worst = 0, worst_v = 0;
        CHECK(E > 0.999 * E_P_SI, "stage 1: E = %g close to E_p", E);
        for (int Z = 0; Z <= p.lattice.N_z; Z++) {
            water_node s;
            water_node_state(w, Z, &s);
            double lin = -E * (1.0 - s.z_cm / 2.5);
            worst = fmax(worst, fabs(s.J_L - lin) / E);
            worst_v = fmax(worst_v, fabs(s.J_V) / E);
        }
        printf("stage 1 (10 h): max |J_L - (-E)(1 - z/L)| / E = %.3g, max |J_V| / E = %.3g\n", worst, worst_v);
        CHECK(worst < 2e-3, "J_L linear: %g", worst);
        CHECK(worst_v < 1e-5, "J_V negligible: %g", worst_v);
        /* theta_L decreases uniformly in stage 1 */
        const double *th = water_theta_nodes(w);
        CHECK(th[p.lattice.N_z] - th[0] < 0.01, "uniform: %g .. %g", th[0], th[p.lattice.N_z]);
        water_free(w);
    }

    /* --- fluxes against D_L (eqnDL): J_L + J_V = -D_L dtheta/dz at interior nodes (fine grid, 100 h) --- */
    {
        df_params q = p;
        q.water.refine = 8;
        q.time.t_end_h = 100;
        water_model *w = make(&q);
        for (int k = 1; k <= 100; k++)
            advance(w, k * 1.0);
        const double *th = water_fine_theta(w);
        double dz = 0.025 / (q.lattice.N_z * q.water.refine), worst = 0;
        for (int Z = 1; Z < q.lattice.N_z; Z++) {
            water_node s;
            water_node_state(w, Z, &s);
            int i = Z * q.water.refine;
            double grad = (th[i + 1] - th[i - 1]) / (2 * dz);
            double J = s.J_L + s.J_V, scale = fmax(fabs(J), 1e-3 * E_P_SI);
            worst = fmax(worst, fabs(J + s.D_L * grad) / scale);
        }
        printf("100 h, refine 8: max |J + D_L dtheta/dz| / |J| = %.3g\n", worst);
        CHECK(worst < 0.02, "flux vs D_L: %g", worst);
        water_free(w);
    }

    /* --- deterministic replay: the trajectory does not depend on the output times --- */
    {
        water_model *a = make(&p), *b = make(&p), *c = make(&p);
        for (int k = 1; k <= 300; k++)
            advance(a, k * 0.1);
        advance(b, 30.0);
        for (int k = 1; k <= 30; k++)
            advance(c, k * 1.0);
        int n = water_fine_nodes(a);
        CHECK(memcmp(water_fine_theta(a), water_fine_theta(b), sizeof(double) * (size_t)n) == 0,
              "dt steps vs one call: bit-identical theta");
        CHECK(memcmp(water_fine_theta(a), water_fine_theta(c), sizeof(double) * (size_t)n) == 0,
              "0.1 h vs 1 h outputs: bit-identical theta");
        CHECK(water_evaporated(a) == water_evaporated(b), "bit-identical evaporation");
        water_free(a);
        water_free(b);
        water_free(c);
    }

    /* --- invalid parameters are refused by water_create --- */
    {
        df_params q = p;
        q.water.d_g = -1;
        water_model *w = NULL;
        df_error e;
        CHECK(water_create(&q, &w, &e) == DF_EINPUT && w == NULL && strstr(e.msg, "d_g"), "bad d_g: %s", e.msg);
    }
    CHECK_DONE("test_water");
}
