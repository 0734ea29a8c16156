/* mg.c — geometric multigrid preconditioner for the spring lattice: the
 * reference stiffness K0 = sum_springs k n0 n0^T (eq. 3 linearised at the
 * undeformed lattice, broken springs removed), Galerkin coarse operators
 * A_{l+1} = P^T A_l P (trilinear P, 27-point 3x3-block stencils, each row
 * gathered independently so incremental row rebuilds equal a full build bit
 * for bit), block l1-Jacobi smoothing, dense Cholesky on the coarsest grid.
 * Fine-level vectors are single precision by component (v[c*n + i]: contiguous
 * rows, so the K0 and block kernels vectorise), coarse levels node by node; a
 * coarse row equal to its position class's template row reads that shared row.
 * Geometry mode (mg_rebuild_current): the fine level is instead the
 * Gauss-Newton spring Hessian at the positions of the rebuild, stored per spring
 * (4 floats: c1 and w of the block c1 I + w w^T), and level 1 is its Galerkin
 * product accumulated in double. On a cracked lattice the spring directions drift
 * away from n0 and K0 becomes a poor model of the Hessian (measured at 50^3, 97 h:
 * 22 -> 11.5 inner PCG iterations).
 * Periodic lattices (x, y wrap; docs/periodic.md): the operator is the positions'
 * block at fixed periods (the Newton step preconditions the periods apart). A
 * periodic axis coarsens to ceil(s/2) nodes, so the period stays whole (w1a), and
 * keeps >= 3; stencils, transfers and the coarsest assembly wrap through lv_step;
 * the fine level is a block product (K0's blocks in reference mode) and level 1 is
 * gathered from the fine rows like the coarser levels; the coarsest grid's null
 * space is the three translations. */
#include "solve/mg.h"

#include "lattice/bigmem.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MG_MAXLEV 12
/* smallest level whose loops run in parallel: below it a fork/join costs more than
 * the loop (level 2 of 50^3, 2744 nodes, ran serial at 4096 while the other core spun) */
#define MG_PAR_MIN 1000
#define NB 27
#define BS 9
#define CENTRE 13
#define GW LAT_HB /* floats per slot of the geometry-mode fine level: c1, w (3), lattice.h's blocks */
#define TCLASSES 343 /* position classes of a level's rows: 7 per axis (tclass) */
/* fixed point of the geometry-mode level-1 sums: 2^40 per unit. An entry sums at most
 * a few thousand terms of magnitude <= 2 (k <= 1 in lattice units), far below 2^23;
 * the resolution 1e-12 is far below the single precision the rows are stored in. */
#define MG_FIX 1099511627776.0
#define MG_FIX_INV (1.0 / MG_FIX)

typedef struct mg_level {
    int s[3];
    size_t n;
    int cz[3];    /* axis coarsened between this level and the next */
    int per[3];   /* axis periodic (x, y of a periodic lattice): node s is node 0, stencils wrap */
    int pw[3];    /* periodic, coarsened, and s even: the transfer wraps (fine s-1 lies between
                   * coarse s/2-1 and coarse 0) */
    float *A;     /* levels >= 1: NB blocks of BS per node (single precision: preconditioner only) */
    const float **row; /* levels >= 1: where row I's stencil is read: A + I*NB*BS, or a
                        * shared template row of T while the row equals its class's */
    float *T;     /* levels >= 1: one row per position class (template build) */
    float *Dinv;  /* BS per node */
    float *r, *z, *t; /* V-cycle vectors (single precision: a preconditioner) */
    uint8_t *mark;
    size_t *list;
    size_t nlist;
} mg_level;

struct mg_hier {
    int nlev;
    mg_level lv[MG_MAXLEV];
    int nc;
    double *C, *cb; /* coarsest Cholesky factor (nc x nc), rhs buffer */
    double *Q;      /* 6 orthonormal rigid-body modes of the coarsest grid (6 x nc) */
    int nq;
    uint8_t *bflags;
    size_t nslots;
    uint64_t version;
    int built;
    double kscale;
    double Kd[LAT_NDIR][BS]; /* k n0 n0^T per direction */
    int kd_n[LAT_NDIR], kd_e[LAT_NDIR][4]; /* its nonzero entries */
    double kd_v[LAT_NDIR][4];
    float ud_v[LAT_NDIR][4]; /* the same entries of n0 n0^T without k (1 or +-1/2) */
    float *M1, *M2;          /* level 1: k1 and k2 parts of P^T K0 P (exact dyadic sums) */
    /* scatter tables per direction and parity of the spring's start node: coarse
     * nodes touched (offset from the base node), block offsets and weights of pairs */
    int st_n[LAT_NDIR][8];
    long st_joff[LAT_NDIR][8][8];
    unsigned char st_oc[LAT_NDIR][8][8][8];
    float st_c[LAT_NDIR][8][8][8];
    double k1, k2;
    long rows_rebuilt;
    struct axis_tab *tab[MG_MAXLEV]; /* 3 per level (transfer to the next level) */
    int nu;
    double shift_rel, l1, omega;
    int project;
    int no_template; /* 1: first builds by full_build (tests, benchmarks) */
    int geo;     /* 1: fine level = Gauss-Newton Hessian frozen at the last mg_rebuild_current */
    float *G;    /* geometry mode: per slot (c1, w): block c1 I + w w^T, every valid slot */
    int64_t *A1g; /* geometry mode: level-1 Galerkin product of the intact G blocks, in fixed
                   * point (MG_FIX): sums exact, so the same in any order or grouping of
                   * updates, and the hierarchy a function of (xg, restg, broken set) */
    double *xg, *restg; /* geometry mode: the positions and rest lengths G was built at */
    /* periodic full builds: the fine rows of three fine planes (plane fz in slot fz % 3),
     * so that level 1 computes each fine row once, not once per coarse row that gathers
     * it (27/8 times); fc_on only inside full_build's level-1 pass */
    double *fc_B;
    uint32_t *fc_mask;
    int fc_z[3], fc_on;
};

/* Per-axis transfer tables of level l (fine) -> l+1: for fine index f its coarse
 * supports (1 or 2) and weights; for coarse index I its fine neighbourhood. */
typedef struct axis_tab {
    int ns[LAT_MAXROW], si[LAT_MAXROW][2];
    double sw[LAT_MAXROW][2];
    int nn[LAT_MAXROW], ni[LAT_MAXROW][3]; /* fine neighbourhood of coarse I: nn indices (ascending but
                                            * where a periodic axis wraps) */
    double nw[LAT_MAXROW][3];
} axis_tab;

static void axis_table(const mg_level *F, const mg_level *C, int c, struct axis_tab *t);

static inline size_t lvnode(const mg_level *v, int X, int Y, int Z) { return (size_t)X + (size_t)v->s[0] * (Y + (size_t)v->s[1] * Z); }
static inline void lvxyz(const mg_level *v, size_t i, int p[3])
{
    p[0] = (int)(i % v->s[0]);
    p[1] = (int)((i / v->s[0]) % v->s[1]);
    p[2] = (int)(i / ((size_t)v->s[0] * v->s[1]));
}

/* 1-D trilinear weight of fine index f for coarse index I */
static inline double w1(int f, int I, int cz)
{
    if (!cz)
        return f == I ? 1.0 : 0.0;
    int d = f - 2 * I;
    return d == 0 ? 1.0 : (d == 1 || d == -1) ? 0.5 : 0.0;
}
/* coarse indices supporting fine index f */
static inline int supp1(int f, int cz, int out[2])
{
    if (!cz) {
        out[0] = f;
        return 1;
    }
    if (f % 2 == 0) {
        out[0] = f / 2;
        return 1;
    }
    out[0] = (f - 1) / 2;
    out[1] = (f + 1) / 2;
    return 2;
}

/* The same on axis c of level F, periodic axes included. Coarsening of a periodic axis
 * of s nodes (mg_create): coarse node I at fine 2I, I = 0..ceil(s/2)-1, so the period
 * stays whole: s even, s/2 coarse cells of two fine ones, and the last fine node s-1
 * lies between coarse s/2-1 and coarse 0 (pw: the transfer wraps); s odd, (s+1)/2
 * coarse nodes, the last one at fine s-1, one fine cell from coarse 0 across the seam:
 * no fine node needs a wrap and the weights are the free axis's (the coarse operator
 * wraps, from the fine springs across the seam). */
static inline double w1a(const mg_level *F, int c, int f, int I)
{
    if (!F->pw[c])
        return w1(f, I, F->cz[c]);
    const int s = F->s[c];
    int d = f - 2 * I;
    d = d > s / 2 ? d - s : d < -s / 2 ? d + s : d;
    return d == 0 ? 1.0 : (d == 1 || d == -1) ? 0.5 : 0.0;
}
static inline int supp1a(const mg_level *F, int c, int f, int out[2])
{
    const int ns = supp1(f, F->cz[c], out);
    if (F->pw[c] && ns == 2 && out[1] == F->s[c] / 2)
        out[1] = 0; /* fine s-1: coarse s/2 is coarse 0 */
    return ns;
}

/* Index X + o on axis c of level v: wrapped on a periodic axis, -1 outside a free one
 * (the one wrap of the coarse stencils, transfers and the coarsest assembly) */
static inline int lv_step(const mg_level *v, int c, int X, int o)
{
    int q = X + o;
    if (v->per[c])
        return q < 0 ? q + v->s[c] : q >= v->s[c] ? q - v->s[c] : q;
    return q >= 0 && q < v->s[c] ? q : -1;
}
/* Offset from coarse index P to coarse index J on axis c of level v, -1..1 (periodic
 * axes keep >= 3 nodes, so the wrapped offset is unambiguous) */
