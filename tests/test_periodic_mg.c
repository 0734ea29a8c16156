/* test_periodic_mg.c — the Newton-multigrid global solve on laterally periodic
 * lattices (docs/periodic.md, "Solver"): the block product with the two period
 * unknowns against the exact Hessian; the wrapping hierarchy (every coarse level's
 * stencil = its Galerkin product P^T A P, for even and odd periods, reference and
 * geometry mode; rows rebuilt after breaks = a fresh build, bit for bit; translations
 * are the fine operator's null space, rotations are not); and the solve itself:
 * Newton-MG reaches the equilibrium of the reduced-coordinate CG (energy to 1e-10
 * relative, periods to 1e-8) on an intact lattice under a depth profile of shrinkage
 * and on a cracked one (springs across both seams), the gradient has no component
 * on the removed modes and the solve has not moved along them, 1 and 2 threads give
 * the same bits, and it needs far fewer iterations than the CG (bounds measured,
 * with margin). */
#include <omp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "lattice/lattice_impl.h"
#include "solve/mg.h"
#include "solve/relax.h"

static lattice *make_p(int nx, int ny, int nz)
{
    df_params p;
    params_default(&p);
    p.lattice.N_x = nx;
    p.lattice.N_y = ny;
    p.lattice.N_z = nz;
    p.lattice.boundary_xy = BOUNDARY_PERIODIC;
    return fixture_lattice_p(&p);
}

static double urand(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0 - 0.5;
}

/* a crack: the vertical springs and the x-bonds of the top layers crossing the plane
 * X = xc + 1/2, and a line of springs across the x seam and across the y seam */
static void crack(lattice *L)
{
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    const int xc = sx / 2;
    for (int Z = 0; Z < 3; Z++)
        for (int Y = 0; Y < sy; Y++)
            for (int d = 0; d < LAT_NDIR; d++)
                if (LAT_DIR[d][0] == 1) /* every spring from column xc to xc + 1 */
                    lattice_break(L, lattice_spring_id(L, xc, Y, Z, d));
    for (int Z = 0; Z < 2; Z++)
        for (int Y = 1; Y < sy - 1; Y += 2)
            lattice_break(L, lattice_spring_id(L, sx - 1, Y, Z, 0)); /* x seam: X = N_x - 1 -> 0 */
    for (int X = 0; X < sx; X += 3)
        lattice_break(L, lattice_spring_id(L, X, sy - 1, 0, 1)); /* y seam */
    lattice_break(L, lattice_spring_id(L, sx - 1, sy - 1, 1, 3));  /* both seams at once */
}

/* lattice_block_residual_dof (frozen single-precision blocks, n_dof unknowns) against
 * lattice_hess_vec (double, on the fly), and the positions-only product = the same
 * with the periods' entries of u zero */
static void check_block_product(void)
{
    lattice *L = make_p(6, 5, 4);
    fixture_sigmoid_theta(L, 2.0);
    crack(L);
    const size_t n = lattice_n_nodes(L), nd = lattice_n_dof(L);
    double *x = lattice_positions(L), *v = malloc(nd * sizeof(double)), *Hv = malloc(nd * sizeof(double));
    float *G = malloc(lattice_hess_block_floats(L) * sizeof(float)), *u = malloc(nd * sizeof(float)),
          *y = malloc(nd * sizeof(float)), *y3 = malloc(nd * sizeof(float)), *r = malloc(nd * sizeof(float)),
          *yr = malloc(nd * sizeof(float));
    uint64_t s = 5;
    for (size_t i = 0; i < nd; i++) {
        x[i] += 0.05 * urand(&s);
        v[i] = urand(&s);
    }
    for (int exact = 1; exact >= 0; exact--) {
        lattice_set_exact_hessian(L, exact);
        lattice_hess_vec(L, x, v, Hv);
        memset(G, 0, lattice_hess_block_floats(L) * sizeof(float));
        lattice_hess_blocks(L, x, G);
        lattice_vec_to_comp(L, v, 1.0, u);
        u[3 * n] = (float)v[3 * n];
        u[3 * n + 1] = (float)v[3 * n + 1];
        lattice_block_residual_dof(L, G, NULL, u, y);
        double err = 0, mx = 0;
        for (size_t i = 0; i < n; i++)
            for (int c = 0; c < 3; c++) {
                err = fmax(err, fabs(y[c * n + i] - Hv[3 * i + c]));
                mx = fmax(mx, fabs(Hv[3 * i + c]));
            }
        double errp = fmax(fabs(y[3 * n] - Hv[3 * n]), fabs(y[3 * n + 1] - Hv[3 * n + 1]));
        printf("periodic block product (%s) vs exact: positions %.3g, periods %.3g (max |Hv| %.3g, period rows %.4g "
               "%.4g)\n",
               exact ? "exact" : "Gauss-Newton", err, errp, mx, Hv[3 * n], Hv[3 * n + 1]);
        CHECK(err < 1e-5 * mx && errp < 1e-5 * fmax(1.0, fabs(Hv[3 * n])), "block product %.3g %.3g", err, errp);
        /* residual form y = r - G u */
        for (size_t i = 0; i < nd; i++)
            r[i] = (float)urand(&s);
        lattice_block_residual_dof(L, G, r, u, yr);
        double dr = 0;
        for (size_t i = 0; i < nd; i++)
            dr = fmax(dr, fabs((double)yr[i] - ((double)r[i] - y[i])));
        CHECK(dr < 1e-5 * fmax(1.0, mx), "residual form %.3g", dr);
        /* the positions' block: the periods held fixed */
        u[3 * n] = u[3 * n + 1] = 0.0f;
        lattice_block_residual_dof(L, G, NULL, u, y);
        lattice_block_residual(L, G, NULL, u, y3);
        CHECK(memcmp(y, y3, 3 * n * sizeof(float)) == 0, "positions' block != n_dof product with fixed periods");
    }
    lattice_set_exact_hessian(L, 1);
    free(v);
    free(Hv);
    free(G);
    free(u);
    free(y);
    free(y3);
    free(r);
    free(yr);
    lattice_free(L);
}

