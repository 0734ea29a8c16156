/* bench_run_paper_rule.c — does the paper's stopping rule change the crack pattern?
 * Runs the coupled loop (Sec. II.D) twice from the same seed: dryfrac's default
 * (max|F| <= tol_force, Newton-MG) and the paper's (Polak-Ribiere CG stopped at a
 * relative energy change <= 1e-4, global after every break, eqnEne), and compares
 * the broken springs, the max residual left and the per-depth counts.
 * usage: bench_run_paper_rule N t_end_h [seed] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/outdir.h"
#include "sim/sim.h"

static int run(int n, double tend, unsigned long seed, int paper, const char *dir, uint8_t **flags, long **layers,
               double *maxres, double *wall)
{
    df_params p;
    df_error e;
    params_default(&p);
    p.lattice.N_x = p.lattice.N_y = p.lattice.N_z = n;
    p.time.t_end_h = tend;
    p.run.seed = seed;
    p.run.threads = 1;
    p.run.n_vtk_times = 0;
    p.run.checkpoint_every_h = 0;
    if (paper)
        p.elastic.stop = STOP_ENERGY;
    struct sim *s;
    if (outdir_prepare(dir, 1, &e) || sim_create(&p, dir, &s, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    s->quiet = 1;
    if (paper) {
        frac_options o;
        frac_options_from_params(&o, &p);
        o.method = RELAX_METHOD_CG;
        frac_free(s->frac);
        if (frac_create(s->lat, s->solver, &o, &s->frac, &e))
            return 1;
    }
    double t0 = progress_now();
    *maxres = 0;
    while (s->step < s->n_steps) {
        if (sim_step(s, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        double r = lattice_max_residual(s->lat);
        if (r > *maxres)
            *maxres = r;
    }
    *wall = progress_now() - t0;
    size_t ns = lattice_n_slots(s->lat);
    *flags = malloc(ns);
    memcpy(*flags, lattice_broken_flags(s->lat), ns);
    *layers = malloc(sizeof(long) * (size_t)s->n_layers);
    memcpy(*layers, s->layer_broken, sizeof(long) * (size_t)s->n_layers);
    sim_finish(s, &e);
    sim_free(s);
    return 0;
}

int main(int argc, char **argv)
{
    int n = argc > 1 ? atoi(argv[1]) : 12;
    double tend = argc > 2 ? atof(argv[2]) : 200;
    unsigned long seed = argc > 3 ? strtoul(argv[3], NULL, 10) : 1;
    uint8_t *fa, *fb;
    long *la, *lb;
    double ra, rb, wa, wb;
    if (run(n, tend, seed, 0, "/tmp/dryfrac_rule_force", &fa, &la, &ra, &wa) ||
        run(n, tend, seed, 1, "/tmp/dryfrac_rule_paper", &fb, &lb, &rb, &wb))
        return 1;
    size_t ns = (size_t)9 * (n + 1) * (n + 1) * (n + 1);
    long na = 0, nb = 0, common = 0;
    for (size_t i = 0; i < ns; i++) {
        na += fa[i];
        nb += fb[i];
        common += fa[i] && fb[i];
    }
    printf("%d^3 to %g h, seed %lu\n", n, tend, seed);
    printf("force rule (Newton-MG, max|F| <= 1e-6): %ld broken, max residual after steps %.3g, %.1f s\n", na, ra, wa);
    printf("paper rule (PR-CG, dE/E <= 1e-4):       %ld broken, max residual after steps %.3g, %.1f s\n", nb, rb, wb);
    printf("common %ld, force-only %ld, paper-only %ld\nZ force paper\n", common, na - common, nb - common);
    for (int Z = 0; Z <= n; Z++)
        printf("%d %ld %ld\n", Z, la[Z], lb[Z]);
    return 0;
}
