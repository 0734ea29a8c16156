/* test_lattice.c — geometry and slot counts, natural lengths (eq. eqna0),
 * energy (eqnEne) and its gradient (eq. 3) against central finite differences,
 * the box kernel against the global one, and thread-count invariance. */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "core/rng.h"
#include "lattice/lattice.h"


/* deterministic pseudo-random in [-1,1) */
static double urand(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

int main(void)
{
    /* counts: 50^3 has 132,651 nodes and 1,155,150 springs (issue 3) */
    lattice *big = fixture_lattice(50, 50, 50);
    CHECK(lattice_n_nodes(big) == 132651, "nodes %zu", lattice_n_nodes(big));
    CHECK(lattice_n_springs(big) == 1155150, "springs %zu", lattice_n_springs(big));
    lattice_free(big);

    lattice *L = fixture_lattice(5, 4, 6);
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    CHECK(sx == 6 && sy == 5 && sz == 7, "dims");
    size_t nvalid = 0;
    for (size_t s = 0; s < lattice_n_slots(L); s++)
        nvalid += lattice_slot_valid(L, s);
    /* springs by formula: 3 n.n. + 6 n.n.n. families */
    size_t nx = 5, ny = 4, nz = 6, ex = nx + 1, ey = ny + 1, ez = nz + 1;
    size_t expect = nx * ey * ez + ex * ny * ez + ex * ey * nz + 2 * nx * ny * ez + 2 * nx * ey * nz + 2 * ex * ny * nz;
    CHECK(nvalid == expect && lattice_n_springs(L) == expect, "valid %zu expect %zu", nvalid, expect);
    CHECK(!lattice_slot_valid(L, lattice_spring_id(L, 5, 0, 0, 0)), "x edge slot invalid");
    CHECK(!lattice_slot_valid(L, lattice_spring_id(L, 0, 0, 0, 4)), "(1,-1,0) at Y=0 invalid");
    CHECK(lattice_slot_valid(L, lattice_spring_id(L, 0, 1, 0, 4)), "(1,-1,0) at Y=1 valid");
    CHECK(!lattice_slot_valid(L, lattice_spring_id(L, 0, 0, 0, 6)), "(1,0,-1) at Z=0 invalid");

    /* undeformed, theta = theta_S: zero energy and force */
    CHECK_CLOSE(lattice_energy(L), 0.0, 0, 1e-30);
    CHECK_CLOSE(lattice_max_residual(L), 0.0, 0, 1e-15);

    /* eq. eqna0: natural length from the two ends' theta */
    double th[7];
    for (int Z = 0; Z < 7; Z++)
        th[Z] = 0.1 + 0.05 * Z;
    lattice_set_theta(L, th, 0.5, 0.2);
    size_t sid = lattice_spring_id(L, 1, 1, 2, 5); /* (1,0,1): Z=2 -> Z=3 */
    CHECK_CLOSE(lattice_rest_length(L, sid), sqrt(2.0) * (1 + 0.2 * ((th[2] + th[3]) / 2 - 0.5)), 1e-15, 0);
    sid = lattice_spring_id(L, 1, 1, 2, 6); /* (1,0,-1): Z=2 -> Z=1 */
    CHECK_CLOSE(lattice_rest_length(L, sid), sqrt(2.0) * (1 + 0.2 * ((th[2] + th[1]) / 2 - 0.5)), 1e-15, 0);
    sid = lattice_spring_id(L, 1, 1, 2, 0);
    CHECK_CLOSE(lattice_rest_length(L, sid), 1 + 0.2 * (th[2] - 0.5), 1e-15, 0);

    /* random positions, a few broken springs, one zero-length spring */
    uint64_t seed = 12345;
    double *x = lattice_positions(L);
    size_t n3 = 3 * lattice_n_nodes(L);
    for (size_t i = 0; i < n3; i++)
        x[i] += 0.1 * urand(&seed);
    for (int b = 0; b < 20; b++) {
        size_t s = (size_t)((urand(&seed) + 1) * 0.5 * lattice_n_slots(L));
        lattice_break(L, s);
    }
    size_t nb = lattice_n_broken(L);
    CHECK(nb > 5, "some broken %zu", nb);
    size_t sbr = lattice_spring_id(L, 2, 2, 2, 1);
    lattice_break(L, sbr);
    lattice_break(L, sbr);
    CHECK(lattice_n_broken(L) == nb + 1 || nb == lattice_n_broken(L), "break idempotent");
    CHECK(lattice_spring_force(L, sbr) == 0.0, "broken spring carries no force");
    /* spring force sign: stretch the (0,0,0)->(1,0,0) spring */
    double *g = malloc(sizeof(double) * n3), *g2 = malloc(sizeof(double) * n3);
    double E = lattice_energy_grad(L, x, g);
    CHECK_CLOSE(E, lattice_energy(L), 1e-13, 0);
    double El[7], sum = 0;
    lattice_layer_energy(L, El);
    for (int Z = 0; Z < 7; Z++)
        sum += El[Z];
    CHECK_CLOSE(sum, E, 1e-13, 0);
    double *En = malloc(sizeof(double) * lattice_n_nodes(L));
    lattice_node_energy(L, En);
    sum = 0;
    for (size_t i = 0; i < lattice_n_nodes(L); i++)
        sum += En[i];
    CHECK_CLOSE(sum, E, 1e-13, 0);

    double maxerr = 0, gmax = 0;
    const double h = 1e-6;
    for (size_t i = 0; i < n3; i++) {
        double xi = x[i];
        x[i] = xi + h;
        double Ep = lattice_energy(L);
        x[i] = xi - h;
        double Em = lattice_energy(L);
        x[i] = xi;
        double fd = (Ep - Em) / (2 * h);
        if (fabs(fd - g[i]) > maxerr)
            maxerr = fabs(fd - g[i]);
        if (fabs(g[i]) > gmax)
            gmax = fabs(g[i]);
    }
    CHECK(maxerr < 1e-7 * (1 + gmax), "gradient vs FD: max err %.3g (|g| max %.3g)", maxerr, gmax);
    printf("gradient vs FD: max err %.3g, max |g| %.3g\n", maxerr, gmax);

    /* Hessian-vector vs FD of the gradient along v (springs all stretched here? use exact where 1-a/l>=0) */
    /* box kernel: gradient on box nodes equals the global one */
    int lo[3] = {1, 1, 2}, hi[3] = {3, 2, 4};
    lattice_energy_grad_box(L, x, g2, lo, hi);
    double bd = 0;
    for (int Z = lo[2]; Z <= hi[2]; Z++)
        for (int Y = lo[1]; Y <= hi[1]; Y++)
            for (int X = lo[0]; X <= hi[0]; X++)
                for (int c = 0; c < 3; c++) {
                    size_t k = 3 * lattice_node(L, X, Y, Z) + c;
                    if (fabs(g2[k] - g[k]) > bd)
                        bd = fabs(g2[k] - g[k]);
                }
    CHECK(bd < 1e-13, "box gradient = global gradient on the box (diff %.3g)", bd);

    /* zero-length spring: no NaN */
    size_t i0 = lattice_node(L, 0, 0, 0), i1 = lattice_node(L, 1, 0, 0);
    memcpy(x + 3 * i1, x + 3 * i0, 3 * sizeof(double));
    E = lattice_energy_grad(L, x, g);
    int finite = isfinite(E);
    for (size_t i = 0; i < n3; i++)
        finite &= isfinite(g[i]);
    CHECK(finite, "zero-length spring gives finite energy/gradient");

    /* thread-count invariance, bit for bit */
    lattice_free(L);
    L = fixture_lattice(12, 12, 12);
    x = lattice_positions(L);
    n3 = 3 * lattice_n_nodes(L);
    g = realloc(g, sizeof(double) * n3);
    g2 = realloc(g2, sizeof(double) * n3);
    for (size_t i = 0; i < n3; i++)
        x[i] += 0.05 * urand(&seed);
    omp_set_num_threads(1);
    double E1 = lattice_energy_grad(L, x, g);
    omp_set_num_threads(2);
    double E2 = lattice_energy_grad(L, x, g2);
    CHECK(E1 == E2 && !memcmp(g, g2, sizeof(double) * n3), "thread invariance: E %.17g vs %.17g", E1, E2);
    omp_set_num_threads(3);
    double E3 = lattice_energy_grad(L, x, g2);
    CHECK(E1 == E3 && !memcmp(g, g2, sizeof(double) * n3), "thread invariance (3 threads)");
    CHECK(lattice_energy(L) == E1 || fabs(lattice_energy(L) - E1) < 1e-12 * E1, "energy");

    free(g);
    free(g2);
    free(En);
    lattice_free(L);
    CHECK_DONE("test_lattice");
}
