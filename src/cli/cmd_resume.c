/* cmd_resume.c — `dryfrac resume DIR [--jobs N]`: continue a run from DIR/checkpoint.h5
 * (outputs bit-identical to an uninterrupted run; docs/checkpoint.md), or an
 * ensemble directory (finished members kept, the others resumed or started).
 * --until H stops at simulated time H (checkpoint written, exit 0, resumable);
 * --relax MODE continues in another elastic.relax mode (named explicitly, or refused).
 * Exit 0 done (or already finished), 2 bad/corrupt/mismatched checkpoint, 6 interrupted. */
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "sim/checkpoint.h"
#include "sim/ensemble.h"
#include "sim/sim.h"

int cmd_resume(int argc, char **argv)
{
    cli_opts o;
    df_error e;
    df_error_clear(&e);
    int rc = cli_parse(argc, argv, "resume", CLI_POS | CLI_JOBS | CLI_UNTIL | CLI_RELAX, &o, &e);
    if (rc == 1)
        return 0;
    if (rc)
        return cli_report(&e);
    volatile sig_atomic_t *stop = cli_install_stop_handler();
    if (ens_is_ensemble_dir(o.positional)) {
        if (o.relax >= 0) {
            df_error_set(&e, DF_EINPUT, "resume: --relax applies to a single run, not to the ensemble in '%s'",
                         o.positional);
            return cli_report(&e);
        }
        if (isfinite(o.until_h)) {
            df_error_set(&e, DF_EINPUT, "resume: --until applies to a single run, not to the ensemble in '%s' (resume "
                         "a member's directory with --until instead)", o.positional);
            return cli_report(&e);
        }
        int rank = 0, size = 1;
        int mpi = ens_mpi_init(&argc, &argv, &rank, &size);
        rc = ens_run_all(o.positional, NULL, 0, o.jobs, rank, size, ens_run_member_sim, (void *)stop,
                         stop, &e);
        if (rc && rank == 0)
            cli_report(&e);
        ens_mpi_finalize(mpi);
        return rc;
    }
    int finished = 0;
    rc = ckpt_resume(o.positional, SIM_QUIET_NONE, o.until_h, o.relax, stop, &finished, &e);
    if (rc)
        return cli_report(&e);
    if (finished)
        printf("resume: the run in %s is already finished; nothing to do\n", o.positional);
    return 0;
}
