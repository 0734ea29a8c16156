/* test_water_conv.c — grid convergence of the finite-volume water solver (eqnP):
 * water.refine = 1, 4, 16 at t = 100 h (stage 3, d_g = 0.05 mm). Reports the
 * observed order p = log(|q1 - q4| / |q4 - q16|) / log 4 of the normalised mass,
 * of theta_L at the drying front (z = 0.4 cm) and of the evaporation rate. */
#include <math.h>

#include "check.h"
#include "water/water.h"

typedef struct result {
    double mass, theta_front, evap;
} result;

static int solve(int refine, result *r)
{
    df_params p;
    params_default(&p);
    p.water.refine = refine;
    water_model *w = NULL;
    df_error e;
    if (water_create(&p, &w, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    for (int k = 1; k <= 1000; k++)
        if (water_advance(w, k * 0.1, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            water_free(w);
            return 1;
        }
    r->mass = water_mass_norm(w);
    r->theta_front = water_theta_nodes(w)[8]; /* z = 8 * 2.5/50 = 0.4 cm */
    r->evap = water_evap_ratio(w);
    water_free(w);
    return 0;
}

static void order(const char *name, double q1, double q4, double q16)
{
    double d1 = fabs(q1 - q4), d2 = fabs(q4 - q16), p = log(d1 / d2) / log(4.0);
    printf("%-22s refine 1: %.10f  4: %.10f  16: %.10f  |q1-q4| = %.3g  |q4-q16| = %.3g  observed order %.2f\n", name,
           q1, q4, q16, d1, d2, p);
    CHECK(d2 < 0.5 * d1, "%s converging: |q4-q16| = %g vs |q1-q4| = %g", name, d2, d1);
    CHECK(p > 1.0, "%s: observed order %g", name, p);
}

int main(void)
{
    result r1, r4, r16;
    CHECK(solve(1, &r1) == 0 && solve(4, &r4) == 0 && solve(16, &r16) == 0, "solves");
    if (check_failures)
        CHECK_DONE("test_water_conv");
    order("mass_norm(100 h)", r1.mass, r4.mass, r16.mass);
    order("theta_L(0.4 cm, 100 h)", r1.theta_front, r4.theta_front, r16.theta_front);
    order("E/E_p(100 h)", r1.evap, r4.evap, r16.evap);
    CHECK_DONE("test_water_conv");
}
