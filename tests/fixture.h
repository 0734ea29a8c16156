/* fixture.h — shared test fixture: a lattice from given parameters, or a Table I
 * lattice of nx x ny x nz cells (exits with the error message if it cannot be created). */
#ifndef DF_TEST_FIXTURE_H
#define DF_TEST_FIXTURE_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/params.h"
#include "lattice/lattice.h"

static inline lattice *fixture_lattice_p(const df_params *p)
{
    df_error e;
    lattice *L = NULL;
    if (lattice_create(p, &L, &e) != DF_OK) {
        fprintf(stderr, "lattice_create: %s\n", e.msg);
        exit(1);
    }
    return L;
}

static inline lattice *fixture_lattice(int nx, int ny, int nz)
{
    df_params p;
    params_default(&p);
    p.lattice.N_x = nx;
    p.lattice.N_y = ny;
    p.lattice.N_z = nz;
    return fixture_lattice_p(&p);
}

/* theta_L(Z) = 0.05 + 0.45 / (1 + exp(-(Z - centre) / 1.5)): the issue-3 benchmark's
 * drying front (theta_S = 0.5, kappa = 0.2) */
static inline void fixture_sigmoid_theta(lattice *L, double centre)
{
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    double th[1024];
    for (int Z = 0; Z < sz; Z++)
        th[Z] = 0.05 + 0.45 / (1 + exp(-(Z - centre) / 1.5));
    lattice_set_theta(L, th, 0.5, 0.2);
}

/* every node at R + eps R (a homogeneous displacement gradient eps, lattice units) */
static inline void fixture_strain(lattice *L, const double eps[3][3])
{
    int sx, sy, sz;
    lattice_dims(L, &sx, &sy, &sz);
    double *x = lattice_positions(L);
    for (int Z = 0; Z < sz; Z++)
        for (int Y = 0; Y < sy; Y++)
            for (int X = 0; X < sx; X++) {
                double R[3] = {X, Y, Z};
                double *r = x + 3 * lattice_node(L, X, Y, Z);
                for (int i = 0; i < 3; i++)
                    r[i] = R[i] + eps[i][0] * R[0] + eps[i][1] * R[1] + eps[i][2] * R[2];
            }
}

#endif
