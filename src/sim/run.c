/* run.c — the paper's time loop (Sec. II.D): initial state (theta_L = theta_S,
 * 1 % of the surface springs broken), then per step dt: water field (eqnP) ->
 * natural lengths (eqna0-eqna2) -> equilibrium (eqnEne) -> cascade of breaks;
 * outputs, checkpoints (src/sim/checkpoint.h) and the stop flag between steps. */
#include "sim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "io/crack_out.h"
#include "core/outdir.h"
#include "io/vtk.h"
#include "sim/checkpoint.h"

#define T_EPS 1e-9

double sim_time_of_step(const df_params *p, long k)
{
    double t = (double)k * p->time.dt_h;
    return t > p->time.t_end_h ? p->time.t_end_h : t;
}

long sim_n_steps(const df_params *p)
{
    double n = ceil(p->time.t_end_h / p->time.dt_h - T_EPS);
    return n < 0 ? 0 : (long)n;
}

static int spring_layer(const lattice *lat, size_t sid)
{
    int X, Y, Z, d;
    lattice_spring_ends(lat, sid, &X, &Y, &Z, &d);
    return LAT_DIR[d][2] < 0 ? Z - 1 : Z;
}

int sim_alloc(const df_params *p, const char *dir, struct sim **out, df_error *e)
{
    *out = NULL;
    /* periodic lattices run every relax mode: fast's tile distances wrap, its caches
     * are refreshed across the seam, and windows that reach the seam are solved
     * globally (docs/periodic.md) */
    if (strlen(dir) >= SIM_DIR_MAX)
        return df_error_set(e, DF_EINPUT, "run: output path too long");
    struct sim *s = calloc(1, sizeof *s);
    if (!s)
        return df_error_set(e, DF_EMEM, "run: out of memory");
    s->until_h = INFINITY;
    s->precond_switch_step = -1;
    s->precond_reb_step = -1;
    s->casc_step = -1;
    s->ckpt_t_h = -1.0;
    const char *hook = getenv("DRYFRAC_STOP_AT_BREAK");
    s->test_stop_break = hook ? atol(hook) : 0;
    const char *slow = getenv("DRYFRAC_SLOW_AFTER_H");
    s->test_slow_h = slow ? atof(slow) : 0.0;
    s->p = *p;
    strcpy(s->dir, dir);
    /* one writer per run directory: a second run/resume on it would truncate or
     * interleave the first one's files */
    int lrc = outdir_lock(dir, &s->lock_fd, e);
    if (lrc) {
        free(s);
        return lrc;
    }
#ifdef _OPENMP
    if (p->run.threads > 0)
        omp_set_num_threads(p->run.threads);
#endif
    s->n_steps = sim_n_steps(p);
    rng_seed(&s->rng, p->run.seed);
    s->n_layers = p->lattice.N_z + 1;
    s->layer_broken = calloc((size_t)s->n_layers, sizeof(long));
    s->layer_broken_last = calloc((size_t)s->n_layers, sizeof(long));
    s->work_layer = calloc((size_t)s->n_layers, sizeof(double));
    if (!s->layer_broken || !s->layer_broken_last || !s->work_layer) {
        sim_free(s);
        return df_error_set(e, DF_EMEM, "run: out of memory");
    }
    int rc;
    frac_options fo;
    frac_options_from_params(&fo, p);
    /* bench hook DRYFRAC_VERIFY=1: every cascade decision checked against an exact solve
     * of the same state (slow; the counts go to run_stats.tsv as verify_*: this leg only) */
    const char *ver = getenv("DRYFRAC_VERIFY");
    fo.verify = ver && atoi(ver) != 0;
    const char *dump = getenv("DRYFRAC_VERIFY_DUMP"); /* bench/fit_fast_bound.py's input */
    if (fo.verify && dump && !(s->verify_dump = fo.verify_dump = fopen(dump, "w"))) {
        sim_free(s);
        return df_error_set(e, DF_EIO, "run: cannot write %s (DRYFRAC_VERIFY_DUMP)", dump);
    }
    if ((rc = lattice_create(p, &s->lat, e)) || (rc = relax_create(s->lat, &s->solver, e)) ||
        (rc = water_create(p, &s->water, e))) {
        sim_free(s);
        return rc;
    }
    if (!(s->x_prev = malloc(lattice_n_dof(s->lat) * sizeof *s->x_prev))) { /* the periods too */
        sim_free(s);
        return df_error_set(e, DF_EMEM, "run: out of memory");
    }
    lattice_set_theta(s->lat, water_theta_nodes(s->water), p->water.theta_S, p->elastic.kappa);
    if ((rc = frac_create(s->lat, s->solver, &fo, &s->frac, e))) {
        sim_free(s);
        return rc;
    }
    s->last_ckpt_wall = progress_now();
    *out = s;
    return DF_OK;
}

