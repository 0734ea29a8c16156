/* test_run.c — the coupled time loop (Sec. II.D) on a small lattice: initial
 * surface breaks (1 % of the Z = 0 springs, t = 0), after every step no spring
 * over F_c and equilibrium to tol_force, broken springs carry no force, the water
 * field identical with and without cracks, outputs consistent, determinism. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "check.h"
#include "core/outdir.h"
#include "sim/sim.h"

static void small(df_params *p, int n)
{
    params_default(p);
    p->lattice.N_x = p->lattice.N_y = p->lattice.N_z = n;
    p->time.dt_h = 1.0;
    p->time.t_end_h = 140.0;
    p->run.stats_every_h = 10.0;
    p->run.checkpoint_every_h = 0;
    p->run.n_vtk_times = 1;
    p->run.vtk_times_h[0] = 100.0;
    p->water.profile_every_h = 50.0;
}

static struct sim *start(const df_params *p, const char *dir)
{
    df_error e;
    if (outdir_prepare(dir, 1, &e)) {
        fprintf(stderr, "%s\n", e.msg);
        exit(1);
    }
    struct sim *s = NULL;
    if (sim_create(p, dir, &s, &e)) {
        fprintf(stderr, "sim_create: %s\n", e.msg);
        exit(1);
    }
    s->quiet = 1;
    return s;
}

static long count_lines(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    long n = 0;
    int c;
    while ((c = fgetc(f)) != EOF)
        n += c == '\n';
    fclose(f);
    return n;
}

static int same_file(const char *a, const char *b)
{
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    int same = fa && fb;
    while (same) {
        int ca = fgetc(fa), cb = fgetc(fb);
        if (ca != cb)
            same = 0;
        if (ca == EOF || cb == EOF)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

/* base/rel in one of a few rotating buffers (several may be live in one call). */
static const char *at(const char *base, const char *rel)
{
    static char buf[4][600];
    static int k;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", base, rel);
    return buf[k];
}