static inline int lv_off(const mg_level *v, int c, int J, int P)
{
    int o = J - P;
    if (v->per[c])
        o = o > 1 ? o - v->s[c] : o < -1 ? o + v->s[c] : o;
    return o;
}

static int offset_index(int ox, int oy, int oz) { return (ox + 1) + 3 * (oy + 1) + 9 * (oz + 1); }

static inline void geo_block(const mg_hier *h, size_t slot, double B[BS]);

/* Row of the fine reference stiffness K0 at node (X,Y,Z): blocks per offset
 * (intact = 1: as if no spring were broken). */
static uint32_t fine_row(const mg_hier *h, const struct lattice *L, const int p[3], int intact, double B[NB][BS])
{
    memset(B, 0, sizeof(double) * NB * BS);
    uint32_t mask = 1u << CENTRE;
    size_t i = (size_t)p[0] + (size_t)L->sx * (p[1] + (size_t)L->sy * p[2]);
    for (int d = 0; d < LAT_NDIR; d++)
        for (int sg = 1; sg >= -1; sg -= 2) {
            const int *o = LAT_DIR[d];
            int q[3];
            if (!lat_st_far(&L->st, d, sg, p, q, NULL))
                continue;
            size_t j = (size_t)q[0] + (size_t)L->sx * (q[1] + (size_t)L->sy * q[2]);
            size_t slot = (size_t)d * L->n + (sg > 0 ? i : j);
            if (!intact && L->broken[slot])
                continue;
            int oi = offset_index(sg * o[0], sg * o[1], sg * o[2]);
            const double *Kd = h->Kd[d];
            double Bg[BS];
            if (h->geo) { /* periodic lattices gather level 1 from these rows (build_row_d) */
                geo_block(h, slot, Bg);
                Kd = Bg;
            }
            for (int e = 0; e < BS; e++) {
                B[oi][e] -= Kd[e];
                B[CENTRE][e] += Kd[e];
            }
            mask |= 1u << oi;
        }
    return mask;
}

static void make_dinv(const mg_hier *h, const double *row /* NB*BS */, double kscale, float *Dinv)
{
    double D[BS];
    memcpy(D, row + CENTRE * BS, sizeof D);
    for (int r = 0; r < 3; r++) {
        double sum = 0.0;
        for (int o = 0; o < NB && h->l1 != 0.0; o++)
            if (o != CENTRE)
                for (int c = 0; c < 3; c++)
                    sum += fabs(row[o * BS + 3 * r + c]);
        D[4 * r] += h->l1 * sum + 1e-10 * kscale; /* l1-Jacobi; tiny shift for floppy nodes */
    }
    double c00 = D[4] * D[8] - D[5] * D[7], c01 = D[5] * D[6] - D[3] * D[8], c02 = D[3] * D[7] - D[4] * D[6];
    double det = D[0] * c00 + D[1] * c01 + D[2] * c02;
    if (!(fabs(det) > 1e-300)) {
        memset(Dinv, 0, sizeof(float) * BS);
        for (int r = 0; r < 3; r++)
            Dinv[4 * r] = D[4 * r] > 0 ? 1.0 / D[4 * r] : 0.0;
        return;
    }
    double id = h->omega / det;
    Dinv[0] = c00 * id;
    Dinv[1] = (D[2] * D[7] - D[1] * D[8]) * id;
    Dinv[2] = (D[1] * D[5] - D[2] * D[4]) * id;
    Dinv[3] = c01 * id;
    Dinv[4] = (D[0] * D[8] - D[2] * D[6]) * id;
    Dinv[5] = (D[2] * D[3] - D[0] * D[5]) * id;
    Dinv[6] = c02 * id;
    Dinv[7] = (D[1] * D[6] - D[0] * D[7]) * id;
    Dinv[8] = (D[0] * D[4] - D[1] * D[3]) * id;
}

/* Smoother block of fine node i: the diagonal block of K0, the sum of k n0 n0^T
 * over its intact incident springs (fixed order); in geometry mode the sum of
 * their frozen Hessian blocks. intact = 1 (reference mode): as if no spring were
 * broken (the template build). */
static void level0_dinv(mg_hier *h, const struct lattice *L, size_t i, int intact)
{
    int p[3];
    lvxyz(&h->lv[0], i, p);
    double row[NB * BS];
    double *D = row + CENTRE * BS;
    memset(D, 0, sizeof(double) * BS);
    for (int d = 0; d < LAT_NDIR; d++)
        for (int sg = 1; sg >= -1; sg -= 2) {
            int q[3];
            if (!lat_st_far(&L->st, d, sg, p, q, NULL))
                continue;
            /* the start node q of a spring that ends at i (i - off[d] on free lattices) */
            size_t slot = (size_t)d * L->n + (sg > 0 ? i : lat_st_node(&L->st, q[0], q[1], q[2]));
            if (!intact && L->broken[slot])
                continue;
            double B[BS];
            const double *Bd = h->Kd[d];
            if (h->geo) {
                geo_block(h, slot, B);
                Bd = B;
            }
            for (int e = 0; e < BS; e++)
                D[e] += Bd[e];
        }
    if (h->l1 != 0.0 && !h->geo) { /* l1-Jacobi needs the whole row (K0 only) */
        double B[NB][BS];
        fine_row(h, L, p, intact, B);
        memcpy(row, B, sizeof row);
    }
    make_dinv(h, row, h->kscale, h->lv[0].Dinv + BS * i);
}

/* Level 1 = P^T K0 P accumulated spring by spring, separately for the k1 (n.n.)
 * and k2 (n.n.n.) families: every term c_J c_K n0 n0^T is a dyadic rational
 * (trilinear weights are multiples of 1/8, n0 n0^T entries 1 or +-1/2), so the
 * single-precision sums are exact and independent of order. A break subtracts
 * its term exactly: the incremental result equals a fresh build bit for bit. */
/* coarse base node of fine index p along an axis */
static inline int base1(int p, int cz) { return cz ? p >> 1 : p; }

/* Tables: for a spring of direction d from fine node p (parity par), the coarse
 * nodes J with c_J = w_qJ - w_pJ != 0, as offsets from the base node of p. */
static void scatter_tables(mg_hier *h)
{
    mg_level *F = &h->lv[0], *C = &h->lv[1];
    for (int d = 0; d < LAT_NDIR; d++)
        for (int par = 0; par < 8; par++) {
            int p[3], q[3], bs[3], jl[3], jh[3];
            for (int c = 0; c < 3; c++) {
                p[c] = 4 + (F->cz[c] ? (par >> c) & 1 : 0);
                q[c] = p[c] + LAT_DIR[d][c];
                bs[c] = base1(p[c], F->cz[c]);
                int a[2], b[2];
                int na = supp1(p[c], F->cz[c], a), nb = supp1(q[c], F->cz[c], b);
                jl[c] = a[0] < b[0] ? a[0] : b[0];
                jh[c] = a[na - 1] > b[nb - 1] ? a[na - 1] : b[nb - 1];
            }
            int nu = 0, Jc[8][3];
            float cw[8];
            for (int Jz = jl[2]; Jz <= jh[2]; Jz++)
                for (int Jy = jl[1]; Jy <= jh[1]; Jy++)
                    for (int Jx = jl[0]; Jx <= jh[0]; Jx++) {
                        double wq = w1(q[0], Jx, F->cz[0]) * w1(q[1], Jy, F->cz[1]) * w1(q[2], Jz, F->cz[2]);
                        double wp = w1(p[0], Jx, F->cz[0]) * w1(p[1], Jy, F->cz[1]) * w1(p[2], Jz, F->cz[2]);
                        if (wq - wp != 0.0 && nu < 8) {
                            Jc[nu][0] = Jx;
                            Jc[nu][1] = Jy;
                            Jc[nu][2] = Jz;
                            cw[nu++] = (float)(wq - wp);
                        }
                    }
            h->st_n[d][par] = nu;
            for (int a = 0; a < nu; a++) {
                h->st_joff[d][par][a] =
                    (Jc[a][0] - bs[0]) + (long)C->s[0] * ((Jc[a][1] - bs[1]) + (long)C->s[1] * (Jc[a][2] - bs[2]));
                for (int b = 0; b < nu; b++) {
                    h->st_oc[d][par][a][b] =
                        (unsigned char)offset_index(Jc[b][0] - Jc[a][0], Jc[b][1] - Jc[a][1], Jc[b][2] - Jc[a][2]);
                    h->st_c[d][par][a][b] = cw[a] * cw[b]; /* exact: multiples of 1/64 */
                }
            }
        }
}

/* Level 1 = P^T K0 P accumulated spring by spring, separately for the k1 (n.n.)
 * and k2 (n.n.n.) families: every term c_J c_K n0 n0^T is a dyadic rational
 * (trilinear weights are multiples of 1/8, n0 n0^T entries 1 or +-1/2), so the
 * single-precision sums are exact and independent of order. A break subtracts
 * its term exactly: the incremental result equals a fresh build bit for bit.
 * Adds the terms of the spring of direction d from fine node p; only_row >= 0: only
 * those of level-1 row only_row (the template build's gather of one row). */
static void scatter_spring_rows(mg_hier *h, int d, const int p[3], float sign, long only_row)
{
    mg_level *F = &h->lv[0], *C = &h->lv[1];
    int par = 0;
    for (int c = 0; c < 3; c++)
        if (F->cz[c])
            par |= (p[c] & 1) << c;
    size_t Jb = lvnode(C, base1(p[0], F->cz[0]), base1(p[1], F->cz[1]), base1(p[2], F->cz[2]));
    float *M = d < 3 ? h->M1 : h->M2;
    const int nu = h->st_n[d][par], ne = h->kd_n[d];
    for (int a = 0; a < nu; a++) {
        const long J = (long)Jb + h->st_joff[d][par][a];
        if (only_row >= 0 && J != only_row)
            continue;
        float *Ma = M + (size_t)J * NB * BS;
        for (int b = 0; b < nu; b++) {
            float *Mo = Ma + h->st_oc[d][par][a][b] * BS;
            float c = sign * h->st_c[d][par][a][b];
            for (int k = 0; k < ne; k++)
                Mo[h->kd_e[d][k]] += c * h->ud_v[d][k];
        }
    }
}

