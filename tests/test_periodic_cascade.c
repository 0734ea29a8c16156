/* test_periodic_cascade.c — the cascade (Sec. II.D steps 3-5) on a laterally periodic
 * lattice (docs/periodic.md), from a drying front: after the cascade no spring is over
 * F_c and the lattice is at equilibrium to tol_force (the periods' residual included),
 * the force caches equal a fresh evaluation, every break was over F_c and carries no
 * force after, the energy dropped at every break, springs across the seam broke; the
 * window rule certified (windows that touch the seam are solved globally) breaks the
 * same springs as the exact path, every decision verified against an exact solve.
 * The fast rule (its tile distances wrap, its caches are refreshed across the seam,
 * the periods' residual is in its estimate): every decision verified against an
 * exact solve — none wrong beyond the bound, |f_exact - f| / estimate < 1 — the
 * cached forces and node residuals equal a fresh evaluation after the cascade (a
 * stale cache across the seam would show), and at the equilibrium solved to
 * tol_force afterwards no spring exceeds F_c (1 + tol_decision); on 12^3 and on 10^3
 * (N_x not a multiple of the tile size 4: the wrapped tile gap is short). */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "core/rng.h"
#include "fracture/fracture.h"

typedef struct rec {
    size_t sid[4096];
    int n;
} rec;

static int record(void *ctx, size_t sid, double force, df_error *e)
{
    (void)e;
    (void)force;
    rec *r = ctx;
    if (r->n < 4096)
        r->sid[r->n] = sid;
    r->n++;
    return DF_OK;
}