/* every coarse level's stencil against P^T A_{l-1} P by the transfer operators */
static void galerkin_check(mg_hier *h, const lattice *L, const char *label)
{
    const size_t n3 = 3 * lattice_n_nodes(L);
    float *x = malloc(n3 * sizeof(float)), *ya = malloc(n3 * sizeof(float)), *yb = malloc(n3 * sizeof(float));
    uint64_t s = 17;
    for (size_t i = 0; i < n3; i++)
        x[i] = (float)urand(&s);
    for (int l = 1; l < mg_levels(h); l++) {
        memset(ya, 0, n3 * sizeof(float));
        memset(yb, 0, n3 * sizeof(float));
        CHECK(mg_level_apply(h, L, l, 0, x, ya) == 0 && mg_level_apply(h, L, l, 1, x, yb) == 0, "level %d", l);
        double m = 0, d = 0;
        for (size_t i = 0; i < n3; i++) {
            m = fmax(m, fabs(yb[i]));
            d = fmax(d, fabs((double)ya[i] - yb[i]));
        }
        CHECK(m > 0 && d <= 1e-5 * m, "%s, level %d: A_l x vs P^T A_{l-1} P x, max diff %.3g of %.3g", label, l, d, m);
        if (l == mg_levels(h) - 1)
            printf("%s: %d levels, coarsest stencil vs Galerkin product %.3g (relative max)\n", label, mg_levels(h),
                   d / m);
    }
    free(x);
    free(ya);
    free(yb);
}

/* z = M^-1 r of two hierarchies, bit for bit */
static int same_vcycle(mg_hier *a, mg_hier *b, const lattice *L)
{
    const size_t n3 = 3 * lattice_n_nodes(L);
    double *r = malloc(n3 * sizeof(double)), *za = malloc(n3 * sizeof(double)), *zb = malloc(n3 * sizeof(double));
    uint64_t s = 23;
    for (size_t i = 0; i < n3; i++)
        r[i] = urand(&s);
    mg_apply(a, L, r, za);
    mg_apply(b, L, r, zb);
    int same = memcmp(za, zb, n3 * sizeof(double)) == 0;
    free(r);
    free(za);
    free(zb);
    return same;
}

