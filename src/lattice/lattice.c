/* lattice.c — the paper's cubic n.n. + n.n.n. spring network (Sec. II.A, II.C):
 * geometry and spring slots, natural lengths from theta_L (eqs. eqna0-eqna2),
 * energy (eqnEne) and node forces (eq. 3) by a matrix-free plane/direction kernel. */
#include "lattice/lattice_impl.h"
#include "lattice/bigmem.h"

#include <math.h>
#include <stdlib.h>
#include <unistd.h>
#include <string.h>

const int LAT_DIR[LAT_NDIR][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, -1, 0},
                                  {1, 0, 1}, {1, 0, -1}, {0, 1, 1}, {0, 1, -1}};

/* alive = valid and not broken, from the broken flags */
static void set_alive(lattice *L)
{
    for (size_t s = 0; s < lattice_n_slots(L); s++)
        L->alive[s] = (uint8_t)(lattice_slot_valid(L, s) && !L->broken[s]);
}

double lattice_run_bytes(const df_params *p)
{
    /* ~1800 bytes per node for a run (measured 2026-12-15: maximum RSS 219 MB of the
     * 50^3 run with fracture caches and checkpoints, 1650 B/node; the solver alone
     * 913 MB at 100^3, 886 B/node; docs/mechanics.md) */
    return 1800.0 * (double)(p->lattice.N_x + 1) * (double)(p->lattice.N_y + 1) * (double)(p->lattice.N_z + 1);
}

double lattice_machine_bytes(void)
{
    const char *t = getenv("DRYFRAC_MEM_BYTES"); /* test hook: a machine of this size */
    if (t && *t) {
        char *end;
        double v = strtod(t, &end);
        if (!*end && v > 0)
            return v;
    }
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? (double)pages * (double)page : 0.0;
}

size_t lattice_params_nodes(const df_params *p)
{
    const int per = p->lattice.boundary_xy == BOUNDARY_PERIODIC;
    return (size_t)(p->lattice.N_x + !per) * (size_t)(p->lattice.N_y + !per) * (size_t)(p->lattice.N_z + 1);
}

int lattice_create(const df_params *p, lattice **out, df_error *e)
{
    *out = NULL;
    /* periodic in x and y: N nodes per row (node N is node 0), else N + 1 */
    const int per = p->lattice.boundary_xy == BOUNDARY_PERIODIC;
    int sx = p->lattice.N_x + !per, sy = p->lattice.N_y + !per, sz = p->lattice.N_z + 1;
    if (sx < 2 || sy < 2 || sz < 2 || sx > LAT_MAXROW || sy > LAT_MAXROW || sz > LAT_MAXROW)
        return df_error_set(e, DF_EINPUT, "lattice: N_x, N_y, N_z must be in [1, %d] (got %d, %d, %d)", LAT_MAXROW - 1,
                            p->lattice.N_x, p->lattice.N_y, p->lattice.N_z);
    if (per && (sx < 3 || sy < 3))
        return df_error_set(e, DF_EINPUT, "lattice: boundary_xy = periodic needs N_x, N_y >= 3 (got %d, %d)", sx, sy);
    /* Refuse up front what cannot fit, with a clear message instead of the OOM
     * killer mid-run (an ensemble's --jobs checks the sum: ens_run_all). */
    double need = lattice_run_bytes(p), have = lattice_machine_bytes();
    if (have > 0 && need > LAT_MEM_FRACTION * have)
        return df_error_set(e, DF_EINPUT, "lattice: %d x %d x %d cells need about %.1f GB, this machine has %.1f GB",
                            sx - 1, sy - 1, sz - 1, need / 1e9, have / 1e9);
    lattice *L = calloc(1, sizeof *L);
    if (!L)
        return df_error_set(e, DF_EMEM, "lattice: out of memory");
    L->sx = sx;
    L->sy = sy;
    L->sz = sz;
    L->n = (size_t)sx * sy * sz;
    L->periodic = per;
    L->st = (lat_stencil){{sx, sy, sz}, per};
    L->ndof = 3 * L->n + (per ? 2 : 0);
    L->theta_S = p->water.theta_S;
    L->kappa = p->elastic.kappa;
    L->exact_hessian = 1;
    L->rest = malloc(sizeof(double) * LAT_NDIR * sz);
    L->theta = malloc(sizeof(double) * sz);
    L->x = bigmem_alloc(sizeof(double) * L->ndof);
    L->broken = bigmem_alloc((size_t)LAT_NDIR * L->n);
    L->alive = bigmem_alloc((size_t)LAT_NDIR * L->n);
    if (!L->rest || !L->theta || !L->x || !L->broken || !L->alive) {
        lattice_free(L);
        return df_error_set(e, DF_EMEM, "lattice: out of memory for %zu nodes", (size_t)sx * sy * sz);
    }
    for (int d = 0; d < LAT_NDIR; d++) {
        const int *o = LAT_DIR[d];
        L->k[d] = d < 3 ? p->elastic.k1 : p->elastic.k2;
        L->a0[d] = d < 3 ? 1.0 : sqrt(2.0);
        L->off[d] = o[0] + (long)sx * (o[1] + (long)sy * o[2]);
        int lo[3], hi[3];
        lat_dir_range(L, d, lo, hi);
        L->n_springs += (size_t)(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
    }
    set_alive(L);
    for (int Z = 0; Z < sz; Z++)
        L->theta[Z] = L->theta_S;
    lattice_set_theta(L, L->theta, L->theta_S, L->kappa);
    lattice_reset_positions(L);
    *out = L;
    return DF_OK;
}

void lattice_free(lattice *L)
{
    if (!L)
        return;
    free(L->rest);
    free(L->theta);
    bigmem_free(L->x);
    bigmem_free(L->broken);
    bigmem_free(L->alive);
    free(L);
}

void lattice_dims(const lattice *L, int *sx, int *sy, int *sz)
{
    *sx = L->sx;
    *sy = L->sy;
    *sz = L->sz;
}
size_t lattice_n_nodes(const lattice *L) { return L->n; }
size_t lattice_n_dof(const lattice *L) { return L->ndof; }
int lattice_periodic(const lattice *L) { return L->periodic; }
lat_stencil lattice_stencil(const lattice *L) { return L->st; }

void lattice_periods(const lattice *L, double per[2])
{
    per[0] = L->periodic ? L->x[3 * L->n] : 0.0;
    per[1] = L->periodic ? L->x[3 * L->n + 1] : 0.0;
}

size_t lattice_spring_far(const lattice *L, size_t sid, int w[2]) { return lat_slot_far(L, sid, w); }
size_t lattice_node(const lattice *L, int X, int Y, int Z) { return (size_t)X + (size_t)L->sx * (Y + (size_t)L->sy * Z); }
size_t lattice_n_slots(const lattice *L) { return (size_t)LAT_NDIR * L->n; }
size_t lattice_spring_id(const lattice *L, int X, int Y, int Z, int d) { return (size_t)d * L->n + lattice_node(L, X, Y, Z); }

static void node_xyz(const lattice *L, size_t i, int *X, int *Y, int *Z)
{
    *X = (int)(i % L->sx);
    *Y = (int)((i / L->sx) % L->sy);
    *Z = (int)(i / ((size_t)L->sx * L->sy));
}

void lattice_spring_ends(const lattice *L, size_t sid, int *X, int *Y, int *Z, int *d)
{
    *d = (int)(sid / L->n);
    node_xyz(L, sid % L->n, X, Y, Z);
}

int lattice_slot_valid(const lattice *L, size_t sid)
{
    if (sid >= lattice_n_slots(L))
        return 0;
    int X, Y, Z, d;
    lattice_spring_ends(L, sid, &X, &Y, &Z, &d);
    int lo[3], hi[3];
    lat_dir_range(L, d, lo, hi);
    return X >= lo[0] && X <= hi[0] && Y >= lo[1] && Y <= hi[1] && Z >= lo[2] && Z <= hi[2];
}

size_t lattice_n_springs(const lattice *L) { return L->n_springs; }
int lattice_is_broken(const lattice *L, size_t sid) { return sid < lattice_n_slots(L) && L->broken[sid]; }

void lattice_break(lattice *L, size_t sid)
{
    if (!lattice_slot_valid(L, sid) || L->broken[sid])
        return;
    L->broken[sid] = 1;
    L->alive[sid] = 0;
    L->n_broken++;
    L->broken_version++;
}

size_t lattice_n_broken(const lattice *L) { return L->n_broken; }
uint64_t lattice_broken_version(const lattice *L) { return L->broken_version; }

void lattice_set_theta(lattice *L, const double *theta_layer, double theta_S, double kappa)
{
    if (theta_layer != L->theta)
        memcpy(L->theta, theta_layer, sizeof(double) * L->sz);
    L->theta_S = theta_S;
    L->kappa = kappa;
    for (int d = 0; d < LAT_NDIR; d++) {
        int dz = LAT_DIR[d][2];
        for (int Z = 0; Z < L->sz; Z++) {
            int Z2 = Z + dz;
            if (Z2 < 0 || Z2 >= L->sz)
                Z2 = Z;
            /* eq. eqna0: a = a0 (1 + kappa((theta_a + theta_b)/2 - theta_S)) */
            L->rest[d * L->sz + Z] = L->a0[d] * (1.0 + kappa * (0.5 * (L->theta[Z] + L->theta[Z2]) - theta_S));
        }
    }
}

const double *lattice_theta(const lattice *L) { return L->theta; }
void lattice_set_exact_hessian(lattice *L, int exact) { L->exact_hessian = exact != 0; }

double lattice_rest_length(const lattice *L, size_t sid)
{
    int X, Y, Z, d;
    lattice_spring_ends(L, sid, &X, &Y, &Z, &d);
    return L->rest[d * L->sz + Z];
}

double lattice_spring_length(const lattice *L, size_t sid)
{
    int w[2];
    size_t i = sid % L->n, j = lat_slot_far(L, sid, w);
    const double *xi = L->x + 3 * i, *xj = L->x + 3 * j;
    double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
    if (w[0] | w[1]) { /* across a periodic seam: the image of the far end */
        dx += w[0] * L->x[3 * L->n];
        dy += w[1] * L->x[3 * L->n + 1];
    }
    return sqrt(dx * dx + dy * dy + dz * dz);
}

double lattice_spring_force(const lattice *L, size_t sid)
{
    if (!lattice_slot_valid(L, sid) || L->broken[sid])
        return 0.0;
    int d = (int)(sid / L->n);
    return L->k[d] * (lattice_spring_length(L, sid) - lattice_rest_length(L, sid));
}

static double spring_energy(const lattice *L, size_t sid)
{
    int d = (int)(sid / L->n);
    double dl = lattice_spring_length(L, sid) - lattice_rest_length(L, sid);
    return 0.5 * L->k[d] * dl * dl;
}

/* Energy of the springs starting in plane Z (fixed order: d, Y, X). */
static double plane_energy(const lattice *L, int Z)
{
    double e = 0.0;
    for (int d = 0; d < LAT_NDIR; d++) {
        int lo[3], hi[3];
        lat_dir_range(L, d, lo, hi);
        if (Z < lo[2] || Z > hi[2])
            continue;
        for (int Y = lo[1]; Y <= hi[1]; Y++)
            for (int X = lo[0]; X <= hi[0]; X++) {
                size_t sid = lattice_spring_id(L, X, Y, Z, d);
                if (!L->broken[sid])
                    e += spring_energy(L, sid);
            }
    }
    return e;
}

double lattice_energy(const lattice *L)
{
    double ep[LAT_MAXROW];
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < L->sz; Z++)
        ep[Z] = plane_energy(L, Z);
    double e = 0.0;
    for (int Z = 0; Z < L->sz; Z++)
        e += ep[Z];
    return e;
}

