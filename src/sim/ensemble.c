/* ensemble.c — ensembles of coupled runs (see ensemble.h): member layout and
 * resumability, serial / forked / MPI (rank 0 hands out member indices) scheduling,
 * and the seed averages behind the paper's Figs. crack_t, crack_d and water_s
 * (cumulative broken springs per cross section sum_{tau<t} l(z,tau); mass_norm). */
#define _DEFAULT_SOURCE
#include "ensemble.h"

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "analysis/ensstats.h"
#include "analysis/polygons.h"
#include "core/outdir.h"
#include "core/tsv.h"
#include "sim/checkpoint.h"
#include "sim/sim.h"
#include "lattice/lattice.h"

/* ---- specification ------------------------------------------------------ */

static int parse_u64(const char *s, const char *end, uint64_t *v)
{
    if (s == end)
        return -1;
    uint64_t x = 0;
    for (const char *p = s; p < end; p++) {
        if (*p < '0' || *p > '9')
            return -1;
        unsigned d = (unsigned)(*p - '0');
        if (x > (UINT64_MAX - d) / 10)
            return -1;
        x = x * 10 + d;
    }
    *v = x;
    return 0;
}

int ens_parse_seeds(const char *s, ens_spec *sp, df_error *e)
{
    sp->n_seeds = 0;
    if (!s || !*s)
        return df_error_set(e, DF_EINPUT, "--seeds: missing list (e.g. --seeds 1-7 or --seeds 1,3,5)");
    const char *p = s;
    while (*p) {
        const char *comma = strchr(p, ',');
        const char *end = comma ? comma : p + strlen(p);
        const char *dash = memchr(p, '-', (size_t)(end - p));
        uint64_t a, b;
        if (dash ? (parse_u64(p, dash, &a) || parse_u64(dash + 1, end, &b) || b < a)
                 : (parse_u64(p, end, &a) || ((b = a), 0)))
            return df_error_set(e, DF_EINPUT,
                                "--seeds '%s': expected non-negative integers as A-B (A <= B) or A,B,C", s);
        for (uint64_t v = a;; v++) {
            for (int i = 0; i < sp->n_seeds; i++)
                if (sp->seeds[i] == v)
                    return df_error_set(e, DF_EINPUT, "--seeds '%s': seed %" PRIu64 " given twice", s, v);
            if (sp->n_seeds >= ENS_MAX_SEEDS)
                return df_error_set(e, DF_EINPUT, "--seeds '%s': at most %d seeds", s, ENS_MAX_SEEDS);
            sp->seeds[sp->n_seeds++] = v;
            if (v == b)
                break;
        }
        p = comma ? comma + 1 : end;
        if (comma && !*p)
            return df_error_set(e, DF_EINPUT, "--seeds '%s': trailing comma", s);
    }
    return DF_OK;
}

int ens_n_members(const ens_spec *sp) { return sp->n_sweep * sp->n_seeds; }

int ens_member(const ens_spec *sp, int i, df_params *p, char *subdir, size_t n, df_error *e)
{
    if (i < 0 || i >= ens_n_members(sp))
        return df_error_set(e, DF_EINPUT, "ensemble member %d out of range", i);
    int k = i / sp->n_seeds, s = i % sp->n_seeds;
    *p = sp->base;
    int len;
    if (sp->sweep_key[0]) {
        char assign[256];
        snprintf(assign, sizeof assign, "%s=%s", sp->sweep_key, sp->sweep_values[k]);
        int rc = params_set(p, assign, e);
        if (rc)
            return rc;
        len = snprintf(subdir, n, "%s=%s/seed=%" PRIu64, sp->sweep_key, sp->sweep_values[k], sp->seeds[s]);
    } else {
        len = snprintf(subdir, n, "seed=%" PRIu64, sp->seeds[s]);
    }
    if (len < 0 || (size_t)len >= n)
        return df_error_set(e, DF_EINPUT, "ensemble member path too long");
    p->run.seed = sp->seeds[s];
    return params_validate(p, e);
}

int ens_write_spec(const char *dir, const ens_spec *sp, df_error *e)
{
    int rc = outdir_write_params(dir, &sp->base, e);
    if (rc)
        return rc;
    FILE *f = outdir_open(dir, ENS_SPEC_FILE, "w", e);
    if (!f)
        return e ? e->code : DF_EIO;
    fprintf(f, "# dryfrac %s ensemble: base parameters in params.ini; members in <sweep_key>=<value>/seed=<n>/\n",
            DF_VERSION);
    fprintf(f, "sweep_key = %s\nsweep_values = ", sp->sweep_key);
    for (int i = 0; i < sp->n_sweep && sp->sweep_key[0]; i++)
        fprintf(f, "%s%s", i ? "," : "", sp->sweep_values[i]);
    fprintf(f, "\nseeds = ");
    for (int i = 0; i < sp->n_seeds; i++)
        fprintf(f, "%s%" PRIu64, i ? "," : "", sp->seeds[i]);
    fprintf(f, "\n");
    return outdir_close(f, ENS_SPEC_FILE, e);
}

int ens_is_ensemble_dir(const char *dir)
{
    char p[4096];
    if (outdir_path(p, sizeof p, dir, ENS_SPEC_FILE, NULL))
        return 0;
    return outdir_exists(p);
}

