/* test_ensstats.c — the statistics behind `dryfrac compare` (src/analysis/ensstats.c):
 * mean and standard error of a known sample, the z score and verdict (also with zero
 * spread and empty samples), the chi^2 p-value against tabulated quantiles, the profile
 * chi^2, and the per-member metrics (crack depth, the exponent alpha of a synthetic
 * N(z) = 100 z^-0.7 profile, break counts and onset, the nearest layer). */
#include <math.h>
#include <stdio.h>

#include "analysis/ensstats.h"
#include "check.h"
#include "sim/ensemble.h"

static void test_mean_sem(void)
{
    /* 2 4 4 4 5 5 7 9: mean 5, sum of squares 32, sample variance 32/7, sem sqrt(32/7/8) */
    const double x[] = {2, 4, 4, 4, 5, 5, 7, 9};
    double m, s;
    int n = ensstats_mean_sem(x, 8, &m, &s);
    CHECK(n == 8, "n = %d", n);
    CHECK_CLOSE(m, 5.0, 1e-15, 0);
    CHECK_CLOSE(s, sqrt(32.0 / 7.0 / 8.0), 1e-14, 0);
    /* NaN entries are left out */
    const double y[] = {NAN, 1, 3, NAN};
    n = ensstats_mean_sem(y, 4, &m, &s);
    CHECK(n == 2, "n = %d", n);
    CHECK_CLOSE(m, 2.0, 1e-15, 0);
    CHECK_CLOSE(s, 1.0, 1e-15, 0); /* std sqrt(2), / sqrt(2) */
    n = ensstats_mean_sem(y, 1, &m, &s);
    CHECK(n == 0 && isnan(m) && isnan(s), "empty: n %d mean %g sem %g", n, m, s);
    n = ensstats_mean_sem(y + 1, 1, &m, &s);
    CHECK(n == 1 && m == 1 && isnan(s), "one value: n %d mean %g sem %g (no spread)", n, m, s);
    /* equal values: exactly zero spread and the value itself (3 x 1.4 / 3 rounds) */
    const double q[] = {1.4, 1.4, 1.4};
    n = ensstats_mean_sem(q, 3, &m, &s);
    CHECK(n == 3 && m == 1.4 && s == 0, "equal values: mean %.17g sem %g", m, s);
}

static void test_compare(void)
{
    const double a[] = {10, 12, 14}, b[] = {20, 22, 24}; /* sems 2/sqrt(3) each */
    ensstats_row r;
    ensstats_compare(a, 3, b, 3, &r);
    CHECK(r.n_a == 3 && r.n_b == 3, "n %d %d", r.n_a, r.n_b);
    CHECK_CLOSE(r.diff, 10.0, 1e-15, 0);
    CHECK_CLOSE(r.z, 10.0 / sqrt(8.0 / 3.0), 1e-14, 0);
    CHECK(!r.ok, "z = %g must be DIFF", r.z);
    ensstats_compare(b, 3, a, 3, &r);
    CHECK_CLOSE(r.z, -10.0 / sqrt(8.0 / 3.0), 1e-14, 0);
    const double c[] = {11, 13, 15}; /* diff 1: z = 0.61 */
    ensstats_compare(a, 3, c, 3, &r);
    CHECK_CLOSE(r.z, 1.0 / sqrt(8.0 / 3.0), 1e-14, 0);
    CHECK(r.ok, "z = %g must be ok", r.z);
    /* the 2-sigma limit: z = 4/sqrt(8/3) = 2.45 differs, z = 3/sqrt(8/3) = 1.84 does not */
    const double g[] = {14, 16, 18}, h[] = {13, 15, 17};
    ensstats_compare(a, 3, g, 3, &r);
    CHECK(!r.ok && r.z > 2.4 && r.z < 2.5, "z = %g must be DIFF", r.z);
    ensstats_compare(a, 3, h, 3, &r);
    CHECK(r.ok && r.z > 1.8 && r.z < 1.9, "z = %g must be ok", r.z);
    ensstats_compare(a, 3, a, 3, &r);
    CHECK(r.z == 0 && r.diff == 0 && r.ok, "identical: z %g diff %g", r.z, r.diff);
    /* zero spread: equal -> z = 0, different -> +-inf */
    const double d[] = {4, 4, 4}, f[] = {5, 5};
    ensstats_compare(d, 3, d, 3, &r);
    CHECK(r.z == 0 && r.ok, "zero spread, equal: z %g", r.z);
    ensstats_compare(d, 3, f, 2, &r);
    CHECK(isinf(r.z) && r.z > 0 && !r.ok, "zero spread, different: z %g", r.z);
    ensstats_compare(f, 2, d, 3, &r);
    CHECK(isinf(r.z) && r.z < 0 && !r.ok, "zero spread, different: z %g", r.z);
    /* empty samples: both -> ok (undefined in both), one -> DIFF */
    const double nn[] = {NAN, NAN};
    ensstats_compare(nn, 2, nn, 2, &r);
    CHECK(r.n_a == 0 && r.n_b == 0 && isnan(r.z) && r.ok, "both empty: ok %d", r.ok);
    /* one run against an ensemble: its sem is the ensemble's std (a = 10 12 14: std 2) */
    const double one[] = {17};
    ensstats_compare(one, 1, a, 3, &r);
    CHECK(r.pooled == 1, "single A: pooled %d", r.pooled);
    CHECK_CLOSE(r.sem_a, 2.0, 1e-15, 0);
    CHECK_CLOSE(r.z, -5.0 / sqrt(4.0 + 4.0 / 3.0), 1e-14, 0); /* diff 12 - 17 */
    CHECK(!r.ok, "z = %g must be DIFF", r.z);
    ensstats_compare(a, 3, one, 1, &r);
    CHECK(r.pooled == 2 && r.z > 2.1 && r.z < 2.2, "single B: pooled %d z %g", r.pooled, r.z);
    CHECK_CLOSE(r.sem_b, 2.0, 1e-15, 0);
    ensstats_compare(one, 1, one, 1, &r);
    CHECK(isnan(r.z) && !r.ok, "two single runs: z %g ok %d", r.z, r.ok);
    ensstats_compare(nn, 2, a, 3, &r);
    CHECK(r.n_a == 0 && r.n_b == 3 && isnan(r.z) && !r.ok, "one empty: ok %d", r.ok);
}

