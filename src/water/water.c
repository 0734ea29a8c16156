/* water.c — the 1D drying solver of Sec. II.B: eq. (eqnP) written in the
 * conserved density u = rho_L theta_L + rho_V theta_G (eqnW + eqnV) on node-centred
 * finite volumes in depth z (z = 0 at the top), evaporation E = E_p (h_top - h_a)/(1 - h_a)
 * through the top, no flux at the bottom; BDF (SUNDIALS CVODE, banded Jacobian).
 *
 * State vector y = (e, u_0, ..., u_{n-1}): e is the cumulative evaporation
 * [kg m^-2], so sum_i V_i u_i + e is a linear invariant of the semi-discrete
 * system, which BDF with a banded difference-quotient Jacobian keeps to round-off.
 * Face fluxes: J_L = -(Phi_{i+1} - Phi_i)/dz with the Kirchhoff potential
 * Phi (dPhi/dtheta = k_L dpsi_m/dtheta), i.e. k_L averaged over psi_m across the
 * face; J_V = -D_V eps_V theta_G,face (rho_V,i+1 - rho_V,i)/dz (Fick's law) with the
 * arithmetic mean of theta_G. */
#include "water.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_band.h>
#include <sunmatrix/sunmatrix_band.h>

#include "campbell.h"

struct water_model {
    df_params p;
    campbell c;
    int n;          /* fine-grid nodes: N_z*refine + 1 */
    int N_z, refine;
    double dz;      /* fine spacing [m] */
    double L_z;     /* [m] */
    double E_p;     /* potential evaporation [kg m^-2 s^-1] */
    double h_a;
    double t_h;     /* time of the reported state [h] */
    double M0;      /* initial column water [kg m^-2] */
    /* reported state (at t_h) */
    double E, evaporated, column, mass_norm;
    /* scratch and reported node/face arrays (fine grid) */
    double *theta, *psi, *h, *rho_V, *k_L, *phi; /* n */
    double *J_L, *J_V;                           /* n-1 faces: face i between nodes i, i+1 */
    double *theta_nodes;                         /* N_z + 1 */
    int last_err;                                /* rhs: first failing node + 1 */
    SUNContext ctx;
    void *cv;
    N_Vector y, atol;
    SUNMatrix A;
    SUNLinearSolver LS;
    char cv_msg[512];
};

/* Evaluate every node quantity and face flux from y; fill ydot if non-NULL.
 * Returns 0, or 1 (recoverable for CVODE) when some u is outside the domain. */
static int water_eval(water_model *w, const double *y, double *ydot)
{
    const campbell *c = &w->c;
    const int n = w->n;
    const double *u = y + 1;
    for (int i = 0; i < n; i++) {
        double th;
        if (campbell_theta_from_u(c, u[i], &th)) {
            w->last_err = i + 1;
            return 1;
        }
        campbell_state s;
        campbell_eval(c, th, &s);
        w->theta[i] = th;
        w->psi[i] = s.psi_m;
        w->h[i] = s.h;
        w->rho_V[i] = s.rho_V;
        w->k_L[i] = s.k_L;
        w->phi[i] = s.phi;
    }
    const double inv_dz = 1.0 / w->dz, theta_S = c->theta_S;
    for (int i = 0; i + 1 < n; i++) {
        double theta_G = theta_S - 0.5 * (w->theta[i] + w->theta[i + 1]);
        w->J_L[i] = -(w->phi[i + 1] - w->phi[i]) * inv_dz;
        w->J_V[i] = -c->DV_eps * theta_G * (w->rho_V[i + 1] - w->rho_V[i]) * inv_dz;
    }
    const double E = w->E_p * (w->h[0] - w->h_a) / (1.0 - w->h_a);
    w->E = E;
    if (!ydot)
        return 0;
    double *du = ydot + 1;
    const double inv_half = 2.0 * inv_dz;
    ydot[0] = E;
    du[0] = (-E - (w->J_L[0] + w->J_V[0])) * inv_half;
    for (int i = 1; i + 1 < n; i++)
        du[i] = ((w->J_L[i - 1] + w->J_V[i - 1]) - (w->J_L[i] + w->J_V[i])) * inv_dz;
    du[n - 1] = (w->J_L[n - 2] + w->J_V[n - 2]) * inv_half;
    return 0;
}

static int water_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    (void)t;
    return water_eval((water_model *)user, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
}

static void water_cv_err(int code, const char *module, const char *function, char *msg, void *user)
{
    water_model *w = user;
    snprintf(w->cv_msg, sizeof w->cv_msg, "%s/%s (%d): %s", module, function, code, msg);
}