/* --- outputs ----------------------------------------------------------- */

static int write_depth_rows(struct sim *s, df_error *e)
{
    double t0 = progress_now();
    const df_params *p = &s->p;
    int Nz = p->lattice.N_z;
    const double *theta = water_theta_nodes(s->water);
    double *dth = malloc((size_t)s->n_layers * sizeof *dth);
    if (!dth)
        return df_error_set(e, DF_EMEM, "run: out of memory");
    crack_out_dtheta_dz(theta, Nz, p->lattice.L_z, dth);
    lattice_layer_energy(s->lat, s->work_layer);
    double Etot = 0;
    long btot = 0;
    for (int Z = 0; Z <= Nz; Z++) {
        long inter = s->layer_broken[Z] - s->layer_broken_last[Z];
        fprintf(s->f_depth, "%.10g\t%d\t%.10g\t%ld\t%ld\t%.9g\t%.9g\t%.9g\n", s->t_h, Z, Z * p->lattice.L_z / Nz,
                s->layer_broken[Z], inter, s->work_layer[Z], dth[Z], theta[Z]);
        s->layer_broken_last[Z] = s->layer_broken[Z];
        Etot += s->work_layer[Z];
        btot += s->layer_broken[Z];
    }
    free(dth);
    fprintf(s->f_front, "%.10g\t%.10g\t%ld\t%.9g\t%.3g\n", s->t_h, crack_out_front_cm(s->water, Nz, p->lattice.L_z), btot,
            Etot, frac_max_residual(s->frac));
    s->wall_output += progress_now() - t0;
    if (ferror(s->f_depth) || ferror(s->f_front))
        return df_error_set(e, DF_EIO, "run: write error on depth_stats.tsv/front.tsv in '%s'", s->dir);
    return DF_OK;
}

static int write_snapshot(struct sim *s, df_error *e)
{
    double t0 = progress_now();
    int rc = crack_out_snapshot(s->dir, s->t_h, s->lat, s->frac, s->p.elastic.F_c, 0.3, e);
    if (!rc) {
        char name[64], path[SIM_DIR_MAX + 64];
        snprintf(name, sizeof name, "lattice_%g.vtu", s->t_h);
        if (!(rc = outdir_path(path, sizeof path, s->dir, name, e)))
            rc = vtk_write_lattice(path, s->lat, NULL, 0.3 * s->p.elastic.F_c, e);
    }
    s->wall_output += progress_now() - t0;
    return rc;
}

/* Outputs due at the current time (t = 0 included). */
static int outputs_due(struct sim *s, df_error *e)
{
    const df_params *p = &s->p;
    int rc, last = s->step >= s->n_steps;
    double every = p->run.stats_every_h;
    if (s->t_h + T_EPS >= (double)s->next_stats * every || last) {
        if ((rc = write_depth_rows(s, e)))
            return rc;
        s->next_stats = (long)floor(s->t_h / every + T_EPS) + 1;
    }
    int snap = 0;
    while (s->next_vtk < p->run.n_vtk_times && s->t_h + T_EPS >= p->run.vtk_times_h[s->next_vtk]) {
        s->next_vtk++;
        snap = 1;
    }
    if (snap && (rc = write_snapshot(s, e)))
        return rc;
    return water_recorder_step(s->wrec, s->water, e);
}

static int open_outputs(struct sim *s, const char *mode, df_error *e)
{
    if (!(s->f_cracks = outdir_open(s->dir, "cracks.tsv", mode, e)) ||
        !(s->f_depth = outdir_open(s->dir, "depth_stats.tsv", mode, e)) ||
        !(s->f_front = outdir_open(s->dir, "front.tsv", mode, e)))
        return e->code;
    return DF_OK;
}