int ens_read_spec(const char *dir, ens_spec *sp, df_error *e)
{
    memset(sp, 0, sizeof *sp);
    params_default(&sp->base);
    char path[4096];
    int rc = outdir_path(path, sizeof path, dir, "params.ini", e);
    if (rc || (rc = params_load_written(&sp->base, path, e)) || (rc = params_validate(&sp->base, e)))
        return rc;
    if ((rc = outdir_path(path, sizeof path, dir, ENS_SPEC_FILE, e)))
        return rc;
    FILE *f = fopen(path, "r");
    if (!f)
        return df_error_set(e, DF_EINPUT, "cannot read '%s': %s", path, strerror(errno));
    char line[65536];
    int have_seeds = 0;
    sp->n_sweep = 1;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\r\n")] = '\0';
        if (!line[0] || line[0] == '#')
            continue;
        char *eq = strstr(line, " = ");
        if (!eq) {
            fclose(f);
            return df_error_set(e, DF_EINPUT, "%s: malformed line '%s'", path, line);
        }
        *eq = '\0';
        const char *val = eq + 3;
        if (!strcmp(line, "sweep_key")) {
            snprintf(sp->sweep_key, sizeof sp->sweep_key, "%s", val);
        } else if (!strcmp(line, "sweep_values")) {
            char buf[65536];
            snprintf(buf, sizeof buf, "%s", val);
            sp->n_sweep = 0;
            char *save = NULL;
            for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
                if (sp->n_sweep >= ENS_MAX_SWEEP) {
                    fclose(f);
                    return df_error_set(e, DF_EINPUT, "%s: too many sweep values", path);
                }
                snprintf(sp->sweep_values[sp->n_sweep++], sizeof sp->sweep_values[0], "%s", t);
            }
            if (!sp->n_sweep)
                sp->n_sweep = 1;
        } else if (!strcmp(line, "seeds")) {
            if ((rc = ens_parse_seeds(val, sp, e))) {
                fclose(f);
                return rc;
            }
            have_seeds = 1;
        } else {
            fclose(f);
            return df_error_set(e, DF_EINPUT, "%s: unknown key '%s'", path, line);
        }
    }
    fclose(f);
    if (!have_seeds)
        return df_error_set(e, DF_EINPUT, "%s: no seeds", path);
    if (!sp->sweep_key[0])
        sp->n_sweep = 1;
    return DF_OK;
}

int ens_spec_compare(const ens_spec *a, const ens_spec *b, df_error *e)
{
    if (strcmp(a->sweep_key, b->sweep_key))
        return df_error_set(e, DF_EINPUT, "the ensemble was made with --sweep key '%s', not '%s'", a->sweep_key,
                            b->sweep_key);
    if (a->sweep_key[0]) {
        if (a->n_sweep != b->n_sweep)
            return df_error_set(e, DF_EINPUT, "the ensemble has %d sweep values, this command %d", a->n_sweep,
                                b->n_sweep);
        for (int i = 0; i < a->n_sweep; i++)
            if (strcmp(a->sweep_values[i], b->sweep_values[i]))
                return df_error_set(e, DF_EINPUT, "sweep value %d: ensemble has '%s', this command '%s'", i + 1,
                                    a->sweep_values[i], b->sweep_values[i]);
    }
    if (a->n_seeds != b->n_seeds || memcmp(a->seeds, b->seeds, (size_t)a->n_seeds * sizeof a->seeds[0]))
        return df_error_set(e, DF_EINPUT, "the ensemble was made with other --seeds");
    df_params pa = a->base, pb = b->base;
    pa.run.threads = pb.run.threads = 0; /* results do not depend on the thread count */
    df_error sub;
    df_error_clear(&sub);
    if (params_compare(&pa, &pb, &sub))
        return df_error_set(e, DF_EINPUT, "parameters differ from the ensemble's params.ini: %s", sub.msg);
    return DF_OK;
}

ens_state ens_member_state(const char *member_dir)
{
    char p[4096];
    if (outdir_path(p, sizeof p, member_dir, CKPT_FILE, NULL) || !outdir_exists(p))
        return ckpt_finished_without_file(member_dir) ? ENS_DONE : ENS_NEW;
    ckpt_data d;
    df_error e;
    df_error_clear(&e);
    if (ckpt_file_read(p, &d, &e))
        return ENS_RESUME; /* the resume reports what is wrong with it */
    ens_state s = d.finished ? ENS_DONE : ENS_RESUME;
    ckpt_data_free(&d);
    return s;
}

/* ---- scheduling --------------------------------------------------------- */

static double wall_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Data rows of dir/name (through the one TSV reader); -1 if it cannot be read. */
static long count_rows(const char *dir, const char *name)
{
    char p[4096];
    tsv *t;
    if (outdir_path(p, sizeof p, dir, name, NULL) || tsv_open(p, "", &t, NULL))
        return -1;
    long n = 0;
    int got = 0;
    while (!tsv_next(t, &got, NULL) && got)
        n++;
    tsv_free(t);
    return n;
}

/* A finished member is kept, or analysed, only if it is the run the ensemble asks for. */
int ens_member_params_match(const char *mdir, const df_params *want, df_error *e)
{
    char p[4096];
    df_params have, w = *want;
    df_error sub;
    df_error_clear(&sub);
    params_default(&have);
    if (outdir_path(p, sizeof p, mdir, "params.ini", e))
        return DF_EINPUT;
    if (params_load_written(&have, p, &sub) || params_validate(&have, &sub))
        return df_error_set(e, DF_EINPUT, "finished member %s: %s", mdir, sub.msg);
    have.run.threads = w.run.threads = 0; /* the outputs do not depend on the thread count */
    if (params_compare(&have, &w, &sub))
        return df_error_set(e, DF_EINPUT, "finished member %s holds another run than the ensemble's (%s)", mdir,
                            sub.msg);
    return DF_OK;
}