/* Column water sum_i V_i u_i [kg m^-2] and mass_norm from the reported state. */
static void water_totals(water_model *w, const double *y)
{
    const int n = w->n;
    double col = 0.5 * (y[1] + y[n]), th = 0.5 * (w->theta[0] + w->theta[n - 1]);
    for (int i = 1; i + 1 < n; i++) {
        col += y[1 + i];
        th += w->theta[i];
    }
    w->column = col * w->dz;
    w->mass_norm = th * w->dz / (w->c.theta_S * w->L_z);
    w->evaporated = y[0];
    for (int Z = 0; Z <= w->N_z; Z++)
        w->theta_nodes[Z] = w->theta[Z * w->refine];
}

void water_free(water_model *w)
{
    if (!w)
        return;
    if (w->cv)
        CVodeFree(&w->cv);
    if (w->LS)
        SUNLinSolFree(w->LS);
    if (w->A)
        SUNMatDestroy(w->A);
    if (w->y)
        N_VDestroy(w->y);
    if (w->atol)
        N_VDestroy(w->atol);
    if (w->ctx)
        SUNContext_Free(&w->ctx);
    free(w->theta);
    free(w->theta_nodes);
    free(w);
}

int water_create(const df_params *p, water_model **out, df_error *e)
{
    *out = NULL;
    int rc = params_validate(p, e);
    if (rc)
        return rc;
    long n_long = (long)p->lattice.N_z * p->water.refine + 1;
    if (n_long > 1000000)
        return df_error_set(e, DF_EINPUT, "lattice.N_z * water.refine = %ld: the water grid may have at most 1e6 cells",
                            n_long - 1);
    water_model *w = calloc(1, sizeof *w);
    if (!w)
        return df_error_set(e, DF_EMEM, "water: out of memory");
    w->p = *p;
    campbell_init(&w->c, &p->water);
    w->N_z = p->lattice.N_z;
    w->refine = p->water.refine;
    w->n = (int)n_long;
    w->L_z = p->lattice.L_z * 1e-2;
    w->dz = w->L_z / (double)(w->n - 1);
    w->E_p = p->water.E_p * 1e-3 * 1e4 / 3600.0; /* g cm^-2 h^-1 -> kg m^-2 s^-1 */
    w->h_a = p->water.h_a;
    const int n = w->n;
    /* one block: theta psi h rho_V k_L phi (n each), J_L J_V (n-1 each) */
    w->theta = malloc(sizeof(double) * (size_t)(8 * n));
    w->theta_nodes = malloc(sizeof(double) * (size_t)(w->N_z + 1));
    if (!w->theta || !w->theta_nodes) {
        water_free(w);
        return df_error_set(e, DF_EMEM, "water: out of memory");
    }
    w->psi = w->theta + n;
    w->h = w->psi + n;
    w->rho_V = w->h + n;
    w->k_L = w->rho_V + n;
    w->phi = w->k_L + n;
    w->J_L = w->phi + n;
    w->J_V = w->J_L + n;

    if (SUNContext_Create(NULL, &w->ctx)) {
        water_free(w);
        return df_error_set(e, DF_ENUM, "water: SUNContext_Create failed");
    }
    w->y = N_VNew_Serial(n + 1, w->ctx);
    w->atol = N_VNew_Serial(n + 1, w->ctx);
    if (!w->y || !w->atol) {
        water_free(w);
        return df_error_set(e, DF_EMEM, "water: out of memory (N_Vector)");
    }
    double *y = N_VGetArrayPointer(w->y), *at = N_VGetArrayPointer(w->atol);
    const double u0 = campbell_u(&w->c, w->c.theta_S); /* theta_L = theta_S: u = rho_L theta_S */
    y[0] = 0.0;
    /* e is an integral of u over the column: its absolute tolerance is atol x L_z */
    at[0] = p->water.atol * w->L_z;
    for (int i = 0; i < n; i++) {
        y[1 + i] = u0;
        at[1 + i] = p->water.atol;
    }
    if (water_eval(w, y, NULL)) {
        water_free(w);
        return df_error_set(e, DF_ENUM, "water: initial state outside the model's domain");
    }
    water_totals(w, y);
    w->M0 = w->column;
    w->t_h = 0.0;

    int ok = (w->cv = CVodeCreate(CV_BDF, w->ctx)) != NULL;
    ok = ok && CVodeSetErrHandlerFn(w->cv, water_cv_err, w) == CV_SUCCESS;
    ok = ok && CVodeInit(w->cv, water_rhs, 0.0, w->y) == CV_SUCCESS;
    ok = ok && CVodeSVtolerances(w->cv, p->water.rtol, w->atol) == CV_SUCCESS;
    ok = ok && CVodeSetUserData(w->cv, w) == CV_SUCCESS;
    ok = ok && (w->A = SUNBandMatrix(n + 1, 1, 1, w->ctx)) != NULL;
    ok = ok && (w->LS = SUNLinSol_Band(w->y, w->A, w->ctx)) != NULL;
    ok = ok && CVodeSetLinearSolver(w->cv, w->LS, w->A) == CV_SUCCESS;
    ok = ok && CVodeSetMaxNumSteps(w->cv, 1000000) == CV_SUCCESS;
    /* a fixed first step makes the trajectory independent of the first output time */
    ok = ok && CVodeSetInitStep(w->cv, 1e-3) == CV_SUCCESS;
    if (!ok) {
        df_error_set(e, DF_ENUM, "water: CVODE setup failed: %s", w->cv_msg);
        water_free(w);
        return DF_ENUM;
    }
    *out = w;
    return DF_OK;
}