int sim_reopen_outputs(struct sim *s, df_error *e)
{
    const char *names[3] = {"cracks.tsv", "depth_stats.tsv", "front.tsv"};
    long offs[3] = {s->off_cracks, s->off_depth, s->off_front};
    for (int i = 0; i < 3; i++) {
        char path[SIM_DIR_MAX + 64];
        int rc = outdir_path(path, sizeof path, s->dir, names[i], e);
        if (rc)
            return rc;
        if (truncate(path, (off_t)offs[i]))
            return df_error_set(e, DF_EIO, "resume: cannot truncate '%s' to %ld bytes", path, offs[i]);
    }
    return open_outputs(s, "a", e);
}

int sim_flush(struct sim *s, df_error *e)
{
    FILE *fs[3] = {s->f_cracks, s->f_depth, s->f_front};
    long *offs[3] = {&s->off_cracks, &s->off_depth, &s->off_front};
    for (int i = 0; i < 3; i++) {
        if (!fs[i])
            continue;
        if (fflush(fs[i]) || ferror(fs[i]))
            return df_error_set(e, DF_EIO, "run: write error in '%s' (disk full?)", s->dir);
        *offs[i] = ftell(fs[i]);
    }
    return DF_OK;
}

/* --- breaks ------------------------------------------------------------ */

struct break_ctx {
    struct sim *s;
    double t_h;
    long step;
    long n;             /* breaks of this cascade so far */
    long glob0, inner0; /* the cascade's global solves and inner iterations count from these */
};

static int on_break(void *ctx, size_t sid, double force, df_error *e)
{
    struct break_ctx *c = ctx;
    struct sim *s = c->s;
    if (c->step > 0 && s->stop && s->test_stop_break > 0 && s->n_breaks + c->n + 1 == s->test_stop_break)
        *s->stop = 1;
    c->n++;
    if (crack_out_break(s->f_cracks, s->lat, sid, c->t_h, c->step, force / s->p.elastic.F_c))
        return df_error_set(e, DF_EIO, "run: write error on cracks.tsv in '%s'", s->dir);
    s->layer_broken[spring_layer(s->lat, sid)]++;
    return DF_OK;
}

static int checkpoint(struct sim *s, df_error *e);

/* After each break of a cascade and its re-equilibration (frac_set_pause): a checkpoint
 * inside the cascade when SIGINT/SIGTERM came (then exit 6) or run.checkpoint_wall_s
 * passed. An onset step can hold ~1000 breaks at 50^3 and tens of thousands on a wide
 * periodic lattice (an hour): without it a kill lost the whole step. The state there is
 * complete (frac_cascade_save), so a resume continues bit for bit (docs/checkpoint.md). */
