/* test_relax.c — equilibrium solver (eqnEne minimised, eq. 3 forces -> 0):
 * free shrinkage under uniform theta, fast method vs plain PR-CG, box solves (nonlinear
 * CG and the window Newton-CG: the same box equilibrium). Fragments, floppy nodes,
 * symmetries and thread invariance: test_relax_physics.c. */
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "fixture.h"
#include "lattice/lattice.h"
#include "solve/relax.h"
#include "solve/relax_impl.h" /* the window solver internals (lat_kernel_blocks_box) */


static relax_options opts(relax_method m, double tol)
{
    relax_options o = {m, STOP_FORCE, tol, 1e-4, 100000, 0, NULL};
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
     * stay fixed, the box residual converges, both reach the same box equilibrium */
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
            /* the window CG's product (box-local, by component, single precision) is
             * the interleaved double product on the box nodes, to float rounding */
            float *G = calloc(lattice_hess_block_floats(L), sizeof *G);
            double *v = calloc(n3, sizeof *v), *y = calloc(n3, sizeof *y);
            size_t len = lat_box_len(lo, hi);
            float *u = calloc(3 * len, sizeof *u), *yb = calloc(3 * len, sizeof *yb);
            float *Gb = malloc(lat_box_block_floats(lo, hi) * sizeof *Gb);
            float *tmp = malloc(lat_box_tmp_floats(lo, hi) * sizeof *tmp);
            CHECK(G && v && y && u && yb && Gb && tmp, "out of memory");
            if (G && v && y && u && yb && Gb && tmp) {
                /* two broken springs in the box: the products must both mask them */
                lattice_break(L, lattice_spring_id(L, (lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2, 0));
                lattice_break(L, lattice_spring_id(L, lo[0], lo[1], lo[2], 4));
                lattice_hess_blocks_box(L, x, G, lo, hi);
                lattice_hess_blocks_boxlocal(L, x, Gb, lo, hi);
                for (int Z = lo[2]; Z <= hi[2]; Z++)
                    for (int Y = lo[1]; Y <= hi[1]; Y++)
                        for (int X = lo[0]; X <= hi[0]; X++) {
                            size_t i = lattice_node(L, X, Y, Z);
                            size_t l = lat_box_index(lo, hi, X, Y, Z);
                            for (int c = 0; c < 3; c++) {
                                v[3 * i + c] = 0.25 * sin(1.0 + 0.7 * X + 1.3 * Y + 0.4 * Z + 2.1 * c);
                                v[3 * i + c] = (double)(float)v[3 * i + c];
                                u[c * len + l] = (float)v[3 * i + c];
                            }
                        }
                lat_kernel_blocks(L, G, v, y, lo, hi);
                lat_kernel_blocks_box(L, Gb, u, yb, tmp, lo, hi);
                double dmax = 0, ymax = 0;
                for (int Z = lo[2]; Z <= hi[2]; Z++)
                    for (int Y = lo[1]; Y <= hi[1]; Y++)
                        for (int X = lo[0]; X <= hi[0]; X++) {
                            size_t i = lattice_node(L, X, Y, Z);
                            size_t l = lat_box_index(lo, hi, X, Y, Z);
                            for (int c = 0; c < 3; c++) {
                                dmax = fmax(dmax, fabs(y[3 * i + c] - (double)yb[c * len + l]));
                                ymax = fmax(ymax, fabs(y[3 * i + c]));
                            }
                        }
                CHECK(ymax > 0.1 && dmax <= 1e-5 * ymax, "box product by component: max |diff| %.3g of max |y| %.3g", dmax,
                      ymax);
                printf("box product by component (float) against interleaved (double): %.3g of %.3g\n", dmax, ymax);
            }
            free(G);
            free(Gb);
            free(tmp);
            free(v);
            free(y);
            free(u);
            free(yb);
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