static void scatter_spring(mg_hier *h, const struct lattice *L, size_t slot, float sign)
{
    int p[3];
    lvxyz(&h->lv[0], slot % L->n, p);
    scatter_spring_rows(h, (int)(slot / L->n), p, sign, -1);
}

/* y += w x on one 3x3 block. Its own function with restrict: the compiler may then
 * keep the block in vector registers (each entry's product and sum as before, the
 * same bits), where the gather's pointers into Ac and Bloc made it reload and store
 * every entry (half of a periodic rebuild's time, perf 2026-12-21). */
static inline void axpy_block(double *restrict y, double w, const double *restrict x)
{
    for (int e = 0; e < BS; e++)
        y[e] += w * x[e];
}

/* Row I of level l >= 1 from level l-1 (gather; fixed order). */
static void build_row_d(mg_hier *h, const struct lattice *L, int l, size_t I, double *Ac)
{
    /* periodic lattices: level 1 too by the gather below, from the fine rows (the
     * spring scatter's translation-invariant tables do not wrap); each row a function
     * of the fine blocks and the broken set, so incremental rows = a full build */
    if (l == 1 && h->geo && !L->periodic) {
        const int64_t *q = h->A1g + I * NB * BS;
        for (int k = 0; k < NB * BS; k++)
            Ac[k] = (double)q[k] * MG_FIX_INV;
        return;
    }
    if (l == 1 && !L->periodic) {
        const float *m1 = h->M1 + I * NB * BS, *m2 = h->M2 + I * NB * BS;
        for (int q = 0; q < NB * BS; q++)
            Ac[q] = h->k1 * (double)m1[q] + h->k2 * (double)m2[q];
        return;
    }
    mg_level *F = &h->lv[l - 1], *C = &h->lv[l];
    /* the transfer's tables (axis_table): the fine neighbourhood of P per axis
     * (2P-1..2P+1 clipped, wrapped where the transfer wraps) with its weights, and the
     * coarse supports of a fine index with theirs: the values w1a gives, looked up */
    const axis_tab *T = h->tab[l - 1];
    int P[3];
    lvxyz(C, I, P);
    /* per axis, fine neighbourhood entry a and step o - 1 of the fine stencil: the
     * coarse supports of the fine index reached, as the block offset of the coarse
     * stencil's term (times BS) and the weight; n = 0 off a free axis's end */
    struct axis_supp {
        int n, off[2];
        double w[2];
    } tx[3][3][3];
    static const int stride[3] = {BS, 3 * BS, 9 * BS};
    for (int c = 0; c < 3; c++)
        for (int a = 0; a < T[c].nn[P[c]]; a++)
            for (int o = 0; o < 3; o++) {
                const int j = lv_step(F, c, T[c].ni[P[c]][a], o - 1);
                tx[c][a][o].n = j < 0 ? 0 : T[c].ns[j];
                for (int k = 0; k < tx[c][a][o].n; k++) {
                    tx[c][a][o].off[k] = (lv_off(C, c, T[c].si[j][k], P[c]) + 1) * stride[c];
                    tx[c][a][o].w[k] = T[c].sw[j][k];
                }
            }
    memset(Ac, 0, sizeof(double) * NB * BS);
    double Bloc[NB][BS];
    for (int az = 0; az < T[2].nn[P[2]]; az++)
        for (int ay = 0; ay < T[1].nn[P[1]]; ay++)
            for (int ax = 0; ax < T[0].nn[P[0]]; ax++) {
                const int fx = T[0].ni[P[0]][ax], fy = T[1].ni[P[1]][ay], fz = T[2].ni[P[2]][az];
                double wi = T[0].nw[P[0]][ax] * T[1].nw[P[1]][ay] * T[2].nw[P[2]][az];
                if (wi == 0.0)
                    continue;
                const double *B = &Bloc[0][0];
                uint32_t mask = 0x7ffffff;
                int fp[3] = {fx, fy, fz};
                if (l == 1 && h->fc_on) { /* the same row fine_row gives, computed once */
                    const size_t k = (size_t)(fz % 3) * ((size_t)F->s[0] * F->s[1]) + (size_t)fx + (size_t)F->s[0] * fy;
                    B = h->fc_B + k * NB * BS;
                    mask = h->fc_mask[k];
                } else if (l == 1)
                    mask = fine_row(h, L, fp, 0, Bloc);
                else {
                    const float *Bf = F->row[lvnode(F, fx, fy, fz)];
                    for (int q = 0; q < NB * BS; q++)
                        (&Bloc[0][0])[q] = Bf[q];
                }
                for (uint32_t m = mask; m; m &= m - 1) { /* the stencil's offsets o, ascending */
                    const int o = __builtin_ctz(m);
                    const double *Bo = B + o * BS;
                    const struct axis_supp *X = &tx[0][ax][o % 3], *Y = &tx[1][ay][(o / 3) % 3],
                                           *Zt = &tx[2][az][o / 9];
                    for (int a = 0; a < Zt->n; a++)
                        for (int b = 0; b < Y->n; b++)
                            for (int cc = 0; cc < X->n; cc++) {
                                /* (((wi wx) wy) wz): the product in the order of w1a's terms before */
                                double w = wi * X->w[cc] * Y->w[b] * Zt->w[a];
                                axpy_block(Ac + X->off[cc] + Y->off[b] + Zt->off[a], w, Bo);
                            }
                }
            }
}

/* Row I of level l: gather in double, store in single precision, and its
 * smoother block from the stored (rounded) values. */
static void build_row(mg_hier *h, const struct lattice *L, int l, size_t I)
{
    double Ad[NB * BS];
    build_row_d(h, L, l, I, Ad);
    float *Af = h->lv[l].A + I * NB * BS;
    for (int q = 0; q < NB * BS; q++) {
        Af[q] = (float)Ad[q];
        Ad[q] = Af[q];
    }
    h->lv[l].row[I] = Af;
    make_dinv(h, Ad, h->kscale, h->lv[l].Dinv + BS * I);
}

static int factor_coarsest(mg_hier *h)
{
    mg_level *v = &h->lv[h->nlev - 1];
    int nc = h->nc;
    double *C = h->C;
    double dmax = 0.0;
    for (int attempt = 0; attempt < 8; attempt++) {
        memset(C, 0, sizeof(double) * nc * nc);
        for (size_t I = 0; I < v->n; I++) {
            double row[NB * BS];
            for (int q = 0; q < NB * BS; q++)
                row[q] = v->row[I][q];
            int P[3];
            lvxyz(v, I, P);
            for (int o = 0; o < NB; o++) {
                int J[3] = {lv_step(v, 0, P[0], o % 3 - 1), lv_step(v, 1, P[1], (o / 3) % 3 - 1),
                            lv_step(v, 2, P[2], o / 9 - 1)};
                if (J[0] < 0 || J[1] < 0 || J[2] < 0)
                    continue;
                size_t Jn = lvnode(v, J[0], J[1], J[2]);
                for (int r = 0; r < 3; r++)
                    for (int c = 0; c < 3; c++)
                        C[(3 * I + r) * nc + 3 * Jn + c] += row[o * BS + 3 * r + c];
            }
        }
        /* symmetrise (row gathers agree only to round-off) */
        for (int r = 0; r < nc; r++)
            for (int c = r + 1; c < nc; c++) {
                double m = 0.5 * (C[r * nc + c] + C[c * nc + r]);
                C[r * nc + c] = C[c * nc + r] = m;
            }
        if (attempt == 0)
            for (int r = 0; r < nc; r++)
                dmax = fmax(dmax, C[r * nc + r]);
        double shift = (dmax > 0 ? dmax : h->kscale) * h->shift_rel * pow(100.0, attempt);
        for (int r = 0; r < nc; r++)
            C[r * nc + r] += shift;
        int ok = 1;
        for (int j = 0; j < nc && ok; j++) {
            double d = C[j * nc + j];
            for (int k = 0; k < j; k++)
                d -= C[j * nc + k] * C[j * nc + k];
            if (!(d > 0.0)) {
                ok = 0;
                break;
            }
            d = sqrt(d);
            C[j * nc + j] = d;
            for (int i = j + 1; i < nc; i++) {
                double sum = C[i * nc + j];
                for (int k = 0; k < j; k++)
                    sum -= C[i * nc + k] * C[j * nc + k];
                C[i * nc + j] = sum / d;
            }
        }
        if (ok)
            return DF_OK;
    }
    return DF_ENUM;
}

static void project_rigid(const mg_hier *h, double *v)
{
    for (int k = 0; k < h->nq; k++) {
        const double *q = h->Q + k * h->nc;
        double d = 0;
        for (int i = 0; i < h->nc; i++)
            d += q[i] * v[i];
        for (int i = 0; i < h->nc; i++)
            v[i] -= d * q[i];
    }
}

/* z = pseudo-inverse of the coarsest operator applied to r: rigid-body modes
 * (its null space) are projected out of r and z (double precision inside). */
