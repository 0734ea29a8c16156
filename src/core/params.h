/* params.h — the one parameter struct of the model. Defaults are Table I of the
 * paper; keys follow the paper's symbols, in the units of Table I (config units).
 * Conversion to SI happens in the physics modules, never here. */
#ifndef DF_PARAMS_H
#define DF_PARAMS_H

#include <stdint.h>
#include <stdio.h>

#include "error.h"

#define DF_VERSION "0.1.0"
#define PARAMS_MAX_TIMES 64

/* fast: decisions on forces with a stated error bound (tol_decision); certified: the
 * decisions of an exact solve up to round-off ties (gap rule); exact: a global solve
 * after every break. The values are stored in checkpoints: never renumber. */
typedef enum { RELAX_FAST = 0, RELAX_EXACT = 1, RELAX_CERTIFIED = 2 } relax_mode;
typedef enum { PROGRESS_AUTO = 0, PROGRESS_OFF = 1 } progress_mode;
typedef enum { SOLVER_NEWTON = 0, SOLVER_CG = 1 } solver_kind;
typedef enum { STOP_FORCE = 0, STOP_ENERGY = 1 } stop_rule;
typedef enum { PRECOND_AUTO = 0, PRECOND_CURRENT = 1, PRECOND_REFERENCE = 2 } precond_mode;
typedef enum { BREAK_TENSION = 0, BREAK_MAGNITUDE = 1 } break_mode;

typedef enum { BOUNDARY_FREE = 0, BOUNDARY_PERIODIC = 1 } boundary_kind;

typedef struct lattice_params {
    int N_x, N_y, N_z;        /* lattice cells per axis (nodes = N+1; periodic x, y: N nodes, period N a0) */
    double L_x, L_y, L_z;     /* system size [cm] */
    boundary_kind boundary_xy; /* free (the paper's block) | periodic in x and y (docs/periodic.md) */
    /* L_x, L_y given explicitly (bit 0: x, bit 1: y). Not a key: while a length is not
     * given it follows N a0 with a0 = L_z / N_z (the lattice is cubic), and
     * params_validate refuses a given one that does not match N a0. */
    unsigned L_given;
} lattice_params;

typedef struct water_params {
    double rho_L;     /* liquid water density [kg m^-3] */
    double rho_V0;    /* saturation vapour density [kg m^-3] */
    double theta_S;   /* saturated volumetric water content (porosity) [-] */
    double M_w;       /* molar mass of water [g mol^-1] */
    double R;         /* gas constant [J mol^-1 K^-1] */
    double T;         /* temperature [K] */
    double D_V;       /* vapour diffusion constant [m^2 s^-1] */
    double eps_V;     /* tortuosity factor [-] */
    double E_p;       /* potential evaporation rate [g cm^-2 h^-1] */
    double h_a;       /* atmospheric relative humidity [-] */
    double d_g;       /* geometric mean particle diameter [mm] */
    double sigma_g;   /* geometric standard deviation of d_g [-] */
    int refine;       /* water grid = refine x lattice grid in z */
    double rtol;      /* CVODE relative tolerance */
    double atol;      /* CVODE absolute tolerance on the conserved density [kg m^-3] */
    double profile_every_h; /* interval of water_profiles.tsv rows [h] */
} water_params;

typedef struct elastic_params {
    double k1;        /* n.n. spring constant, as k1*a0 (lattice units) */
    double k2;        /* n.n.n. spring constant, as k2*a0 */
    double kappa;     /* expansion coefficient of the natural length [-] */
    double F_c;       /* critical force for breaking (lattice units) */
    double tol_force; /* equilibrium: max_alpha |F_alpha| <= tol_force */
    relax_mode relax; /* fast (bounded force error) | certified (gap rule) | exact (global every break) */
    double tol_decision; /* fast: error bound of the forces a decision reads, in units of F_c */
    stop_rule stop;   /* force (default) | energy (paper: relative energy change) */
    solver_kind solver; /* newton (Newton-multigrid, default) | cg (the paper's Polak-Ribiere CG) */
    double tol_energy;/* relative energy change for stop = energy (paper: 1e-4) */
    int max_iter;     /* iteration cap of one equilibrium solve */
    precond_mode precond; /* run's multigrid: auto (switch to current past precond_switch_inner) | current | reference (K0) */
    double precond_switch_inner; /* auto: mean inner PCG iterations per cascade global solve that triggers the switch */
    int precond_rebuild_steps;  /* current Hessian: rebuild the multigrid at a step start this many steps after the last rebuild */
    int precond_rebuild_breaks; /* ... or once this many springs broke since it */
} elastic_params;

typedef struct fracture_params {
    double initial_broken; /* fraction of top-plane springs broken at t = 0 */
    break_mode mode;       /* tension (default) | magnitude */
} fracture_params;

typedef struct time_params {
    double dt_h;      /* coupling time step [h] */
    double t_end_h;   /* end of the run [h] */
} time_params;

typedef struct run_params {
    uint64_t seed;
    int threads;              /* OpenMP threads (0 = library default) */
    double checkpoint_every_h;/* simulated hours between checkpoints (0 = never) */
    double checkpoint_wall_s; /* at most this many wall seconds between checkpoints */
    double stats_every_h;     /* interval of depth_stats.tsv rows [h] */
    progress_mode progress;   /* auto: a live line on a terminal, a line per 10 h otherwise | off */
    int n_vtk_times;
    double vtk_times_h[PARAMS_MAX_TIMES]; /* VTK snapshot times [h] */
} run_params;

typedef struct df_params {
    lattice_params lattice;
    water_params water;
    elastic_params elastic;
    fracture_params fracture;
    time_params time;
    run_params run;
} df_params;

/* Fill p with the defaults (Table I plus documented numerical choices). */
void params_default(df_params *p);

/* Load an INI file over p. A key may appear once per file. */
int params_load_file(df_params *p, const char *path, df_error *e);

/* Load a run's own parameters (its params.ini, or the checkpoint's copy), written in
 * full by params_write: a key the writing build did not know takes the value that
 * reproduces what that build did (params.c, `absent`), not today's default; a run's
 * parameters without a key every writer knew are refused. */
int params_load_written(df_params *p, const char *path, df_error *e);

/* Apply one "section.key=value" override. */
int params_set(df_params *p, const char *assignment, df_error *e);

/* Check ranges and cross-constraints; message names key, value and what is allowed. */
int params_validate(const df_params *p, df_error *e);

/* Write all parameters as a loadable INI (with version header). */
int params_write(const df_params *p, FILE *f);

/* Print the documented key table (for --help). */
void params_print_help(FILE *f);

/* Compare two parameter sets key by key; returns 0 if identical, else fills e
 * with the first differing key. */
int params_compare(const df_params *a, const df_params *b, df_error *e);

#endif
