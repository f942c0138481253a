/* The FMI 2.0 co-simulation interface of an aerolink linkage: each instance owns its
 * state and buffers; a communication step is a whole number of fixed steps of dt
 * (aerolink_kernel.c: al_step).  A driver with a position input is moved by it (its flag
 * set in the instance's DF) and its effort is an output.  Model exchange, FMU states,
 * directional derivatives and input derivatives are not supported (fmi2Error). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "aerolink_kernel.h"
#include "aerolink_layout.h"
#include "aerolink_model.h"

enum { INSTANTIATED, INITIALIZATION, STEPPING, TERMINATED, FAILED };

_Static_assert(AL_VR_POSITION == 7 && AL_VR_EFFORT_OUT == 8 && AL_VR_FORCE == 9,
               "aerolink.fmu numbers the variable kinds 0 to 9");

static int is_input(int kind) { return kind == AL_VR_EFFORT || kind == AL_VR_SCALE || kind == AL_VR_POSITION; }

typedef struct {
    fmi2CallbackLogger logger;
    fmi2ComponentEnvironment env;
    char *name;
    int logging, phase, fresh, fresh_rods;   /* out of the current state; outx of it and the inputs */
    const al_model *m;
    al_work *w;
    int64_t k, n, nout;
    double *out, *y, *yd, *fext, *scale, *DF, *ybak, *qbak;
    al_work *wx;           /* the rods' forces: AL_MODEL_RODS's evaluation (NULL where no rod is an output) */
    double *outx, *ydx;
    double *position;      /* the position inputs as set (model units) */
    double *target, *start, *second;   /* al_step's: kernel units, per driver */
    double *dbak;          /* start, second and DF's driven accelerations at a communication point */
    double t0, dt;
    long long steps;       /* fixed steps since the start time */
    int64_t held, heldbak; /* the stop the state rests on (-1: none), and its copy at a communication point */
} Instance;

