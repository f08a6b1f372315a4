/* The configuration of the Reference-FMUs framework (vendor/reference_fmus/) for phact's native
 * FMU: one model, phact_model.c, whose sizes and data phact fmu generates at build time
 * (phact_sizes.h, phact_data.c: numbers and value references only, never user text). */
#ifndef config_h
#define config_h

#include <stdbool.h>

#include "phact_sizes.h"

/* Names only the functions of a source-code FMU; this is a binary FMU (DISABLE_PREFIX). */
#define MODEL_IDENTIFIER phact

extern const char phact_instantiation_token[];
#define INSTANTIATION_TOKEN phact_instantiation_token

#define CO_SIMULATION
#define MODEL_EXCHANGE

#define MAX_CONTINUOUS_STATES PHACT_N_Y
#define MAX_EVENT_INDICATORS PHACT_N_G

#define GET_FLOAT64
#define SET_FLOAT64
#define EVENT_UPDATE
#define DO_STEP
#define COMPLETED_INTEGRATOR_STEP

/* The RK4 step; the framework's own fixed-step loop, which it would set, is replaced by
 * phact_model.c's doStep (DO_STEP). */
extern const double phact_step;
#define FIXED_SOLVER_STEP phact_step
#define DEFAULT_STOP_TIME 1.0

typedef unsigned int ValueReference;

typedef struct {
    double y[PHACT_N_Y];          /* the state: x, v, P_L, P_R, z, then the parts' own */
    double mode[PHACT_N_MODE];    /* the discrete modes: stuck, direction, end stop, status */
    double p_set[PHACT_N_P];      /* the parameter array, tunable parameters as set */
    double p[PHACT_N_P];          /* the same with the inputs added: what the kernels read */
    double input[PHACT_N_INPUTS];
    double row[PHACT_N_OUT];      /* the outputs: a recorded row of phact simulate */
    double out[2 * PHACT_N_OUT];  /* the rows phact_advance writes */
    double work[PHACT_N_WORK];    /* phact_advance's scratch */
    double row_time;              /* Model Exchange: the time the row was computed at */
    double grid_start;            /* Co-Simulation: the time the RK4 grid starts from */
    bool row_stale;
    bool started;                 /* Co-Simulation: the first step has been taken */
} ModelData;

#endif /* config_h */
