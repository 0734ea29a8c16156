/* params.c — defaults (Table I), INI parsing, overrides, validation and the
 * params.ini writer. One table describes every key: its section, type, range
 * and help text, so parsing, validation, --help and params.ini cannot drift. */
#include "params.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>
#include "core/build_id.h"

typedef enum { K_DBL, K_INT, K_U64, K_ENUM, K_LIST } key_type;

/* Range flags: a value must satisfy lo (<|<=) v (<|<=) hi. */
enum { R_LO_OPEN = 1, R_HI_OPEN = 2, R_NO_LO = 4, R_NO_HI = 8 };

typedef struct key_desc {
    const char *section, *key;
    key_type type;
    size_t offset;
    double lo, hi;
    int range;
    const char *enums; /* "a|b" for K_ENUM: value index = position */
    const char *help;
    /* A run's own parameters (params.ini, the checkpoint's copy: params_write writes every
     * key) lack a key only when the build that wrote them did not know it. `absent` is the
     * value that reproduces what such a build did; a resume must use it, not today's
     * default, or it would silently continue an old run under a new behaviour. NULL: every
     * checkpoint-writing build knew the key, and a run's parameters without it are refused
     * (so a key added without one makes older runs refuse to resume, never run on under
     * a new default; tests/t_resume_keys.sh). */
    const char *absent;
} key_desc;

#define OFF(f) offsetof(df_params, f)
#define POS (R_LO_OPEN | R_NO_HI)      /* > 0 */
#define NONNEG (R_NO_HI)               /* >= 0 */

/* The `absent` values, from the history of the keys added after the checkpoint format
 * (2026-12-14): before boundary_xy every lattice had free sides; before solver the solver
 * was Newton-Krylov; before precond the multigrid was the reference K0 one (so
 * precond_switch_inner, read only by auto, is not read); before precond_rebuild_* the
 * current-Hessian multigrid was rebuilt at every step start (steps 1; breaks then never
 * triggers first); tol_decision is read only by today's fast rule, and a checkpoint from
 * before it is refused in that mode unless --relax names one (relax_modes); progress
 * changes no output file. */