/* Serial, used for output only. */
static void split_energy(const lattice *L, double *E_node, double *E_layer)
{
    for (int d = 0; d < LAT_NDIR; d++) {
        int lo[3], hi[3];
        lat_dir_range(L, d, lo, hi);
        for (int Z = lo[2]; Z <= hi[2]; Z++)
            for (int Y = lo[1]; Y <= hi[1]; Y++)
                for (int X = lo[0]; X <= hi[0]; X++) {
                    size_t i = lattice_node(L, X, Y, Z), sid = (size_t)d * L->n + i;
                    if (L->broken[sid])
                        continue;
                    double h = 0.5 * spring_energy(L, sid);
                    if (E_node) {
                        E_node[i] += h;
                        E_node[lat_slot_far(L, sid, NULL)] += h;
                    }
                    if (E_layer) {
                        E_layer[Z] += h;
                        E_layer[Z + LAT_DIR[d][2]] += h;
                    }
                }
    }
}

void lattice_layer_energy(const lattice *L, double *E_layer)
{
    memset(E_layer, 0, sizeof(double) * L->sz);
    split_energy(L, NULL, E_layer);
}

void lattice_node_energy(const lattice *L, double *E_node)
{
    memset(E_node, 0, sizeof(double) * L->n);
    split_energy(L, E_node, NULL);
}

double *lattice_positions(lattice *L) { return L->x; }
const double *lattice_positions_const(const lattice *L) { return L->x; }

void lattice_reset_positions(lattice *L)
{
    for (int Z = 0; Z < L->sz; Z++)
        for (int Y = 0; Y < L->sy; Y++)
            for (int X = 0; X < L->sx; X++) {
                double *r = L->x + 3 * lattice_node(L, X, Y, Z);
                r[0] = X;
                r[1] = Y;
                r[2] = Z;
            }
    if (L->periodic) { /* the periods of the undeformed lattice: N a0 */
        L->x[3 * L->n] = L->sx;
        L->x[3 * L->n + 1] = L->sy;
    }
}

int lat_clip_box(const lattice *L, const int lo[3], const int hi[3], int clo[3], int chi[3])
{
    int s[3] = {L->sx, L->sy, L->sz};
    for (int c = 0; c < 3; c++) {
        clo[c] = lo[c] < 0 ? 0 : lo[c];
        chi[c] = hi[c] > s[c] - 1 ? s[c] - 1 : hi[c];
        if (clo[c] > chi[c])
            return 0;
    }
    return 1;
}

/* ---- the matrix-free kernel ------------------------------------------------ */

/* The spring Hessian k[(1 - a/l)(I - nn^T) + nn^T] applied to u is c1 u + c2 (r.u) r with
 * c1 = k(1 - a/l), c2 = (k - c1)/l^2 (r2 = l^2); Gauss-Newton (gn = 1): c1 = max(c1, 0),
 * compressed springs lose the negative transverse term. l = 0 is guarded (finite scalars). */
static inline __attribute__((always_inline)) void hess_scalars(double kk, double a, double r2, double gn,
                                                               double *c1, double *c2)
{
    double l = sqrt(r2);
    double il = 1.0 / (l + (double)(l == 0.0));
    double c = kk * (1.0 - a * il);
    c += gn * (0.5 * (c + fabs(c)) - c);
    *c1 = c;
    *c2 = (kk - c) * il * il;
}

/* One row of springs of direction d: nodes base+X0 .. base+X0+m-1 (two-pass:
 * vectorisable spring loop into row buffers, then the two scatter loops). */
static double row_kernel(const lattice *L, lat_op op, int d, double a, size_t i0, int m, long off, const double *x,
                         const double *v, const float *G, double *y, double *fx, double *fy, double *fz, double *ee)
{
    const double kd = L->k[d];
    const uint8_t *br = L->broken + (size_t)d * L->n + i0;
    const double *xi = x + 3 * i0, *xj = x + 3 * (size_t)((long)i0 + off);
    const double gn = L->exact_hessian ? 0.0 : 1.0;
    double e = 0.0;
    if (op == LAT_OP_GRAD) {
        for (int t = 0; t < m; t++) {
            double dx = xj[3 * t] - xi[3 * t], dy = xj[3 * t + 1] - xi[3 * t + 1], dz = xj[3 * t + 2] - xi[3 * t + 2];
            double l = sqrt(dx * dx + dy * dy + dz * dz);
            double kk = kd * (double)(1 - br[t]);
            double dl = l - a;
            ee[t] = 0.5 * kk * dl * dl;
            double c = kk * dl / (l + (double)(l == 0.0)); /* |r| = 0: direction undefined, force 0 */
            fx[t] = c * dx;
            fy[t] = c * dy;
            fz[t] = c * dz;
        }
        for (int t = 0; t < m; t++) /* fixed-order sum, kept out of the vector loop */
            e += ee[t];
    } else if (op == LAT_OP_HESS) {
        const double *vi = v + 3 * i0, *vj = v + 3 * (size_t)((long)i0 + off);
        for (int t = 0; t < m; t++) {
            double dx = xj[3 * t] - xi[3 * t], dy = xj[3 * t + 1] - xi[3 * t + 1], dz = xj[3 * t + 2] - xi[3 * t + 2];
            double ux = vj[3 * t] - vi[3 * t], uy = vj[3 * t + 1] - vi[3 * t + 1], uz = vj[3 * t + 2] - vi[3 * t + 2];
            double c1, c2;
            hess_scalars(kd * (double)(1 - br[t]), a, dx * dx + dy * dy + dz * dz, gn, &c1, &c2);
            c2 *= dx * ux + dy * uy + dz * uz;
            fx[t] = c1 * ux + c2 * dx;
            fy[t] = c1 * uy + c2 * dy;
            fz[t] = c1 * uz + c2 * dz;
        }
    } else if (op == LAT_OP_BLK) {
        /* the frozen block B = c1 I + g g^T of lattice_hess_blocks(_box), masked */
        const double *vi = v + 3 * i0, *vj = v + 3 * (size_t)((long)i0 + off);
        const size_t n = L->n;
        const float *g0 = G + (LAT_HB * (size_t)d) * n + i0, *g1 = g0 + n, *g2 = g1 + n, *g3 = g2 + n;
        for (int t = 0; t < m; t++) {
            double ux = vj[3 * t] - vi[3 * t], uy = vj[3 * t + 1] - vi[3 * t + 1], uz = vj[3 * t + 2] - vi[3 * t + 2];
            double msk = (double)(1 - br[t]);
            double c1 = msk * (double)g0[t], wx = g1[t], wy = g2[t], wz = g3[t];
            double wu = msk * (wx * ux + wy * uy + wz * uz);
            fx[t] = c1 * ux + wu * wx;
            fy[t] = c1 * uy + wu * wy;
            fz[t] = c1 * uz + wu * wz;
        }
    } else {
        const double *vi = v + 3 * i0, *vj = v + 3 * (size_t)((long)i0 + off);
        const int *o = LAT_DIR[d];
        double inv = 1.0 / L->a0[d];
        double nx = o[0] * inv, ny = o[1] * inv, nz = o[2] * inv;
        for (int t = 0; t < m; t++) {
            double ux = vj[3 * t] - vi[3 * t], uy = vj[3 * t + 1] - vi[3 * t + 1], uz = vj[3 * t + 2] - vi[3 * t + 2];
            double kk = kd * (double)(1 - br[t]);
            double nu = kk * (nx * ux + ny * uy + nz * uz);
            fx[t] = nu * nx;
            fy[t] = nu * ny;
            fz[t] = nu * nz;
        }
    }
    double *yi = y + 3 * i0, *yj = y + 3 * (size_t)((long)i0 + off);
    for (int t = 0; t < m; t++) {
        yi[3 * t] -= fx[t];
        yi[3 * t + 1] -= fy[t];
        yi[3 * t + 2] -= fz[t];
    }
    for (int t = 0; t < m; t++) {
        yj[3 * t] += fx[t];
        yj[3 * t + 1] += fy[t];
        yj[3 * t + 2] += fz[t];
    }
    return e;
}

