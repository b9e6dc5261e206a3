/*
 * The FMI 2.0 functions of an FMU exported by drivetrain (Model Exchange and
 * Co-Simulation in one binary), written once for every model: the model itself is
 * the generated file declared in drivetrain_model.h.
 *
 * Initialisation solves steady motion at the parameter v0 for the current parameter
 * values: Newton's method on [f(x, T); v(x) - v0] = 0 with the generated exact
 * Jacobian, then the throttle whose map torque equals the steady torque T
 * (Newton's method kept inside a bisection bracket).  Co-Simulation integrates with
 * the Dormand-Prince 5(4) pair under step-size control, the input held over each
 * communication step.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "drivetrain_model.h"

/* the life cycle of an instance (FMI 2.0 Fig. 6 and Fig. 8), as bits */
enum {
    ST_INSTANTIATED = 1 << 0,
    ST_INITIALIZATION = 1 << 1,
    ST_EVENT = 1 << 2,
    ST_CONTINUOUS = 1 << 3,
    ST_STEP = 1 << 4,
    ST_TERMINATED = 1 << 5,
    ST_ERROR = 1 << 6
};

/* tolerances of the steady-state solve and of the Co-Simulation integrator */
#define NEWTON_ITERATIONS 50
#define NEWTON_STEP_TOL 1e-12
#define THROTTLE_ITERATIONS 200
#define THROTTLE_TOL 1e-12
#define CS_RTOL 1e-10
#define CS_ATOL 1e-12
#define CS_MAX_STEPS 10000000L

typedef struct {
    fmi2String name;
    fmi2Type type;
    fmi2CallbackFunctions callbacks;
    int state;
    int logging;
    double time;
    double u;
    double *x;      /* states */
    double *par;    /* the FMU's parameters */
    double *p;      /* the equations' parameter symbols */
    double *y;      /* outputs */
    double *dx;     /* derivatives */
    double *work;   /* the Newton system and the integrator's stages */
    double steady_throttle;
    double steady_torque;
    int steady_valid;
    double h;       /* Co-Simulation: the step size the error control proposes */
} Instance;

static void logf_(Instance *c, fmi2Status status, const char *category, const char *fmt, ...) {
    char text[512];
    va_list ap;
    if (c == NULL || c->callbacks.logger == NULL) return;
    if (status == fmi2OK && !c->logging) return;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    c->callbacks.logger(c->callbacks.componentEnvironment, c->name, status, category, "%s", text);
}

static fmi2Status fail(Instance *c, const char *function, const char *why) {
    logf_(c, fmi2Error, "logStatusError", "%s: %s", function, why);
    return fmi2Error;
}

static int allowed(Instance *c, const char *function, int states) {
    if (c == NULL) return 0;
    if (c->state & states) return 1;
    fail(c, function, "not allowed in the current state of the instance");
    return 0;
}

static void bind_parameters(Instance *c) {
    int k;
    for (k = 0; k < dtm_n_symbols; k++)
        c->p[k] = dtm_symbol_scale[k] * c->par[dtm_symbol_source[k]];
}

/* Solve a (n x n, row-major) d = -r in place by Gaussian elimination with partial
   pivoting; 0 for a singular matrix. */
static int solve_linear(int n, double *a, double *r) {
    int i, j, k;
    for (k = 0; k < n; k++) {
        int piv = k;
        double big = fabs(a[k * n + k]);
        for (i = k + 1; i < n; i++)
            if (fabs(a[i * n + k]) > big) { big = fabs(a[i * n + k]); piv = i; }
        if (!(big > 0.0) || !isfinite(big)) return 0;
        if (piv != k) {
            double t;
            for (j = 0; j < n; j++) { t = a[k * n + j]; a[k * n + j] = a[piv * n + j]; a[piv * n + j] = t; }
            t = r[k]; r[k] = r[piv]; r[piv] = t;
        }
        for (i = k + 1; i < n; i++) {
            double f = a[i * n + k] / a[k * n + k];
            if (f == 0.0) continue;
            for (j = k; j < n; j++) a[i * n + j] -= f * a[k * n + j];
            r[i] -= f * r[k];
        }
    }
    for (k = n - 1; k >= 0; k--) {
        double s = r[k];
        for (j = k + 1; j < n; j++) s -= a[k * n + j] * r[j];
        r[k] = s / a[k * n + k];
    }
    for (k = 0; k < n; k++) r[k] = -r[k];
    return 1;
}