static const key_desc KEYS[] = {
    {"lattice", "N_x", K_INT, OFF(lattice.N_x), 2, 1000, 0, NULL, "lattice cells along x (nodes N_x+1), integer >= 2", NULL},
    {"lattice", "N_y", K_INT, OFF(lattice.N_y), 2, 1000, 0, NULL, "lattice cells along y, integer >= 2", NULL},
    {"lattice", "N_z", K_INT, OFF(lattice.N_z), 2, 1000, 0, NULL, "lattice cells along z (depth), integer >= 2", NULL},
    {"lattice", "boundary_xy", K_ENUM, OFF(lattice.boundary_xy), 0, 0, 0, "free|periodic", "lateral boundaries: free (the paper's block with free sides) | periodic (x and y wrap: N_x x N_y nodes per layer, the periods L_x = N_x a0, L_y = N_y a0 relaxed with the positions, zero mean lateral stress; N_x, N_y >= 3; docs/periodic.md)", "free"},
    {"lattice", "L_x", K_DBL, OFF(lattice.L_x), 0, 0, POS, NULL, "system size along x [cm]; must be N_x a0 (a0 = L_z/N_z, cubic lattice); when not given it follows N_x a0", NULL},
    {"lattice", "L_y", K_DBL, OFF(lattice.L_y), 0, 0, POS, NULL, "system size along y [cm]; must be N_y a0; when not given it follows N_y a0", NULL},
    {"lattice", "L_z", K_DBL, OFF(lattice.L_z), 0, 0, POS, NULL, "system depth [cm]; sets the lattice spacing a0 = L_z/N_z", NULL},
    {"water", "rho_L", K_DBL, OFF(water.rho_L), 0, 0, POS, NULL, "density of liquid water rho_L [kg m^-3]", NULL},
    {"water", "rho_V0", K_DBL, OFF(water.rho_V0), 0, 0, POS, NULL, "saturation vapour density rho_V0 [kg m^-3]", NULL},
    {"water", "theta_S", K_DBL, OFF(water.theta_S), 0, 1, R_LO_OPEN | R_HI_OPEN, NULL, "saturated water content theta_S (porosity), in (0,1)", NULL},
    {"water", "M_w", K_DBL, OFF(water.M_w), 0, 0, POS, NULL, "molar mass of water M_w [g mol^-1]", NULL},
    {"water", "R", K_DBL, OFF(water.R), 0, 0, POS, NULL, "gas constant R [J mol^-1 K^-1]", NULL},
    {"water", "T", K_DBL, OFF(water.T), 0, 0, POS, NULL, "temperature T [K]", NULL},
    {"water", "D_V", K_DBL, OFF(water.D_V), 0, 0, POS, NULL, "vapour diffusion constant D_V [m^2 s^-1]", NULL},
    {"water", "eps_V", K_DBL, OFF(water.eps_V), 0, 0, POS, NULL, "tortuosity factor eps_V", NULL},
    {"water", "E_p", K_DBL, OFF(water.E_p), 0, 0, POS, NULL, "potential evaporation rate E_p [g cm^-2 h^-1]", NULL},
    {"water", "h_a", K_DBL, OFF(water.h_a), 0, 1, R_HI_OPEN, NULL, "atmospheric humidity h_a, in [0,1)", NULL},
    {"water", "d_g", K_DBL, OFF(water.d_g), 0, 0, POS, NULL, "geometric mean particle diameter d_g [mm]", NULL},
    {"water", "sigma_g", K_DBL, OFF(water.sigma_g), 0, 0, NONNEG, NULL, "geometric standard deviation sigma_g, >= 0", NULL},
    {"water", "refine", K_INT, OFF(water.refine), 1, 64, 0, NULL, "water grid refinement: 1 = the lattice nodes, k = k-times finer", NULL},
    {"water", "rtol", K_DBL, OFF(water.rtol), 0, 1e-2, R_LO_OPEN, NULL, "relative tolerance of the adaptive time integration", NULL},
    {"water", "atol", K_DBL, OFF(water.atol), 0, 0, POS, NULL, "absolute tolerance on rho_L*theta_L+rho_V*theta_G [kg m^-3]", NULL},
    {"water", "profile_every_h", K_DBL, OFF(water.profile_every_h), 0, 0, POS, NULL, "interval of rows in water_profiles.tsv [h]", NULL},
    {"elastic", "k1", K_DBL, OFF(elastic.k1), 0, 0, POS, NULL, "n.n. spring constant k1*a0 (lattice units)", NULL},
    {"elastic", "k2", K_DBL, OFF(elastic.k2), 0, 0, NONNEG, NULL, "n.n.n. spring constant k2*a0 (lattice units)", NULL},
    {"elastic", "kappa", K_DBL, OFF(elastic.kappa), 0, 0, NONNEG, NULL, "expansion coefficient kappa; kappa*theta_S < 1", NULL},
    {"elastic", "F_c", K_DBL, OFF(elastic.F_c), 0, 0, POS, NULL, "critical force for breaking F_c (lattice units)", NULL},
    {"elastic", "tol_force", K_DBL, OFF(elastic.tol_force), 0, 0, POS, NULL, "equilibrium tolerance: max node force |F| (lattice units)", NULL},
    {"elastic", "relax", K_ENUM, OFF(elastic.relax), 0, 0, 0, "fast|exact|certified", "decision rule of the cascade: fast (every decision on forces within tol_decision*F_c of the exact equilibrium; local windows, docs/fracture.md) | exact (global solve to tol_force after every break: the reference) | certified (the decisions an exact solve makes, up to round-off ties: the gap rule)", NULL},
    {"elastic", "tol_decision", K_DBL, OFF(elastic.tol_decision), 0, 0.5, R_LO_OPEN, NULL, "relax = fast: bound on the force error of the springs a decision reads, in units of F_c, in (0,0.5]", "0.03"},
    {"elastic", "stop", K_ENUM, OFF(elastic.stop), 0, 0, 0, "force|energy", "stopping rule: force (max|F| <= tol_force) | energy (paper: relative energy change <= tol_energy)", NULL},
    {"elastic", "solver", K_ENUM, OFF(elastic.solver), 0, 0, 0, "newton|cg", "equilibrium solver: newton (Newton-Krylov with a multigrid preconditioner) | cg (Polak-Ribiere CG as in the paper; with stop = energy: the paper's own rule, for comparisons)", "newton"},
    {"elastic", "tol_energy", K_DBL, OFF(elastic.tol_energy), 0, 0, POS, NULL, "relative energy change for stop = energy (paper: 1e-4)", NULL},
    {"elastic", "precond", K_ENUM, OFF(elastic.precond), 0, 0, 0, "auto|current|reference", "multigrid preconditioner of a run's global solves: reference (undeformed-lattice stiffness K0) | current (Gauss-Newton Hessian at each step start, from the first cascade break on) | auto (reference until a step's cascade needs more than precond_switch_inner inner iterations per global solve, then current)", "reference"},
    {"elastic", "precond_switch_inner", K_DBL, OFF(elastic.precond_switch_inner), 0, 0, NONNEG, NULL, "precond = auto: mean inner PCG iterations per cascade global solve above which the run switches to the current-Hessian multigrid", "8"},
    {"elastic", "precond_rebuild_steps", K_INT, OFF(elastic.precond_rebuild_steps), 1, 1e9, 0, NULL, "current-Hessian multigrid: rebuilt at a step start once this many steps passed since the last rebuild (1 = every step) ...", "1"},
    {"elastic", "precond_rebuild_breaks", K_INT, OFF(elastic.precond_rebuild_breaks), 1, 1e9, 0, NULL, "... or once this many springs broke since it; between rebuilds breaks are removed from it exactly (docs/mechanics.md)", "200"},
    {"elastic", "max_iter", K_INT, OFF(elastic.max_iter), 1, 1e9, 0, NULL, "iteration cap of one equilibrium solve", NULL},
    {"fracture", "initial_broken", K_DBL, OFF(fracture.initial_broken), 0, 1, 0, NULL, "fraction of top-plane springs broken at t = 0, in [0,1]", NULL},
    {"fracture", "mode", K_ENUM, OFF(fracture.mode), 0, 0, 0, "tension|magnitude", "breaking rule: tension (k(|r|-a) > F_c) | magnitude (|k(|r|-a)| > F_c)", NULL},
    {"time", "dt_h", K_DBL, OFF(time.dt_h), 0, 0, POS, NULL, "coupling time step dt [h]", NULL},
    {"time", "t_end_h", K_DBL, OFF(time.t_end_h), 0, 0, NONNEG, NULL, "end time [h], >= 0", NULL},
    {"run", "seed", K_U64, OFF(run.seed), 0, 0, 0, NULL, "random seed (unsigned 64-bit integer)", NULL},
    {"run", "threads", K_INT, OFF(run.threads), 0, 1024, 0, NULL, "OpenMP threads (0 = OMP_NUM_THREADS or all cores)", NULL},
    {"run", "checkpoint_every_h", K_DBL, OFF(run.checkpoint_every_h), 0, 0, NONNEG, NULL, "simulated hours between checkpoints (0 = only at the end and on signals)", NULL},
    {"run", "checkpoint_wall_s", K_DBL, OFF(run.checkpoint_wall_s), 0, 0, POS, NULL, "at most this many wall-clock seconds between checkpoints (checked between steps and after each break of a cascade)", NULL},
    {"run", "stats_every_h", K_DBL, OFF(run.stats_every_h), 0, 0, POS, NULL, "interval of depth_stats.tsv rows [h]", NULL},
    {"run", "progress", K_ENUM, OFF(run.progress), 0, 0, 0, "auto|off", "progress on stderr: auto (a live line on a terminal; otherwise one line per simulated 10 h and a summary) | off", "auto"},
    {"run", "vtk_times", K_LIST, OFF(run.vtk_times_h), 0, 0, NONNEG, NULL, "comma-separated VTK snapshot times [h] (empty = none)", NULL},
};
#define NKEYS (sizeof KEYS / sizeof KEYS[0])