static void solve_coarsest(mg_hier *h, const float *r_in, float *z_out)
{
    int nc = h->nc;
    const double *C = h->C;
    double *y = h->cb, *z = h->cb + nc;
    for (int i = 0; i < nc; i++)
        z[i] = r_in[i];
    if (h->project)
        project_rigid(h, z);
    for (int i = 0; i < nc; i++) {
        double s = z[i];
        for (int k = 0; k < i; k++)
            s -= C[i * nc + k] * y[k];
        y[i] = s / C[i * nc + i];
    }
    for (int i = nc - 1; i >= 0; i--) {
        double s = y[i];
        for (int k = i + 1; k < nc; k++)
            s -= C[k * nc + i] * z[k];
        z[i] = s / C[i * nc + i];
    }
    if (h->project)
        project_rigid(h, z);
    for (int i = 0; i < nc; i++)
        z_out[i] = (float)z[i];
}

int mg_create(const struct lattice *L, mg_hier **out, df_error *e)
{
    *out = NULL;
    mg_hier *h = calloc(1, sizeof *h);
    if (!h)
        return df_error_set(e, DF_EMEM, "multigrid: out of memory");
    /* measured on the issue-3 benchmark (docs/mechanics.md): one pre- and one
     * post-smoothing sweep of block Jacobi with omega = 0.7 beat l1-Jacobi and
     * two sweeps; projecting the rigid modes on the coarsest grid halves the
     * iteration count compared with a shift alone. */
    h->nu = 1;
    h->shift_rel = 1e-8;
    h->l1 = 0.0;
    h->omega = 0.7;
    h->project = 1;
    h->kscale = L->k[0] + L->k[3];
    h->k1 = L->k[0];
    h->k2 = L->k[3];
    for (int d = 0; d < LAT_NDIR; d++) {
        const int *o = LAT_DIR[d];
        double n2 = (double)(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++)
                h->Kd[d][3 * r + c] = L->k[d] * o[r] * o[c] / n2;
        h->kd_n[d] = 0;
        for (int q = 0; q < BS; q++)
            if (h->Kd[d][q] != 0.0 && h->kd_n[d] < 4) {
                h->kd_e[d][h->kd_n[d]] = q;
                h->ud_v[d][h->kd_n[d]] = (float)(o[q / 3] * o[q % 3] / n2);
                h->kd_v[d][h->kd_n[d]++] = h->Kd[d][q];
            }
    }
    int s[3] = {L->sx, L->sy, L->sz};
    int nl = 0;
    /* free axes: s -> s/2 + 1 nodes (coarse I at fine 2I, the last one may lie one node
     * beyond the side), while s > 3. Periodic axes (x, y of a periodic lattice): s ->
     * ceil(s/2), so the period stays a whole number of coarse cells (w1a), while s >= 5:
     * a coarse periodic axis keeps >= 3 nodes, so its stencil's offsets -1, 0, 1 stay
     * three distinct nodes */
    for (;;) {
        mg_level *v = &h->lv[nl];
        memcpy(v->s, s, sizeof s);
        v->n = (size_t)s[0] * s[1] * s[2];
        int any = 0;
        for (int c = 0; c < 3; c++) {
            v->per[c] = L->periodic && c < 2;
            v->cz[c] = v->per[c] ? s[c] >= 5 : s[c] > 3;
            v->pw[c] = v->per[c] && v->cz[c] && s[c] % 2 == 0;
            any |= v->cz[c];
        }
        nl++;
        if (!any || nl == MG_MAXLEV)
            break;
        for (int c = 0; c < 3; c++)
            if (v->cz[c])
                s[c] = v->per[c] ? (s[c] + 1) / 2 : s[c] / 2 + 1;
    }
    h->nlev = nl;
    if (nl < 2) { /* no axis has more than 3 nodes: coarsest = assembled fine operator (P = I) */
        h->lv[1].s[0] = h->lv[0].s[0];
        h->lv[1].s[1] = h->lv[0].s[1];
        h->lv[1].s[2] = h->lv[0].s[2];
        h->lv[1].n = h->lv[0].n;
        for (int c = 0; c < 3; c++)
            h->lv[1].per[c] = h->lv[0].per[c];
        h->nlev = nl = 2;
    }
    for (int c = 0; c < 3; c++)
        h->lv[nl - 1].cz[c] = h->lv[nl - 1].pw[c] = 0;
    int fail = 0;
    for (int l = 0; l < nl; l++) {
        mg_level *v = &h->lv[l];
        v->Dinv = bigmem_alloc(sizeof(float) * BS * v->n);
        v->mark = calloc(v->n, 1);
        v->list = malloc(sizeof(size_t) * v->n);
        if (l > 0) {
            v->A = bigmem_alloc(v->n * NB * BS * sizeof(float));
            v->T = malloc(TCLASSES * NB * BS * sizeof(float));
            v->row = malloc(v->n * sizeof *v->row);
            fail |= !v->T || !v->row;
        }
        v->r = bigmem_alloc(sizeof(float) * 3 * v->n);
        v->z = bigmem_alloc(sizeof(float) * 3 * v->n);
        v->t = bigmem_alloc(sizeof(float) * 3 * v->n);
        fail |= !v->Dinv || !v->mark || !v->list || !v->t || !v->r || !v->z || (l > 0 && !v->A);
    }
    scatter_tables(h);
    if (L->periodic) {
        /* periodic: the fine level is always a block product (lattice_block_residual
         * wraps; the K0 kernels run on linear offsets), in reference mode with the K0
         * blocks k n0 n0^T (k0_blocks), and level 1 is gathered from the fine rows */
        h->G = bigmem_alloc(sizeof(float) * GW * (size_t)LAT_NDIR * L->n);
        fail |= !h->G;
    } else {
        h->M1 = bigmem_alloc(h->lv[1].n * NB * BS * sizeof(float));
        h->M2 = bigmem_alloc(h->lv[1].n * NB * BS * sizeof(float));
        fail |= !h->M1 || !h->M2;
    }
    for (int l = 0; l + 1 < nl; l++) {
        h->tab[l] = malloc(3 * sizeof(axis_tab));
        fail |= !h->tab[l];
        if (h->tab[l])
            for (int c = 0; c < 3; c++)
                axis_table(&h->lv[l], &h->lv[l + 1], c, &h->tab[l][c]);
    }
    h->nc = (int)(3 * h->lv[nl - 1].n);
    h->C = malloc(sizeof(double) * h->nc * h->nc);
    h->cb = malloc(sizeof(double) * 2 * h->nc);
    h->Q = malloc(sizeof(double) * 6 * h->nc);
    /* the coarsest grid's null space: free sides, the three translations and the three
     * infinitesimal rotations; periodic x and y, the translations only (with the periods
     * held fixed, as on the fine level, a rotation strains the springs across the seam;
     * relax_n_rigid_modes) */
    const int nmodes = L->periodic ? 3 : 6;
    if (h->Q) { /* translations and infinitesimal rotations at the coarse nodes' lattice positions */
        mg_level *v = &h->lv[nl - 1];
        double scale[3] = {1, 1, 1};
        for (int l = 0; l + 1 < nl; l++)
            for (int c = 0; c < 3; c++)
                if (h->lv[l].cz[c])
                    scale[c] *= 2;
        for (size_t I = 0; I < v->n; I++) {
            int P[3];
            lvxyz(v, I, P);
            double px = P[0] * scale[0], py = P[1] * scale[1], pz = P[2] * scale[2];
            double m[6][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, -pz, py}, {pz, 0, -px}, {-py, px, 0}};
            for (int k = 0; k < 6; k++)
                for (int c = 0; c < 3; c++)
                    h->Q[k * h->nc + 3 * I + c] = m[k][c];
        }
        h->nq = 0; /* modified Gram-Schmidt, twice */
        for (int k = 0; k < nmodes; k++) {
            double *qk = h->Q + h->nq * h->nc;
            if (h->nq != k)
                memcpy(qk, h->Q + k * h->nc, sizeof(double) * h->nc);
            for (int pass = 0; pass < 2; pass++)
                for (int j = 0; j < h->nq; j++) {
                    const double *qj = h->Q + j * h->nc;
                    double d = 0;
                    for (int i = 0; i < h->nc; i++)
                        d += qj[i] * qk[i];
                    for (int i = 0; i < h->nc; i++)
                        qk[i] -= d * qj[i];
                }
            double nrm = 0;
            for (int i = 0; i < h->nc; i++)
                nrm += qk[i] * qk[i];
            nrm = sqrt(nrm);
            if (nrm > 1e-8) {
                for (int i = 0; i < h->nc; i++)
                    qk[i] /= nrm;
                h->nq++;
            }
        }
    }
    h->nslots = (size_t)LAT_NDIR * L->n;
    h->bflags = malloc(h->nslots);
    if (fail || !h->C || !h->cb || !h->bflags || !h->Q) {
        mg_free(h);
        return df_error_set(e, DF_EMEM, "multigrid: out of memory");
    }
    *out = h;
    return DF_OK;
}

void mg_free(mg_hier *h)
{
    if (!h)
        return;
    for (int l = 0; l < h->nlev; l++) {
        mg_level *v = &h->lv[l];
        bigmem_free(v->A);
        free(v->T);
        free(v->row);
        bigmem_free(v->Dinv);
        bigmem_free(v->r);
        bigmem_free(v->z);
        bigmem_free(v->t);
        free(v->mark);
        free(v->list);
        free(h->tab[l]);
    }
    bigmem_free(h->G);
    bigmem_free(h->A1g);
    bigmem_free(h->xg);
    free(h->restg);
    bigmem_free(h->M1);
    bigmem_free(h->M2);
    bigmem_free(h->fc_B);
    free(h->fc_mask);
    free(h->C);
    free(h->Q);
    free(h->cb);
    free(h->bflags);
    free(h);
}

/* ---- geometry mode ---------------------------------------------------------- */

/* Gauss-Newton block of every valid slot at the stored geometry xg, restg (broken
 * ones too, so that restoring a spring restores its block): k[c1 (I - nn^T) + nn^T],
 * c1 = max(0, 1 - a/l), the operator lattice_hess_vec applies. */
