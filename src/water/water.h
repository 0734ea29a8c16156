/* water.h — the paper's water-content field (Sec. II.B): Campbell's model in
 * depth z, eq. (eqnP) with the humidity-dependent evaporation at the top and no
 * flux at the bottom. Finite volumes in the conserved density
 * u = rho_L theta_L + rho_V theta_G on the lattice nodes z = Z L_z/N_z
 * (node-centred, half cells at top and bottom; refine k = k-times finer grid),
 * adaptive BDF time integration (SUNDIALS CVODE) inside each coupling step.
 * The water field does not depend on the cracks (the paper's assumption), so a
 * run can always replay it deterministically from t = 0. */
#ifndef DF_WATER_H
#define DF_WATER_H

#include <stdio.h>

#include "core/error.h"
#include "core/params.h"

typedef struct water_model water_model;

/* Everything a profile row reports at one lattice node (SI units). */
typedef struct water_node {
    double z_cm, theta_L, psi_m, h, J_L, J_V, D_L, k_L, k_V;
} water_node;

int water_create(const df_params *p, water_model **out, df_error *e);
void water_free(water_model *w);

/* Integrate from the current time to t_h (hours). */
int water_advance(water_model *w, double t_h, df_error *e);

double water_time_h(const water_model *w);
/* theta_L at the lattice nodes Z = 0..N_z (N_z+1 values, sampled from the fine grid). */
const double *water_theta_nodes(const water_model *w);
/* Node quantities at lattice node Z. */
void water_node_state(const water_model *w, int Z, water_node *out);

double water_mass_norm(const water_model *w);     /* int theta_L/theta_S dz / L_z */
double water_evap_rate(const water_model *w);     /* E [kg m^-2 s^-1] */
double water_evap_ratio(const water_model *w);    /* E/E_p */
double water_h_top(const water_model *w);
double water_evaporated(const water_model *w);    /* cumulative loss [kg m^-2] */
double water_column_mass(const water_model *w);   /* int u dz [kg m^-2] */
double water_initial_mass(const water_model *w);  /* int u dz at t = 0 [kg m^-2] */
/* The fine grid (N_z*refine + 1 nodes, spacing L_z/(N_z*refine)) and its theta_L. */
int water_fine_nodes(const water_model *w);
const double *water_fine_theta(const water_model *w);
/* Integrator work so far (CVODE steps and right-hand-side evaluations). */
void water_stats(const water_model *w, long *steps, long *rhs_evals);

/* Recorder: writes DIR/water_mass.tsv (every call) and DIR/water_profiles.tsv
 * (at multiples of water.profile_every_h). Used by 'water' and by 'run', so
 * both produce identical files. */
typedef struct water_recorder water_recorder;
int water_recorder_create(const char *dir, const df_params *p, water_recorder **out, df_error *e);
/* Record the state after a step (call at t = 0 too). */
int water_recorder_step(water_recorder *r, const water_model *w, df_error *e);
int water_recorder_close(water_recorder *r, df_error *e); /* flush + close + free; reports write errors */

#endif