void params_default(df_params *p)
{
    memset(p, 0, sizeof *p);
    p->lattice = (lattice_params){50, 50, 50, 2.5, 2.5, 2.5, BOUNDARY_FREE, 0};
    p->water.rho_L = 1.0e3;
    p->water.rho_V0 = 1.7e-2;
    p->water.theta_S = 0.5;
    p->water.M_w = 18.0;
    p->water.R = 8.3;
    p->water.T = 293.0;
    p->water.D_V = 2.5e-5;
    p->water.eps_V = 0.66;
    p->water.E_p = 0.01;
    p->water.h_a = 0.5;
    p->water.d_g = 0.05;
    p->water.sigma_g = 1.0;
    p->water.refine = 1;
    p->water.rtol = 1e-8;
    p->water.atol = 1e-8;
    p->water.profile_every_h = 10.0;
    p->elastic.k1 = 1.0;
    p->elastic.k2 = 0.5;
    p->elastic.kappa = 0.2;
    p->elastic.F_c = 0.003;
    p->elastic.tol_force = 1e-6;
    p->elastic.relax = RELAX_FAST;
    p->elastic.tol_decision = 0.03;
    p->elastic.stop = STOP_FORCE;
    p->elastic.tol_energy = 1e-4;
    p->elastic.max_iter = 100000;
    p->elastic.precond = PRECOND_AUTO;
    /* 50^3, time per global solve of the current-Hessian multigrid against K0: 1.15x
     * at 5 K0 iterations (76.2 h), 0.89x at 11 (79.2 h), 0.6x at 22.5 (97.3 h); the
     * crossover is at ~8.5 (docs/fracture.md; 20^3 does better with 12) */
    p->elastic.precond_switch_inner = 8.0;
    p->elastic.precond_rebuild_steps = 20;
    p->elastic.precond_rebuild_breaks = 200;
    p->fracture.initial_broken = 0.01;
    p->fracture.mode = BREAK_TENSION;
    p->time.dt_h = 0.1;
    p->time.t_end_h = 200.0;
    p->run.seed = 1;
    p->run.threads = 0;
    p->run.checkpoint_every_h = 10.0;
    p->run.checkpoint_wall_s = 300.0;
    p->run.stats_every_h = 1.0;
    p->run.n_vtk_times = 3;
    p->run.vtk_times_h[0] = 100.0;
    p->run.vtk_times_h[1] = 120.0;
    p->run.vtk_times_h[2] = 200.0;
}

