/* test_ckpt_ensemble.c — the ensemble layer without the physics: --seeds parsing,
 * member parameters and directories, the specification round trip and comparison,
 * the layer rule, the power-law fit (exact and noisy data), the averages with
 * standard errors of ensemble_depth/mass.tsv on hand-made member files, and the
 * scheduler (serial and --jobs 2 forked) with a fake member runner: every member
 * runs once, finished members are kept, unfinished ones are resumed. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "core/outdir.h"
#include "sim/checkpoint.h"
#include "sim/ensemble.h"

/* Fake member: records (resume flag) in DIR/calls.txt, writes DIR/params.ini as a real
 * run does (the runner checks a finished member's parameters) and a checkpoint with
 * finished = 1 unless ctx asks to leave seed 2 unfinished. */
typedef struct fake_ctx {
    int leave_seed2_unfinished;
} fake_ctx;

static int fake_run(void *ctx, const df_params *p, const char *dir, int resume, df_error *e)
{
    fake_ctx *c = ctx;
    char path[4096];
    snprintf(path, sizeof path, "%s/calls.txt", dir);
    FILE *f = fopen(path, "a");
    if (!f)
        return df_error_set(e, DF_EIO, "fake: %s", path);
    fprintf(f, "%s seed=%llu d_g=%.3f\n", resume ? "resume" : "new", (unsigned long long)p->run.seed, p->water.d_g);
    fclose(f);
    snprintf(path, sizeof path, "%s/params.ini", dir);
    if (!(f = fopen(path, "w")) || params_write(p, f) || fclose(f))
        return df_error_set(e, DF_EIO, "fake: %s", path);
    ckpt_data d;
    ckpt_data_init(&d);
    d.params_ini = strdup("x");
    d.finished = !(c->leave_seed2_unfinished && p->run.seed == 2);
    int rc = ckpt_file_write(dir, &d, e);
    ckpt_data_free(&d);
    if (!rc && !d.finished)
        return DF_OK;
    return rc;
}

static int count_lines(const char *path, const char *prefix)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    char line[256];
    int n = 0;
    while (fgets(line, sizeof line, f))
        n += !strncmp(line, prefix, strlen(prefix));
    fclose(f);
    return n;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
}

