/* test_periodic.c — laterally periodic lattices (lattice.boundary_xy = periodic,
 * docs/periodic.md): the gradient and Hessian with the two period unknowns against
 * finite differences, the spring forces across the seam, the zero modes the
 * solver removes (the gradient has no component on them), the elastic constants
 * (eqs. 1-2, unchanged), uniform shrinkage (stress-free, period N a0 (1 + kappa
 * (theta - theta_S)) exactly) and a depth profile of shrinkage against the
 * reduced plate equations, solved here independently of the lattice code. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "lattice/lattice_impl.h"
#include "solve/relax.h"

static lattice *make_p(int nx, int ny, int nz, double k1, double k2)
{
    df_params p;
    params_default(&p);
    p.lattice.N_x = nx;
    p.lattice.N_y = ny;
    p.lattice.N_z = nz;
    p.lattice.boundary_xy = BOUNDARY_PERIODIC;
    p.elastic.k1 = k1;
    p.elastic.k2 = k2;
    return fixture_lattice_p(&p);
}

static double urand(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0 - 0.5;
}

static double dot(const double *a, const double *b, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* gradient, exact Hessian and frozen blocks vs finite differences, all n_dof unknowns */
static void check_derivatives(void)
{
    lattice *L = make_p(4, 3, 3, 1.0, 0.5);
    const double th[4] = {0.1, 0.25, 0.4, 0.5};
    lattice_set_theta(L, th, 0.5, 0.2);
    const size_t nd = lattice_n_dof(L), n = lattice_n_nodes(L);
    CHECK(nd == 3 * n + 2 && n == 4 * 3 * 4, "n_dof %zu, nodes %zu", nd, n);
    double *x = lattice_positions(L), *g = malloc(sizeof(double) * nd), *xp = malloc(sizeof(double) * nd),
           *v = malloc(sizeof(double) * nd), *Hv = malloc(sizeof(double) * nd), *gp = malloc(sizeof(double) * nd),
           *gm = malloc(sizeof(double) * nd), *By = malloc(sizeof(double) * nd);
    uint64_t s = 11;
    for (size_t i = 0; i < nd; i++) {
        x[i] += 0.08 * urand(&s);
        v[i] = urand(&s);
    }
    lattice_break(L, lattice_spring_id(L, 3, 1, 1, 0)); /* a seam spring */
    double E = lattice_energy_grad(L, x, g);
    CHECK_CLOSE(E, lattice_energy(L), 1e-13, 0);
    const double h = 1e-6;
    double err = 0, mx = 0;
    for (size_t i = 0; i < nd; i++) {
        memcpy(xp, x, sizeof(double) * nd);
        xp[i] = x[i] + h;
        double Ep = lattice_energy_grad(L, xp, gp);
        xp[i] = x[i] - h;
        double Em = lattice_energy_grad(L, xp, gp);
        err = fmax(err, fabs((Ep - Em) / (2 * h) - g[i]));
        mx = fmax(mx, fabs(g[i]));
    }
    CHECK(err < 1e-7 * (1 + mx) && fabs(g[3 * n]) > 1e-3, "gradient vs FD: err %.3g (max %.3g, dE/dL_x %.3g)", err,
          mx, g[3 * n]);
    printf("periodic gradient vs FD (3n+2 unknowns): max err %.3g, dE/dL = %.6g %.6g\n", err, g[3 * n],
           g[3 * n + 1]);
    for (int gn = 0; gn < 2; gn++) {
        lattice_set_exact_hessian(L, !gn);
        lattice_hess_vec(L, x, v, Hv);
        if (!gn) {
            for (size_t i = 0; i < nd; i++)
                xp[i] = x[i] + h * v[i];
            lattice_energy_grad(L, xp, gp);
            for (size_t i = 0; i < nd; i++)
                xp[i] = x[i] - h * v[i];
            lattice_energy_grad(L, xp, gm);
            err = mx = 0;
            for (size_t i = 0; i < nd; i++) {
                err = fmax(err, fabs((gp[i] - gm[i]) / (2 * h) - Hv[i]));
                mx = fmax(mx, fabs(Hv[i]));
            }
            CHECK(err < 1e-6 * (1 + mx), "Hessian-vector vs FD: err %.3g (max %.3g)", err, mx);
            printf("periodic Hessian-vector vs FD: max err %.3g (max |Hv| %.3g, period rows %.4g %.4g)\n", err, mx,
                   Hv[3 * n], Hv[3 * n + 1]);
        }
        /* the frozen single-precision blocks through the interleaved block product */
        float *G = calloc(lattice_hess_block_floats(L), sizeof(float));
        lattice_hess_blocks(L, x, G);
        lattice_hess_vec(L, x, v, Hv);
        int lo[3] = {0, 0, 0}, hi[3] = {3, 2, 3};
        lattice_hess_blocks(L, x, G);
        lat_kernel_blocks(L, G, v, By, lo, hi);
        err = mx = 0;
        for (size_t i = 0; i < nd; i++) {
            err = fmax(err, fabs(By[i] - Hv[i]));
            mx = fmax(mx, fabs(Hv[i]));
        }
        CHECK(err < 1e-5 * mx, "frozen blocks (%s) vs on the fly: err %.3g (max %.3g)", gn ? "GN" : "exact", err,
              mx);
        free(G);
    }
    lattice_set_exact_hessian(L, 1);
    /* the zero modes: the gradient has no component on any removed mode; a rotation
     * (a zero mode of the free block) is none here */
    double *m = malloc(sizeof(double) * nd);
    CHECK(relax_n_rigid_modes(L) == 3, "periodic: %d modes", relax_n_rigid_modes(L));
    for (int k = 0; k < relax_n_rigid_modes(L); k++) {
        relax_rigid_mode(L, x, k, m);
        double p = dot(g, m, nd) / sqrt(dot(g, g, nd) * dot(m, m, nd));
        CHECK(fabs(p) < 1e-13, "periodic mode %d: gradient component %.3g", k, p);
    }
    double rot = 0.0;
    for (int k = 3; k < 6; k++) {
        relax_rigid_mode(L, x, k, m);
        rot = fmax(rot, fabs(dot(g, m, nd)) / sqrt(dot(g, g, nd) * dot(m, m, nd)));
    }
    CHECK(rot > 1e-3, "a rotation would be a zero mode of the periodic lattice (%.3g)", rot);
    /* spring forces across the seam: the row kernel = the per-spring function */
    double *F = malloc(sizeof(double) * lattice_n_slots(L));
    lattice_spring_forces(L, F);
    double ferr = 0, Es = 0;
    size_t seam = 0;
    for (size_t sid = 0; sid < lattice_n_slots(L); sid++) {
        ferr = fmax(ferr, fabs(F[sid] - lattice_spring_force(L, sid)));
        int w[2];
        if (lattice_slot_valid(L, sid)) {
            lattice_spring_far(L, sid, w);
            seam += (w[0] | w[1]) != 0;
            int d = (int)(sid / n);
            double k = d < 3 ? 1.0 : 0.5;
            if (!lattice_is_broken(L, sid))
                Es += 0.5 * F[sid] * F[sid] / k;
        }
    }
    CHECK(ferr == 0.0 && seam > 0, "spring forces box vs per spring: %.3g (%zu seam springs)", ferr, seam);
    CHECK_CLOSE(Es, E, 1e-12, 0);
    free(F);
    free(m);
    lattice_free(L);
    /* the same random state on a free lattice: all six modes are zero modes */
    lattice *Lf = fixture_lattice(3, 3, 3);
    const size_t nf = lattice_n_dof(Lf);
    double *xf = lattice_positions(Lf), *gf = malloc(sizeof(double) * nf), *mf = malloc(sizeof(double) * nf);
    for (size_t i = 0; i < nf; i++)
        xf[i] += 0.08 * urand(&s);
    lattice_energy_grad(Lf, xf, gf);
    CHECK(relax_n_rigid_modes(Lf) == 6 && nf == 3 * lattice_n_nodes(Lf), "free: %d modes", relax_n_rigid_modes(Lf));
    for (int k = 0; k < relax_n_rigid_modes(Lf); k++) {
        relax_rigid_mode(Lf, xf, k, mf);
        double p = dot(gf, mf, nf) / sqrt(dot(gf, gf, nf) * dot(mf, mf, nf));
        CHECK(fabs(p) < 1e-13, "free mode %d: gradient component %.3g", k, p);
    }
    free(gf);
    free(mf);
    lattice_free(Lf);
    free(g);
    free(xp);
    free(v);
    free(Hv);
    free(gp);
    free(gm);
    free(By);
}

