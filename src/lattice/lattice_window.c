/* lattice_window.c — the free lattice of one window of a periodic lattice, so
 * that a window may wrap across the seam and still be solved by the free
 * lattice's box kernels (boxnewton.c's Newton steps on box-local blocks).
 *
 * A window [lo, hi] is given in unwrapped node coordinates (x and y may run past
 * N - 1 or below 0). Its free lattice W holds the window grown by one ghost node
 * per side in x and y and, clipped to the lattice, in z: node (i, j, k) of W is node
 * (lo_x - 1 + i, lo_y - 1 + j, z0 + k) of P wrapped, at its unwrapped position
 * x_P + w_x L_x e_x + w_y L_y e_y (w: the periods crossed, L: the current periods).
 * Every spring of P with both ends in W is a spring of W, with the same rest length
 * (per direction and the start node's layer) and broken flag, and its vector is
 * the same vector, so the energy and forces of the window's nodes are P's. The
 * ghosts are the fixed nodes of the window solve; springs that leave W start or end
 * at a ghost and do not act on the window's nodes. The window's x and y widths must
 * be at most N - 2, so that no ghost is an image of a window node (lattice_window_fits). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lattice/bigmem.h"
#include "lattice/lattice_impl.h"

int lattice_window_fits(const lattice *P, const int lo[3], const int hi[3])
{
    if (!P->periodic)
        return 1;
    return hi[0] - lo[0] + 1 <= P->sx - 2 && hi[1] - lo[1] + 1 <= P->sy - 2 && hi[0] >= lo[0] && hi[1] >= lo[1];
}

/* Grow W's arrays to n nodes and sz layers (kept across windows; a window of the
 * same size or smaller reuses them). */
static int window_alloc(lattice *W, size_t n, int sz, df_error *e)
{
    if (n > W->cap_n) {
        bigmem_free(W->x);
        bigmem_free(W->broken);
        bigmem_free(W->alive);
        size_t cap = n + n / 2;
        W->x = bigmem_alloc(3 * cap * sizeof(double));
        W->broken = bigmem_alloc((size_t)LAT_NDIR * cap);
        W->alive = bigmem_alloc((size_t)LAT_NDIR * cap);
        W->cap_n = W->x && W->broken && W->alive ? cap : 0;
        if (!W->cap_n)
            return df_error_set(e, DF_EMEM, "lattice: out of memory (window of %zu nodes)", n);
    }
    if (sz > W->cap_z) {
        free(W->rest);
        free(W->theta);
        W->rest = malloc(sizeof(double) * LAT_NDIR * (size_t)sz);
        W->theta = malloc(sizeof(double) * (size_t)sz);
        W->cap_z = W->rest && W->theta ? sz : 0;
        if (!W->cap_z)
            return df_error_set(e, DF_EMEM, "lattice: out of memory (window of %d layers)", sz);
    }
    return DF_OK;
}