static void say(Instance *c, fmi2Status status, const char *category, const char *fmt, ...) {
    if (!c || !c->logger) return;
    if (status == fmi2OK && !c->logging) return;
    char msg[512], safe[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    /* the message is the logger's format (a logger in another language may not format):
     * any '%' doubled */
    size_t j = 0;
    for (size_t i = 0; msg[i] && j + 2 < sizeof safe; i++) {
        if (msg[i] == '%') safe[j++] = '%';
        safe[j++] = msg[i];
    }
    safe[j] = 0;
    c->logger(c->env, c->name, status, category, safe);
}

static int64_t nsurfaces(const al_model *m) { return (m->IO[AL_SURFACES_I + 1] - m->IO[AL_SURFACES_I]) / 4; }

/* the simulator's copy of DF with each surface's hinge moment scaled */
static void apply_scale(Instance *c, int64_t e) {
    const al_model *m = c->m;
    int64_t mt = m->DI[m->IO[AL_SIZES] + 3];
    int64_t a = m->FO[AL_SURFACES_F] + e * 4;
    c->DF[a + 1] = m->DF[a + 1] * c->scale[e];
    c->DF[a + 2] = m->DF[a + 2] * c->scale[e];
    for (int64_t i = 0; i < mt; i++) {
        int64_t p = m->FO[AL_TABLE_Y] + e * mt + i;
        c->DF[p] = m->DF[p] * c->scale[e];
    }
    c->fresh = c->fresh_rods = 0;
}

static void restart(Instance *c) {
    const al_model *m = c->m;
    int64_t k = c->k, qo = k * k + k + 4;
    memset(c->out, 0, c->nout * sizeof(double));
    for (int64_t i = 0; i < 2 * k + 2; i++) c->y[i] = m->y0[i];
    for (int64_t i = 0; i < c->n; i++) c->out[qo + i] = m->q0[i];
    for (int64_t i = 0; i < k; i++) c->fext[i] = 0.0;
    for (int64_t i = 0; i < m->nDF; i++) c->DF[i] = m->DF[i];
    for (int64_t e = 0; e < nsurfaces(m); e++) c->scale[e] = 1.0;
    for (int v = 0; v < AL_NVR; v++) {   /* the inputs' start values */
        if (AL_VR_KIND[v] == AL_VR_EFFORT) c->fext[AL_VR_INDEX[v]] = AL_VR_START[v];
        if (AL_VR_KIND[v] == AL_VR_SCALE) c->scale[AL_VR_INDEX[v]] = AL_VR_START[v];
    }
    for (int64_t e = 0; e < nsurfaces(m); e++) apply_scale(c, e);
    /* position inputs: their drivers driven, starting where they are, at rest (RealTime.reset) */
    for (int64_t i = 0; i < k; i++) c->target[i] = c->start[i] = c->second[i] = c->position[i] = 0.0;
    for (int v = 0; v < AL_NVR; v++) {
        if (AL_VR_KIND[v] != AL_VR_POSITION) continue;
        int64_t j = AL_VR_INDEX[v];
        c->DF[m->FO[AL_DRIVEN] + 2 * j] = 1.0;
        c->DF[m->FO[AL_DRIVEN] + 2 * j + 1] = 0.0;
        c->position[j] = AL_VR_START[v];
        c->target[j] = c->start[j] = c->y[j];
        c->y[k + j] = 0.0;
    }
    c->dt = AL_DT;
    c->t0 = 0.0;
    c->steps = 0;
    c->held = -1;
    c->fresh = c->fresh_rods = 0;
}

/* why a step or an evaluation failed, into the log */
static void failure(Instance *c, int64_t st, double t) {
    if (st == AL_SINGULAR)
        say(c, fmi2Error, "logStatusError", "t = %g s: the reduced mass matrix is singular", t);
    else if (st == AL_FAILED_STOP)
        say(c, fmi2Error, "logStatusError", "t = %g s: the reduced mass matrix is not positive definite at a stop impact", t);
    else if (st == AL_NOT_FINITE)
        say(c, fmi2Error, "logStatusError", "t = %g s: the step gives a state that is not finite (an effort too large "
            "for the step?)", t);
    else if (st == AL_FAILED_DRIVEN)
        say(c, fmi2Error, "logStatusError", "t = %g s: the position inputs drive a coordinate into its stop, and no "
            "released coordinate can keep it there", t);
    else if (st == AL_FAILED_CHART)
        say(c, fmi2Error, "logStatusError", "t = %g s: a spherical or free joint nears its Cardan singularity, where "
            "the fixed step cannot go on", t);
    else
        say(c, fmi2Error, "logStatusError", "t = %g s: a dead centre (block %lld of the closed form): the linkage "
            "cannot take the state", t, (long long)st);
}

/* the outputs' evaluation at the current state */
static fmi2Status evaluate(Instance *c) {
    if (c->fresh) return fmi2OK;
    int64_t st = al_derivative(c->m, c->w, c->DF, c->y, c->fext, c->held >= 0 ? c->m->stop_j[c->held] : -1,
                               c->out, c->yd);   /* with the stop the state rests on, as the step's */
    if (st != -1) {
        failure(c, st, c->t0 + c->steps * c->dt);
        return fmi2Error;
    }
    c->fresh = 1;
    return fmi2OK;
}

/* the rods' forces at the current state and inputs: an evaluation of its own, with each
 * rod's unit length rate as one sample more, from the outputs' configuration on */
static fmi2Status evaluate_rods(Instance *c) {
    if (c->fresh_rods) return fmi2OK;
    if (evaluate(c) != fmi2OK) return fmi2Error;
    int64_t qo = c->k * c->k + c->k + 4;
    for (int64_t i = 0; i < c->n; i++) c->outx[qo + i] = c->out[qo + i];
    int64_t st = al_derivative(&AL_MODEL_RODS, c->wx, c->DF, c->y, c->fext,
                               c->held >= 0 ? c->m->stop_j[c->held] : -1, c->outx, c->ydx);
    if (st != -1) {
        failure(c, st, c->t0 + c->steps * c->dt);
        return fmi2Error;
    }
    c->fresh_rods = 1;
    return fmi2OK;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component comp, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    (void)n; (void)cats;
    if (!comp) return fmi2Error;
    ((Instance *)comp)->logging = on ? 1 : 0;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String location,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean loggingOn) {
    (void)location; (void)visible;
    fmi2CallbackLogger logger = cb ? cb->logger : NULL;
    fmi2ComponentEnvironment env = cb ? cb->componentEnvironment : NULL;
    const char *nm = name ? name : "?";
    if (type != fmi2CoSimulation) {
        if (logger) logger(env, nm, fmi2Error, "logStatusError", "this FMU supports co-simulation only");
        return NULL;
    }
    if (!guid || strcmp(guid, AL_GUID) != 0) {
        if (logger) logger(env, nm, fmi2Error, "logStatusError", "the GUID does not match this FMU's");
        return NULL;
    }
    Instance *c = calloc(1, sizeof(Instance));
    if (!c) return NULL;
    c->logger = logger;
    c->env = env;
    c->logging = loggingOn ? 1 : 0;
    c->m = &AL_MODEL;
    c->k = al_k(c->m);
    c->n = al_n(c->m);
    c->nout = al_out_size(c->m);
    c->name = malloc(strlen(nm) + 1);
    c->w = al_work_new(c->m);
    c->out = calloc(c->nout + 1, sizeof(double));
    c->y = calloc(2 * c->k + 3, sizeof(double));
    c->yd = calloc(2 * c->k + 3, sizeof(double));
    c->ybak = calloc(2 * c->k + 3, sizeof(double));
    c->fext = calloc(c->k + 1, sizeof(double));
    c->scale = calloc(nsurfaces(c->m) + 1, sizeof(double));
    c->DF = calloc(c->m->nDF + 1, sizeof(double));
    c->qbak = calloc(c->n + 1, sizeof(double));
    c->position = calloc(c->k + 1, sizeof(double));
    c->target = calloc(c->k + 1, sizeof(double));
    c->start = calloc(c->k + 1, sizeof(double));
    c->second = calloc(c->k + 1, sizeof(double));
    c->dbak = calloc(3 * c->k + 1, sizeof(double));
    int rods = 0;
    for (int v = 0; v < AL_NVR; v++) rods |= AL_VR_KIND[v] == AL_VR_FORCE;
    if (rods) {
        c->wx = al_work_new(&AL_MODEL_RODS);
        c->outx = calloc(al_out_size(&AL_MODEL_RODS) + 1, sizeof(double));
        c->ydx = calloc(2 * c->k + 3, sizeof(double));
    }
    if (!c->name || !c->w || !c->out || !c->y || !c->yd || !c->ybak || !c->fext || !c->scale || !c->DF || !c->qbak
        || !c->position || !c->target || !c->start || !c->second || !c->dbak
        || (rods && (!c->wx || !c->outx || !c->ydx))) {
        if (logger) logger(env, nm, fmi2Error, "logStatusError", "out of memory");
        fmi2FreeInstance(c);
        return NULL;
    }
    strcpy(c->name, nm);
    restart(c);
    c->phase = INSTANTIATED;
    return c;
}

void fmi2FreeInstance(fmi2Component comp) {
    Instance *c = comp;
    if (!c) return;
    al_work_free(c->w);
    al_work_free(c->wx);
    free(c->outx); free(c->ydx);
    free(c->out); free(c->y); free(c->yd); free(c->ybak); free(c->fext); free(c->scale); free(c->DF); free(c->qbak);
    free(c->position); free(c->target); free(c->start); free(c->second); free(c->dbak);
    free(c->name);
    free(c);
}

fmi2Status fmi2SetupExperiment(fmi2Component comp, fmi2Boolean tolDefined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stopDefined, fmi2Real stop) {
    (void)tolDefined; (void)tol; (void)stopDefined; (void)stop;
    Instance *c = comp;
    if (!c) return fmi2Error;
    if (c->phase != INSTANTIATED) {
        say(c, fmi2Error, "logStatusError", "fmi2SetupExperiment: only after fmi2Instantiate");
        return fmi2Error;
    }
    if (!isfinite(start)) {
        say(c, fmi2Error, "logStatusError", "fmi2SetupExperiment: the start time must be finite");
        return fmi2Error;
    }
    c->t0 = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component comp) {
    Instance *c = comp;
    if (!c) return fmi2Error;
    if (c->phase != INSTANTIATED) {
        say(c, fmi2Error, "logStatusError", "fmi2EnterInitializationMode: only after fmi2Instantiate");
        return fmi2Error;
    }
    c->phase = INITIALIZATION;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component comp) {
    Instance *c = comp;
    if (!c) return fmi2Error;
    if (c->phase != INITIALIZATION) {
        say(c, fmi2Error, "logStatusError", "fmi2ExitInitializationMode: not in initialization mode");
        return fmi2Error;
    }
    if (evaluate(c) != fmi2OK) {
        c->phase = FAILED;
        return fmi2Error;
    }
    c->phase = STEPPING;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component comp) {
    Instance *c = comp;
    if (!c) return fmi2Error;
    c->phase = TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component comp) {
    Instance *c = comp;
    if (!c) return fmi2Error;
    restart(c);
    c->phase = INSTANTIATED;
    return fmi2OK;
}

static int bad_vr(Instance *c, const char *fn, fmi2ValueReference v) {
    if (v >= (fmi2ValueReference)AL_NVR) {
        say(c, fmi2Error, "logStatusError", "%s: unknown value reference %u", fn, v);
        return 1;
    }
    return 0;
}

fmi2Status fmi2GetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
    Instance *c = comp;
    if (!c) return fmi2Error;
    if (nvr > 0 && (!vr || !value)) return fmi2Error;
    if (c->phase == FAILED) {
        say(c, fmi2Error, "logStatusError", "fmi2GetReal: the instance has failed");
        return fmi2Error;
    }
    for (size_t i = 0; i < nvr; i++)
        if (bad_vr(c, "fmi2GetReal", vr[i])) return fmi2Error;
    int64_t k = c->k, qo = k * k + k + 4;
    for (size_t i = 0; i < nvr; i++) {
        int v = (int)vr[i], kind = AL_VR_KIND[v], idx = AL_VR_INDEX[v];
        if (kind != AL_VR_DT && !is_input(kind) && evaluate(c) != fmi2OK) return fmi2Error;
        switch (kind) {
        case AL_VR_DT: value[i] = c->dt; break;
        case AL_VR_EFFORT: value[i] = c->fext[idx]; break;
        case AL_VR_SCALE: value[i] = c->scale[idx]; break;
        case AL_VR_Q: value[i] = c->out[qo + idx] * AL_VR_FACTOR[v]; break;
        case AL_VR_QD: {
            double acc = 0.0;
            for (int64_t j = 0; j < k; j++) acc += c->out[qo + 2 * c->n + j * c->n + idx] * c->y[k + j];
            value[i] = acc * AL_VR_FACTOR[v];
            break;
        }
        case AL_VR_DEFLECTION: {
            const al_model *m = c->m;
            int64_t jc = m->DI[m->IO[AL_SURFACES_I] + idx * 4];
            const double *sf = m->DF + m->FO[AL_SURFACES_F] + idx * 4;
            value[i] = sf[0] * c->out[qo + jc] * sf[3];
            break;
        }
        case AL_VR_ENERGY:
            value[i] = idx < 2 ? c->out[k * k + k + idx] : c->y[2 * k + idx - 2];
            break;
        case AL_VR_POSITION: value[i] = c->position[idx]; break;
        case AL_VR_EFFORT_OUT: value[i] = c->out[qo + 2 * c->n + k * c->n + idx]; break;
        case AL_VR_FORCE:
            if (!c->wx || evaluate_rods(c) != fmi2OK) return fmi2Error;
            value[i] = c->outx[qo + 2 * c->n + k * c->n + k + idx];
            break;
        default: return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component comp, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
    Instance *c = comp;
    if (!c) return fmi2Error;
    if (nvr > 0 && (!vr || !value)) return fmi2Error;
    for (size_t i = 0; i < nvr; i++) {             /* all checked before any is set */
        if (bad_vr(c, "fmi2SetReal", vr[i])) return fmi2Error;
        int v = (int)vr[i], kind = AL_VR_KIND[v];
        if (!isfinite(value[i])) {
            say(c, fmi2Error, "logStatusError", "fmi2SetReal: value reference %u: %g is not a finite number", vr[i], value[i]);
            return fmi2Error;
        }
        if (kind == AL_VR_DT) {
            if (c->phase != INSTANTIATED && c->phase != INITIALIZATION) {
                say(c, fmi2Error, "logStatusError", "fmi2SetReal: dt is fixed once initialized");
                return fmi2Error;
            }
            if (!(value[i] > 0.0)) {
                say(c, fmi2Error, "logStatusError", "fmi2SetReal: dt must be positive, got %g", value[i]);
                return fmi2Error;
            }
        } else if (!is_input(kind)) {
            say(c, fmi2Error, "logStatusError", "fmi2SetReal: value reference %u is an output", vr[i]);
            return fmi2Error;
        }
    }
    for (size_t i = 0; i < nvr; i++) {
        int v = (int)vr[i], kind = AL_VR_KIND[v], idx = AL_VR_INDEX[v];
        if (kind == AL_VR_DT) c->dt = value[i];
        else if (kind == AL_VR_EFFORT) {
            c->fext[idx] = value[i];
            c->fresh_rods = 0;                 /* the rods' forces take the efforts at once */
        }
        else if (kind == AL_VR_POSITION) {
            c->position[idx] = value[i];
            c->target[idx] = value[i] * AL_VR_FACTOR[v];      /* to kernel units (RealTime.set_input) */
        } else {
            c->scale[idx] = value[i];
            apply_scale(c, idx);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component comp, fmi2Real now, fmi2Real h, fmi2Boolean noSetPrior) {
    (void)noSetPrior;
    Instance *c = comp;
    if (!c) return fmi2Error;
    if (c->phase != STEPPING) {
        say(c, fmi2Error, "logStatusError", "fmi2DoStep: not initialized (or terminated, or failed)");
        return fmi2Error;
    }
    double r = h / c->dt;
    double ns = floor(r + 0.5);
    if (!(isfinite(h) && h > 0.0 && ns >= 1.0 && fabs(r - ns) <= 1e-6 * ns && ns < 1e15)) {
        say(c, fmi2Error, "logStatusError", "fmi2DoStep: the communication step %g s is not a multiple of dt = %g s",
            h, c->dt);
        return fmi2Error;
    }
    (void)now;
    int64_t k = c->k, qo = k * k + k + 4;
    long long steps = (long long)ns;
    for (int64_t i = 0; i < 2 * k + 2; i++) c->ybak[i] = c->y[i];
    for (int64_t i = 0; i < c->n; i++) c->qbak[i] = c->out[qo + i];
    c->heldbak = c->held;
    double *driven = c->DF + c->m->FO[AL_DRIVEN];
    for (int64_t i = 0; i < k; i++) {
        c->dbak[i] = c->start[i];
        c->dbak[k + i] = c->second[i];
        c->dbak[2 * k + i] = driven[2 * i + 1];
    }
    for (long long s = 0; s < steps; s++) {
        int64_t st = al_step(c->m, c->w, c->DF, c->y, &c->held, c->fext, c->dt, c->target, c->start, c->second,
                             c->out);
        if (st != -1) {
            failure(c, st, c->t0 + (c->steps + s) * c->dt);
            say(c, fmi2Error, "logStatusError", "fmi2DoStep: the state stays at the communication point t = %g s",
                c->t0 + c->steps * c->dt);
            for (int64_t i = 0; i < 2 * k + 2; i++) c->y[i] = c->ybak[i];
            for (int64_t i = 0; i < c->n; i++) c->out[qo + i] = c->qbak[i];
            c->held = c->heldbak;
            for (int64_t i = 0; i < k; i++) {
                c->start[i] = c->dbak[i];
                c->second[i] = c->dbak[k + i];
                driven[2 * i + 1] = c->dbak[2 * k + i];
            }
            c->fresh = c->fresh_rods = 0;
            return fmi2Error;
        }
    }
    c->steps += steps;
    c->fresh = 1;
    c->fresh_rods = 0;
    return fmi2OK;
}

fmi2Status fmi2CancelStep(fmi2Component comp) { (void)comp; return fmi2Error; }

fmi2Status fmi2GetStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Status *value) {
    (void)comp; (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetRealStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Real *value) {
    Instance *c = comp;
    if (!c || !value) return fmi2Error;
    if (s == fmi2LastSuccessfulTime) {
        *value = c->t0 + c->steps * c->dt;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetIntegerStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Integer *value) {
    (void)comp; (void)s; (void)value;
    return fmi2Discard;
}

fmi2Status fmi2GetBooleanStatus(fmi2Component comp, const fmi2StatusKind s, fmi2Boolean *value) {
    Instance *c = comp;
    if (!c || !value) return fmi2Error;
    if (s == fmi2Terminated) {
        *value = fmi2False;
        return fmi2OK;
    }
    return fmi2Discard;
}

fmi2Status fmi2GetStringStatus(fmi2Component comp, const fmi2StatusKind s, fmi2String *value) {
    (void)comp; (void)s; (void)value;
    return fmi2Discard;
}

/* ---- not supported: no variables of these types, no FMU states, no derivatives --------- */

static fmi2Status unsupported(fmi2Component comp, const char *fn) {
    say(comp, fmi2Error, "logStatusError", "%s is not supported by this FMU", fn);
    return fmi2Error;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2GetInteger") : fmi2OK;
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2GetBoolean") : fmi2OK;
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2GetString") : fmi2OK;
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2SetInteger") : fmi2OK;
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2SetBoolean") : fmi2OK;
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) {
    (void)vr; (void)v;
    return n ? unsupported(c, "fmi2SetString") : fmi2OK;
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2GetFMUstate"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return unsupported(c, "fmi2SetFMUstate"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2FreeFMUstate"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) {
    (void)s; (void)n;
    return unsupported(c, "fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) {
    (void)s; (void)b; (void)n;
    return unsupported(c, "fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                        const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real d[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)d;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                       const fmi2Integer o[], const fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                        const fmi2Integer o[], fmi2Real v[]) {
    (void)vr; (void)n; (void)o; (void)v;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}
