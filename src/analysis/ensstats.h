/* ensstats.h — statistics for comparing two ensembles of runs (`dryfrac compare`):
 * the per-member metrics computed from a run's outputs (breaks over time, the final
 * per-layer counts, crack depth, the power-law exponent of the counts vs depth), the
 * per-metric comparison of two samples (means, standard errors, z score, verdict),
 * and the chi^2 test of a whole layer profile with its p-value. Pure computations on
 * arrays: no files (src/cli/cmd_compare.c reads the runs). */
#ifndef DF_ENSSTATS_H
#define DF_ENSSTATS_H

#include <stddef.h>

#include "core/error.h"

/* |z| above this many combined standard errors is a difference */
#define ENSSTATS_Z_LIMIT 2.0
/* chi^2 profile test: a p-value below this is a difference */
#define ENSSTATS_P_LIMIT 0.05
/* crack depth: the deepest layer holding at least this fraction of the largest layer's count */
#define ENSSTATS_DEPTH_FRAC 0.05
/* Fig. crack_d's power-law fit: from the peak down to the deepest layer holding at least this
 * fraction of the peak's count (ensstats_peak_range; the single run's and the ensemble's) */
#define ENSSTATS_FIT_FRAC 0.1

/* One metric of two samples A and B. NaN entries of a sample are left out (a member
 * for which the metric is undefined, e.g. the onset time of a run without breaks). */
typedef struct ensstats_row {
    int n_a, n_b;          /* members with a value */
    double mean_a, sem_a;  /* sem = sample std (n-1) / sqrt(n), exactly 0 for equal values; for a
                            * single value the other side's sample std (pooled); NaN for n = 0 */
    double mean_b, sem_b;
    double diff;           /* mean_b - mean_a */
    double z;              /* diff / sqrt(sem_a^2 + sem_b^2); 0 if both sems and diff are 0, +-inf if only
                            * the sems are 0; NaN if a sample is empty */
    int ok;                /* |z| <= ENSSTATS_Z_LIMIT, or both samples empty (undefined in both);
                            * 0 for two single values (z NaN) */
    int pooled;            /* 1: sem_a, 2: sem_b taken from the other side's spread (n = 1) */
} ensstats_row;

/* Mean and standard error of the mean of the non-NaN entries of x[0..n); returns their
 * count. The sem is NaN for one entry, exactly 0 when all entries are equal. */
int ensstats_mean_sem(const double *x, int n, double *mean, double *sem);

/* Compare samples a[0..na) and b[0..nb) (NaN entries skipped). */
void ensstats_compare(const double *a, int na, const double *b, int nb, ensstats_row *r);

/* Regularized upper incomplete gamma function Q(a, x) = Gamma(a, x) / Gamma(a), a > 0,
 * x >= 0 (series for x < a + 1, Lentz continued fraction otherwise). DF_ENUM if the
 * arguments are invalid or the expansion does not converge. */
int ensstats_gammq(double a, double x, double *q, df_error *e);

/* p-value of chi2 with dof degrees of freedom: Q(dof/2, chi2/2); 1 for dof = 0. */
int ensstats_chi2_p(double chi2, int dof, double *p, df_error *e);

/* chi^2 of a profile: sum over rows with both samples non-empty and sem_a^2 + sem_b^2 > 0
 * of diff^2 / (sem_a^2 + sem_b^2); *dof = the number of such rows. */
void ensstats_profile_chi2(const ensstats_row *rows, int n, double *chi2, int *dof);

/* Crack depth of one final profile (layers in order of depth z[i], counts cum[i]): z of
 * the deepest layer with cum >= frac * max(cum); NaN if every count is 0 (or n = 0). */
double ensstats_crack_depth(const double *z, const double *cum, int n, double frac);

/* The fit range of Fig. crack_d (layers in order of depth, layer 0 the surface, z = 0):
 * *i_peak the layer i >= 1 of the largest count (the shallowest on ties), *i_end the
 * deepest layer at or below it whose count is >= frac times the peak's. Returns 0 (and
 * leaves both unset) if no layer i >= 1 holds a positive count. */
int ensstats_peak_range(const double *cum, int n, double frac, int *i_peak, int *i_end);

/* The power-law fit ens_fit_power (src/sim/ensemble.h) has this signature; passed in so
 * that this module does not depend on the layer above it. */
typedef int (*ensstats_fit_fn)(const double *z, const double *y, int n, double *A, double *b, double *b_se);

/* Exponent alpha of cum ~ z^alpha: least squares of log(cum) vs log(z) over the layers with
 * zmin <= z <= zmax and cum > 0 (z > 0). *alpha = NaN when fewer than 3 layers qualify or
 * the fit fails (still DF_OK: the metric is undefined for this member); *n_used the layers
 * used. DF_EMEM on allocation failure. */
int ensstats_alpha(const double *z, const double *cum, int n, double zmin, double zmax, ensstats_fit_fn fit,
                   double *alpha, int *n_used, df_error *e);

/* Local slope d ln cum / d ln z of one final profile (layers in order of depth), centred
 * on layer i: ln(cum[i+1] / cum[i-1]) / ln(z[i+1] / z[i-1]); NaN at the ends and where
 * a count is 0 or z[i-1] <= 0. For cum = A z^alpha it is alpha at every layer. */
void ensstats_local_slope(const double *z, const double *cum, int n, double *slope);

/* Where a (mean) local-slope profile is constant: the longest run of consecutive layers
 * i0..i1 with z >= zmin, at least min_layers long, no NaN, whose slopes all lie in a band
 * of width 2 tol (max - min <= 2 tol); the shallowest such run on ties. Returns 1 and
 * sets *i0, *i1, or 0 if there is none. */
int ensstats_plateau(const double *z, const double *slope, int n, double zmin, double tol, int min_layers, int *i0,
                     int *i1);

/* Break-time metrics from the t_h of every row of cracks.tsv: *total = rows with t_h > 0
 * (the initial breaks at t_h = 0 excluded), *onset = the smallest t_h > 0 (NaN if none),
 * by[k] = rows with 0 < t_h <= t_cut[k] (times are compared with a 1e-6 h tolerance:
 * cracks.tsv holds t_h to 10 significant digits). */
void ensstats_break_times(const double *t_h, size_t n, const double *t_cut, int n_cut, double *total, double *onset,
                          double *by);

/* The layer nearest to depth z on a lattice of spacing a0 with layers 0..n_z: round(z / a0),
 * or -1 if z is negative or deeper than the last layer by more than a0/2. */
int ensstats_nearest_layer(double z, double a0, int n_z);

#endif
