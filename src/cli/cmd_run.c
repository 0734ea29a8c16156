/* cmd_run.c — `dryfrac run [-c FILE] [-s KEY=VALUE]... -o DIR [--sweep K=V1,..] [--force]`:
 * the coupled drying-fracture simulation of the paper (Sec. II.D) into DIR, one
 * sub-directory per sweep value. SIGINT/SIGTERM: checkpoint, exit status 6. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "core/outdir.h"
#include "sim/sim.h"

int cmd_run(int argc, char **argv)
{
    cli_opts o;
    df_error e;
    df_error_clear(&e);
    int rc = cli_parse(argc, argv, "run", CLI_CONFIG | CLI_OUT | CLI_SWEEP, &o, &e);
    if (rc == 1)
        return 0;
    if (rc)
        return cli_report(&e);
    int existed = outdir_exists(o.out_dir);
    if ((rc = outdir_prepare(o.out_dir, o.force, &e)))
        return cli_report(&e);
    volatile sig_atomic_t *stop = cli_install_stop_handler();
    if (!o.n_sweep) {
        rc = sim_run_fresh(&o.params, o.out_dir, stop, SIM_QUIET_NONE, &e);
    } else {
        /* DIR/sweep.tsv (key value subdir), as 'water' writes it, for the figures */
        FILE *f = outdir_open(o.out_dir, "sweep.tsv", "w", &e);
        rc = f ? DF_OK : e.code;
        if (f)
            fprintf(f, "key\tvalue\tsubdir\n");
        for (int i = 0; i < o.n_sweep && !rc; i++) {
            df_params p = o.params;
            char assign[256], name[256], sub[8192];
            snprintf(assign, sizeof assign, "%s=%s", o.sweep_key, o.sweep_values[i]);
            cli_sweep_dirname(&o, i, name, sizeof name);
            if (strchr(name, '/')) {
                rc = df_error_set(&e, DF_EINPUT, "--sweep value '%s' cannot name a directory", o.sweep_values[i]);
                break;
            }
            if ((rc = params_set(&p, assign, &e)) || (rc = params_validate(&p, &e)) ||
                (rc = outdir_path(sub, sizeof sub, o.out_dir, name, &e)) || (rc = outdir_prepare(sub, 1, &e)))
                break;
            fprintf(stderr, "run: %s\n", name);
            rc = sim_run_fresh(&p, sub, stop, SIM_QUIET_NONE, &e);
            if (!rc) {
                fprintf(f, "%s\t%s\t%s\n", o.sweep_key, o.sweep_values[i], name);
                fflush(f);
            }
        }
        if (f) {
            int rc2 = outdir_close(f, "sweep.tsv", rc ? NULL : &e);
            if (!rc)
                rc = rc2;
        }
    }
    if (rc == DF_EINPUT && !existed)
        outdir_remove(o.out_dir);
    if (rc)
        return cli_report(&e);
    return 0;
}
