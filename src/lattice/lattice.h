/* lattice.h — the paper's cubic spring network (Sec. II.A, II.C): geometry,
 * spring indexing by direction and node, natural lengths from theta_L
 * (eqs. eqna0-eqna2), and the energy/force kernel (eqnEne, eq. 3).
 * Lattice units: a0 = 1, forces in units of k1*a0 (Table I: k1 a0 = 1, k2 a0 = 0.5).
 * Node (X,Y,Z), 0<=X<=N_x ..., Z = 0 is the top (drying) surface, z grows downward.
 *
 * Springs: LAT_NDIR = 9 directions d, each a lattice offset (dX,dY,dZ):
 *   d = 0..2   n.n.   (1,0,0) (0,1,0) (0,0,1)                  stiffness k1, rest a0
 *   d = 3..8   n.n.n. (1,1,0) (1,-1,0) (1,0,1) (1,0,-1) (0,1,1) (0,1,-1)  k2, rest sqrt2 a0
 * Spring id sid = d * n_nodes + node(X,Y,Z) for the spring from (X,Y,Z) to
 * (X+dX,Y+dY,Z+dZ); a slot is valid only if the far end is inside the lattice. */
#ifndef DF_LATTICE_H
#define DF_LATTICE_H

#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "core/params.h"

#define LAT_NDIR 9

/* Boxes of more nodes than this run their loops in parallel; below it an OpenMP
 * region's barriers cost more than the work (windows of a few hundred nodes). 1000
 * since 2026-12-20 (was 20000): with OpenMP's default wait policy (threads spin a
 * while before they sleep) the windows' gradients and cache updates on 2 threads made
 * the 50^3 onset stretch 7.90 -> 7.17 s; with OMP_WAIT_POLICY=passive 8.33 -> 8.46 s
 * (bench/RESULTS.md). */
#define LAT_PAR_NODES 1000

/* Nodes of the box [lo,hi] (inclusive; the caller's box is non-empty). */
static inline size_t lat_box_nodes(const int lo[3], const int hi[3])
{
    return (size_t)(hi[0] - lo[0] + 1) * (size_t)(hi[1] - lo[1] + 1) * (size_t)(hi[2] - lo[2] + 1);
}

typedef struct lattice lattice;

extern const int LAT_DIR[LAT_NDIR][3];

/* Memory a coupled run of p needs (~1800 bytes per node, measured), and the
 * physical memory of this machine (0 if unknown; env DRYFRAC_MEM_BYTES overrides it,
 * for tests). A run may use at most LAT_MEM_FRACTION of it; runs at once, their sum. */
#define LAT_MEM_FRACTION 0.9
double lattice_run_bytes(const df_params *p);
double lattice_machine_bytes(void);

int lattice_create(const df_params *p, lattice **out, df_error *e);
/* Nodes of the lattice p describes: (N_x+1)(N_y+1)(N_z+1), periodic N_x N_y (N_z+1). */
size_t lattice_params_nodes(const df_params *p);
void lattice_free(lattice *lat);

/* Node counts per axis (N+1; periodic x, y: N) and total. */
void lattice_dims(const lattice *lat, int *sx, int *sy, int *sz);
size_t lattice_n_nodes(const lattice *lat);
/* lattice.boundary_xy = periodic: x and y wrap (stencil.h, docs/periodic.md). */
int lattice_periodic(const lattice *lat);
/* The unknowns: 3n positions, then on periodic lattices the periods L_x, L_y
 * (lattice units), so 3n + 2. "3n" in this code means the positions only;
 * lattice_positions, gradients and Hessian products hold n_dof doubles. */
size_t lattice_n_dof(const lattice *lat);
/* The current periods L_x, L_y (0, 0 on free lattices). */
void lattice_periods(const lattice *lat, double per[2]);
size_t lattice_node(const lattice *lat, int X, int Y, int Z);