static const key_desc *find_key(const char *section, const char *key)
{
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(KEYS[i].section, section) && !strcmp(KEYS[i].key, key))
            return &KEYS[i];
    return NULL;
}

static int section_known(const char *section)
{
    for (size_t i = 0; i < NKEYS; i++)
        if (!strcmp(KEYS[i].section, section))
            return 1;
    return 0;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    char *end = s + strlen(s);
    while (end > s && isspace((unsigned char)end[-1]))
        *--end = '\0';
    return s;
}

/* One finite number, nothing else on the line. */
static int parse_double(const char *s, double *out)
{
    char *end;
    if (!*s)
        return -1;
    errno = 0;
    double v = strtod(s, &end);
    if (errno == ERANGE || end == s || *end != '\0' || !isfinite(v))
        return -1;
    *out = v;
    return 0;
}

static int parse_value(const key_desc *k, const char *val, df_params *p, df_error *e)
{
    char *base = (char *)p + k->offset;
    const char *where_s = k->section, *where_k = k->key;
    switch (k->type) {
    case K_DBL: {
        double v;
        if (parse_double(val, &v))
            return df_error_set(e, DF_EINPUT, "%s.%s = '%s': not one finite number (%s)", where_s, where_k, val, k->help);
        *(double *)base = v;
        return DF_OK;
    }
    case K_INT: {
        char *end;
        errno = 0;
        long v = strtol(val, &end, 10);
        if (!*val || *end != '\0' || errno == ERANGE || v < (long)k->lo || v > (long)k->hi)
            return df_error_set(e, DF_EINPUT, "%s.%s = '%s': must be an integer in [%.0f, %.0f] (%s)", where_s, where_k, val,
                                k->lo, k->hi, k->help);
        *(int *)base = (int)v;
        return DF_OK;
    }
    case K_U64: {
        char *end;
        errno = 0;
        if (!*val || val[0] == '-')
            return df_error_set(e, DF_EINPUT, "%s.%s = '%s': must be an unsigned 64-bit integer", where_s, where_k, val);
        unsigned long long v = strtoull(val, &end, 10);
        if (*end != '\0' || errno == ERANGE)
            return df_error_set(e, DF_EINPUT, "%s.%s = '%s': must be an unsigned 64-bit integer", where_s, where_k, val);
        *(uint64_t *)base = (uint64_t)v;
        return DF_OK;
    }
    case K_ENUM: {
        const char *opt = k->enums;
        int idx = 0;
        size_t n = strlen(val);
        while (*opt) {
            const char *bar = strchr(opt, '|');
            size_t len = bar ? (size_t)(bar - opt) : strlen(opt);
            if (len == n && !strncmp(opt, val, n)) {
                *(int *)base = idx;
                return DF_OK;
            }
            idx++;
            opt += len + (bar ? 1 : 0);
        }
        return df_error_set(e, DF_EINPUT, "%s.%s = '%s': allowed values are %s", where_s, where_k, val, k->enums);
    }
    case K_LIST: {
        double *arr = (double *)base;
        int *count = &p->run.n_vtk_times; /* the only list key */
        int n = 0;
        char buf[1024];
        if (strlen(val) >= sizeof buf)
            return df_error_set(e, DF_EINPUT, "%s.%s: list too long", where_s, where_k);
        strcpy(buf, val);
        char *save = NULL;
        for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
            double v;
            char *t = trim(tok);
            if (n >= PARAMS_MAX_TIMES || parse_double(t, &v) || v < 0)
                return df_error_set(e, DF_EINPUT,
                                    "%s.%s = '%s': must be a comma-separated list of at most %d times >= 0 [h]", where_s,
                                    where_k, val, PARAMS_MAX_TIMES);
            arr[n++] = v;
        }
        *count = n;
        return DF_OK;
    }
    }
    return df_error_set(e, DF_EINPUT, "internal: unknown key type");
}

