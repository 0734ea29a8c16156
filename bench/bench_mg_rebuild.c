/* bench_mg_rebuild.c — the cost of rebuilding the current-Hessian multigrid (the
 * step solve's preconditioner, rebuilt every run.precond_rebuild_steps steps or
 * precond_rebuild_breaks breaks): from a run's checkpoint, the median wall time of
 * mg_rebuild_current, and a checksum of the hierarchy it builds (one V-cycle of a
 * fixed vector), so that two builds can be compared for speed and for bits.
 * usage: bench_mg_rebuild RUN_DIR [repeats] [threads] */
#include <math.h>
#include <stdint.h>

#include "bench_state.h"
#include "solve/mg.h"

int main(int argc, char **argv)
{
    int reps = bench_args(argc, argv, "bench_mg_rebuild", 5);
    bench_state b;
    bench_state_load(argv[1], &b);
    lattice *L = b.L;
    const size_t nd = lattice_n_dof(L), n = lattice_n_nodes(L);
    df_error e;
    mg_hier *h;
    double *t = malloc(sizeof(double) * (size_t)reps);
    float *r = calloc(nd, sizeof(float)), *z = calloc(nd, sizeof(float));
    if (!t || !r || !z || mg_create(L, &h, &e)) {
        fprintf(stderr, "bench_mg_rebuild: %s\n", r ? e.msg : "out of memory");
        return 2;
    }
    for (int k = 0; k < reps; k++) {
        double t0 = omp_get_wtime();
        if (mg_rebuild_current(h, L, &e)) {
            fprintf(stderr, "bench_mg_rebuild: %s\n", e.msg);
            return 2;
        }
        t[k] = omp_get_wtime() - t0;
    }
    for (size_t i = 0; i < 3 * n; i++)
        r[i] = (float)((i * 2654435761u) % 1000) / 1000.0f - 0.5f;
    mg_apply_f(h, L, r, z);
    uint64_t sum = 1469598103934665603ull; /* FNV-1a over the V-cycle's bits */
    const unsigned char *p = (const unsigned char *)z;
    for (size_t i = 0; i < sizeof(float) * 3 * n; i++)
        sum = (sum ^ p[i]) * 1099511628211ull;
    printf("%s: %zu nodes, %zu broken, %d levels: rebuild median %.3f s of %d, V-cycle checksum %016llx\n", argv[1], n,
           lattice_n_broken(L), mg_levels(h), bench_median(t, reps), reps, (unsigned long long)sum);
    mg_free(h);
    free(t), free(r), free(z);
    bench_state_free(&b);
    return 0;
}
