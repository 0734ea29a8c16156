/* bench_break.c — how far one break's perturbation reaches, and how accurate a
 * local window solve is, measured on a real crack state (issue 4).
 * usage: bench_break RUN_DIR [sites] [threads]
 * Loads RUN_DIR/checkpoint.h5, relaxes globally to 1e-10, then for the `sites`
 * most loaded springs (one at a time, state restored between): breaks it, gets
 * the exact new equilibrium (global, 1e-10) and, for several window half-widths
 * w, the window solve (to 1e-10 inside); prints the force errors near the break,
 * inside and outside the window, the window's shell residual, and the reach of
 * the perturbation |f_exact - f_before| by Chebyshev distance. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_state.h"

static int cheb(const lattice *L, size_t sid, const int c[3])
{
    int X, Y, Z, d;
    lattice_spring_ends(L, sid, &X, &Y, &Z, &d);
    int m = 0, a[3] = {X, Y, Z}, b[3] = {X + LAT_DIR[d][0], Y + LAT_DIR[d][1], Z + LAT_DIR[d][2]};
    for (int i = 0; i < 3; i++) {
        int da = abs(a[i] - c[i]), db = abs(b[i] - c[i]);
        int dd = da < db ? da : db;
        if (dd > m)
            m = dd;
    }
    return m;
}

int main(int argc, char **argv)
{
    int sites = bench_args(argc, argv, "bench_break", 3);
    bench_state b;
    bench_state_load(argv[1], &b);
    lattice *L = b.L;
    relax_solver *S = b.S;
    df_error e;
    df_error_clear(&e);
    size_t nn = lattice_n_nodes(L), ns = lattice_n_slots(L);
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    relax_options ro = b.ro;
    ro.tol_force = 1e-10;
    relax_stats st;
    relax_solve(S, &ro, &st, &e);
    printf("t = %.1f h, broken %zu, global to %.1e: %.2f s\n", b.d.t_h, lattice_n_broken(L), st.max_residual, st.seconds);
    double *P0 = malloc(3 * nn * sizeof(double)), *f0 = malloc(ns * sizeof(double)), *fE = malloc(ns * sizeof(double)),
           *fw = malloc(ns * sizeof(double));
    uint8_t *B0 = malloc(ns);
    memcpy(P0, lattice_positions(L), 3 * nn * sizeof(double));
    memcpy(B0, lattice_broken_flags(L), ns);
    lattice_spring_forces(L, f0);
    /* the sites: the most stretched springs, at least 6 nodes apart */
    size_t *site = malloc(sites * sizeof(size_t));
    int got = 0;
    double *tmp = malloc(ns * sizeof(double));
    memcpy(tmp, f0, ns * sizeof(double));
    while (got < sites) {
        size_t best = SIZE_MAX;
        for (size_t s = 0; s < ns; s++)
            if (tmp[s] > 0 && (best == SIZE_MAX || tmp[s] > tmp[best]))
                best = s;
        if (best == SIZE_MAX)
            break;
        tmp[best] = 0;
        int X, Y, Z, dd, ok = 1;
        lattice_spring_ends(L, best, &X, &Y, &Z, &dd);
        int c[3] = {X, Y, Z};
        for (int k = 0; k < got; k++)
            if (cheb(L, site[k], c) < 6)
                ok = 0;
        if (ok)
            site[got++] = best;
    }
    const int W[] = {2, 3, 4, 6, 8};
    const int nw = sizeof W / sizeof W[0];
    for (int k = 0; k < got; k++) {
        size_t s = site[k];
        int X, Y, Z, dd;
        lattice_spring_ends(L, s, &X, &Y, &Z, &dd);
        int c[3] = {X, Y, Z};
        printf("\nsite %d: spring %zu at (%d,%d,%d) d=%d, f/Fc = %.4f\n", k, s, X, Y, Z, dd, f0[s] / b.p.elastic.F_c);
        lattice_break(L, s);
        relax_solve(S, &ro, &st, &e);
        lattice_spring_forces(L, fE);
        printf("  exact: %.3f s, %ld it\n  reach: max|f_exact - f_before| by distance:", st.seconds, st.iterations);
        double reach[40] = {0};
        for (size_t q = 0; q < ns; q++) {
            int dist = cheb(L, q, c);
            if (dist < 40 && fabs(fE[q] - f0[q]) > reach[dist] && q != s)
                reach[dist] = fabs(fE[q] - f0[q]);
        }
        for (int r = 0; r < 16; r++)
            printf(" %d:%.1e", r, reach[r]);
        printf("\n");
        /* top of the exact state */
        size_t t1 = 0;
        for (size_t q = 0; q < ns; q++)
            if (fE[q] > fE[t1])
                t1 = q;
        printf("  exact top: %zu f/Fc %.5f dist %d\n", t1, fE[t1] / b.p.elastic.F_c, cheb(L, t1, c));
        printf("  w   box_s   it  shell_res  err_d<=2  err_in   err_out  err_top  ratio\n");
        for (int iw = 0; iw < nw; iw++) {
            int w = W[iw];
            memcpy(lattice_positions(L), P0, 3 * nn * sizeof(double));
            int lo[3] = {X - w, Y - w, Z - w}, hi[3];
            int b[3] = {X + LAT_DIR[dd][0], Y + LAT_DIR[dd][1], Z + LAT_DIR[dd][2]};
            for (int i = 0; i < 3; i++) {
                int mn = c[i] < b[i] ? c[i] : b[i], mx = c[i] > b[i] ? c[i] : b[i];
                lo[i] = mn - w < 0 ? 0 : mn - w;
                int smax = (i == 0 ? sx : i == 1 ? sy : sz) - 1;
                hi[i] = mx + w > smax ? smax : mx + w;
            }
            relax_options rb = ro;
            relax_solve_box(S, lo, hi, &rb, &st, &e);
            lattice_spring_forces(L, fw);
            int l1[3] = {lo[0] - 1, lo[1] - 1, lo[2] - 1}, h1[3] = {hi[0] + 1, hi[1] + 1, hi[2] + 1};
            double shell = lattice_max_residual_box(L, l1, h1);
            double en = 0, ei = 0, eo = 0;
            for (size_t q = 0; q < ns; q++) {
                double er = fabs(fw[q] - fE[q]);
                int X2, Y2, Z2, d2;
                lattice_spring_ends(L, q, &X2, &Y2, &Z2, &d2);
                int in = X2 >= lo[0] && X2 <= hi[0] && Y2 >= lo[1] && Y2 <= hi[1] && Z2 >= lo[2] && Z2 <= hi[2];
                if (cheb(L, q, c) <= 2 && er > en)
                    en = er;
                if (in && er > ei)
                    ei = er;
                if (!in && er > eo)
                    eo = er;
            }
            printf("  %-3d %6.4f %4ld  %.2e  %.2e  %.2e  %.2e  %.2e  %.3f\n", w, st.seconds, st.iterations, shell, en, ei, eo,
                   fabs(fw[t1] - fE[t1]), fmax(ei, eo) / shell);
        }
        memcpy(lattice_positions(L), P0, 3 * nn * sizeof(double));
        lattice_set_broken_flags(L, B0, ns);
    }
    free(P0);
    free(f0);
    free(fE);
    free(fw);
    free(B0);
    free(site);
    free(tmp);
    bench_state_free(&b);
    return 0;
}
