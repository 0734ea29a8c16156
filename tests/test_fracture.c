/* test_fracture.c — the breaking rule and cascade (Sec. II.D steps 3-5): priority
 * structure = brute-force argmax (ties lowest id), caches = fresh forces after a
 * cascade, invariants (no spring over F_c, broken springs carry no force, energy
 * drops at each break), certified decisions = exact decisions, fast decisions
 * right to their stated bound (verified against exact solves) with the invariant
 * "at a tol_force equilibrium no spring exceeds F_c (1 + tol_decision)", tension
 * vs magnitude. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "core/rng.h"
#include "fracture/fracture.h"

static lattice *make(int n, df_params *p)
{
    params_default(p);
    p->lattice.N_x = p->lattice.N_y = p->lattice.N_z = n;
    return fixture_lattice_p(p);
}

/* top dry, bottom wet: the top shrinks and cracks (front at Z = centre) */
static void front_theta(lattice *L, double centre, double top)
{
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    double th[256];
    for (int Z = 0; Z < sz; Z++)
        th[Z] = top + (0.5 - top) / (1 + exp(-(Z - centre) / 1.0));
    lattice_set_theta(L, th, 0.5, 0.2);
}

static void random_top_breaks(lattice *L, int n, uint64_t seed)
{
    rng_state r;
    rng_seed(&r, seed);
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    for (int i = 0; i < n; i++) {
        size_t sid = lattice_spring_id(L, (int)rng_below(&r, (uint64_t)sx - 1), (int)rng_below(&r, (uint64_t)sy - 1), 0,
                                       (int)rng_below(&r, 2));
        lattice_break(L, sid);
    }
}

/* brute force: most loaded spring by metric, ties lowest id */
static size_t brute_top(const lattice *L, int magnitude, double *m)
{
    size_t best = SIZE_MAX;
    double bm = -INFINITY;
    for (size_t sid = 0; sid < lattice_n_slots(L); sid++) {
        if (!lattice_slot_valid(L, sid))
            continue;
        double f = lattice_spring_force(L, sid);
        double v = magnitude ? fabs(f) : f;
        if (v > bm) {
            bm = v;
            best = sid;
        }
    }
    *m = bm;
    return best;
}

typedef struct rec {
    size_t sid[4096];
    double force[4096];
    int n;
} rec;

static int record(void *ctx, size_t sid, double force, df_error *e)
{
    (void)e;
    rec *r = ctx;
    if (r->n < 4096) {
        r->sid[r->n] = sid;
        r->force[r->n] = force;
    }
    r->n++;
    return DF_OK;
}

static double cache_deviation(const frac_state *f, const lattice *L)
{
    double dev = 0;
    for (size_t sid = 0; sid < lattice_n_slots(L); sid++) {
        double fr = lattice_slot_valid(L, sid) ? lattice_spring_force(L, sid) : 0.0;
        dev = fmax(dev, fabs(fr - frac_force(f, sid)));
    }
    return dev;
}

/* max over nodes of |cached dE/dx - a fresh evaluation|, relative to the largest
 * spring force (the cache sums the cached forces in another order: round-off) */
static double grad_cache_deviation(const frac_state *f, const lattice *L)
{
    size_t nn = lattice_n_nodes(L);
    double *g = malloc(lattice_n_dof(L) * sizeof *g);
    if (!g)
        return INFINITY;
    lattice_energy_grad(L, lattice_positions_const(L), g);
    double dev = 0, fmax_ = 0;
    for (size_t sid = 0; sid < lattice_n_slots(L); sid++)
        fmax_ = fmax(fmax_, fabs(frac_force(f, sid)));
    for (size_t a = 0; a < nn; a++)
        for (int c = 0; c < 3; c++)
            dev = fmax(dev, fabs(frac_gradient(f, a)[c] - g[3 * a + c]));
    free(g);
    return fmax_ > 0 ? dev / fmax_ : dev;
}

