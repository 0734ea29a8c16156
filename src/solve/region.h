/* region.h — vector operations restricted to a box of lattice nodes (the free
 * nodes of a solve), over contiguous X segments, with per-plane partial sums
 * added serially so every reduction is identical for any thread count. */
#ifndef DF_REGION_H
#define DF_REGION_H

#include "lattice/lattice_impl.h"

typedef struct region {
    int lo[3], hi[3]; /* clipped, inclusive */
    int sx, sy;       /* lattice node counts in x, y */
    size_t nodes;     /* nodes in the box */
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
/* max over box nodes of the Euclidean norm of the 3-vector (NaN propagates) */
double region_max_norm(const region *R, const double *g);

#endif
