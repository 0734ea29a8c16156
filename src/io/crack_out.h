/* crack_out.h — the coupled run's tab-separated outputs: cracks.tsv (one row per
 * break), depth_stats.tsv (per layer and output time: the data behind the paper's
 * Figs. crack_t, crack_water, crack_d), front.tsv (J_V = J_L drying front per
 * output time) and the per-spring/per-node snapshots behind Figs. typical, force. */
#ifndef DF_CRACK_OUT_H
#define DF_CRACK_OUT_H

#include <stdio.h>

#include "core/error.h"
#include "fracture/fracture.h"
#include "lattice/lattice.h"
#include "water/water.h"

#define CRACKS_HEADER "t_h\tstep\tX\tY\tZ\tdX\tdY\tdZ\tforce_over_Fc\n"
#define DEPTH_HEADER "t_h\tZ\tz_cm\tbroken_cum\tbroken_interval\tenergy\tdtheta_dz\ttheta_L\n"
#define FRONT_HEADER "t_h\tz_front_cm\tbroken_total\tenergy\tmax_residual\n"

/* One row of cracks.tsv for spring sid broken at (t_h, step) under force. */
int crack_out_break(FILE *f, const lattice *lat, size_t sid, double t_h, long step, double force_over_Fc);

/* Depth where |J_V| = |J_L| (linear interpolation between nodes; 0 while the
 * liquid flux dominates at the top, L_z if the vapour flux dominates everywhere). */
double crack_out_front_cm(const water_model *w, int N_z, double L_z);

/* dtheta_L/dz [cm^-1] per node Z (central differences, one-sided at the ends). */
void crack_out_dtheta_dz(const double *theta, int N_z, double L_z, double *out);

/* Snapshot at t: springs_<t>.tsv (springs with |force| >= thr_over_Fc*F_c, and all
 * broken ones) and nodes_<t>.tsv (every node: undeformed X Y Z, deformed x y z,
 * node energy). */
int crack_out_snapshot(const char *dir, double t_h, const lattice *lat, const frac_state *fr, double F_c,
                       double thr_over_Fc, df_error *e);

#endif