/* The same operations for the springs of a run that crosses a periodic seam: the
 * far end's image x_j + w L (L the periods, x[3n], x[3n+1]), the periods' share of
 * v likewise, and the period entries of y, dE/dL = sum w f, into pg (y = NULL: pg
 * only). Scalar: a wrapping run is one column or one row of a plane. */
static double wrap_kernel(const lattice *L, lat_op op, int d, double a, size_t i0, int m, long off, const int w[2],
                          const double *x, const double *v, const float *G, double *y, double pg[2])
{
    const size_t n = L->n;
    const double kd = L->k[d], gn = L->exact_hessian ? 0.0 : 1.0;
    const double *per = x ? x + 3 * n : NULL, *vper = v ? v + 3 * n : NULL;
    const int *o = LAT_DIR[d];
    const double inv = 1.0 / L->a0[d], nx = o[0] * inv, ny = o[1] * inv, nz = o[2] * inv;
    double e = 0.0;
    for (int t = 0; t < m; t++) {
        const size_t i = i0 + (size_t)t, j = (size_t)((long)i + off), sid = (size_t)d * n + i;
        const double kk = kd * (double)(1 - L->broken[sid]);
        double r[3] = {0, 0, 0}, u[3] = {0, 0, 0}, f[3];
        if (x) {
            for (int c = 0; c < 3; c++)
                r[c] = x[3 * j + c] - x[3 * i + c];
            r[0] += w[0] * per[0];
            r[1] += w[1] * per[1];
        }
        if (v) {
            for (int c = 0; c < 3; c++)
                u[c] = v[3 * j + c] - v[3 * i + c];
            u[0] += w[0] * vper[0];
            u[1] += w[1] * vper[1];
        }
        if (op == LAT_OP_GRAD) {
            double l = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), dl = l - a;
            e += 0.5 * kk * dl * dl;
            double c = kk * dl / (l + (double)(l == 0.0));
            for (int q = 0; q < 3; q++)
                f[q] = c * r[q];
        } else if (op == LAT_OP_HESS) {
            double c1, c2;
            hess_scalars(kk, a, r[0] * r[0] + r[1] * r[1] + r[2] * r[2], gn, &c1, &c2);
            c2 *= r[0] * u[0] + r[1] * u[1] + r[2] * u[2];
            for (int q = 0; q < 3; q++)
                f[q] = c1 * u[q] + c2 * r[q];
        } else if (op == LAT_OP_BLK) {
            const float *g0 = G + (LAT_HB * (size_t)d) * n + i;
            double msk = (double)(1 - L->broken[sid]), c1 = msk * (double)g0[0];
            double wv[3] = {g0[n], g0[2 * n], g0[3 * n]};
            double wu = msk * (wv[0] * u[0] + wv[1] * u[1] + wv[2] * u[2]);
            for (int q = 0; q < 3; q++)
                f[q] = c1 * u[q] + wu * wv[q];
        } else {
            double nu = kk * (nx * u[0] + ny * u[1] + nz * u[2]);
            f[0] = nu * nx, f[1] = nu * ny, f[2] = nu * nz;
        }
        for (int q = 0; q < 3 && y; q++) {
            y[3 * i + q] -= f[q];
            y[3 * j + q] += f[q];
        }
        pg[0] += w[0] * f[0];
        pg[1] += w[1] * f[1];
    }
    return e;
}

/* Start-node range [r0,r1] of the springs of direction d with at least one end in
 * box [lo,hi] (and the far end inside the lattice). */
static void box_dir_range(const lattice *L, int d, const int lo[3], const int hi[3], int r0[3], int r1[3])
{
    const int *o = LAT_DIR[d];
    int dlo[3], dhi[3];
    lat_dir_range(L, d, dlo, dhi);
    for (int c = 0; c < 3; c++) {
        r0[c] = lo[c] - (o[c] > 0 ? o[c] : 0);
        r1[c] = hi[c] - (o[c] < 0 ? o[c] : 0);
        if (r0[c] < dlo[c])
            r0[c] = dlo[c];
        if (r1[c] > dhi[c])
            r1[c] = dhi[c];
    }
}

static double plane_kernel(const lattice *L, lat_op op, int Z, const double *x, const double *v, const float *G,
                           double *y, const int lo[3], const int hi[3], double pg[2])
{
    double fx[LAT_MAXROW], fy[LAT_MAXROW], fz[LAT_MAXROW], ee[LAT_MAXROW];
    double e = 0.0;
    for (int d = 0; d < LAT_NDIR; d++) {
        int r0[3], r1[3];
        box_dir_range(L, d, lo, hi, r0, r1);
        if (Z < r0[2] || Z > r1[2] || r0[0] > r1[0])
            continue;
        double a = L->rest[d * L->sz + Z];
        for (int Y = r0[1]; Y <= r1[1]; Y++) {
            lat_seg sg[2];
            const int ns = lat_st_row_segs(&L->st, d, Y, Z, r0[0], r1[0], sg);
            for (int k = 0; k < ns; k++) {
                const size_t i0 = lattice_node(L, sg[k].x0, Y, Z);
                const int m = sg[k].x1 - sg[k].x0 + 1;
                if (sg[k].w[0] | sg[k].w[1])
                    e += wrap_kernel(L, op, d, a, i0, m, sg[k].off, sg[k].w, x, v, G, y, pg);
                else
                    e += row_kernel(L, op, d, a, i0, m, sg[k].off, x, v, G, y, fx, fy, fz, ee);
            }
        }
    }
    return e;
}

