/* bench_periodic_relax.c — the global solve on a laterally periodic lattice
 * (docs/periodic.md): the reduced-coordinate CG against Newton-multigrid, each from
 * the undeformed lattice (cold) and then warm after a few more breaks (as the coupled
 * run solves after a break), on NX x NY x NZ cells under the issue-3 drying profile,
 * intact or with the crack of tests/test_periodic_mg.c (across both seams).
 * usage: bench_periodic_relax [NX=24] [NY=24] [NZ=12] [cracked=1] [tol=1e-8] [reps=3]
 * Prints per method: wall seconds (median of reps), Newton/CG iterations, inner PCG
 * iterations, energy and periods; for Newton-MG the last repetition's seconds in the
 * multigrid build/update, V-cycles, Hessian products, line-search gradients. Not a test: timings depend on the machine's load. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lattice/lattice.h"
#include "solve/relax.h"

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void crack(lattice *L, int extra)
{
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    const int xc = sx / 2;
    for (int Z = 0; Z < 3; Z++)
        for (int Y = 0; Y < sy; Y++)
            for (int d = 0; d < LAT_NDIR; d++)
                if (LAT_DIR[d][0] == 1)
                    lattice_break(L, lattice_spring_id(L, xc, Y, Z, d));
    for (int Z = 0; Z < 2; Z++)
        for (int Y = 1; Y < sy - 1; Y += 2)
            lattice_break(L, lattice_spring_id(L, sx - 1, Y, Z, 0));
    for (int X = 0; X < sx; X += 3)
        lattice_break(L, lattice_spring_id(L, X, sy - 1, 0, 1));
    if (extra) /* the crack deepens by one layer under half the section */
        for (int Y = 0; Y < sy / 2; Y++)
            for (int d = 0; d < LAT_NDIR; d++)
                if (LAT_DIR[d][0] == 1)
                    lattice_break(L, lattice_spring_id(L, xc, Y, 3, d));
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    const int nx = argc > 1 ? atoi(argv[1]) : 24, ny = argc > 2 ? atoi(argv[2]) : 24, nz = argc > 3 ? atoi(argv[3]) : 12;
    const int cracked = argc > 4 ? atoi(argv[4]) : 1;
    const double tol = argc > 5 ? atof(argv[5]) : 1e-8;
    const int reps = argc > 6 ? atoi(argv[6]) : 3;
    df_params p;
    params_default(&p);
    p.lattice.N_x = nx;
    p.lattice.N_y = ny;
    p.lattice.N_z = nz;
    p.lattice.boundary_xy = BOUNDARY_PERIODIC;
    df_error e;
    printf("method\tsolve\twall_s\titerations\tinner\tenergy\tperiod_x\tperiod_y\tmg_s\tvcycle_s\thv_s\tls_s\n");
    for (int mi = 0; mi < 2; mi++) {
        const relax_method m = mi ? RELAX_METHOD_FAST : RELAX_METHOD_CG;
        double tc[16], tw[16];
        relax_stats sc = {0}, sw = {0};
        long ic = 0, iw = 0;
        double per_c[2] = {0, 0}, per_w[2] = {0, 0}, pc[4] = {0}, pw[4] = {0};
        for (int r = 0; r < reps && r < 16; r++) {
            lattice *L;
            relax_solver *s;
            if (lattice_create(&p, &L, &e) || relax_create(L, &s, &e)) {
                fprintf(stderr, "%s\n", e.msg);
                return 1;
            }
            int sx, sy, sz;
            lattice_dims(L, &sx, &sy, &sz);
            double th[1024];
            for (int Z = 0; Z < sz; Z++)
                th[Z] = 0.05 + 0.45 / (1 + exp(-(Z - nz / 3.0) / 1.5));
            lattice_set_theta(L, th, 0.5, 0.2);
            if (cracked)
                crack(L, 0);
            relax_options o = {m, STOP_FORCE, tol, 0, 1000000, 0, NULL};
            double t0 = now_s();
            if (relax_solve(s, &o, &sc, &e))
                fprintf(stderr, "cold: %s\n", e.msg);
            tc[r] = now_s() - t0;
            ic = m == RELAX_METHOD_FAST ? relax_last_inner_iterations(s) : 0;
            relax_last_profile(s, pc);
            lattice_periods(L, per_c);
            if (cracked) {
                crack(L, 1);
                t0 = now_s();
                if (relax_solve(s, &o, &sw, &e))
                    fprintf(stderr, "warm: %s\n", e.msg);
                tw[r] = now_s() - t0;
                iw = m == RELAX_METHOD_FAST ? relax_last_inner_iterations(s) : 0;
                relax_last_profile(s, pw);
                lattice_periods(L, per_w);
            }
            relax_free(s);
            lattice_free(L);
        }
        qsort(tc, reps, sizeof(double), cmp_d);
        const char *name = mi ? "newton-mg" : "cg";
        printf("%s\tcold\t%.4f\t%ld\t%ld\t%.15g\t%.12g\t%.12g\t%.4f\t%.4f\t%.4f\t%.4f\n", name, tc[reps / 2],
               sc.iterations, ic, sc.energy, per_c[0], per_c[1], pc[0], pc[1], pc[2], pc[3]);
        if (cracked) {
            qsort(tw, reps, sizeof(double), cmp_d);
            printf("%s\twarm\t%.4f\t%ld\t%ld\t%.15g\t%.12g\t%.12g\t%.4f\t%.4f\t%.4f\t%.4f\n", name, tw[reps / 2],
                   sw.iterations, iw, sw.energy, per_w[0], per_w[1], pw[0], pw[1], pw[2], pw[3]);
        }
    }
    return 0;
}
