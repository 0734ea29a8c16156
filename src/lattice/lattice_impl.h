/* lattice_impl.h — internal layout of the spring lattice, shared by the
 * lattice kernels and the solvers in src/solve (same owner). Structure of
 * arrays per direction: broken[d*n + node]; natural length per (d, layer Z)
 * (eq. eqna0 depends on Z only, because theta_L depends on z only). */
#ifndef DF_LATTICE_IMPL_H
#define DF_LATTICE_IMPL_H

#include "lattice/lattice.h"
#include "lattice/stencil.h"

#define LAT_MAXROW 1024 /* max nodes per X row (params allow N_x <= 1000) */

struct lattice {
    int sx, sy, sz;          /* nodes per axis (periodic x, y: N_x, N_y; else N + 1) */
    lat_stencil st;          /* the neighbour rule (stencil.h) */
    int periodic;            /* lattice.boundary_xy = periodic */
    size_t n;                /* nodes */
    size_t ndof;             /* unknowns: 3n positions, + the periods L_x, L_y (x[3n], x[3n+1]) if periodic */
    size_t n_springs;        /* valid slots */
    size_t n_broken;
    double k[LAT_NDIR];      /* stiffness per direction (k1 or k2) */
    double a0[LAT_NDIR];     /* a0 or sqrt2 a0 (a0 = 1) */
    long off[LAT_NDIR];      /* node-index offset of the far end */
    double *rest;            /* rest[d*sz + Z]: natural length of springs starting in layer Z */
    double *theta;           /* theta_L per layer (sz) */
    double theta_S, kappa;
    double *x;               /* positions, interleaved xyz, then the periods if periodic (ndof doubles) */
    uint8_t *broken;         /* per slot */
    uint8_t *alive;          /* per slot: 1 = valid and not broken (the masks of whole-plane kernel loops) */
    uint64_t broken_version; /* incremented by every break (for caches) */
    int exact_hessian;       /* 1: keep negative (1-a/l) of compressed springs in lattice_hess_vec */
    size_t cap_n;            /* window lattices (lattice_window.c): nodes allocated; 0 otherwise */
    int cap_z;               /* window lattices: layers allocated */
};

/* Start-node ranges of the slots of direction d that exist (stencil.h). */
static inline void lat_dir_range(const struct lattice *L, int d, int lo[3], int hi[3])
{
    lat_st_dir_range(&L->st, d, lo, hi);
}

/* Far node of slot sid (which must exist) and its image count w (NULL: not wanted). */
static inline size_t lat_slot_far(const struct lattice *L, size_t sid, int w[2])
{
    const int d = (int)(sid / L->n);
    const size_t i = sid % L->n;
    if (!L->periodic) {
        if (w)
            w[0] = w[1] = 0;
        return (size_t)((long)i + L->off[d]);
    }
    int p[3] = {(int)(i % L->sx), (int)((i / L->sx) % L->sy), (int)(i / ((size_t)L->sx * L->sy))}, q[3], ww[2];
    lat_st_far(&L->st, d, 1, p, q, ww);
    if (w)
        w[0] = ww[0], w[1] = ww[1];
    return lat_st_node(&L->st, q[0], q[1], q[2]);
}

/* Kernel operations of the plane/direction driver. */
typedef enum { LAT_OP_GRAD = 0, LAT_OP_HESS = 1, LAT_OP_K0 = 2, LAT_OP_BLK = 3 } lat_op;

/* Matrix-free driver over springs with at least one end in box [lo,hi]
 * (already clipped). GRAD: y = dE/dr at x (returns energy of those springs).
 * HESS: y = H(x) v with the spring Hessian k[(1-a/l)_+ (I - nn^T) + nn^T].
 * K0: y = K0 v, the reference stiffness k n0 n0^T (undeformed lattice).
 * y is zeroed on the box grown by one node and accumulated there; only the
 * box entries are meaningful. Plane-coloured scatter: deterministic for any
 * thread count. */
double lat_kernel(const struct lattice *L, lat_op op, const double *x, const double *v, double *y, const int lo[3],
                  const int hi[3]);

/* y = B v on box [lo,hi] as lat_kernel's HESS, with the Hessian frozen as the blocks G
 * of lattice_hess_blocks(_box) (no square root or division per product). */
void lat_kernel_blocks(const struct lattice *L, const float *G, const double *v, double *y, const int lo[3],
                       const int hi[3]);