static void geo_blocks(mg_hier *h, const struct lattice *L)
{
    const size_t n = L->n;
    const int sx = L->sx, sy = L->sy, sz = L->sz;
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < sz; Z++)
        for (int d = 0; d < LAT_NDIR; d++) {
            const int *o = LAT_DIR[d];
            const double k = L->k[d], a = h->restg[d * sz + Z];
            for (int Y = 0; Y < sy; Y++)
                for (int X = 0; X < sx; X++) {
                    size_t i = lattice_node(L, X, Y, Z);
                    float *g = h->G + (GW * (size_t)d) * n + i; /* by component: g[c n] */
                    const int p[3] = {X, Y, Z};
                    int q[3], w[2];
                    if (!lat_st_far(&L->st, d, 1, p, q, w)) {
                        g[0] = g[n] = g[2 * n] = g[3 * n] = 0.0f;
                        continue;
                    }
                    /* the far end (i + off[d] on free lattices), its image across a periodic
                     * seam at the stored periods xg[3n], xg[3n+1] */
                    const double *xi = h->xg + 3 * i, *xj = h->xg + 3 * lat_st_node(&L->st, q[0], q[1], q[2]);
                    double r0 = xj[0] - xi[0], r1 = xj[1] - xi[1], r2 = xj[2] - xi[2];
                    if (w[0] | w[1]) {
                        r0 += w[0] * h->xg[3 * n];
                        r1 += w[1] * h->xg[3 * n + 1];
                    }
                    double l2 = r0 * r0 + r1 * r1 + r2 * r2, l = sqrt(l2);
                    if (!(l > 0.0)) { /* coincident ends: direction undefined, keep the reference one */
                        double n2 = (double)(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
                        r0 = o[0], r1 = o[1], r2 = o[2], l2 = n2, l = sqrt(n2);
                    }
                    double c1 = k * (1.0 - a / l);
                    if (c1 < 0.0)
                        c1 = 0.0;
                    double c2 = sqrt((k - c1) / l2); /* k - c1 = k a/l >= 0 */
                    g[0] = (float)c1;
                    g[n] = (float)(c2 * r0);
                    g[2 * n] = (float)(c2 * r1);
                    g[3 * n] = (float)(c2 * r2);
                }
        }
}

/* Periodic lattices in reference mode: the fine level as blocks too, K0's k n0 n0^T
 * = w w^T with w = sqrt(k) n0 and c1 = 0 (every valid slot; the products mask the
 * broken ones). */
static void k0_blocks(mg_hier *h, const struct lattice *L)
{
    const size_t n = L->n;
    for (int d = 0; d < LAT_NDIR; d++) {
        const int *o = LAT_DIR[d];
        const double sk = sqrt(L->k[d] / (double)(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]));
        float *g = h->G + (GW * (size_t)d) * n;
        int lo[3], hi[3];
        lat_dir_range(L, d, lo, hi);
        for (size_t i = 0; i < n; i++) {
            int p[3];
            lvxyz(&h->lv[0], i, p);
            const int ok = p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] &&
                           p[2] <= hi[2];
            g[i] = 0.0f;
            for (int c = 0; c < 3; c++)
                g[(c + 1) * n + i] = ok ? (float)(sk * o[c]) : 0.0f;
        }
    }
}

static inline void geo_block(const mg_hier *h, size_t slot, double B[BS])
{
    const size_t n = h->lv[0].n, d = slot / n, i = slot % n;
    const float *g = h->G + (GW * d) * n + i; /* by component (lattice_hess_blocks' layout) */
    const double c1 = g[0], w[3] = {g[n], g[2 * n], g[3 * n]};
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            B[3 * r + c] = (r == c ? c1 : 0.0) + w[r] * w[c];
}

/* A1g += sign * P^T (block of slot at node p) P, the level-1 terms of one spring */
static void geo_scatter_at(mg_hier *h, int d, const int p[3], size_t slot, double sign)
{
    mg_level *F = &h->lv[0], *C = &h->lv[1];
    int par = 0;
    for (int c = 0; c < 3; c++)
        if (F->cz[c])
            par |= (p[c] & 1) << c;
    double B[BS];
    geo_block(h, slot, B);
    size_t Jb = lvnode(C, base1(p[0], F->cz[0]), base1(p[1], F->cz[1]), base1(p[2], F->cz[2]));
    const int nu = h->st_n[d][par];
    for (int a = 0; a < nu; a++) {
        int64_t *Ma = h->A1g + (size_t)((long)Jb + h->st_joff[d][par][a]) * NB * BS;
        for (int b = 0; b < nu; b++) {
            int64_t *Mo = Ma + h->st_oc[d][par][a][b] * BS;
            double c = h->st_c[d][par][a][b];
            for (int e = 0; e < BS; e++) {
                int64_t q = llrint(c * B[e] * MG_FIX); /* the same integer when added and removed */
                Mo[e] += sign > 0 ? q : -q;
            }
        }
    }
}

/* y = r - G u (r = NULL: y = G u) on the fine level's by-component vectors */
static void geo_residual(const mg_hier *h, const struct lattice *L, const float *r, const float *u, float *y)
{
    lattice_block_residual(L, h->G, r, u, y);
}

/* The plane cache of periodic full builds (fc_B: 3 planes of fine rows; 58 MB at
 * 100x100 nodes a plane); 0 when it cannot be had, and the build gathers as before. */
static int fine_cache_alloc(mg_hier *h)
{
    if (h->fc_B)
        return 1;
    const size_t m = 3 * (size_t)h->lv[0].s[0] * h->lv[0].s[1];
    h->fc_B = bigmem_alloc(sizeof(double) * NB * BS * m);
    h->fc_mask = malloc(sizeof(uint32_t) * m);
    if (!h->fc_B || !h->fc_mask) {
        bigmem_free(h->fc_B);
        free(h->fc_mask);
        h->fc_B = NULL;
        h->fc_mask = NULL;
        return 0;
    }
    return 1;
}

/* Level 1 of a periodic full build, coarse plane by coarse plane: first the fine
 * planes it reads that the cache lacks (their rows, and from each row's centre block
 * the smoother block level0_dinv computes: the same sum in the same order), then its
 * rows. Every row is the gather of build_row_d over the same values, so the level
 * equals the uncached one bit for bit. */
static void periodic_level1(mg_hier *h, const struct lattice *L)
{
    mg_level *F = &h->lv[0], *C = &h->lv[1];
    const axis_tab *T = h->tab[0];
    const size_t plane = (size_t)F->s[0] * F->s[1], cplane = (size_t)C->s[0] * C->s[1];
    /* planes are filled in ascending fz (z never wraps), each once: those below next
     * have their smoother blocks */
    int next = 0;
    h->fc_z[0] = h->fc_z[1] = h->fc_z[2] = -1;
    for (int PZ = 0; PZ < C->s[2]; PZ++) {
        for (int a = 0; a < T[2].nn[PZ]; a++) {
            const int fz = T[2].ni[PZ][a], slot = fz % 3;
            if (h->fc_z[slot] == fz)
                continue;
            for (; next < fz; next++) /* a plane no coarse plane reads: none with trilinear transfers */
                for (size_t k = 0; k < plane; k++)
                    level0_dinv(h, L, k + (size_t)next * plane, 0);
            double *Bp = h->fc_B + (size_t)slot * plane * NB * BS;
            uint32_t *mp = h->fc_mask + (size_t)slot * plane;
#pragma omp parallel for schedule(static)
            for (size_t k = 0; k < plane; k++) {
                const int p[3] = {(int)(k % F->s[0]), (int)(k / F->s[0]), fz};
                double(*B)[BS] = (double(*)[BS])(Bp + k * NB * BS);
                mp[k] = fine_row(h, L, p, 0, B);
                make_dinv(h, &B[0][0], h->kscale, F->Dinv + BS * (k + (size_t)fz * plane));
            }
            next = fz + 1;
            h->fc_z[slot] = fz;
        }
        h->fc_on = 1;
#pragma omp parallel for schedule(dynamic, 64)
        for (size_t k = 0; k < cplane; k++)
            build_row(h, L, 1, k + (size_t)PZ * cplane);
        h->fc_on = 0;
    }
    for (; next < F->s[2]; next++)
        for (size_t k = 0; k < plane; k++)
            level0_dinv(h, L, k + (size_t)next * plane, 0);
}

static int full_build(mg_hier *h, const struct lattice *L)
{
    mg_level *v0 = &h->lv[0];
    if (L->periodic) /* G: the geometry's blocks, or K0's; level 1 gathered by build_row */
        h->geo ? geo_blocks(h, L) : k0_blocks(h, L);
    else if (h->geo) { /* G at the stored geometry; A1g accumulated below, exactly */
        geo_blocks(h, L);
        memset(h->A1g, 0, sizeof(int64_t) * h->lv[1].n * NB * BS);
    } else if (h->built) { /* first build: calloc'ed already */
        memset(h->M1, 0, sizeof(float) * h->lv[1].n * NB * BS);
        memset(h->M2, 0, sizeof(float) * h->lv[1].n * NB * BS);
    }
    /* springs starting in fine plane Z touch coarse planes (Z-1)/2 .. (Z+2)/2: planes
     * six apart never share a row, so each colour runs in parallel; the K0 sums are
     * exact, hence identical in any order; so are the geometry-mode sums (fixed
     * point) */
    for (int col = 0; col < 6 && !L->periodic; col++) {
#pragma omp parallel for schedule(dynamic, 1)
        for (int Z = col; Z < L->sz; Z += 6)
            for (int d = 0; d < LAT_NDIR; d++) {
                int lo[3], hi[3];
                lat_dir_range(L, d, lo, hi);
                if (Z < lo[2] || Z > hi[2])
                    continue;
                for (int Y = lo[1]; Y <= hi[1]; Y++)
                    for (int X = lo[0]; X <= hi[0]; X++) {
                        size_t slot = (size_t)d * L->n + lvnode(v0, X, Y, Z);
                        const int p[3] = {X, Y, Z};
                        if (L->broken[slot])
                            continue;
                        if (h->geo)
                            geo_scatter_at(h, d, p, slot, 1.0);
                        else
                            scatter_spring_rows(h, d, p, 1.0f, -1);
                    }
            }
    }
    const int cached = L->periodic && h->nlev > 1 && fine_cache_alloc(h);
    if (!cached) {
#pragma omp parallel for schedule(static)
        for (size_t i = 0; i < v0->n; i++)
            level0_dinv(h, L, i, 0);
    }
    for (int l = 1; l < h->nlev; l++) {
        mg_level *v = &h->lv[l];
        if (l == 1 && cached) {
            periodic_level1(h, L);
            h->rows_rebuilt += (long)v->n;
            continue;
        }
#pragma omp parallel for schedule(dynamic, 64)
        for (size_t I = 0; I < v->n; I++) {
            build_row(h, L, l, I);
        }
        h->rows_rebuilt += (long)v->n;
    }
    return factor_coarsest(h);
}

