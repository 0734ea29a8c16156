/* sim.h — the state of one coupled run (paper Sec. II.D: water step -> natural
 * lengths eqna0-eqna2 -> equilibrium eqnEne -> cascade of breaks), everything a
 * checkpoint must hold, and the time-loop API used by 'run', 'resume', 'ensemble'. */
#ifndef DF_SIM_H
#define DF_SIM_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

#include "core/error.h"
#include "core/params.h"
#include "core/progress.h"
#include "core/rng.h"
#include "fracture/fracture.h"
#include "lattice/lattice.h"
#include "solve/relax.h"
#include "water/water.h"

/* The frac_stats fields a checkpoint carries, as counters "frac_<field>" (in this order). */
#define SIM_FRAC_COUNTERS(X)                                                                                \
    X(breaks) X(relax_box) X(relax_global) X(window_grows) X(iterations) X(inner_global) X(tile_fixes)     \
    X(global_need) X(global_cap) X(global_size)

/* log lines of a run whose stderr is not a terminal: one per this many simulated hours */
#define SIM_LOG_EVERY_H 10.0

#define SIM_DIR_MAX 4096

/* Everything of a run. Fields marked [ckpt] are the state a checkpoint must
 * store (with the lattice positions + broken flags, the water model's state and
 * the RNG); [derived] are rebuilt from those; [runtime] are not state at all. */
struct sim {
    df_params p;              /* [ckpt] effective parameters (compare on resume) */
    char dir[SIM_DIR_MAX];    /* [runtime] output directory */

    long step;                /* [ckpt] completed coupling steps */
    long n_steps;             /* [derived] steps to t_end = ceil(t_end_h/dt_h) */
    double t_h;               /* [ckpt] simulated time of the current state = sim_time_of_step(step) */
    rng_state rng;            /* [ckpt] run.seed (used for the initial surface breaks) */

    lattice *lat;             /* [ckpt: positions + broken flags] theta re-set from the water field */
    relax_solver *solver;     /* [derived] created on lat */
    water_model *water;       /* [ckpt: its own state] (or replayed from t = 0: it ignores cracks) */
    water_recorder *wrec;     /* [runtime] writes water_mass.tsv / water_profiles.tsv */
    frac_state *frac;         /* [derived] force/residual caches: frac_refresh() after restoring lat */

    /* output files, their byte offsets at the last flush (sim_flush): a resume
     * truncates each file to its checkpointed offset and appends from there */
    FILE *f_cracks;           /* cracks.tsv */
    FILE *f_depth;            /* depth_stats.tsv */
    FILE *f_front;            /* front.tsv */
    long off_cracks, off_depth, off_front; /* [ckpt] */

    /* output schedule: indices of the next output (times = index * interval) */
    long next_stats;          /* [ckpt] next depth_stats row at t = next_stats * run.stats_every_h */
    int next_vtk;             /* [ckpt] index into p.run.vtk_times_h of the next snapshot */
    long next_ckpt;           /* [ckpt] next checkpoint at t = next_ckpt * run.checkpoint_every_h */
    double last_ckpt_wall;    /* [runtime] wall clock of the last checkpoint (progress_now) */
    double ckpt_t_h;          /* [runtime] simulated time of the checkpoint on disk (-1: none yet) */
    long test_stop_break;     /* [runtime] test hook DRYFRAC_STOP_AT_BREAK=n: raise *stop at the n-th cascade break */
    FILE *verify_dump;        /* [runtime] bench hook DRYFRAC_VERIFY_DUMP=FILE (with DRYFRAC_VERIFY=1): calibration lines */
    double test_slow_h;       /* [runtime] test hook DRYFRAC_SLOW_AFTER_H=h: 50 ms of wall time per step from h on (outputs unchanged; interrupt tests) */

    /* per-layer crack counters (layer of a spring = min(Z, Z+dZ), its upper end) */
    int n_layers;             /* [derived] N_z + 1 */
    long *layer_broken;       /* [ckpt] cumulative broken springs per layer (incl. initial) */
    long *layer_broken_last;  /* [ckpt] layer_broken at the previous depth_stats row */
    double *work_layer;       /* [runtime] N_z+1 scratch (energies) */

    /* counters */
    long n_initial;           /* [ckpt] springs broken at t = 0 */
    long n_breaks;            /* [ckpt] springs broken by cascades */
    long n_relax_step;        /* [ckpt] step re-equilibrations (one per step) */
    long step_iterations;     /* [ckpt] solver iterations of the step solves */
    long max_cascade;         /* [ckpt] largest number of breaks in one step */
    long precond_switch_step; /* [ckpt] step whose cascade switched the multigrid to the current Hessian; -1: not yet */
    long precond_reb_step;    /* [ckpt] step (being computed) of the last current-Hessian rebuild; -1: none yet */
    long precond_reb_breaks;  /* [ckpt] n_breaks at that rebuild (its geometry: [ckpt] precond_positions/_rest) */
    long n_precond_rebuilds;  /* [ckpt] rebuilds so far */
    double wall_water, wall_step_relax, wall_cascade, wall_output; /* [runtime] seconds */
    double wall_precond; /* [runtime] seconds in the per-step multigrid rebuild (part of wall_step_relax) */