/* The states and engine torque of steady motion at v0, then the throttle of that
   torque; 1 on success (the instance's x, steady_torque and steady_throttle set). */
static int solve_steady(Instance *c) {
    int n = dtm_n_states + 1, i, it;
    double *z = c->work, *r = z + n, *jac = r + n;
    double bracket[2], g[2], torque_slope[2], u;
    bind_parameters(c);
    for (i = 0; i < n; i++) z[i] = 0.0;
    for (it = 0; it < NEWTON_ITERATIONS; it++) {
        double step = 0.0, size = 0.0;
        dtm_steady_residual(z, c->p, r);
        dtm_steady_jacobian(z, c->p, jac);
        if (!solve_linear(n, jac, r)) {
            fail(c, "fmi2ExitInitializationMode", "no unique steady state: the steady-motion "
                 "Jacobian is singular for these parameter values");
            return 0;
        }
        for (i = 0; i < n; i++) {
            z[i] += r[i];
            if (fabs(r[i]) > step) step = fabs(r[i]);
            if (fabs(z[i]) > size) size = fabs(z[i]);
        }
        if (!isfinite(step)) break;
        if (step <= NEWTON_STEP_TOL * (1.0 + size)) break;
    }
    for (i = 0; i < n; i++)
        if (!isfinite(z[i])) {
            fail(c, "fmi2ExitInitializationMode", "the steady state is not finite for these "
                 "parameter values");
            return 0;
        }
    if (it == NEWTON_ITERATIONS) {
        fail(c, "fmi2ExitInitializationMode", "the steady state did not converge");
        return 0;
    }
    for (i = 0; i < dtm_n_states; i++) c->x[i] = z[i];
    c->steady_torque = z[dtm_n_states];
    /* the throttle of the steady torque: the map rises with the throttle, so the root
       is bracketed between 0 and 100 % when there is one */
    bracket[0] = 0.0;
    bracket[1] = 100.0;
    for (i = 0; i < 2; i++) {
        dtm_map_torque(c->x, c->p, bracket[i], torque_slope);
        g[i] = torque_slope[0] - c->steady_torque;
    }
    if (g[0] > 0.0 || g[1] < 0.0) {
        char why[256];
        snprintf(why, sizeof why, "the steady torque %.6g N m at v0 is outside the engine map "
                 "at the steady engine speed (%.6g N m at 0 %% to %.6g N m at 100 %% throttle)",
                 c->steady_torque, g[0] + c->steady_torque, g[1] + c->steady_torque);
        fail(c, "fmi2ExitInitializationMode", why);
        return 0;
    }
    u = 50.0;
    for (it = 0; it < THROTTLE_ITERATIONS; it++) {
        double gu, next;
        dtm_map_torque(c->x, c->p, u, torque_slope);
        gu = torque_slope[0] - c->steady_torque;
        if (gu == 0.0) break;
        if (gu < 0.0) bracket[0] = u; else bracket[1] = u;
        next = torque_slope[1] > 0.0 ? u - gu / torque_slope[1] : 0.5 * (bracket[0] + bracket[1]);
        if (!(next > bracket[0] && next < bracket[1])) next = 0.5 * (bracket[0] + bracket[1]);
        if (fabs(next - u) <= THROTTLE_TOL * 100.0) { u = next; break; }
        u = next;
    }
    c->steady_throttle = u;
    c->steady_valid = 1;
    return 1;
}

static void reset_values(Instance *c) {
    int k;
    for (k = 0; k < dtm_n_parameters; k++) c->par[k] = dtm_parameter_start[k];
    for (k = 0; k < dtm_n_states; k++) c->x[k] = 0.0;
    c->u = dtm_throttle_start;
    c->time = 0.0;
    c->steady_valid = 0;
    c->h = 0.0;
    bind_parameters(c);
}

/* -- common functions -------------------------------------------------------------- */

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }

