/* fracture.h — the paper's breaking rule and cascade (Sec. II.A, II.D steps 3-5):
 * a spring whose force exceeds F_c breaks irreversibly; while any does, the single
 * most loaded one breaks (ties: lowest spring id) and the network re-equilibrates.
 * Keeps a cache of every spring's force k(|r|-a) (eq. 3) and every node's residual
 * |F_alpha|, a priority structure over the forces, and the local-window solver
 * logic that makes one break cost milliseconds (docs/fracture.md). */
#ifndef DF_FRACTURE_H
#define DF_FRACTURE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "core/error.h"
#include "core/params.h"
#include "lattice/lattice.h"
#include "solve/relax.h"

typedef struct frac_options {
    break_mode mode;   /* tension: k(|r|-a) > F_c; magnitude: |k(|r|-a)| > F_c */
    relax_mode relax;  /* RELAX_FAST (bounded force error) | RELAX_CERTIFIED (local windows + gap rule) |
                        * RELAX_EXACT (global to tol_force per break) */
    stop_rule stop;    /* STOP_ENERGY (paper's rule) forces the global path with the energy criterion */
    double F_c;        /* critical force (lattice units) */
    double tol_force;  /* certification tolerance: max |F_alpha| */
    double tol_energy; /* relative energy change for STOP_ENERGY */
    long max_iter;     /* cap of one solve */
    double safety_c;   /* certified: decision accepted when max residual <= max(tol_force, safety_c * gap) */
    double tol_decision; /* fast: bound on the force error of the springs a decision reads, x F_c */
    double amp_global; /* fast: force error <= amp_global x the residual a global solve left (kappa_g) */
    double amp_shell;  /* fast: ... + amp_shell x max over tiles of residual x decay(distance) */
    double amp_period; /* fast, periodic lattices: ... + amp_period x the periods' residual (lattice_period_residual) */
    double decay_len;  /* fast: decay(d) = (1 + d / decay_len)^-decay_pow, d in nodes */
    double decay_pow;
    double depth_gain; /* fast: the shell term x min(depth_cap, 1 + depth_gain x the tile layer Z/4 of the spring) */
    double depth_cap;
    int fast_window0;  /* fast: half-width of the window solved after a break */
    double fast_window_min; /* fast: windows up to max(this many nodes, window_max_frac) before a global solve */
    int fast_fix_max;  /* fast: fixing windows per decision before a global solve */
    double fast_box_frac; /* fast: windows solved to max(tol_force, fast_box_frac x eps / amp_shell) */
    int window0;       /* initial half-width of the local window around a broken spring (nodes) */
    double window_max_frac; /* a window larger than this fraction of the nodes is replaced by a global solve */
    int verify;        /* 1: after every accepted fast/certified decision, check it against an exact global solve */
    FILE *verify_dump; /* fast + verify: one calibration line per checked spring near the threshold (bench_fast_verify) */
    int check_energy;  /* 1: record energy before each break and after its re-equilibration */
    relax_method method; /* solver of every solve: RELAX_METHOD_FAST (default) | RELAX_METHOD_CG (the paper's
                          * Polak-Ribiere CG, for the energy-rule comparison in bench/) */
    long box_max_iter;   /* cap of one window solve (0: max_iter); tests set 1 to make windows fail */
} frac_options;

/* Fill defaults from the run parameters (safety_c = 0.1, window0 = 3, window_max_frac = 0.1,
 * and the fast rule's amplifications, docs/fracture.md). */
void frac_options_from_params(frac_options *o, const df_params *p);

typedef struct frac_stats {
    long breaks;            /* springs broken by cascades */
    long relax_box;         /* local-window solves */
    long relax_global;      /* global solves inside cascades (exact path: one per break) */
    long window_grows;      /* windows enlarged because their boundary residual was too large */
    long iterations;        /* solver iterations summed over cascade solves */
    long inner_global;      /* inner PCG iterations summed over the global solves in cascades */
    long verify_checks;     /* decisions checked against an exact solve (verify = 1) */
    long verify_mismatch;   /* ... of which the exact solve picked another spring or yes/no */
    double verify_max_amp;  /* max over checks of max|f_exact - f_fast| / max residual */
    double verify_max_ratio;/* fast: max over checks and springs within 0.3 F_c of the decision's threshold
                             * of |f_exact - f_fast| / error estimate (a diagnostic) */
    double verify_max_ratio_comp; /* ... over the springs within 3 tol_decision F_c of it, where it decides */
    double verify_max_err;  /* fast: max |f_exact - f_fast| over those springs (lattice units) */
    long verify_tol_viol;   /* fast: decisions wrong by more than the stated bound (see docs/fracture.md) */
    long tile_fixes;        /* fast: window solves that reduce the error estimate near a competitor */
    long global_need;       /* fast: global solves because the residual a global solve left was too large */
    long global_cap;        /* fast: ... because eight fixing windows did not suffice */
    long global_size;       /* fast: ... because the fixing window would have been too large */
    long energy_checks;     /* breaks with energies recorded (check_energy = 1) */
    long energy_violations; /* ... where E(after break + relax) >= E(before) */
    long window_failures;   /* window solves that did not converge, finished by a global solve instead */
    double wall_box, wall_global, wall_scan; /* seconds in window solves, global solves, force/residual scans */
    double wall_global_cascade; /* seconds in the global solves of cascades (part of wall_global) */
} frac_stats;