static double kernel_driver(const lattice *L, lat_op op, const double *x, const double *v, const float *G, double *y,
                            const int lo_in[3], const int hi_in[3])
{
    int glo[3], ghi[3];
    int s[3] = {L->sx, L->sy, L->sz};
    /* periodic: a box whose springs cross no seam as on a free lattice, any other box
     * as the whole lattice (every box entry is right, and the energy differs from the
     * box's by a constant of the box nodes); the whole lattice's y carries the periods'
     * gradient dE/dL (y[3n], y[3n+1]), summed per plane, then in plane order */
    const int full[3] = {0, 0, 0}, fullhi[3] = {s[0] - 1, s[1] - 1, s[2] - 1};
    const int whole = L->periodic && !lat_st_box_inside(&L->st, lo_in, hi_in);
    const int *lo = whole ? full : lo_in, *hi = whole ? fullhi : hi_in;
    double pgp[LAT_MAXROW][2];
    for (int c = 0; c < 3; c++) {
        glo[c] = lo[c] > 0 ? lo[c] - 1 : 0;
        ghi[c] = hi[c] < s[c] - 1 ? hi[c] + 1 : s[c] - 1;
    }
    double ep[LAT_MAXROW];
    const int z0 = glo[2], z1 = ghi[2];
    const long work = (long)(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (z1 - z0 + 1);
#pragma omp parallel if (work > LAT_PAR_NODES)
    {
#pragma omp for schedule(static)
        for (int Z = z0; Z <= z1; Z++)
            for (int Y = glo[1]; Y <= ghi[1]; Y++)
                memset(y + 3 * lattice_node(L, glo[0], Y, Z), 0, sizeof(double) * 3 * (ghi[0] - glo[0] + 1));
        /* springs from plane Z touch planes Z-1..Z+1: planes of one colour (Z mod 3) never collide */
        for (int col = 0; col < 3; col++) {
#pragma omp for schedule(static)
            for (int Z = z0 + col; Z <= z1; Z += 3) {
                pgp[Z][0] = pgp[Z][1] = 0.0;
                ep[Z] = plane_kernel(L, op, Z, x, v, G, y, lo, hi, pgp[Z]);
            }
        }
    }
    double e = 0.0;
    for (int Z = z0; Z <= z1; Z++)
        e += ep[Z];
    if (whole) {
        double g0 = 0.0, g1 = 0.0;
        for (int Z = z0; Z <= z1; Z++)
            g0 += pgp[Z][0], g1 += pgp[Z][1];
        y[3 * L->n] = g0;
        y[3 * L->n + 1] = g1;
    }
    return e;
}

double lat_kernel(const lattice *L, lat_op op, const double *x, const double *v, double *y, const int lo[3],
                  const int hi[3])
{
    return kernel_driver(L, op, x, v, NULL, y, lo, hi);
}

void lat_kernel_blocks(const lattice *L, const float *G, const double *v, double *y, const int lo[3], const int hi[3])
{
    kernel_driver(L, LAT_OP_BLK, NULL, v, G, y, lo, hi);
}

size_t lat_box_len(const int lo[3], const int hi[3])
{
    return (size_t)(hi[0] - lo[0] + 3) * (size_t)(hi[1] - lo[1] + 3) * (size_t)(hi[2] - lo[2] + 3);
}

/* The force of one spring of the frozen-block products: f = msk (c1 d + (w.d) w) for
 * the block (c1, w) = (g0, g1..g3) and the end difference d (the row, plane and box
 * kernels below share it; inlined into their vectorised loops). */
static inline __attribute__((always_inline)) void blk_force(float msk, float g0, float g1, float g2, float g3, float d0,
                                                            float d1, float d2, float *f0, float *f1, float *f2)
{
    const float c1 = msk * g0, wd = msk * (g1 * d0 + g2 * d1 + g3 * d2);
    *f0 = c1 * d0 + wd * g1;
    *f1 = c1 * d1 + wd * g2;
    *f2 = c1 * d2 + wd * g3;
}

/* The springs of direction d of the padded plane run at box index l0 (n_run slots,
 * whole rows with the ghost columns between them, whose blocks are zero): f =
 * c1 d + (w.d) w, d = u_j - u_i, taken from y_i and added to y_j. When the far run
 * overlaps the run (the in-plane directions) the forces go through t first. */
static __attribute__((noinline)) void box_run(long n_run, long loff, const float *restrict g0,
                                              const float *restrict g1, const float *restrict g2,
                                              const float *restrict g3, const float *restrict u0,
                                              const float *restrict u1, const float *restrict u2, float *restrict t0,
                                              float *restrict t1, float *restrict t2)
{
    for (long l = 0; l < n_run; l++) {
        const float d0 = u0[l + loff] - u0[l], d1 = u1[l + loff] - u1[l], d2 = u2[l + loff] - u2[l];
        blk_force(1.0f, g0[l], g1[l], g2[l], g3[l], d0, d1, d2, &t0[l], &t1[l], &t2[l]);
    }
}

static __attribute__((noinline)) void box_run_apart(long n_run, long loff, const float *restrict g0,
                                                    const float *restrict g1, const float *restrict g2,
                                                    const float *restrict g3, const float *restrict u0,
                                                    const float *restrict u1, const float *restrict u2,
                                                    float *restrict y0, float *restrict y1, float *restrict y2,
                                                    float *restrict z0, float *restrict z1, float *restrict z2)
{
    for (long l = 0; l < n_run; l++) {
        const float d0 = u0[l + loff] - u0[l], d1 = u1[l + loff] - u1[l], d2 = u2[l + loff] - u2[l];
        float f0, f1, f2;
        blk_force(1.0f, g0[l], g1[l], g2[l], g3[l], d0, d1, d2, &f0, &f1, &f2);
        y0[l] -= f0;
        y1[l] -= f1;
        y2[l] -= f2;
        z0[l] += f0;
        z1[l] += f1;
        z2[l] += f2;
    }
}

static __attribute__((noinline)) void box_acc(long n_run, float sgn, const float *restrict t0, const float *restrict t1,
                                              const float *restrict t2, float *restrict y0, float *restrict y1,
                                              float *restrict y2)
{
    for (long l = 0; l < n_run; l++) {
        y0[l] += sgn * t0[l];
        y1[l] += sgn * t1[l];
        y2[l] += sgn * t2[l];
    }
}

size_t lat_box_block_floats(const int lo[3], const int hi[3]) { return LAT_HB * (size_t)LAT_NDIR * lat_box_len(lo, hi); }

size_t lat_box_tmp_floats(const int lo[3], const int hi[3])
{
    return 3 * (size_t)(hi[0] - lo[0] + 3) * (size_t)(hi[1] - lo[1] + 3);
}

void lat_kernel_blocks_box(const lattice *L, const float *Gb, const float *u, float *y, float *tmp, const int lo[3],
                           const int hi[3])
{
    const size_t len = lat_box_len(lo, hi);
    const long bx = hi[0] - lo[0] + 3, by = hi[1] - lo[1] + 3; /* strides of lat_box_index */
    const long plane = bx * by;
    memset(y, 0, 3 * len * sizeof *y);
    for (int d = 0; d < LAT_NDIR; d++) {
        int r0[3], r1[3];
        box_dir_range(L, d, lo, hi, r0, r1);
        if (r0[0] > r1[0] || r0[1] > r1[1] || r0[2] > r1[2])
            continue;
        const int *o = LAT_DIR[d];
        const long loff = o[0] + bx * (o[1] + by * o[2]);
        /* one run per plane: from the first slot of row r0[1] to the last of row r1[1] */
        const long n_run = (long)(r1[1] - r0[1]) * bx + (r1[0] - r0[0] + 1);
        const float *g = Gb + (LAT_HB * (size_t)d) * len;
        for (int Z = r0[2]; Z <= r1[2]; Z++) {
            const size_t l0 = lat_box_index(lo, hi, r0[0], r0[1], Z);
            const float *g0 = g + l0, *g1 = g0 + len, *g2 = g1 + len, *g3 = g2 + len;
            const float *u0 = u + l0, *u1 = u0 + len, *u2 = u1 + len;
            float *y0 = y + l0, *y1 = y0 + len, *y2 = y1 + len;
            if (loff >= n_run || -loff >= n_run) {
                box_run_apart(n_run, loff, g0, g1, g2, g3, u0, u1, u2, y0, y1, y2, y0 + loff, y1 + loff, y2 + loff);
            } else {
                float *t0 = tmp, *t1 = tmp + plane, *t2 = tmp + 2 * plane;
                box_run(n_run, loff, g0, g1, g2, g3, u0, u1, u2, t0, t1, t2);
                box_acc(n_run, -1.0f, t0, t1, t2, y0, y1, y2);
                box_acc(n_run, 1.0f, t0, t1, t2, y0 + loff, y1 + loff, y2 + loff);
            }
        }
    }
}

size_t lattice_hess_block_floats(const lattice *L) { return LAT_HB * (size_t)LAT_NDIR * L->n; }

/* The block of every valid slot (broken ones too: the products mask them, so a
 * restored spring needs no new block), stored by component: G[(LAT_HB d + c) n + i]
 * for slot (d, i); invalid slots are not written (zero from the allocation). Rows
 * of valid slots are contiguous in X: the loop vectorises, square root included. */
/* The blocks of one run of m slots of direction d from node (X0, Y, Z). */
/* The loop of hess_block_run; inlined twice, with sh a constant: the run inside a row
 * keeps the shift-free loop that vectorises, a run across a periodic seam adds the
 * image shift (shx, shy). */
static inline __attribute__((always_inline)) void hess_block_loop(const double *xi, const double *xj, int m, float kf,
                                                                   float af, float gnf, const int sh, double shx,
                                                                   double shy, float *restrict g0, float *restrict g1,
                                                                   float *restrict g2, float *restrict g3)
{
    for (int t = 0; t < m; t++) {
        /* the spring vector in double (differences of positions ~N), the
         * rest in single precision: c1 = k(1 - a/l) keeps an absolute error
         * ~1e-7 k, far below what the inner CG's operator needs */
        double d0 = xj[3 * t] - xi[3 * t], d1 = xj[3 * t + 1] - xi[3 * t + 1];
        if (sh)
            d0 += shx, d1 += shy;
        const float r0 = (float)d0, r1 = (float)d1, r2 = (float)(xj[3 * t + 2] - xi[3 * t + 2]);
        const float l = sqrtf(r0 * r0 + r1 * r1 + r2 * r2);
        const float il = 1.0f / (l + (float)(l == 0.0f));
        float c = kf * (1.0f - af * il);
        c += gnf * (0.5f * (c + fabsf(c)) - c); /* Gauss-Newton: max(0, c) */
        const float w = sqrtf(kf - c) * il;     /* sqrt((k - c1)/l^2); k - c1 = k a/l >= 0 */
        g0[t] = c;
        g1[t] = w * r0;
        g2[t] = w * r1;
        g3[t] = w * r2;
    }
}

static void hess_block_run(const lattice *L, const double *x, float *G, int d, int X0, int Y, int Z, int m, long off,
                           const int w[2])
{
    const size_t n = L->n;
    const float gnf = L->exact_hessian ? 0.0f : 1.0f;
    const float kf = (float)L->k[d], af = (float)L->rest[d * L->sz + Z];
    const size_t i0 = lattice_node(L, X0, Y, Z);
    float *restrict g0 = G + (LAT_HB * (size_t)d) * n + i0, *restrict g1 = g0 + n, *restrict g2 = g1 + n,
                    *restrict g3 = g2 + n;
    const double *xi = x + 3 * i0, *xj = x + 3 * (size_t)((long)i0 + off);
    if (w[0] | w[1]) /* across a periodic seam: the far end's image */
        hess_block_loop(xi, xj, m, kf, af, gnf, 1, w[0] * x[3 * n], w[1] * x[3 * n + 1], g0, g1, g2, g3);
    else
        hess_block_loop(xi, xj, m, kf, af, gnf, 0, 0.0, 0.0, g0, g1, g2, g3);
}

void lattice_hess_blocks(const lattice *L, const double *x, float *G)
{
    const int sz = L->sz;
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < sz; Z++)
        for (int d = 0; d < LAT_NDIR; d++) {
            int lo[3], hi[3];
            lat_dir_range(L, d, lo, hi);
            if (Z < lo[2] || Z > hi[2])
                continue;
            for (int Y = lo[1]; Y <= hi[1]; Y++) {
                lat_seg sg[2];
                const int ns = lat_st_row_segs(&L->st, d, Y, Z, lo[0], hi[0], sg);
                for (int q = 0; q < ns; q++)
                    hess_block_run(L, x, G, d, sg[q].x0, Y, Z, sg[q].x1 - sg[q].x0 + 1, sg[q].off, sg[q].w);
            }
        }
}

