/* bench_mg_cracks.c — quality of the multigrid-preconditioned global solve on a
 * real crack state (issue 4): how many inner PCG iterations the warm global
 * solve after one break needs, as the cascade does it (break, window solve of
 * half-width 3, global solve to tol_force).
 * usage: bench_mg_cracks RUN_DIR [sites=8] [threads]
 * Loads RUN_DIR/checkpoint.h5, relaxes globally to tol_force/10, then for the
 * `sites` most stretched springs (at least 6 nodes apart; state restored between):
 * breaks it, solves the window, then globally; prints per site the residual
 * left by the window, Newton and inner iterations, wall time, and the medians,
 * first with the reference (K0) multigrid, then with the multigrid rebuilt on
 * the Hessian at the start state (elastic.precond = current), and their ratios. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_state.h"

int main(int argc, char **argv)
{
    int sites = bench_args(argc, argv, "bench_mg_cracks", 8);
    bench_state b;
    bench_state_load(argv[1], &b);
    lattice *L = b.L;
    relax_solver *S = b.S;
    df_error e;
    df_error_clear(&e);
    size_t nn = lattice_n_nodes(L), ns = lattice_n_slots(L);
    relax_options ro = b.ro;
    const double tol = ro.tol_force;
    relax_stats st;
    ro.tol_force = 0.1 * tol;
    if (relax_solve(S, &ro, &st, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    ro.tol_force = tol;
    printf("t = %.1f h, broken %zu, start relaxed to %.1e (%ld Newton, %ld inner)\n", b.d.t_h, lattice_n_broken(L),
           st.max_residual, st.iterations, relax_last_inner_iterations(S));
    double *P0 = malloc(3 * nn * sizeof(double)), *f0 = malloc(ns * sizeof(double));
    uint8_t *B0 = malloc(ns);
    size_t *site = malloc((size_t)sites * sizeof(size_t));
    double *inner = malloc((size_t)sites * sizeof(double)), *secs = malloc((size_t)sites * sizeof(double));
    if (!P0 || !f0 || !B0 || !site || !inner || !secs) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    memcpy(P0, lattice_positions(L), 3 * nn * sizeof(double));
    memcpy(B0, lattice_broken_flags(L), ns);
    lattice_spring_forces(L, f0);
    int got = 0;
    for (int pass = 0; got < sites; pass++) {
        size_t best = SIZE_MAX;
        for (size_t s = 0; s < ns; s++)
            if (f0[s] > 0 && !B0[s] && (best == SIZE_MAX || f0[s] > f0[best]))
                best = s;
        if (best == SIZE_MAX || pass > 100000)
            break;
        int X, Y, Z, dd, ok = 1;
        lattice_spring_ends(L, best, &X, &Y, &Z, &dd);
        for (int k = 0; k < got; k++) {
            int X2, Y2, Z2, d2;
            lattice_spring_ends(L, site[k], &X2, &Y2, &Z2, &d2);
            if (abs(X2 - X) < 6 && abs(Y2 - Y) < 6 && abs(Z2 - Z) < 6)
                ok = 0;
        }
        if (ok)
            site[got++] = best;
        f0[best] = -f0[best]; /* taken (sign restored below) */
    }
    for (size_t s = 0; s < ns; s++)
        f0[s] = fabs(f0[s]);
    /* the same sites with the reference (K0) multigrid, then with the multigrid
     * rebuilt on the Hessian at the start state (elastic.precond = current) */
    double med_inner[2], med_secs[2];
    for (int mode = 0; mode < 2; mode++) {
        if (mode == 1 && relax_refresh_preconditioner(S, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        printf("precond = %s\n", mode ? "current" : "reference");
        printf("site  X  Y  Z  d  f/Fc     window_res  newton inner  global_s\n");
        for (int k = 0; k < got; k++) {
            size_t s = site[k];
            int X, Y, Z, dd;
            lattice_spring_ends(L, s, &X, &Y, &Z, &dd);
            lattice_break(L, s);
            relax_notify_break(S, s);
            int lo[3] = {X - 3, Y - 3, Z - 3}, hi[3] = {X + 3, Y + 3, Z + 3};
            relax_solve_box(S, lo, hi, &ro, &st, &e);
            double wres = lattice_max_residual(L);
            if (relax_solve(S, &ro, &st, &e)) {
                fprintf(stderr, "%s\n", e.msg);
                return 1;
            }
            inner[k] = (double)relax_last_inner_iterations(S);
            secs[k] = st.seconds;
            printf("%-4d %2d %2d %2d  %d  %.5f  %.2e    %ld      %2.0f   %.3f\n", k, X, Y, Z, dd, f0[s] / b.p.elastic.F_c,
                   wres, st.iterations, inner[k], secs[k]);
            memcpy(lattice_positions(L), P0, 3 * nn * sizeof(double));
            lattice_set_broken_flags(L, B0, ns);
        }
        med_inner[mode] = bench_median(inner, got);
        med_secs[mode] = bench_median(secs, got);
        printf("median over %d sites: %.1f inner PCG iterations, %.3f s per global solve\n", got, med_inner[mode],
               med_secs[mode]);
    }
    printf("current / reference: %.2f x inner iterations, %.2f x time per global solve\n",
           med_inner[1] / med_inner[0], med_secs[1] / med_secs[0]);
    free(P0);
    free(f0);
    free(B0);
    free(site);
    free(inner);
    free(secs);
    bench_state_free(&b);
    return 0;
}
