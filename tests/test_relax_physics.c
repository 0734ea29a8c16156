/* test_relax_physics.c — equilibria against theory (Sec. II.A, II.C): a
 * theta_L linear in z (linear eigenstrain, compatible) bends the free block
 * into a sphere of curvature kappa dtheta/dz with ~zero stress, while a
 * sigmoid profile leaves large interior forces; symmetry x<->y and X -> N-X;
 * a fragment cut loose relaxes to the sum of its parts and a floppy node does
 * no harm; FAST = CG with breaks; thread-count invariance; the multigrid
 * preconditioner updated after breaks gives bit-identical results to a fresh one. */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "lattice/lattice.h"
#include "solve/relax.h"


static int solve(lattice *L, relax_method m, double tol, relax_stats *st)
{
    relax_solver *s;
    df_error e;
    if (relax_create(L, &s, &e))
        return -1;
    relax_options o = {m, STOP_FORCE, tol, 1e-4, 100000, 0, NULL};
    int rc = relax_solve(s, &o, st, &e);
    if (rc)
        fprintf(stderr, "solve: %s\n", e.msg);
    relax_free(s);
    return rc;
}

/* max |force| over springs with both ends at least m nodes from every face */
static double interior_max_force(const lattice *L, int m)
{
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    double f = 0;
    for (size_t sid = 0; sid < lattice_n_slots(L); sid++) {
        if (!lattice_slot_valid(L, sid))
            continue;
        int X, Y, Z, d;
        lattice_spring_ends(L, sid, &X, &Y, &Z, &d);
        int X2 = X + LAT_DIR[d][0], Y2 = Y + LAT_DIR[d][1], Z2 = Z + LAT_DIR[d][2];
        int lo = X < X2 ? X : X2, hi = X > X2 ? X : X2;
        int ok = lo >= m && hi <= sx - 1 - m;
        lo = Y < Y2 ? Y : Y2, hi = Y > Y2 ? Y : Y2;
        ok &= lo >= m && hi <= sy - 1 - m;
        lo = Z < Z2 ? Z : Z2, hi = Z > Z2 ? Z : Z2;
        ok &= lo >= m && hi <= sz - 1 - m;
        if (ok)
            f = fmax(f, fabs(lattice_spring_force(L, sid)));
    }
    return f;
}

