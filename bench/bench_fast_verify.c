/* bench_fast_verify.c — calibration and check of the fast rule's error estimate
 * (docs/fracture.md): a coupled run with elastic.relax = fast in which every
 * accepted decision is checked against an exact solve from the same state
 * (frac_options.verify), and, after every step, the invariant: at an equilibrium
 * solved to tol_force no spring exceeds F_c (1 + tol_decision).
 * usage: bench_fast_verify N_xy N_z t_end_h [seed] [amp_shell] [decay_len] [tol_decision] [decay_pow] [dump_file]
 * dump_file: one calibration line per checked spring near the threshold, for
 * bench/fit_fast_bound.py (fracture.c, dump_calibration).
 * DRYFRAC_VERIFY_PERIODIC=1 in the environment: a laterally periodic lattice
 * (lattice.boundary_xy = periodic; docs/periodic.md), the invariant's equilibrium
 * then includes the periods.
 * prints: decisions checked, wrong beyond the bound, max |f_exact - f| / estimate
 * (must stay < 1), max |f_exact - f| / F_c, invariant violations. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/outdir.h"
#include "sim/sim.h"

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: bench_fast_verify N_xy N_z t_end_h [seed] [amp_shell] [decay_len] [tol_decision] [decay_pow] [dump_file]\n");
        return 2;
    }
    df_params p;
    df_error e;
    params_default(&p);
    int nxy = atoi(argv[1]), nz = atoi(argv[2]);
    p.lattice.N_x = p.lattice.N_y = nxy;
    p.lattice.N_z = nz;
    p.lattice.L_x = p.lattice.L_y = p.lattice.L_z * nxy / nz;
    p.time.t_end_h = atof(argv[3]);
    p.run.seed = argc > 4 ? strtoull(argv[4], NULL, 10) : 1;
    if (argc > 7)
        p.elastic.tol_decision = atof(argv[7]);
    p.run.threads = 1;
    p.run.n_vtk_times = 0;
    p.run.checkpoint_every_h = 0;
    p.elastic.relax = RELAX_FAST;
    const char *per_env = getenv("DRYFRAC_VERIFY_PERIODIC");
    const int periodic = per_env && atoi(per_env) != 0;
    if (periodic)
        p.lattice.boundary_xy = BOUNDARY_PERIODIC;
    struct sim *s;
    char dir[64]; /* per process: several checks may run at once */
    snprintf(dir, sizeof dir, "/tmp/dryfrac_fast_verify.%ld", (long)getpid());
    if (outdir_prepare(dir, 1, &e) || sim_create(&p, dir, &s, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    s->quiet = 1;
    frac_options o;
    frac_options_from_params(&o, &p);
    o.verify = 1;
    if (argc > 5)
        o.amp_shell = atof(argv[5]);
    if (argc > 6)
        o.decay_len = atof(argv[6]);
    if (argc > 8)
        o.decay_pow = atof(argv[8]);
    if (argc > 9 && !(o.verify_dump = fopen(argv[9], "w"))) {
        fprintf(stderr, "bench_fast_verify: cannot write %s\n", argv[9]);
        return 1;
    }
    frac_free(s->frac);
    if (frac_create(s->lat, s->solver, &o, &s->frac, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        return 1;
    }
    const size_t n3 = lattice_n_dof(s->lat); /* positions, and the periods on a periodic lattice */
    double *keep = malloc(n3 * sizeof *keep);
    long inv_viol = 0, steps = 0;
    double inv_max = 0;
    while (s->step < s->n_steps) {
        if (sim_step(s, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        /* the invariant, on the state the step ended in (restored afterwards) */
        memcpy(keep, lattice_positions(s->lat), n3 * sizeof *keep);
        if (frac_relax_global(s->frac, p.elastic.tol_force, NULL, &e)) {
            fprintf(stderr, "%s\n", e.msg);
            return 1;
        }
        double m1;
        frac_top(s->frac, &m1);
        if (m1 / p.elastic.F_c - 1 > inv_max)
            inv_max = m1 / p.elastic.F_c - 1;
        if (m1 > p.elastic.F_c * (1 + p.elastic.tol_decision))
            inv_viol++;
        memcpy(lattice_positions(s->lat), keep, n3 * sizeof *keep);
        frac_refresh(s->frac); /* (frac_relax_global counts no cascade solve: the stats stay the cascade's) */
        steps++;
    }
    const frac_stats *fs = frac_get_stats(s->frac);
    printf("%dx%dx%d%s to %g h seed %llu amp_shell %g decay_len %g decay_pow %g tol_decision %g\n", nxy, nxy, nz,
           periodic ? " periodic" : "", p.time.t_end_h, (unsigned long long)p.run.seed, o.amp_shell, o.decay_len, o.decay_pow, p.elastic.tol_decision);
    printf("breaks %ld checks %ld wrong_beyond_bound %ld max_err/estimate: within 3 eps of the threshold %.3f, within 0.3 F_c "
           "%.3f; max_err/F_c (within 3 eps) %.4g\n",
           fs->breaks, fs->verify_checks, fs->verify_tol_viol, fs->verify_max_ratio_comp, fs->verify_max_ratio,
           fs->verify_max_err / p.elastic.F_c);
    printf("steps %ld invariant_violations %ld max(f/F_c - 1) at tol_force equilibrium %.4g\n", steps, inv_viol,
           inv_max);
    printf("window solves %ld tile fixes %ld global solves %ld (need %ld cap %ld size/seam %ld)\n", fs->relax_box,
           fs->tile_fixes, fs->relax_global, fs->global_need, fs->global_cap, fs->global_size);
    free(keep);
    if (o.verify_dump)
        fclose(o.verify_dump);
    sim_finish(s, &e);
    sim_free(s);
    return fs->verify_tol_viol || inv_viol || fs->verify_max_ratio_comp >= 1.0;
}