const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    Instance *c = (Instance *)comp;
    (void)nCategories;
    (void)categories;
    if (c == NULL) return fmi2Error;
    c->logging = loggingOn ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Instance *c;
    size_t n = (size_t)dtm_n_states + 1, work;
    char *name;
    (void)fmuResourceLocation;
    (void)visible;
    if (functions == NULL) return NULL;
    if (fmuGUID == NULL || strcmp(fmuGUID, dtm_guid) != 0) {
        if (functions->logger != NULL)
            functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                              "logStatusError", "fmi2Instantiate: wrong GUID %s (expected %s)",
                              fmuGUID ? fmuGUID : "(null)", dtm_guid);
        return NULL;
    }
    c = (Instance *)calloc(1, sizeof(Instance));
    if (c == NULL) return NULL;
    memcpy((void *)&c->callbacks, functions, sizeof(fmi2CallbackFunctions));
    name = (char *)malloc(strlen(instanceName ? instanceName : "") + 1);
    if (name != NULL) strcpy(name, instanceName ? instanceName : "");
    c->name = name;
    c->type = fmuType;
    c->logging = loggingOn ? 1 : 0;
    /* the Newton system (z, r and the Jacobian) or the 7 stages and 3 vectors of the
       integrator, whichever is larger */
    work = 2 * n + n * n;
    if (work < 10 * n) work = 10 * n;
    c->x = (double *)calloc((size_t)dtm_n_states + 1, sizeof(double));
    c->dx = (double *)calloc((size_t)dtm_n_states + 1, sizeof(double));
    c->par = (double *)calloc((size_t)dtm_n_parameters, sizeof(double));
    c->p = (double *)calloc((size_t)dtm_n_symbols, sizeof(double));
    c->y = (double *)calloc((size_t)dtm_n_outputs, sizeof(double));
    c->work = (double *)calloc(work, sizeof(double));
    if (!c->name || !c->x || !c->dx || !c->par || !c->p || !c->y || !c->work) {
        fmi2FreeInstance(c);
        return NULL;
    }
    reset_values(c);
    c->state = ST_INSTANTIATED;
    return c;
}

void fmi2FreeInstance(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (c == NULL) return;
    free((void *)c->name);
    free(c->x);
    free(c->dx);
    free(c->par);
    free(c->p);
    free(c->y);
    free(c->work);
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    Instance *c = (Instance *)comp;
    (void)toleranceDefined;
    (void)tolerance;
    (void)stopTimeDefined;
    (void)stopTime;
    if (!allowed(c, "fmi2SetupExperiment", ST_INSTANTIATED)) return fmi2Error;
    c->time = startTime;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (!allowed(c, "fmi2EnterInitializationMode", ST_INSTANTIATED)) return fmi2Error;
    c->state = ST_INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (!allowed(c, "fmi2ExitInitializationMode", ST_INITIALIZATION)) return fmi2Error;
    if (!c->steady_valid && !solve_steady(c)) {
        c->state = ST_ERROR;
        return fmi2Error;
    }
    c->h = 0.0;
    c->state = c->type == fmi2ModelExchange ? ST_EVENT : ST_STEP;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (!allowed(c, "fmi2Terminate", ST_EVENT | ST_CONTINUOUS | ST_STEP)) return fmi2Error;
    c->state = ST_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (c == NULL) return fmi2Error;
    reset_values(c);
    c->state = ST_INSTANTIATED;
    return fmi2OK;
}

/* -- values ------------------------------------------------------------------------ */

static int real_value(Instance *c, fmi2ValueReference vr, double *value) {
    if (vr >= dtm_n_reals) return 0;
    if ((c->state & ST_INITIALIZATION) && !c->steady_valid && vr < dtm_vr_parameters)
        if (!solve_steady(c)) return 0;
    if (vr >= dtm_vr_steady_throttle) {
        if (!c->steady_valid && !solve_steady(c)) return 0;
        *value = vr == dtm_vr_steady_throttle ? c->steady_throttle : c->steady_torque;
    } else if (vr >= dtm_vr_parameters) {
        *value = c->par[vr - dtm_vr_parameters];
    } else if (vr >= dtm_vr_outputs) {
        dtm_outputs(c->x, c->p, c->u, c->y);
        *value = c->y[vr - dtm_vr_outputs];
    } else if (vr == dtm_vr_throttle) {
        *value = c->u;
    } else if (vr >= dtm_vr_derivatives) {
        dtm_rhs(c->x, c->p, c->u, c->dx);
        *value = c->dx[vr - dtm_vr_derivatives];
    } else {
        *value = c->x[vr - dtm_vr_states];
    }
    return 1;
}

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    Instance *c = (Instance *)comp;
    size_t i;
    if (!allowed(c, "fmi2GetReal", ~ST_ERROR))
        return fmi2Error;
    if (nvr > 0 && (vr == NULL || value == NULL)) return fail(c, "fmi2GetReal", "null argument");
    for (i = 0; i < nvr; i++)
        if (!real_value(c, vr[i], &value[i])) return fail(c, "fmi2GetReal", "no such variable, "
                                                          "or no steady state to read it from");
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    Instance *c = (Instance *)comp;
    size_t i;
    if (!allowed(c, "fmi2SetReal",
                 ST_INSTANTIATED | ST_INITIALIZATION | ST_EVENT | ST_CONTINUOUS | ST_STEP))
        return fmi2Error;
    if (nvr > 0 && (vr == NULL || value == NULL)) return fail(c, "fmi2SetReal", "null argument");
    for (i = 0; i < nvr; i++) {
        fmi2ValueReference r = vr[i];
        if (r == dtm_vr_throttle) {
            c->u = value[i];
        } else if (r >= dtm_vr_parameters && r < dtm_vr_steady_throttle) {
            if (!(c->state & (ST_INSTANTIATED | ST_INITIALIZATION)))
                return fail(c, "fmi2SetReal", "parameters are fixed after initialisation");
            c->par[r - dtm_vr_parameters] = value[i];
            c->steady_valid = 0;
            bind_parameters(c);
        } else {
            return fail(c, "fmi2SetReal", "only the throttle input and the parameters can be set");
        }
    }
    return fmi2OK;
}