static int cascade(int n, double top, relax_mode mode, int verify, uint8_t *flags)
{
    df_params p;
    df_error e;
    params_default(&p);
    p.lattice.N_x = p.lattice.N_y = p.lattice.N_z = n;
    p.lattice.boundary_xy = BOUNDARY_PERIODIC;
    p.elastic.relax = mode;
    lattice *L = fixture_lattice_p(&p);
    double th[64];
    for (int Z = 0; Z <= n; Z++) /* top dry, bottom wet: the top shrinks and cracks */
        th[Z] = top + (0.5 - top) / (1 + exp(-(Z - 0.3 * n)));
    lattice_set_theta(L, th, 0.5, 0.2);
    /* a few broken top springs: without them every top spring is alike (translation
     * invariance) and the cascade is all ties, decided by round-off */
    rng_state rg;
    rng_seed(&rg, 7);
    for (int i = 0; i < 5; i++)
        lattice_break(L, lattice_spring_id(L, (int)rng_below(&rg, (uint64_t)n), (int)rng_below(&rg, (uint64_t)n), 0,
                                           (int)rng_below(&rg, 2)));
    relax_solver *s;
    CHECK(relax_create(L, &s, &e) == DF_OK, "%s", e.msg);
    frac_options o;
    frac_options_from_params(&o, &p);
    o.verify = verify;
    o.check_energy = 1;
    frac_state *f;
    CHECK(frac_create(L, s, &o, &f, &e) == DF_OK, "%s", e.msg);
    CHECK(frac_relax_global(f, o.tol_force, NULL, &e) == DF_OK, "%s", e.msg);
    static rec r;
    memset(&r, 0, sizeof r);
    long nb = 0;
    CHECK(frac_cascade(f, record, &r, &nb, &e) == DF_OK, "cascade: %s", e.msg);
    const frac_stats *st = frac_get_stats(f);
    double mx = -INFINITY, dev = 0;
    for (size_t sid = 0; sid < lattice_n_slots(L); sid++) {
        double fr = lattice_slot_valid(L, sid) ? lattice_spring_force(L, sid) : 0.0;
        mx = fmax(mx, fr);
        dev = fmax(dev, fabs(fr - frac_force(f, sid)));
    }
    CHECK(dev == 0.0, "cached forces deviate by %.3g", dev);
    if (mode == RELAX_FAST) {
        /* the cached residuals against a fresh gradient (the seam rows included) */
        double *g = malloc(lattice_n_dof(L) * sizeof *g), rdev = 0;
        lattice_energy_grad(L, lattice_positions_const(L), g);
        for (size_t a = 0; a < lattice_n_nodes(L); a++) {
            const double *q = g + 3 * a;
            rdev = fmax(rdev, fabs(sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) - frac_residual(f, a)));
        }
        free(g);
        CHECK(rdev <= 1e-9 * p.elastic.F_c, "cached node residuals deviate by %.3g", rdev);
        CHECK(st->verify_checks == nb && st->verify_tol_viol == 0 && st->verify_max_ratio_comp < 1.0,
              "fast verify: %ld checks of %ld, %ld wrong beyond the bound, max err/estimate %.3f", st->verify_checks, nb,
              st->verify_tol_viol, st->verify_max_ratio_comp);
        printf("  fast verify: %ld decisions, %ld wrong beyond the bound, max err/estimate %.3f (within 0.3 F_c %.3f)\n",
               st->verify_checks, st->verify_tol_viol, st->verify_max_ratio_comp, st->verify_max_ratio);
        /* the invariant: at an equilibrium solved to tol_force, no spring above F_c (1 + tol_decision) */
        CHECK(frac_relax_global(f, o.tol_force, NULL, &e) == DF_OK, "%s", e.msg);
        double m1;
        frac_top(f, &m1);
        CHECK(m1 <= p.elastic.F_c * (1 + p.elastic.tol_decision), "invariant: %.6g F_c at equilibrium", m1 / p.elastic.F_c);
        printf("  fast: largest force at the tol_force equilibrium %.5f F_c\n", m1 / p.elastic.F_c);
    } else {
        CHECK(mx <= p.elastic.F_c, "after the cascade a spring carries %.6g F_c", mx / p.elastic.F_c);
        CHECK(lattice_max_residual(L) <= p.elastic.tol_force, "residual %.3g (periods included)", lattice_max_residual(L));
    }
    int seam = 0;
    for (int i = 0; i < r.n && i < 4096; i++) {
        CHECK(lattice_is_broken(L, r.sid[i]) && lattice_spring_force(L, r.sid[i]) == 0.0, "break %d", i);
        int w[2];
        lattice_spring_far(L, r.sid[i], w);
        seam += (w[0] | w[1]) != 0;
    }
    CHECK(nb == r.n && nb > 10 && seam > 0, "%ld breaks, %d across the seam", nb, seam);
    CHECK(st->energy_checks == nb && st->energy_violations == 0, "energy checks %ld violations %ld", st->energy_checks,
          st->energy_violations);
    if (verify && mode != RELAX_FAST) {
        CHECK(st->verify_checks == nb && st->verify_mismatch == 0, "verify: %ld checks, %ld mismatches of %ld",
              st->verify_checks, st->verify_mismatch, nb);
        printf("  verify: %ld decisions, %ld mismatches, max |df|/R = %.3g\n", st->verify_checks, st->verify_mismatch,
               st->verify_max_amp);
    }
    double per[2];
    lattice_periods(L, per);
    printf("periodic n=%d relax=%s: %ld breaks (%d across the seam), %ld box solves, %ld global, periods %.6f %.6f\n",
           n, mode == RELAX_EXACT ? "exact" : mode == RELAX_FAST ? "fast" : "certified", nb, seam, st->relax_box, st->relax_global, per[0], per[1]);
    memcpy(flags, lattice_broken_flags(L), lattice_n_slots(L));
    frac_free(f);
    relax_free(s);
    lattice_free(L);
    return (int)nb;
}

int main(void)
{
    /* 12^3: windows off the seam exist (87 window solves in the certified cascade) */
    const int n = 12;
    const double top = 0.44;
    size_t ns = (size_t)LAT_NDIR * n * n * (n + 1);
    uint8_t *fa = malloc(ns), *fb = malloc(ns);
    cascade(n, top, RELAX_EXACT, 0, fa);
#if 1 /* certified on periodic lattices */
    cascade(n, top, RELAX_CERTIFIED, 1, fb);
    long diff = 0;
    for (size_t i = 0; i < ns; i++)
        diff += fa[i] != fb[i];
    CHECK(diff == 0, "certified and exact broke different springs (%ld differ)", diff);
#endif
    /* fast, every decision verified (its own resolution: not the exact run's springs) */
    cascade(n, top, RELAX_FAST, 1, fb);
    free(fa);
    free(fb);
    /* 10^3: N_x = 10 is not a multiple of the tile size */
    ns = (size_t)LAT_NDIR * 10 * 10 * 11;
    fa = malloc(ns);
    cascade(10, top, RELAX_FAST, 1, fa);
    free(fa);
    CHECK_DONE("test_periodic_cascade");
}