/* One cascade from the front profile; checks the invariants; returns #breaks. */
static int cascade_case_w(int n, relax_mode mode, break_mode bm, int verify, rec *r, double top, uint8_t *flags_out,
                          double wmax, long *grows)
{
    df_params p;
    df_error e;
    lattice *L = make(n, &p);
    relax_solver *s;
    CHECK(relax_create(L, &s, &e) == DF_OK, "%s", e.msg);
    random_top_breaks(L, 3, 7);
    front_theta(L, 0.3 * n, top);
    frac_options o;
    p.elastic.relax = mode;
    p.fracture.mode = bm;
    frac_options_from_params(&o, &p);
    o.verify = verify;
    o.check_energy = 1;
    if (wmax > 0)
        o.window_max_frac = wmax;
    frac_state *f;
    CHECK(frac_create(L, s, &o, &f, &e) == DF_OK, "%s", e.msg);
    CHECK(frac_relax_global(f, o.tol_force, NULL, &e) == DF_OK, "%s", e.msg);
    /* priority structure = brute force, both modes of the metric */
    double mb, mc;
    size_t sb = brute_top(L, bm == BREAK_MAGNITUDE, &mb), sc = frac_top(f, &mc);
    CHECK(sb == sc && mb == mc, "top spring: cache %zu (%.9g) vs brute %zu (%.9g)", sc, mc, sb, mb);
    long nb = 0;
    memset(r, 0, sizeof *r);
    CHECK(frac_cascade(f, record, r, &nb, &e) == DF_OK, "cascade: %s", e.msg);
    const frac_stats *st = frac_get_stats(f);
    CHECK(nb == r->n && nb == st->breaks, "break counts %ld %d %ld", nb, r->n, st->breaks);
    /* after the cascade: no spring exceeds F_c (by the forces the decision read),
     * equilibrium to tol_force (certified, exact) */
    sb = brute_top(L, bm == BREAK_MAGNITUDE, &mb);
    CHECK(mb <= p.elastic.F_c, "after the cascade spring %zu carries %.6g F_c", sb, mb / p.elastic.F_c);
    if (mode != RELAX_FAST)
        CHECK(lattice_max_residual(L) <= p.elastic.tol_force, "residual %.3g", lattice_max_residual(L));
    /* caches equal a fresh evaluation */
    CHECK(cache_deviation(f, L) == 0.0, "cached forces deviate by %.3g", cache_deviation(f, L));
    CHECK(grad_cache_deviation(f, L) < 1e-12, "cached node gradients deviate by %.3g of the largest force",
          grad_cache_deviation(f, L));
    sc = frac_top(f, &mc);
    CHECK(sb == sc && mb == mc, "top after cascade: cache %zu vs brute %zu", sc, sb);
    /* every recorded break: over F_c by the mode's metric, now broken, carries no force */
    for (int i = 0; i < r->n && i < 4096; i++) {
        double v = bm == BREAK_MAGNITUDE ? fabs(r->force[i]) : r->force[i];
        CHECK(v > p.elastic.F_c, "break %d: metric %.6g F_c", i, v / p.elastic.F_c);
        CHECK(lattice_is_broken(L, r->sid[i]), "break %d not broken", i);
        CHECK(lattice_spring_force(L, r->sid[i]) == 0.0, "broken spring %zu carries force", r->sid[i]);
        for (int j = 0; j < i; j++)
            CHECK(r->sid[j] != r->sid[i], "spring %zu broken twice", r->sid[i]);
    }
    /* energy after each break + re-equilibration below the energy before */
    CHECK(st->energy_checks == nb && st->energy_violations == 0, "energy checks %ld violations %ld", st->energy_checks,
          st->energy_violations);
    if (verify && mode == RELAX_FAST) {
        CHECK(st->verify_checks >= nb, "verify checks %ld of %ld", st->verify_checks, nb);
        CHECK(st->verify_tol_viol == 0, "fast decisions wrong beyond tol_decision: %ld of %ld", st->verify_tol_viol,
              st->verify_checks);
        CHECK(st->verify_max_ratio_comp < 1.0, "error estimate exceeded: max |f_exact - f| / estimate = %.3g",
              st->verify_max_ratio_comp);
        printf("  verify (fast): %ld decisions, %ld wrong beyond the bound, max |df|/estimate %.3g (within 3 eps of "
               "the threshold), %.3g (within 0.3 F_c), max |df| there %.3g F_c\n",
               st->verify_checks, st->verify_tol_viol, st->verify_max_ratio_comp, st->verify_max_ratio,
               st->verify_max_err / p.elastic.F_c);
    } else if (verify) {
        CHECK(st->verify_checks == nb, "verify checks %ld of %ld", st->verify_checks, nb);
        CHECK(st->verify_mismatch == 0, "fast decision differs from exact in %ld of %ld", st->verify_mismatch,
              st->verify_checks);
        printf("  verify: %ld decisions, %ld mismatches, max |df|/R = %.3g\n", st->verify_checks, st->verify_mismatch,
               st->verify_max_amp);
    }
    if (mode == RELAX_FAST) {
        /* the invariant: at an equilibrium solved to tol_force no spring exceeds
         * F_c (1 + tol_decision) */
        CHECK(frac_relax_global(f, o.tol_force, NULL, &e) == DF_OK, "%s", e.msg);
        sb = brute_top(L, bm == BREAK_MAGNITUDE, &mb);
        CHECK(mb <= p.elastic.F_c * (1 + p.elastic.tol_decision), "at equilibrium spring %zu carries %.6g F_c", sb,
              mb / p.elastic.F_c);
    }
    printf("n=%d relax=%s mode=%s: %ld breaks, %ld box solves, %ld global, %ld grows, %ld tile fixes\n", n,
           mode == RELAX_EXACT ? "exact" : mode == RELAX_FAST ? "fast" : "certified",
           bm == BREAK_MAGNITUDE ? "magnitude" : "tension", nb, st->relax_box, st->relax_global, st->window_grows,
           st->tile_fixes);
    if (flags_out)
        memcpy(flags_out, lattice_broken_flags(L), lattice_n_slots(L));
    if (grows)
        *grows = st->window_grows;
    frac_free(f);
    relax_free(s);
    lattice_free(L);
    return (int)nb;
}

