/* test_window_wrap.c — windows that wrap across the seam of a laterally periodic
 * lattice (lattice_window.c, relax_solve_box). A cracked, drying 10x8x6 periodic
 * lattice away from equilibrium; a window that passes the seam in x and y is solved
 * by each box solver (Newton on box-local blocks, nonlinear CG) and checked on the
 * periodic lattice itself:
 *  - every window node is at equilibrium to the tolerance (the full periodic
 *    gradient, across the seam: a wrong image shift or a missing spring of the window
 *    lattice would leave a residual there), and the solver's gradient is that gradient;
 *  - no node outside the window moved, nor the periods;
 *  - translation: the same state rolled by (5, 4) nodes puts the window off the seam;
 *    solved there (the free lattice's box path of a window that does not wrap), the
 *    positions agree with the wrapped solve's to 1e-9;
 *  - lattice_window_fits refuses a window wider than N - 2. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "core/rng.h"
#include "solve/relax.h"

#define NX 10
#define NY 8
#define NZ 6

static lattice *periodic_lattice(void)
{
    df_params p;
    params_default(&p);
    p.lattice.N_x = NX;
    p.lattice.N_y = NY;
    p.lattice.N_z = NZ;
    p.lattice.boundary_xy = BOUNDARY_PERIODIC;
    lattice *L = fixture_lattice_p(&p);
    fixture_sigmoid_theta(L, 2.0);
    return L;
}

/* (X, Y) of node rolled by (sx, sy) nodes, and its image count */
static size_t rolled(const lattice *L, int X, int Y, int Z, int sx, int sy, int w[2])
{
    int Xr = X + sx, Yr = Y + sy;
    w[0] = Xr >= NX, w[1] = Yr >= NY;
    return lattice_node(L, Xr % NX, Yr % NY, Z);
}

/* B = A rolled by (sx, sy): positions translated (images across the seam), the same
 * broken springs at the rolled start nodes, the same periods */
static void roll(const lattice *A, lattice *B, int sx, int sy)
{
    const double *xa = lattice_positions_const(A);
    double *xb = lattice_positions(B), per[2];
    lattice_periods(A, per);
    const size_t n = lattice_n_nodes(A);
    xb[3 * n] = per[0], xb[3 * n + 1] = per[1];
    for (int Z = 0; Z <= NZ; Z++)
        for (int Y = 0; Y < NY; Y++)
            for (int X = 0; X < NX; X++) {
                int w[2];
                const size_t a = lattice_node(A, X, Y, Z), b = rolled(A, X, Y, Z, sx, sy, w);
                xb[3 * b] = xa[3 * a] + sx * per[0] / NX - w[0] * per[0];
                xb[3 * b + 1] = xa[3 * a + 1] + sy * per[1] / NY - w[1] * per[1];
                xb[3 * b + 2] = xa[3 * a + 2];
                for (int d = 0; d < LAT_NDIR; d++)
                    if (lattice_is_broken(A, lattice_spring_id(A, X, Y, Z, d)))
                        lattice_break(B, (size_t)d * n + b);
            }
}

static void solve_box(lattice *L, const int lo[3], const int hi[3], int newton, double tol, const char *what)
{
    df_error e;
    relax_solver *s;
    CHECK(relax_create(L, &s, &e) == DF_OK, "%s", e.msg);
    relax_options o;
    df_params p;
    params_default(&p);
    relax_options_from_params(&p, &o);
    o.tol_force = tol;
    o.box_newton = newton;
    if (!newton)
        o.method = RELAX_METHOD_CG;
    relax_stats st;
    CHECK(relax_solve_box(s, lo, hi, &o, &st, &e) == DF_OK, "%s: %s", what, e.msg);
    CHECK(st.max_residual <= tol, "%s: solver residual %.3g", what, st.max_residual);
    /* the solver's gradient at the window nodes is the periodic lattice's own */
    const size_t n = lattice_n_nodes(L);
    double *g = malloc(sizeof(double) * lattice_n_dof(L));
    lattice_energy_grad(L, lattice_positions_const(L), g);
    const double *gs = relax_gradient(s);
    double rmax = 0, gdev = 0;
    for (int Z = lo[2]; Z <= hi[2]; Z++)
        for (int Y = lo[1]; Y <= hi[1]; Y++)
            for (int X = lo[0]; X <= hi[0]; X++) {
                const size_t a = lattice_node(L, ((X % NX) + NX) % NX, ((Y % NY) + NY) % NY, Z);
                double r2 = 0;
                for (int c = 0; c < 3; c++) {
                    r2 += g[3 * a + c] * g[3 * a + c];
                    gdev = fmax(gdev, fabs(gs[3 * a + c] - g[3 * a + c]));
                }
                rmax = fmax(rmax, sqrt(r2));
            }
    CHECK(rmax <= 1.01 * tol, "%s: window residual on the periodic lattice %.3g > tol %.3g", what, rmax, tol);
    CHECK(gdev <= 1e-12, "%s: the solver's gradient deviates by %.3g", what, gdev);
    (void)n;
    free(g);
    relax_free(s);
}

