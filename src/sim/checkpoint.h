/* checkpoint.h — HDF5 checkpoints of a coupled run (issue: long runs).
 * ckpt_write is called by the time loop (src/sim) every run.checkpoint_every_h
 * simulated hours, at most every run.checkpoint_wall_s wall seconds, on
 * SIGINT/SIGTERM and at the end. Written atomically (tmp + fsync + rename).
 * The file layer (ckpt_data, ckpt_file_write/read) knows nothing of struct sim,
 * so the format is tested on its own; docs/checkpoint.md describes the layout. */
#ifndef DF_CHECKPOINT_H
#define DF_CHECKPOINT_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "core/params.h"

#define CKPT_FORMAT "dryfrac-checkpoint"
#define CKPT_FORMAT_VERSION 1
#define CKPT_FILE "checkpoint.h5"
#define CKPT_TMP "checkpoint.h5.tmp"
#define CKPT_MAX_KV 32
#define CKPT_NAME_LEN 64

struct sim;

/* A named 64-bit integer (output cursors in bytes, counters). */
typedef struct ckpt_i64 {
    char name[CKPT_NAME_LEN];
    int64_t v;
} ckpt_i64;

/* A named double (next output times). */
typedef struct ckpt_f64 {
    char name[CKPT_NAME_LEN];
    double v;
} ckpt_f64;

/* A named double array the time loop may add (e.g. solver warm-start data). */
typedef struct ckpt_array {
    char name[CKPT_NAME_LEN];
    size_t n;
    double *v; /* owned by the ckpt_data that holds it */
} ckpt_array;

/* Everything a checkpoint holds, as plain data. Arrays are owned (ckpt_data_free). */
typedef struct ckpt_data {
    char program_version[32];   /* DF_VERSION of the writer */
    int64_t format_version;     /* CKPT_FORMAT_VERSION of the writer */
    char *params_ini;           /* the run's params.ini text (params_write) */
    int64_t step;               /* completed coupling steps */
    double t_h;                 /* simulated time [h] */
    uint64_t rng[4];            /* xoshiro256** state */
    int64_t finished;           /* 1: written at the end of the run */
    double water_t_h;           /* time of the water field [h] */
    size_t n_theta;             /* N_z + 1 */
    double *theta_L;            /* theta_L at the lattice nodes (replay check) */
    size_t n_nodes;             /* lattice nodes */
    double *positions;          /* 3 * n_nodes, interleaved xyz (lattice units) */
    size_t n_slots;             /* spring slots = 9 * n_nodes */
    uint8_t *broken;            /* one byte per slot, 1 = broken */
    int n_cursors;              /* byte sizes of the output files (file name -> bytes) */
    ckpt_i64 cursors[CKPT_MAX_KV];
    int n_times;                /* next output times [h] (name -> value) */
    ckpt_f64 times[CKPT_MAX_KV];
    int n_counters;             /* counters (breaks, relaxations, ...) */
    ckpt_i64 counters[CKPT_MAX_KV];
    int n_arrays;
    ckpt_array arrays[CKPT_MAX_KV];
    uint64_t checksum;          /* filled by write/read: ckpt_checksum() */
} ckpt_data;

void ckpt_data_init(ckpt_data *d);
void ckpt_data_free(ckpt_data *d);
/* Append to the named lists (DF_EINPUT if full or the name is too long / repeated). */
int ckpt_add_cursor(ckpt_data *d, const char *file, int64_t bytes, df_error *e);
int ckpt_add_time(ckpt_data *d, const char *name, double t_h, df_error *e);
int ckpt_add_counter(ckpt_data *d, const char *name, int64_t v, df_error *e);
/* Copies v. */
int ckpt_add_array(ckpt_data *d, const char *name, const double *v, size_t n, df_error *e);
/* Lookups: DF_EINPUT (with a message naming the entry) if absent. */
int ckpt_get_cursor(const ckpt_data *d, const char *file, int64_t *bytes, df_error *e);
int ckpt_get_time(const ckpt_data *d, const char *name, double *t_h, df_error *e);
int ckpt_get_counter(const ckpt_data *d, const char *name, int64_t *v, df_error *e);
const ckpt_array *ckpt_get_array(const ckpt_data *d, const char *name);

/* 64-bit FNV-1a over every stored field in a fixed order (documented). */
uint64_t ckpt_checksum(const ckpt_data *d);

/* Write d to dir/CKPT_FILE atomically: dir/CKPT_TMP, fsync, rename, fsync(dir).
 * Test hook: env DRYFRAC_CKPT_DELAY_MS=n sleeps n ms between the fsync of the
 * temporary file and the rename (to kill a run mid-checkpoint in tests). */
int ckpt_file_write(const char *dir, const ckpt_data *d, df_error *e);
/* Write d to exactly this path (no atomic rename; used by the above and tests). */
int ckpt_file_write_path(const char *path, const ckpt_data *d, df_error *e);
/* Read and verify path: format name, format version, checksum. Any defect is
 * DF_EINPUT with one line naming the file and what is wrong. */
int ckpt_file_read(const char *path, ckpt_data *d, df_error *e);
/* The same, with every array's size checked before its allocation: against the
 * file's size, and against the lattice of expect (NULL: the file's size only). */
int ckpt_file_read_expect(const char *path, const df_params *expect, ckpt_data *d, df_error *e);

/* Write DIR/checkpoint.h5 for the run's current state (between steps). */
int ckpt_write(const struct sim *s, df_error *e);


/* 1 if dir holds a finished run whose checkpoint was deleted (to keep only its results):
 * no checkpoint, params.ini, the outputs, and a run_stats.tsv of the run's full step count. */
int ckpt_finished_without_file(const char *dir);

/* Read DIR/checkpoint.h5 and check it against DIR/params.ini (params_compare,
 * run.threads excepted), the lattice size and the output files' sizes. Touches
 * nothing. On success d and p (the checkpoint's parameters, threads from params.ini)
 * are filled; every failure is DF_EINPUT with one line. */
int ckpt_load_check(const char *dir, ckpt_data *d, df_params *p, int relax_override, df_error *e);

/* `dryfrac resume DIR`: ckpt_load_check, water replay from t = 0 compared bit
 * for bit with the stored theta_L, then the run state restored, cracks.tsv /
 * depth_stats.tsv / front.tsv truncated to the checkpointed offsets, water files
 * regenerated, and the time loop continued to t_end (sim_run + sim_finish).
 * A finished run: *finished = 1, DF_OK, nothing done. quiet: SIM_QUIET_* (sim.h).
 * until_h (INFINITY: none): stop once the simulated time reaches it, with a
 * checkpoint and DF_OK (the run stays resumable).
 * relax_override (-1: none): continue in another elastic.relax mode, named
 * explicitly (params.ini is rewritten with it). Without it a checkpoint is
 * continued only in its own mode; one written before the modes were split (no
 * relax_modes counter), whose "fast" is today's "certified", is refused. */
int ckpt_resume(const char *dir, int quiet, double until_h, int relax_override, volatile sig_atomic_t *stop,
                int *finished, df_error *e);

#endif