/* The blocks for the springs with at least one end in box [lo,hi] (the springs
 * lat_kernel visits for that box); other slots are not touched. */
void lattice_hess_blocks_box(const lattice *L, const double *x, float *G, const int lo[3], const int hi[3])
{
    if (L->periodic) { /* as lat_kernel: the whole lattice */
        lattice_hess_blocks(L, x, G);
        return;
    }
    for (int d = 0; d < LAT_NDIR; d++) {
        int r0[3], r1[3];
        box_dir_range(L, d, lo, hi, r0, r1);
        if (r0[0] > r1[0] || r0[1] > r1[1] || r0[2] > r1[2])
            continue;
        for (int Z = r0[2]; Z <= r1[2]; Z++)
            for (int Y = r0[1]; Y <= r1[1]; Y++) {
                lat_seg sg[2];
                const int ns = lat_st_row_segs(&L->st, d, Y, Z, r0[0], r1[0], sg);
                for (int q = 0; q < ns; q++)
                    hess_block_run(L, x, G, d, sg[q].x0, Y, Z, sg[q].x1 - sg[q].x0 + 1, sg[q].off, sg[q].w);
            }
    }
}

void lattice_hess_blocks_boxlocal(const lattice *L, const double *x, float *Gb, const int lo[3], const int hi[3])
{
    const size_t n = L->n, len = lat_box_len(lo, hi);
    const float gnf = L->exact_hessian ? 0.0f : 1.0f;
    const long bx = hi[0] - lo[0] + 3;
    /* every (d, Z) writes its own blocks: the planes are shared out without a
     * barrier between directions, and the blocks do not depend on the thread count */
#pragma omp parallel if (lat_box_nodes(lo, hi) > LAT_PAR_NODES)
    for (int d = 0; d < LAT_NDIR; d++) {
        int r0[3], r1[3];
        box_dir_range(L, d, lo, hi, r0, r1);
        if (r0[0] > r1[0] || r0[1] > r1[1] || r0[2] > r1[2])
            continue;
        const int m = r1[0] - r0[0] + 1;
        const float kf = (float)L->k[d];
#pragma omp for schedule(static) nowait
        for (int Z = r0[2]; Z <= r1[2]; Z++) {
            const float af = (float)L->rest[d * L->sz + Z];
            for (int Y = r0[1]; Y <= r1[1]; Y++) {
                const size_t i0 = lattice_node(L, r0[0], Y, Z), l0 = lat_box_index(lo, hi, r0[0], Y, Z);
                float *restrict g0 = Gb + (LAT_HB * (size_t)d) * len + l0, *restrict g1 = g0 + len,
                                *restrict g2 = g1 + len, *restrict g3 = g2 + len;
                /* the slots between this row's and the next row's run: zero (the product's
                 * plane runs read them; nothing else of Gb is read) */
                if (Y < r1[1])
                    for (long t = m; t < bx; t++)
                        g0[t] = g1[t] = g2[t] = g3[t] = 0.0f;
                hess_block_loop(x + 3 * i0, x + 3 * (size_t)((long)i0 + L->off[d]), m, kf, af, gnf, 0, 0.0, 0.0, g0,
                                g1, g2, g3);
                const uint8_t *al = L->alive + (size_t)d * n + i0;
                for (int t = 0; t < m; t++) {
                    const float a = (float)al[t];
                    g0[t] *= a;
                    g1[t] *= a;
                    g2[t] *= a;
                    g3[t] *= a;
                }
            }
        }
    }
}

/* One row of m springs of direction +X (start nodes i, far ends i + 1, the next node
 * of the row): f = msk (c1 d + (w.d) w), d = u_j - u_i, added to y_i and taken from
 * y_j, in three passes. */
static __attribute__((noinline)) void blk_row(int m, float sgn, float *restrict y0, float *restrict y1, float *restrict y2,
                    const float *restrict u0, const float *restrict u1, const float *restrict u2, long off,
                    const float *restrict g0, const float *restrict g1, const float *restrict g2,
                    const float *restrict g3, const uint8_t *restrict al)
{
    float f0[LAT_MAXROW], f1[LAT_MAXROW], f2[LAT_MAXROW];
    for (int X = 0; X < m; X++) {
        const float d0 = u0[X + off] - u0[X], d1 = u1[X + off] - u1[X], d2 = u2[X + off] - u2[X];
        blk_force(sgn * (float)al[X], g0[X], g1[X], g2[X], g3[X], d0, d1, d2, &f0[X], &f1[X], &f2[X]);
    }
    for (int X = 0; X < m; X++) {
        y0[X] += f0[X];
        y1[X] += f1[X];
        y2[X] += f2[X];
    }
    float *restrict z0 = y0 + off, *restrict z1 = y1 + off, *restrict z2 = y2 + off;
    for (int X = 0; X < m; X++) {
        z0[X] -= f0[X];
        z1[X] -= f1[X];
        z2[X] -= f2[X];
    }
}

/* A run of n_run springs of one direction, f as in blk_row, where the far ends are
 * at least BLK_PLANE_MIN slots away or the far run does not overlap the run: a row,
 * or a whole plane's rows with the invalid slots between them (alive mask 0). The
 * loop-carried dependence y[l + off] -> y[l'] then has distance |off|, beyond any
 * vector length, so the vectorised loop keeps the scalar order of every y's terms
 * (the same bits as row by row). */
#define BLK_PLANE_MIN 32
static __attribute__((noinline)) void blk_plane(long n_run, float sgn, float *restrict y0, float *restrict y1,
                                                float *restrict y2, const float *restrict u0, const float *restrict u1,
                                                const float *restrict u2, long off, const float *restrict g0,
                                                const float *restrict g1, const float *restrict g2,
                                                const float *restrict g3, const uint8_t *restrict al)
{
#if defined(__GNUC__) && !defined(__clang__) /* clang has no ivdep (the fuzz and sanitizer builds) */
#pragma GCC ivdep
#endif
    for (long X = 0; X < n_run; X++) {
        const float d0 = u0[X + off] - u0[X], d1 = u1[X + off] - u1[X], d2 = u2[X + off] - u2[X];
        float f0, f1, f2;
        blk_force(sgn * (float)al[X], g0[X], g1[X], g2[X], g3[X], d0, d1, d2, &f0, &f1, &f2);
        y0[X] += f0;
        y1[X] += f1;
        y2[X] += f2;
        y0[X + off] -= f0;
        y1[X + off] -= f1;
        y2[X + off] -= f2;
    }
}

/* The block products' start, inside their parallel region: y = r (or 0), plane by
 * plane over the team. */
static void blk_residual_init(const lattice *L, const float *r, float *y)
{
    const size_t n = L->n, m_plane = (size_t)L->sx * L->sy;
#pragma omp for schedule(static)
    for (int Z = 0; Z < L->sz; Z++) {
        const size_t pbase = lattice_node(L, 0, 0, Z);
        for (int c = 0; c < 3; c++) {
            if (r)
                memcpy(y + c * n + pbase, r + c * n + pbase, sizeof(float) * m_plane);
            else
                memset(y + c * n + pbase, 0, sizeof(float) * m_plane);
        }
    }
}

/* blk_plane on the run of n_run start nodes from node i0 (y, u, g, al at node 0;
 * vectors by component, n apart) */