/* ---- template build of the intact lattice (reference mode) ------------------ */

/* Position class of index P on an axis of n nodes: 0-2 the low boundary, 4-6 the
 * high one, 3 the interior, where every level's row is translation invariant on
 * an intact lattice (its gather reaches two nodes of the level below on each
 * side, all interior; the fine springs around a level-1 row all exist). The
 * classes are conservative: rows 1-2 from a boundary are interior-like already. */
static inline int tclass(int P, int n) { return P <= 2 ? P : P >= n - 3 ? 6 - (n - 1 - P) : 3; }

static inline int row_class(const mg_level *v, size_t I)
{
    int p[3];
    lvxyz(v, I, p);
    return tclass(p[0], v->s[0]) + 7 * (tclass(p[1], v->s[1]) + 7 * tclass(p[2], v->s[2]));
}

/* Level-1 row I of P^T K0 P on the intact lattice, gathered from the springs whose
 * coarse nodes include I (the terms the spring-by-spring build adds; exact, so equal). */
static void gather_row1(mg_hier *h, const struct lattice *L, size_t I)
{
    mg_level *F = &h->lv[0], *C = &h->lv[1];
    int P[3], lo[3], hi[3];
    lvxyz(C, I, P);
    for (int c = 0; c < 3; c++) {
        lo[c] = F->cz[c] ? 2 * P[c] - 2 : P[c] - 1;
        hi[c] = F->cz[c] ? 2 * P[c] + 2 : P[c] + 1;
    }
    for (int d = 0; d < LAT_NDIR; d++) {
        int dlo[3], dhi[3];
        lat_dir_range(L, d, dlo, dhi);
        for (int Z = lo[2] > dlo[2] ? lo[2] : dlo[2]; Z <= (hi[2] < dhi[2] ? hi[2] : dhi[2]); Z++)
            for (int Y = lo[1] > dlo[1] ? lo[1] : dlo[1]; Y <= (hi[1] < dhi[1] ? hi[1] : dhi[1]); Y++)
                for (int X = lo[0] > dlo[0] ? lo[0] : dlo[0]; X <= (hi[0] < dhi[0] ? hi[0] : dhi[0]); X++) {
                    const int p[3] = {X, Y, Z};
                    scatter_spring_rows(h, d, p, 1.0f, (long)I);
                }
    }
}

/* The whole reference hierarchy of the intact lattice: one row per position class
 * and level computed, the others copied (343 classes instead of ~10^4-10^5 rows;
 * 50^3: the full build's spring scatter alone is 0.09 s). Equal bit for bit to
 * full_build on the intact lattice (tests/test_mg.c); mg_update then removes the
 * broken springs incrementally. */
/* rep[c]: the first row of level v in position class c (SIZE_MAX: none) */
static void class_reps(const mg_level *v, size_t rep[TCLASSES])
{
    for (int c = 0; c < TCLASSES; c++)
        rep[c] = SIZE_MAX;
    for (size_t I = 0; I < v->n; I++) {
        int c = row_class(v, I);
        if (rep[c] == SIZE_MAX)
            rep[c] = I;
    }
}

static int template_build(mg_hier *h, const struct lattice *L)
{
    mg_level *v0 = &h->lv[0], *v1 = &h->lv[1];
    size_t rep[TCLASSES];
    /* level 0: the smoother blocks of the intact lattice, one per class */
    class_reps(v0, rep);
#pragma omp parallel for schedule(dynamic, 8)
    for (int c = 0; c < TCLASSES; c++)
        if (rep[c] != SIZE_MAX)
            level0_dinv(h, L, rep[c], 1);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < v0->n; i++) {
        size_t r = rep[row_class(v0, i)];
        if (r != i)
            memcpy(v0->Dinv + i * BS, v0->Dinv + r * BS, sizeof(float) * BS);
    }
    class_reps(v1, rep);
#pragma omp parallel for schedule(dynamic, 8)
    for (int c = 0; c < TCLASSES; c++)
        if (rep[c] != SIZE_MAX) { /* each gather writes row rep[c] only */
            memset(h->M1 + rep[c] * NB * BS, 0, sizeof(float) * NB * BS);
            memset(h->M2 + rep[c] * NB * BS, 0, sizeof(float) * NB * BS);
            gather_row1(h, L, rep[c]);
        }
#pragma omp parallel for schedule(static)
    for (size_t I = 0; I < v1->n; I++) {
        size_t r = rep[row_class(v1, I)];
        if (r != I) {
            memcpy(h->M1 + I * NB * BS, h->M1 + r * NB * BS, sizeof(float) * NB * BS);
            memcpy(h->M2 + I * NB * BS, h->M2 + r * NB * BS, sizeof(float) * NB * BS);
        }
    }
    for (int l = 1; l < h->nlev; l++) {
        mg_level *v = &h->lv[l];
        class_reps(v, rep);
#pragma omp parallel for schedule(dynamic, 8)
        for (int c = 0; c < TCLASSES; c++)
            if (rep[c] != SIZE_MAX)
                build_row(h, L, l, rep[c]);
        /* rows of one class share their template row (read from cache by apply_A,
         * and no 10^4-10^5 copies); build_row gives a row its own storage again */
        for (int c = 0; c < TCLASSES; c++)
            if (rep[c] != SIZE_MAX)
                memcpy(v->T + (size_t)c * NB * BS, v->A + rep[c] * NB * BS, sizeof(float) * NB * BS);
#pragma omp parallel for schedule(static)
        for (size_t I = 0; I < v->n; I++) {
            int c = row_class(v, I);
            v->row[I] = v->T + (size_t)c * NB * BS;
            if (rep[c] != I)
                memcpy(v->Dinv + I * BS, v->Dinv + rep[c] * BS, sizeof(float) * BS);
        }
        h->rows_rebuilt += (long)v->n;
    }
    return factor_coarsest(h);
}

/* Switch to geometry mode (once): G, the exact level-1 sums and the stored geometry. */
static int geo_alloc(mg_hier *h, const struct lattice *L, df_error *e)
{
    if (h->geo)
        return DF_OK;
    /* periodic: G exists already (the K0 blocks) and level 1 needs no A1g; the stored
     * geometry holds the periods after the positions (n_dof values) */
    if (!L->periodic) {
        h->G = bigmem_alloc(sizeof(float) * GW * h->nslots);
        h->A1g = bigmem_alloc(sizeof(int64_t) * h->lv[1].n * NB * BS);
    }
    h->xg = bigmem_alloc(sizeof(double) * L->ndof);
    h->restg = malloc(sizeof(double) * LAT_NDIR * (size_t)L->sz);
    if (!h->G || (!L->periodic && !h->A1g) || !h->xg || !h->restg) {
        if (!L->periodic) {
            bigmem_free(h->G);
            h->G = NULL;
        }
        bigmem_free(h->A1g);
        bigmem_free(h->xg);
        free(h->restg);
        h->A1g = NULL;
        h->xg = h->restg = NULL;
        return df_error_set(e, DF_EMEM, "multigrid: out of memory (geometry mode)");
    }
    bigmem_free(h->M1); /* the exact K0 sums are not used again */
    bigmem_free(h->M2);
    h->M1 = h->M2 = NULL;
    h->geo = 1;
    return DF_OK;
}

int mg_rebuild_at(mg_hier *h, const struct lattice *L, const double *x, const double *rest, df_error *e)
{
    int rc = geo_alloc(h, L, e);
    if (rc)
        return rc;
    memcpy(h->xg, x, sizeof(double) * L->ndof);
    memcpy(h->restg, rest, sizeof(double) * LAT_NDIR * (size_t)L->sz);
    h->built = 0; /* mg_update: full build at the stored geometry */
    return mg_update(h, L, e);
}

int mg_rebuild_current(mg_hier *h, const struct lattice *L, df_error *e) { return mg_rebuild_at(h, L, L->x, L->rest, e); }

int mg_geometry(const mg_hier *h, const double **x, const double **rest)
{
    *x = h->geo ? h->xg : NULL;
    *rest = h->geo ? h->restg : NULL;
    return h->geo;
}

int mg_is_current(const mg_hier *h) { return h->geo; }

void mg_set_template(mg_hier *h, int on) { h->no_template = !on; }

static void mark(mg_level *v, size_t i)
{
    if (!v->mark[i]) {
        v->mark[i] = 1;
        v->list[v->nlist++] = i;
    }
}

