/* The model-specific data that aerolink.fmu writes into model_data.c: the packed
 * linkage, the FMU's GUID, its communication step and its variables. */
#ifndef AEROLINK_MODEL_H
#define AEROLINK_MODEL_H

#include "aerolink_kernel.h"

/* the kinds of variable (value reference v: AL_VR_KIND[v], AL_VR_INDEX[v], AL_VR_FACTOR[v]) */
enum {
    AL_VR_DT,          /* the fixed step, s (a parameter) */
    AL_VR_EFFORT,      /* input: the effort on independent coordinate INDEX (kernel units) */
    AL_VR_SCALE,       /* input: the hinge-moment scale of surface INDEX */
    AL_VR_Q,           /* output: coordinate INDEX times FACTOR (to the model's units) */
    AL_VR_QD,          /* output: its rate times FACTOR */
    AL_VR_DEFLECTION,  /* output: surface INDEX's deflection, the model's angle unit */
    AL_VR_ENERGY,      /* output: 0 kinetic, 1 potential, 2 dissipated, 3 applied */
    AL_VR_POSITION,    /* input: driver INDEX's position, model units (FACTOR: kernel units per) */
    AL_VR_EFFORT_OUT,  /* output: the effort driver INDEX's position input takes */
    AL_VR_FORCE        /* output: the axial force of AL_MODEL_RODS's extra rod INDEX, tension positive */
};

extern const al_model AL_MODEL;
/* AL_MODEL with one drod entry more per rod whose force is an output (its rod), for the
 * evaluation of those forces only */
extern const al_model AL_MODEL_RODS;
extern const char AL_GUID[];
extern const double AL_DT;
extern const int AL_NVR;
extern const int AL_VR_KIND[];
extern const int AL_VR_INDEX[];
extern const double AL_VR_FACTOR[];
extern const double AL_VR_START[];

#endif