typedef struct frac_state frac_state;

int frac_create(lattice *lat, relax_solver *solver, const frac_options *opt, frac_state **out, df_error *e);
void frac_free(frac_state *f);

/* Recompute every spring force and node residual from the lattice (after the
 * positions, theta or broken flags were changed from outside). */
void frac_refresh(frac_state *f);

/* Global re-equilibration (relax_solve) to the configured stopping rule with
 * tolerance tol (force rule) and full refresh. st may be NULL. */
int frac_relax_global(frac_state *f, double tol, relax_stats *st, df_error *e);

/* Called for every break, before the spring is cut: sid, its signed force
 * k(|r|-a) in the decision state. Nonzero return aborts the cascade. */
typedef int (*frac_break_fn)(void *ctx, size_t sid, double force, df_error *e);

/* The cascade from an equilibrium state (call frac_relax_global first): while
 * the most loaded spring exceeds F_c, break it and re-equilibrate. On return no
 * spring exceeds F_c and max residual <= tol_force (force rule). *n_breaks gets
 * the number of breaks. */
int frac_cascade(frac_state *f, frac_break_fn on_break, void *ctx, long *n_breaks, df_error *e);

/* Called after each break of a cascade and the window (or global) solve that follows
 * it: there the cascade's whole state is the lattice (positions, periods, broken flags,
 * rest lengths) plus frac_cascade_save's, so a checkpoint can be taken and a resume
 * continue the cascade bit for bit. A nonzero return ends the cascade with that code. */
typedef int (*frac_pause_fn)(void *ctx, df_error *e);
void frac_set_pause(frac_state *f, frac_pause_fn fn, void *ctx);

/* The cascade state that is not a function of the lattice: the cached node gradients
 * (3 n_nodes: window solves leave their own gradient there, not a recomputation),
 * FRAC_CASCADE_NSCAL scalars (R_bg; periodic: the moments, the seam springs' dE/dL, G0
 * and the verify mode's copy) and FRAC_CASCADE_NINT integers (the loop's memory:
 * certified window, last break, fast fixing tile, source, margin, count; -1 = none).
 * frac_cascade_restore takes them back after the lattice was restored (forces, residuals
 * and every maximum are recomputed from them exactly) and makes the next frac_cascade
 * continue the cascade instead of starting one. DF_EINPUT for values out of range. */
#define FRAC_CASCADE_NSCAL 9
#define FRAC_CASCADE_NINT 13
const double *frac_cascade_gradient(const frac_state *f);
void frac_cascade_save(const frac_state *f, double scal[FRAC_CASCADE_NSCAL], int64_t ints[FRAC_CASCADE_NINT]);
int frac_cascade_restore(frac_state *f, const double *grad, const double *scal, const int64_t *ints, df_error *e);

/* Break metric of a spring (tension: signed force; magnitude: |force|; 0 for
 * invalid or broken slots, which therefore never exceed F_c > 0), from the cache. */
double frac_metric(const frac_state *f, size_t sid);
/* Cached signed force of spring sid. */
double frac_force(const frac_state *f, size_t sid);
/* The cached node residual |F_alpha| of node a (tests: the caches against a fresh evaluation). */
double frac_residual(const frac_state *f, size_t node);
/* Cached dE/dx of a node (3 values; |.| = frac_residual): what fast windows start from. */
const double *frac_gradient(const frac_state *f, size_t node);
/* Most loaded spring (ties: lowest id) and its metric; SIZE_MAX if none. */
size_t frac_top(const frac_state *f, double *metric);
/* fast: the tolerance a step's global solve needs for the decisions that follow it,
 * from the most loaded spring of the previous step (cache): far below F_c a loose
 * equilibrium decides "no break" as well as a tight one. tol_force otherwise. */
double frac_step_tolerance(const frac_state *f);
/* Max node residual |F_alpha| (cache). */
double frac_max_residual(const frac_state *f);
const frac_stats *frac_get_stats(const frac_state *f);
void frac_reset_stats(frac_state *f);

/* Break springs directly (initial damage at t = 0), with refresh of the touched
 * forces. No re-equilibration. */
void frac_break_now(frac_state *f, size_t sid);

#endif