/* energy per node of an interior layer under the homogeneous strain eps (no xy
 * shear: the periods are lengths along x and y) */
static double density(lattice *L, const double eps[3][3])
{
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    double *x = lattice_positions(L);
    fixture_strain(L, eps);
    size_t n = lattice_n_nodes(L);
    x[3 * n] = sx * (1 + eps[0][0]);
    x[3 * n + 1] = sy * (1 + eps[1][1]);
    double *En = malloc(sizeof(double) * n);
    lattice_node_energy(L, En);
    double W = En[lattice_node(L, 0, 0, 2)], W2 = En[lattice_node(L, sx - 1, sy - 1, 2)];
    CHECK_CLOSE(W, W2, 1e-9, 1e-25); /* every node of a layer alike, the seam's too */
    free(En);
    return W;
}

static void check_elastic(void)
{
    const double ks[][2] = {{1.0, 0.5}, {0.3, 0.7}};
    for (int c = 0; c < 2; c++) {
        double k1 = ks[c][0], k2 = ks[c][1];
        lattice *L = make_p(3, 4, 4, k1, k2);
        const double e = 1e-5;
        for (int i = 0; i < 3; i++) {
            double eps[3][3] = {{0}};
            eps[i][i] = e;
            CHECK_CLOSE(2 * density(L, eps) / (e * e), k1 + 2 * k2, 1e-4, 1e-12);
            int j = (i + 1) % 3;
            double eps2[3][3] = {{0}};
            eps2[i][i] = eps2[j][j] = e;
            CHECK_CLOSE((2 * density(L, eps2) / (e * e) - 2 * (k1 + 2 * k2)) / 2, k2, 1e-4, 1e-9);
        }
        for (int i = 0; i < 2; i++) {
            /* shear in the xz and yz planes as simple shear u_i = 2 e Z (strain e plus a
             * rotation, no energy at this order): z is not periodic, a z displacement
             * growing with X or Y would not be */
            double eps3[3][3] = {{0}};
            eps3[i][2] = 2 * e;
            CHECK_CLOSE(density(L, eps3) / (2 * e * e), k2, 1e-4, 1e-9);
        }
        lattice_free(L);
    }
    printf("periodic elastic constants: C_iiii = k1 + 2 k2, C_iijj = C_ijij = k2 (as the free lattice)\n");
}