static int on_pause(void *ctx, df_error *e)
{
    struct break_ctx *c = ctx;
    struct sim *s = c->s;
    const int stop = s->stop && *s->stop;
    if (!stop && !(progress_now() - s->last_ckpt_wall >= s->p.run.checkpoint_wall_s))
        return DF_OK;
    const frac_stats *fs = frac_get_stats(s->frac);
    s->casc_step = c->step;
    s->casc_breaks = c->n;
    s->casc_global = fs->relax_global - c->glob0;
    s->casc_inner = fs->inner_global - c->inner0;
    int rc = checkpoint(s, e);
    s->casc_step = -1;
    if (rc)
        return rc;
    if (stop)
        return df_error_set(e, DF_EINTR,
                            "run: interrupted inside the cascade of the step to t = %g h after %ld of its breaks; "
                            "checkpoint written, continue with 'dryfrac resume %s'",
                            c->t_h, c->n, s->dir);
    return DF_OK;
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

/* t = 0: fraction fracture.initial_broken of the springs with both ends at Z = 0. */
static int initial_breaks(struct sim *s, df_error *e)
{
    int sx, sy, sz;
    lattice_dims(s->lat, &sx, &sy, &sz);
    size_t cap = (size_t)sx * sy * 4, n = 0;
    size_t *top = malloc(cap * sizeof *top);
    if (!top)
        return df_error_set(e, DF_EMEM, "run: out of memory");
    for (int d = 0; d < LAT_NDIR; d++) {
        if (LAT_DIR[d][2] != 0)
            continue;
        for (int Y = 0; Y < sy; Y++)
            for (int X = 0; X < sx; X++) {
                size_t sid = lattice_spring_id(s->lat, X, Y, 0, d);
                if (lattice_slot_valid(s->lat, sid))
                    top[n++] = sid;
            }
    }
    long nb = (long)floor(s->p.fracture.initial_broken * (double)n + 0.5);
    for (long i = 0; i < nb; i++) { /* partial Fisher-Yates */
        size_t j = (size_t)i + (size_t)rng_below(&s->rng, (uint64_t)(n - (size_t)i));
        size_t tmp = top[i];
        top[i] = top[j];
        top[j] = tmp;
    }
    qsort(top, (size_t)nb, sizeof *top, cmp_size);
    struct break_ctx c = {s, 0.0, 0, 0, 0, 0};
    int rc = DF_OK;
    for (long i = 0; i < nb && !rc; i++) {
        rc = on_break(&c, top[i], 0.0, e);
        frac_break_now(s->frac, top[i]);
    }
    s->n_initial = nb;
    free(top);
    return rc;
}

int sim_create(const df_params *p, const char *dir, struct sim **out, df_error *e)
{
    struct sim *s;
    int rc = sim_alloc(p, dir, &s, e);
    if (rc)
        return rc;
    if ((rc = outdir_write_params(dir, p, e)) || (rc = open_outputs(s, "w", e)) ||
        (rc = water_recorder_create(dir, p, &s->wrec, e)))
        goto fail;
    fputs(CRACKS_HEADER, s->f_cracks);
    fputs(DEPTH_HEADER, s->f_depth);
    fputs(FRONT_HEADER, s->f_front);
    if ((rc = initial_breaks(s, e)))
        goto fail;
    /* theta_L = theta_S: the undeformed lattice is the equilibrium (checked, not assumed) */
    if ((rc = frac_relax_global(s->frac, p->elastic.tol_force, NULL, e)) || (rc = outputs_due(s, e)) ||
        (rc = sim_flush(s, e)))
        goto fail;
    s->next_ckpt = 1;
    progress_start(&s->pg, 0.0, s->p.run.progress == PROGRESS_OFF, SIM_LOG_EVERY_H, 0.0);
    *out = s;
    return DF_OK;
fail:
    sim_free(s);
    return rc;
}

/* The step predictor: x_{k+1} ~ x_k + d_k, with d_k = x_k^solved - x_{k-1} what the
 * last step's drying alone moved (its step solve, before the cascade); the crack
 * openings of a cascade are not smooth and are not extrapolated. x_prev holds
 * x_k - d_k, so that the prediction is 2 x_k - x_prev, which for a step that broke
 * nothing is 2 x_k - x_{k-1}: a smooth drying drift extrapolated to second order (at
 * 50^3 in stage 1 half the steps then need no Newton iteration: 13.3 s -> 3.5 s of step
 * solves for 0-20 h). Until 2026-12-20 steps after a step with breaks started from x_k;
 * in the late, heavily cracked stage each then took ~25 inner iterations.
 * Start of the step solve: x <- 2 x_k - x_prev (once x_prev is set), x_prev <- x_k. */
static void predict_positions(struct sim *s)
{
    const size_t n3 = lattice_n_dof(s->lat); /* positions, and the periods if periodic */
    double *x = lattice_positions(s->lat), *xp = s->x_prev;
    const int ok = s->predict_ok;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n3; i++) {
        double xk = x[i];
        if (ok)
            x[i] = 2.0 * xk - xp[i];
        xp[i] = xk;
    }
}

/* x_prev <- x - x_prev: after the step solve d_k (x_prev held x_k), after the cascade
 * x_{k+1} - d_k. */
static void predict_record(struct sim *s)
{
    const size_t n3 = lattice_n_dof(s->lat); /* positions, and the periods if periodic */
    const double *x = lattice_positions_const(s->lat);
    double *xp = s->x_prev;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n3; i++)
        xp[i] = x[i] - xp[i];
}

/* elastic.precond: current switches at the first cascade break; auto when a step's
 * cascade needed more than precond_switch_inner inner PCG iterations per global
 * solve with the reference multigrid. The switch is for good (a checkpointed flag). */
