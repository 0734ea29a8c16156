/* cmd_relax.c — `dryfrac relax [-c FILE] [-s KEY=VALUE]... --theta FILE -o DIR [--force]`:
 * equilibrium of the spring network (Sec. II.A, II.C: eqnEne minimised, eq. 3
 * forces, natural lengths eqna0-eqna2) from the undeformed lattice for theta_L
 * given per layer; with lattice.boundary_xy = periodic the periods are relaxed too
 * (docs/periodic.md). Writes DIR/relax.tsv, DIR/lattice.vtu, DIR/params.ini. */
#include <errno.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "core/outdir.h"
#include "core/tsv.h"
#include "io/vtk.h"
#include "lattice/lattice.h"
#include "solve/relax.h"

int cmd_relax_read_theta(const char *path, const df_params *p, double *theta, df_error *e)
{
    const int nz = p->lattice.N_z;
    tsv *t;
    int rc = tsv_open(path, "--theta ", &t, e), col[2], got = 0, rows = 0;
    if (rc)
        return rc;
    static const char *const COLS[] = {"Z", "theta_L"};
    char *seen = calloc((size_t)nz + 1, 1);
    if (!seen)
        rc = df_error_set(e, DF_EMEM, "out of memory");
    else if (tsv_ncols(t) != 2 || tsv_cols(t, COLS, 2, col, NULL))
        rc = df_error_set(e, DF_EINPUT, "--theta %s:%ld: header must be 'Z<TAB>theta_L'", path, tsv_lineno(t));
    while (!rc && !(rc = tsv_next(t, &got, e)) && got) {
        long Z;
        double th;
        if ((rc = tsv_int(t, col[0], 0, nz, &Z, e)) || (rc = tsv_num(t, col[1], &th, e)))
            break;
        if (seen[Z]) {
            rc = tsv_fail(t, col[0], e, "Z = %ld given twice", Z);
            break;
        }
        if (th < 0.0 || th > p->water.theta_S) {
            rc = tsv_fail(t, col[1], e, "theta_L = %g at Z = %ld outside [0, theta_S = %g]", th, Z, p->water.theta_S);
            break;
        }
        seen[Z] = 1;
        theta[Z] = th;
        rows++;
    }
    if (!rc && rows != nz + 1) {
        int miss = 0;
        while (miss <= nz && seen[miss])
            miss++;
        rc = df_error_set(e, DF_EINPUT, "--theta %s: %d rows, need one per Z = 0..%d (Z = %d missing)", path, rows, nz,
                          miss);
    }
    free(seen);
    tsv_free(t);
    return rc;
}

int cmd_relax(int argc, char **argv)
{
    cli_opts o;
    df_error e;
    df_error_clear(&e);
    int rc = cli_parse(argc, argv, "relax", CLI_CONFIG | CLI_OUT | CLI_THETA, &o, &e);
    if (rc == 1)
        return 0;
    if (rc)
        return cli_report(&e);
    const df_params *p = &o.params;
    if (p->run.threads > 0)
        omp_set_num_threads(p->run.threads);
    double *theta = malloc(sizeof(double) * (p->lattice.N_z + 1));
    if (!theta)
        return cli_report(&(df_error){DF_EMEM, "out of memory"});
    if ((rc = cmd_relax_read_theta(o.theta_file, p, theta, &e))) {
        free(theta);
        return cli_report(&e);
    }
    lattice *L = NULL;
    relax_solver *s = NULL;
    relax_stats st;
    int created = 0;
    if ((rc = lattice_create(p, &L, &e)) || (rc = relax_create(L, &s, &e)))
        goto out;
    lattice_set_theta(L, theta, p->water.theta_S, p->elastic.kappa);
    relax_options opt;
    relax_options_from_params(p, &opt);
    opt.method = p->elastic.relax == RELAX_EXACT ? RELAX_METHOD_CG : RELAX_METHOD_FAST;
    if ((rc = relax_solve(s, &opt, &st, &e)))
        goto out;
    /* spring statistics (tension: k(|r| - a) > 0) */
    size_t over = 0;
    double max_t = 0.0, max_c = 0.0;
    for (size_t sid = 0; sid < lattice_n_slots(L); sid++) {
        if (!lattice_slot_valid(L, sid) || lattice_is_broken(L, sid))
            continue;
        double f = lattice_spring_force(L, sid);
        over += f > p->elastic.F_c;
        if (f > max_t)
            max_t = f;
        if (-f > max_c)
            max_c = -f;
    }
    if ((rc = outdir_prepare(o.out_dir, o.force, &e)))
        goto out;
    created = 1;
    FILE *f = outdir_open(o.out_dir, "relax.tsv", "w", &e);
    if (!f) {
        rc = e.code;
        goto out;
    }
    /* the relaxed periods (lattice units; nan: free sides, no period) */
    double per[2] = {NAN, NAN};
    if (lattice_periodic(L))
        lattice_periods(L, per);
    fprintf(f, "energy\tmax_residual\titerations\tgradient_evals\tseconds\tsprings_over_Fc_tension\tmax_tension\t"
               "max_compression\tperiod_x\tperiod_y\n");
    fprintf(f, "%.15g\t%.6g\t%ld\t%ld\t%.6f\t%zu\t%.9g\t%.9g\t%.17g\t%.17g\n", st.energy, st.max_residual,
            st.iterations, st.gradient_evals, st.seconds, over, max_t, max_c, per[0], per[1]);
    if ((rc = outdir_close(f, "relax.tsv", &e)))
        goto out;
    char path[4096];
    if ((rc = outdir_path(path, sizeof path, o.out_dir, "lattice.vtu", &e)) ||
        (rc = vtk_write_lattice(path, L, NULL, 0.0, &e)) || (rc = outdir_write_params(o.out_dir, p, &e)))
        goto out;
    printf("relax: %s: E = %.10g, max|F| = %.3g, %ld iterations, %ld gradient evals, %.3f s, %zu springs over F_c\n",
           o.out_dir, st.energy, st.max_residual, st.iterations, st.gradient_evals, st.seconds, over);
out:
    if (rc && created)
        outdir_remove(o.out_dir);
    relax_free(s);
    lattice_free(L);
    free(theta);
    return rc ? cli_report(&e) : 0;
}