/* mark coarse nodes of level l+1 supporting node p of level l */
static void mark_supp(mg_hier *h, int l, const int p[3])
{
    mg_level *F = &h->lv[l], *C = &h->lv[l + 1];
    int sx_[2], sy_[2], sz_[2];
    int nx = supp1a(F, 0, p[0], sx_), ny = supp1a(F, 1, p[1], sy_), nz = supp1a(F, 2, p[2], sz_);
    for (int a = 0; a < nz; a++)
        for (int b = 0; b < ny; b++)
            for (int c = 0; c < nx; c++)
                if (sx_[c] < C->s[0] && sy_[b] < C->s[1] && sz_[a] < C->s[2])
                    mark(C, lvnode(C, sx_[c], sy_[b], sz_[a]));
}

int mg_update(mg_hier *h, const struct lattice *L, df_error *e)
{
    if (h->built && h->version == L->broken_version)
        return DF_OK;
    int rc = DF_OK;
    size_t nchanged = 0;
    /* (periodic lattices: no template build, its position classes assume free sides) */
    if (!h->built && !h->geo && !h->no_template && !L->periodic && L->n_broken <= L->n / 64 + 16) {
        /* first reference build with few broken springs: the intact hierarchy from
         * templates, then the broken springs removed as later breaks would be */
        if (template_build(h, L) != DF_OK)
            return df_error_set(e, DF_ENUM, "multigrid: coarsest-grid factorisation failed");
        memset(h->bflags, 0, h->nslots);
        h->built = 1;
    }
    if (h->built)
        for (size_t s = 0; s < h->nslots; s++)
            nchanged += h->bflags[s] != L->broken[s];
    if (!h->built || nchanged > L->n / 64 + 16) {
        rc = full_build(h, L);
    } else if (nchanged > 0) {
        mg_level *v0 = &h->lv[0];
        for (size_t s = 0; s < h->nslots; s++) {
            if (h->bflags[s] == L->broken[s])
                continue;
            int d = (int)(s / L->n);
            size_t i = s % L->n, j = lat_slot_far(L, s, NULL);
            if (L->periodic) {
                /* level 1 is gathered (build_row_d): the rows of i's and j's supports */
            } else if (h->geo) {
                int p[3];
                lvxyz(v0, i, p);
                geo_scatter_at(h, d, p, s, L->broken[s] ? -1.0 : 1.0);
            } else
                scatter_spring(h, L, s, L->broken[s] ? -1.0f : 1.0f);
            mark(v0, i);
            mark(v0, j);
        }
        for (int l = 0; l + 1 < h->nlev; l++) {
            mg_level *v = &h->lv[l];
            for (size_t k = 0; k < v->nlist; k++) {
                int p[3];
                lvxyz(v, v->list[k], p);
                mark_supp(h, l, p);
            }
        }
        for (size_t k = 0; k < v0->nlist; k++)
            level0_dinv(h, L, v0->list[k], 0);
        for (int l = 1; l < h->nlev; l++) {
            mg_level *v = &h->lv[l];
            for (size_t k = 0; k < v->nlist; k++) {
                size_t I = v->list[k];
                build_row(h, L, l, I);
            }
            h->rows_rebuilt += (long)v->nlist;
        }
        for (int l = 0; l < h->nlev; l++) {
            mg_level *v = &h->lv[l];
            for (size_t k = 0; k < v->nlist; k++)
                v->mark[v->list[k]] = 0;
            v->nlist = 0;
        }
        rc = factor_coarsest(h);
    }
    if (rc != DF_OK)
        return df_error_set(e, DF_ENUM, "multigrid: coarsest-grid factorisation failed");
    memcpy(h->bflags, L->broken, h->nslots);
    h->version = L->broken_version;
    h->built = 1;
    return DF_OK;
}

/* One interior row of a coarse level: y_I = sum over the 27 neighbours J of A_IJ x_J.
 * For each (oz, oy) the three blocks of ox = -1, 0, 1 are 27 contiguous floats and the
 * three neighbours' x are 9 contiguous floats, so the 27 products are 3 vectors of 8
 * (+ 3 scalars) against x permuted to match, summed in float and folded to the three
 * rows at the end. Vector extensions (gcc >= 12 and clang: __builtin_shufflevector) are
 * elementwise, so the same bits at any vector width; 4-5x fewer instructions than the
 * scalar double accumulation it replaced (docs/mechanics.md, 2026-12-15; a
 * preconditioner: the Newton gradients stay double). */
typedef float mg_v8 __attribute__((vector_size(32)));

/* unaligned load of 8 floats (a macro: a function returning a 32-byte vector would
 * change the ABI in builds without AVX, -Wpsabi) */
#define MG_LD8(v, p) memcpy(&(v), (p), sizeof(mg_v8))

static void interior_row(const float *A, const float *xb, size_t sx, size_t sxy, float out[3])
{
    /* entry k of the 27 is block ox = k / 9, row r = (k % 9) / 3, column c = k % 3,
     * multiplying x[3 ox + c] of the 9 */
    mg_v8 a0 = {0}, a1 = {0}, a2 = {0};
    float s0 = 0, s1 = 0, s2 = 0;
    for (int oz = 0; oz < 3; oz++)
        for (int oy = 0; oy < 3; oy++) {
            const float *xv = xb + 3 * ((size_t)oy * sx + (size_t)oz * sxy);
            const float *B = A + (9 * oz + 3 * oy) * BS;
            mg_v8 lo, hi, b0, b1, b2;
            MG_LD8(lo, xv);
            MG_LD8(hi, xv + 1);
            MG_LD8(b0, B);
            MG_LD8(b1, B + 8);
            MG_LD8(b2, B + 16);
            /* k = 0..7, 8..15, 16..23 (index 15: x[8], the last of the second load) */
            a0 += b0 * __builtin_shufflevector(lo, lo, 0, 1, 2, 0, 1, 2, 0, 1);
            a1 += b1 * __builtin_shufflevector(lo, lo, 2, 3, 4, 5, 3, 4, 5, 3);
            a2 += b2 * __builtin_shufflevector(lo, hi, 4, 5, 6, 7, 15, 6, 7, 15);
            s0 += B[24] * xv[6];
            s1 += B[25] * xv[7];
            s2 += B[26] * xv[8];
        }
    /* fold: rows of a0 lanes 0-2 / 3-5 / 6-7, a1 lanes 1-3 / 4-6 / 0,7, a2 lanes 2-4 / 5-7 / 0,1 */
    out[0] = (a0[0] + a0[1] + a0[2]) + (a1[1] + a1[2] + a1[3]) + (a2[2] + a2[3] + a2[4]);
    out[1] = (a0[3] + a0[4] + a0[5]) + (a1[4] + a1[5] + a1[6]) + (a2[5] + a2[6] + a2[7]);
    out[2] = (a0[6] + a0[7] + a1[0]) + (a1[7] + a2[0] + a2[1]) + (s0 + s1 + s2);
}

/* y = A_l x */
static void apply_A(mg_hier *h, const struct lattice *L, int l, const float *x, float *y)
{
    mg_level *v = &h->lv[l];
    if (l == 0) {
        if (h->geo || L->periodic) { /* periodic: G holds K0's blocks in reference mode */
            geo_residual(h, L, NULL, x, y);
            return;
        }
        lat_k0_residual_soa(L, NULL, x, y);
        return;
    }
    const int sx = v->s[0], sy = v->s[1], sz = v->s[2];
#pragma omp parallel for schedule(static) if (v->n > MG_PAR_MIN)
    for (int Z = 0; Z < sz; Z++)
        for (int Y = 0; Y < sy; Y++)
            for (int X = 0; X < sx; X++) {
                size_t I = lvnode(v, X, Y, Z);
                const float *A = v->row[I];
                if (X > 0 && X < sx - 1 && Y > 0 && Y < sy - 1 && Z > 0 && Z < sz - 1) {
                    /* interior: all 27 neighbours, no checks */
                    interior_row(A, x + 3 * (I - 1 - (size_t)sx - (size_t)sx * sy), (size_t)sx, (size_t)sx * sy,
                                 y + 3 * I);
                    continue;
                }
                /* boundary rows: neighbours outside a free side dropped, across a periodic
                 * seam wrapped (lv_step) */
                double a0 = 0, a1 = 0, a2 = 0;
                for (int oz = -1; oz <= 1; oz++) {
                    const int Zn = lv_step(v, 2, Z, oz);
                    if (Zn < 0)
                        continue;
                    for (int oy = -1; oy <= 1; oy++) {
                        const int Yn = lv_step(v, 1, Y, oy);
                        if (Yn < 0)
                            continue;
                        for (int ox = -1; ox <= 1; ox++) {
                            const int Xn = lv_step(v, 0, X, ox);
                            if (Xn < 0)
                                continue;
                            const float *B = A + offset_index(ox, oy, oz) * BS;
                            const float *xv = x + 3 * lvnode(v, Xn, Yn, Zn);
                            a0 += B[0] * xv[0] + B[1] * xv[1] + B[2] * xv[2];
                            a1 += B[3] * xv[0] + B[4] * xv[1] + B[5] * xv[2];
                            a2 += B[6] * xv[0] + B[7] * xv[1] + B[8] * xv[2];
                        }
                    }
                }
                y[3 * I] = a0;
                y[3 * I + 1] = a1;
                y[3 * I + 2] = a2;
            }
}

/* z (+)= Dinv * r  (add = 0: assign); the fine level (l = 0) stores vectors by
 * component, the coarse levels node by node */