static void update_precond_mode(struct sim *s, long n_breaks, long n_global, long n_inner)
{
    const elastic_params *ep = &s->p.elastic;
    if (s->precond_switch_step >= 0 || ep->precond == PRECOND_REFERENCE)
        return;
    if ((ep->precond == PRECOND_CURRENT && n_breaks > 0) ||
        (n_global > 0 && (double)n_inner > ep->precond_switch_inner * (double)n_global))
        s->precond_switch_step = s->step + 1; /* the step being completed */
}

int sim_step(struct sim *s, df_error *e)
{
    const df_params *p = &s->p;
    long k = s->step + 1;
    double t = sim_time_of_step(p, k), t0 = progress_now();
    int rc;
    /* resumed from a checkpoint inside this step's cascade: the water, the rest
     * lengths, the multigrid, the step solve and the caches are restored already */
    const int cont = s->casc_step == k;
    double t2 = t0;
    if (!cont) {
        if ((rc = water_advance(s->water, t, e)))
            return rc;
        double t1 = progress_now();
        s->wall_water += t1 - t0;
        lattice_set_theta(s->lat, water_theta_nodes(s->water), p->water.theta_S, p->elastic.kappa);
        /* once cracks have opened, springs have turned away from their reference
         * directions and K0 models the Hessian poorly: rebuild the multigrid on the
         * Hessian at the step's start (positions of step k, rest lengths of step k+1),
         * every precond_rebuild_steps steps or precond_rebuild_breaks breaks; between
         * rebuilds it follows the breaks exactly (mg.h), and a resume restores it from
         * the checkpointed geometry, so resumed runs stay bit-identical */
        if (s->precond_switch_step >= 0 && p->elastic.precond != PRECOND_REFERENCE &&
            (s->precond_reb_step < 0 || k - s->precond_reb_step >= p->elastic.precond_rebuild_steps ||
             s->n_breaks - s->precond_reb_breaks >= p->elastic.precond_rebuild_breaks)) {
            if ((rc = relax_refresh_preconditioner(s->solver, e)))
                return rc;
            s->precond_reb_step = k;
            s->precond_reb_breaks = s->n_breaks;
            s->n_precond_rebuilds++;
        }
        s->wall_precond += progress_now() - t1;
        /* fast rule: far below F_c a looser equilibrium decides "no break" alike */
        const double tol_step = frac_step_tolerance(s->frac);
        predict_positions(s);
        relax_stats rs;
        if ((rc = frac_relax_global(s->frac, tol_step, &rs, e)))
            return rc;
        s->n_relax_step++;
        s->step_iterations += rs.iterations;
        predict_record(s); /* d_k */
        t2 = progress_now();
        s->wall_step_relax += t2 - t1;
    }
    const frac_stats *fs = frac_get_stats(s->frac);
    struct break_ctx c = {s, t, k, cont ? s->casc_breaks : 0, fs->relax_global - (cont ? s->casc_global : 0),
                          fs->inner_global - (cont ? s->casc_inner : 0)};
    s->casc_step = -1;
    long nb = 0;
    frac_set_pause(s->frac, on_pause, &c);
    rc = frac_cascade(s->frac, on_break, &c, &nb, e);
    frac_set_pause(s->frac, NULL, NULL);
    if (rc)
        return rc;
    nb = c.n; /* the whole cascade's breaks, those before a resume included (on_break counts them) */
    update_precond_mode(s, nb, fs->relax_global - c.glob0, fs->inner_global - c.inner0);
    s->wall_cascade += progress_now() - t2;
    s->n_breaks += nb;
    predict_record(s); /* x_{k+1} - d_k */
    s->predict_ok = 1;
    if (nb > s->max_cascade)
        s->max_cascade = nb;
    s->step = k;
    s->t_h = t;
    if ((rc = outputs_due(s, e)))
        return rc;
    if (s->quiet != SIM_QUIET_ALL) {
        char label[SIM_DIR_MAX + 160];
        snprintf(label, sizeof label, "%s%st=%.1f/%.0f h breaks=%ld", s->quiet == SIM_QUIET_MEMBER ? s->dir : "",
                 s->quiet == SIM_QUIET_MEMBER ? ": " : "", t, p->time.t_end_h, s->n_breaks + s->n_initial);
        double frac = s->n_steps ? (double)k / (double)s->n_steps : 1.0;
        progress_update(&s->pg, frac, label);
        progress_log(&s->pg, t, frac, label);
    }
    return DF_OK;
}