int main(void)
{
    relax_stats st;
    /* --- linear theta: bending without stress --- */
    {
        const int N = 12;
        lattice *L = fixture_lattice(N, N, N);
        double th[13], g = 0.01; /* dtheta/dZ */
        for (int Z = 0; Z <= N; Z++)
            th[Z] = 0.5 - g * (N - Z);
        lattice_set_theta(L, th, 0.5, 0.2);
        CHECK(solve(L, RELAX_METHOD_FAST, 1e-10, &st) == DF_OK, "linear theta solve");
        double f_lin = interior_max_force(L, 3);
        /* force scale if the block could not bend: k * kappa * (theta range)/2 */
        double scale = 1.0 * 0.2 * g * N / 2;
        printf("linear theta: interior max |force| %.3g vs restrained scale %.3g (E = %.3g)\n", f_lin, scale,
               st.energy);
        CHECK(f_lin < 0.02 * scale, "linear theta: nearly stress-free interior (%.3g vs %.3g)", f_lin, scale);
        /* curvature of the top surface along x and y (second differences: blind to a
         * rigid tilt): 1/R = kappa dtheta/dz per unit deformed length */
        const double *x = lattice_positions_const(L);
        double curv = 0;
        for (int ax = 0; ax < 2; ax++) {
            const double *c = x + 3 * lattice_node(L, N / 2, N / 2, 0);
            const double *p = x + 3 * lattice_node(L, N / 2 + (ax ? 0 : 4), N / 2 + (ax ? 4 : 0), 0);
            const double *m = x + 3 * lattice_node(L, N / 2 - (ax ? 0 : 4), N / 2 - (ax ? 4 : 0), 0);
            double h = 0.5 * (p[ax] - m[ax]);
            double ca = -(p[2] + m[2] - 2 * c[2]) / (h * h); /* centre of curvature above (z < 0) */
            curv += 0.5 * ca;
            double tilt = (p[2] - m[2]) / (2 * h);
            CHECK(fabs(tilt) < 1e-6, "no rigid tilt from the solver (tilt %.3g)", tilt);
            printf("linear theta: top-surface curvature along %c: %.5g\n", ax ? 'y' : 'x', ca);
        }
        double a_top = 1 + 0.2 * (th[0] - 0.5);
        double expect = 0.2 * g / a_top;
        printf("linear theta: mean curvature %.5g, expected kappa dtheta/dz / a_top = %.5g\n", curv, expect);
        CHECK_CLOSE(curv, expect, 0.05, 0);
        /* control: a sigmoid profile is not compatible: large interior forces */
        fixture_sigmoid_theta(L, 4.0);
        lattice_reset_positions(L);
        CHECK(solve(L, RELAX_METHOD_FAST, 1e-9, &st) == DF_OK, "sigmoid solve");
        double f_sig = interior_max_force(L, 3);
        printf("sigmoid theta: interior max |force| %.3g\n", f_sig);
        CHECK(f_sig > 10 * f_lin, "sigmoid has real stress (%.3g vs %.3g)", f_sig, f_lin);
        lattice_free(L);
    }

    /* --- symmetry x <-> y and X -> N - X, laterally uniform theta --- */
    {
        const int N = 8, NZ = 10;
        lattice *L = fixture_lattice(N, N, NZ);
        fixture_sigmoid_theta(L, 3.0);
        CHECK(solve(L, RELAX_METHOD_FAST, 1e-11, &st) == DF_OK, "symmetry solve");
        const double *x = lattice_positions_const(L);
        double ds = 0, dm = 0;
        for (int Z = 0; Z <= NZ; Z++)
            for (int Y = 0; Y <= N; Y++)
                for (int X = 0; X <= N; X++) {
                    const double *a = x + 3 * lattice_node(L, X, Y, Z);
                    const double *b = x + 3 * lattice_node(L, Y, X, Z); /* swap */
                    ds = fmax(ds, fmax(fabs(a[0] - b[1]), fmax(fabs(a[1] - b[0]), fabs(a[2] - b[2]))));
                }
        /* mirror about the block centre: x(X) - N/2 = -(x(N-X) - N/2) */
        double cx = 0;
        for (int Y = 0; Y <= N; Y++)
            cx += x[3 * lattice_node(L, 0, Y, 0)] + x[3 * lattice_node(L, N, Y, 0)];
        cx /= 2 * (N + 1);
        for (int Z = 0; Z <= NZ; Z++)
            for (int Y = 0; Y <= N; Y++)
                for (int X = 0; X <= N; X++) {
                    const double *a = x + 3 * lattice_node(L, X, Y, Z), *m = x + 3 * lattice_node(L, N - X, Y, Z);
                    dm = fmax(dm, fmax(fabs((a[0] - cx) + (m[0] - cx)), fmax(fabs(a[1] - m[1]), fabs(a[2] - m[2]))));
                }
        printf("symmetry: x<->y deviation %.3g, X->N-X deviation %.3g\n", ds, dm);
        CHECK(ds < 1e-8 && dm < 1e-8, "symmetric equilibrium (%.3g, %.3g)", ds, dm);
        lattice_free(L);
    }

    /* --- a fragment cut loose + a floppy node --- */
    {
        const int N = 10, cut = 3;
        lattice *L = fixture_lattice(N, N, N);
        fixture_sigmoid_theta(L, 3.0);
        /* cut every spring between X <= cut-1 and X >= cut */
        for (size_t sid = 0; sid < lattice_n_slots(L); sid++) {
            if (!lattice_slot_valid(L, sid))
                continue;
            int X, Y, Z, d;
            lattice_spring_ends(L, sid, &X, &Y, &Z, &d);
            if (X == cut - 1 && LAT_DIR[d][0] == 1)
                lattice_break(L, sid);
        }
        double Ecut[2];
        for (int m = 0; m < 2; m++) {
            lattice_reset_positions(L);
            CHECK(solve(L, m ? RELAX_METHOD_CG : RELAX_METHOD_FAST, 1e-9, &st) == DF_OK, "fragment solve m=%d", m);
            Ecut[m] = st.energy;
        }
        /* the two pieces relaxed alone */
        lattice *A = fixture_lattice(cut - 1, N, N), *B = fixture_lattice(N - cut, N, N);
        fixture_sigmoid_theta(A, 3.0);
        fixture_sigmoid_theta(B, 3.0);
        relax_stats sa, sb;
        CHECK(solve(A, RELAX_METHOD_FAST, 1e-10, &sa) == DF_OK && solve(B, RELAX_METHOD_FAST, 1e-10, &sb) == DF_OK,
              "pieces");
        printf("fragment: E(cut block) FAST %.12g CG %.12g, pieces %.12g\n", Ecut[0], Ecut[1], sa.energy + sb.energy);
        CHECK_CLOSE(Ecut[0], sa.energy + sb.energy, 1e-8, 0);
        CHECK_CLOSE(Ecut[0], Ecut[1], 1e-9, 0);
        lattice_free(A);
        lattice_free(B);
        /* floppy node: every spring at (5,5,0) broken */
        size_t i = lattice_node(L, 5, 5, 0);
        for (size_t sid = 0; sid < lattice_n_slots(L); sid++) {
            if (!lattice_slot_valid(L, sid))
                continue;
            int X, Y, Z, d;
            lattice_spring_ends(L, sid, &X, &Y, &Z, &d);
            size_t j = lattice_node(L, X + LAT_DIR[d][0], Y + LAT_DIR[d][1], Z + LAT_DIR[d][2]);
            if (sid % lattice_n_nodes(L) == i || j == i)
                lattice_break(L, sid);
        }
        lattice_reset_positions(L);
        int rc = solve(L, RELAX_METHOD_FAST, 1e-9, &st);
        CHECK(rc == DF_OK && isfinite(st.energy) && st.max_residual <= 1e-9, "floppy node: rc %d E %g res %g", rc,
              st.energy, st.max_residual);
        const double *x = lattice_positions_const(L);
        /* it carries no energy; the multigrid correction moves it along with its neighbourhood */
        double dr = fabs(x[3 * i] - 5) + fabs(x[3 * i + 1] - 5) + fabs(x[3 * i + 2]);
        CHECK(isfinite(dr) && dr < 2.0, "floppy node stays finite and near its place (moved %.3g)", dr);
        lattice_free(L);
    }

    /* --- FAST vs CG with random top-plane breaks; thread invariance; MG purity --- */
    {
        const int N = 10;
        lattice *L = fixture_lattice(N, N, N);
        fixture_sigmoid_theta(L, 2.5);
        uint64_t s = 99;
        for (int b = 0; b < 40; b++) {
            s = s * 6364136223846793005ULL + 1442695040888963407ULL;
            int X = (int)((s >> 20) % N), Y = (int)((s >> 40) % N);
            lattice_break(L, lattice_spring_id(L, X, Y, 0, (int)((s >> 8) % 2)));
        }
        double E[2];
        size_t n3 = 3 * lattice_n_nodes(L);
        double *xs[2] = {malloc(sizeof(double) * n3), malloc(sizeof(double) * n3)};
        for (int m = 0; m < 2; m++) {
            lattice_reset_positions(L);
            CHECK(solve(L, m ? RELAX_METHOD_CG : RELAX_METHOD_FAST, 1e-9, &st) == DF_OK, "broken solve");
            E[m] = st.energy;
        }
        CHECK_CLOSE(E[0], E[1], 1e-9, 0);
        printf("with 40 broken top springs: E FAST %.15g CG %.15g\n", E[0], E[1]);
        for (int t = 0; t < 2; t++) {
            omp_set_num_threads(t + 1);
            lattice_reset_positions(L);
            CHECK(solve(L, RELAX_METHOD_FAST, 1e-9, &st) == DF_OK, "FAST solve on %d thread(s)", t + 1);
            memcpy(xs[t], lattice_positions_const(L), sizeof(double) * n3);
        }
        CHECK(!memcmp(xs[0], xs[1], sizeof(double) * n3), "FAST solve bit-identical with 1 and 2 threads");
        for (int t = 0; t < 2; t++) {
            omp_set_num_threads(t + 1);
            lattice_reset_positions(L);
            CHECK(solve(L, RELAX_METHOD_CG, 1e-9, &st) == DF_OK, "CG solve on %d thread(s)", t + 1);
            memcpy(xs[t], lattice_positions_const(L), sizeof(double) * n3);
        }
        CHECK(!memcmp(xs[0], xs[1], sizeof(double) * n3), "CG solve bit-identical with 1 and 2 threads");
        omp_set_num_threads(2);

        /* one solver across breaks (incremental preconditioner) vs a fresh solver */
        relax_solver *sv;
        df_error e;
        CHECK(relax_create(L, &sv, &e) == DF_OK, "relax_create");
        relax_options o = {RELAX_METHOD_FAST, STOP_FORCE, 1e-9, 1e-4, 100000, 0, NULL};
        lattice_reset_positions(L);
        CHECK(relax_solve(sv, &o, &st, &e) == DF_OK, "solve before the breaks");
        for (int b = 0; b < 3; b++) {
            size_t sid = lattice_spring_id(L, 3 + b, 4, 1, 5);
            lattice_break(L, sid);
            relax_notify_break(sv, sid);
        }
        double *x0 = malloc(sizeof(double) * n3);
        memcpy(x0, lattice_positions_const(L), sizeof(double) * n3);
        CHECK(relax_solve(sv, &o, &st, &e) == DF_OK, "solve after the breaks, reused solver");
        memcpy(xs[0], lattice_positions_const(L), sizeof(double) * n3);
        relax_free(sv);
        memcpy(lattice_positions(L), x0, sizeof(double) * n3);
        CHECK(relax_create(L, &sv, &e) == DF_OK, "relax_create (fresh)");
        CHECK(relax_solve(sv, &o, &st, &e) == DF_OK, "solve after the breaks, fresh solver");
        memcpy(xs[1], lattice_positions_const(L), sizeof(double) * n3);
        relax_free(sv);
        CHECK(!memcmp(xs[0], xs[1], sizeof(double) * n3),
              "solve after breaks: reused solver == fresh solver, bit for bit (resume safety)");
        free(x0);
        free(xs[0]);
        free(xs[1]);
        lattice_free(L);
    }
    CHECK_DONE("test_relax_physics");
}
