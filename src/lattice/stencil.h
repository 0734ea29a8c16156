/* stencil.h — the one neighbour rule of the spring lattice (Sec. II.A): which
 * spring slots exist, where the far end of a spring is, and its image shift across
 * a periodic seam (lattice.boundary_xy, docs/periodic.md). The kernels, the
 * multigrid, the fracture caches and the outputs all ask here; nothing else
 * re-derives "the far end is inside the lattice".
 *
 * Free (the paper's block): nodes 0..N per axis, a slot exists if its far end is
 * inside. Periodic in x and y: a row holds N_x nodes, node N_x is node 0, and a
 * spring that leaves the row re-enters at the other side with the image count
 * w = +-1: its vector is r_far - r_start + w_x L_x e_x + w_y L_y e_y, L_x and L_y
 * being the periods (two more unknowns after the 3n positions). z stays free. */
#ifndef DF_STENCIL_H
#define DF_STENCIL_H

#include <stddef.h>

#include "lattice/lattice.h"

/* The lattice's shape as the neighbour rule sees it (lattice_stencil(L)). */
typedef struct lat_stencil {
    int s[3];     /* nodes per axis */
    int periodic; /* 1: x and y wrap */
} lat_stencil;

lat_stencil lattice_stencil(const lattice *lat);

/* Start-node ranges [lo, hi] of the slots of direction d that exist. */
static inline void lat_st_dir_range(const lat_stencil *S, int d, int lo[3], int hi[3])
{
    const int *o = LAT_DIR[d];
    for (int c = 0; c < 3; c++) {
        if (S->periodic && c < 2) {
            lo[c] = 0;
            hi[c] = S->s[c] - 1;
            continue;
        }
        lo[c] = o[c] < 0 ? -o[c] : 0;
        hi[c] = S->s[c] - 1 - (o[c] > 0 ? o[c] : 0);
    }
}

/* The node one spring of direction d away from p, forward (sg = +1: p is the
 * start node) or backward (sg = -1: p is the far end, q the start). Returns 1 if it
 * exists; q is wrapped into the lattice and w[0], w[1] (may be NULL) count the
 * periods crossed in x and y (0 on free lattices): the spring vector from p to q
 * is x_q - x_p + w_x L_x e_x + w_y L_y e_y. */
static inline int lat_st_far(const lat_stencil *S, int d, int sg, const int p[3], int q[3], int w[2])
{
    int ok = 1;
    if (w)
        w[0] = w[1] = 0;
    for (int c = 0; c < 3; c++) {
        int v = p[c] + sg * LAT_DIR[d][c];
        if (S->periodic && c < 2) {
            int k = v >= S->s[c] ? 1 : v < 0 ? -1 : 0;
            v -= k * S->s[c];
            if (w)
                w[c] = k;
        } else if (v < 0 || v >= S->s[c])
            ok = 0;
        q[c] = v;
    }
    return ok;
}

/* The rule without wrapping, for the kernels that run on linear node offsets over
 * whole rows and planes (the K0 kernels, the free lattice's frozen-block product): 1 if
 * the row (Y + sg dY, Z + sg dZ), resp. the column X + sg dX, of direction d's
 * neighbour is inside the node array. Those kernels serve free lattices only; on
 * periodic ones the block product runs on lat_st_row_segs and the multigrid's fine
 * level is a block product (K0's blocks in reference mode). */
static inline int lat_st_row_inside(const lat_stencil *S, int d, int sg, int Y, int Z)
{
    const int Yn = Y + sg * LAT_DIR[d][1], Zn = Z + sg * LAT_DIR[d][2];
    return Yn >= 0 && Yn < S->s[1] && Zn >= 0 && Zn < S->s[2];
}
static inline int lat_st_col_inside(const lat_stencil *S, int d, int sg, int X)
{
    const int Xn = X + sg * LAT_DIR[d][0];
    return Xn >= 0 && Xn < S->s[0];
}

/* Coordinate v of a periodic axis of n nodes, wrapped into 0..n-1; *w gets the periods
 * crossed (floor(v / n), negative below 0). Windows and boxes carry unwrapped x, y
 * coordinates (lattice_window.c, fracture.c's clip_box). */
static inline int lat_st_wrap(int v, int n, int *w)
{
    const int k = v >= 0 ? v / n : -((-v + n - 1) / n);
    *w = k;
    return v - k * n;
}

/* 1 if no spring with an end in box [lo, hi] crosses a periodic seam (always on free
 * lattices): the box keeps one node off the seam's two sides in x and y, so the box
 * kernels, windows and caches need no wrap for it. */
static inline int lat_st_box_inside(const lat_stencil *S, const int lo[3], const int hi[3])
{
    return !S->periodic || (lo[0] >= 1 && lo[1] >= 1 && hi[0] <= S->s[0] - 2 && hi[1] <= S->s[1] - 2);
}

/* Node index of (X, Y, Z), X fastest (lattice_node). */
static inline size_t lat_st_node(const lat_stencil *S, int X, int Y, int Z)
{
    return (size_t)X + (size_t)S->s[0] * ((size_t)Y + (size_t)S->s[1] * (size_t)Z);
}

/* A run of slots of one direction in one row, X in [x0, x1], whose far ends all sit
 * at the node-index offset off with the same image count w. */
typedef struct lat_seg {
    int x0, x1;
    long off;
    int w[2];
} lat_seg;

/* The slots X in [x0, x1] of direction d in row (Y, Z) (existing slots: inside
 * lat_st_dir_range) as runs of one offset: one run on free lattices and for
 * directions without an x step; on periodic ones the last column of an x step
 * wraps to column 0 and is a run of its own. Returns the number of runs (0-2). */
static inline int lat_st_row_segs(const lat_stencil *S, int d, int Y, int Z, int x0, int x1, lat_seg seg[2])
{
    (void)Z; /* z never wraps */
    if (x0 > x1)
        return 0;
    const int *o = LAT_DIR[d];
    const long sx = S->s[0], sy = S->s[1];
    if (!S->periodic) {
        seg[0] = (lat_seg){x0, x1, o[0] + sx * (o[1] + sy * o[2]), {0, 0}};
        return 1;
    }
    int wy = 0, Yn = Y + o[1];
    if (Yn >= S->s[1])
        Yn -= S->s[1], wy = 1;
    else if (Yn < 0)
        Yn += S->s[1], wy = -1;
    const long offyz = sx * ((long)(Yn - Y) + sy * o[2]);
    int ns = 0;
    if (o[0] == 0) {
        seg[ns++] = (lat_seg){x0, x1, offyz, {0, wy}};
        return ns;
    }
    /* o[0] = +1 (every direction with an x step starts along +x) */
    int xe = x1 < S->s[0] - 2 ? x1 : S->s[0] - 2; /* far end inside the row */
    if (x0 <= xe)
        seg[ns++] = (lat_seg){x0, xe, offyz + 1, {0, wy}};
    if (x1 == S->s[0] - 1)
        seg[ns++] = (lat_seg){x1, x1, offyz + 1 - sx, {1, wy}}; /* X = N_x - 1 -> 0 */
    return ns;
}

#endif