static fmi2Status no_values(Instance *c, const char *function, size_t nvr) {
    if (c == NULL) return fmi2Error;
    return nvr == 0 ? fmi2OK : fail(c, function, "the FMU has only Real variables");
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    (void)vr; (void)value;
    return no_values((Instance *)c, "fmi2GetInteger", nvr);
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    (void)vr; (void)value;
    return no_values((Instance *)c, "fmi2GetBoolean", nvr);
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    (void)vr; (void)value;
    return no_values((Instance *)c, "fmi2GetString", nvr);
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    (void)vr; (void)value;
    return no_values((Instance *)c, "fmi2SetInteger", nvr);
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    (void)vr; (void)value;
    return no_values((Instance *)c, "fmi2SetBoolean", nvr);
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    (void)vr; (void)value;
    return no_values((Instance *)c, "fmi2SetString", nvr);
}

/* -- capabilities the FMU does not declare ------------------------------------------ */

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return fail((Instance *)c, "fmi2GetFMUstate", "canGetAndSetFMUstate is false");
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    (void)s;
    return fail((Instance *)c, "fmi2SetFMUstate", "canGetAndSetFMUstate is false");
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return fail((Instance *)c, "fmi2FreeFMUstate", "canGetAndSetFMUstate is false");
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    (void)s; (void)size;
    return fail((Instance *)c, "fmi2SerializedFMUstateSize", "canSerializeFMUstate is false");
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte data[],
                                 size_t size) {
    (void)s; (void)data; (void)size;
    return fail((Instance *)c, "fmi2SerializeFMUstate", "canSerializeFMUstate is false");
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte data[], size_t size,
                                   fmi2FMUstate *s) {
    (void)data; (void)size; (void)s;
    return fail((Instance *)c, "fmi2DeSerializeFMUstate", "canSerializeFMUstate is false");
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                        size_t nu, const fmi2ValueReference k[], size_t nk,
                                        const fmi2Real dk[], fmi2Real du[]) {
    (void)u; (void)nu; (void)k; (void)nk; (void)dk; (void)du;
    return fail((Instance *)c, "fmi2GetDirectionalDerivative",
                "providesDirectionalDerivative is false");
}

/* -- Model Exchange ---------------------------------------------------------------- */

fmi2Status fmi2EnterEventMode(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (!allowed(c, "fmi2EnterEventMode", ST_EVENT | ST_CONTINUOUS)) return fmi2Error;
    c->state = ST_EVENT;
    return fmi2OK;
}

fmi2Status fmi2NewDiscreteStates(fmi2Component comp, fmi2EventInfo *info) {
    Instance *c = (Instance *)comp;
    if (!allowed(c, "fmi2NewDiscreteStates", ST_EVENT)) return fmi2Error;
    if (info == NULL) return fail(c, "fmi2NewDiscreteStates", "null argument");
    /* no discrete states and no events: the throttle's jump at 0 % is the input's */
    info->newDiscreteStatesNeeded = fmi2False;
    info->terminateSimulation = fmi2False;
    info->nominalsOfContinuousStatesChanged = fmi2False;
    info->valuesOfContinuousStatesChanged = fmi2False;
    info->nextEventTimeDefined = fmi2False;
    info->nextEventTime = 0.0;
    return fmi2OK;
}