int water_advance(water_model *w, double t_h, df_error *e)
{
    if (t_h < w->t_h)
        return df_error_set(e, DF_EINPUT, "water: cannot advance backwards (from %g h to %g h)", w->t_h, t_h);
    if (t_h == w->t_h)
        return DF_OK;
    sunrealtype t_reached = 0;
    w->cv_msg[0] = '\0';
    int flag = CVode(w->cv, t_h * 3600.0, w->y, &t_reached, CV_NORMAL);
    if (flag < 0)
        return df_error_set(e, DF_ENUM, "water: time integration failed at t = %g h (CVODE flag %d): %s", t_reached / 3600.0,
                            flag, w->cv_msg);
    const double *y = N_VGetArrayPointer(w->y);
    if (water_eval(w, y, NULL))
        return df_error_set(e, DF_ENUM, "water: state left the model's domain at t = %g h (node %d)", t_h, w->last_err - 1);
    water_totals(w, y);
    w->t_h = t_h;
    return DF_OK;
}

double water_time_h(const water_model *w) { return w->t_h; }
const double *water_theta_nodes(const water_model *w) { return w->theta_nodes; }
double water_mass_norm(const water_model *w) { return w->mass_norm; }
double water_evap_rate(const water_model *w) { return w->E; }
double water_evap_ratio(const water_model *w) { return w->E / w->E_p; }
double water_h_top(const water_model *w) { return w->h[0]; }
double water_evaporated(const water_model *w) { return w->evaporated; }
double water_column_mass(const water_model *w) { return w->column; }
double water_initial_mass(const water_model *w) { return w->M0; }
int water_fine_nodes(const water_model *w) { return w->n; }
const double *water_fine_theta(const water_model *w) { return w->theta; }

void water_stats(const water_model *w, long *steps, long *rhs_evals)
{
    long s = 0, f = 0;
    CVodeGetNumSteps(w->cv, &s);
    CVodeGetNumRhsEvals(w->cv, &f);
    *steps = s;
    *rhs_evals = f;
}

/* Node fluxes: interior nodes average their two faces; the top node carries the
 * boundary flux -E, split as the continuum does (J_L : J_V = k_L : k_V, both
 * driven by the same dpsi_m/dz); the bottom node carries none. */
void water_node_state(const water_model *w, int Z, water_node *out)
{
    const campbell *c = &w->c;
    int i = Z * w->refine;
    double th = w->theta[i], psi = w->psi[i];
    double k_V = campbell_k_V(c, th, psi);
    out->z_cm = (double)Z * (w->L_z * 1e2) / (double)w->N_z;
    out->theta_L = th;
    out->psi_m = psi;
    out->h = w->h[i];
    out->k_L = w->k_L[i];
    out->k_V = k_V;
    out->D_L = -c->b * psi * (w->k_L[i] + k_V) / th; /* eqnDL */
    if (i == 0) {
        double frac = w->k_L[0] / (w->k_L[0] + k_V);
        out->J_L = -w->E * frac;
        out->J_V = -w->E * (1.0 - frac);
    } else if (i == w->n - 1) {
        out->J_L = 0.0;
        out->J_V = 0.0;
    } else {
        out->J_L = 0.5 * (w->J_L[i - 1] + w->J_L[i]);
        out->J_V = 0.5 * (w->J_V[i - 1] + w->J_V[i]);
    }
}
