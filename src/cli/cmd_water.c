/* cmd_water.c — `dryfrac water [-c FILE] [-s KEY=VALUE]... -o DIR [--sweep KEY=V1,...] [--force]`:
 * the water field alone (Sec. II.B, eqnP): DIR/water_mass.tsv, DIR/water_profiles.tsv,
 * DIR/params.ini; with --sweep one complete run directory per value plus DIR/sweep.tsv.
 * Everything is validated before any directory is created; a failure afterwards
 * removes what was created. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "core/outdir.h"
#include "water/water.h"

/* Coupling steps: t_k = min(k dt, t_end), k = 1..n, so the last row is at t_end. */
static long water_n_steps(const df_params *p)
{
    return (long)ceil(p->time.t_end_h / p->time.dt_h - 1e-9);
}

static double water_step_time(const df_params *p, long k)
{
    double t = (double)k * p->time.dt_h;
    return t > p->time.t_end_h ? p->time.t_end_h : t;
}

/* One water run into an existing, empty directory. */
static int water_run_dir(const char *dir, const df_params *p, df_error *e)
{
    water_model *w = NULL;
    water_recorder *r = NULL;
    int rc = water_create(p, &w, e);
    if (!rc)
        rc = water_recorder_create(dir, p, &r, e);
    if (!rc)
        rc = water_recorder_step(r, w, e);
    long n = water_n_steps(p);
    for (long k = 1; k <= n && !rc; k++) {
        rc = water_advance(w, water_step_time(p, k), e);
        if (!rc)
            rc = water_recorder_step(r, w, e);
    }
    if (r) {
        int rc2 = water_recorder_close(r, rc ? NULL : e);
        if (!rc)
            rc = rc2;
    }
    if (!rc)
        rc = outdir_write_params(dir, p, e);
    if (!rc)
        printf("water: %s: %ld steps to %g h, mass_norm = %.6f, E/E_p = %.4f, evaporated = %.4f kg/m^2\n", dir, n,
               water_time_h(w), water_mass_norm(w), water_evap_ratio(w), water_evaporated(w));
    water_free(w);
    return rc;
}

/* Undo a failed run: remove DIR if we created it, else empty it again. */
static void water_undo(const char *dir, int existed)
{
    outdir_remove(dir);
    if (existed)
        mkdir(dir, 0777);
}

int cmd_water(int argc, char **argv)
{
    cli_opts o;
    df_error e;
    df_error_clear(&e);
    int rc = cli_parse(argc, argv, "water", CLI_CONFIG | CLI_OUT | CLI_SWEEP, &o, &e);
    if (rc == 1)
        return 0;
    if (rc)
        return cli_report(&e);

    /* every member's parameters, checked (including the solver setup) before anything is written */
    int n = o.n_sweep ? o.n_sweep : 1;
    df_params members[CLI_MAX_SWEEP];
    for (int i = 0; i < n; i++) {
        members[i] = o.params;
        if (o.n_sweep) {
            char assign[256];
            snprintf(assign, sizeof assign, "%s=%s", o.sweep_key, o.sweep_values[i]);
            if ((rc = params_set(&members[i], assign, &e)))
                return cli_report(&e);
        }
        water_model *probe = NULL;
        if ((rc = water_create(&members[i], &probe, &e)))
            return cli_report(&e);
        water_free(probe);
        if (o.n_sweep) {
            char name[256], path[4096];
            cli_sweep_dirname(&o, i, name, sizeof name);
            if (strchr(name, '/')) {
                df_error_set(&e, DF_EINPUT, "--sweep value '%s' cannot name a directory", o.sweep_values[i]);
                return cli_report(&e);
            }
            if ((rc = outdir_path(path, sizeof path, o.out_dir, name, &e)))
                return cli_report(&e);
        }
    }

    int existed = outdir_exists(o.out_dir);
    if ((rc = outdir_prepare(o.out_dir, o.force, &e)))
        return cli_report(&e);

    if (!o.n_sweep) {
        rc = water_run_dir(o.out_dir, &members[0], &e);
    } else {
        FILE *f = outdir_open(o.out_dir, "sweep.tsv", "w", &e);
        rc = f ? DF_OK : e.code;
        if (f)
            fprintf(f, "key\tvalue\tsubdir\n");
        for (int i = 0; i < n && !rc; i++) {
            char name[256], path[4096];
            cli_sweep_dirname(&o, i, name, sizeof name);
            if ((rc = outdir_path(path, sizeof path, o.out_dir, name, &e)))
                break;
            if (mkdir(path, 0777)) {
                rc = df_error_set(&e, DF_EIO, "cannot create '%s': %s", path, strerror(errno));
                break;
            }
            rc = water_run_dir(path, &members[i], &e);
            if (!rc)
                fprintf(f, "%s\t%s\t%s\n", o.sweep_key, o.sweep_values[i], name);
        }
        if (f) {
            int rc2 = outdir_close(f, "sweep.tsv", rc ? NULL : &e);
            if (!rc)
                rc = rc2;
        }
    }
    if (rc) {
        water_undo(o.out_dir, existed);
        return cli_report(&e);
    }
    return 0;
}