/* Run member i in this process: decides fresh / resume / keep, prints the summary line. */
static int run_member(const char *dir, const ens_spec *sp, int i, int rank, ens_run_fn fn, void *ctx, df_error *e)
{
    df_params p;
    char sub[2048], mdir[4096];
    int rc = ens_member(sp, i, &p, sub, sizeof sub, e);
    if (rc)
        return rc;
    if (snprintf(mdir, sizeof mdir, "%s/%s", dir, sub) >= (int)sizeof mdir)
        return df_error_set(e, DF_EINPUT, "path too long: %s/%s", dir, sub);
    double t0 = wall_now();
    ens_state st = ens_member_state(mdir);
    const char *what = "kept (finished before)";
    if (st == ENS_DONE && (rc = ens_member_params_match(mdir, &p, e)))
        return rc;
    if (st == ENS_NEW) {
        if ((rc = outdir_prepare(mdir, 1, e)))
            return rc;
        rc = fn(ctx, &p, mdir, 0, e);
        what = "finished";
    } else if (st == ENS_RESUME) {
        rc = fn(ctx, &p, mdir, 1, e);
        what = "resumed and finished";
    }
    if (rc == DF_EINTR) {
        printf("ensemble: member %d/%d %s: interrupted, checkpoint written (rank %d)\n", i + 1, ens_n_members(sp), sub,
               rank);
    } else if (rc) {
        printf("ensemble: member %d/%d %s: FAILED (status %d, rank %d): %s\n", i + 1, ens_n_members(sp), sub, rc, rank,
               e ? e->msg : "");
    } else {
        printf("ensemble: member %d/%d %s: %s, %ld breaks, %.1f s (rank %d)\n", i + 1, ens_n_members(sp), sub, what,
               count_rows(mdir, "cracks.tsv"), wall_now() - t0, rank);
    }
    fflush(stdout);
    return rc;
}

/* A forked child that runs member i and exits with its status. */
static pid_t spawn_member(const char *dir, const ens_spec *sp, int i, int rank, ens_run_fn fn, void *ctx)
{
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid == 0) {
        df_error e;
        df_error_clear(&e);
        int rc = run_member(dir, sp, i, rank, fn, ctx, &e);
        if (rc)
            fprintf(stderr, "dryfrac: error: %s\n", e.msg);
        fflush(stdout);
        fflush(stderr);
        _exit(rc > 255 ? 1 : rc);
    }
    return pid;
}

enum { TAG_REQ = 11, TAG_ASSIGN = 12 };

static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* The j-th member to start: seed-major (every sweep value's first seed, then the
 * second ...), so that a partly done ensemble already covers the whole sweep. The
 * member index (and its directory) is still sweep-major, as ens_member lays it out. */
static int exec_order(const ens_spec *sp, int j) { return (j % sp->n_sweep) * sp->n_seeds + j / sp->n_sweep; }

