/* ensstats.c — statistics for comparing two ensembles of runs (`dryfrac compare`):
 * sample means and standard errors, the z score and verdict of one metric, the chi^2
 * test of a layer profile (regularized incomplete gamma function, Numerical Recipes
 * style), and the per-member metrics (break times, crack depth, power-law exponent). */
#include "analysis/ensstats.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>

/* relative accuracy and iteration cap of the incomplete gamma expansions */
#define GAMMQ_EPS 1e-15
#define GAMMQ_ITMAX 100000
#define GAMMQ_FPMIN (DBL_MIN / DBL_EPSILON)
/* tolerance of the break-time cuts [h] */
#define T_CUT_TOL 1e-6

int ensstats_mean_sem(const double *x, int n, double *mean, double *sem)
{
    int m = 0, same = 1;
    double s = 0, first = NAN;
    for (int i = 0; i < n; i++)
        if (!isnan(x[i])) {
            if (!m)
                first = x[i];
            same &= x[i] == first;
            s += x[i];
            m++;
        }
    if (!m) {
        *mean = *sem = NAN;
        return 0;
    }
    /* equal values: their mean and a zero spread exactly (s / m may round: 3 x 1.4 / 3) */
    *mean = same ? first : s / m;
    if (m < 2) {
        *sem = NAN; /* one value has no spread to estimate */
        return m;
    }
    if (same) {
        *sem = 0.0;
        return m;
    }
    double ss = 0;
    for (int i = 0; i < n; i++)
        if (!isnan(x[i]))
            ss += (x[i] - *mean) * (x[i] - *mean);
    *sem = sqrt(ss / (m - 1) / m);
    return m;
}

void ensstats_compare(const double *a, int na, const double *b, int nb, ensstats_row *r)
{
    r->n_a = ensstats_mean_sem(a, na, &r->mean_a, &r->sem_a);
    r->n_b = ensstats_mean_sem(b, nb, &r->mean_b, &r->sem_b);
    r->pooled = 0;
    if (!r->n_a || !r->n_b) {
        r->diff = r->z = NAN;
        r->ok = !r->n_a && !r->n_b; /* undefined in both: no difference to see */
        return;
    }
    r->diff = r->mean_b - r->mean_a;
    /* A single run's standard error is its ensemble's spread: taken from the other
     * side's sample standard deviation (equal variances assumed, flagged in pooled). */
    if (r->n_a == 1 && r->n_b >= 2) {
        r->sem_a = r->sem_b * sqrt((double)r->n_b);
        r->pooled = 1;
    } else if (r->n_b == 1 && r->n_a >= 2) {
        r->sem_b = r->sem_a * sqrt((double)r->n_a);
        r->pooled = 2;
    } else if (r->n_a == 1 && r->n_b == 1) {
        r->z = NAN; /* two single runs: no spread on either side */
        r->ok = 0;
        return;
    }
    double var = r->sem_a * r->sem_a + r->sem_b * r->sem_b;
    if (var > 0)
        r->z = r->diff / sqrt(var);
    else
        r->z = r->diff == 0 ? 0.0 : copysign(INFINITY, r->diff);
    r->ok = fabs(r->z) <= ENSSTATS_Z_LIMIT;
}

/* P(a, x) by its series; x < a + 1. */
static int gamma_series(double a, double x, double gln, double *p, df_error *e)
{
    double ap = a, del = 1.0 / a, sum = del;
    for (int n = 0; n < GAMMQ_ITMAX; n++) {
        ap += 1.0;
        del *= x / ap;
        sum += del;
        if (fabs(del) < fabs(sum) * GAMMQ_EPS) {
            *p = sum * exp(-x + a * log(x) - gln);
            return DF_OK;
        }
    }
    return df_error_set(e, DF_ENUM, "incomplete gamma P(%g, %g): series did not converge", a, x);
}

/* Q(a, x) by its continued fraction (modified Lentz); x >= a + 1. */
static int gamma_cfrac(double a, double x, double gln, double *q, df_error *e)
{
    double b = x + 1.0 - a, c = 1.0 / GAMMQ_FPMIN, d = 1.0 / b, h = d;
    for (int i = 1; i <= GAMMQ_ITMAX; i++) {
        double an = -i * (i - a);
        b += 2.0;
        d = an * d + b;
        if (fabs(d) < GAMMQ_FPMIN)
            d = GAMMQ_FPMIN;
        c = b + an / c;
        if (fabs(c) < GAMMQ_FPMIN)
            c = GAMMQ_FPMIN;
        d = 1.0 / d;
        double del = d * c;
        h *= del;
        if (fabs(del - 1.0) < GAMMQ_EPS) {
            *q = exp(-x + a * log(x) - gln) * h;
            return DF_OK;
        }
    }
    return df_error_set(e, DF_ENUM, "incomplete gamma Q(%g, %g): continued fraction did not converge", a, x);
}

int ensstats_gammq(double a, double x, double *q, df_error *e)
{
    if (!(a > 0) || !(x >= 0) || isinf(a))
        return df_error_set(e, DF_ENUM, "incomplete gamma Q(%g, %g): needs a > 0 finite and x >= 0", a, x);
    if (x == 0) {
        *q = 1.0;
        return DF_OK;
    }
    if (isinf(x)) {
        *q = 0.0;
        return DF_OK;
    }
    double gln = lgamma(a), v = NAN;
    int rc;
    if (x < a + 1.0) {
        if ((rc = gamma_series(a, x, gln, &v, e)))
            return rc;
        v = 1.0 - v;
    } else if ((rc = gamma_cfrac(a, x, gln, &v, e)))
        return rc;
    *q = v < 0 ? 0.0 : v > 1 ? 1.0 : v;
    return DF_OK;
}

