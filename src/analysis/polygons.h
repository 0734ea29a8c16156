/* polygons.h — polygon statistics of the column cross-sections (the paper's
 * Sec. IV "future work": mean polygon area and number of sides vs depth).
 * A cell of plane Z is a connected component of the plane's nodes through
 * in-plane springs (directions (1,0,0), (0,1,0), (1,+-1,0)) that are not cut;
 * two cells are neighbours (share a side) when a cut n.n. spring joins them.
 * Cut: broken in a plane within +-half_thickness of Z, or the horizontal
 * projection of a broken vertical-diagonal spring (1,0,+-1), (0,1,+-1) there:
 * a crack surface is not exactly planar on the lattice, and without this its
 * trace in one plane has gaps that merge cells which are visibly separate.
 * Works from cracks.tsv alone, so it applies to any finished or running run. */
#ifndef DF_POLYGONS_H
#define DF_POLYGONS_H

#include <stddef.h>

#include "core/error.h"

/* One broken in-plane spring: from (X,Y) in plane Z along (dX,dY). */
typedef struct poly_break {
    int X, Y, Z, dX, dY; /* Z: upper (smaller) plane of the spring's two ends */
    int Z2;              /* lower plane of the two ends (= Z for in-plane springs) */
} poly_break;

typedef struct poly_plane_stats {
    int Z;
    int n_cells;          /* all components */
    int n_interior;       /* components not touching the lateral boundary */
    double mean_area;     /* interior cells, in node counts (x a0^2 for area) */
    double sem_area;
    double mean_sides;    /* interior cells: number of distinct neighbour cells */
    double sem_sides;
    long broken_in_plane; /* broken in-plane springs (crack length in the plane) */
    int sides_hist[16];   /* interior cells with k sides (k >= 15 in the last bin) */
} poly_plane_stats;

/* Statistics of plane Z of a lattice with nx x ny cells (nodes nx+1, ny+1), given
 * the broken springs (only those with matching Z are used). Interior cells
 * smaller than min_nodes nodes are ignored as debris. */
int polygons_plane(int nx, int ny, int Z, int half_thickness, const poly_break *br, size_t n_br, int min_nodes,
                   poly_plane_stats *out, df_error *e);

/* Read cracks.tsv (header `t_h step X Y Z dX dY dZ force_over_Fc`), keeping the
 * breaks with t_h <= t_max that have a horizontal component, projected on the
 * horizontal plane. *out is malloc'ed (caller frees). */
int polygons_read_cracks(const char *path, double t_max, poly_break **out, size_t *n, df_error *e);

#endif