static int relax_full(lattice *L, double tol)
{
    relax_solver *s;
    df_error e;
    if (relax_create(L, &s, &e)) {
        fprintf(stderr, "relax_create: %s\n", e.msg);
        exit(1);
    }
    relax_options o = {RELAX_METHOD_FAST, STOP_FORCE, tol, 0, 100000, 0, NULL};
    relax_stats st;
    int rc = relax_solve(s, &o, &st, &e);
    if (rc)
        fprintf(stderr, "relax: %s\n", e.msg);
    relax_free(s);
    return rc;
}

/* uniform drying: stress-free, each period N (1 + kappa (theta - theta_S)) */
static void check_uniform(void)
{
    lattice *L = make_p(5, 4, 6, 1.0, 0.5);
    double th[7];
    for (int Z = 0; Z < 7; Z++)
        th[Z] = 0.23;
    lattice_set_theta(L, th, 0.5, 0.2);
    CHECK(relax_full(L, 1e-13) == DF_OK, "uniform relax");
    double per[2];
    lattice_periods(L, per);
    const double f = 1.0 + 0.2 * (0.23 - 0.5);
    CHECK_CLOSE(per[0], 5 * f, 1e-14, 0);
    CHECK_CLOSE(per[1], 4 * f, 1e-14, 0);
    CHECK(lattice_energy(L) < 1e-24, "uniform shrinkage stores energy %.3g", lattice_energy(L));
    double fm = 0.0;
    for (size_t sid = 0; sid < lattice_n_slots(L); sid++)
        fm = fmax(fm, fabs(lattice_spring_force(L, sid)));
    CHECK(fm < 1e-13, "uniform shrinkage: spring force %.3g", fm);
    printf("uniform shrinkage: periods %.15g %.15g = N (1 + kappa (theta - theta_S)), max |f| %.2g\n", per[0], per[1],
           fm);
    lattice_free(L);
}