static void blk_plane_at(size_t n, long n_run, float sgn, float *y, const float *u, long off, const float *g,
                         const uint8_t *al, size_t i0)
{
    blk_plane(n_run, sgn, y + i0, y + n + i0, y + 2 * n + i0, u + i0, u + n + i0, u + 2 * n + i0, off, g + i0,
              g + n + i0, g + 2 * n + i0, g + 3 * n + i0, al + i0);
}

/* One run of m springs inside a row (y, u, g, al at its first start node; vectors by
 * component, n apart): blk_plane where the far run does not overlap it, else blk_row. */
static void blk_run(size_t n, int m, float sgn, float *y, const float *u, long off, const float *g, const uint8_t *al)
{
    if (off >= m || -off >= m)
        blk_plane_at(n, m, sgn, y, u, off, g, al, 0);
    else
        blk_row(m, sgn, y, y + n, y + 2 * n, u, u + n, u + 2 * n, off, g, g + n, g + 2 * n, g + 3 * n, al);
}

/* y = r - G u (r = NULL: y = G u), float, vectors by component (y[c*n + i]), in
 * scatter form: each spring is evaluated once and updates both its ends (the gather
 * form before 2026-12-20 evaluated it from either end: twice the block reads and the
 * flops). A spring from plane Z reaches planes Z-1..Z+1, so planes of one colour
 * (Z mod 3) run in parallel and the colours in turn: every y receives its terms in a
 * fixed order (colour, plane, direction, X), the same for any thread count. Rows run
 * over the start nodes whose far end is inside (lat_dir_range); the alive mask drops
 * the broken springs. Periodic lattices go to block_residual_periodic (the rows as
 * the stencil's runs). */
static void block_residual_periodic(const lattice *L, const float *G, const float *r, const float *u, float *y,
                                    int dof);

void lattice_block_residual(const lattice *L, const float *G, const float *r, const float *u, float *y)
{
    if (L->periodic) { /* the positions, the periods held fixed */
        block_residual_periodic(L, G, r, u, y, 0);
        return;
    }
    const size_t n = L->n;
    const int sz = L->sz;
    /* y = G u: every term with the opposite sign (exact), as the K0 kernel does */
    const float sgn = r ? 1.0f : -1.0f;
#pragma omp parallel
    {
        blk_residual_init(L, r, y);
        for (int col = 0; col < 3; col++) {
#pragma omp for schedule(static)
            for (int Z = col; Z < sz; Z += 3)
                for (int d = 0; d < LAT_NDIR; d++) {
                    int lo[3], hi[3];
                    lat_dir_range(L, d, lo, hi);
                    if (Z < lo[2] || Z > hi[2])
                        continue;
                    const long off = L->off[d];
                    const int m = hi[0] - lo[0] + 1;
                    if (off >= BLK_PLANE_MIN || -off >= BLK_PLANE_MIN) { /* every direction but +X */
                        const long n_run = (long)(hi[1] - lo[1]) * L->sx + m;
                        blk_plane_at(n, n_run, sgn, y, u, off, G + (LAT_HB * (size_t)d) * n, L->alive + (size_t)d * n,
                                     lattice_node(L, lo[0], lo[1], Z));
                        continue;
                    }
                    for (int Y = lo[1]; Y <= hi[1]; Y++) {
                        const size_t i0 = lattice_node(L, lo[0], Y, Z);
                        const float *g = G + (LAT_HB * (size_t)d) * n + i0;
                        blk_run(n, m, sgn, y + i0, u + i0, off, g, L->alive + (size_t)d * n + i0);
                    }
                }
        }
    }
}

void lattice_block_residual_dof(const lattice *L, const float *G, const float *r, const float *u, float *y)
{
    if (L->periodic)
        block_residual_periodic(L, G, r, u, y, 1);
    else
        lattice_block_residual(L, G, r, u, y);
}

/* The springs of a run across a periodic seam (one column, or one row of a y step), f
 * as in blk_row with d = u_j - u_i + w u_L (uper: the periods' entries of u; NULL: the
 * periods held fixed), and the periods' rows of y, -sum w f, into pg. Scalar: the
 * seam is one column and one row of each plane. */
static void blk_seam(const lattice *L, const float *G, float sgn, int d, size_t i0, int m, long off, const int w[2],
                     const float *u, const float *uper, float *y, double pg[2])
{
    const size_t n = L->n;
    const float *g = G + (LAT_HB * (size_t)d) * n;
    const uint8_t *al = L->alive + (size_t)d * n;
    for (int t = 0; t < m; t++) {
        const size_t i = i0 + (size_t)t, j = (size_t)((long)i + off);
        float d0 = u[j] - u[i], d1 = u[n + j] - u[n + i], d2 = u[2 * n + j] - u[2 * n + i];
        if (uper) {
            d0 += (float)w[0] * uper[0];
            d1 += (float)w[1] * uper[1];
        }
        float f0, f1, f2;
        blk_force(sgn * (float)al[i], g[i], g[n + i], g[2 * n + i], g[3 * n + i], d0, d1, d2, &f0, &f1, &f2);
        y[i] += f0;
        y[n + i] += f1;
        y[2 * n + i] += f2;
        y[j] -= f0;
        y[n + j] -= f1;
        y[2 * n + j] -= f2;
        pg[0] -= w[0] * (double)f0;
        pg[1] -= w[1] * (double)f1;
    }
}

/* lattice_block_residual on a periodic lattice: row by row as the stencil's runs
 * (lat_st_row_segs), the runs inside a row on the loops of the free lattice, the
 * runs across a seam through blk_seam. dof = 1: the periods are unknowns too (u, r,
 * y hold n_dof floats, the periods' entries after the 3n), else held fixed (3n).
 * Same plane colouring as the free kernel; the periods' rows summed per plane, then
 * in plane order: the same bits for any thread count. */
static void block_residual_periodic(const lattice *L, const float *G, const float *r, const float *u, float *y,
                                    int dof)
{
    const size_t n = L->n;
    const int sz = L->sz;
    const float sgn = r ? 1.0f : -1.0f;
    const float *uper = dof ? u + 3 * n : NULL;
    double pgp[LAT_MAXROW][2];
#pragma omp parallel
    {
        blk_residual_init(L, r, y);
        for (int col = 0; col < 3; col++) {
#pragma omp for schedule(static)
            for (int Z = col; Z < sz; Z += 3) {
                pgp[Z][0] = pgp[Z][1] = 0.0;
                for (int d = 0; d < LAT_NDIR; d++) {
                    int lo[3], hi[3];
                    lat_dir_range(L, d, lo, hi);
                    if (Z < lo[2] || Z > hi[2])
                        continue;
                    const float *g = G + (LAT_HB * (size_t)d) * n;
                    /* directions without an x step: consecutive rows off the y seam are one
                     * contiguous run of one offset, done as one blk_plane (the same operations
                     * in the same order as row by row); p_len > 0: such a run pending */
                    const int merge = LAT_DIR[d][0] == 0;
                    size_t p_i0 = 0;
                    long p_len = 0, p_off = 0;
                    for (int Y = lo[1]; Y <= hi[1]; Y++) {
                        lat_seg sg[2];
                        const int ns = lat_st_row_segs(&L->st, d, Y, Z, lo[0], hi[0], sg);
                        for (int k = 0; k < ns; k++) {
                            const size_t i0 = lattice_node(L, sg[k].x0, Y, Z);
                            const int m = sg[k].x1 - sg[k].x0 + 1;
                            const long off = sg[k].off;
                            const int run = merge && !(sg[k].w[0] | sg[k].w[1]) && (off >= BLK_PLANE_MIN || -off >= BLK_PLANE_MIN);
                            if (p_len > 0 && (!run || off != p_off || i0 != p_i0 + (size_t)p_len)) {
                                blk_plane_at(n, p_len, sgn, y, u, p_off, g, L->alive + (size_t)d * n, p_i0);
                                p_len = 0;
                            }
                            if (run) {
                                if (p_len == 0)
                                    p_i0 = i0, p_off = off;
                                p_len += m;
                                continue;
                            }
                            if (sg[k].w[0] | sg[k].w[1]) {
                                blk_seam(L, G, sgn, d, i0, m, off, sg[k].w, u, uper, y, pgp[Z]);
                                continue;
                            }
                            blk_run(n, m, sgn, y + i0, u + i0, off, g + i0, L->alive + (size_t)d * n + i0);
                        }
                    }
                    if (p_len > 0)
                        blk_plane_at(n, p_len, sgn, y, u, p_off, g, L->alive + (size_t)d * n, p_i0);
                }
            }
        }
    }
    if (!dof)
        return;
    double a0 = 0.0, a1 = 0.0;
    for (int Z = 0; Z < sz; Z++)
        a0 += pgp[Z][0], a1 += pgp[Z][1];
    y[3 * n] = (float)((r ? (double)r[3 * n] : 0.0) + a0);
    y[3 * n + 1] = (float)((r ? (double)r[3 * n + 1] : 0.0) + a1);
}