int main(void)
{
    for (int newton = 1; newton >= 0; newton--) {
        const char *what = newton ? "Newton box" : "CG box";
        lattice *A = periodic_lattice(), *B = periodic_lattice();
        const size_t n = lattice_n_nodes(A), nd = lattice_n_dof(A);
        /* cracks (some across the seam) and a random displacement: far from equilibrium */
        rng_state rng;
        rng_seed(&rng, 7);
        double *x = lattice_positions(A);
        for (size_t i = 0; i < 3 * n; i++)
            x[i] += 0.02 * (rng_uniform(&rng) - 0.5);
        const int cracks[][4] = {{9, 3, 0, 0}, {9, 7, 1, 3}, {0, 7, 1, 1}, {4, 2, 2, 0}, {8, 0, 0, 4}};
        for (size_t k = 0; k < sizeof cracks / sizeof cracks[0]; k++)
            lattice_break(A, lattice_spring_id(A, cracks[k][0], cracks[k][1], cracks[k][2], cracks[k][3]));
        roll(A, B, 5, 4);
        double *x_before = malloc(sizeof(double) * nd);
        memcpy(x_before, x, sizeof(double) * nd);
        /* x 7..12 and y 6..9 pass the seam (N_x = 10, N_y = 8) */
        const int lo[3] = {7, 6, 1}, hi[3] = {12, 9, 4};
        CHECK(lattice_window_fits(A, lo, hi), "a 6x4 window of a 10x8 period fits");
        const double tol = 1e-11;
        solve_box(A, lo, hi, newton, tol, what);
        long moved_out = 0, moved_in = 0;
        for (int Z = 0; Z <= NZ; Z++)
            for (int Y = 0; Y < NY; Y++)
                for (int X = 0; X < NX; X++) {
                    const size_t a = lattice_node(A, X, Y, Z);
                    const int inx = X >= 7 || X <= 2, iny = Y >= 6 || Y <= 1, in = inx && iny && Z >= 1 && Z <= 4;
                    const int moved = x[3 * a] != x_before[3 * a] || x[3 * a + 1] != x_before[3 * a + 1] ||
                                      x[3 * a + 2] != x_before[3 * a + 2];
                    moved_out += !in && moved;
                    moved_in += in && moved;
                }
        CHECK(moved_out == 0, "%s: %ld nodes outside the window moved", what, moved_out);
        CHECK(moved_in == 6 * 4 * 4, "%s: %ld of the 96 window nodes moved", what, moved_in);
        CHECK(x[3 * n] == x_before[3 * n] && x[3 * n + 1] == x_before[3 * n + 1], "%s: the periods moved", what);
        /* the rolled lattice: the same window at x 12..17 -> 2..7, y 10..13 -> 2..5, off the seam */
        const int lo2[3] = {2, 2, 1}, hi2[3] = {7, 5, 4};
        solve_box(B, lo2, hi2, newton, tol, what);
        const double *xb = lattice_positions_const(B);
        double per[2], dev = 0;
        lattice_periods(A, per);
        for (int Z = 0; Z <= NZ; Z++)
            for (int Y = 0; Y < NY; Y++)
                for (int X = 0; X < NX; X++) {
                    int w[2];
                    const size_t a = lattice_node(A, X, Y, Z), b = rolled(A, X, Y, Z, 5, 4, w);
                    dev = fmax(dev, fabs(xb[3 * b] - (x[3 * a] + 5 * per[0] / NX - w[0] * per[0])));
                    dev = fmax(dev, fabs(xb[3 * b + 1] - (x[3 * a + 1] + 4 * per[1] / NY - w[1] * per[1])));
                    dev = fmax(dev, fabs(xb[3 * b + 2] - x[3 * a + 2]));
                }
        CHECK(dev <= 1e-9, "%s: the wrapped and the rolled window solves differ by %.3g", what, dev);
        free(x_before);
        lattice_free(A);
        lattice_free(B);
    }
    lattice *A = periodic_lattice();
    const int wide_lo[3] = {0, 0, 0}, wide_hi[3] = {NX - 2, 3, 2}, ok_hi[3] = {NX - 3, NY - 3, 2};
    CHECK(!lattice_window_fits(A, wide_lo, wide_hi), "a window N_x - 1 wide must not fit");
    CHECK(lattice_window_fits(A, wide_lo, ok_hi), "a window N - 2 wide fits");
    lattice_free(A);
    CHECK_DONE("test_window_wrap");
}