static void test_chi2(void)
{
    df_error e;
    df_error_clear(&e);
    double p;
    /* tabulated 95 % quantiles of chi^2 */
    CHECK(ensstats_chi2_p(3.841459, 1, &p, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(p, 0.05, 0, 1e-6);
    CHECK(ensstats_chi2_p(3.84, 1, &p, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(p, 0.05, 0, 1e-3);
    CHECK(ensstats_chi2_p(18.307, 10, &p, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(p, 0.05, 0, 1e-4);
    CHECK(ensstats_chi2_p(124.342, 100, &p, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(p, 0.05, 0, 1e-4);
    /* 99 % quantile, dof 2: Q(1, x/2) = exp(-x/2) exactly */
    CHECK(ensstats_chi2_p(9.21034, 2, &p, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(p, exp(-9.21034 / 2), 1e-12, 0);
    CHECK_CLOSE(p, 0.01, 0, 1e-6);
    /* both branches of Q: series (x < a+1) and continued fraction, against exp(-x) for a = 1 */
    double q;
    CHECK(ensstats_gammq(1.0, 0.3, &q, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(q, exp(-0.3), 1e-13, 0);
    CHECK(ensstats_gammq(1.0, 7.0, &q, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(q, exp(-7.0), 1e-13, 0);
    /* a = 1/2: Q = erfc(sqrt(x)) */
    CHECK(ensstats_gammq(0.5, 0.8, &q, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(q, erfc(sqrt(0.8)), 1e-12, 0);
    CHECK(ensstats_gammq(0.5, 12.0, &q, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(q, erfc(sqrt(12.0)), 1e-10, 0);
    /* the median of chi^2 with 50 dof is about 49.335 */
    CHECK(ensstats_chi2_p(49.3349, 50, &p, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(p, 0.5, 0, 1e-4);
    CHECK(ensstats_chi2_p(0, 1, &p, &e) == DF_OK && p == 1.0, "chi2 = 0: p = %g", p);
    CHECK(ensstats_chi2_p(0, 7, &p, &e) == DF_OK && p == 1.0, "chi2 = 0: p = %g", p);
    CHECK(ensstats_chi2_p(0, 0, &p, &e) == DF_OK && p == 1.0, "dof = 0: p = %g", p);
    CHECK(ensstats_chi2_p(1e4, 3, &p, &e) == DF_OK && p < 1e-300, "huge chi2: p = %g", p);
    CHECK(ensstats_gammq(-1, 1, &q, &e) == DF_ENUM, "a < 0 accepted");
    CHECK(ensstats_chi2_p(-1, 3, &p, &e) == DF_ENUM, "chi2 < 0 accepted");

    /* profile chi^2: rows with zero spread or an empty sample are left out */
    ensstats_row rows[4] = {
        {.n_a = 3, .n_b = 3, .sem_a = 3, .sem_b = 4, .diff = 10},   /* 100/25 = 4 */
        {.n_a = 3, .n_b = 3, .sem_a = 1, .sem_b = 0, .diff = -2},   /* 4/1 = 4 */
        {.n_a = 3, .n_b = 3, .sem_a = 0, .sem_b = 0, .diff = 1},    /* zero spread: left out */
        {.n_a = 0, .n_b = 3, .sem_a = NAN, .sem_b = 1, .diff = NAN} /* empty: left out */
    };
    double chi2;
    int dof;
    ensstats_profile_chi2(rows, 4, &chi2, &dof);
    CHECK_CLOSE(chi2, 8.0, 1e-15, 0);
    CHECK(dof == 2, "dof = %d", dof);
}

static void test_profile_metrics(void)
{
    df_error e;
    df_error_clear(&e);
    /* N(z) = 100 z^-0.7 on layers z = Z * 0.05 cm, Z = 0..40, with N = 0 at the surface
     * (z = 0: left out of the fit) and below 1.5 cm */
    enum { NL = 41 };
    double z[NL], cum[NL];
    for (int Z = 0; Z < NL; Z++) {
        z[Z] = Z / 20.0; /* exact at 0.1, 1.0, 1.5: the window edges are in */
        cum[Z] = Z == 0 || z[Z] > 1.5 + 1e-9 ? 0 : 100 * pow(z[Z], -0.7);
    }
    double alpha;
    int n_used;
    CHECK(ensstats_alpha(z, cum, NL, 0.1, 1.0, ens_fit_power, &alpha, &n_used, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(alpha, -0.7, 0, 1e-9);
    CHECK(n_used == 19, "layers in 0.1..1.0 cm: %d (want 19)", n_used);
    /* another window, and one that reaches the zero layers (left out: cum > 0 only) */
    CHECK(ensstats_alpha(z, cum, NL, 0.3, 2.0, ens_fit_power, &alpha, &n_used, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(alpha, -0.7, 0, 1e-9);
    CHECK(n_used == 25, "layers in 0.3..1.5 cm: %d (want 25)", n_used);
    /* a window with fewer than 3 layers: undefined */
    CHECK(ensstats_alpha(z, cum, NL, 0.1, 0.16, ens_fit_power, &alpha, &n_used, &e) == DF_OK && isnan(alpha),
          "2 layers: alpha %g", alpha);
    /* a different exponent is measured as such */
    double cum2[NL];
    for (int Z = 0; Z < NL; Z++)
        cum2[Z] = Z ? 40 * pow(z[Z], -1.3) : 0;
    CHECK(ensstats_alpha(z, cum2, NL, 0.1, 1.0, ens_fit_power, &alpha, &n_used, &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(alpha, -1.3, 0, 1e-9);

    /* crack depth: the max is at z = 0.05 (100 * 0.05^-0.7 = 815.3); 5 % of it = 40.8, reached
     * while 100 z^-0.7 >= 40.8, i.e. z <= 3.6 cm: every non-zero layer, the deepest at 1.5 cm */
    CHECK_CLOSE(ensstats_crack_depth(z, cum, NL, 0.05), 1.5, 1e-12, 0);
    /* a steeper profile stops earlier: 815.3 * 0.2 = 163.1 -> z <= (100/163.1)^(1/0.7) = 0.497 cm */
    CHECK_CLOSE(ensstats_crack_depth(z, cum, NL, 0.2), 0.45, 1e-12, 0);
    /* the threshold counts >=: a layer exactly at 5 % is in */
    const double zz[] = {0, 0.1, 0.2, 0.3}, cc[] = {100, 20, 5, 4.999};
    CHECK_CLOSE(ensstats_crack_depth(zz, cc, 4, 0.05), 0.2, 1e-15, 0);
    const double zero[] = {0, 0, 0, 0};
    CHECK(isnan(ensstats_crack_depth(zz, zero, 4, 0.05)), "no breaks: depth must be NaN");
}

static void test_break_times(void)
{
    /* 3 initial breaks at t = 0, then 75.5, 90 (at the cut), 90.1, 100, 130, 150, 151 */
    const double t[] = {0, 0, 0, 75.5, 90, 90.1, 100, 130, 150, 151};
    const double cut[] = {90, 100, 120, 150};
    double total, onset, by[4];
    ensstats_break_times(t, 10, cut, 4, &total, &onset, by);
    CHECK(total == 7, "total %g (want 7)", total);
    CHECK(onset == 75.5, "onset %g", onset);
    CHECK(by[0] == 2 && by[1] == 4 && by[2] == 4 && by[3] == 6, "by %g %g %g %g (want 2 4 4 6)", by[0], by[1], by[2],
          by[3]);
    ensstats_break_times(t, 3, cut, 4, &total, &onset, by);
    CHECK(total == 0 && isnan(onset) && by[3] == 0, "only initial breaks: total %g onset %g", total, onset);

    /* nearest layer: a0 = 0.05 cm, 50 layers */
    CHECK(ensstats_nearest_layer(0.1, 0.05, 50) == 2, "z 0.1");
    CHECK(ensstats_nearest_layer(0.3, 0.05, 50) == 6, "z 0.3");
    CHECK(ensstats_nearest_layer(0.6, 0.05, 50) == 12, "z 0.6");
    CHECK(ensstats_nearest_layer(0.6, 0.125, 20) == 5, "z 0.6 at a0 0.125 (4.8 -> 5)");
    CHECK(ensstats_nearest_layer(0.1, 0.625, 4) == 0, "z 0.1 at a0 0.625");
    CHECK(ensstats_nearest_layer(2.6, 0.625, 4) == 4, "z 2.6 at a0 0.625: last layer");
    CHECK(ensstats_nearest_layer(3.0, 0.625, 4) == -1, "z 3.0 below the sample");
}

/* local slope and its plateau: exact on power laws, a kink is found, noise is not a plateau */
static void test_slope(void)
{
    enum { N = 40 };
    double z[N], c[N], sl[N];
    for (int i = 0; i < N; i++) {
        z[i] = 0.05 * i;
        c[i] = i ? 7.0 * pow(z[i], -0.8) : 100.0;
    }
    ensstats_local_slope(z, c, N, sl);
    CHECK(isnan(sl[0]) && isnan(sl[1]) && isnan(sl[N - 1]), "ends and z = 0 neighbour give NaN");
    double dmax = 0;
    for (int i = 2; i < N - 1; i++)
        dmax = fmax(dmax, fabs(sl[i] + 0.8));
    CHECK(dmax < 1e-12, "power law -0.8: local slope off by %.3g", dmax);
    int i0 = -1, i1 = -1;
    CHECK(ensstats_plateau(z, sl, N, 0.1, 0.05, 4, &i0, &i1) && i0 == 2 && i1 == N - 2,
          "power law: plateau %d..%d (want 2..%d)", i0, i1, N - 2);
    /* a kink: slope -0.5 down to z = 0.5, -2 below; the deeper, longer run wins */
    for (int i = 1; i < N; i++)
        c[i] = z[i] <= 0.5 ? pow(z[i], -0.5) : pow(0.5, -0.5) * pow(z[i] / 0.5, -2.0);
    ensstats_local_slope(z, c, N, sl);
    CHECK(ensstats_plateau(z, sl, N, 0.1, 0.05, 4, &i0, &i1) && fabs(z[i0] - 0.55) < 1e-9 && i1 == N - 2,
          "kink: plateau z %.3g..%.3g (want 0.55..%.3g)", z[i0], z[i1], z[N - 2]);
    /* a zero count ends every run through it */
    c[20] = 0;
    ensstats_local_slope(z, c, N, sl);
    CHECK(isnan(sl[19]) && isnan(sl[21]) && !isnan(sl[20]), "a zero count: NaN at its neighbours");
    /* alternating slopes 0 / -1: no band of +-0.15 holds 4 layers */
    for (int i = 0; i < N; i++)
        sl[i] = (i % 2) ? -1.0 : 0.0;
    CHECK(!ensstats_plateau(z, sl, N, 0.1, 0.15, 4, &i0, &i1), "alternating slopes: no plateau");
}

/* The crack_d fit range: from the peak (layer >= 1) to the deepest layer with >= 10 %
 * of it, past a dip; the surface layer 0 (z = 0) never counts. */
static void test_peak_range(void)
{
    const double tail[] = {5000, 1000, 800, 300, 120, 99, 5, 1, 0};
    int p = -1, e = -1;
    CHECK(ensstats_peak_range(tail, 9, 0.1, &p, &e) && p == 1 && e == 4, "tail: peak %d end %d (want 1, 4)", p, e);
    const double dip[] = {0, 400, 1000, 50, 200, 0};
    CHECK(ensstats_peak_range(dip, 6, 0.1, &p, &e) && p == 2 && e == 4, "dip: peak %d end %d (want 2, 4)", p, e);
    const double tie[] = {0, 5, 5, 0};
    CHECK(ensstats_peak_range(tie, 4, 0.1, &p, &e) && p == 1 && e == 2, "tie: peak %d end %d (want 1, 2)", p, e);
    const double top[] = {7, 0, 0};
    p = e = -7;
    CHECK(!ensstats_peak_range(top, 3, 0.1, &p, &e) && p == -7 && e == -7, "surface only: peak %d end %d", p, e);
}

int main(void)
{
    test_peak_range();
    test_slope();
    test_mean_sem();
    test_compare();
    test_chi2();
    test_profile_metrics();
    test_break_times();
    CHECK_DONE("test_ensstats");
}
