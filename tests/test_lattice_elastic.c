/* test_lattice_elastic.c — elastic constants of the spring lattice (paper
 * eqs. 1-2): C_iiii = (k1 + 2 k2)/a0, C_ijij = C_iijj = k2/a0, from the energy
 * density of small homogeneous strains at an interior node (node energy =
 * half of each of its 18 springs = energy per unit cell volume, a0 = 1). Also
 * checks the Hessian-vector product against finite differences of the gradient
 * and the gather-form reference stiffness against the scatter kernel. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "lattice/lattice_impl.h"

static lattice *make(int n, double k1, double k2)
{
    df_params p;
    params_default(&p);
    p.lattice.N_x = p.lattice.N_y = p.lattice.N_z = n;
    p.elastic.k1 = k1;
    p.elastic.k2 = k2;
    return fixture_lattice_p(&p);
}

/* energy density W at interior node (2,2,2) for displacement gradient eps (symmetric) */
static double density(lattice *L, const double eps[3][3])
{
    fixture_strain(L, eps);
    double *En = malloc(sizeof(double) * lattice_n_nodes(L));
    lattice_node_energy(L, En);
    double W = En[lattice_node(L, 2, 2, 2)];
    free(En);
    return W;
}

int main(void)
{
    const double ks[][2] = {{1.0, 0.5}, {1.0, 0.0}, {0.3, 0.7}};
    for (int c = 0; c < 3; c++) {
        double k1 = ks[c][0], k2 = ks[c][1];
        lattice *L = make(4, k1, k2);
        const double e = 1e-5;
        for (int i = 0; i < 3; i++) {
            double eps[3][3] = {{0}};
            eps[i][i] = e; /* uniaxial: W = 1/2 C_iiii e^2 */
            double Ciiii = 2 * density(L, eps) / (e * e);
            CHECK_CLOSE(Ciiii, k1 + 2 * k2, 1e-4, 1e-12);
            int j = (i + 1) % 3;
            double eps2[3][3] = {{0}};
            eps2[i][i] = eps2[j][j] = e; /* W = 1/2 (C_iiii + C_jjjj + 2 C_iijj) e^2 */
            double Ciijj = (2 * density(L, eps2) / (e * e) - 2 * (k1 + 2 * k2)) / 2;
            CHECK_CLOSE(Ciijj, k2, 1e-4, 1e-9);
            double eps3[3][3] = {{0}};
            eps3[i][j] = eps3[j][i] = e; /* pure shear: W = 2 C_ijij e^2 */
            double Cijij = density(L, eps3) / (2 * e * e);
            CHECK_CLOSE(Cijij, k2, 1e-4, 1e-9);
            if (c == 0 && i == 0)
                printf("k1=%g k2=%g: C_xxxx = %.6f (k1+2k2 = %g), C_xxyy = %.6f, C_xyxy = %.6f (k2 = %g)\n", k1, k2,
                       Ciiii, k1 + 2 * k2, Ciijj, Cijij, k2);
        }
        /* a rigid rotation carries no energy */
        double th = 0.3, eps[3][3] = {{cos(th) - 1, -sin(th), 0}, {sin(th), cos(th) - 1, 0}, {0, 0, 0}};
        CHECK_CLOSE(density(L, eps), 0.0, 0, 1e-20);
        lattice_free(L);
    }

    /* Hessian-vector product vs central differences of the gradient */
    lattice *L = make(5, 1.0, 0.5);
    double th[6] = {0.05, 0.1, 0.3, 0.45, 0.5, 0.5};
    lattice_set_theta(L, th, 0.5, 0.2);
    size_t n3 = 3 * lattice_n_nodes(L);
    double *x = lattice_positions(L), *v = malloc(sizeof(double) * n3), *Hv = malloc(sizeof(double) * n3),
           *gp = malloc(sizeof(double) * n3), *gm = malloc(sizeof(double) * n3), *xp = malloc(sizeof(double) * n3);
    uint64_t s = 7;
    for (size_t i = 0; i < n3; i++) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        x[i] += 0.05 * ((double)(s >> 11) / 9007199254740992.0 - 0.5);
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        v[i] = (double)(s >> 11) / 9007199254740992.0 - 0.5;
    }
    lattice_break(L, lattice_spring_id(L, 1, 1, 1, 0));
    lattice_hess_vec(L, x, v, Hv);
    const double h = 1e-6;
    for (size_t i = 0; i < n3; i++)
        xp[i] = x[i] + h * v[i];
    lattice_energy_grad(L, xp, gp);
    for (size_t i = 0; i < n3; i++)
        xp[i] = x[i] - h * v[i];
    lattice_energy_grad(L, xp, gm);
    double err = 0, mx = 0;
    for (size_t i = 0; i < n3; i++) {
        err = fmax(err, fabs((gp[i] - gm[i]) / (2 * h) - Hv[i]));
        mx = fmax(mx, fabs(Hv[i]));
    }
    CHECK(err < 1e-6 * (1 + mx), "exact Hessian-vector vs FD of the gradient: err %.3g (max %.3g)", err, mx);
    printf("Hessian-vector vs FD: max err %.3g (max |Hv| %.3g)\n", err, mx);

    /* broken springs in the planes the by-component kernels run as whole planes
     * (Z = 2, 3 here), at the faces X = 0 and Y = 0 too */
    const int brk[][4] = {{0, 2, 2, 0}, {2, 2, 2, 5}, {3, 3, 3, 8}, {4, 0, 2, 3}, {2, 2, 3, 2}, {0, 0, 3, 7}};
    for (size_t b = 0; b < sizeof brk / sizeof brk[0]; b++)
        lattice_break(L, lattice_spring_id(L, brk[b][0], brk[b][1], brk[b][2], brk[b][3]));
    /* Hessian blocks frozen in single precision, product on by-component vectors =
     * the on-the-fly product, exact and Gauss-Newton forms, both y = H u and
     * y = r - H u; an all-zero block array would give Hv = 0 and fail */
    const size_t nn = lattice_n_nodes(L);
    float *blk = malloc(sizeof(float) * lattice_hess_block_floats(L));
    float *uf = malloc(sizeof(float) * n3), *rf = malloc(sizeof(float) * n3), *yf = malloc(sizeof(float) * n3),
          *zf = malloc(sizeof(float) * n3);
    for (size_t i = 0; i < nn; i++)
        for (int c = 0; c < 3; c++) {
            uf[c * nn + i] = (float)v[3 * i + c];
            rf[c * nn + i] = (float)(0.25 * c - 0.3);
        }
    for (int gn = 0; gn < 2; gn++) {
        lattice_set_exact_hessian(L, !gn);
        lattice_hess_vec(L, x, v, Hv);
        lattice_hess_blocks(L, x, blk);
        lattice_block_residual(L, blk, NULL, uf, yf);
        lattice_block_residual(L, blk, rf, uf, zf);
        double err2 = 0;
        err = 0;
        mx = 0;
        for (size_t i = 0; i < nn; i++)
            for (int c = 0; c < 3; c++) {
                err = fmax(err, fabs(yf[c * nn + i] - Hv[3 * i + c]));
                err2 = fmax(err2, fabs(zf[c * nn + i] - (rf[c * nn + i] - Hv[3 * i + c])));
                mx = fmax(mx, fabs(Hv[3 * i + c]));
            }
        CHECK(mx > 0.1 && err < 1e-5 * mx && err2 < 1e-5 * mx,
              "frozen Hessian blocks (%s) vs on the fly: err %.3g, residual form %.3g (max %.3g)",
              gn ? "Gauss-Newton" : "exact", err, err2, mx);
        printf("frozen Hessian blocks (%s) vs on the fly: max err %.3g, residual form %.3g (max |Hv| %.3g)\n",
               gn ? "Gauss-Newton" : "exact", err, err2, mx);
    }
    lattice_set_exact_hessian(L, 1);
    /* K0 residual on by-component vectors = the node-by-node float kernel, bit for bit,
     * with the springs broken above, and after the broken flags were set wholesale
     * (the path of a resume) */
    float *ua = malloc(sizeof(float) * n3), *ra = malloc(sizeof(float) * n3), *ya = malloc(sizeof(float) * n3);
    for (size_t i = 0; i < nn; i++)
        for (int c = 0; c < 3; c++) {
            ua[3 * i + c] = uf[c * nn + i];
            ra[3 * i + c] = rf[c * nn + i];
        }
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1) { /* the same flags set wholesale */
            uint8_t *fl = malloc(lattice_n_slots(L));
            memcpy(fl, lattice_broken_flags(L), lattice_n_slots(L));
            CHECK(lattice_set_broken_flags(L, fl, lattice_n_slots(L)) == DF_OK, "set broken flags");
            free(fl);
        }
        lat_k0_residual_f(L, ra, ua, ya);
        lat_k0_residual_soa(L, rf, uf, yf);
        size_t diff = 0, nz = 0;
        for (size_t i = 0; i < nn; i++)
            for (int c = 0; c < 3; c++) {
                diff += memcmp(&ya[3 * i + c], &yf[c * nn + i], sizeof(float)) != 0;
                nz += yf[c * nn + i] != rf[c * nn + i];
            }
        CHECK(diff == 0 && nz > n3 / 2, "K0 residual by component vs node by node (%s): %zu of %zu differ (%zu moved)",
              pass ? "flags set" : "springs broken", diff, n3, nz);
    }
    free(blk);
    free(uf);
    free(rf);
    free(yf);
    free(zf);
    free(ua);
    free(ra);
    free(ya);

    /* reference stiffness: gather form = scatter kernel */
    int lo[3] = {0, 0, 0}, hi[3] = {5, 5, 5};
    lat_kernel(L, LAT_OP_K0, x, v, gp, lo, hi);
    lat_k0_apply(L, v, gm);
    err = 0;
    for (size_t i = 0; i < n3; i++)
        err = fmax(err, fabs(gp[i] - gm[i]));
    CHECK(err < 1e-14, "K0 gather vs scatter: %.3g", err);
    free(v);
    free(Hv);
    free(gp);
    free(gm);
    free(xp);
    lattice_free(L);
    CHECK_DONE("test_lattice_elastic");
}
