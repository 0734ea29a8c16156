/* mg.h — geometric multigrid V-cycle for the reference stiffness K0 of the
 * spring lattice (eq. 3 linearised at the undeformed lattice, broken springs
 * removed): Galerkin coarse operators R K0 P with trilinear P, 27-point 3x3-block
 * stencils, block l1-Jacobi smoothing, dense Cholesky on the coarsest grid.
 * The hierarchy is a pure function of the broken set: after breaks only the
 * affected stencil rows are recomputed, by the same code as a full build.
 * Periodic lattices: the operator of the positions at fixed periods, stencils and
 * transfers wrapping across the seam (mg.c); the stored geometry of mg_rebuild_at
 * then holds the periods after the positions (lattice_n_dof values). */
#ifndef DF_MG_H
#define DF_MG_H

#include <stdint.h>

#include "core/error.h"
#include "lattice/lattice_impl.h"

typedef struct mg_hier mg_hier;

int mg_create(const struct lattice *L, mg_hier **out, df_error *e);
void mg_free(mg_hier *h);
/* Bring the hierarchy in line with the lattice's current broken set: the rows a
 * change touches are rebuilt; a change of more than ~n/64 springs rebuilds all
 * (in geometry mode: at the stored geometry, so the result is the same). */
int mg_update(mg_hier *h, const struct lattice *L, df_error *e);
/* Geometry mode: rebuild the whole hierarchy on the Gauss-Newton spring Hessian
 * at the positions x and rest lengths rest (copied: the stored geometry; fine level
 * stored per spring). mg_update then follows later breaks incrementally with the
 * blocks of this rebuild, until the next call. Once switched, the hierarchy stays in
 * geometry mode. Its level-1 sums are exact (fixed point), so the hierarchy is a
 * function of (stored geometry, broken set) alone, whatever the order of breaks and
 * updates since: a resume restores it from the geometry (mg_geometry) bit for bit. */
int mg_rebuild_at(mg_hier *h, const struct lattice *L, const double *x, const double *rest, df_error *e);
/* mg_rebuild_at the lattice's current positions and rest lengths. */
int mg_rebuild_current(mg_hier *h, const struct lattice *L, df_error *e);
/* The stored geometry (lattice_n_dof positions and periods, LAT_NDIR x sz rest
 * lengths); 0 and NULLs in reference mode. */
int mg_geometry(const mg_hier *h, const double **x, const double **rest);
int mg_is_current(const mg_hier *h);
/* Reference mode: build the first hierarchy of a lattice with few broken springs
 * from the intact lattice's translation-invariant rows (on = 1, the default; the
 * same numbers as the spring-by-spring build, faster) or spring by spring (0). */
void mg_set_template(mg_hier *h, int on);
/* z = M^-1 r (one V-cycle), full 3n vectors. */
void mg_apply(mg_hier *h, const struct lattice *L, const double *r, double *z);
/* The same V-cycle on single-precision vectors stored by component (r[c*n + i],
 * the layout of lattice_block_residual), without conversions; z must not alias r. */
void mg_apply_f(mg_hier *h, const struct lattice *L, const float *r, float *z);
/* Diagnostics. y = A_0 u, the fine-level operator (K0, or the frozen Hessian in
 * geometry mode) in single precision. */
void mg_fine_apply(mg_hier *h, const struct lattice *L, const double *u, double *y);
/* Diagnostics. Level l >= 1 (vectors node by node, 3 floats per node): y = A_l x,
 * or with galerkin = 1 y = P^T A_{l-1} P x by the transfer operators; -1 if l is
 * not a coarse level or memory runs out. */
int mg_level_apply(mg_hier *h, const struct lattice *L, int l, int galerkin, const float *x, float *y);
int mg_levels(const mg_hier *h);
size_t mg_bytes(const mg_hier *h);
long mg_rows_rebuilt(const mg_hier *h);

#endif