static void check_hierarchy(int nx, int ny, int nz)
{
    char label[96];
    lattice *L = make_p(nx, ny, nz);
    fixture_sigmoid_theta(L, 2.0);
    df_error e;
    mg_hier *h = NULL, *f = NULL;
    CHECK(mg_create(L, &h, &e) == DF_OK && mg_update(h, L, &e) == DF_OK, "%s", e.msg);
    snprintf(label, sizeof label, "periodic %dx%dx%d reference", nx, ny, nz);
    galerkin_check(h, L, label);
    /* the fine operator: translations are its null space (periods fixed), rotations not */
    const size_t n = lattice_n_nodes(L);
    double *t = calloc(3 * n, sizeof(double)), *y = malloc(3 * n * sizeof(double));
    const double *x = lattice_positions_const(L);
    for (int k = 0; k < 4; k++) {
        for (size_t i = 0; i < n; i++) {
            double *ti = t + 3 * i;
            ti[0] = ti[1] = ti[2] = 0.0;
            if (k < 3)
                ti[k] = 1.0;
            else { /* about z */
                ti[0] = -x[3 * i + 1];
                ti[1] = x[3 * i];
            }
        }
        mg_fine_apply(h, L, t, y);
        double m = 0;
        for (size_t i = 0; i < 3 * n; i++)
            m = fmax(m, fabs(y[i]));
        if (k < 3)
            CHECK(m < 1e-6, "translation %d: |A_0 t| = %.3g", k, m);
        else
            CHECK(m > 0.1, "a rotation is a zero mode of the periodic fine operator (%.3g)", m);
    }
    /* breaks (across both seams): rows rebuilt incrementally = a fresh build */
    crack(L);
    CHECK(mg_update(h, L, &e) == DF_OK, "%s", e.msg);
    CHECK(mg_create(L, &f, &e) == DF_OK && mg_update(f, L, &e) == DF_OK, "%s", e.msg);
    snprintf(label, sizeof label, "periodic %dx%dx%d reference, cracked", nx, ny, nz);
    galerkin_check(h, L, label);
    CHECK(same_vcycle(h, f, L), "%s: incremental rows != fresh build", label);
    mg_free(f);
    /* geometry mode at a strained, cracked state, then more breaks */
    double *xm = lattice_positions(L);
    uint64_t s = 3;
    for (size_t i = 0; i < lattice_n_dof(L); i++)
        xm[i] += 0.03 * urand(&s);
    CHECK(mg_rebuild_current(h, L, &e) == DF_OK, "%s", e.msg);
    snprintf(label, sizeof label, "periodic %dx%dx%d geometry", nx, ny, nz);
    galerkin_check(h, L, label);
    const double *xg, *rg;
    CHECK(mg_geometry(h, &xg, &rg) && xg[3 * n] == xm[3 * n] && xg[3 * n + 1] == xm[3 * n + 1],
          "geometry mode stores the periods");
    for (int Y = 0; Y < ny; Y++)
        lattice_break(L, lattice_spring_id(L, 0, Y, 3, 2));
    lattice_break(L, lattice_spring_id(L, nx - 1, 0, 2, 4));
    CHECK(mg_update(h, L, &e) == DF_OK, "%s", e.msg);
    CHECK(mg_create(L, &f, &e) == DF_OK && mg_rebuild_at(f, L, xg, rg, &e) == DF_OK, "%s", e.msg);
    CHECK(same_vcycle(h, f, L), "%s: breaks after the rebuild != rebuild at the stored geometry", label);
    mg_free(f);
    mg_free(h);
    free(t);
    free(y);
    lattice_free(L);
}

typedef struct solved {
    double E, per[2], res;
    long it, inner, nge;
} solved;

static solved solve(lattice *L, relax_method m, double tol, double **x_out)
{
    relax_solver *s;
    df_error e;
    solved r = {0};
    if (relax_create(L, &s, &e)) {
        fprintf(stderr, "relax_create: %s\n", e.msg);
        exit(1);
    }
    const size_t nd = lattice_n_dof(L);
    double *x0 = malloc(nd * sizeof(double));
    memcpy(x0, lattice_positions_const(L), nd * sizeof(double));
    relax_options o = {m, STOP_FORCE, tol, 0, 100000, 0, NULL};
    relax_stats st;
    int rc = relax_solve(s, &o, &st, &e);
    CHECK(rc == DF_OK, "relax (%s): %s", m == RELAX_METHOD_CG ? "CG" : "Newton-MG", e.msg);
    r.E = lattice_energy(L);
    lattice_periods(L, r.per);
    r.res = st.max_residual;
    r.it = st.iterations;
    r.nge = st.gradient_evals;
    r.inner = m == RELAX_METHOD_FAST ? relax_last_inner_iterations(s) : 0;
    if (m == RELAX_METHOD_FAST) {
        /* the removed modes: the gradient has no component on them, at the start (against
         * |g|) and at the end (against the forces it is a sum of: |g| is ~tol there), and
         * the solve has not moved along them (each Newton step is cleaned of them) */
        const double *x = lattice_positions_const(L), *g = relax_gradient(s);
        double *mo = malloc(nd * sizeof(double)), *dx = malloc(nd * sizeof(double)),
               *g0 = malloc(nd * sizeof(double)), *F = malloc(lattice_n_slots(L) * sizeof(double));
        lattice_energy_grad(L, x0, g0);
        lattice_spring_forces(L, F);
        double fmx = 0;
        for (size_t i = 0; i < lattice_n_slots(L); i++)
            fmx = fmax(fmx, fabs(F[i]));
        for (size_t i = 0; i < nd; i++)
            dx[i] = x[i] - x0[i];
        double g00 = 0, dd = 0;
        for (size_t i = 0; i < nd; i++)
            g00 += g0[i] * g0[i], dd += dx[i] * dx[i];
        CHECK(relax_n_rigid_modes(L) == 3, "%d modes", relax_n_rigid_modes(L));
        double p0 = 0, p1 = 0, p2 = 0;
        for (int k = 0; k < relax_n_rigid_modes(L); k++) {
            relax_rigid_mode(L, x, k, mo);
            double gm = 0, g0m = 0, dm = 0, mm = 0;
            for (size_t i = 0; i < nd; i++)
                gm += g[i] * mo[i], g0m += g0[i] * mo[i], dm += dx[i] * mo[i], mm += mo[i] * mo[i];
            p0 = fmax(p0, fabs(g0m) / sqrt(g00 * mm));
            p1 = fmax(p1, fabs(gm) / (sqrt(mm) * fmx));
            p2 = fmax(p2, fabs(dm) / sqrt(dd * mm));
        }
        printf("  removed modes: start |g.m|/|g||m| %.2g, end |g.m|/|m| %.2g max|F|, |dx.m|/|dx||m| %.2g\n", p0, p1,
               p2);
        CHECK(p0 < 1e-13 && p1 < 1e-13, "gradient components on the removed modes %.3g %.3g", p0, p1);
        CHECK(p2 < 1e-12, "the solve moved along a removed mode (%.3g of the displacement)", p2);
        free(mo);
        free(dx);
        free(g0);
        free(F);
    }
    if (x_out) {
        *x_out = malloc(nd * sizeof(double));
        memcpy(*x_out, lattice_positions_const(L), nd * sizeof(double));
    }
    free(x0);
    relax_free(s);
    return r;
}