double lattice_energy_grad(const lattice *L, const double *x, double *g)
{
    int lo[3] = {0, 0, 0}, hi[3] = {L->sx - 1, L->sy - 1, L->sz - 1};
    return lat_kernel(L, LAT_OP_GRAD, x, NULL, g, lo, hi);
}

double lattice_energy_grad_box(const lattice *L, const double *x, double *g, const int lo[3], const int hi[3])
{
    int clo[3], chi[3];
    if (!lat_clip_box(L, lo, hi, clo, chi))
        return 0.0;
    return lat_kernel(L, LAT_OP_GRAD, x, NULL, g, clo, chi);
}

void lattice_hess_vec(const lattice *L, const double *x, const double *v, double *y)
{
    int lo[3] = {0, 0, 0}, hi[3] = {L->sx - 1, L->sy - 1, L->sz - 1};
    lat_kernel(L, LAT_OP_HESS, x, v, y, lo, hi);
}

double lattice_max_residual_box(const lattice *L, const int lo[3], const int hi[3])
{
    int clo[3], chi[3];
    if (!lat_clip_box(L, lo, hi, clo, chi))
        return 0.0;
    double *g = malloc(sizeof(double) * L->ndof);
    if (!g)
        return INFINITY;
    lat_kernel(L, LAT_OP_GRAD, L->x, NULL, g, clo, chi);
    double m = 0.0;
    for (int Z = clo[2]; Z <= chi[2]; Z++)
        for (int Y = clo[1]; Y <= chi[1]; Y++)
            for (int X = clo[0]; X <= chi[0]; X++) {
                const double *gi = g + 3 * lattice_node(L, X, Y, Z);
                double f = sqrt(gi[0] * gi[0] + gi[1] * gi[1] + gi[2] * gi[2]);
                if (isnan(f) || f > m)
                    m = f; /* NaN propagates */
            }
    if (L->periodic && clo[0] == 0 && clo[1] == 0 && clo[2] == 0 && chi[0] == L->sx - 1 && chi[1] == L->sy - 1 &&
        chi[2] == L->sz - 1) {
        double f = lattice_period_residual(L, g);
        if (isnan(f) || f > m)
            m = f;
    }
    free(g);
    return m;
}

double lattice_period_residual(const lattice *L, const double *g)
{
    if (!L->periodic)
        return 0.0;
    /* dE/dL_x = -(x force across the seam plane) = -(mean sigma_xx) L_y L_z: per node of the plane */
    double fx = fabs(g[3 * L->n]) / ((double)L->sy * L->sz), fy = fabs(g[3 * L->n + 1]) / ((double)L->sx * L->sz);
    return isnan(fx) || fx > fy ? fx : fy;
}

double lattice_period_residual_now(const lattice *L)
{
    if (!L->periodic)
        return 0.0;
    double pg[2];
    lattice_period_gradient_now(L, pg);
    double fx = fabs(pg[0]) / ((double)L->sy * L->sz), fy = fabs(pg[1]) / ((double)L->sx * L->sz);
    return isnan(fx) || fx > fy ? fx : fy;
}

void lattice_period_gradient_now(const lattice *L, double pg[2])
{
    pg[0] = pg[1] = 0.0;
    if (!L->periodic)
        return;
    /* dE/dL from the springs across the seams only: the wrapping runs of every row */
    for (int Z = 0; Z < L->sz; Z++)
        for (int d = 0; d < LAT_NDIR; d++) {
            int lo[3], hi[3];
            lat_dir_range(L, d, lo, hi);
            if (Z < lo[2] || Z > hi[2])
                continue;
            for (int Y = 0; Y < L->sy; Y++) {
                lat_seg sg[2];
                const int ns = lat_st_row_segs(&L->st, d, Y, Z, lo[0], hi[0], sg);
                for (int k = 0; k < ns; k++)
                    if (sg[k].w[0] | sg[k].w[1])
                        wrap_kernel(L, LAT_OP_GRAD, d, L->rest[d * L->sz + Z], lattice_node(L, sg[k].x0, Y, Z),
                                    sg[k].x1 - sg[k].x0 + 1, sg[k].off, sg[k].w, L->x, NULL, NULL, NULL, pg);
            }
        }
}

double lattice_max_residual(const lattice *L)
{
    int lo[3] = {0, 0, 0}, hi[3] = {L->sx - 1, L->sy - 1, L->sz - 1};
    return lattice_max_residual_box(L, lo, hi);
}

void lattice_spring_forces(const lattice *L, double *F)
{
    int lo[3] = {0, 0, 0}, hi[3] = {L->sx - 1, L->sy - 1, L->sz - 1};
    lattice_spring_forces_box(L, lo, hi, F);
}

/* Row kernel: the same arithmetic as lattice_spring_force (length of x_j - x_i,
 * minus the layer's rest length, times k) on contiguous X, so the result is
 * bit-identical to the per-spring function and the loop vectorises. */
void lattice_spring_forces_box(const lattice *L, const int lo[3], const int hi[3], double *F)
{
    int clo[3], chi[3];
    if (!lat_clip_box(L, lo, hi, clo, chi))
        return;
    const size_t nbox = lat_box_nodes(clo, chi);
#pragma omp parallel for schedule(static) if (nbox > LAT_PAR_NODES)
    for (int Z = clo[2]; Z <= chi[2]; Z++)
        for (int d = 0; d < LAT_NDIR; d++) {
            int vlo[3], vhi[3];
            lat_dir_range(L, d, vlo, vhi);
            const double k = L->k[d], a = L->rest[d * L->sz + Z];
            for (int Y = clo[1]; Y <= chi[1]; Y++) {
                size_t base = lattice_node(L, 0, Y, Z);
                double *Fr = F + (size_t)d * L->n + base;
                const uint8_t *br = L->broken + (size_t)d * L->n + base;
                /* [a0, a1]: the box's slots of this row whose far end is inside the lattice */
                int a0 = clo[0] > vlo[0] ? clo[0] : vlo[0], a1 = chi[0] < vhi[0] ? chi[0] : vhi[0];
                if (Z < vlo[2] || Z > vhi[2] || Y < vlo[1] || Y > vhi[1])
                    a1 = a0 - 1;
                for (int X = clo[0]; X <= chi[0]; X++)
                    if (X < a0 || X > a1)
                        Fr[X] = 0.0; /* invalid slot */
                if (a0 > a1)
                    continue; /* no far end in the lattice: base + off may lie outside x (fuzz_ckpt_meta, UBSan) */
                lat_seg sg[2];
                const int ns = lat_st_row_segs(&L->st, d, Y, Z, a0, a1, sg);
                for (int q = 0; q < ns; q++) {
                    const long off = sg[q].off;
                    const double *xi = L->x + 3 * base, *xj = L->x + 3 * (size_t)((long)base + off);
                    if (sg[q].w[0] | sg[q].w[1]) { /* across a periodic seam: the far end's image */
                        const double sx_ = sg[q].w[0] * L->x[3 * L->n], sy_ = sg[q].w[1] * L->x[3 * L->n + 1];
                        for (int X = sg[q].x0; X <= sg[q].x1; X++) {
                            double dx = xj[3 * X] - xi[3 * X] + sx_, dy = xj[3 * X + 1] - xi[3 * X + 1] + sy_,
                                   dz = xj[3 * X + 2] - xi[3 * X + 2];
                            double f = k * (sqrt(dx * dx + dy * dy + dz * dz) - a);
                            Fr[X] = br[X] ? 0.0 : f;
                        }
                        continue;
                    }
                    for (int X = sg[q].x0; X <= sg[q].x1; X++) {
                        double dx = xj[3 * X] - xi[3 * X], dy = xj[3 * X + 1] - xi[3 * X + 1], dz = xj[3 * X + 2] - xi[3 * X + 2];
                        double f = k * (sqrt(dx * dx + dy * dy + dz * dz) - a);
                        Fr[X] = br[X] ? 0.0 : f;
                    }
                }
            }
        }
}

size_t lattice_max_force_box(const lattice *L, const int lo[3], const int hi[3], int magnitude, double *fmax)
{
    int clo[3], chi[3];
    size_t best = (size_t)-1;
    double bf = -INFINITY;
    if (lat_clip_box(L, lo, hi, clo, chi))
        for (int d = 0; d < LAT_NDIR; d++)
            for (int Z = clo[2]; Z <= chi[2]; Z++)
                for (int Y = clo[1]; Y <= chi[1]; Y++)
                    for (int X = clo[0]; X <= chi[0]; X++) {
                        size_t sid = lattice_spring_id(L, X, Y, Z, d);
                        if (!lattice_slot_valid(L, sid) || L->broken[sid])
                            continue;
                        double f = lattice_spring_force(L, sid);
                        if (magnitude)
                            f = fabs(f);
                        if (f > bf || (f == bf && sid < best)) {
                            bf = f;
                            best = sid;
                        }
                    }
    if (fmax)
        *fmax = bf;
    return best;
}

const uint8_t *lattice_broken_flags(const lattice *L) { return L->broken; }

