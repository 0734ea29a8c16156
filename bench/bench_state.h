/* bench_state.h — shared by the benches that start from a run's checkpoint
 * (bench_break, bench_mg_cracks): their command line, and load RUN_DIR/checkpoint.h5 and rebuild the
 * lattice (theta, positions, broken flags) and a solver on it. Exits with the
 * error message if anything fails: these are tools, not library code. */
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

static inline void bench_load_state(const char *dir, ckpt_data *d, df_params *p, lattice **L, relax_solver **S)
{
    df_error e;
    df_error_clear(&e);
    ckpt_data_init(d);
    params_default(p);
    if (ckpt_load_check(dir, d, p, &e) || lattice_create(p, L, &e) || relax_create(*L, S, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        exit(2);
    }
    lattice_set_theta(*L, d->theta_L, p->water.theta_S, p->elastic.kappa);
    memcpy(lattice_positions(*L), d->positions, 3 * d->n_nodes * sizeof(double));
    if (lattice_set_broken_flags(*L, d->broken, d->n_slots)) {
        fprintf(stderr, "%s: the checkpoint's broken flags do not fit the lattice\n", dir);
        exit(2);
    }
}

#endif
