/* bench_state.h — shared by the benches that start from a run's checkpoint
 * (bench_break, bench_mg_cracks, bench_floor): their command line, a median, and
 * the run state rebuilt from RUN_DIR/checkpoint.h5 (bench_state_load /
 * bench_state_free). Exits with
 * the error message if anything fails: these are tools, not library code. */
#ifndef DF_BENCH_STATE_H
#define DF_BENCH_STATE_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/params.h"
#include "lattice/lattice.h"
#include "sim/checkpoint.h"
#include "solve/relax.h"

#ifdef _OPENMP
#include <omp.h>
#endif

/* The common command line RUN_DIR [sites] [threads]: returns the number of sites
 * (default def, clamped to 1..1000) and sets the thread count; exits 2 on misuse. */
static inline int bench_args(int argc, char **argv, const char *name, int def)
{
    if (argc < 2) {
        fprintf(stderr, "usage: %s RUN_DIR [sites] [threads]\n", name);
        exit(2);
    }
    int sites = argc > 2 ? atoi(argv[2]) : def;
    if (sites < 1 || sites > 1000)
        sites = def;
#ifdef _OPENMP
    if (argc > 3)
        omp_set_num_threads(atoi(argv[3]));
#endif
    return sites;
}

/* median of v[0..n) (sorts v in place; 0 for n = 0), for the benches' repeats */
static inline int bench_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static inline double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
    return n ? (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2])) : 0.0;
}

/* A run's state rebuilt from its checkpoint: the checkpoint data, its parameters
 * and solver options, the lattice (theta, positions, broken flags), a solver on it. */
typedef struct bench_state {
    ckpt_data d;
    df_params p;
    relax_options ro;
    lattice *L;
    relax_solver *S;
} bench_state;

static inline void bench_state_load(const char *dir, bench_state *b)
{
    df_error e;
    df_error_clear(&e);
    b->L = NULL;
    b->S = NULL;
    ckpt_data_init(&b->d);
    params_default(&b->p);
    /* any mode: the benches read the state only */
    if (ckpt_load_check(dir, &b->d, &b->p, RELAX_CERTIFIED, &e) || lattice_create(&b->p, &b->L, &e) || relax_create(b->L, &b->S, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        exit(2);
    }
    relax_options_from_params(&b->p, &b->ro);
    lattice_set_theta(b->L, b->d.theta_L, b->p.water.theta_S, b->p.elastic.kappa);
    memcpy(lattice_positions(b->L), b->d.positions, 3 * b->d.n_nodes * sizeof(double));
    if (lattice_set_broken_flags(b->L, b->d.broken, b->d.n_slots)) {
        fprintf(stderr, "%s: the checkpoint's broken flags do not fit the lattice\n", dir);
        exit(2);
    }
}

static inline void bench_state_free(bench_state *b)
{
    relax_free(b->S);
    lattice_free(b->L);
    ckpt_data_free(&b->d);
}

#endif
