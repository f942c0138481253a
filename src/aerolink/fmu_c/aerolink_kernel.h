/* The closed-form kinematics, the reduced equations of motion and the fixed-step
 * real-time step of aerolink, in C: a line-by-line port of aerolink._kernels (run_with,
 * equations, derivative) for one linkage (no variants), over the same packed
 * arrays (aerolink.reduced.Compiled: kernel_args, DI, IO, DF, FO).
 *
 * Kernel units: rad, the model length; the model force unit.
 * No global mutable state: every buffer lives in an al_work owned by the caller. */
#ifndef AEROLINK_KERNEL_H
#define AEROLINK_KERNEL_H

#include <stdint.h>

/* One linkage, read-only: the arrays of Compiled.kernel_args (leading geometry
 * dimension 1), the packed parameters, the joint stops and the initial state. */
typedef struct {
    int64_t nops, nb, npt, nrod, nd;           /* ops, bodies, points, rods, drivers */
    const int64_t *ops;                        /* (nops, 6) */
    const double *sign;                        /* (nops,) */
    const int64_t *parent, *joint;             /* (nb,) */
    const double *origin, *axis;               /* (nb, 3) */
    const double *skew2;                       /* (nb, 2, 3, 3) */
    const int64_t *pbody;                      /* (npt,) */
    const double *pat;                         /* (npt, 3) */
    const double *L0;                          /* (nrod,) */
    const int64_t *drod;                       /* (nd,) */
    const int64_t *DI, *IO, *FO;               /* packed integers, section offsets */
    const double *DF;                          /* packed floats */
    int64_t nDF;
    int64_t nstops;
    const int64_t *stop_j;                     /* coordinate of each stop */
    const double *stop_bound, *stop_side, *stop_e;   /* kernel units, +1 max / -1 min, restitution */
    const double *stop_stick;                  /* no rebound below this speed (kernel units per s) */
    int64_t nmiddles;
    const int64_t *middles;                    /* the middle Cardan turns of spherical and free joints */
    double cardan_switch;                      /* |sin| of a middle turn where the step fails */
    const double *y0;                          /* (2k + 2,) initial state */
    const double *q0;                          /* (n,) the configuration the first step continues from */
} al_model;

typedef struct al_work al_work;

/* NULL when out of memory.  Sizes from the model's SIZES section. */
al_work *al_work_new(const al_model *m);
void al_work_free(al_work *w);
int64_t al_k(const al_model *m);
int64_t al_n(const al_model *m);
/* The size of the kernel's out buffer [Mr, Fr, KE, PE, Pd, Pa, q, b, B^T, efforts (k),
 * multiplier, status] (see aerolink.reduced.Compiled); its q is where the next evaluation
 * continues from. */
int64_t al_out_size(const al_model *m);

/* aerolink._kernels.equations: -1, or the op index of a dead centre. */
int64_t al_equations(const al_model *m, al_work *w, const double *DF, const double *z, const double *zd,
                     const double *fext, double *out);
/* aerolink._kernels.derivative into yd (2k + 2): -1, or the op of a dead centre;
 * AL_SINGULAR where the system over the released coordinates (with a held stop's row)
 * is singular. */
int64_t al_derivative(const al_model *m, al_work *w, const double *DF, const double *y, const double *fext,
                      int64_t held, double *out, double *yd);
/* statuses besides -1 (done) and an op index >= 0 (a dead centre) */
#define AL_SINGULAR (-2)      /* the reduced mass matrix is singular */
#define AL_FAILED_STOP (-3)   /* ... not positive definite at a stop impulse */
#define AL_FAILED_CHART (-4)  /* a middle Cardan turn reached its chart's switch */
#define AL_NOT_FINITE (-5)    /* the new state is not finite */
#define AL_FAILED_DRIVEN (-6) /* the position inputs drive a coordinate into a stop no released one keeps it off */

/* One fixed step of size h of y (2k + 2) in place: RK4, then the first violated stop
 * (aerolink.realtime's step); out then holds the evaluation at the new state.
 * Position inputs (aerolink.realtime's positions): a driver whose flag in DF's DRIVEN
 * section is set moves on the parabola from where it is to target (k,, kernel units) at
 * the step's end, its acceleration (written to DF's DRIVEN section) the second difference
 * of (start, where it is, target) extrapolated to mid-step with second, the last step's
 * (and to the step's end for the last evaluation); start (k,): where it was at the last
 * step's start; both advance with the step.  The stop impulse acts on the released
 * coordinates only.  Returns -1, or the status of the failure (then y, start, second, DF
 * and out's q are as they were). */
int64_t al_step(const al_model *m, al_work *w, double *DF, double *y, int64_t *held, const double *fext, double h,
                const double *target, double *start, double *second, double *out);

#endif