int main(void)
{
    df_error e;
    df_error_clear(&e);
    ens_spec *sp = calloc(1, sizeof *sp);

    /* seeds */
    CHECK(ens_parse_seeds("1-7", sp, &e) == DF_OK && sp->n_seeds == 7 && sp->seeds[6] == 7, "1-7");
    CHECK(ens_parse_seeds("3,1,10-12", sp, &e) == DF_OK && sp->n_seeds == 5 && sp->seeds[1] == 1 && sp->seeds[4] == 12,
          "mix");
    CHECK(ens_parse_seeds("18446744073709551615", sp, &e) == DF_OK && sp->seeds[0] == UINT64_MAX, "u64 max");
    const char *bad[] = {"", "3-1", "1,,2", "1,", "a", "1-", "-3", "1,1", "18446744073709551616", "2-x"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        CHECK(ens_parse_seeds(bad[i], sp, &e) == DF_EINPUT, "--seeds '%s' accepted", bad[i]);

    /* members: sweep-major order, parameters, directories */
    memset(sp, 0, sizeof *sp);
    params_default(&sp->base);
    snprintf(sp->sweep_key, sizeof sp->sweep_key, "water.d_g");
    sp->n_sweep = 2;
    snprintf(sp->sweep_values[0], 64, "0.100");
    snprintf(sp->sweep_values[1], 64, "0.030");
    ens_parse_seeds("1-3", sp, &e);
    CHECK(ens_n_members(sp) == 6, "6 members");
    df_params p;
    char sub[256];
    CHECK(ens_member(sp, 4, &p, sub, sizeof sub, &e) == DF_OK, "%s", e.msg);
    CHECK(!strcmp(sub, "water.d_g=0.030/seed=2") && p.run.seed == 2 && p.water.d_g == 0.030, "member 4: %s", sub);
    CHECK(ens_member(sp, 6, &p, sub, sizeof sub, &e) == DF_EINPUT, "member 6 accepted");

    /* layer rule = the time loop's (min(Z, Z+dZ)) */
    CHECK(ens_spring_layer(5, 0) == 5 && ens_spring_layer(5, 1) == 5 && ens_spring_layer(5, -1) == 4, "layer rule");

    /* power-law fit: exact data gives the exponent and prefactor, noise a standard error */
    double z[8], y[8], A, b, se;
    for (int i = 0; i < 8; i++) {
        z[i] = 0.05 * (i + 1);
        y[i] = 3.0 * pow(z[i], -1.5);
    }
    CHECK(ens_fit_power(z, y, 8, &A, &b, &se) == DF_OK, "fit");
    CHECK_CLOSE(b, -1.5, 1e-12, 0);
    CHECK_CLOSE(A, 3.0, 1e-12, 0);
    CHECK(se < 1e-10, "exact data: se %g", se);
    /* residuals +-d alternating in log y: se = sqrt(sum r^2/(n-2)/Sxx) computed independently */
    double d = 0.1, sxx = 0, mx = 0;
    for (int i = 0; i < 8; i++)
        mx += log(z[i]) / 8;
    for (int i = 0; i < 8; i++) {
        y[i] = 3.0 * pow(z[i], -1.5) * exp(i % 2 ? d : -d);
        sxx += (log(z[i]) - mx) * (log(z[i]) - mx);
    }
    CHECK(ens_fit_power(z, y, 8, &A, &b, &se) == DF_OK, "fit noisy");
    CHECK(fabs(b + 1.5) < 0.2 && se > 0.01, "noisy fit b=%g se=%g", b, se);
    {
        /* independent: OLS of ly on lx */
        double lx[8], ly[8], my = 0, sxy = 0;
        for (int i = 0; i < 8; i++) {
            lx[i] = log(z[i]);
            ly[i] = log(y[i]);
            my += ly[i] / 8;
        }
        for (int i = 0; i < 8; i++)
            sxy += (lx[i] - mx) * (ly[i] - my);
        double bb = sxy / sxx, ss = 0;
        for (int i = 0; i < 8; i++) {
            double r = ly[i] - my - bb * (lx[i] - mx);
            ss += r * r;
        }
        CHECK_CLOSE(b, bb, 1e-12, 0);
        CHECK_CLOSE(se, sqrt(ss / 6 / sxx), 1e-12, 0);
    }
    CHECK(ens_fit_power(z, y, 2, &A, &b, &se) != DF_OK, "2 points fitted");

    /* specification round trip and comparison */
    char dir[] = "/tmp/dryfrac_test_ens_XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    CHECK(ens_write_spec(dir, sp, &e) == DF_OK, "%s", e.msg);
    CHECK(ens_is_ensemble_dir(dir), "not recognised");
    ens_spec *rd = calloc(1, sizeof *rd);
    CHECK(ens_read_spec(dir, rd, &e) == DF_OK, "%s", e.msg);
    CHECK(ens_spec_compare(sp, rd, &e) == DF_OK, "round trip differs: %s", e.msg);
    rd->base.run.threads = 2;
    CHECK(ens_spec_compare(sp, rd, &e) == DF_OK, "threads should not matter: %s", e.msg);
    rd->base.water.E_p = 0.02;
    CHECK(ens_spec_compare(sp, rd, &e) == DF_EINPUT && strstr(e.msg, "E_p"), "E_p difference: %s", e.msg);
    ens_read_spec(dir, rd, &e);
    rd->seeds[2] = 9;
    CHECK(ens_spec_compare(sp, rd, &e) == DF_EINPUT, "seed difference not seen");
    ens_read_spec(dir, rd, &e);
    snprintf(rd->sweep_values[1], 64, "0.030000");
    CHECK(ens_spec_compare(sp, rd, &e) == DF_EINPUT, "sweep value difference not seen");

    /* scheduler with the fake runner: serial, then --jobs 2 after deleting two members */
    fake_ctx fc = {1};
    int rc = ens_execute(dir, sp, 1, 0, 1, fake_run, &fc, NULL, &e);
    CHECK(rc == DF_OK, "serial execute: %s", e.msg);
    char path[4096];
    int total_new = 0, total_resume = 0;
    for (int i = 0; i < 6; i++) {
        ens_member(sp, i, &p, sub, sizeof sub, &e);
        snprintf(path, sizeof path, "%s/%s/calls.txt", dir, sub);
        total_new += count_lines(path, "new");
        snprintf(path, sizeof path, "%s/%s", dir, sub);
        ens_state st = ens_member_state(path);
        CHECK(st == (p.run.seed == 2 ? ENS_RESUME : ENS_DONE), "member %s state %d", sub, st);
    }
    CHECK(total_new == 6, "%d fresh runs, expected 6", total_new);
    fc.leave_seed2_unfinished = 0;
    /* remove member 0 entirely: --jobs 2 must run it new, resume the two seed-2 members, keep the rest */
    ens_member(sp, 0, &p, sub, sizeof sub, &e);
    snprintf(path, sizeof path, "%s/%s", dir, sub);
    outdir_remove(path);
    rc = ens_execute(dir, sp, 2, 0, 1, fake_run, &fc, NULL, &e);
    CHECK(rc == DF_OK, "--jobs 2 execute: %s", e.msg);
    total_new = total_resume = 0;
    for (int i = 0; i < 6; i++) {
        ens_member(sp, i, &p, sub, sizeof sub, &e);
        snprintf(path, sizeof path, "%s/%s/calls.txt", dir, sub);
        int nn = count_lines(path, "new"), nr = count_lines(path, "resume");
        total_new += nn;
        total_resume += nr;
        CHECK(nn == 1 && nr == (p.run.seed == 2), "member %s: %d new, %d resumed", sub, nn, nr);
        snprintf(path, sizeof path, "%s/%s", dir, sub);
        CHECK(ens_member_state(path) == ENS_DONE, "member %s not done", sub);
    }
    CHECK(total_new == 6 && total_resume == 2, "new %d resume %d", total_new, total_resume);

    /* averages on hand-made member files (N_z = 2, t_end = 10 h, dt = 5 h) */
    ens_spec *ag = calloc(1, sizeof *ag);
    params_default(&ag->base);
    /* through params_set, so that L_x and L_y follow N a0 as in a user's config */
    CHECK(params_set(&ag->base, "lattice.N_z=2", &e) == DF_OK && params_set(&ag->base, "lattice.L_z=1.0", &e) == DF_OK,
          "lattice: %s", e.msg);
    ag->base.time.t_end_h = 10.0;
    ag->base.time.dt_h = 5.0;
    ag->n_sweep = 1;
    ens_parse_seeds("1-2", ag, &e);
    char adir[600];
    snprintf(adir, sizeof adir, "%s/agg", dir);
    const char *cracks[2] = {
        /* seed 1: layer 0 at t=0, layer 0 at t=5, layer 1 (dZ=-1 from Z=2) at t=10 */
        "t_h\tstep\tX\tY\tZ\tdX\tdY\tdZ\tforce_over_Fc\n0\t0\t1\t1\t0\t1\t0\t0\t0\n5\t1\t2\t1\t0\t1\t0\t0\t1.1\n"
        "10\t2\t1\t1\t2\t0\t1\t-1\t1.2\n",
        /* seed 2: layer 0 at t=0, layer 1 (dZ=+1 from Z=1) at t=5 */
        "t_h\tstep\tX\tY\tZ\tdX\tdY\tdZ\tforce_over_Fc\n0\t0\t3\t1\t0\t1\t0\t0\t0\n5\t1\t1\t1\t1\t0\t0\t1\t1.3\n"};
    const char *mass[2] = {"t_h\tmass_norm\n0\t1\n5\t0.8\n10\t0.6\n", "t_h\tmass_norm\n0\t1\n5\t0.8\n10\t0.7\n"};
    for (int s = 0; s < 2; s++) {
        ens_member(ag, s, &p, sub, sizeof sub, &e);
        snprintf(path, sizeof path, "%s/%s", adir, sub);
        outdir_prepare(path, 1, &e);
        snprintf(path, sizeof path, "%s/%s/cracks.tsv", adir, sub);
        write_file(path, cracks[s]);
        snprintf(path, sizeof path, "%s/%s/water_mass.tsv", adir, sub);
        write_file(path, mass[s]);
    }
    CHECK(ens_aggregate(adir, ag, &e) == DF_OK, "aggregate: %s", e.msg);
    snprintf(path, sizeof path, "%s/ensemble_depth.tsv", adir);
    FILE *f = fopen(path, "r");
    char line[512];
    int found = 0;
    /* expected: t=5: layer0 (2+1)/2=1.5? seed1 has 2 in layer 0 up to t=5, seed2 1 -> 1.5, sem 0.5;
     * layer1: seed1 0, seed2 1 -> 0.5, sem 0.5. t=10: layer1: seed1 1, seed2 1 -> 1, sem 0 */
    while (f && fgets(line, sizeof line, f)) {
        char v[16];
        double t, zc, mean, sem;
        int Z, n;
        if (sscanf(line, "%15s %lf %d %lf %d %lf %lf", v, &t, &Z, &zc, &n, &mean, &sem) != 7)
            continue;
        if (t == 5 && Z == 0) {
            CHECK_CLOSE(mean, 1.5, 1e-12, 0);
            CHECK_CLOSE(sem, 0.5, 1e-9, 0);
            found++;
        }
        if (t == 5 && Z == 1) {
            CHECK_CLOSE(mean, 0.5, 1e-12, 0);
            CHECK_CLOSE(sem, 0.5, 1e-9, 0);
            CHECK_CLOSE(zc, 0.5, 1e-12, 0);
            found++;
        }
        if (t == 10 && Z == 1) {
            CHECK_CLOSE(mean, 1.0, 1e-12, 0);
            CHECK_CLOSE(sem, 0.0, 0, 1e-15);
            found++;
        }
    }
    if (f)
        fclose(f);
    CHECK(found == 3, "ensemble_depth.tsv rows found: %d", found);
    snprintf(path, sizeof path, "%s/ensemble_mass.tsv", adir);
    f = fopen(path, "r");
    found = 0;
    while (f && fgets(line, sizeof line, f)) {
        char v[16];
        double t, mean, sem;
        int n;
        if (sscanf(line, "%15s %lf %d %lf %lf", v, &t, &n, &mean, &sem) == 5 && t == 10) {
            CHECK_CLOSE(mean, 0.65, 1e-12, 0);
            CHECK_CLOSE(sem, 0.05, 1e-5, 0); /* sd = 0.0707, / sqrt 2 */
            found++;
        }
    }
    if (f)
        fclose(f);
    CHECK(found == 1, "mass row at t = 10 not found");

    free(sp);
    free(rd);
    free(ag);
    outdir_remove(dir);
    CHECK_DONE("test_ckpt_ensemble");
}
