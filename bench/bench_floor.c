/* bench_floor.c — what one global re-equilibration at least costs (issue 4): from a
 * run's checkpoint, the median wall time of each piece a warm Newton–multigrid
 * solve after a break cannot skip — the double gradient at its start and at the
 * line-search point, the Hessian blocks, one block product and one V-cycle per inner
 * iteration, the force/residual cache refresh that the next decision reads — and
 * the floor they give with 1 inner iteration and with the measured mean count, so
 * the growth of a run's cost can be set against the 15-minute target.
 * usage: bench_floor RUN_DIR [repeats] [threads] [global_solves] [mean_inner] */
#include <math.h>

#include "bench_state.h"
#include "fracture/fracture.h"
#include "solve/mg.h"

static double now(void) { return omp_get_wtime(); }

int main(int argc, char **argv)
{
    int reps = bench_args(argc, argv, "bench_floor", 20);
    double n_global = argc > 4 ? atof(argv[4]) : 43219, mean_inner = argc > 5 ? atof(argv[5]) : 10.6;
    bench_state b;
    bench_state_load(argv[1], &b);
    lattice *L = b.L;
    const size_t n = lattice_n_nodes(L);
    df_error e;
    mg_hier *h;
    frac_options fo;
    frac_state *fs;
    frac_options_from_params(&fo, &b.p);
    if (mg_create(L, &h, &e) || mg_rebuild_current(h, L, &e) || frac_create(L, b.S, &fo, &fs, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 2;
    }
    /* n_dof = 3n + 2 on periodic lattices (the periods): the gradient and the vectors hold them */
    const size_t nd = lattice_n_dof(L);
    float *G = malloc(sizeof(float) * LAT_HB * LAT_NDIR * n), *u = calloc(nd, sizeof(float)),
          *y = calloc(nd, sizeof(float)), *z = calloc(nd, sizeof(float));
    double *g = malloc(sizeof(double) * nd), *t[5];
    for (int k = 0; k < 5; k++)
        t[k] = malloc(sizeof(double) * (size_t)reps);
    if (!G || !u || !y || !z || !g || !t[0] || !t[1] || !t[2] || !t[3] || !t[4]) {
        fprintf(stderr, "out of memory\n");
        return 2;
    }
    for (size_t i = 0; i < 3 * n; i++) /* a rough vector, like an inner CG direction */
        u[i] = (float)((i * 2654435761u) % 1000) / 1000.0f - 0.5f;
    lattice_hess_blocks(L, lattice_positions(L), G);
    for (int r = 0; r < reps; r++) { /* interleaved: machine noise hits every piece alike */
        double t0 = now();
        lattice_energy_grad(L, lattice_positions(L), g);
        double t1 = now();
        lattice_hess_blocks(L, lattice_positions(L), G);
        double t2 = now();
        lattice_block_residual(L, G, NULL, u, y);
        double t3 = now();
        mg_apply_f(h, L, u, z);
        double t4 = now();
        /* a solve that is already converged: its start gradient + the refresh from it */
        if (frac_relax_global(fs, 1e300, NULL, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 2;
        }
        double t5 = now();
        t[0][r] = t1 - t0, t[1][r] = t2 - t1, t[2][r] = t3 - t2, t[3][r] = t4 - t3, t[4][r] = t5 - t4;
    }
    double m[5];
    for (int k = 0; k < 5; k++)
        m[k] = bench_median(t[k], reps);
    m[4] = fmax(0.0, m[4] - m[0]); /* the refresh alone */
    const char *name[5] = {"gradient (double)", "Hessian blocks", "block product (float)", "V-cycle (float)",
                           "cache refresh"};
    int threads = 1;
#pragma omp parallel
#pragma omp single
    threads = omp_get_num_threads();
    printf("%s: t = %.1f h, %zu nodes, %zu broken, %d threads, median of %d\n", argv[1], b.d.t_h, n,
           lattice_n_broken(L), threads, reps);
    for (int k = 0; k < 5; k++)
        printf("  %-22s %7.3f ms\n", name[k], 1e3 * m[k]);
    /* a warm solve: gradient, blocks, (product + V-cycle) per inner iteration, the
     * line-search gradient, the refresh */
    double fixed = 2 * m[0] + m[1] + m[4], per_inner = m[2] + m[3];
    double one = fixed + per_inner, mean = fixed + mean_inner * per_inner;
    printf("one global solve: %.1f ms fixed + %.1f ms per inner iteration\n", 1e3 * fixed, 1e3 * per_inner);
    printf("  1 inner iteration: %.1f ms; %.1f (mean of the run): %.1f ms\n", 1e3 * one, mean_inner, 1e3 * mean);
    printf("%.0f global solves (the run's count): %.0f s at 1 inner iteration, %.0f s at %.1f; target 900 s\n",
           n_global, n_global * one, n_global * mean, mean_inner);
    for (int k = 0; k < 5; k++)
        free(t[k]);
    free(G), free(u), free(y), free(z), free(g);
    frac_free(fs);
    mg_free(h);
    bench_state_free(&b);
    return 0;
}