fmi2Status fmi2EnterContinuousTimeMode(fmi2Component comp) {
    Instance *c = (Instance *)comp;
    if (!allowed(c, "fmi2EnterContinuousTimeMode", ST_EVENT)) return fmi2Error;
    c->state = ST_CONTINUOUS;
    return fmi2OK;
}

fmi2Status fmi2CompletedIntegratorStep(fmi2Component comp, fmi2Boolean noSetPrior,
                                       fmi2Boolean *enterEventMode,
                                       fmi2Boolean *terminateSimulation) {
    Instance *c = (Instance *)comp;
    (void)noSetPrior;
    if (!allowed(c, "fmi2CompletedIntegratorStep", ST_CONTINUOUS)) return fmi2Error;
    if (enterEventMode) *enterEventMode = fmi2False;
    if (terminateSimulation) *terminateSimulation = fmi2False;
    return fmi2OK;
}

fmi2Status fmi2SetTime(fmi2Component comp, fmi2Real time) {
    Instance *c = (Instance *)comp;
    if (!allowed(c, "fmi2SetTime", ST_EVENT | ST_CONTINUOUS)) return fmi2Error;
    c->time = time;  /* the equations do not depend on time */
    return fmi2OK;
}

fmi2Status fmi2SetContinuousStates(fmi2Component comp, const fmi2Real x[], size_t nx) {
    Instance *c = (Instance *)comp;
    size_t i;
    if (!allowed(c, "fmi2SetContinuousStates", ST_EVENT | ST_CONTINUOUS)) return fmi2Error;
    if (nx != (size_t)dtm_n_states || (nx > 0 && x == NULL))
        return fail(c, "fmi2SetContinuousStates", "wrong number of states");
    for (i = 0; i < nx; i++) c->x[i] = x[i];
    return fmi2OK;
}

fmi2Status fmi2GetDerivatives(fmi2Component comp, fmi2Real derivatives[], size_t nx) {
    Instance *c = (Instance *)comp;
    if (!allowed(c, "fmi2GetDerivatives", ST_INITIALIZATION | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED))
        return fmi2Error;
    if (nx != (size_t)dtm_n_states || (nx > 0 && derivatives == NULL))
        return fail(c, "fmi2GetDerivatives", "wrong number of states");
    if ((c->state & ST_INITIALIZATION) && !c->steady_valid && !solve_steady(c)) return fmi2Error;
    dtm_rhs(c->x, c->p, c->u, derivatives);
    return fmi2OK;
}

fmi2Status fmi2GetEventIndicators(fmi2Component comp, fmi2Real indicators[], size_t ni) {
    Instance *c = (Instance *)comp;
    (void)indicators;
    if (c == NULL) return fmi2Error;
    return ni == 0 ? fmi2OK : fail(c, "fmi2GetEventIndicators", "the FMU has no event indicators");
}

fmi2Status fmi2GetContinuousStates(fmi2Component comp, fmi2Real x[], size_t nx) {
    Instance *c = (Instance *)comp;
    size_t i;
    if (!allowed(c, "fmi2GetContinuousStates",
                 ST_INITIALIZATION | ST_EVENT | ST_CONTINUOUS | ST_TERMINATED))
        return fmi2Error;
    if (nx != (size_t)dtm_n_states || (nx > 0 && x == NULL))
        return fail(c, "fmi2GetContinuousStates", "wrong number of states");
    if ((c->state & ST_INITIALIZATION) && !c->steady_valid && !solve_steady(c)) return fmi2Error;
    for (i = 0; i < nx; i++) x[i] = c->x[i];
    return fmi2OK;
}

fmi2Status fmi2GetNominalsOfContinuousStates(fmi2Component comp, fmi2Real nominal[], size_t nx) {
    Instance *c = (Instance *)comp;
    size_t i;
    if (c == NULL) return fmi2Error;
    if (nx != (size_t)dtm_n_states || (nx > 0 && nominal == NULL))
        return fail(c, "fmi2GetNominalsOfContinuousStates", "wrong number of states");
    for (i = 0; i < nx; i++) nominal[i] = 1.0;
    return fmi2OK;
}