int ens_execute(const char *dir, const ens_spec *sp, int jobs, int rank, int size, ens_run_fn fn, void *ctx,
                volatile sig_atomic_t *stop, df_error *e)
{
    int n = ens_n_members(sp);
    if (jobs < 1)
        jobs = 1;
#ifdef _OPENMP
    /* several members at once and no thread count given (run.threads = 0, no
     * OMP_NUM_THREADS): one thread per member instead of all cores each; results do
     * not depend on it, params.ini is not changed */
    if ((size > 1 || jobs > 1) && sp->base.run.threads == 0 && !getenv("OMP_NUM_THREADS"))
        omp_set_num_threads(1);
#endif
    if (size > 1 && rank > 0) {
        /* worker: ask rank 0 for members until it says stop */
        int msg[2] = {-1, 0}, first_rc = 0;
        for (;;) {
            MPI_Send(msg, 2, MPI_INT, 0, TAG_REQ, MPI_COMM_WORLD);
            int idx;
            MPI_Recv(&idx, 1, MPI_INT, 0, TAG_ASSIGN, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            if (idx < 0)
                break;
            df_error me;
            df_error_clear(&me);
            int rc = run_member(dir, sp, idx, rank, fn, ctx, &me);
            if (rc) {
                fprintf(stderr, "dryfrac: error: %s\n", me.msg);
                if (!first_rc) {
                    first_rc = rc;
                    if (e)
                        *e = me;
                }
            }
            msg[0] = idx;
            msg[1] = rc;
        }
        return first_rc;
    }
    if (size == 1 && jobs == 1) {
        int first_rc = 0, i;
        for (i = 0; i < n; i++) {
            df_error me;
            df_error_clear(&me);
            int rc = run_member(dir, sp, exec_order(sp, i), rank, fn, ctx, &me);
            if (rc && !first_rc) {
                first_rc = rc;
                if (e)
                    *e = me;
            }
            if (rc == DF_EINTR || (stop && *stop)) {
                i++;
                break; /* interrupted: the member checkpointed; stop here */
            }
        }
        if (first_rc == DF_EINTR || (!first_rc && i < n))
            first_rc = df_error_set(e, DF_EINTR,
                                    "ensemble interrupted (%d of %d members done); continue with 'dryfrac resume %s' "
                                    "or the same command",
                                    i - (first_rc == DF_EINTR), n, dir);
        return first_rc;
    }
    /* master: local forked children (jobs) + remote ranks on request */
    pid_t *pids = calloc((size_t)jobs, sizeof *pids);
    int *pidx = calloc((size_t)jobs, sizeof *pidx);
    if (!pids || !pidx) {
        free(pids);
        free(pidx);
        return df_error_set(e, DF_EMEM, "out of memory");
    }
    /* done: members whose process ended (drives the loop); finished: those that ended with
     * status 0, the count the interruption message reports (an interrupted member is not done) */
    int next = 0, done = 0, finished = 0, running = 0, stopped = 0, first_rc = 0, first_idx = -1, interrupted = 0,
        forwarded = 0, quit_rank = 0;
    while (done < n || stopped < size - 1 || running > 0) {
        int progress = 0;
        if (stop && *stop && !forwarded) {
            /* SIGINT/SIGTERM reached this process: pass it to the children, start nothing new */
            interrupted = forwarded = 1;
            for (int s = 0; s < jobs; s++)
                if (pids[s] > 0)
                    kill(pids[s], SIGTERM);
        }
        while (!interrupted && running < jobs && next < n) {
            int slot = 0;
            while (pids[slot])
                slot++;
            pid_t pid = spawn_member(dir, sp, exec_order(sp, next), rank, fn, ctx);
            if (pid < 0) {
                first_rc = first_rc ? first_rc : df_error_set(e, DF_EIO, "fork: %s", strerror(errno));
                interrupted = 1;
                break;
            }
            pids[slot] = pid;
            pidx[slot] = exec_order(sp, next++);
            running++;
            progress = 1;
        }
        if (size > 1) {
            int flag = 0;
            MPI_Status stt;
            MPI_Iprobe(MPI_ANY_SOURCE, TAG_REQ, MPI_COMM_WORLD, &flag, &stt);
            if (flag) {
                int msg[2];
                MPI_Recv(msg, 2, MPI_INT, stt.MPI_SOURCE, TAG_REQ, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
                if (msg[0] == -2) {
                    quit_rank = 1; /* a rank that could not start (e.g. no shared file system) */
                    if (!first_rc)
                        first_rc = msg[1];
                } else if (msg[0] >= 0) {
                    done++;
                    finished += msg[1] == 0;
                    if (msg[1] && !first_rc) {
                        first_rc = msg[1];
                        first_idx = msg[0];
                    }
                    if (msg[1] == DF_EINTR)
                        interrupted = 1;
                }
                int idx = (!interrupted && next < n && msg[0] != -2) ? exec_order(sp, next++) : -1;
                if (idx < 0)
                    stopped++;
                MPI_Send(&idx, 1, MPI_INT, stt.MPI_SOURCE, TAG_ASSIGN, MPI_COMM_WORLD);
                progress = 1;
            }
        }
        if (running > 0) {
            int ws;
            pid_t pid = waitpid(-1, &ws, WNOHANG);
            if (pid > 0) {
                for (int s = 0; s < jobs; s++)
                    if (pids[s] == pid) {
                        int rc = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + (WIFSIGNALED(ws) ? WTERMSIG(ws) : 0);
                        if (rc && !first_rc) {
                            first_rc = rc;
                            first_idx = pidx[s];
                        }
                        if (rc == DF_EINTR || (WIFSIGNALED(ws)))
                            interrupted = 1;
                        pids[s] = 0;
                        running--;
                        done++;
                        finished += rc == 0;
                    }
                progress = 1;
            }
        }
        if (interrupted && running == 0 && stopped >= size - 1)
            break;
        if (!progress) /* MPI ranks are polled; forked members alone need no quick poll (~1 % of a core at 2 ms) */
            sleep_ms(size > 1 ? 2 : 50);
    }
    free(pids);
    free(pidx);
    if (first_rc == DF_EINTR) {
        df_error_set(e, DF_EINTR,
                     "ensemble interrupted (%d of %d members done, the running ones checkpointed); continue with "
                     "'dryfrac resume %s' or the same command",
                     finished, n, dir);
    } else if (first_rc && e && first_idx >= 0) {
        char sub[2048] = "";
        df_params p;
        if (ens_member(sp, first_idx, &p, sub, sizeof sub, NULL))
            snprintf(sub, sizeof sub, "%d", first_idx + 1);
        df_error_set(e, first_rc, "ensemble member %s failed with status %d (see its message above)", sub, first_rc);
    } else if (first_rc && quit_rank) {
        df_error_set(e, first_rc, "an MPI rank could not take part in the ensemble (see its message above)");
    }
    if (!first_rc && done < n)
        first_rc = df_error_set(e, DF_EINTR,
                                "ensemble interrupted (%d of %d members done); continue with 'dryfrac resume %s' or "
                                "the same command",
                                finished, n, dir);
    return first_rc;
}

/* ---- MPI ---------------------------------------------------------------- */

int ens_mpi_init(int *argc, char ***argv, int *rank, int *size)
{
    *rank = 0;
    *size = 1;
    if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMIX_RANK") && !getenv("PMI_RANK"))
        return 0;
    if (MPI_Init(argc, argv) != MPI_SUCCESS)
        return 0;
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
    return 1;
}

void ens_mpi_finalize(int used)
{
    if (used)
        MPI_Finalize();
}

int ens_mpi_bcast_status(int status, int size)
{
    if (size > 1)
        MPI_Bcast(&status, 1, MPI_INT, 0, MPI_COMM_WORLD);
    return status;
}

/* ---- aggregation -------------------------------------------------------- */

int ens_spring_layer(int Z, int dZ) { return dZ < 0 ? Z + dZ : Z; }

int ens_fit_power(const double *z, const double *y, int n, double *A, double *b, double *b_se)
{
    if (n < 3)
        return DF_ENUM;
    double sx = 0, sy = 0;
    for (int i = 0; i < n; i++) {
        sx += log(z[i]);
        sy += log(y[i]);
    }
    double mx = sx / n, my = sy / n, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        double dx = log(z[i]) - mx;
        sxx += dx * dx;
        sxy += dx * (log(y[i]) - my);
    }
    if (!(sxx > 0))
        return DF_ENUM;
    *b = sxy / sxx;
    double a = my - *b * mx, ss = 0;
    for (int i = 0; i < n; i++) {
        double r = log(y[i]) - a - *b * log(z[i]);
        ss += r * r;
    }
    *b_se = sqrt(ss / (n - 2) / sxx);
    *A = exp(a);
    return DF_OK;
}

static void mean_sem(const double *x, int n, double *mean, double *sem)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += x[i];
    *mean = n ? s / n : NAN;
    if (n < 2) {
        *sem = 0.0;
        return;
    }
    double ss = 0;
    for (int i = 0; i < n; i++)
        ss += (x[i] - *mean) * (x[i] - *mean);
    *sem = sqrt(ss / (n - 1) / n);
}

/* Output times of the depth table: k * t_end/10 for k = 1..10, each rounded to a
 * whole number of steps dt (so rows are states the run had), duplicates dropped,
 * t_end last. */
