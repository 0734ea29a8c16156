/* test_params.c — defaults equal Table I; overrides and validation. */
#include <string.h>

#include "check.h"
#include "core/params.h"

int main(void)
{
    df_params p;
    df_error e;
    params_default(&p);
    CHECK(p.lattice.N_x == 50 && p.lattice.N_z == 50, "N");
    CHECK_CLOSE(p.water.rho_V0, 1.7e-2, 0, 0);
    CHECK_CLOSE(p.water.E_p, 0.01, 0, 0);
    CHECK_CLOSE(p.elastic.F_c, 0.003, 0, 0);
    CHECK(params_validate(&p, &e) == DF_OK, "defaults valid: %s", e.msg);
    CHECK(params_set(&p, "water.d_g=0.1", &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(p.water.d_g, 0.1, 0, 0);
    CHECK(params_set(&p, "water.nope=1", &e) == DF_EINPUT, "unknown key");
    CHECK(strstr(e.msg, "nope") != NULL, "message names key: %s", e.msg);
    CHECK(params_set(&p, "lattice.N_x=2.5", &e) == DF_EINPUT, "non-integer N");
    CHECK(params_set(&p, "water.T=nan", &e) == DF_EINPUT, "nan");
    CHECK(params_set(&p, "water.T=1 2", &e) == DF_EINPUT, "two numbers");
    CHECK(params_set(&p, "elastic.relax=exact", &e) == DF_OK && p.elastic.relax == RELAX_EXACT, "enum");
    CHECK(params_set(&p, "run.vtk_times=1,2.5,100", &e) == DF_OK && p.run.n_vtk_times == 3, "list");
    /* lateral sizes: a0 = L_z / N_z; L_x, L_y follow N a0 until given, a given one must match */
    df_params q;
    params_default(&q);
    CHECK(params_set(&q, "lattice.N_x=40", &e) == DF_OK && params_set(&q, "lattice.N_z=20", &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(q.lattice.L_x, 5.0, 1e-15, 0); /* 40 x 2.5/20 */
    CHECK_CLOSE(q.lattice.L_y, 6.25, 1e-15, 0); /* 50 x 0.125 */
    CHECK(params_validate(&q, &e) == DF_OK, "followed sizes valid: %s", e.msg);
    CHECK(params_set(&q, "lattice.L_x=2.5", &e) == DF_OK, "%s", e.msg);
    CHECK(params_validate(&q, &e) == DF_EINPUT && strstr(e.msg, "lattice.L_x = 2.5") && strstr(e.msg, "= 5 cm"),
          "mismatched L_x refused: %s", e.msg);
    CHECK(params_set(&q, "lattice.L_x=5", &e) == DF_OK && params_validate(&q, &e) == DF_OK, "matching L_x: %s", e.msg);
    /* a given L_x stays: changing N_x afterwards makes it a mismatch, not a silent rescale */
    CHECK(params_set(&q, "lattice.N_x=20", &e) == DF_OK && params_validate(&q, &e) == DF_EINPUT && strstr(e.msg, "L_x"),
          "N_x changed under a given L_x refused: %s", e.msg);
    CHECK(params_set(&q, "lattice.L_z=5", &e) == DF_OK, "%s", e.msg);
    CHECK_CLOSE(q.lattice.L_y, 12.5, 1e-15, 0); /* 50 x 5/20: still following */
    p.water.h_a = 1.0;
    CHECK(params_validate(&p, &e) == DF_EINPUT && strstr(e.msg, "h_a"), "h_a=1 rejected: %s", e.msg);
    CHECK_DONE("test_params");
}
