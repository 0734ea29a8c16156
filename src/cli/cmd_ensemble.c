/* cmd_ensemble.c — `dryfrac ensemble [-c FILE] [-s K=V]... --seeds 1-7 [--sweep K=V1,..]
 * [--jobs N] -o DIR`: seeds x sweep values of the coupled run (the paper's 7-seed
 * averages of Figs. crack_t, crack_d), serial, N forked jobs, or MPI ranks under mpirun. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "sim/ensemble.h"

static int ensemble_main(const cli_opts *o, int argc, char **argv)
{
    df_error e;
    df_error_clear(&e);
    volatile sig_atomic_t *stop = cli_install_stop_handler();
    int rank = 0, size = 1;
    int mpi = ens_mpi_init(&argc, &argv, &rank, &size);
    int rc;
    {
        ens_spec sp;
        memset(&sp, 0, sizeof sp);
        sp.base = o->params;
        sp.n_sweep = 1;
        if (o->n_sweep) {
            snprintf(sp.sweep_key, sizeof sp.sweep_key, "%s", o->sweep_key);
            sp.n_sweep = o->n_sweep;
            for (int i = 0; i < o->n_sweep; i++)
                snprintf(sp.sweep_values[i], sizeof sp.sweep_values[i], "%s", o->sweep_values[i]);
        }
        rc = ens_parse_seeds(o->seeds, &sp, &e);
        if (!rc)
            rc = ens_run_all(o->out_dir, &sp, o->force, o->jobs, rank, size, ens_run_member_sim,
                             (void *)stop, stop, &e);
    }
    if (rc && rank == 0)
        cli_report(&e);
    ens_mpi_finalize(mpi);
    return rc;
}

int cmd_ensemble(int argc, char **argv)
{
    cli_opts o;
    df_error e;
    df_error_clear(&e);
    int rc = cli_parse(argc, argv, "ensemble", CLI_CONFIG | CLI_OUT | CLI_SWEEP | CLI_SEEDS | CLI_JOBS, &o, &e);
    if (rc == 1)
        return 0;
    if (rc)
        return cli_report(&e);
    if (!o.seeds) {
        df_error_set(&e, DF_EINPUT, "ensemble: missing --seeds (e.g. --seeds 1-7)");
        return cli_report(&e);
    }
    return ensemble_main(&o, argc, argv);
}