static int cascade_case(int n, relax_mode mode, break_mode bm, int verify, rec *r, double top, uint8_t *flags_out)
{
    return cascade_case_w(n, mode, bm, verify, r, top, flags_out, 0, NULL);
}

int main(void)
{
    static rec r1, r2;
    const int n = 10;
    size_t ns = (size_t)LAT_NDIR * (n + 1) * (n + 1) * (n + 1);
    uint8_t *fa = malloc(ns), *fb = malloc(ns);
    /* exact reference path and certified path with every decision verified */
    int nb_exact = cascade_case(n, RELAX_EXACT, BREAK_TENSION, 0, &r1, 0.3, fa);
    int nb_fast = cascade_case(n, RELAX_CERTIFIED, BREAK_TENSION, 1, &r2, 0.3, fb);
    CHECK(nb_exact > 5, "the front profile must crack (%d breaks)", nb_exact);
    long same = 0, diff = 0;
    for (size_t i = 0; i < ns; i++) {
        same += fa[i] && fb[i];
        diff += fa[i] != fb[i];
    }
    printf("exact %d breaks, certified %d breaks: %ld common, %ld differ\n", nb_exact, nb_fast, same, diff);
    CHECK(diff == 0, "certified and exact broke different springs (%ld differ)", diff);
    /* windows allowed to grow to the whole lattice: the growth branch, verified */
    long grows = 0;
    cascade_case_w(n, RELAX_CERTIFIED, BREAK_TENSION, 1, &r2, 0.3, fb, 1.0, &grows);
    diff = 0;
    for (size_t i = 0; i < ns; i++)
        diff += fa[i] != fb[i];
    CHECK(grows > 0, "window growth not exercised");
    CHECK(diff == 0, "certified path with growing windows broke different springs (%ld differ)", diff);
    /* fast path: every decision checked against an exact solve, the invariant after it */
    nb_fast = cascade_case(n, RELAX_FAST, BREAK_TENSION, 1, &r2, 0.3, fb);
    same = diff = 0;
    for (size_t i = 0; i < ns; i++) {
        same += fa[i] && fb[i];
        diff += fa[i] != fb[i];
    }
    printf("exact %d breaks, fast %d breaks: %ld common, %ld differ\n", nb_exact, nb_fast, same, diff);
    CHECK(abs(nb_fast - nb_exact) <= nb_exact / 10, "fast %d vs exact %d breaks", nb_fast, nb_exact);
    /* magnitude mode: every break has |force| > F_c; with a wet (swollen) top
     * band under compression, magnitude breaks compressed springs, tension none of them */
    cascade_case(n, RELAX_FAST, BREAK_MAGNITUDE, 0, &r1, 0.3, NULL);
    int nt = cascade_case(6, RELAX_FAST, BREAK_TENSION, 0, &r1, 0.9, NULL);
    int nm = cascade_case(6, RELAX_FAST, BREAK_MAGNITUDE, 0, &r2, 0.9, NULL);
    int ncomp = 0;
    for (int i = 0; i < r2.n && i < 4096; i++)
        ncomp += r2.force[i] < 0;
    printf("swollen top: tension %d breaks, magnitude %d breaks (%d compressive)\n", nt, nm, ncomp);
    CHECK(ncomp > 0, "magnitude mode must break compressed springs when they exceed F_c");
    for (int i = 0; i < r1.n && i < 4096; i++)
        CHECK(r1.force[i] > 0, "tension mode broke a compressed spring");
    free(fa);
    free(fb);
    CHECK_DONE("test_fracture");
}