    progress pg;              /* [runtime] */
    volatile sig_atomic_t *stop; /* [runtime] set by SIGINT/SIGTERM handlers (may be NULL) */
    int quiet;                /* [runtime] SIM_QUIET_*: what progress goes to stderr */
    double until_h;           /* [runtime] sim_run stops (with a checkpoint) at this time; INFINITY: t_end */
    int lock_fd;              /* [runtime] outdir_lock of dir, held from sim_alloc to sim_free */

    /* predictor of the step solve: x_{k+1} ~ x_k + d_k, d_k what the drying of step k
     * alone moved (the drying drift is smooth; crack openings are not): run.c */
    double *x_prev;           /* [ckpt if predict_ok] x_k - d_k (= x_{k-1} after a step without breaks) */
    int predict_ok;           /* [ckpt] 1: x_prev is set (every step after the first of a run) */
    /* a checkpoint inside a cascade (docs/checkpoint.md): the step whose cascade it
     * interrupted, and that cascade's breaks, global solves and their inner iterations
     * so far; with frac_cascade_save's state and the water at that step's time */
    long casc_step;           /* [ckpt] step whose cascade the state is inside; -1: between steps */
    long casc_breaks, casc_global, casc_inner; /* [ckpt if casc_step >= 0] */
    frac_stats frac_base;     /* [ckpt] cascade counters from before a resume (issue 5): run_stats.tsv
                               * and checkpoints report frac_base + frac_get_stats(frac)
                               * for the fields of SIM_FRAC_COUNTERS */
};

/* Coupling steps of a whole run: ceil(t_end_h / dt_h). */
long sim_n_steps(const df_params *p);

/* Time of the end of step k: min(k*dt_h, t_end_h). */
double sim_time_of_step(const df_params *p, long k);

/* Fresh run in dir (which must exist and be prepared): writes params.ini, the
 * t = 0 state (initial surface breaks, recorded in cracks.tsv with t_h = 0),
 * the first depth_stats/front/water rows and the t = 0 snapshots. */
int sim_create(const df_params *p, const char *dir, struct sim **out, df_error *e);

/* Pieces of sim_create for a resume (issue 5): sim_alloc builds the objects
 * (lattice undeformed, water at t = 0, no files open); after restoring the
 * [ckpt] fields, sim_reopen_outputs truncates cracks.tsv, depth_stats.tsv and
 * front.tsv to off_* and opens them for appending; then frac_refresh(s->frac). */
int sim_alloc(const df_params *p, const char *dir, struct sim **out, df_error *e);
int sim_reopen_outputs(struct sim *s, df_error *e);

/* One coupling step dt including the cascade and the outputs due at its end. */
int sim_step(struct sim *s, df_error *e);

/* Steps until t_end (or until_h, whichever first), with checkpoints (run.checkpoint_every_h, run.checkpoint_wall_s)
 * and the stop flag checked between steps (then: checkpoint, DF_EINTR); the final
 * checkpoint at until_h here, the one at t_end by sim_run_close. */
int sim_run(struct sim *s, df_error *e);

/* sim_run, then, if t_end was reached, sim_finish (run_stats.tsv, files closed)
 * and only then the checkpoint marked finished (a kill before it leaves the
 * previous checkpoint, so resume redoes the last stretch); after an
 * interruption (DF_EINTR) the outputs flushed; stopped at until_h: nothing more
 * (sim_run wrote the checkpoint). */
int sim_run_close(struct sim *s, df_error *e);

/* Progress of a run on stderr (struct sim's quiet): the line of progress.h (a live
 * line on a terminal, log lines otherwise); none; or, for an ensemble's members
 * (several share one stderr), the log lines only, each naming the run directory. */
enum { SIM_QUIET_NONE = 0, SIM_QUIET_ALL = 1, SIM_QUIET_MEMBER = 2 };

/* The whole life of a fresh run into dir (already prepared): create, run to t_end,
 * finish (run_stats.tsv) or, when stopped by *stop, flush after the checkpoint
 * (DF_EINTR); quiet: SIM_QUIET_*. */
int sim_run_fresh(const df_params *p, const char *dir, volatile sig_atomic_t *stop, int quiet, df_error *e);

/* Flush the output files and record their offsets in off_* (before a checkpoint). */
int sim_flush(struct sim *s, df_error *e);

/* Final outputs (summary run_stats.tsv), close files. */
int sim_finish(struct sim *s, df_error *e);
void sim_free(struct sim *s);

#endif