int lattice_set_broken_flags(lattice *L, const uint8_t *flags, size_t n)
{
    if (n != lattice_n_slots(L))
        return DF_EINPUT;
    size_t nb = 0;
    for (size_t s = 0; s < n; s++) {
        if (flags[s] > 1 || (flags[s] && !lattice_slot_valid(L, s)))
            return DF_EINPUT;
        nb += flags[s];
    }
    memcpy(L->broken, flags, n);
    set_alive(L);
    L->n_broken = nb;
    L->broken_version++;
    return DF_OK;
}

/* y = K0 u, the reference stiffness sum_springs k n0 n0^T (eq. 3 linearised at the
 * undeformed lattice), gather form: each node sums its own 18 incident springs,
 * so planes run in parallel without colouring (deterministic). n0 n0^T is sparse:
 * one entry for n.n. springs, a 2x2 block 1/2 [1 s; s 1] for n.n.n. springs. */
void lat_k0_apply(const lattice *L, const double *u, double *y) { lat_k0_residual(L, NULL, u, y); }

/* Fine-level reference-stiffness kernels, generated for double and float (the
 * multigrid V-cycle runs in single precision): K0T is the value type. */
#define K0T double
#define K0SFX(n) n
#include "lattice_k0.inc"
#undef K0T
#undef K0SFX
#define K0T float
#define K0SFX(n) n##_f
#include "lattice_k0.inc"
#undef K0T
#undef K0SFX

/* The 18 terms of nodes x0 <= X < x1 of a run (invalid ones carry a 0 in KD or in
 * the mask BB), for lat_k0_residual_soa: a separate function with restrict-qualified
 * rows so that the compiler vectorises the X loop. */
static void k0s_run(int x0, int x1, float *restrict y0, float *restrict y1, float *restrict y2, const float *restrict u0,
                         const float *restrict u1, const float *restrict u2, const long OFF[18],
                         const uint8_t *const BB[18], const float KD[18])
{
#define K0S_NN(k, A)                                                                                                   \
    do {                                                                                                               \
        float f = KD[k] * (float)BB[k][X] * (u##A[X + OFF[k]] - u##A[X]);                                             \
        a##A -= f;                                                                                                     \
    } while (0)
#define K0S_NNN(k, A, B, SG)                                                                                           \
    do {                                                                                                               \
        float f = KD[k] * (float)BB[k][X] * ((u##A[X + OFF[k]] - u##A[X]) + SG * (u##B[X + OFF[k]] - u##B[X]));       \
        a##A -= f;                                                                                                     \
        a##B -= SG * f;                                                                                                \
    } while (0)
    for (int X = x0; X < x1; X++) {
        float a0 = y0[X], a1 = y1[X], a2 = y2[X];
        K0S_NN(0, 0);
        K0S_NN(1, 0);
        K0S_NN(2, 1);
        K0S_NN(3, 1);
        K0S_NN(4, 2);
        K0S_NN(5, 2);
        K0S_NNN(6, 0, 1, 1.0f);
        K0S_NNN(7, 0, 1, 1.0f);
        K0S_NNN(8, 0, 1, -1.0f);
        K0S_NNN(9, 0, 1, -1.0f);
        K0S_NNN(10, 0, 2, 1.0f);
        K0S_NNN(11, 0, 2, 1.0f);
        K0S_NNN(12, 0, 2, -1.0f);
        K0S_NNN(13, 0, 2, -1.0f);
        K0S_NNN(14, 1, 2, 1.0f);
        K0S_NNN(15, 1, 2, 1.0f);
        K0S_NNN(16, 1, 2, -1.0f);
        K0S_NNN(17, 1, 2, -1.0f);
        y0[X] = a0;
        y1[X] = a1;
        y2[X] = a2;
    }
#undef K0S_NN
#undef K0S_NNN
}

/* y = r - K0 u (r = NULL: y = K0 u) on single-precision vectors stored by
 * component (y[c*n + i], "SoA"): the layout of the multigrid's fine level. The
 * X loop then reads contiguous rows and vectorises; the terms are summed in the
 * order of lat_k0_residual_f, so the two agree bit for bit. */
void lat_k0_residual_soa(const lattice *L, const float *r, const float *u, float *y)
{
    const int sx = L->sx, sy = L->sy, sz = L->sz;
    const size_t n = L->n;
    const float sgn = r ? -1.0f : 1.0f;
#pragma omp parallel for schedule(static)
    for (int Z = 0; Z < sz; Z++) {
        if (Z >= 2 && Z < sz - 2) {
            /* a plane away from the top and bottom as one run of sx*sy nodes: every
             * neighbour index is inside the arrays, and the alive mask zeroes the
             * terms of springs that leave the lattice in X or Y (no per-row setup,
             * no scalar end columns) */
            const size_t base = lattice_node(L, 0, 0, Z), m = (size_t)sx * sy;
            long OFF[18];
            const uint8_t *BB[18];
            float KD[18];
            for (int d = 0; d < LAT_NDIR; d++) {
                const long off = L->off[d];
                const uint8_t *al = L->alive + (size_t)d * n + base;
                const float kd = (float)(sgn * (d < 3 ? L->k[d] : 0.5 * L->k[d]));
                OFF[2 * d] = off;
                OFF[2 * d + 1] = -off;
                BB[2 * d] = al;
                BB[2 * d + 1] = al - off;
                KD[2 * d] = KD[2 * d + 1] = kd;
            }
            for (int c = 0; c < 3; c++) {
                if (r)
                    memcpy(y + c * n + base, r + c * n + base, sizeof(float) * m);
                else
                    memset(y + c * n + base, 0, sizeof(float) * m);
            }
            k0s_run(0, (int)m, y + base, y + n + base, y + 2 * n + base, u + base, u + n + base, u + 2 * n + base,
                    OFF, BB, KD);
            continue;
        }
        for (int Y = 0; Y < sy; Y++) {
            const size_t base = lattice_node(L, 0, Y, Z);
            float *restrict y0 = y + base, *restrict y1 = y + n + base, *restrict y2 = y + 2 * n + base;
            const float *restrict u0 = u + base, *restrict u1 = u + n + base, *restrict u2 = u + 2 * n + base;
            long OFF[18];
            const uint8_t *BB[18];
            float KD[18];
            for (int d = 0; d < LAT_NDIR; d++) {
                const long off = L->off[d];
                const uint8_t *br = L->alive + (size_t)d * n + base;
                const float kd = (float)(sgn * (d < 3 ? L->k[d] : 0.5 * L->k[d]));
                for (int pass = 0; pass < 2; pass++) {
                    int k = 2 * d + pass;
                    int ok = lat_st_row_inside(&L->st, d, pass ? -1 : 1, Y, Z);
                    OFF[k] = ok ? (pass ? -off : off) : 0;
                    BB[k] = ok ? (pass ? br - off : br) : br;
                    KD[k] = ok ? kd : 0.0f;
                }
            }
            for (int c = 0; c < 3; c++) {
                if (r)
                    memcpy(y + c * n + base, r + c * n + base, sizeof(float) * sx);
                else
                    memset(y + c * n + base, 0, sizeof(float) * sx);
            }
            float *yc[3] = {y0, y1, y2};
            const float *uc[3] = {u0, u1, u2};
            /* spring (d, pass) -> the components it couples: (A) or (A, B) with sign SG */
            static const int CA[LAT_NDIR] = {0, 1, 2, 0, 0, 0, 0, 1, 1}, CB[LAT_NDIR] = {-1, -1, -1, 1, 1, 2, 2, 2, 2};
            static const float CS[LAT_NDIR] = {0, 0, 0, 1, -1, 1, -1, 1, -1};
            for (int e = 0; e < 2; e++) { /* end columns, one element per term */
                int X = e ? sx - 1 : 0;
                for (int k = 0; k < 18; k++) {
                    const int d = k / 2, pass = k % 2, A = CA[d], B = CB[d];
                    if (KD[k] == 0.0f || !lat_st_col_inside(&L->st, d, pass ? -1 : 1, X))
                        continue;
                    const long of = OFF[k];
                    float du = uc[A][X + of] - uc[A][X];
                    if (B >= 0)
                        du = du + CS[d] * (uc[B][X + of] - uc[B][X]);
                    float f = KD[k] * (float)BB[k][X] * du;
                    yc[A][X] -= f;
                    if (B >= 0)
                        yc[B][X] -= CS[d] * f;
                }
            }
            k0s_run(1, sx - 1, y0, y1, y2, u0, u1, u2, OFF, BB, KD);
        }
    }
}

/* Node-by-node double vectors (a[3i + c], the solvers' layout) to single-precision
 * vectors by component (f[c n + i], the inner CG's and the V-cycle's), and back. */
void lattice_vec_to_comp(const lattice *L, const double *a, double scale, float *f)
{
    const size_t n = L->n;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
        f[i] = (float)(scale * a[3 * i]);
        f[n + i] = (float)(scale * a[3 * i + 1]);
        f[2 * n + i] = (float)(scale * a[3 * i + 2]);
    }
}

void lattice_vec_from_comp(const lattice *L, const float *f, double *a)
{
    const size_t n = L->n;
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < n; i++) {
        a[3 * i] = f[i];
        a[3 * i + 1] = f[n + i];
        a[3 * i + 2] = f[2 * n + i];
    }
}