int lattice_window_load(lattice **Wp, const lattice *P, const int lo[3], const int hi[3], int wlo[3], int whi[3],
                        df_error *e)
{
    if (!P->periodic || !lattice_window_fits(P, lo, hi) || lo[2] < 0 || hi[2] > P->sz - 1 || lo[2] > hi[2])
        return df_error_set(e, DF_ENUM, "lattice: window [%d,%d]x[%d,%d]x[%d,%d] does not fit the periodic lattice",
                            lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]);
    lattice *W = *Wp;
    if (!W) {
        if (!(W = calloc(1, sizeof *W)))
            return df_error_set(e, DF_EMEM, "lattice: out of memory (window)");
        *Wp = W;
    }
    const int z0 = lo[2] > 0 ? lo[2] - 1 : 0, z1 = hi[2] < P->sz - 1 ? hi[2] + 1 : P->sz - 1;
    const int sx = hi[0] - lo[0] + 3, sy = hi[1] - lo[1] + 3, sz = z1 - z0 + 1;
    const size_t n = (size_t)sx * sy * sz;
    int rc = window_alloc(W, n, sz, e);
    if (rc)
        return rc;
    W->sx = sx, W->sy = sy, W->sz = sz;
    W->n = n;
    W->periodic = 0;
    W->st = (lat_stencil){{sx, sy, sz}, 0};
    W->ndof = 3 * n;
    W->theta_S = P->theta_S;
    W->kappa = P->kappa;
    W->exact_hessian = P->exact_hessian;
    W->broken_version = P->broken_version;
    for (int d = 0; d < LAT_NDIR; d++) {
        const int *o = LAT_DIR[d];
        W->k[d] = P->k[d];
        W->a0[d] = P->a0[d];
        W->off[d] = o[0] + (long)sx * (o[1] + (long)sy * o[2]);
        for (int Z = 0; Z < sz; Z++)
            W->rest[d * sz + Z] = P->rest[d * P->sz + z0 + Z];
    }
    for (int Z = 0; Z < sz; Z++)
        W->theta[Z] = P->theta[z0 + Z];
    const double Lx = P->x[3 * P->n], Ly = P->x[3 * P->n + 1];
    /* row by row: the runs of W's row that are contiguous in P (split where x wraps) are
     * copied whole, then the slots whose far end leaves W are cleared */
    for (int Z = 0; Z < sz; Z++)
        for (int j = 0; j < sy; j++) {
            int wy, wx;
            const int Y = lat_st_wrap(lo[1] - 1 + j, P->sy, &wy);
            const size_t a0 = lat_st_node(&W->st, 0, j, Z);
            for (int i = 0, X = lat_st_wrap(lo[0] - 1, P->sx, &wx); i < sx; X = 0, wx++) {
                const int len = sx - i < P->sx - X ? sx - i : P->sx - X;
                const size_t p0 = lat_st_node(&P->st, X, Y, z0 + Z);
                const double *xp = P->x + 3 * p0;
                double *xw = W->x + 3 * (a0 + (size_t)i);
                for (int k = 0; k < len; k++) {
                    xw[3 * k] = xp[3 * k] + wx * Lx;
                    xw[3 * k + 1] = xp[3 * k + 1] + wy * Ly;
                    xw[3 * k + 2] = xp[3 * k + 2];
                }
                for (int d = 0; d < LAT_NDIR; d++) {
                    memcpy(W->broken + (size_t)d * n + a0 + i, P->broken + (size_t)d * P->n + p0, (size_t)len);
                    memcpy(W->alive + (size_t)d * n + a0 + i, P->alive + (size_t)d * P->n + p0, (size_t)len);
                }
                i += len;
            }
            for (int d = 0; d < LAT_NDIR; d++) {
                const int *o = LAT_DIR[d]; /* o[0] is 0 or +1 */
                uint8_t *br = W->broken + (size_t)d * n + a0, *al = W->alive + (size_t)d * n + a0;
                if (j + o[1] < 0 || j + o[1] >= sy || Z + o[2] < 0 || Z + o[2] >= sz) {
                    memset(br, 0, (size_t)sx);
                    memset(al, 0, (size_t)sx);
                } else if (o[0])
                    br[sx - 1] = al[sx - 1] = 0;
            }
        }
    /* the counts are the free lattice's statistics; window solves do not read them */
    W->n_springs = W->n_broken = 0;
    wlo[0] = 1, wlo[1] = 1, wlo[2] = lo[2] - z0;
    whi[0] = sx - 2, whi[1] = sy - 2, whi[2] = hi[2] - z0;
    return DF_OK;
}

/* Window node k (X fastest over the window [lo, hi], unwrapped): its W node, its P node
 * and the periods crossed to reach it. */
static inline void window_node(const lattice *W, const lattice *P, const int lo[3], const int hi[3], size_t k, size_t *a,
                               size_t *p, int w[2])
{
    const int nx = hi[0] - lo[0] + 1, ny = hi[1] - lo[1] + 1, z0 = lo[2] > 0 ? lo[2] - 1 : 0;
    const int i = (int)(k % (size_t)nx), j = (int)(k / (size_t)nx % (size_t)ny), Z = lo[2] + (int)(k / ((size_t)nx * ny));
    const int X = lat_st_wrap(lo[0] + i, P->sx, &w[0]), Y = lat_st_wrap(lo[1] + j, P->sy, &w[1]);
    *a = lat_st_node(&W->st, i + 1, j + 1, Z - z0);
    *p = lat_st_node(&P->st, X, Y, Z);
}

void lattice_window_gather(const lattice *W, const lattice *P, const int lo[3], const int hi[3], const double *vP,
                           double *vW)
{
    for (size_t k = 0, n = lat_box_nodes(lo, hi); k < n; k++) {
        size_t a, p;
        int w[2];
        window_node(W, P, lo, hi, k, &a, &p, w);
        memcpy(vW + 3 * a, vP + 3 * p, 3 * sizeof(double));
    }
}

void lattice_window_store(const lattice *W, lattice *P, const int lo[3], const int hi[3], const double *gW, double *gP)
{
    const double Lx = P->x[3 * P->n], Ly = P->x[3 * P->n + 1];
    for (size_t k = 0, n = lat_box_nodes(lo, hi); k < n; k++) {
        size_t a, p;
        int w[2];
        window_node(W, P, lo, hi, k, &a, &p, w);
        P->x[3 * p] = W->x[3 * a] - w[0] * Lx;
        P->x[3 * p + 1] = W->x[3 * a + 1] - w[1] * Ly;
        P->x[3 * p + 2] = W->x[3 * a + 2];
        if (gW && gP)
            memcpy(gP + 3 * p, gW + 3 * a, 3 * sizeof(double));
    }
}