static int depth_times(const df_params *p, double *t, int max)
{
    double T = p->time.t_end_h, dt = p->time.dt_h;
    int n = 0;
    for (int k = 1; k <= 10 && n < max; k++) {
        double tk = floor(T * k / 10.0 / dt + 0.5) * dt;
        if (tk > T)
            tk = T;
        if (n && tk <= t[n - 1] + 1e-9 * dt)
            continue;
        t[n++] = tk;
    }
    if (n && t[n - 1] < T - 1e-9 * dt && n < max)
        t[n++] = T;
    else if (n)
        t[n - 1] = T;
    if (!n)
        t[n++] = T;
    return n;
}

/* Fit ranges of ensemble_alpha.tsv [cm] (the crack_d exponent as a function of the
 * range it is fitted over), and the plateau rule: the longest run of >= 4 layers at
 * z >= 0.1 cm whose mean local slopes lie in a band of +-0.15. */
static const double ENS_ALPHA_ZLO[] = {0.1, 0.2, 0.3}, ENS_ALPHA_ZHI[] = {0.5, 0.7, 1.0};
#define ENS_PLATEAU_ZMIN 0.1
#define ENS_PLATEAU_TOL 0.15
#define ENS_PLATEAU_MIN 4

/* Member-wise alpha over [zlo, zhi] of the final profiles fin[L * ns + s]: mean +- sem. */
static int alpha_row(FILE *fa, const char *val, const char *kind, const double *z, const double *fin, int nl, int ns,
                     double zlo, double zhi, df_error *e)
{
    double *a = malloc((size_t)ns * sizeof *a), *c = malloc((size_t)nl * sizeof *c);
    if (!a || !c) {
        free(a);
        free(c);
        return df_error_set(e, DF_EMEM, "out of memory");
    }
    int rc = DF_OK, used = 0;
    for (int s = 0; s < ns && !rc; s++) {
        for (int L = 0; L < nl; L++)
            c[L] = fin[(size_t)L * ns + s];
        rc = ensstats_alpha(z, c, nl, zlo - 1e-9, zhi + 1e-9, ens_fit_power, &a[s], &used, e);
    }
    double m = NAN, se = NAN;
    int nv = rc ? 0 : ensstats_mean_sem(a, ns, &m, &se);
    if (!rc)
        fprintf(fa, "%s\t%s\t%.6g\t%.6g\t%d\t%.6g\t%.6g\n", val, kind, zlo, zhi, nv, m, se);
    free(a);
    free(c);
    return rc;
}

/* ensemble_slope.tsv (local slope d ln N / d ln z per layer: mean +- sem over members)
 * and ensemble_alpha.tsv (alpha by fit range, and over the plateau of the mean slope). */
static int write_slopes(FILE *fs, FILE *fa, const char *val, const double *fin, int nl, int ns, double dz, df_error *e)
{
    double *z = malloc((size_t)nl * sizeof *z), *c = malloc((size_t)nl * sizeof *c),
           *sl = malloc((size_t)nl * ns * sizeof *sl), *ms = malloc((size_t)nl * sizeof *ms),
           *col = malloc((size_t)ns * sizeof *col);
    int rc = DF_OK;
    if (!z || !c || !sl || !ms || !col) {
        rc = df_error_set(e, DF_EMEM, "out of memory");
        goto out;
    }
    for (int L = 0; L < nl; L++)
        z[L] = L * dz;
    for (int s = 0; s < ns; s++) {
        for (int L = 0; L < nl; L++)
            c[L] = fin[(size_t)L * ns + s];
        ensstats_local_slope(z, c, nl, ms);
        for (int L = 0; L < nl; L++)
            sl[(size_t)L * ns + s] = ms[L];
    }
    for (int L = 0; L < nl; L++) {
        for (int s = 0; s < ns; s++)
            col[s] = sl[(size_t)L * ns + s];
        double m = NAN, se = NAN;
        int nv = ensstats_mean_sem(col, ns, &m, &se);
        /* the mean slope only where every member has one: a mean over the survivors
         * of a thinning profile would be biased */
        ms[L] = nv == ns ? m : NAN;
        fprintf(fs, "%s\t%d\t%.10g\t%d\t%.6g\t%.6g\n", val, L, z[L], nv, m, se);
    }
    for (size_t i = 0; i < sizeof ENS_ALPHA_ZLO / sizeof *ENS_ALPHA_ZLO && !rc; i++)
        for (size_t j = 0; j < sizeof ENS_ALPHA_ZHI / sizeof *ENS_ALPHA_ZHI && !rc; j++)
            rc = alpha_row(fa, val, "fixed", z, fin, nl, ns, ENS_ALPHA_ZLO[i], ENS_ALPHA_ZHI[j], e);
    int i0, i1;
    if (!rc && ensstats_plateau(z, ms, nl, ENS_PLATEAU_ZMIN, ENS_PLATEAU_TOL, ENS_PLATEAU_MIN, &i0, &i1))
        rc = alpha_row(fa, val, "plateau", z, fin, nl, ns, z[i0], z[i1], e);
    else if (!rc)
        fprintf(fa, "%s\tplateau\tnan\tnan\t0\tnan\tnan\n", val);
out:
    free(z);
    free(c);
    free(sl);
    free(ms);
    free(col);
    return rc;
}

/* Depths of ensemble_cells.tsv [cm]: the column count per cross-section at fixed depths
 * (the paper: "the size of columns decreases as the particle diameter increases"). */
static const double ENS_CELL_Z[] = {0.1, 0.3, 0.6, 1.0};
#define ENS_N_CELL_Z ((int)(sizeof ENS_CELL_Z / sizeof *ENS_CELL_Z))
#define ENS_CELL_MIN_NODES 4 /* cells under this many nodes are debris (polygons' default) */