int main(void)
{
    /* a directory of its own: another test suite on the machine may run this test too */
    char base[] = "/tmp/dryfrac_test_run_XXXXXX";
    if (!mkdtemp(base))
        return 1;
    df_error e;
    df_params p, q;
    small(&p, 10);
    q = p;
    q.elastic.F_c = 1e9; /* no cracks beyond the initial ones */
    struct sim *a = start(&p, at(base, "a")), *b = start(&q, at(base, "b"));

    /* t = 0: round(1 % of the top-plane springs) broken, all in the top plane */
    int sx, sy, sz;
    lattice_dims(a->lat, &sx, &sy, &sz);
    long n_top = 2L * (sx - 1) * sy + 2L * (sx - 1) * (sy - 1);
    CHECK(a->n_initial == (long)floor(0.01 * n_top + 0.5), "initial breaks %ld of %ld", a->n_initial, n_top);
    CHECK((long)lattice_n_broken(a->lat) == a->n_initial, "broken %zu", lattice_n_broken(a->lat));
    for (size_t sid = 0; sid < lattice_n_slots(a->lat); sid++)
        if (lattice_is_broken(a->lat, sid)) {
            int X, Y, Z, d;
            lattice_spring_ends(a->lat, sid, &X, &Y, &Z, &d);
            CHECK(Z == 0 && LAT_DIR[d][2] == 0, "initial break %zu not in the top plane", sid);
        }

    long steps_with_breaks = 0;
    size_t nslots = lattice_n_slots(a->lat);
    uint8_t *was = calloc(nslots, 1);
    const size_t n3 = 3 * lattice_n_nodes(a->lat);
    double *xkeep = malloc(n3 * sizeof *xkeep), worst_eq = 0;
    while (a->step < a->n_steps) {
        long before = a->n_breaks;
        CHECK(sim_step(a, &e) == DF_OK, "step: %s", e.msg);
        CHECK(sim_step(b, &e) == DF_OK, "step: %s", e.msg);
        steps_with_breaks += a->n_breaks > before;
        /* water field identical bit for bit with and without cracks */
        CHECK(memcmp(water_theta_nodes(a->water), water_theta_nodes(b->water), (size_t)sz * sizeof(double)) == 0,
              "water differs at step %ld", a->step);
        /* no spring over F_c (tension), equilibrium to tol_force */
        double fmax = -1e300;
        for (size_t sid = 0; sid < nslots; sid++) {
            if (!lattice_slot_valid(a->lat, sid))
                continue;
            double f = lattice_spring_force(a->lat, sid);
            if (f > fmax)
                fmax = f;
            if (lattice_is_broken(a->lat, sid)) {
                CHECK(f == 0.0, "broken spring %zu carries %.3g", sid, f);
                was[sid] = 1;
            } else {
                CHECK(!was[sid], "spring %zu healed", sid);
            }
        }
        CHECK(fmax <= p.elastic.F_c, "step %ld: max tension %.6g F_c", a->step, fmax / p.elastic.F_c);
        /* the fast rule's invariant: at an equilibrium solved to tol_force no spring
         * exceeds F_c (1 + tol_decision); checked on a copy of the state */
        memcpy(xkeep, lattice_positions(a->lat), n3 * sizeof *xkeep);
        CHECK(frac_relax_global(a->frac, p.elastic.tol_force, NULL, &e) == DF_OK, "%s", e.msg);
        CHECK(lattice_max_residual(a->lat) <= p.elastic.tol_force, "step %ld: residual %.3g", a->step,
              lattice_max_residual(a->lat));
        double feq = -1e300;
        for (size_t sid = 0; sid < nslots; sid++)
            if (lattice_slot_valid(a->lat, sid) && lattice_spring_force(a->lat, sid) > feq)
                feq = lattice_spring_force(a->lat, sid);
        CHECK(feq <= p.elastic.F_c * (1 + p.elastic.tol_decision), "step %ld: at equilibrium max tension %.6g F_c",
              a->step, feq / p.elastic.F_c);
        if (feq / p.elastic.F_c - 1 > worst_eq)
            worst_eq = feq / p.elastic.F_c - 1;
        memcpy(lattice_positions(a->lat), xkeep, n3 * sizeof *xkeep);
        frac_refresh(a->frac);
    }
    printf("10^3 to %g h: %ld breaks (+%ld initial) in %ld steps with breaks; at equilibrium max f/F_c - 1 = %.3g "
           "(bound %g)\n",
           p.time.t_end_h, a->n_breaks, a->n_initial, steps_with_breaks, worst_eq, p.elastic.tol_decision);
    free(xkeep);
    CHECK(a->n_breaks > 20, "the run must crack (%ld breaks)", a->n_breaks);
    CHECK(b->n_breaks == 0, "F_c = 1e9 must not crack (%ld)", b->n_breaks);
    long nbroken = (long)lattice_n_broken(a->lat);
    CHECK(nbroken == a->n_breaks + a->n_initial, "broken %ld vs counted %ld", nbroken, a->n_breaks + a->n_initial);
    long lay = 0;
    for (int Z = 0; Z < a->n_layers; Z++)
        lay += a->layer_broken[Z];
    CHECK(lay == nbroken, "layer counts %ld vs %ld", lay, nbroken);
    CHECK(sim_finish(a, &e) == DF_OK, "%s", e.msg);
    CHECK(sim_finish(b, &e) == DF_OK, "%s", e.msg);
    sim_free(a);
    sim_free(b);
    free(was);
    /* outputs: one cracks.tsv row per broken spring (+ header); depth_stats rows */
    CHECK(count_lines(at(base, "a/cracks.tsv")) == nbroken + 1, "cracks.tsv rows");
    CHECK(count_lines(at(base, "a/depth_stats.tsv")) == 1 + 15L * (p.lattice.N_z + 1), "depth_stats rows %ld",
          count_lines(at(base, "a/depth_stats.tsv")));
    CHECK(count_lines(at(base, "a/front.tsv")) == 1 + 15, "front rows");
    CHECK(outdir_exists(at(base, "a/springs_100.tsv")) && outdir_exists(at(base, "a/nodes_100.tsv")) &&
              outdir_exists(at(base, "a/lattice_100.vtu")),
          "snapshot at 100 h");
    CHECK(same_file(at(base, "a/water_mass.tsv"), at(base, "b/water_mass.tsv")),
          "water_mass.tsv identical with and without cracks");

    /* determinism: the same run again; the same outputs, bit for bit */
    struct sim *c = start(&p, at(base, "c"));
    CHECK(sim_run(c, &e) == DF_OK, "%s", e.msg);
    CHECK(sim_finish(c, &e) == DF_OK, "%s", e.msg);
    sim_free(c);
    CHECK(same_file(at(base, "a/cracks.tsv"), at(base, "c/cracks.tsv")), "rerun: cracks.tsv differs");
    CHECK(same_file(at(base, "a/depth_stats.tsv"), at(base, "c/depth_stats.tsv")),
          "rerun: depth_stats.tsv differs");
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", base);
    if (system(cmd))
        return 1;
    CHECK_DONE("test_run");
}