static int checkpoint(struct sim *s, df_error *e)
{
    int rc = sim_flush(s, e);
    if (rc)
        return rc;
    if ((rc = ckpt_write(s, e)))
        return rc;
    s->last_ckpt_wall = progress_now();
    s->ckpt_t_h = s->t_h;
    return DF_OK;
}

int sim_run(struct sim *s, df_error *e)
{
    const df_params *p = &s->p;
    int rc;
    while (s->step < s->n_steps && !(s->t_h + T_EPS >= s->until_h)) {
        if (s->stop && *s->stop) {
            if ((rc = checkpoint(s, e)))
                return rc;
            return df_error_set(e, DF_EINTR, "run: interrupted at t = %g h; checkpoint written, continue with 'dryfrac resume %s'",
                                s->t_h, s->dir);
        }
        if ((rc = sim_step(s, e)))
            return rc;
        if (s->test_slow_h > 0 && s->t_h >= s->test_slow_h) {
            /* a signal sent after the tests saw some output arrives before the end */
            struct timespec ts = {0, 50000000L};
            nanosleep(&ts, NULL);
        }
        int due = 0;
        if (p->run.checkpoint_every_h > 0 && s->t_h + T_EPS >= (double)s->next_ckpt * p->run.checkpoint_every_h) {
            due = 1;
            s->next_ckpt = (long)floor(s->t_h / p->run.checkpoint_every_h + T_EPS) + 1;
        }
        if (progress_now() - s->last_ckpt_wall >= p->run.checkpoint_wall_s)
            due = 1;
        if (due && s->step < s->n_steps && (rc = checkpoint(s, e)))
            return rc;
    }
    /* at t_end the 'finished' checkpoint is written by sim_run_close after the
     * outputs are complete: a kill in between must leave a resumable run */
    return s->step >= s->n_steps ? DF_OK : checkpoint(s, e);
}

int sim_run_fresh(const df_params *p, const char *dir, volatile sig_atomic_t *stop, int quiet, df_error *e)
{
    struct sim *s = NULL;
    int rc = sim_create(p, dir, &s, e);
    if (rc)
        return rc;
    s->quiet = quiet;
    if (quiet == SIM_QUIET_MEMBER)
        progress_logs_only(&s->pg);
    s->stop = stop;
    rc = sim_run_close(s, e);
    sim_free(s);
    return rc;
}

/* run_stats.tsv: counters and wall times of the run (name), written at the end;
 * the same as run_stats_so_far.tsv at the end of a --until leg (t_h says how far;
 * for benchmarks of a stretch: the difference of two legs), removed at the end. */
#define SIM_STATS_SO_FAR "run_stats_so_far.tsv"
static int write_run_stats(struct sim *s, const char *name, df_error *e)
{
    frac_stats fsum = *frac_get_stats(s->frac); /* + counters from before a resume */
#define ADD_BASE(c) fsum.c += s->frac_base.c;
    SIM_FRAC_COUNTERS(ADD_BASE)
#undef ADD_BASE
    const frac_stats *fs = &fsum;
    FILE *f = outdir_open(s->dir, name, "w", e);
    if (!f)
        return e->code;
    double wall = progress_now() - s->pg.t0_wall;
    fprintf(f, "key\tvalue\n");
    fprintf(f, "t_h\t%.10g\nsteps\t%ld\nbreaks_initial\t%ld\nbreaks\t%ld\nmax_cascade\t%ld\n", s->t_h, s->step,
            s->n_initial, s->n_breaks, s->max_cascade);
    fprintf(f, "relax_step\t%ld\nrelax_box\t%ld\nrelax_global_cascade\t%ld\nwindow_grows\t%ld\n", s->n_relax_step,
            fs->relax_box, fs->relax_global, fs->window_grows);
    fprintf(f, "iterations_step\t%ld\niterations_total\t%ld\n", s->step_iterations, fs->iterations);
    fprintf(f, "inner_global_cascade\t%ld\nprecond_switch_step\t%ld\n", fs->inner_global, s->precond_switch_step);
    fprintf(f, "wall_s\t%.3f\nwall_water_s\t%.3f\nwall_step_relax_s\t%.3f\nwall_cascade_s\t%.3f\nwall_output_s\t%.3f\n", wall,
            s->wall_water, s->wall_step_relax, s->wall_cascade, s->wall_output);
    fprintf(f, "tile_fixes\t%ld\nglobal_need\t%ld\nglobal_cap\t%ld\nglobal_size\t%ld\n", fs->tile_fixes,
            fs->global_need, fs->global_cap, fs->global_size);
    if (fs->verify_checks > 0) /* DRYFRAC_VERIFY=1 (this leg only) */
        fprintf(f, "verify_checks\t%ld\nverify_wrong\t%ld\nverify_mismatch\t%ld\nverify_max_err_over_estimate\t%.4f\n"
                   "verify_max_err_over_Fc\t%.4g\n",
                fs->verify_checks, fs->verify_tol_viol, fs->verify_mismatch, fs->verify_max_ratio_comp,
                fs->verify_max_err / s->p.elastic.F_c);
    fprintf(f, "precond_rebuilds\t%ld\n", s->n_precond_rebuilds);
    fprintf(f, "wall_precond_s\t%.3f\nwall_global_cascade_s\t%.3f\n", s->wall_precond,
            fs->wall_global_cascade + s->frac_base.wall_global_cascade);
    fprintf(f, "wall_box_s\t%.3f\nwall_global_s\t%.3f\nwall_scan_s\t%.3f\n", fs->wall_box, fs->wall_global, fs->wall_scan);
    return outdir_close(f, name, e);
}