/* The reduced plate (docs/periodic.md): in-plane stretch lam of every layer, layer
 * spacings h_I. Interface I (rest b): k1 (h - b) + 4 k2 (1 - sqrt2 b / l) h = 0,
 * l = sqrt(lam^2 + h^2); the periods: sum_Z 2 (k1 + 2 k2)(lam - a_Z) + sum_I 4 k2
 * (1 - sqrt2 b_I / l_I) lam = 0. Newton per interface inside bisection on lam. */
static double interface_h(double lam, double b, double k1, double k2)
{
    double h = b;
    for (int it = 0; it < 100; it++) {
        double l = sqrt(lam * lam + h * h), f = k1 * (h - b) + 4 * k2 * (1 - sqrt(2.0) * b / l) * h;
        double df = k1 + 4 * k2 * (1 - sqrt(2.0) * b / l) + 4 * k2 * sqrt(2.0) * b * h * h / (l * l * l);
        double dh = f / df;
        h -= dh;
        if (fabs(dh) < 1e-17 * h)
            break;
    }
    return h;
}

static double lateral(double lam, const double *a, const double *b, int nz, double k1, double k2, double *hs)
{
    double F = 0.0;
    for (int Z = 0; Z <= nz; Z++)
        F += 2 * (k1 + 2 * k2) * (lam - a[Z]);
    for (int I = 0; I < nz; I++) {
        double h = interface_h(lam, b[I], k1, k2), l = sqrt(lam * lam + h * h);
        if (hs)
            hs[I] = h;
        F += 4 * k2 * (1 - sqrt(2.0) * b[I] / l) * lam;
    }
    return F;
}

static void check_profile(double kappa, double rtol_lin)
{
    const int nz = 8;
    const double k1 = 1.0, k2 = 0.5, thS = 0.5;
    lattice *L = make_p(4, 5, nz, k1, k2);
    double th[nz + 1], a[nz + 1], b[nz], hs[nz];
    for (int Z = 0; Z <= nz; Z++)
        th[Z] = 0.05 + 0.45 / (1 + exp(-(Z - 3.5) / 1.5));
    lattice_set_theta(L, th, thS, kappa);
    for (int Z = 0; Z <= nz; Z++)
        a[Z] = 1 + kappa * (th[Z] - thS);
    for (int I = 0; I < nz; I++)
        b[I] = 1 + kappa * (0.5 * (th[I] + th[I + 1]) - thS);
    double lo = 0.5, hi = 1.5;
    for (int it = 0; it < 200 && hi - lo > 1e-16; it++) {
        double mid = 0.5 * (lo + hi);
        if (lateral(mid, a, b, nz, k1, k2, NULL) > 0)
            hi = mid;
        else
            lo = mid;
    }
    const double lam = 0.5 * (lo + hi);
    lateral(lam, a, b, nz, k1, k2, hs);
    CHECK(relax_full(L, 1e-12) == DF_OK, "profile relax");
    double per[2];
    lattice_periods(L, per);
    CHECK_CLOSE(per[0] / 4, lam, 1e-12, 0);
    CHECK_CLOSE(per[1] / 5, lam, 1e-12, 0);
    /* each layer's in-plane stress from its own shrinkage against the common stretch:
     * every n.n. x spring of layer Z carries k1 (lam - a_Z) */
    double ferr = 0.0, herr = 0.0;
    const double *x = lattice_positions_const(L);
    for (int Z = 0; Z <= nz; Z++)
        for (int Y = 0; Y < 5; Y++)
            for (int X = 0; X < 4; X++) {
                ferr = fmax(ferr, fabs(lattice_spring_force(L, lattice_spring_id(L, X, Y, Z, 0)) - k1 * (lam - a[Z])));
                if (Z < nz)
                    herr = fmax(herr, fabs(x[3 * lattice_node(L, X, Y, Z + 1) + 2] - x[3 * lattice_node(L, X, Y, Z) + 2] -
                                          hs[Z]));
            }
    CHECK(ferr < 1e-11 && herr < 1e-11, "layer forces vs the reduced plate: %.3g, spacings %.3g", ferr, herr);
    /* the linear plate: eps = weighted mean of the layers' and interfaces' shrinkage
     * (weights C11 = k1 + 2 k2 and k1 k2 / C11), exact to O(e^2) */
    const double C11 = k1 + 2 * k2, wI = k1 * k2 / C11;
    double num = 0, den = 0;
    for (int Z = 0; Z <= nz; Z++)
        num += C11 * (a[Z] - 1), den += C11;
    for (int I = 0; I < nz; I++)
        num += wI * (b[I] - 1), den += wI;
    const double eps_lin = num / den;
    printf("depth profile (kappa %g): period/N = %.15g (reduced plate %.15g, linear 1 + %.6g), layer force err %.2g\n",
           kappa, per[0] / 4, lam, eps_lin, ferr);
    CHECK_CLOSE(lam - 1, eps_lin, rtol_lin, 0);
    lattice_free(L);
}