/* Box-local by-component vectors for window solves: the box [lo,hi] grown by one
 * ghost node per side, X fastest; component c of node (X,Y,Z) at
 * c * len + (X - lo0 + 1) + bx ((Y - lo1 + 1) + by (Z - lo2 + 1)), bx = hi0 - lo0 + 3 ...
 * (len = lat_box_len). Ghost entries of an input stand for the fixed nodes outside
 * the box and must be zero. */
size_t lat_box_len(const int lo[3], const int hi[3]);
/* Box-local index of node (X,Y,Z), lo - 1 <= X,Y,Z <= hi + 1 (the ghosts included). */
static inline size_t lat_box_index(const int lo[3], const int hi[3], int X, int Y, int Z)
{
    return (size_t)(X - lo[0] + 1) +
           (size_t)(hi[0] - lo[0] + 3) * ((size_t)(Y - lo[1] + 1) + (size_t)(hi[1] - lo[1] + 3) * (size_t)(Z - lo[2] + 1));
}
/* The window Hessian's blocks in the box-local layout, broken springs zeroed:
 * Gb[(LAT_HB d + c) len + l] for the spring of direction d from box index l, zero
 * in the ghost columns between the rows of a plane's run (lat_kernel_blocks_box
 * reads whole runs); slots outside the runs are neither written nor read. Free
 * lattices only. lat_box_block_floats floats. */
size_t lat_box_block_floats(const int lo[3], const int hi[3]);
void lattice_hess_blocks_boxlocal(const struct lattice *L, const double *x, float *Gb, const int lo[3], const int hi[3]);
/* y = B u on the box nodes with the blocks Gb of lattice_hess_blocks_boxlocal, single
 * precision throughout (the inner CG of a window Newton step). One loop per plane
 * and direction over whole padded rows (the ghost columns between them have zero
 * blocks): long unit-stride loops that vectorise, where a window's rows of 13-17
 * nodes left most of the work to the scalar remainder. tmp: lat_box_tmp_floats
 * floats. Ghost entries of y are written and meaningless. Serial; the same bits at
 * any thread count. */
size_t lat_box_tmp_floats(const int lo[3], const int hi[3]);
void lat_kernel_blocks_box(const struct lattice *L, const float *Gb, const float *u, float *y, float *tmp,
                           const int lo[3], const int hi[3]);

/* The kernels below run on linear node offsets over whole rows and planes (the
 * multigrid's fine level on free lattices): free lattices only (stencil.h,
 * lat_st_row_inside); lat_kernel, lat_kernel_blocks and lattice_block_residual(_dof)
 * serve periodic ones too. */
/* y = K0 u (reference stiffness), gather form, full lattice. */
void lat_k0_apply(const struct lattice *L, const double *u, double *y);
/* y = r - K0 u in one pass (r = NULL: y = K0 u); y must not alias r or u. */
void lat_k0_residual(const struct lattice *L, const double *r, const double *u, double *y);
void lat_k0_residual_f(const struct lattice *L, const float *r, const float *u, float *y);
/* The same on vectors stored by component (y[c*n + i]), the multigrid's fine level. */
void lat_k0_residual_soa(const struct lattice *L, const float *r, const float *u, float *y);

/* Windows of a periodic lattice P as free lattices (lattice_window.c): a window
 * [lo, hi] in unwrapped node coordinates (x, y may pass the seam; z inside P) and its
 * free lattice W: the window and one ghost node per side (clipped in z), at unwrapped
 * positions, with P's rest lengths and broken flags (lattice_window_fits, lattice.h,
 * says which windows have one). lattice_window_load builds *W (allocated on first use, grown as needed, freed by
 * lattice_free) and gives the window's box in W coordinates [wlo, whi];
 * lattice_window_gather copies 3-vectors of the window nodes from P's layout to W's;
 * lattice_window_store writes the window nodes' positions back to P (wrapped) and,
 * if gW and gP are given, their 3-vectors gW into gP. */
int lattice_window_load(struct lattice **W, const struct lattice *P, const int lo[3], const int hi[3], int wlo[3],
                        int whi[3], df_error *e);
void lattice_window_gather(const struct lattice *W, const struct lattice *P, const int lo[3], const int hi[3],
                           const double *vP, double *vW);
void lattice_window_store(const struct lattice *W, struct lattice *P, const int lo[3], const int hi[3], const double *gW,
                          double *gP);

/* Clip a box to the lattice; returns 0 if empty. */
int lat_clip_box(const struct lattice *L, const int lo[3], const int hi[3], int clo[3], int chi[3]);

#endif
