/* The data of one native FMU, which phact fmu writes into phact_data.c at build time (numbers
 * as exact hexadecimal literals, names as escaped strings): the parameter array, the initial
 * state and modes of the scenario, and what each value reference is. */
#ifndef phact_data_h
#define phact_data_h

#include "phact_sizes.h"

/* What a value reference is; phact_vr_index then says which one of its kind. */
typedef enum {
    PHACT_TIME,       /* the independent variable */
    PHACT_OUTPUT,     /* a column of the recorded row */
    PHACT_INPUT,      /* an input, added to the parameter array at its targets */
    PHACT_PARAMETER,  /* a tunable parameter: one element of the parameter array */
    PHACT_STATE,      /* a continuous state */
    PHACT_DERIVATIVE, /* a state's rate */
    PHACT_INDICATOR,  /* an event indicator: a guard function */
} PhactKind;

/* What a tunable parameter must be, as its component checks it in phact. */
typedef enum { PHACT_ANY, PHACT_NON_NEGATIVE, PHACT_POSITIVE } PhactSign;

extern const double phact_p0[PHACT_N_P];
/* The linear plan of a run at phact_step, the step appended (phact_advance's plan). */
extern const double phact_plan[PHACT_N_PLAN];
extern const double phact_y0[PHACT_N_Y];
extern const double phact_mode0[PHACT_N_MODE];
extern const double phact_nominals[PHACT_N_Y];

extern const PhactKind phact_vr_kind[PHACT_N_VR];
extern const int phact_vr_index[PHACT_N_VR];
extern const PhactSign phact_vr_sign[PHACT_N_VR];
extern const char *const phact_vr_name[PHACT_N_VR];

/* Input i is added at phact_input_target[phact_input_first[i] .. phact_input_first[i+1]). */
extern const int phact_input_first[PHACT_N_INPUTS + 1];
extern const int phact_input_target[PHACT_N_INPUT_TARGETS];

#endif
