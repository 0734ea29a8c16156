/* test_mg.c — the reference multigrid's template build equals the spring-by-spring
 * build bit for bit (sizes odd and even, thin axes, broken springs before and
 * after the build); the multigrid preconditioner's geometry mode (mg_rebuild_current):
 * its fine level is the Gauss-Newton Hessian at the rebuild positions, breaks and
 * restores are followed incrementally as a fresh rebuild would be, the V-cycle is
 * the same for any thread count, and the equilibrium does not depend on which
 * preconditioner found it; every coarse level's stored stencil applied to a vector
 * equals its Galerkin definition P^T A_{l-1} P (both modes, cracked). */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "lattice/lattice.h"
#include "solve/mg.h"
#include "solve/relax.h"

/* deterministic pseudo-random vector in [-1, 1] */
static void fill(double *v, size_t n, unsigned seed)
{
    unsigned long long x = 0x9E3779B97F4A7C15ull * (seed + 1);
    for (size_t i = 0; i < n; i++) {
        x ^= x << 13, x ^= x >> 7, x ^= x << 17;
        v[i] = (double)(x >> 11) / 4503599627370496.0 - 1.0;
    }
}

static double max_abs(const double *v, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(v[i]));
    return m;
}

static double max_diff(const double *a, const double *b, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, fabs(a[i] - b[i]));
    return m;
}

/* 6. y = A_l x by the stored stencils against P^T A_{l-1} P x by the transfer
 *    operators, every coarse level; they agree to single-precision rounding (the
 *    stencils are stored in float), and a wrong stencil entry or a wrong fold of the
 *    vectorised interior row would differ by O(1) */
static void galerkin_check(mg_hier *h, const lattice *L, const char *label)
{
    const size_t n3 = 3 * lattice_n_nodes(L);
    float *x = malloc(n3 * sizeof(float)), *ya = malloc(n3 * sizeof(float)), *yb = malloc(n3 * sizeof(float));
    double *t = malloc(n3 * sizeof(double));
    fill(t, n3, 11);
    for (size_t i = 0; i < n3; i++)
        x[i] = (float)t[i];
    for (int l = 1; l < mg_levels(h); l++) {
        memset(ya, 0, n3 * sizeof(float));
        memset(yb, 0, n3 * sizeof(float));
        CHECK(mg_level_apply(h, L, l, 0, x, ya) == 0 && mg_level_apply(h, L, l, 1, x, yb) == 0, "level %d", l);
        double m = 0, d = 0;
        for (size_t i = 0; i < n3; i++) {
            m = fmax(m, fabs(yb[i]));
            d = fmax(d, fabs((double)ya[i] - yb[i]));
        }
        CHECK(m > 0 && d <= 1e-5 * m, "%s, level %d: A_l x vs P^T A_{l-1} P x, max diff %.3g of %.3g", label, l, d, m);
        if (l == 1)
            printf("%s: level 1 stencil vs Galerkin product %.3g (relative max)\n", label, d / m);
    }
    CHECK(mg_level_apply(h, L, 0, 0, x, ya) == -1 && mg_level_apply(h, L, mg_levels(h), 0, x, ya) == -1,
          "levels outside 1..nlev-1 are refused");
    free(x), free(ya), free(yb), free(t);
}

/* a deformed, cracked state: sigmoid theta relaxed with a slit of broken springs */
static lattice *cracked_state(relax_solver **sp)
{
    lattice *L = fixture_lattice(9, 8, 10);
    df_error e;
    relax_solver *s;
    CHECK(relax_create(L, &s, &e) == DF_OK, "%s", e.msg);
    for (int Y = 0; Y <= 8; Y++)
        for (int Z = 0; Z <= 3; Z++) /* a vertical slit between X = 4 and X = 5 */
            for (int d = 0; d < LAT_NDIR; d++)
                if (LAT_DIR[d][0] == 1) {
                    size_t sid = lattice_spring_id(L, 4, Y, Z, d);
                    if (lattice_slot_valid(L, sid))
                        lattice_break(L, sid);
                }
    fixture_sigmoid_theta(L, 3.0);
    relax_options o = {RELAX_METHOD_FAST, STOP_FORCE, 1e-10, 1e-4, 100000, 0, NULL};
    relax_stats st;
    CHECK(relax_solve(s, &o, &st, &e) == DF_OK, "%s", e.msg);
    *sp = s;
    return L;
}

/* 5. reference mode: the template build of the first hierarchy (one row per
 *    position class, broken springs removed incrementally) against the
 *    spring-by-spring build, V-cycle outputs compared bit for bit */