/* Cells (all, and the mean area of those not touching the sides, in cm^2) of member
 * cracks.tsv at the depths ENS_CELL_Z; NaN below the sample or without interior cells. */
static int member_cells(const char *cracks, const df_params *p, double *cells, double *area, df_error *e)
{
    poly_break *br = NULL;
    size_t n_br = 0;
    int rc = polygons_read_cracks(cracks, p->time.t_end_h, &br, &n_br, e);
    if (rc)
        return rc;
    const double a0 = p->lattice.L_z / p->lattice.N_z;
    for (int k = 0; k < ENS_N_CELL_Z && !rc; k++) {
        int Z = ensstats_nearest_layer(ENS_CELL_Z[k], a0, p->lattice.N_z);
        poly_plane_stats st;
        cells[k] = area[k] = NAN;
        if (Z >= 0 &&
            !(rc = polygons_plane(p->lattice.N_x, p->lattice.N_y, Z, 1, br, n_br, ENS_CELL_MIN_NODES, &st, e))) {
            cells[k] = st.n_cells;
            area[k] = st.n_interior > 0 ? st.mean_area * a0 * a0 : NAN;
        }
    }
    free(br);
    return rc;
}

/* The aggregate tables, in the order they are opened and closed. */
enum { AGG_DEPTH, AGG_MASS, AGG_FIT, AGG_MEMBERS, AGG_SLOPE, AGG_ALPHA, AGG_CELLS, AGG_N };
static const char *const AGG_NAME[AGG_N] = {"ensemble_depth.tsv", "ensemble_mass.tsv",  "ensemble_fit.tsv",
                                            "ensemble_members.tsv", "ensemble_slope.tsv", "ensemble_alpha.tsv",
                                            "ensemble_cells.tsv"};

