/* campbell.h — Campbell's constitutive relations of the water field (Sec. II.B),
 * in SI units: psi_m(theta_L) eqnPm with eqndg..eqnB, k_L eqnKl, Kelvin h,
 * rho_V eqnrhoV, k_V, f(psi_m) of eqnP, D_L eqnDL and g of eqnC, the conserved
 * density u = rho_L theta_L + rho_V theta_G and its inverse theta_L(u). */
#ifndef DF_CAMPBELL_H
#define DF_CAMPBELL_H

#include "core/error.h"
#include "core/params.h"

/* Material constants, converted to SI from the config units of Table I. */
typedef struct campbell {
    double rho_L;   /* [kg m^-3] */
    double rho_V0;  /* [kg m^-3] */
    double theta_S; /* [-] */
    double Mw_RT;   /* M_w/(R T) [kg J^-1] (M_w converted from g/mol to kg/mol) */
    double DV_eps;  /* D_V eps_V [m^2 s^-1] */
    double psi_m0;  /* eqndg: -0.5 d_g^-1/2 (d_g in mm) [J kg^-1] */
    double k_L0;    /* 1e-3 psi_m0^-2 [kg s m^-3] */
    double b;       /* eqnB: -2 psi_m0 + 0.2 sigma_g [-] */
    double phi0;    /* Kirchhoff potential Phi(theta) = phi0 (theta/theta_S)^(b+3) [kg m^-1 s^-1] */
} campbell;

/* All node quantities from theta_L (one log and two exp). */
typedef struct campbell_state {
    double theta_L, psi_m, h, rho_V, k_L, phi;
} campbell_state;

void campbell_init(campbell *c, const water_params *w);

double campbell_psi_m(const campbell *c, double theta_L);             /* eqnPm */
double campbell_theta_of_psi(const campbell *c, double psi_m);        /* inverse of eqnPm */
double campbell_k_L(const campbell *c, double theta_L);               /* eqnKl */
double campbell_h(const campbell *c, double psi_m);                   /* Kelvin */
double campbell_rho_V(const campbell *c, double psi_m);               /* eqnrhoV */
double campbell_k_V(const campbell *c, double theta_L, double psi_m); /* k_V after eqnP */
/* Conserved density u = rho_L theta_L + rho_V theta_G (eqnW + eqnV) [kg m^-3]. */
double campbell_u(const campbell *c, double theta_L);
/* du/dtheta_L = rho_L (1 + g(theta_L)) (eqnC). */
double campbell_du_dtheta(const campbell *c, double theta_L);
double campbell_g(const campbell *c, double theta_L); /* g of eqnC */
double campbell_f(const campbell *c, double psi_m);   /* f(psi_m) of eqnP = du/dpsi_m */
double campbell_D_L(const campbell *c, double theta_L); /* eqnDL [kg m^-1 s^-1] */
/* Kirchhoff potential: dPhi/dtheta = k_L dpsi_m/dtheta, so J_L = -dPhi/dz. */
double campbell_phi(const campbell *c, double theta_L);

void campbell_eval(const campbell *c, double theta_L, campbell_state *s);

/* theta_L from u by Newton's method (du/dtheta > rho_L - rho_V0 > 0), to
 * round-off. Returns DF_OK, or DF_ENUM for u <= 0 / no convergence. */
int campbell_theta_from_u(const campbell *c, double u, double *theta_L);

#endif