static void template_vs_full(void)
{
    static const int dims[][3] = {{2, 2, 2}, {3, 3, 3}, {4, 5, 6}, {9, 8, 10}, {7, 12, 3}, {16, 16, 21}, {13, 14, 15}};
    df_error e;
    for (size_t k = 0; k < sizeof dims / sizeof dims[0]; k++) {
        lattice *L = fixture_lattice(dims[k][0], dims[k][1], dims[k][2]);
        const size_t n3 = 3 * lattice_n_nodes(L), ns = lattice_n_slots(L);
        double *r = malloc(n3 * sizeof(double)), *za = malloc(n3 * sizeof(double)), *zb = malloc(n3 * sizeof(double));
        fill(r, n3, 7 + (unsigned)k);
        /* a few broken springs before the first build (like a run's initial 1 %) */
        const size_t step0 = 9 * 128 + 13 * k; /* ~n/128 of them: the template path is taken */
        for (size_t sid = 5 * k + 3; sid < ns; sid += step0)
            if (lattice_slot_valid(L, sid))
                lattice_break(L, sid);
        int mismatch = 0;
        for (int pass = 0; pass < 3; pass++) {
            mg_hier *a = NULL, *b = NULL;
            if (mg_create(L, &a, &e) != DF_OK || mg_create(L, &b, &e) != DF_OK) {
                CHECK(0, "mg_create: %s", e.msg);
                mg_free(a);
                break;
            }
            mg_set_template(b, 0);
            CHECK(mg_update(a, L, &e) == DF_OK && mg_update(b, L, &e) == DF_OK, "%s", e.msg);
            mg_apply(a, L, r, za);
            mg_apply(b, L, r, zb);
            mismatch |= memcmp(za, zb, n3 * sizeof(double)) != 0;
            CHECK(max_abs(za, n3) > 0, "non-zero V-cycle output (%dx%dx%d)", dims[k][0], dims[k][1], dims[k][2]);
            /* breaks after the build, followed incrementally by both */
            for (size_t sid = 11 * k + 1 + (size_t)pass; sid < ns; sid += ns / 8 + 1)
                if (lattice_slot_valid(L, sid) && !lattice_is_broken(L, sid))
                    lattice_break(L, sid);
            CHECK(mg_update(a, L, &e) == DF_OK && mg_update(b, L, &e) == DF_OK, "%s", e.msg);
            mg_apply(a, L, r, za);
            mg_apply(b, L, r, zb);
            mismatch |= memcmp(za, zb, n3 * sizeof(double)) != 0;
            mg_free(a);
            mg_free(b);
        }
        CHECK(!mismatch, "template build = spring-by-spring build (%dx%dx%d, %zu broken)", dims[k][0], dims[k][1],
              dims[k][2], lattice_n_broken(L));
        free(r), free(za), free(zb);
        lattice_free(L);
    }
    printf("template build = spring-by-spring build on %zu lattice shapes, bit for bit\n", sizeof dims / sizeof dims[0]);
}

