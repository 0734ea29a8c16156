/* test_campbell.c — Campbell's constitutive relations (eqndg, eqnB, eqnKl, eqnPm,
 * Kelvin, eqnrhoV, k_V, eqnDL) against numbers evaluated independently (Python,
 * from the paper's formulas; snippet below), f(psi) of eqnP and g of eqnC against
 * finite-difference derivatives of the conserved density u, and theta_L(u). */
#include <math.h>

#include "check.h"
#include "water/campbell.h"

/* Reference values for d_g = 0.05 mm, Table I otherwise; computed with
 *   psi0=-0.5/sqrt(dg); kL0=1e-3/psi0**2; b=-2*psi0+0.2*sg; s=th/thS
 *   psi=psi0*s**(-b); kL=kL0*s**(2*b+3); h=exp(Mw*psi/(R*T)), Mw=0.018 kg/mol
 *   kV=DV*eps*(thS-th)*rho_V0*h*Mw/(R*T); DL=-b*psi*(kL+kV)/th; u=rhoL*th+rho_V0*h*(thS-th) */
typedef struct ref_row {
    double theta, psi, k_L, h, k_V, D_L, u;
} ref_row;

static const ref_row REF[] = {
    {0.25, -57.008297112462, 3.84621782394853e-08, 0.999578135250346, 5.18819647691003e-13, 4.09782366295597e-05,
     250.004248207075},
    {0.05, -105104.414479317, 9.05228222658789e-17, 0.459349945819546, 4.29156644763065e-13, 4.21574043015528e-06,
     50.0035140270855},
};

static double u_of_psi(const campbell *c, double psi) { return campbell_u(c, campbell_theta_of_psi(c, psi)); }

int main(void)
{
    df_params p;
    params_default(&p);
    p.water.d_g = 0.05;
    campbell c;
    campbell_init(&c, &p.water);

    /* material constants by hand: psi_m0 = -0.5/sqrt(0.05), k_L0 = 1e-3/5, b = 2*2.2360679775 + 0.2 */
    CHECK_CLOSE(c.psi_m0, -2.2360679774997897, 1e-15, 0);
    CHECK_CLOSE(c.k_L0, 2.0e-4, 1e-14, 0);
    CHECK_CLOSE(c.b, 4.6721359549995794, 1e-15, 0);
    CHECK_CLOSE(c.Mw_RT, 0.018 / (8.3 * 293.0), 1e-15, 0);

    for (size_t i = 0; i < sizeof REF / sizeof REF[0]; i++) {
        const ref_row *r = &REF[i];
        double psi = campbell_psi_m(&c, r->theta);
        CHECK_CLOSE(psi, r->psi, 1e-12, 0);
        CHECK_CLOSE(campbell_k_L(&c, r->theta), r->k_L, 1e-12, 0);
        CHECK_CLOSE(campbell_h(&c, psi), r->h, 1e-12, 0);
        CHECK_CLOSE(campbell_rho_V(&c, psi), 1.7e-2 * r->h, 1e-12, 0);
        CHECK_CLOSE(campbell_k_V(&c, r->theta, psi), r->k_V, 1e-12, 0);
        CHECK_CLOSE(campbell_D_L(&c, r->theta), r->D_L, 1e-12, 0);
        CHECK_CLOSE(campbell_u(&c, r->theta), r->u, 1e-14, 0);
        CHECK_CLOSE(campbell_theta_of_psi(&c, r->psi), r->theta, 1e-13, 0);
        /* the fast combined evaluation agrees with the separate functions */
        campbell_state s;
        campbell_eval(&c, r->theta, &s);
        CHECK_CLOSE(s.psi_m, r->psi, 1e-12, 0);
        CHECK_CLOSE(s.k_L, r->k_L, 1e-12, 0);
        CHECK_CLOSE(s.h, r->h, 1e-12, 0);
        CHECK_CLOSE(s.phi, campbell_phi(&c, r->theta), 1e-13, 0);
    }

    /* over the range of the runs, for all four paper diameters */
    const double dgs[] = {0.100, 0.050, 0.030, 0.010};
    for (int d = 0; d < 4; d++) {
        p.water.d_g = dgs[d];
        campbell_init(&c, &p.water);
        /* f(psi) of eqnP = du/dpsi (central difference, relative step 1e-5) */
        const double psis[] = {c.psi_m0 * 1.001, -10.0, -300.0, -5e3, -5e4, -2e5};
        for (int k = 0; k < 6; k++) {
            double psi = psis[k], dpsi = 1e-5 * fabs(psi);
            double fd = (u_of_psi(&c, psi + dpsi) - u_of_psi(&c, psi - dpsi)) / (2 * dpsi);
            CHECK_CLOSE(campbell_f(&c, psi), fd, 1e-7, 0);
        }
        for (double th = 0.01; th < 0.5; th += 0.03) {
            double dth = 1e-5 * th, psi = campbell_psi_m(&c, th);
            /* g of eqnC: rho_L (1 + g) = du/dtheta */
            double fd_u = (campbell_u(&c, th + dth) - campbell_u(&c, th - dth)) / (2 * dth);
            CHECK_CLOSE(c.rho_L * (1.0 + campbell_g(&c, th)), fd_u, 1e-9, 0);
            CHECK_CLOSE(campbell_du_dtheta(&c, th), fd_u, 1e-9, 0);
            CHECK(fabs(campbell_g(&c, th)) < 1e-3, "g = %g is small (paper: order 1e-4)", campbell_g(&c, th));
            /* D_L of eqnDL is the theta-diffusivity of the total flux: (k_L + k_V) dpsi/dtheta */
            double dpsi_dth = (campbell_psi_m(&c, th + dth) - campbell_psi_m(&c, th - dth)) / (2 * dth);
            CHECK_CLOSE(campbell_D_L(&c, th), (campbell_k_L(&c, th) + campbell_k_V(&c, th, psi)) * dpsi_dth, 1e-8, 0);
            /* Kirchhoff potential: dPhi/dtheta = k_L dpsi/dtheta */
            double dphi = (campbell_phi(&c, th + dth) - campbell_phi(&c, th - dth)) / (2 * dth);
            CHECK_CLOSE(dphi, campbell_k_L(&c, th) * dpsi_dth, 1e-8, 0);
        }
        /* theta_L(u) inverts u(theta_L) to round-off */
        for (double th = 1e-3; th <= 0.5; th *= 1.07) {
            double back = -1;
            int rc = campbell_theta_from_u(&c, campbell_u(&c, th), &back);
            CHECK(rc == DF_OK, "theta_from_u converged at theta = %g", th);
            CHECK_CLOSE(back, th, 1e-15, 0);
        }
        double back;
        CHECK(campbell_theta_from_u(&c, campbell_u(&c, 0.5), &back) == DF_OK && fabs(back - 0.5) <= 1e-15,
              "theta_S round trip");
        CHECK(campbell_theta_from_u(&c, -1.0, &back) == DF_ENUM, "u <= 0 rejected");
        CHECK(campbell_theta_from_u(&c, NAN, &back) == DF_ENUM, "NaN rejected");
    }
    CHECK_DONE("test_campbell");
}
