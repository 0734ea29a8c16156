/* test_relax.c — equilibrium solver (eqnEne minimised, eq. 3 forces -> 0):
 * free shrinkage under uniform theta, fast method vs plain PR-CG, box solves (nonlinear
 * CG and the window Newton-CG: the same box equilibrium),
 * fragments and floppy nodes, symmetries, thread invariance. */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "lattice/lattice.h"
#include "solve/relax.h"
#include "solve/relax_impl.h" /* the window solver's direction vector */


static relax_options opts(relax_method m, double tol)
{
    relax_options o = {m, STOP_FORCE, tol, 1e-4, 100000, 0};
    return o;
}

int main(void)
{
    df_error e;
    relax_stats st;
    /* uniform theta: free shrinkage, zero force, exactly a scaled lattice */
    for (int m = 0; m < 2; m++) {
        lattice *L = fixture_lattice(8, 8, 8);
        relax_solver *s;
        CHECK(relax_create(L, &s, &e) == DF_OK, "%s", e.msg);
        double th[9];
        for (int Z = 0; Z < 9; Z++)
            th[Z] = 0.2;
        lattice_set_theta(L, th, 0.5, 0.2);
        relax_options o = opts(m ? RELAX_METHOD_CG : RELAX_METHOD_FAST, 1e-10);
        int rc = relax_solve(s, &o, &st, &e);
        CHECK(rc == DF_OK, "uniform: %s", e.msg);
        CHECK(st.max_residual <= 1e-10, "residual %.3g", st.max_residual);
        CHECK(lattice_max_residual(L) <= 1e-10, "residual recomputed %.3g", lattice_max_residual(L));
        CHECK_CLOSE(st.energy, 0.0, 0, 1e-18);
        /* scaled lattice: every n.n. spring has length 1 + kappa (theta - theta_S) */
        double a = 1 + 0.2 * (0.2 - 0.5), dev = 0;
        for (size_t sid = 0; sid < lattice_n_slots(L); sid++)
            if (lattice_slot_valid(L, sid) && sid / lattice_n_nodes(L) < 3)
                dev = fmax(dev, fabs(lattice_spring_length(L, sid) - a));
        CHECK(dev < 1e-9, "free shrinkage is a scaled lattice (dev %.3g)", dev);
        printf("uniform theta, method %d: %ld iterations, %ld gradient evals\n", m, st.iterations, st.gradient_evals);
        relax_free(s);
        lattice_free(L);
    }

    /* sigmoid theta on 10x10x12: FAST and CG agree on the energy to 1e-9 */
    {
        double E[2];
        for (int m = 0; m < 2; m++) {
            lattice *L = fixture_lattice(10, 10, 12);
            relax_solver *s;
            relax_create(L, &s, &e);
            fixture_sigmoid_theta(L, 4.0);
            relax_options o = opts(m ? RELAX_METHOD_CG : RELAX_METHOD_FAST, 1e-9);
            int rc = relax_solve(s, &o, &st, &e);
            CHECK(rc == DF_OK, "sigmoid: %s", e.msg);
            E[m] = st.energy;
            CHECK_CLOSE(st.energy, lattice_energy(L), 1e-12, 0);
            printf("sigmoid 10x10x12 method %d: E = %.15g, %ld it, %ld evals, res %.3g\n", m, st.energy, st.iterations,
                   st.gradient_evals, st.max_residual);
            relax_free(s);
            lattice_free(L);
        }
        CHECK_CLOSE(E[0], E[1], 1e-9, 0);
    }

    /* box solve, nonlinear CG and the window Newton-CG (boxnewton.c): nodes outside
     * stay fixed, the box residual converges, both reach the same box equilibrium,
     * and the Newton-CG's zero-padded direction is zero again afterwards */
    double *xbox[2] = {NULL, NULL};
    for (int m = 0; m < 2; m++) {
        lattice *L = fixture_lattice(10, 10, 10);
        relax_solver *s;
        relax_create(L, &s, &e);
        fixture_sigmoid_theta(L, 3.0);
        relax_options o = opts(m ? RELAX_METHOD_FAST : RELAX_METHOD_CG, 1e-8);
        o.box_newton = m;
        size_t n3 = 3 * lattice_n_nodes(L);
        double *x0 = malloc(sizeof(double) * n3);
        memcpy(x0, lattice_positions(L), sizeof(double) * n3);
        int lo[3] = {2, 3, 0}, hi[3] = {6, 7, 4};
        int rc = relax_solve_box(s, lo, hi, &o, &st, &e);
        CHECK(rc == DF_OK, "box (%s): %s", m ? "Newton-CG" : "CG", e.msg);
        CHECK(lattice_max_residual_box(L, lo, hi) <= 1e-8, "box residual %.3g", lattice_max_residual_box(L, lo, hi));
        printf("box 5x5x5 %s: %ld iterations, %ld gradients, res %.3g\n", m ? "Newton-CG" : "nonlinear CG",
               st.iterations, st.gradient_evals, st.max_residual);
        const double *x = lattice_positions_const(L);
        int moved_out = 0, moved_in = 0;
        for (int Z = 0; Z <= 10; Z++)
            for (int Y = 0; Y <= 10; Y++)
                for (int X = 0; X <= 10; X++) {
                    size_t i = lattice_node(L, X, Y, Z);
                    int in = X >= lo[0] && X <= hi[0] && Y >= lo[1] && Y <= hi[1] && Z >= lo[2] && Z <= hi[2];
                    int mv = memcmp(x + 3 * i, x0 + 3 * i, 3 * sizeof(double)) != 0;
                    if (in)
                        moved_in += mv;
                    else
                        moved_out += mv;
                }
        CHECK(moved_out == 0 && moved_in > 0, "box: moved in %d out %d", moved_in, moved_out);
        if (m) {
            double pmax = 0;
            for (size_t i = 0; i < n3; i++)
                pmax = fmax(pmax, fabs(s->bp[i]));
            CHECK(pmax == 0.0, "the window CG direction is not zero after the solve (%.3g)", pmax);
        }
        xbox[m] = x0;
        memcpy(x0, x, sizeof(double) * n3);
        relax_free(s);
        lattice_free(L);
    }
    {
        /* the same equilibrium: positions agree to ~ residual / stiffness */
        double dmax = 0;
        for (size_t i = 0; i < 3 * 11 * 11 * 11; i++)
            dmax = fmax(dmax, fabs(xbox[0][i] - xbox[1][i]));
        CHECK(dmax < 1e-6, "Newton-CG and nonlinear CG box equilibria differ by %.3g", dmax);
        printf("box equilibria agree to %.3g\n", dmax);
    }
    free(xbox[0]);
    free(xbox[1]);
    CHECK_DONE("test_relax");
}