/* The lattice is cubic with spacing a0 = L_z / N_z (the water field's grid): a lateral
 * size not given explicitly follows N a0 whenever N_x, N_y, N_z or L_z change, so that
 * `-s lattice.N_x=40` alone describes a 40-cell-wide sample of that spacing. */
static void lateral_follow(lattice_params *l, const char *key)
{
    if (strcmp(key, "L_x") == 0)
        l->L_given |= 1u;
    if (strcmp(key, "L_y") == 0)
        l->L_given |= 2u;
    if (l->N_z <= 0 || !(l->L_z > 0))
        return; /* validation reports it */
    double a0 = l->L_z / l->N_z;
    if (!(l->L_given & 1u))
        l->L_x = l->N_x * a0;
    if (!(l->L_given & 2u))
        l->L_y = l->N_y * a0;
}

/* A given lateral size must be N a0: the springs work in lattice units, so L_x only
 * scales the outputs (cell areas, maps), and a mismatch would make them silently wrong. */
static int check_lateral(const lattice_params *l, df_error *e)
{
    const double a0 = l->L_z / l->N_z;
    const char *ax[2] = {"x", "y"};
    const double L[2] = {l->L_x, l->L_y};
    const int N[2] = {l->N_x, l->N_y};
    for (int i = 0; i < 2; i++) {
        double want = N[i] * a0;
        if (fabs(L[i] - want) > 1e-9 * want)
            return df_error_set(e, DF_EINPUT,
                                "lattice.L_%s = %g cm does not match N_%s a0 = %d x %g = %g cm (the lattice is cubic, "
                                "a0 = L_z / N_z); give lattice.L_%s = %g or leave L_%s out, it then follows N_%s",
                                ax[i], L[i], ax[i], N[i], a0, want, ax[i], want, ax[i], ax[i]);
    }
    return DF_OK;
}