/* Spring slots: 9 * n_nodes. */
size_t lattice_n_slots(const lattice *lat);
size_t lattice_spring_id(const lattice *lat, int X, int Y, int Z, int d);
int lattice_slot_valid(const lattice *lat, size_t sid);            /* far end inside */
void lattice_spring_ends(const lattice *lat, size_t sid, int *X, int *Y, int *Z, int *d);
/* Far-end node of a valid slot; w (may be NULL): the periods crossed in x, y
 * (the spring vector is r_far - r_start + w_x L_x e_x + w_y L_y e_y). */
size_t lattice_spring_far(const lattice *lat, size_t sid, int w[2]);
size_t lattice_n_springs(const lattice *lat);                      /* valid slots */

int lattice_is_broken(const lattice *lat, size_t sid);
void lattice_break(lattice *lat, size_t sid);                      /* irreversible */
size_t lattice_n_broken(const lattice *lat);

/* Natural lengths from theta_L per layer Z = 0..N_z (eq. eqna0: the mean of the
 * two end nodes' theta_L). */
void lattice_set_theta(lattice *lat, const double *theta_layer, double theta_S, double kappa);

/* Signed spring force k(|r| - a): > 0 tension (stretched), < 0 compression.
 * 0 for a broken spring. */
double lattice_spring_force(const lattice *lat, size_t sid);

/* Total elastic energy sum 1/2 k (a - |r|)^2 (eqnEne, each spring once). */
double lattice_energy(const lattice *lat);
/* Energy per layer Z (N_z+1 values): half of each spring's energy to each end. */
void lattice_layer_energy(const lattice *lat, double *E_layer);
/* Energy per node (n_nodes values), same split. */
void lattice_node_energy(const lattice *lat, double *E_node);

/* Positions, interleaved xyz (3*n_nodes doubles), lattice units; on periodic
 * lattices followed by the periods L_x, L_y (lattice_n_dof doubles in all). */
double *lattice_positions(lattice *lat);
const double *lattice_positions_const(const lattice *lat);
/* Reset to the undeformed lattice r = (X,Y,Z) (periods N_x, N_y). */
void lattice_reset_positions(lattice *lat);

/* Energy and gradient g = dE/dr (force = -g) at positions x (n_dof: on periodic
 * lattices g[3n], g[3n+1] = dE/dL_x, dE/dL_y at fixed positions).
 * Deterministic for any thread count. Returns energy. */
double lattice_energy_grad(const lattice *lat, const double *x, double *g);

/* max over nodes of |F_alpha| at the current positions; on periodic lattices also
 * lattice_period_residual. */
double lattice_max_residual(const lattice *lat);
/* Periodic: the period part of a gradient g (n_dof) as a force per node,
 * max(|dE/dL_x| / (n_y n_z), |dE/dL_y| / (n_x n_z)) = |mean lateral stress| a0^2
 * (dE/dL_x is minus the x force across the seam plane); 0 on free lattices. */
double lattice_period_residual(const lattice *lat, const double *g);
/* The same at the current positions, from the springs across the seams only (cost ~
 * the seams' springs). */
double lattice_period_residual_now(const lattice *lat);
/* dE/dL_x, dE/dL_y at the current positions (from the seam springs; 0 on free lattices). */
void lattice_period_gradient_now(const lattice *lat, double pg[2]);

/* Broken-flag array access for checkpoints: one byte per slot (1 = broken). */
const uint8_t *lattice_broken_flags(const lattice *lat);
int lattice_set_broken_flags(lattice *lat, const uint8_t *flags, size_t n);

/* ---- additions (beyond the original contract) ---------------------------- */

/* Incremented by every break / set_broken_flags (cheap cache key). */
uint64_t lattice_broken_version(const lattice *lat);
/* theta_L per layer as last set (N_z+1 values). */
const double *lattice_theta(const lattice *lat);
/* Natural length a of slot sid (eq. eqna0) and current length |r|. */
double lattice_rest_length(const lattice *lat, size_t sid);
double lattice_spring_length(const lattice *lat, size_t sid);

/* Periodic lattices: the box functions below compute the whole lattice (every box
 * entry right; the energy then differs from the box's by a constant of the box nodes).
 * Energy and gradient restricted to a box of nodes [lo,hi] (inclusive, clipped):
 * returns the energy of every spring with an end in the box (plus a few corner
 * springs within one node of it), and g = dE/dr on the box nodes. g is a full
 * 3*n_nodes array; entries on the box grown by one node are overwritten (only
 * the box entries are meaningful). Cost ~ box volume. */
