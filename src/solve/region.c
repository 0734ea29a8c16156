/* region.c — box-restricted vector operations for the solvers (no physics);
 * deterministic reductions: per-plane partial sums added in plane order. */
#include "solve/region.h"

#include <math.h>
#include <string.h>

void region_init(region *R, const struct lattice *L, const int lo[3], const int hi[3])
{
    if (!lat_clip_box(L, lo, hi, R->lo, R->hi)) {
        for (int c = 0; c < 3; c++) {
            R->lo[c] = 0;
            R->hi[c] = -1;
        }
    }
    R->sx = L->sx;
    R->sy = L->sy;
    R->nodes = (size_t)(R->hi[0] - R->lo[0] + 1) * (R->hi[1] - R->lo[1] + 1) * (R->hi[2] - R->lo[2] + 1);
    if (R->hi[0] < R->lo[0])
        R->nodes = 0;
    R->n3 = 3 * L->n;
    R->tail = L->periodic && region_is_full(R, L) ? 2 : 0;
    /* the periods' gradient as a force per node of the seam plane (lattice_period_residual) */
    R->tail_w[0] = 1.0 / ((double)L->sy * L->sz);
    R->tail_w[1] = 1.0 / ((double)L->sx * L->sz);
}

static inline size_t seg_start(const region *R, int Y, int Z)
{
    return 3 * ((size_t)R->lo[0] + (size_t)R->sx * (Y + (size_t)R->sy * Z));
}
#define SEG_LEN(R) (3 * (size_t)((R)->hi[0] - (R)->lo[0] + 1))
#define PAR_IF(R) if ((R)->nodes > 8192)

double region_dot(const region *R, const double *a, const double *b)
{
    double ep[LAT_MAXROW];
    const size_t m = SEG_LEN(R);
#pragma omp parallel for schedule(static) PAR_IF(R)
    for (int Z = R->lo[2]; Z <= R->hi[2]; Z++) {
        double s = 0.0;
        for (int Y = R->lo[1]; Y <= R->hi[1]; Y++) {
            const size_t o = seg_start(R, Y, Z);
            const double *pa = a + o, *pb = b + o;
            double s4[4] = {0, 0, 0, 0};
            size_t t = 0;
            for (; t + 4 <= m; t += 4)
                for (int u = 0; u < 4; u++)
                    s4[u] += pa[t + u] * pb[t + u];
            for (; t < m; t++)
                s4[0] += pa[t] * pb[t];
            s += (s4[0] + s4[1]) + (s4[2] + s4[3]);
        }
        ep[Z] = s;
    }
    double s = 0.0;
    for (int Z = R->lo[2]; Z <= R->hi[2]; Z++)
        s += ep[Z];
    for (int k = 0; k < R->tail; k++)
        s += a[R->n3 + k] * b[R->n3 + k];
    return s;
}

void region_axpby(const region *R, double a, const double *x, double b, double *y)
{
    const size_t m = SEG_LEN(R);
#pragma omp parallel for schedule(static) PAR_IF(R)
    for (int Z = R->lo[2]; Z <= R->hi[2]; Z++)
        for (int Y = R->lo[1]; Y <= R->hi[1]; Y++) {
            const size_t o = seg_start(R, Y, Z);
            const double *px = x + o;
            double *py = y + o;
            for (size_t t = 0; t < m; t++)
                py[t] = a * px[t] + b * py[t];
        }
    for (int k = 0; k < R->tail; k++)
        y[R->n3 + k] = a * x[R->n3 + k] + b * y[R->n3 + k];
}

void region_xpty(const region *R, const double *x, double t_, const double *d, double *z)
{
    const size_t m = SEG_LEN(R);
#pragma omp parallel for schedule(static) PAR_IF(R)
    for (int Z = R->lo[2]; Z <= R->hi[2]; Z++)
        for (int Y = R->lo[1]; Y <= R->hi[1]; Y++) {
            const size_t o = seg_start(R, Y, Z);
            for (size_t t = 0; t < m; t++)
                z[o + t] = x[o + t] + t_ * d[o + t];
        }
    for (int k = 0; k < R->tail; k++)
        z[R->n3 + k] = x[R->n3 + k] + t_ * d[R->n3 + k];
}

void region_copy(const region *R, const double *x, double *y)
{
    const size_t m = SEG_LEN(R);
#pragma omp parallel for schedule(static) PAR_IF(R)
    for (int Z = R->lo[2]; Z <= R->hi[2]; Z++)
        for (int Y = R->lo[1]; Y <= R->hi[1]; Y++) {
            const size_t o = seg_start(R, Y, Z);
            memcpy(y + o, x + o, sizeof(double) * m);
        }
    for (int k = 0; k < R->tail; k++)
        y[R->n3 + k] = x[R->n3 + k];
}

double region_max_norm(const region *R, const double *g)
{
    double ep[LAT_MAXROW];
    const size_t m = SEG_LEN(R);
#pragma omp parallel for schedule(static) PAR_IF(R)
    for (int Z = R->lo[2]; Z <= R->hi[2]; Z++) {
        double mx = 0.0;
        for (int Y = R->lo[1]; Y <= R->hi[1]; Y++) {
            const double *p = g + seg_start(R, Y, Z);
            for (size_t t = 0; t < m; t += 3) {
                double f2 = p[t] * p[t] + p[t + 1] * p[t + 1] + p[t + 2] * p[t + 2];
                if (isnan(f2) || f2 > mx)
                    mx = f2;
            }
        }
        ep[Z] = mx;
    }
    double mx = 0.0;
    for (int Z = R->lo[2]; Z <= R->hi[2]; Z++)
        if (isnan(ep[Z]) || ep[Z] > mx)
            mx = ep[Z];
    for (int k = 0; k < R->tail; k++) {
        double f = R->tail_w[k] * g[R->n3 + k];
        if (isnan(f) || f * f > mx)
            mx = f * f;
    }
    return sqrt(mx);
}