static int assign(df_params *p, const char *section, const char *key, const char *val, df_error *e)
{
    if (!section_known(section))
        return df_error_set(e, DF_EINPUT, "unknown section [%s] (key '%s'); sections are lattice, water, elastic, fracture, time, run",
                            section, key);
    const key_desc *k = find_key(section, key);
    if (!k)
        return df_error_set(e, DF_EINPUT, "unknown key '%s' in section [%s] (see dryfrac --help)", key, section);
    int rc = parse_value(k, val, p, e);
    if (rc == DF_OK && strcmp(section, "lattice") == 0)
        lateral_follow(&p->lattice, key);
    return rc;
}

int params_set(df_params *p, const char *assignment, df_error *e)
{
    char buf[1200];
    if (strlen(assignment) >= sizeof buf)
        return df_error_set(e, DF_EINPUT, "override too long: '%.40s...'", assignment);
    strcpy(buf, assignment);
    char *eq = strchr(buf, '=');
    char *dot = strchr(buf, '.');
    if (!eq || !dot || dot > eq)
        return df_error_set(e, DF_EINPUT, "override '%s': expected section.key=value", assignment);
    *eq = '\0';
    *dot = '\0';
    return assign(p, trim(buf), trim(dot + 1), trim(eq + 1), e);
}

/* Load path over p; seen[i] = 1 for each key the file gives. */
static int load_file(df_params *p, const char *path, unsigned char seen[NKEYS], df_error *e)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return df_error_set(e, DF_EINPUT, "config file '%s': cannot open (%s)", path, strerror(errno));
    char line[1200], section[64] = "";
    memset(seen, 0, NKEYS);
    int lineno = 0, rc = DF_OK;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        if (!strchr(line, '\n') && !feof(f)) {
            rc = df_error_set(e, DF_EINPUT, "%s:%d: line too long", path, lineno);
            break;
        }
        char *s = trim(line);
        if (!*s || *s == '#' || *s == ';')
            continue;
        if (*s == '[') {
            char *close = strchr(s, ']');
            if (!close || close[1] != '\0' || close - s - 1 >= (long)sizeof section || close == s + 1) {
                rc = df_error_set(e, DF_EINPUT, "%s:%d: malformed section header '%s'", path, lineno, s);
                break;
            }
            *close = '\0';
            strcpy(section, trim(s + 1));
            if (!section_known(section)) {
                rc = df_error_set(e, DF_EINPUT, "%s:%d: unknown section [%s]; sections are lattice, water, elastic, fracture, time, run",
                                  path, lineno, section);
                break;
            }
            continue;
        }
        char *eq = strchr(s, '=');
        if (!eq) {
            rc = df_error_set(e, DF_EINPUT, "%s:%d: expected 'key = value', got '%s'", path, lineno, s);
            break;
        }
        if (!*section) {
            rc = df_error_set(e, DF_EINPUT, "%s:%d: key outside any [section]", path, lineno);
            break;
        }
        *eq = '\0';
        char *key = trim(s), *val = trim(eq + 1);
        /* strip a trailing comment */
        char *hash = strchr(val, '#');
        if (hash) {
            *hash = '\0';
            val = trim(val);
        }
        const key_desc *k = find_key(section, key);
        if (k) {
            size_t idx = (size_t)(k - KEYS);
            if (seen[idx]) {
                rc = df_error_set(e, DF_EINPUT, "%s:%d: key %s.%s given twice", path, lineno, section, key);
                break;
            }
            seen[idx] = 1;
        }
        df_error sub;
        df_error_clear(&sub);
        if (assign(p, section, key, val, &sub)) {
            rc = df_error_set(e, DF_EINPUT, "%s:%d: %s", path, lineno, sub.msg);
            break;
        }
    }
    if (rc == DF_OK && ferror(f))
        rc = df_error_set(e, DF_EINPUT, "config file '%s': cannot read (%s)", path, strerror(errno));
    fclose(f);
    return rc;
}