/* -- Co-Simulation ------------------------------------------------------------------ */

/* The Dormand-Prince 5(4) pair: dtm_dopri_a (stage rows, the last the 5th-order
   solution: first same as last) and dtm_dopri_e (5th- minus 4th-order weights), written
   into the generated file from the coefficients the package's integrators use. */

/* One attempted step of size h from c->x; the error norm, the new states in x1. */
static double dopri_step(Instance *c, double h, double *k, double *xs, double *x1) {
    int n = dtm_n_states, s, j, i;
    double err = 0.0;
    for (s = 1; s < 7; s++) {
        for (i = 0; i < n; i++) {
            double acc = c->x[i];
            for (j = 0; j < s; j++) acc += h * dtm_dopri_a[s][j] * k[j * n + i];
            xs[i] = acc;
        }
        dtm_rhs(xs, c->p, c->u, k + s * n);
        if (s == 6)
            for (i = 0; i < n; i++) x1[i] = xs[i];  /* FSAL: the last stage is the solution */
    }
    for (i = 0; i < n; i++) {
        double e = 0.0, scale;
        for (s = 0; s < 7; s++) e += dtm_dopri_e[s] * k[s * n + i];
        e *= h;
        scale = CS_ATOL + CS_RTOL * fmax(fabs(c->x[i]), fabs(x1[i]));
        err += (e / scale) * (e / scale);
    }
    return n > 0 ? sqrt(err / n) : 0.0;
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize, fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    Instance *c = (Instance *)comp;
    int n = dtm_n_states, i;
    double *k, *xs, *x1, t, t_end, h;
    long steps = 0;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!allowed(c, "fmi2DoStep", ST_STEP)) return fmi2Error;
    if (!(communicationStepSize > 0.0)) return fail(c, "fmi2DoStep", "the step size must be > 0");
    k = c->work;
    xs = k + 7 * n;
    x1 = xs + n;
    t = currentCommunicationPoint;
    t_end = currentCommunicationPoint + communicationStepSize;
    h = c->h > 0.0 ? c->h : communicationStepSize * 1e-3;
    dtm_rhs(c->x, c->p, c->u, k);
    while (t < t_end) {
        double err, step = fmin(h, t_end - t), factor;
        int last = step >= t_end - t;
        if (++steps > CS_MAX_STEPS || !(step > 0.0) || t + step == t)
            return fail(c, "fmi2DoStep", "the step size fell below the resolution of time");
        err = dopri_step(c, step, k, xs, x1);
        if (!isfinite(err)) {
            h = 0.1 * step;
            continue;
        }
        factor = err > 0.0 ? 0.9 * pow(err, -0.2) : 5.0;
        factor = fmin(5.0, fmax(0.2, factor));
        if (err <= 1.0) {
            t = last ? t_end : t + step;
            for (i = 0; i < n; i++) {
                c->x[i] = x1[i];
                k[i] = k[6 * n + i];
            }
            /* a step shortened to end on the communication point leaves h as it was */
            if (!last || step == h) h = step * factor;
        } else {
            h = step * fmax(0.2, factor);
        }
    }
    c->h = h;
    c->time = t_end;
    return fmi2OK;
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((Instance *)c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
    (void)vr; (void)nvr; (void)order; (void)value;
    return fail((Instance *)c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0");
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    return fail((Instance *)c, "fmi2CancelStep", "fmi2DoStep never returns fmi2Pending");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    (void)s; (void)value;
    return fail((Instance *)c, "fmi2GetStatus", "fmi2DoStep never returns fmi2Pending");
}

fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *value) {
    Instance *c = (Instance *)comp;
    if (c == NULL) return fmi2Error;
    if (s == fmi2LastSuccessfulTime && value != NULL) {
        *value = c->time;
        return fmi2OK;
    }
    return fail(c, "fmi2GetRealStatus", "only fmi2LastSuccessfulTime is available");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    (void)s; (void)value;
    return fail((Instance *)c, "fmi2GetIntegerStatus", "no integer status");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *c = (Instance *)comp;
    if (c == NULL) return fmi2Error;
    if (s == fmi2Terminated && value != NULL) {
        *value = fmi2False;
        return fmi2OK;
    }
    return fail(c, "fmi2GetBooleanStatus", "only fmi2Terminated is available");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    (void)s; (void)value;
    return fail((Instance *)c, "fmi2GetStringStatus", "no string status");
}
