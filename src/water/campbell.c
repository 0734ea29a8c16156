/* campbell.c — Campbell's constitutive relations (Sec. II.B): eqndg, eqnB,
 * eqnKl, eqnPm, Kelvin, eqnrhoV, k_V, f of eqnP, g and D_L of eqnC/eqnDL,
 * the conserved density u and its Newton inversion theta_L(u). SI units. */
#include "campbell.h"

#include <math.h>

void campbell_init(campbell *c, const water_params *w)
{
    c->rho_L = w->rho_L;
    c->rho_V0 = w->rho_V0;
    c->theta_S = w->theta_S;
    c->Mw_RT = (w->M_w * 1e-3) / (w->R * w->T);
    c->DV_eps = w->D_V * w->eps_V;
    c->psi_m0 = -0.5 / sqrt(w->d_g);          /* eqndg, d_g in mm */
    c->k_L0 = 1.0e-3 / (c->psi_m0 * c->psi_m0);
    c->b = -2.0 * c->psi_m0 + 0.2 * w->sigma_g; /* eqnB */
    c->phi0 = -c->b * c->psi_m0 * c->k_L0 / (c->b + 3.0);
}

double campbell_psi_m(const campbell *c, double theta_L)
{
    return c->psi_m0 * pow(theta_L / c->theta_S, -c->b);
}

double campbell_theta_of_psi(const campbell *c, double psi_m)
{
    return c->theta_S * pow(psi_m / c->psi_m0, -1.0 / c->b);
}

double campbell_k_L(const campbell *c, double theta_L)
{
    return c->k_L0 * pow(theta_L / c->theta_S, 2.0 * c->b + 3.0);
}

double campbell_h(const campbell *c, double psi_m) { return exp(c->Mw_RT * psi_m); }

double campbell_rho_V(const campbell *c, double psi_m) { return c->rho_V0 * campbell_h(c, psi_m); }

double campbell_k_V(const campbell *c, double theta_L, double psi_m)
{
    return c->DV_eps * (c->theta_S - theta_L) * campbell_rho_V(c, psi_m) * c->Mw_RT;
}

double campbell_u(const campbell *c, double theta_L)
{
    double psi = campbell_psi_m(c, theta_L);
    return c->rho_L * theta_L + campbell_rho_V(c, psi) * (c->theta_S - theta_L);
}

double campbell_du_dtheta(const campbell *c, double theta_L)
{
    double psi = campbell_psi_m(c, theta_L), rho_V = campbell_rho_V(c, psi);
    return c->rho_L - rho_V + (c->theta_S - theta_L) * rho_V * c->Mw_RT * (-c->b * psi / theta_L);
}

double campbell_g(const campbell *c, double theta_L)
{
    double psi = campbell_psi_m(c, theta_L), rho_V = campbell_rho_V(c, psi);
    return -(rho_V / c->rho_L) * (1.0 + c->b * psi * c->Mw_RT * (c->theta_S - theta_L) / theta_L);
}

double campbell_f(const campbell *c, double psi_m)
{
    double rho_V = campbell_rho_V(c, psi_m);
    double theta_G = c->theta_S - campbell_theta_of_psi(c, psi_m);
    return (c->rho_L - rho_V) * c->theta_S / (-c->b * psi_m) * pow(c->psi_m0 / psi_m, 1.0 / c->b) +
           c->Mw_RT * rho_V * theta_G;
}

double campbell_D_L(const campbell *c, double theta_L)
{
    double psi = campbell_psi_m(c, theta_L);
    return -c->b * psi * (campbell_k_L(c, theta_L) + campbell_k_V(c, theta_L, psi)) / theta_L;
}

double campbell_phi(const campbell *c, double theta_L)
{
    return c->phi0 * pow(theta_L / c->theta_S, c->b + 3.0);
}

void campbell_eval(const campbell *c, double theta_L, campbell_state *s)
{
    double x = theta_L / c->theta_S;
    double sb = exp(-c->b * log(x)); /* x^-b */
    double x3 = x * x * x;
    s->theta_L = theta_L;
    s->psi_m = c->psi_m0 * sb;
    s->h = exp(c->Mw_RT * s->psi_m);
    s->rho_V = c->rho_V0 * s->h;
    s->k_L = c->k_L0 * x3 / (sb * sb); /* x^(2b+3) */
    s->phi = c->phi0 * x3 / sb;        /* x^(b+3) */
}

int campbell_theta_from_u(const campbell *c, double u, double *theta_L)
{
    if (!(u > 0.0) || !isfinite(u))
        return DF_ENUM;
    double th = u / c->rho_L; /* u(th) >= u for th <= theta_S: start above the root */
    for (int it = 0; it < 50; it++) {
        double x = th / c->theta_S;
        double psi = c->psi_m0 * exp(-c->b * log(x));
        double rho_V = c->rho_V0 * exp(c->Mw_RT * psi);
        double theta_G = c->theta_S - th;
        double res = c->rho_L * th + rho_V * theta_G - u;
        double du = c->rho_L - rho_V + theta_G * rho_V * c->Mw_RT * (-c->b * psi / th);
        double step = res / du;
        double next = th - step;
        if (!(next > 0.0))
            next = 0.5 * th; /* safeguard: stay in the domain */
        if (fabs(next - th) <= 4e-16 * th) {
            *theta_L = next;
            return DF_OK;
        }
        th = next;
    }
    return DF_ENUM;
}
