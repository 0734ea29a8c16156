/* relax.h — equilibrium of the spring network: minimise the elastic energy
 * (eqnEne) until max |F_alpha| <= tol (or the paper's relative-energy rule).
 * A relax_solver is created once per lattice and reused: it keeps work vectors
 * and its preconditioner across calls and across breaks (warm starts). */
#ifndef DF_RELAX_H
#define DF_RELAX_H

#include "core/error.h"
#include "lattice/lattice.h"

typedef struct relax_stats {
    double energy;        /* lattice units */
    double max_residual;  /* max |F_alpha| at exit */
    long iterations;
    long gradient_evals;
    double seconds;
} relax_stats;

typedef enum { RELAX_METHOD_FAST = 0, RELAX_METHOD_CG = 1 } relax_method;

typedef struct relax_options {
    relax_method method;  /* FAST: preconditioned/accelerated; CG: plain Polak-Ribiere reference */
    stop_rule stop;       /* STOP_FORCE or STOP_ENERGY */
    double tol_force;     /* for STOP_FORCE */
    double tol_energy;    /* for STOP_ENERGY: relative energy change */
    long max_iter;
    int box_newton;       /* FAST method, windows: Newton-CG (boxnewton.c) instead of nonlinear CG */
    const double *g_start; /* box_newton windows: dE/dx of the box nodes at the start (lattice layout,
                            * e.g. the caller's cache of the current gradient), NULL: evaluated */
} relax_options;

typedef struct relax_solver relax_solver;

int relax_create(lattice *lat, relax_solver **out, df_error *e);
void relax_free(relax_solver *s);

/* Global equilibrium from the current positions. */
int relax_solve(relax_solver *s, const relax_options *opt, relax_stats *st, df_error *e);

/* Relax only nodes with lo[i] <= coordinate <= hi[i] (node indices, clipped to
 * the lattice); all other nodes stay fixed. Same stopping rule, evaluated on
 * the free nodes. Periodic lattices: x and y are unwrapped coordinates, and a box
 * that lattice_window_fits may pass the seam (it is solved on its own free lattice,
 * lattice_window.c); the periods stay fixed. */
int relax_solve_box(relax_solver *s, const int lo[3], const int hi[3], const relax_options *opt, relax_stats *st,
                    df_error *e);

/* Tell the solver a spring broke (e.g. to update a preconditioner). */
void relax_notify_break(relax_solver *s, size_t sid);

/* ---- additions ------------------------------------------------------------
 * relax_solve / relax_solve_box return DF_OK when the stopping rule is met,
 * DF_ENUM (stats still filled) when max_iter is reached, the line search stalls
 * above tol_force, or a NaN appears. Positions are updated in place
 * (lattice_positions). st->energy: total energy for relax_solve; for
 * relax_solve_box the energy of the springs touching the box only (NaN when g_start
 * was given and the box needed no step). */

/* Options from df_params: method FAST, elastic.stop/tol_force/tol_energy/max_iter. */
void relax_options_from_params(const df_params *p, relax_options *opt);

/* max |F_alpha| over the nodes of a box at the current positions, using the
 * solver's scratch (no allocation; cost ~ box volume). */
double relax_max_residual_box(relax_solver *s, const int lo[3], const int hi[3]);

/* dE/dr (lattice_n_dof: periodic, then dE/dL_x, dE/dL_y) at the positions the last relax_solve ended at; after
 * relax_solve_box only the box entries are meaningful. */
const double *relax_gradient(const relax_solver *s);

/* FAST method: rebuild the multigrid preconditioner on the Gauss-Newton Hessian at
 * the current positions (instead of the reference stiffness K0); later breaks are
 * followed incrementally. For cracked lattices, whose springs have turned away
 * from their reference directions (mg.h). */
int relax_refresh_preconditioner(relax_solver *s, df_error *e);
/* The zero-energy modes removed from Newton steps: 6 (translations, rotations
 * about the centroid) on free lattices, 3 (translations) on periodic ones; mode k
 * at positions x into m (lattice_n_dof values). */
int relax_n_rigid_modes(const lattice *lat);
void relax_rigid_mode(const lattice *lat, const double *x, int k, double *m);
/* The geometry of the last refresh (3n positions, LAT_NDIR x N_z+1 rest lengths;
 * *n_rest set), NULLs before the first: what a checkpoint stores. */
void relax_preconditioner_geometry(const relax_solver *s, const double **x, const double **rest, size_t *n_rest);
/* A refresh at a stored geometry (a resume): the same preconditioner, bit for bit,
 * as the one the uninterrupted run holds for the lattice's broken set (mg.h). */
int relax_restore_preconditioner(relax_solver *s, const double *x, const double *rest, df_error *e);
/* FAST method diagnostics: inner (preconditioned CG) iterations of the last solve. */
long relax_last_inner_iterations(const relax_solver *s);
/* FAST method: wall seconds of the last global solve in [0] preconditioner update,
 * [1] V-cycles, [2] Hessian-vector products, [3] line-search gradients. */
void relax_last_profile(const relax_solver *s, double t[4]);

#endif