int ensstats_chi2_p(double chi2, int dof, double *p, df_error *e)
{
    if (dof < 0 || !(chi2 >= 0))
        return df_error_set(e, DF_ENUM, "chi2 p-value: chi2 = %g with %d degrees of freedom", chi2, dof);
    if (dof == 0) {
        *p = 1.0;
        return DF_OK;
    }
    return ensstats_gammq(0.5 * dof, 0.5 * chi2, p, e);
}

void ensstats_profile_chi2(const ensstats_row *rows, int n, double *chi2, int *dof)
{
    double s = 0;
    int d = 0;
    for (int i = 0; i < n; i++) {
        const ensstats_row *r = &rows[i];
        double var = r->sem_a * r->sem_a + r->sem_b * r->sem_b;
        if (!r->n_a || !r->n_b || !(var > 0))
            continue;
        s += r->diff * r->diff / var;
        d++;
    }
    *chi2 = s;
    *dof = d;
}

double ensstats_crack_depth(const double *z, const double *cum, int n, double frac)
{
    double mx = 0;
    for (int i = 0; i < n; i++)
        if (cum[i] > mx)
            mx = cum[i];
    if (!(mx > 0))
        return NAN;
    double depth = NAN, zmax = -INFINITY;
    for (int i = 0; i < n; i++)
        if (cum[i] >= frac * mx && z[i] > zmax) {
            zmax = z[i];
            depth = z[i];
        }
    return depth;
}

int ensstats_peak_range(const double *cum, int n, double frac, int *i_peak, int *i_end)
{
    int p = -1;
    for (int i = 1; i < n; i++)
        if (cum[i] > 0 && (p < 0 || cum[i] > cum[p]))
            p = i;
    if (p < 0)
        return 0;
    int e = p;
    for (int i = p; i < n; i++)
        if (cum[i] >= frac * cum[p])
            e = i;
    *i_peak = p;
    *i_end = e;
    return 1;
}

int ensstats_alpha(const double *z, const double *cum, int n, double zmin, double zmax, ensstats_fit_fn fit,
                   double *alpha, int *n_used, df_error *e)
{
    *alpha = NAN;
    *n_used = 0;
    if (n <= 0)
        return DF_OK;
    double *zf = malloc((size_t)n * sizeof *zf), *yf = malloc((size_t)n * sizeof *yf);
    if (!zf || !yf) {
        free(zf);
        free(yf);
        return df_error_set(e, DF_EMEM, "out of memory (alpha fit)");
    }
    int m = 0;
    for (int i = 0; i < n; i++)
        if (z[i] > 0 && z[i] >= zmin && z[i] <= zmax && cum[i] > 0) {
            zf[m] = z[i];
            yf[m++] = cum[i];
        }
    double A, b, b_se;
    *n_used = m;
    if (m >= 3 && fit(zf, yf, m, &A, &b, &b_se) == DF_OK && isfinite(b))
        *alpha = b;
    free(zf);
    free(yf);
    return DF_OK;
}

void ensstats_local_slope(const double *z, const double *cum, int n, double *slope)
{
    for (int i = 0; i < n; i++) {
        slope[i] = NAN;
        if (i < 1 || i + 1 >= n || !(z[i - 1] > 0) || !(cum[i - 1] > 0) || !(cum[i + 1] > 0))
            continue;
        slope[i] = log(cum[i + 1] / cum[i - 1]) / log(z[i + 1] / z[i - 1]);
    }
}

int ensstats_plateau(const double *z, const double *slope, int n, double zmin, double tol, int min_layers, int *i0,
                     int *i1)
{
    int best0 = -1, best1 = -2;
    for (int a = 0; a < n; a++) {
        if (!(z[a] >= zmin) || isnan(slope[a]))
            continue;
        double lo = slope[a], hi = slope[a];
        for (int b = a; b < n && !isnan(slope[b]); b++) {
            lo = fmin(lo, slope[b]);
            hi = fmax(hi, slope[b]);
            if (hi - lo > 2 * tol)
                break;
            if (b - a + 1 >= min_layers && b - a > best1 - best0) {
                best0 = a;
                best1 = b;
            }
        }
    }
    if (best0 < 0)
        return 0;
    *i0 = best0;
    *i1 = best1;
    return 1;
}

void ensstats_break_times(const double *t_h, size_t n, const double *t_cut, int n_cut, double *total, double *onset,
                          double *by)
{
    double tot = 0, first = INFINITY;
    for (int k = 0; k < n_cut; k++)
        by[k] = 0;
    for (size_t i = 0; i < n; i++) {
        double t = t_h[i];
        if (!(t > 0))
            continue;
        tot += 1;
        if (t < first)
            first = t;
        for (int k = 0; k < n_cut; k++)
            if (t <= t_cut[k] + T_CUT_TOL)
                by[k] += 1;
    }
    *total = tot;
    *onset = isinf(first) ? NAN : first;
}

int ensstats_nearest_layer(double z, double a0, int n_z)
{
    if (!(z >= 0) || !(a0 > 0))
        return -1;
    double f = floor(z / a0 + 0.5);
    return f > n_z ? -1 : (int)f;
}