double lattice_energy_grad_box(const lattice *lat, const double *x, double *g, const int lo[3], const int hi[3]);
/* Spring Hessian times v at positions x: per spring k[(1 - a/l)(I - n n^T) + n n^T]
 * (y, v: 3*n_nodes). Exact second derivative of eqnEne by default; with
 * lattice_set_exact_hessian(lat, 0) the Gauss-Newton form (1 - a/l) -> max(0, 1 - a/l)
 * (positive semi-definite). */
void lattice_hess_vec(const lattice *lat, const double *x, const double *v, double *y);
void lattice_set_exact_hessian(lattice *lat, int exact);
/* The same operator frozen at positions x as one symmetric block per slot,
 * B = c1 I + w w^T with c1 = k(1 - a/l) (clamped as above) and w = sqrt(k a/l^3) r
 * (LAT_HB = 4 floats per slot, stored by component: G[(LAT_HB d + c) n + i] for
 * slot (d, i); lattice_hess_block_floats(lat) in all), and its product on
 * single-precision vectors stored by component (u[c*n + i]): y = r - H u, or
 * y = H u for r = NULL (broken springs masked). For the many products of one
 * Newton step's inner CG: a Krylov operator, not a gradient, so single precision
 * is enough, and no square root or division per product. */
#define LAT_HB 4
size_t lattice_hess_block_floats(const lattice *lat);
void lattice_hess_blocks(const lattice *lat, const double *x, float *G);
/* The same for the springs with at least one end in box [lo,hi] only, in the lattice
 * layout: the reference for lat_kernel_blocks (tests); the window solves build theirs in
 * the box-local layout (lattice_hess_blocks_boxlocal, lattice_impl.h). */
void lattice_hess_blocks_box(const lattice *lat, const double *x, float *G, const int lo[3], const int hi[3]);
void lattice_block_residual(const lattice *lat, const float *G, const float *r, const float *u, float *y);
/* On periodic lattices lattice_block_residual is the positions' block, the periods held
 * fixed (u, y, r: 3n floats; the multigrid's fine level); lattice_block_residual_dof
 * takes the periods as unknowns too: u, r, y hold n_dof floats, the 3n by component,
 * then the periods' entries (the Newton step's inner CG). The same on free lattices. */
void lattice_block_residual_dof(const lattice *lat, const float *G, const float *r, const float *u, float *y);
/* a (node by node, double) -> f = scale a (single precision, by component), and back */
void lattice_vec_to_comp(const lattice *lat, const double *a, double scale, float *f);
void lattice_vec_from_comp(const lattice *lat, const float *f, double *a);
/* max |F_alpha| over the nodes of a box (allocates a scratch gradient). */
double lattice_max_residual_box(const lattice *lat, const int lo[3], const int hi[3]);
/* Signed force of every slot (9*n_nodes values; 0 for invalid or broken). */
void lattice_spring_forces(const lattice *lat, double *F);
/* The same for the slots whose start node lies in box [lo,hi] (clipped); the
 * other entries of F are not touched. OpenMP for large boxes only. */
void lattice_spring_forces_box(const lattice *lat, const int lo[3], const int hi[3], double *F);
/* 1 if a window [lo, hi] can be solved as a box: always on free lattices (boxes are
 * clipped); on periodic ones the window, in unwrapped x, y coordinates (it may pass the
 * seam), must be at most N - 2 nodes wide in x and y, so that the fixed ghost nodes
 * around it are no images of its own nodes (lattice_window.c). */
int lattice_window_fits(const lattice *lat, const int lo[3], const int hi[3]);
/* Most loaded spring starting at a node of the box: tension k(|r|-a) if
 * magnitude = 0, else |force|. Ties: lowest sid. Returns sid (SIZE_MAX if none),
 * its (signed or absolute) force in *fmax. */
size_t lattice_max_force_box(const lattice *lat, const int lo[3], const int hi[3], int magnitude, double *fmax);

#endif
