/* fixture.h — shared test fixture: a lattice from given parameters, or a Table I
 * lattice of nx x ny x nz cells (exits with the error message if it cannot be created). */
#ifndef DF_TEST_FIXTURE_H
#define DF_TEST_FIXTURE_H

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

#endif