int params_load_file(df_params *p, const char *path, df_error *e)
{
    unsigned char seen[NKEYS];
    return load_file(p, path, seen, e);
}

int params_load_written(df_params *p, const char *path, df_error *e)
{
    unsigned char seen[NKEYS];
    int rc = load_file(p, path, seen, e);
    for (size_t i = 0; i < NKEYS && rc == DF_OK; i++) {
        const key_desc *k = &KEYS[i];
        if (seen[i])
            continue;
        if (!k->absent)
            return df_error_set(e, DF_EINPUT,
                                "%s has no %s.%s, which every dryfrac that writes checkpoints writes: not a run's own "
                                "parameters (edited?)",
                                path, k->section, k->key);
        df_error sub;
        df_error_clear(&sub);
        if (parse_value(k, k->absent, p, &sub))
            return df_error_set(e, DF_EINPUT, "internal: %s.%s: absent value: %s", k->section, k->key, sub.msg);
    }
    return rc;
}

static int check_range(const key_desc *k, double v, df_error *e)
{
    int ok = 1;
    if (!(k->range & R_NO_LO))
        ok &= (k->range & R_LO_OPEN) ? v > k->lo : v >= k->lo;
    if (!(k->range & R_NO_HI))
        ok &= (k->range & R_HI_OPEN) ? v < k->hi : v <= k->hi;
    if (ok)
        return DF_OK;
    /* say what is allowed, from the same flags that were checked */
    char allowed[96];
    if ((k->range & R_NO_LO) && (k->range & R_NO_HI))
        snprintf(allowed, sizeof allowed, "any finite number");
    else if (k->range & R_NO_HI)
        snprintf(allowed, sizeof allowed, "must be %s %g", (k->range & R_LO_OPEN) ? ">" : ">=", k->lo);
    else if (k->range & R_NO_LO)
        snprintf(allowed, sizeof allowed, "must be %s %g", (k->range & R_HI_OPEN) ? "<" : "<=", k->hi);
    else
        snprintf(allowed, sizeof allowed, "must be in %c%g, %g%c", (k->range & R_LO_OPEN) ? '(' : '[', k->lo, k->hi,
                 (k->range & R_HI_OPEN) ? ')' : ']');
    return df_error_set(e, DF_EINPUT, "%s.%s = %g is out of range: %s (%s)", k->section, k->key, v, allowed, k->help);
}