int ens_aggregate(const char *dir, const ens_spec *sp, df_error *e)
{
    int rc = DF_OK, ns = sp->n_seeds;
    FILE *agg[AGG_N] = {NULL};
    double *cells = NULL, *area = NULL;
    double *cum = NULL, *mass = NULL, *mass_t = NULL;
    for (int i = 0; i < AGG_N; i++)
        if (!(agg[i] = outdir_open(dir, AGG_NAME[i], "w", e))) {
            rc = e ? e->code : DF_EIO;
            goto out;
        }
    FILE *fd = agg[AGG_DEPTH], *fm = agg[AGG_MASS], *ff = agg[AGG_FIT], *fl = agg[AGG_MEMBERS], *fs = agg[AGG_SLOPE],
         *fa = agg[AGG_ALPHA], *fc = agg[AGG_CELLS];
    const char *key = sp->sweep_key[0] ? sp->sweep_key : "none";
    fprintf(fd, "# ensemble of %d seeds per value of %s; cumulative broken springs per cross section (layer Z) up to t_h\n", ns,
            key);
    fprintf(fd, "sweep_value\tt_h\tZ\tz_cm\tn_members\tmean_broken\tsem_broken\n");
    fprintf(fm, "# ensemble of %d seeds per value of %s; normalised water mass (water_mass.tsv mass_norm)\n", ns, key);
    fprintf(fm, "sweep_value\tt_h\tn_members\tmean_mass_norm\tsem_mass_norm\n");
    fprintf(ff, "# power law mean_broken ~ z^exponent at t_end, least squares in log-log from the layer of the maximum "
                "(Z >= 1) down to the deepest layer with mean >= %g of it (as Fig. crack_d of a single run)\n",
            ENSSTATS_FIT_FRAC);
    fprintf(ff, "sweep_value\tt_h\texponent\texponent_se\tprefactor\tz_min_cm\tz_max_cm\tn_points\n");
    fprintf(fl, "member\tsweep_value\tseed\tdir\tbreaks\n");
    fprintf(fs, "# local slope d ln N / d ln z of each member's final profile (centred on layer Z), mean and s.e. "
                "over the members that have one\n");
    fprintf(fs, "sweep_value\tZ\tz_cm\tn_members\tmean_slope\tsem_slope\n");
    fprintf(fa, "# exponent alpha of N ~ z^alpha fitted per member over [z_min, z_max] (final profile), mean and s.e. "
                "over members; kind plateau: the range where the mean local slope is constant (longest run of >= %d "
                "layers at z >= %g cm within +-%g; nan if none)\n",
            ENS_PLATEAU_MIN, ENS_PLATEAU_ZMIN, ENS_PLATEAU_TOL);
    fprintf(fa, "sweep_value\tkind\tz_min_cm\tz_max_cm\tn_members\talpha_mean\talpha_sem\n");
    fprintf(fc, "# cells per cross-section at t_end (dryfrac polygons: components of the plane's unbroken "
                "springs with the +-1 plane window, debris under %d nodes ignored) at the nearest layer to z_cm; "
                "area: mean cell area of the cells not touching the sides [cm^2] (members without such cells skipped); "
                "mean and s.e. over members\n",
            ENS_CELL_MIN_NODES);
    fprintf(fc, "sweep_value\tz_cm\tZ\tn_members\tmean_cells\tsem_cells\tmean_area_cm2\tsem_area_cm2\n");
    if (!(cells = malloc((size_t)ENS_N_CELL_Z * ns * sizeof *cells)) ||
        !(area = malloc((size_t)ENS_N_CELL_Z * ns * sizeof *area))) {
        rc = df_error_set(e, DF_EMEM, "out of memory");
        goto out;
    }
    for (int k = 0; k < sp->n_sweep; k++) {
        const char *val = sp->sweep_key[0] ? sp->sweep_values[k] : "-";
        df_params p;
        char sub[2048], path[4096];
        if ((rc = ens_member(sp, k * ns, &p, sub, sizeof sub, e)))
            goto out;
        int nl = p.lattice.N_z + 1;
        double tt[16] = {0};
        int nt = depth_times(&p, tt, 16);
        free(cum);
        cum = calloc((size_t)nt * (size_t)nl * (size_t)ns, sizeof *cum);
        size_t nmass = 0;
        free(mass);
        free(mass_t);
        mass = NULL;
        mass_t = NULL;
        if (!cum) {
            rc = df_error_set(e, DF_EMEM, "out of memory");
            goto out;
        }
        for (int s = 0; s < ns; s++) {
            int i = k * ns + s;
            if ((rc = ens_member(sp, i, &p, sub, sizeof sub, e)))
                goto out;
            static const char *const CRACK_COLS[] = {"t_h", "Z", "dZ"}, *const MASS_COLS[] = {"t_h", "mass_norm"};
            tsv_table t;
            snprintf(path, sizeof path, "%s/%s/cracks.tsv", dir, sub);
            if ((rc = tsv_table_read_ints(path, CRACK_COLS, 3, 0x6UL, &t, e)))
                goto out;
            const int cT = 0, cZ = 1, cdZ = 2;
            for (size_t r = 0; r < t.nrow; r++) {
                const double *row = t.v + r * (size_t)t.ncol;
                if (!(row[cZ] >= 0 && row[cZ] < nl && row[cZ] == floor(row[cZ])) || !(fabs(row[cdZ]) <= 1) ||
                    row[cdZ] != floor(row[cdZ])) { /* checked before the casts: no wrapped index */
                    tsv_table_free(&t);
                    rc = df_error_set(e, DF_EINPUT, "%s: data row %zu: Z = %g, dZ = %g is no spring of a lattice of %d layers",
                                      path, r + 1, row[cZ], row[cdZ], nl);
                    goto out;
                }
                int L = ens_spring_layer((int)row[cZ], (int)row[cdZ]);
                if (L < 0 || L >= nl)
                    continue;
                for (int j = 0; j < nt; j++)
                    if (row[cT] <= tt[j] + 0.5 * p.time.dt_h)
                        cum[((size_t)j * nl + L) * ns + s] += 1.0;
            }
            fprintf(fl, "%d\t%s\t%" PRIu64 "\t%s\t%zu\n", i + 1, val, sp->seeds[s], sub, t.nrow);
            tsv_table_free(&t);
            snprintf(path, sizeof path, "%s/%s/cracks.tsv", dir, sub);
            double ck[ENS_N_CELL_Z], ak[ENS_N_CELL_Z];
            if ((rc = member_cells(path, &p, ck, ak, e)))
                goto out;
            for (int k = 0; k < ENS_N_CELL_Z; k++) {
                cells[(size_t)k * ns + s] = ck[k];
                area[(size_t)k * ns + s] = ak[k];
            }
            snprintf(path, sizeof path, "%s/%s/water_mass.tsv", dir, sub);
            if ((rc = tsv_table_read(path, MASS_COLS, 2, &t, e)))
                goto out;
            const int cmt = 0, cm = 1;
            if (!t.nrow || (s && t.nrow != nmass)) {
                tsv_table_free(&t);
                rc = df_error_set(e, DF_EINPUT, "%s: no t_h/mass_norm rows, or a row count unlike the other seeds'", path);
                goto out;
            }
            if (!s) {
                nmass = t.nrow;
                mass = calloc(nmass * (size_t)ns, sizeof *mass);
                mass_t = calloc(nmass, sizeof *mass_t);
                if (!mass || !mass_t) {
                    tsv_table_free(&t);
                    rc = df_error_set(e, DF_EMEM, "out of memory");
                    goto out;
                }
            }
            for (size_t r = 0; r < nmass; r++) {
                mass[r * ns + s] = t.v[r * (size_t)t.ncol + cm];
                mass_t[r] = t.v[r * (size_t)t.ncol + cmt];
            }
            tsv_table_free(&t);
        }
        double dz = p.lattice.L_z / p.lattice.N_z;
        double zf[1024], yf[1024], fin[1024];
        int nf = 0;
        for (int j = 0; j < nt; j++)
            for (int L = 0; L < nl; L++) {
                double m, se;
                mean_sem(cum + ((size_t)j * nl + L) * ns, ns, &m, &se);
                fprintf(fd, "%s\t%.10g\t%d\t%.10g\t%d\t%.10g\t%.10g\n", val, tt[j], L, L * dz, ns, m, se);
                if (j == nt - 1 && L < 1024)
                    fin[L] = m;
            }
        /* the single run's rule (fig_cracks.c): from the peak down to the deepest layer that
         * still holds ENSSTATS_FIT_FRAC of it; the sparse tail below (a few breaks per layer)
         * would otherwise pull the line far off the body of the profile */
        int i_peak, i_end;
        if (ensstats_peak_range(fin, nl < 1024 ? nl : 1024, ENSSTATS_FIT_FRAC, &i_peak, &i_end))
            for (int L = i_peak; L <= i_end; L++)
                if (fin[L] > 0) {
                    zf[nf] = L * dz;
                    yf[nf++] = fin[L];
                }
        double A = NAN, b = NAN, bse = NAN;
        if (ens_fit_power(zf, yf, nf, &A, &b, &bse))
            A = b = bse = NAN;
        fprintf(ff, "%s\t%.10g\t%.6g\t%.6g\t%.6g\t%.10g\t%.10g\t%d\n", val, tt[nt - 1], b, bse, A, nf ? zf[0] : NAN,
                nf ? zf[nf - 1] : NAN, nf);
        if ((rc = write_slopes(fs, fa, val, cum + (size_t)(nt - 1) * nl * ns, nl, ns, dz, e)))
            goto out;
        for (int k = 0; k < ENS_N_CELL_Z; k++) {
            double mc, sc, ma, sa;
            int nc = ensstats_mean_sem(cells + (size_t)k * ns, ns, &mc, &sc);
            ensstats_mean_sem(area + (size_t)k * ns, ns, &ma, &sa);
            fprintf(fc, "%s\t%g\t%d\t%d\t%.6g\t%.6g\t%.6g\t%.6g\n", val, ENS_CELL_Z[k],
                    ensstats_nearest_layer(ENS_CELL_Z[k], dz, nl - 1), nc, mc, sc, ma, sa);
        }
        for (size_t r = 0; r < nmass; r++) {
            double m, se;
            mean_sem(mass + r * ns, ns, &m, &se);
            fprintf(fm, "%s\t%.10g\t%d\t%.17g\t%.6g\n", val, mass_t[r], ns, m, se);
        }
    }
out:
    free(cum);
    free(mass);
    free(mass_t);
    for (int i = 0; i < AGG_N; i++) {
        int rc2;
        if (agg[i] && (rc2 = outdir_close(agg[i], AGG_NAME[i], rc ? NULL : e)) && !rc)
            rc = rc2;
    }
    free(cells);
    free(area);
    return rc;
}

