/* relax_impl.h — internals of the equilibrium solver shared by relax.c (CG)
 * and newton.c (Newton-Krylov with a multigrid preconditioner). */
#ifndef DF_RELAX_IMPL_H
#define DF_RELAX_IMPL_H

#include "solve/region.h"
#include "solve/relax.h"

struct mg_hier;

struct relax_solver {
    struct lattice *L;
    size_t n3;                       /* 3n: the positions */
    size_t ndof;                     /* the unknowns: 3n, + 2 periods on periodic lattices (lattice_n_dof) */
    double psc[2];                   /* periodic CG: scale of the reduced period unknowns (relax.c) */
    double *g, *gt, *d, *x0;         /* CG work vectors (ndof) */
    float *bw;                       /* window inner CG vectors (boxnewton.c; grown to the largest window) */
    size_t bw_cap;                   /* floats in bw */
    float *nr, *nz, *np, *nq, *nd;   /* Newton inner CG vectors (ndof: 3n by component, then the periods) */
    float *nv;                       /* periodic: the inner CG's T q (ndof; newton.c) */
    double pinv[4];                  /* periodic: inverse of the periods' 2x2 block of the reduced Hessian */
    double *ndx;                     /* the Newton step (ndof, node by node, then the periods) */
    float *hblk;                     /* Hessian blocks frozen per Newton step (lattice_hess_blocks) */
    struct mg_hier *mg;              /* multigrid preconditioner, keyed on the broken set */
    long last_inner;                 /* inner CG iterations of the last solve */
    double prof[4];                  /* last FAST solve: seconds in mg_update, V-cycles, H v, line-search gradients */
    /* periodic lattices: window solves run on the window's free lattice (lattice_window.c,
     * relax.c's solve_window), with a solver of their own whose vectors hold cap doubles */
    struct lattice *win_L;
    struct relax_solver *win;
    size_t cap;                      /* window solvers: doubles per vector g, gt, d, x0, g0 */
    double *g0;                      /* window solvers: the start gradient gathered from the caller's */
};

/* periodic: a[k] = sum_i (X_i / n_x, Y_i / n_y)_k dE/dx_i,k over the nodes (g node by
 * node): the positions' share of the periods' gradient in the reduced coordinates. */
void relax_period_moments(const relax_solver *s, const double *g, double a[2]);
int relax_cg_region(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e);
/* Newton-CG on the free nodes of a window (boxnewton.c); nonlinear CG fallback. */
int relax_newton_box(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e);
int relax_newton_region(relax_solver *s, const region *R, const relax_options *opt, relax_stats *st, df_error *e);
/* The FAST method's workspace (Newton vectors, Hessian blocks, multigrid storage):
 * allocated once, by relax_create; idempotent. */
int newton_prepare(relax_solver *s, df_error *e);
void newton_free(relax_solver *s);
int relax_stop_energy(double E_new, double E_old, double tol);

#endif