static void jacobi(const mg_level *v, int l, const float *r, float *z, int add)
{
    if (l == 0) {
        const size_t n = v->n;
#pragma omp parallel for schedule(static)
        for (size_t i = 0; i < n; i++) {
            const float *D = v->Dinv + BS * i;
            const float r0 = r[i], r1 = r[n + i], r2 = r[2 * n + i];
            float q0 = D[0] * r0 + D[1] * r1 + D[2] * r2;
            float q1 = D[3] * r0 + D[4] * r1 + D[5] * r2;
            float q2 = D[6] * r0 + D[7] * r1 + D[8] * r2;
            z[i] = add ? z[i] + q0 : q0;
            z[n + i] = add ? z[n + i] + q1 : q1;
            z[2 * n + i] = add ? z[2 * n + i] + q2 : q2;
        }
        return;
    }
#pragma omp parallel for schedule(static) if (v->n > MG_PAR_MIN)
    for (size_t i = 0; i < v->n; i++) {
        const float *D = v->Dinv + BS * i, *ri = r + 3 * i;
        float q0 = D[0] * ri[0] + D[1] * ri[1] + D[2] * ri[2];
        float q1 = D[3] * ri[0] + D[4] * ri[1] + D[5] * ri[2];
        float q2 = D[6] * ri[0] + D[7] * ri[1] + D[8] * ri[2];
        if (add) {
            z[3 * i] += q0;
            z[3 * i + 1] += q1;
            z[3 * i + 2] += q2;
        } else {
            z[3 * i] = q0;
            z[3 * i + 1] = q1;
            z[3 * i + 2] = q2;
        }
    }
}

static void residual(mg_hier *h, const struct lattice *L, int l, const float *r, const float *z, float *t)
{
    mg_level *v = &h->lv[l];
    if (l == 0) {
        if (h->geo || L->periodic) {
            geo_residual(h, L, r, z, t);
            return;
        }
        lat_k0_residual_soa(L, r, z, t);
        return;
    }
    apply_A(h, L, l, z, t);
#pragma omp parallel for schedule(static) if (v->n > MG_PAR_MIN)
    for (size_t i = 0; i < 3 * v->n; i++)
        t[i] = r[i] - t[i];
}

static void axis_table(const mg_level *F, const mg_level *C, int c, struct axis_tab *t)
{
    for (int f = 0; f < F->s[c]; f++) {
        int I[2];
        t->ns[f] = supp1a(F, c, f, I);
        for (int k = 0; k < t->ns[f]; k++) {
            t->si[f][k] = I[k];
            t->sw[f][k] = w1a(F, c, f, I[k]);
        }
    }
    for (int I = 0; I < C->s[c]; I++) {
        int lo = F->cz[c] ? 2 * I - 1 : I, hi = F->cz[c] ? 2 * I + 1 : I;
        t->nn[I] = 0;
        for (int f = lo; f <= hi; f++) {
            const int q = F->pw[c] ? lv_step(F, c, f, 0) : f; /* clipped on the others */
            if (q < 0 || q > F->s[c] - 1)
                continue;
            t->ni[I][t->nn[I]] = q;
            t->nw[I][t->nn[I]++] = w1a(F, c, q, I);
        }
    }
}

/* rc = P^T rf (gather over the fine neighbourhood of each coarse node) */
static void restrict_(mg_hier *h, int l, const float *rf, float *rc)
{
    mg_level *F = &h->lv[l], *C = &h->lv[l + 1];
    const axis_tab *T = h->tab[l];
    const size_t es = l ? 3 : 1, cs = l ? 1 : F->n; /* fine entry (i, c) at es*i + cs*c */
#pragma omp parallel for schedule(static) if (C->n > MG_PAR_MIN / 8)
    for (int IZ = 0; IZ < C->s[2]; IZ++)
        for (int IY = 0; IY < C->s[1]; IY++) {
            float *out = rc + 3 * lvnode(C, 0, IY, IZ);
            for (int IX = 0; IX < C->s[0]; IX++) {
                double a0 = 0, a1 = 0, a2 = 0;
                for (int kz = 0; kz < T[2].nn[IZ]; kz++)
                    for (int ky = 0; ky < T[1].nn[IY]; ky++) {
                        const int fz = T[2].ni[IZ][kz], fy = T[1].ni[IY][ky];
                        double wyz = T[1].nw[IY][ky] * T[2].nw[IZ][kz];
                        const float *q = rf + es * lvnode(F, 0, fy, fz);
                        for (int kx = 0; kx < T[0].nn[IX]; kx++) {
                            const int fx = T[0].ni[IX][kx];
                            double w = wyz * T[0].nw[IX][kx];
                            a0 += w * q[es * fx];
                            a1 += w * q[es * fx + cs];
                            a2 += w * q[es * fx + 2 * cs];
                        }
                    }
                out[3 * IX] = a0;
                out[3 * IX + 1] = a1;
                out[3 * IX + 2] = a2;
            }
        }
}

/* zf += P zc */
static void prolong_add(mg_hier *h, int l, const float *zc, float *zf)
{
    mg_level *F = &h->lv[l], *C = &h->lv[l + 1];
    const axis_tab *T = h->tab[l];
    const size_t es = l ? 3 : 1, cs = l ? 1 : F->n; /* fine entry (i, c) at es*i + cs*c */
#pragma omp parallel for schedule(static) if (F->n > MG_PAR_MIN)
    for (int z = 0; z < F->s[2]; z++)
        for (int y = 0; y < F->s[1]; y++) {
            float *out = zf + es * lvnode(F, 0, y, z);
            for (int a = 0; a < T[2].ns[z]; a++)
                for (int b = 0; b < T[1].ns[y]; b++) {
                    const double wyz = T[2].sw[z][a] * T[1].sw[y][b];
                    const float *q = zc + 3 * lvnode(C, 0, T[1].si[y][b], T[2].si[z][a]);
                    for (int x = 0; x < F->s[0]; x++) {
                        const int i0 = T[0].si[x][0], n = T[0].ns[x];
                        double w0 = wyz * T[0].sw[x][0];
                        double a0 = w0 * q[3 * i0], a1 = w0 * q[3 * i0 + 1], a2 = w0 * q[3 * i0 + 2];
                        if (n == 2) {
                            const int i1 = T[0].si[x][1];
                            double w1v = wyz * T[0].sw[x][1];
                            a0 += w1v * q[3 * i1];
                            a1 += w1v * q[3 * i1 + 1];
                            a2 += w1v * q[3 * i1 + 2];
                        }
                        out[es * x] += a0;
                        out[es * x + cs] += a1;
                        out[es * x + 2 * cs] += a2;
                    }
                }
        }
}

static void vcycle(mg_hier *h, const struct lattice *L, int l, const float *r, float *z)
{
    mg_level *v = &h->lv[l];
    if (l == h->nlev - 1) {
        solve_coarsest(h, r, z);
        return;
    }
    jacobi(v, l, r, z, 0);
    for (int k = 1; k < h->nu; k++) {
        residual(h, L, l, r, z, v->t);
        jacobi(v, l, v->t, z, 1);
    }
    residual(h, L, l, r, z, v->t);
    mg_level *c = &h->lv[l + 1];
    restrict_(h, l, v->t, c->r);
    vcycle(h, L, l + 1, c->r, c->z);
    prolong_add(h, l, c->z, z);
    for (int k = 0; k < h->nu; k++) {
        residual(h, L, l, r, z, v->t);
        jacobi(v, l, v->t, z, 1);
    }
}

void mg_apply(mg_hier *h, const struct lattice *L, const double *r, double *z)
{
    mg_level *v = &h->lv[0];
    lattice_vec_to_comp(L, r, 1.0, v->r);
    vcycle(h, L, 0, v->r, v->z);
    lattice_vec_from_comp(L, v->z, z);
}

void mg_apply_f(mg_hier *h, const struct lattice *L, const float *r, float *z) { vcycle(h, L, 0, r, z); }

void mg_fine_apply(mg_hier *h, const struct lattice *L, const double *u, double *y)
{
    mg_level *v = &h->lv[0];
    lattice_vec_to_comp(L, u, 1.0, v->r);
    apply_A(h, L, 0, v->r, v->t);
    lattice_vec_from_comp(L, v->t, y);
}

/* the coarse level's operator and its Galerkin definition P^T A_{l-1} P applied to
 * the same vector: a check of the stored stencils and of apply_A (tests) */
int mg_level_apply(mg_hier *h, const struct lattice *L, int l, int galerkin, const float *x, float *y)
{
    if (l < 1 || l >= h->nlev)
        return -1;
    if (!galerkin) {
        apply_A(h, L, l, x, y);
        return 0;
    }
    const size_t nf = 3 * h->lv[l - 1].n;
    float *zf = calloc(nf, sizeof(float)), *tf = malloc(nf * sizeof(float));
    if (!zf || !tf) {
        free(zf);
        free(tf);
        return -1;
    }
    prolong_add(h, l - 1, x, zf);
    apply_A(h, L, l - 1, zf, tf);
    restrict_(h, l - 1, tf, y);
    free(zf);
    free(tf);
    return 0;
}

int mg_levels(const mg_hier *h) { return h->nlev; }
long mg_rows_rebuilt(const mg_hier *h) { return h->rows_rebuilt; }

size_t mg_bytes(const mg_hier *h)
{
    size_t b = sizeof *h + (size_t)h->nc * h->nc * 8 + h->nslots;
    for (int l = 0; l < h->nlev; l++) {
        const mg_level *v = &h->lv[l];
        b += v->n * (BS * 4 + 1 + sizeof(size_t) + 3 * 3 * 4) + (l == 1 ? 2 * v->n * NB * BS * sizeof(float) : 0);
        if (l > 0)
            b += v->n * (NB * BS * sizeof(float) + sizeof *v->row) + TCLASSES * NB * BS * sizeof(float);
    }
    if (h->geo || h->G) /* + G and the geometry; A1g (8 bytes per entry) takes the place of M1 + M2 */
        b += h->nslots * GW * sizeof(float) + (h->geo ? 3 * h->lv[0].n * sizeof(double) : 0);
    return b;
}