/* ---- the command ------------------------------------------------------- */

int ens_run_member_sim(void *ctx, const df_params *p, const char *dir, int resume, df_error *e)
{
    volatile sig_atomic_t *stop = ctx;
    if (resume) {
        int finished = 0;
        return ckpt_resume(dir, SIM_QUIET_MEMBER, INFINITY, -1, stop, &finished, e);
    }
    return sim_run_fresh(p, dir, stop, SIM_QUIET_MEMBER, e);
}

/* --jobs N forks N members at once on this machine: each checks the memory
 * guard alone (lattice_create), so their sum is checked here, before anything is
 * written: the N largest members must fit together. */
static int ens_check_memory(const ens_spec *sp, int jobs, df_error *e)
{
    int n = ens_n_members(sp), k = jobs < n ? jobs : n;
    double have = lattice_machine_bytes(), top[1024] = {0}, sum = 0;
    if (k <= 1 || have <= 0)
        return DF_OK;
    if (k > 1024)
        k = 1024;
    for (int i = 0; i < n; i++) {
        df_params p;
        char sub[2048];
        int rc = ens_member(sp, i, &p, sub, sizeof sub, e);
        if (rc)
            return rc;
        double b = lattice_run_bytes(&p);
        for (int j = 0; j < k; j++) /* keep the k largest, in decreasing order */
            if (b > top[j]) {
                double t = top[j];
                top[j] = b;
                b = t;
            }
    }
    for (int j = 0; j < k; j++)
        sum += top[j];
    if (sum > LAT_MEM_FRACTION * have) {
        int fit = 0;
        for (double acc = 0; fit < k && (acc += top[fit]) <= LAT_MEM_FRACTION * have;)
            fit++;
        return df_error_set(e, DF_EINPUT,
                            "--jobs %d: %d members at once need about %.2f GB, this machine has %.2f GB (use --jobs %d "
                            "or fewer)",
                            jobs, k, sum / 1e9, have / 1e9, fit > 1 ? fit : 1);
    }
    return DF_OK;
}

int ens_run_all(const char *dir, const ens_spec *sp, int force, int jobs, int rank, int size, ens_run_fn fn, void *ctx,
                volatile sig_atomic_t *stop, df_error *e)
{
    int rc = DF_OK;
    ens_spec *have = malloc(sizeof *have);
    if (!have)
        return df_error_set(e, DF_EMEM, "out of memory");
    if (rank == 0) {
        if (sp && (rc = ens_check_memory(sp, jobs, e)))
            ;
        else if (!sp) {
            if (!ens_is_ensemble_dir(dir))
                rc = df_error_set(e, DF_EINPUT, "'%s' is not an ensemble directory (no %s)", dir, ENS_SPEC_FILE);
            else if (!(rc = ens_read_spec(dir, have, e)))
                rc = ens_check_memory(have, jobs, e);
        } else if (ens_is_ensemble_dir(dir) && !force) {
            df_error sub;
            df_error_clear(&sub);
            if ((rc = ens_read_spec(dir, have, e)))
                ;
            else if (ens_spec_compare(have, sp, &sub))
                rc = df_error_set(e, DF_EINPUT,
                                  "'%s' holds another ensemble (%s); use another -o DIR, or --force to replace it", dir,
                                  sub.msg);
            else
                *have = *sp;
        } else {
            if (!(rc = outdir_prepare(dir, force, e)) && !(rc = ens_write_spec(dir, sp, e)))
                *have = *sp;
        }
    }
    rc = ens_mpi_bcast_status(rc, size);
    if (!rc && rank > 0 && (rc = ens_read_spec(dir, have, e))) {
        fprintf(stderr, "dryfrac: error: rank %d: %s (is %s on a file system all ranks share?)\n", rank, e->msg, dir);
        /* tell rank 0 this rank takes no members, so it does not wait for it */
        int msg[2] = {-2, rc}, idx;
        MPI_Send(msg, 2, MPI_INT, 0, TAG_REQ, MPI_COMM_WORLD);
        MPI_Recv(&idx, 1, MPI_INT, 0, TAG_ASSIGN, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        free(have);
        return rc;
    }
    if (!rc) {
        if (rank == 0)
            printf("ensemble: %d members (%d sweep value(s) x %d seeds) in %s, %d rank(s), %d local job(s)\n",
                   ens_n_members(have), have->n_sweep, have->n_seeds, dir, size, jobs < 1 ? 1 : jobs);
        fflush(stdout);
        rc = ens_execute(dir, have, jobs, rank, size, fn, ctx, stop, e);
    }
    if (rank == 0 && !rc) {
        rc = ens_aggregate(dir, have, e);
        if (!rc)
            printf("ensemble: all %d members finished; averages in %s/ensemble_depth.tsv, ensemble_mass.tsv, "
                   "ensemble_fit.tsv\n",
                   ens_n_members(have), dir);
    }
    free(have);
    return rc;
}
