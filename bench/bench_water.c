/* bench_water.c — speed of the water solver (eqnP, Sec. II.B): the paper's
 * four-diameter sweep (d_g = 0.100, 0.050, 0.030, 0.010 mm) to 200 h on the paper's
 * grid with a stop every dt = 0.1 h, median of several repeats; plus the cost and
 * accuracy of the time tolerance (rtol = atol) and of the grid refinement.
 * usage: bench_water [repeats (default 7)] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "water/water.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_dbl(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct outcome {
    double seconds, mass100, mass200;
    long steps, rhs;
} outcome;

/* One run to t_end with a stop every dt; mass_norm at 100 h and at the end. */
static int run(const df_params *p, outcome *o)
{
    water_model *w = NULL;
    df_error e;
    double t0 = now();
    if (water_create(p, &w, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    long n = (long)ceil(p->time.t_end_h / p->time.dt_h - 1e-9);
    o->mass100 = NAN;
    for (long k = 1; k <= n; k++) {
        if (water_advance(w, (double)k * p->time.dt_h, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            water_free(w);
            return 1;
        }
        if (k * p->time.dt_h == 100.0 || fabs(k * p->time.dt_h - 100.0) < 1e-9)
            o->mass100 = water_mass_norm(w);
    }
    o->mass200 = water_mass_norm(w);
    water_stats(w, &o->steps, &o->rhs);
    water_free(w);
    o->seconds = now() - t0;
    return 0;
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 7;
    if (reps < 1 || reps > 1000)
        reps = 7;
    const double dgs[4] = {0.100, 0.050, 0.030, 0.010};
    df_params p;
    params_default(&p);

    /* 1. the sweep A-D on the paper's grid (N_z = 50, refine = 1), default tolerances */
    double *tot = malloc(sizeof(double) * (size_t)reps);
    long steps[4] = {0}, rhs[4] = {0};
    double each[4] = {0};
    for (int r = 0; r < reps; r++) {
        tot[r] = 0;
        for (int d = 0; d < 4; d++) {
            df_params q = p;
            q.water.d_g = dgs[d];
            outcome o;
            if (run(&q, &o))
                return 1;
            tot[r] += o.seconds;
            each[d] += o.seconds / reps;
            steps[d] = o.steps;
            rhs[d] = o.rhs;
        }
    }
    qsort(tot, (size_t)reps, sizeof *tot, cmp_dbl);
    printf("sweep A-D to 200 h, N_z = 50, refine = 1, rtol = atol = %g, 2000 stops of dt = 0.1 h\n", p.water.rtol);
    printf("  total: median %.4f s, min %.4f s, max %.4f s over %d repeats (target < 1 s: %.1fx under)\n",
           tot[reps / 2], tot[0], tot[reps - 1], reps, 1.0 / tot[reps / 2]);
    for (int d = 0; d < 4; d++)
        printf("  d_g = %.3f mm: mean %.4f s, %ld CVODE steps, %ld rhs evaluations\n", dgs[d], each[d], steps[d], rhs[d]);
    free(tot);

    /* 2. time tolerance: error of mass_norm(100 h) against rtol = 1e-12, d_g = 0.05 mm */
    df_params q = p;
    q.water.rtol = q.water.atol = 1e-12;
    outcome ref;
    if (run(&q, &ref))
        return 1;
    printf("time tolerance (d_g = 0.05 mm, refine 1): reference rtol = 1e-12: mass_norm(100 h) = %.12f, %ld steps, %.3f s\n",
           ref.mass100, ref.steps, ref.seconds);
    const double tols[] = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
    for (int i = 0; i < 7; i++) {
        double tol = tols[i];
        q.water.rtol = q.water.atol = tol;
        outcome o;
        if (run(&q, &o))
            return 1;
        printf("  rtol = atol = %.0e: |mass_norm(100 h) - ref| = %.2e, |mass_norm(200 h) - ref| = %.2e, %5ld steps, %.3f s\n",
               tol, fabs(o.mass100 - ref.mass100), fabs(o.mass200 - ref.mass200), o.steps, o.seconds);
    }

    /* 3. grid refinement (spatial error for comparison with the time error) */
    outcome fine;
    q = p;
    q.water.refine = 32;
    if (run(&q, &fine))
        return 1;
    printf("grid (d_g = 0.05 mm): reference refine = 32: mass_norm(100 h) = %.12f, %.3f s\n", fine.mass100, fine.seconds);
    for (int k = 1; k <= 16; k *= 2) {
        q.water.refine = k;
        outcome o;
        if (run(&q, &o))
            return 1;
        printf("  refine = %2d (%4d cells): |mass_norm(100 h) - ref| = %.2e, %5ld steps, %.3f s\n", k, 50 * k,
               fabs(o.mass100 - fine.mass100), o.steps, o.seconds);
    }
    return 0;
}
