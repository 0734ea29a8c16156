/* test_polygons.c — cross-section cells on synthetic crack patterns with known
 * answers: two adjacent 5x5 boxes cut out of a 20x20 plane, plus one isolated
 * node (debris), and breaks in other planes that must be ignored. */
#include <stdlib.h>

#include "analysis/polygons.h"
#include "check.h"

static int region(int X, int Y)
{
    if (Y >= 5 && Y <= 9 && X >= 5 && X <= 9)
        return 1;
    if (Y >= 5 && Y <= 9 && X >= 10 && X <= 14)
        return 2;
    if (X == 16 && Y == 16)
        return 3; /* a single floppy node */
    return 0;
}

int main(void)
{
    const int n = 20;
    static const int D[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
    poly_break *br = malloc(sizeof *br * 4 * 21 * 21 + sizeof *br);
    size_t nb = 0;
    for (int Y = 0; Y <= n; Y++)
        for (int X = 0; X <= n; X++)
            for (int d = 0; d < 4; d++) {
                int X2 = X + D[d][0], Y2 = Y + D[d][1];
                if (X2 > n || Y2 < 0 || Y2 > n)
                    continue;
                if (region(X, Y) != region(X2, Y2))
                    br[nb++] = (poly_break){X, Y, 3, D[d][0], D[d][1], 3};
            }
    br[nb++] = (poly_break){0, 0, 8, 1, 0, 8}; /* another plane: ignored for Z = 3 */
    poly_plane_stats st;
    df_error e;
    CHECK(polygons_plane(n, n, 3, 1, br, nb, 4, &st, &e) == DF_OK, "%s", e.msg);
    CHECK(st.n_cells == 4, "cells %d (outer, two boxes, debris)", st.n_cells);
    CHECK(st.n_interior == 2, "interior %d", st.n_interior);
    CHECK_CLOSE(st.mean_area, 25.0, 0, 0);
    CHECK_CLOSE(st.sem_area, 0.0, 0, 0);
    CHECK_CLOSE(st.mean_sides, 2.0, 0, 0); /* each box: the outer cell and the other box */
    CHECK(st.sides_hist[2] == 2, "hist");
    CHECK(st.broken_in_plane == (long)nb - 1, "broken in plane %ld vs %zu", st.broken_in_plane, nb - 1);
    /* without the debris filter the isolated node becomes an interior cell with one side */
    CHECK(polygons_plane(n, n, 3, 1, br, nb, 1, &st, &e) == DF_OK, "%s", e.msg);
    CHECK(st.n_interior == 3, "interior with debris %d", st.n_interior);
    CHECK_CLOSE(st.mean_area, (25.0 + 25.0 + 1.0) / 3.0, 1e-15, 0);
    /* plane 8: one broken spring does not split anything */
    CHECK(polygons_plane(n, n, 8, 1, br, nb, 4, &st, &e) == DF_OK, "%s", e.msg);
    CHECK(st.n_cells == 1 && st.n_interior == 0, "plane 8: %d cells", st.n_cells);
    /* plane 2 sees the plane-3 cut through the half-thickness window, plane 1 does not */
    CHECK(polygons_plane(n, n, 2, 1, br, nb, 4, &st, &e) == DF_OK, "%s", e.msg);
    CHECK(st.n_interior == 2 && st.broken_in_plane == 0, "plane 2: %d interior", st.n_interior);
    CHECK(polygons_plane(n, n, 1, 1, br, nb, 4, &st, &e) == DF_OK, "%s", e.msg);
    CHECK(st.n_cells == 1, "plane 1: %d cells", st.n_cells);
    /* a vertical-diagonal break (1,0,1) projects on the x spring: with the x spring and both
     * diagonals of one column cut out of a 2x1 plane, the plane splits in two */
    poly_break col[] = {{0, 0, 4, 1, 0, 5}, {0, 0, 4, 1, 1, 4}, {0, 1, 4, 1, -1, 4}, {0, 1, 4, 1, 0, 4}};
    CHECK(polygons_plane(2, 1, 4, 0, col, 4, 1, &st, &e) == DF_OK, "%s", e.msg);
    CHECK(st.n_cells == 2, "projected cut: %d cells", st.n_cells);
    CHECK(polygons_plane(2, 1, 4, 0, col + 1, 3, 1, &st, &e) == DF_OK, "%s", e.msg);
    CHECK(st.n_cells == 1, "without the projected spring: %d cells", st.n_cells);
    /* out-of-range break is an input error */
    poly_break bad = {30, 0, 3, 1, 0, 3};
    CHECK(polygons_plane(n, n, 3, 1, &bad, 1, 4, &st, &e) == DF_EINPUT, "out of range");
    free(br);
    CHECK_DONE("test_polygons");
}
