/* bench_relax.c — timing of the equilibrium solver on the issue-3 benchmark:
 * N^3 lattice, theta(Z) = 0.05 + 0.45/(1+exp(-(Z-c)/1.5)) (eq. eqna0), cold
 * solve with c = 8, then warm re-relaxation with c = 8.1. Also the kernel cost.
 * usage: bench_relax [N=50] [method fast|cg] [tol=1e-6] [threads] [stop force|energy] [tol_energy=1e-4]
 * env: DF_WARM_CURRENT=1 the warm solve on the multigrid rebuilt on the current Hessian
 * (rebuild time printed, not counted); DF_PROFILE=1 multigrid build/V-cycle timings. */
#define _POSIX_C_SOURCE 200809L
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <math.h>

#include "lattice/lattice.h"
#include "solve/relax.h"
#include "solve/mg.h"

static int use_cpu_clock = 0; /* DF_CPUTIME=1: process CPU time (robust on a loaded machine, 1 thread) */
static double now_s(void)
{
    struct timespec ts;
    clock_gettime(use_cpu_clock ? CLOCK_PROCESS_CPUTIME_ID : CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void set_theta(lattice *L, double c)
{
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    double th[1024];
    for (int Z = 0; Z < sz; Z++)
        th[Z] = 0.05 + 0.45 / (1 + exp(-(Z - c) / 1.5));
    lattice_set_theta(L, th, 0.5, 0.2);
}

int main(int argc, char **argv)
{
    int N = argc > 1 ? atoi(argv[1]) : 50;
    relax_method m = (argc > 2 && !strcmp(argv[2], "cg")) ? RELAX_METHOD_CG : RELAX_METHOD_FAST;
    double tol = argc > 3 ? atof(argv[3]) : 1e-6;
    if (argc > 4)
        omp_set_num_threads(atoi(argv[4]));
    use_cpu_clock = getenv("DF_CPUTIME") != NULL;
    df_params p;
    df_error e;
    params_default(&p);
    p.lattice.N_x = p.lattice.N_y = p.lattice.N_z = N;
    lattice *L;
    relax_solver *s;
    if (lattice_create(&p, &L, &e) || relax_create(L, &s, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    size_t n3 = 3 * lattice_n_nodes(L);
    double *g = malloc(sizeof(double) * n3);
    set_theta(L, 8.0);
    int reps = 20;
    double t0 = now_s();
    for (int r = 0; r < reps; r++)
        lattice_energy_grad(L, lattice_positions(L), g);
    double tk = (now_s() - t0) / reps;
    printf("N=%d threads=%d nodes=%zu springs=%zu kernel(energy+grad) %.3f ms = %.2f ns/spring\n", N,
           omp_get_max_threads(), lattice_n_nodes(L), lattice_n_springs(L), 1e3 * tk, 1e9 * tk / lattice_n_springs(L));
    if (getenv("DF_PROFILE")) {
        mg_hier *h;
        double *z = malloc(sizeof(double) * n3), *y = malloc(sizeof(double) * n3);
        for (size_t i = 0; i < n3; i++)
            g[i] = sin(0.1 * i);
        t0 = now_s();
        mg_create(L, &h, &e);
        mg_update(h, L, &e);
        double tb = now_s() - t0;
        t0 = now_s();
        int nv = getenv("DF_PROFILE_REPS") ? atoi(getenv("DF_PROFILE_REPS")) : 5;
        for (int r = 0; r < nv; r++)
            mg_apply(h, L, g, z);
        double tv = (now_s() - t0) / nv;
        t0 = now_s();
        for (int r = 0; r < 5; r++)
            lattice_hess_vec(L, lattice_positions(L), g, y);
        double th = (now_s() - t0) / 5;
        lattice_break(L, lattice_spring_id(L, 20, 20, 0, 0));
        t0 = now_s();
        mg_update(h, L, &e);
        double tu = now_s() - t0;
        printf("mg: %d levels, %.1f MB, build %.3f s, V-cycle %.2f ms, hess_vec %.2f ms, update after 1 break %.3f ms\n",
               mg_levels(h), mg_bytes(h) / 1e6, tb, 1e3 * tv, 1e3 * th, 1e3 * tu);
        mg_free(h);
        free(z);
        free(y);
        return 0;
    }
    stop_rule stop = (argc > 5 && !strcmp(argv[5], "energy")) ? STOP_ENERGY : STOP_FORCE;
    relax_options o = {m, stop, tol, argc > 6 ? atof(argv[6]) : 1e-4, 1000000, 0, NULL};
    relax_stats st;
    int rc = relax_solve(s, &o, &st, &e);
    double pf[4];
    relax_last_profile(s, pf);
    printf("      profile: mg update %.3f s, V-cycles %.3f s, H v %.3f s, line-search grads %.3f s, inner %ld\n", pf[0],
           pf[1], pf[2], pf[3], relax_last_inner_iterations(s));
    printf("cold  %-4s rc=%d E=%.12e res=%.3g it=%ld evals=%ld time=%.3f s\n", m == RELAX_METHOD_CG ? "cg" : "fast", rc,
           st.energy, st.max_residual, st.iterations, st.gradient_evals, st.seconds);
    if (o.stop == STOP_ENERGY) {
        double fm;
        int lo[3] = {0, 0, 0}, hi[3] = {N, N, N};
        lattice_max_force_box(L, lo, hi, 0, &fm);
        printf("      energy rule: max|F| left %.3g (= %.2g F_c), max spring tension %.6g\n", st.max_residual,
               st.max_residual / 0.003, fm);
    }
    set_theta(L, 8.1);
    double t_refresh = now_s();
    if (getenv("DF_WARM_CURRENT") && relax_refresh_preconditioner(s, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    t_refresh = now_s() - t_refresh;
    if (getenv("DF_WARM_CURRENT"))
        printf("      current-Hessian multigrid rebuilt in %.3f s (not in the warm time below)\n", t_refresh);
    rc = relax_solve(s, &o, &st, &e);
    relax_last_profile(s, pf);
    printf("      profile: mg update %.3f s, V-cycles %.3f s, H v %.3f s, line-search grads %.3f s, inner %ld\n", pf[0],
           pf[1], pf[2], pf[3], relax_last_inner_iterations(s));
    printf("warm  %-4s rc=%d E=%.12e res=%.3g it=%ld evals=%ld time=%.3f s\n", m == RELAX_METHOD_CG ? "cg" : "fast", rc,
           st.energy, st.max_residual, st.iterations, st.gradient_evals, st.seconds);
    /* one break: the most loaded spring; local window of half-width w, then global */
    for (int w = 3; w <= 6; w += 3) {
        int lo[3] = {0, 0, 0}, hi[3] = {N, N, N};
        double fmax;
        size_t sid = lattice_max_force_box(L, lo, hi, 0, &fmax);
        int X, Y, Z, d;
        lattice_spring_ends(L, sid, &X, &Y, &Z, &d);
        lattice_break(L, sid);
        relax_notify_break(s, sid);
        int blo[3] = {X - w, Y - w, Z - w}, bhi[3] = {X + 1 + w, Y + 1 + w, Z + 1 + w};
        relax_options ob = o;
        ob.method = RELAX_METHOD_CG;
        rc = relax_solve_box(s, blo, bhi, &ob, &st, &e);
        printf("break (%d,%d,%d,d=%d) F=%.4g: box half-width %d: rc=%d it=%ld evals=%ld time=%.4f s; global residual after box %.3g\n",
               X, Y, Z, d, fmax, w, rc, st.iterations, st.gradient_evals, st.seconds, lattice_max_residual(L));
        rc = relax_solve(s, &o, &st, &e);
        printf("      then global %-4s rc=%d it=%ld evals=%ld time=%.3f s (includes preconditioner update)\n",
               m == RELAX_METHOD_CG ? "cg" : "fast", rc, st.iterations, st.gradient_evals, st.seconds);
    }
    free(g);
    relax_free(s);
    lattice_free(L);
    return 0;
}
