/* region.h — vector operations restricted to a box of lattice nodes (the free
 * nodes of a solve), over contiguous X segments, with per-plane partial sums
 * added serially so every reduction is identical for any thread count. On a
 * periodic lattice the whole-lattice region also holds the two periods (the
 * "tail" x[3n], x[3n+1]): vectors are n_dof long there; partial regions keep the
 * periods fixed (3n, only box entries touched). */
#ifndef DF_REGION_H
#define DF_REGION_H

#include "lattice/lattice_impl.h"

typedef struct region {
    int lo[3], hi[3]; /* clipped, inclusive */
    int sx, sy;       /* lattice node counts in x, y */
    size_t nodes;     /* nodes in the box */
    int tail;         /* unknowns after the 3n positions in the region: 2 (the periods) or 0 */
    size_t n3;        /* 3n: where the tail starts */
    double tail_w[2]; /* region_max_norm weighs the tail entries by these (lattice_period_residual) */
} region;

void region_init(region *R, const struct lattice *L, const int lo[3], const int hi[3]);
/* 1 if the region is the whole lattice. */
static inline int region_is_full(const region *R, const struct lattice *L)
{
    return R->lo[0] == 0 && R->lo[1] == 0 && R->lo[2] == 0 && R->hi[0] == L->sx - 1 && R->hi[1] == L->sy - 1 &&
           R->hi[2] == L->sz - 1;
}
double region_dot(const region *R, const double *a, const double *b);
/* y = a*x + b*y on the box */
void region_axpby(const region *R, double a, const double *x, double b, double *y);
/* z = x + t*d */
void region_xpty(const region *R, const double *x, double t, const double *d, double *z);
void region_copy(const region *R, const double *x, double *y);
/* max over box nodes of the Euclidean norm of the 3-vector, and of tail_w |tail|
 * (NaN propagates) */
double region_max_norm(const region *R, const double *g);

#endif