/* A periodic lattice with springs broken (across the seams too, so the equilibrium is
 * not the layer-by-layer one): energy and periods against LAMMPS (boundary p p f,
 * fix box/relax x 0.0 y 0.0: bench/lammps/in.relax_periodic on `make_data.py 6 data.lmp
 * --periodic 5 4 bench/lammps/broken_periodic.txt` with `--centre 3`; lmp 20220106,
 * 2026-12-20) to 1e-8 relative (measured 2e-15 energy, 2e-14 periods). */
static void check_lammps_broken(void)
{
    static const int BR[][4] = {{2, 0, 0, 1}, {2, 1, 0, 1}, {2, 2, 0, 1}, {2, 3, 0, 1}, {2, 0, 1, 1}, {2, 1, 1, 1},
                                {2, 2, 1, 1}, {2, 3, 1, 1}, {2, 0, 0, 3}, {2, 1, 0, 3}, {2, 2, 0, 4}, {2, 3, 0, 4},
                                {4, 1, 0, 0}, {4, 2, 1, 0}, {4, 3, 2, 3}, {0, 0, 0, 4}, {1, 3, 0, 1}, {3, 3, 1, 7},
                                {0, 2, 2, 5}, {1, 1, 1, 6}};
    const double E_lmp = 0.16786855391081262, Lx_lmp = 4.777617538175261, Ly_lmp = 3.8266634767342911;
    lattice *L = make_p(5, 4, 6, 1.0, 0.5);
    fixture_sigmoid_theta(L, 3.0);
    for (size_t b = 0; b < sizeof BR / sizeof BR[0]; b++)
        lattice_break(L, lattice_spring_id(L, BR[b][0], BR[b][1], BR[b][2], BR[b][3]));
    CHECK(lattice_n_broken(L) == 20, "%zu broken", lattice_n_broken(L));
    CHECK(relax_full(L, 1e-12) == DF_OK, "relax with broken springs");
    double per[2], E = lattice_energy(L);
    lattice_periods(L, per);
    printf("broken springs: E = %.15g (LAMMPS %.15g, rel %.2g), periods %.15g %.15g (rel %.2g %.2g)\n", E, E_lmp,
           fabs(E / E_lmp - 1), per[0], per[1], fabs(per[0] / Lx_lmp - 1), fabs(per[1] / Ly_lmp - 1));
    CHECK_CLOSE(E, E_lmp, 1e-8, 0);
    CHECK_CLOSE(per[0], Lx_lmp, 1e-8, 0);
    CHECK_CLOSE(per[1], Ly_lmp, 1e-8, 0);
    lattice_free(L);
}

int main(void)
{
    check_lammps_broken();
    check_derivatives();
    check_elastic();
    check_uniform();
    check_profile(0.2, 2e-2);
    check_profile(1e-4, 2e-5);
    /* N_x < 3 is refused */
    df_params p;
    params_default(&p);
    p.lattice.N_x = 2;
    p.lattice.boundary_xy = BOUNDARY_PERIODIC;
    lattice *L = NULL;
    df_error e;
    CHECK(lattice_create(&p, &L, &e) == DF_EINPUT && !L, "N_x = 2 periodic accepted");
    CHECK_DONE("test_periodic");
}
