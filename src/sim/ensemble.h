/* ensemble.h — ensembles of coupled runs (seeds x one swept key), the data
 * behind the paper's Figs. crack_t and crack_d (7-seed averages per d_g):
 * member layout DIR/<key>=<value>/seed=<n>/ (each a normal, resumable run dir),
 * scheduling (serial, --jobs N forked children, or MPI ranks with dynamic
 * assignment by rank 0), and ensemble averages with standard errors as TSV. */
#ifndef DF_ENSEMBLE_H
#define DF_ENSEMBLE_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "core/params.h"
#include "sim/checkpoint.h"

#define ENS_MAX_SWEEP 64
#define ENS_MAX_SEEDS 4096
#define ENS_SPEC_FILE "ensemble.ini"

typedef struct ens_spec {
    df_params base;                         /* parameters shared by every member */
    char sweep_key[128];                    /* "" = no sweep */
    int n_sweep;                            /* >= 1 (one empty value when no sweep) */
    char sweep_values[ENS_MAX_SWEEP][64];
    int n_seeds;
    uint64_t seeds[ENS_MAX_SEEDS];
} ens_spec;

/* Seeds as "A-B", "A,B,C" or a mix ("1-3,8"); each an unsigned 64-bit integer. */
int ens_parse_seeds(const char *s, ens_spec *sp, df_error *e);

int ens_n_members(const ens_spec *sp);
/* Member i (sweep-major: i = sweep_index * n_seeds + seed_index): its parameters
 * and its directory relative to the ensemble dir ("water.d_g=0.100/seed=3" or "seed=3"). */
int ens_member(const ens_spec *sp, int i, df_params *p, char *subdir, size_t n, df_error *e);

/* DIR/params.ini (base parameters) + DIR/ensemble.ini (sweep key, values, seeds). */
int ens_write_spec(const char *dir, const ens_spec *sp, df_error *e);
int ens_read_spec(const char *dir, ens_spec *sp, df_error *e);
/* 0 if the two describe the same ensemble, else DF_EINPUT naming the difference. */
int ens_spec_compare(const ens_spec *a, const ens_spec *b, df_error *e);
/* 1 if DIR holds an ensemble (DIR/ensemble.ini). */
int ens_is_ensemble_dir(const char *dir);

/* State of a member run directory. */
typedef enum { ENS_NEW = 0, ENS_RESUME = 1, ENS_DONE = 2 } ens_state;
/* NEW: no checkpoint; RESUME: checkpoint of an unfinished run; DONE: final checkpoint,
 * or none but a run_stats.tsv of the run's full step count (checkpoint deleted). */
ens_state ens_member_state(const char *member_dir);
/* 0 if the member directory's params.ini is the run the ensemble asks for (want: from
 * ens_member; the thread count aside), else DF_EINPUT naming the difference: a
 * directory copied in from elsewhere may hold another run. */
int ens_member_params_match(const char *member_dir, const df_params *want, df_error *e);

/* Runs one member: resume = 0 fresh run into an empty dir, 1 continue from its checkpoint.
 * Returns an exit status (0 ok, 2 input, 6 interrupted, ...); prints nothing on success. */
typedef int (*ens_run_fn)(void *ctx, const df_params *p, const char *dir, int resume, df_error *e);

/* MPI: call first/last in the ensemble command. ens_mpi_init calls MPI_Init only
 * when launched by mpirun (OMPI_COMM_WORLD_SIZE / PMIX_RANK / PMI_RANK set). */
int ens_mpi_init(int *argc, char ***argv, int *rank, int *size);
void ens_mpi_finalize(int used);
/* Rank 0 tells the other ranks whether to go on (status 0) or stop with status. */
int ens_mpi_bcast_status(int status, int size);

/* Run every member not yet finished. World size 1: jobs at a time (1 = in this
 * process, >1 = forked children); under MPI, rank 0 hands out member indices on
 * request and computes members itself in forked children (jobs of them, default 1),
 * the other ranks run one member at a time in-process. One summary line per member
 * on stdout. stop (may be NULL; set by SIGINT/SIGTERM): no new members are started,
 * running children get SIGTERM (they checkpoint and exit 6). Returns 0 when every member finished, else the first failing status
 * (on rank 0; other ranks return their own). */
int ens_execute(const char *dir, const ens_spec *sp, int jobs, int rank, int size, ens_run_fn fn, void *ctx,
                volatile sig_atomic_t *stop, df_error *e);

/* Ensemble averages over the seeds of each sweep value (every member finished):
 * DIR/ensemble_depth.tsv, DIR/ensemble_mass.tsv, DIR/ensemble_fit.tsv,
 * DIR/ensemble_members.tsv (columns in docs/checkpoint.md). */
int ens_aggregate(const char *dir, const ens_spec *sp, df_error *e);

/* The member runner of the real ensemble: a fresh coupled run (sim_create, sim_run,
 * sim_finish, no progress line) or ckpt_resume. ctx: volatile sig_atomic_t *stop flag. */
int ens_run_member_sim(void *ctx, const df_params *p, const char *dir, int resume, df_error *e);

/* The whole ensemble command on every rank: rank 0 prepares DIR (a new one; an
 * existing ensemble dir of the same specification is continued; another one is
 * refused with DF_EINPUT unless force), all ranks run ens_execute, rank 0 writes
 * the averages. sp may be NULL on ranks > 0 (it is read from DIR after rank 0 made it)
 * and on rank 0 for a resume of an existing DIR. */
int ens_run_all(const char *dir, const ens_spec *sp, int force, int jobs, int rank, int size, ens_run_fn fn, void *ctx,
                volatile sig_atomic_t *stop, df_error *e);

/* Depth layer a broken spring is counted in (the cross section it cuts):
 * Z for an in-plane spring (dZ = 0), the shallower end for a spring that spans two layers. */
int ens_spring_layer(int Z, int dZ);

/* Least squares of log(y) = log(A) + b log(z): A, b and the standard error of b. n >= 3. */
int ens_fit_power(const double *z, const double *y, int n, double *A, double *b, double *b_se);

#endif