/* Newton-MG vs the reduced-coordinate CG from the same start (the undeformed lattice) */
static void check_solve(int nx, int ny, int nz, int cracked, long max_outer, long max_inner)
{
    lattice *L = make_p(nx, ny, nz);
    fixture_sigmoid_theta(L, 2.5);
    if (cracked)
        crack(L);
    const double tol = 1e-11;
    lattice_reset_positions(L);
    solved c = solve(L, RELAX_METHOD_CG, tol, NULL);
    double *x1, *x2;
    omp_set_num_threads(2);
    lattice_reset_positions(L);
    solved nw = solve(L, RELAX_METHOD_FAST, tol, &x2);
    omp_set_num_threads(1);
    lattice_reset_positions(L);
    solve(L, RELAX_METHOD_FAST, tol, &x1);
    omp_set_num_threads(2);
    printf("periodic %dx%dx%d%s: CG %ld iterations (%ld gradients), Newton-MG %ld Newton steps, %ld inner PCG; "
           "E %.15g vs %.15g (rel %.2g), periods %.12g %.12g (rel %.2g %.2g)\n",
           nx, ny, nz, cracked ? " cracked" : "", c.it, c.nge, nw.it, nw.inner, nw.E, c.E, fabs(nw.E / c.E - 1),
           nw.per[0], nw.per[1], fabs(nw.per[0] / c.per[0] - 1), fabs(nw.per[1] / c.per[1] - 1));
    CHECK(nw.res <= tol && c.res <= tol, "residuals %.3g %.3g", nw.res, c.res);
    CHECK_CLOSE(nw.E, c.E, 1e-10, 0);
    CHECK_CLOSE(nw.per[0], c.per[0], 1e-8, 0);
    CHECK_CLOSE(nw.per[1], c.per[1], 1e-8, 0);
    CHECK(nw.per[0] < nx && nw.per[1] < ny, "the periods shrank (%g %g)", nw.per[0], nw.per[1]);
    CHECK(memcmp(x1, x2, lattice_n_dof(L) * sizeof(double)) == 0, "1 and 2 threads differ");
    /* iterations: bounds measured with margin (docs/periodic.md), and far below the CG's */
    CHECK(nw.it <= max_outer, "%ld Newton steps > %ld", nw.it, max_outer);
    CHECK(nw.inner <= max_inner, "%ld inner PCG iterations > %ld", nw.inner, max_inner);
    CHECK(5 * nw.it < c.it && nw.inner < c.it, "Newton-MG %ld steps (%ld inner), CG %ld iterations: not far fewer",
          nw.it, nw.inner, c.it);
    free(x1);
    free(x2);
    lattice_free(L);
}

int main(void)
{
    check_block_product();
    check_hierarchy(8, 7, 6);  /* x even (the transfer wraps), y odd (one short coarse cell) */
    check_hierarchy(12, 9, 5); /* three levels in x */
    check_hierarchy(4, 3, 3);  /* periodic axes too short to coarsen */
    /* measured 2026-12-20 (docs/periodic.md): 4 Newton steps / 16 inner PCG iterations
     * (CG: 42), cracked 5 / 31 (CG: 126), 16x15x12 cracked 5 / 33 (CG: 183) */
    check_solve(10, 9, 8, 0, 8, 40);
    check_solve(10, 9, 8, 1, 10, 70);
    check_solve(16, 15, 12, 1, 10, 70);
    CHECK_DONE("test_periodic_mg");
}