int params_validate(const df_params *p, df_error *e)
{
    for (size_t i = 0; i < NKEYS; i++) {
        const key_desc *k = &KEYS[i];
        if (k->type == K_DBL) {
            int rc = check_range(k, *(const double *)((const char *)p + k->offset), e);
            if (rc)
                return rc;
        }
    }
    int rc = check_lateral(&p->lattice, e);
    if (rc)
        return rc;
    if (p->elastic.kappa * p->water.theta_S >= 1.0)
        return df_error_set(e, DF_EINPUT,
                            "elastic.kappa = %g with water.theta_S = %g: natural lengths would vanish; kappa*theta_S must be < 1",
                            p->elastic.kappa, p->water.theta_S);
    double steps = p->time.t_end_h / p->time.dt_h;
    if (steps > 1e8)
        return df_error_set(e, DF_EINPUT, "time.t_end_h / time.dt_h = %g steps: at most 1e8 allowed", steps);
    return DF_OK;
}

/* The shortest %g text that reads back as the same double (0.05, not
 * 0.050000000000000003): params.ini and --help stay readable and exact. */
static void shortest_double(double v, char *buf, size_t n)
{
    for (int prec = 1; prec <= 17; prec++) {
        snprintf(buf, n, "%.*g", prec, v);
        if (strtod(buf, NULL) == v)
            return;
    }
}

static void format_value(const key_desc *k, const df_params *p, char *buf, size_t n)
{
    const char *base = (const char *)p + k->offset;
    switch (k->type) {
    case K_DBL:
        shortest_double(*(const double *)base, buf, n);
        break;
    case K_INT:
        snprintf(buf, n, "%d", *(const int *)base);
        break;
    case K_U64:
        snprintf(buf, n, "%" PRIu64, *(const uint64_t *)base);
        break;
    case K_ENUM: {
        int idx = *(const int *)base;
        const char *opt = k->enums;
        for (int i = 0; i < idx && opt; i++) {
            opt = strchr(opt, '|');
            if (opt)
                opt++;
        }
        size_t len = opt ? strcspn(opt, "|") : 0;
        snprintf(buf, n, "%.*s", (int)len, opt ? opt : "");
        break;
    }
    case K_LIST: {
        size_t used = 0;
        buf[0] = '\0';
        for (int i = 0; i < p->run.n_vtk_times && used < n; i++) {
            char one[32];
            shortest_double(p->run.vtk_times_h[i], one, sizeof one);
            used += (size_t)snprintf(buf + used, n - used, "%s%s", i ? "," : "", one);
        }
        break;
    }
    }
}

int params_write(const df_params *p, FILE *f)
{
    const char *section = "";
    fprintf(f, "# dryfrac %s (build %s) effective parameters; load with: dryfrac <command> -c params.ini\n", DF_VERSION,
            df_build_id());
    for (size_t i = 0; i < NKEYS; i++) {
        char buf[1200];
        if (strcmp(section, KEYS[i].section)) {
            section = KEYS[i].section;
            fprintf(f, "\n[%s]\n", section);
        }
        format_value(&KEYS[i], p, buf, sizeof buf);
        fprintf(f, "%s = %s\n", KEYS[i].key, buf);
    }
    return ferror(f) ? DF_EIO : DF_OK;
}

void params_print_help(FILE *f)
{
    df_params d;
    params_default(&d);
    const char *section = "";
    for (size_t i = 0; i < NKEYS; i++) {
        char buf[256];
        if (strcmp(section, KEYS[i].section)) {
            section = KEYS[i].section;
            fprintf(f, "  [%s]\n", section);
        }
        format_value(&KEYS[i], &d, buf, sizeof buf);
        fprintf(f, "    %-20s %-12s %s\n", KEYS[i].key, buf, KEYS[i].help);
    }
}

int params_compare(const df_params *a, const df_params *b, df_error *e)
{
    for (size_t i = 0; i < NKEYS; i++) {
        char va[1200], vb[1200];
        format_value(&KEYS[i], a, va, sizeof va);
        format_value(&KEYS[i], b, vb, sizeof vb);
        if (strcmp(va, vb))
            return df_error_set(e, DF_EINPUT, "parameter %s.%s differs: %s vs %s", KEYS[i].section, KEYS[i].key, va, vb);
    }
    return DF_OK;
}