int main(void)
{
    df_error e;
    relax_solver *s;
    lattice *L = cracked_state(&s);
    const size_t n3 = 3 * lattice_n_nodes(L);
    double *u = malloc(n3 * sizeof(double)), *y = malloc(n3 * sizeof(double)), *h = malloc(n3 * sizeof(double));
    double *z1 = malloc(n3 * sizeof(double)), *z2 = malloc(n3 * sizeof(double));
    fill(u, n3, 1);

    /* 1. fine level of the geometry mode = the Gauss-Newton Hessian at the rebuild
     *    positions (single precision); the reference mode is K0, which differs here */
    mg_hier *g;
    CHECK(mg_create(L, &g, &e) == DF_OK, "%s", e.msg);
    CHECK(mg_update(g, L, &e) == DF_OK, "%s", e.msg);
    lattice_set_exact_hessian(L, 0); /* the Gauss-Newton form: compressed springs keep c1 = 0 (SPD) */
    lattice_hess_vec(L, lattice_positions(L), u, h);
    lattice_set_exact_hessian(L, 1);
    mg_fine_apply(g, L, u, y);
    double dk0 = max_diff(y, h, n3) / max_abs(h, n3);
    CHECK(!mg_is_current(g), "reference mode after mg_create");
    CHECK(mg_rebuild_current(g, L, &e) == DF_OK, "%s", e.msg);
    CHECK(mg_is_current(g), "geometry mode after mg_rebuild_current");
    mg_fine_apply(g, L, u, y);
    double dgeo = max_diff(y, h, n3) / max_abs(h, n3);
    printf("fine level vs Hessian at the deformed, cracked state: K0 %.3g, current %.3g (relative max)\n", dk0, dgeo);
    CHECK(dgeo < 2e-6, "geometry-mode fine level = Hessian (%.3g)", dgeo);
    CHECK(dk0 > 1e-3, "K0 differs from the deformed-state Hessian (%.3g): the test state is deformed", dk0);
    galerkin_check(g, L, "geometry mode, cracked 9x8x10");

    /* 2. breaks and restores, followed incrementally, = a fresh rebuild at the same
     *    positions (the blocks are those of the rebuild: positions unchanged here) */
    const uint8_t *bf = lattice_broken_flags(L);
    uint8_t *saved = malloc(lattice_n_slots(L));
    memcpy(saved, bf, lattice_n_slots(L));
    size_t brk[] = {lattice_spring_id(L, 2, 2, 0, 0), lattice_spring_id(L, 6, 3, 1, 3), lattice_spring_id(L, 1, 7, 5, 5),
                    lattice_spring_id(L, 8, 0, 9, 7)};
    for (size_t k = 0; k < sizeof brk / sizeof brk[0]; k++)
        lattice_break(L, brk[k]);
    CHECK(mg_update(g, L, &e) == DF_OK, "%s", e.msg);
    mg_apply(g, L, u, z1);
    mg_hier *f;
    CHECK(mg_create(L, &f, &e) == DF_OK && mg_rebuild_current(f, L, &e) == DF_OK, "%s", e.msg);
    mg_apply(f, L, u, z2);
    double dinc = max_diff(z1, z2, n3) / max_abs(z2, n3);
    printf("V-cycle after 4 breaks: incremental vs fresh rebuild %.3g (relative max)\n", dinc);
    CHECK(!memcmp(z1, z2, n3 * sizeof(double)), "incremental = fresh after breaks, bit for bit (%.3g)", dinc);
    mg_free(f);
    /* restore: the hierarchy returns to its state before the breaks */
    mg_apply(g, L, u, z2); /* after-break output, for the change check below */
    lattice_set_broken_flags(L, saved, lattice_n_slots(L));
    CHECK(mg_update(g, L, &e) == DF_OK, "%s", e.msg);
    mg_apply(g, L, u, z1);
    CHECK(mg_create(L, &f, &e) == DF_OK && mg_rebuild_current(f, L, &e) == DF_OK, "%s", e.msg);
    double *z3 = malloc(n3 * sizeof(double));
    mg_apply(f, L, u, z3);
    double dres = max_diff(z1, z3, n3) / max_abs(z3, n3), dchg = max_diff(z1, z2, n3) / max_abs(z3, n3);
    printf("after restoring them: vs fresh %.3g, vs the broken state %.3g\n", dres, dchg);
    CHECK(!memcmp(z1, z3, n3 * sizeof(double)), "incremental = fresh after restore, bit for bit (%.3g)", dres);
    CHECK(dchg > 1e-3, "the breaks changed the preconditioner (%.3g)", dchg);
    mg_free(f);

    /* 2b. the hierarchy is a function of the stored geometry and the broken set
     *     (what a resume relies on): rebuilt at x0, then the lattice moves on and
     *     springs break in groups of one and three, with an update after each; a
     *     fresh hierarchy built at x0 with the final broken set is the same, bit
     *     for bit, and differs from one built at the moved positions */
    {
        const double *xs, *rs;
        CHECK(mg_rebuild_current(g, L, &e) == DF_OK, "%s", e.msg);
        CHECK(mg_geometry(g, &xs, &rs) && xs && rs, "geometry stored");
        int sx, sy, sz;
        lattice_dims(L, &sx, &sy, &sz);
        const size_t nr = (size_t)LAT_NDIR * sz;
        double *xg0 = malloc(n3 * sizeof(double)), *rg0 = malloc(nr * sizeof(double));
        memcpy(xg0, xs, n3 * sizeof(double));
        memcpy(rg0, rs, nr * sizeof(double));
        double *xm = lattice_positions(L);
        for (size_t i = 0; i < n3; i++) /* a move the geometry must not follow */
            xm[i] += 0.01 * u[i];
        fixture_sigmoid_theta(L, 3.3);
        lattice_break(L, brk[0]);
        CHECK(mg_update(g, L, &e) == DF_OK, "%s", e.msg);
        for (size_t k = 1; k < 4; k++)
            lattice_break(L, brk[k]);
        CHECK(mg_update(g, L, &e) == DF_OK, "%s", e.msg);
        mg_apply(g, L, u, z1);
        mg_hier *r;
        CHECK(mg_create(L, &r, &e) == DF_OK && mg_rebuild_at(r, L, xg0, rg0, &e) == DF_OK, "%s", e.msg);
        mg_apply(r, L, u, z2);
        CHECK(!memcmp(z1, z2, n3 * sizeof(double)), "grouped incremental updates = rebuild at the stored geometry, bit for bit (%.3g)",
              max_diff(z1, z2, n3) / max_abs(z2, n3));
        CHECK(mg_rebuild_current(r, L, &e) == DF_OK, "%s", e.msg);
        mg_apply(r, L, u, z2);
        double dmove = max_diff(z1, z2, n3) / max_abs(z2, n3);
        printf("rebuild at the moved positions vs the stored geometry: %.3g (relative max)\n", dmove);
        CHECK(dmove > 1e-6, "the move changes a rebuild (%.3g): the comparison above can fail", dmove);
        mg_free(r);
        memcpy(lattice_positions(L), xg0, n3 * sizeof(double));
        fixture_sigmoid_theta(L, 3.0);
        lattice_set_broken_flags(L, saved, lattice_n_slots(L));
        free(xg0);
        free(rg0);
    }

    /* 3. the same V-cycle bit for bit with 1 and 2 threads */
    omp_set_num_threads(1);
    CHECK(mg_rebuild_current(g, L, &e) == DF_OK, "%s", e.msg);
    mg_apply(g, L, u, z1);
    omp_set_num_threads(2);
    CHECK(mg_rebuild_current(g, L, &e) == DF_OK, "%s", e.msg);
    mg_apply(g, L, u, z2);
    CHECK(!memcmp(z1, z2, n3 * sizeof(double)), "geometry-mode V-cycle independent of the thread count");
    mg_free(g);

    /* 4. the equilibrium after a further change of theta does not depend on the
     *    preconditioner: reference vs current from the same start, energy to 1e-10 */
    double *x0 = malloc(n3 * sizeof(double)), E[2];
    memcpy(x0, lattice_positions(L), n3 * sizeof(double));
    long inner[2];
    for (int m = 0; m < 2; m++) {
        relax_solver *r;
        CHECK(relax_create(L, &r, &e) == DF_OK, "%s", e.msg);
        memcpy(lattice_positions(L), x0, n3 * sizeof(double));
        fixture_sigmoid_theta(L, 3.0);
        relax_options o = {RELAX_METHOD_FAST, STOP_FORCE, 1e-10, 1e-4, 100000, 0, NULL};
        relax_stats st;
        CHECK(relax_solve(r, &o, &st, &e) == DF_OK, "%s", e.msg);
        if (m == 1)
            CHECK(relax_refresh_preconditioner(r, &e) == DF_OK, "%s", e.msg);
        fixture_sigmoid_theta(L, 3.4);
        CHECK(relax_solve(r, &o, &st, &e) == DF_OK, "%s", e.msg);
        E[m] = st.energy;
        inner[m] = relax_last_inner_iterations(r);
        CHECK(st.max_residual <= 1e-10, "converged (%.3g)", st.max_residual);
        relax_free(r);
    }
    printf("warm re-relaxation: E = %.15g (reference, %ld inner) vs %.15g (current, %ld inner)\n", E[0], inner[0], E[1],
           inner[1]);
    CHECK_CLOSE(E[0], E[1], 1e-10, 0);

    free(u), free(y), free(h), free(z1), free(z2), free(z3), free(x0), free(saved);
    relax_free(s);
    lattice_free(L);
    template_vs_full();
    /* 6. reference mode on a lattice with interior nodes on two coarse levels */
    {
        lattice *B = fixture_lattice(16, 16, 21);
        for (size_t sid = 5; sid < lattice_n_slots(B); sid += 97)
            if (lattice_slot_valid(B, sid))
                lattice_break(B, sid);
        mg_hier *hb;
        CHECK(mg_create(B, &hb, &e) == DF_OK && mg_update(hb, B, &e) == DF_OK, "%s", e.msg);
        CHECK(mg_levels(hb) >= 3, "16x16x21 has two coarse levels with interior rows (%d levels)", mg_levels(hb));
        galerkin_check(hb, B, "reference mode, 16x16x21 with broken springs");
        mg_free(hb);
        lattice_free(B);
    }
    CHECK_DONE("test_mg");
}