int sim_run_close(struct sim *s, df_error *e)
{
    int rc = sim_run(s, e);
    if (!rc && s->step >= s->n_steps) {
        /* outputs first (run_stats.tsv, files closed, water recorder flushed),
         * then the checkpoint that marks the run finished */
        if (!(rc = sim_finish(s, e)))
            rc = ckpt_write(s, e);
    } else if (!rc)
        rc = write_run_stats(s, SIM_STATS_SO_FAR, e); /* a --until leg ended */
    else if (rc == DF_EINTR)
        sim_flush(s, NULL); /* best effort: a resume truncates the outputs to the checkpoint's
                             * cursors, so rows this flush may lose are rewritten anyway */
    return rc;
}

int sim_finish(struct sim *s, df_error *e)
{
    int rc = sim_flush(s, e);
    if (rc)
        return rc;
    if ((rc = write_run_stats(s, "run_stats.tsv", e)))
        return rc;
    char so_far[4096];
    if (!outdir_path(so_far, sizeof so_far, s->dir, SIM_STATS_SO_FAR, NULL))
        unlink(so_far); /* superseded (absent unless a --until leg ran) */
    FILE *fl[3] = {s->f_cracks, s->f_depth, s->f_front};
    const char *nm[3] = {"cracks.tsv", "depth_stats.tsv", "front.tsv"};
    s->f_cracks = s->f_depth = s->f_front = NULL;
    for (int i = 0; i < 3; i++)
        if (fl[i] && !rc)
            rc = outdir_close(fl[i], nm[i], e);
        else if (fl[i])
            fclose(fl[i]);
    if (s->wrec) {
        water_recorder *w = s->wrec;
        s->wrec = NULL;
        int rc2 = water_recorder_close(w, e);
        if (!rc)
            rc = rc2;
    }
    if (s->quiet == SIM_QUIET_NONE) { /* a member's end: the ensemble's own line says it */
        char label[160];
        snprintf(label, sizeof label, "t=%.1f h breaks=%ld", s->t_h, s->n_breaks + s->n_initial);
        progress_finish(&s->pg, label);
    }
    return rc;
}

void sim_free(struct sim *s)
{
    if (!s)
        return;
    if (s->f_cracks)
        fclose(s->f_cracks);
    if (s->verify_dump)
        fclose(s->verify_dump);
    if (s->f_depth)
        fclose(s->f_depth);
    if (s->f_front)
        fclose(s->f_front);
    if (s->wrec) {
        df_error e;
        water_recorder_close(s->wrec, &e);
    }
    frac_free(s->frac);
    relax_free(s->solver);
    lattice_free(s->lat);
    water_free(s->water);
    free(s->layer_broken);
    free(s->layer_broken_last);
    free(s->work_layer);
    free(s->x_prev);
    outdir_unlock(s->lock_fd);
    free(s);
}
