/* phact's actuator as the model of the Reference-FMUs framework (vendor/reference_fmus/), for FMI
 * 2.0 and 3.0, Co-Simulation and Model Exchange.
 *
 * The physics is not here: every number comes from phact's compiled system (phact_kernels.h,
 * machine code of the kernels phact simulate runs). This file keeps an instance's arrays,
 * maps value references to them (phact_data.h), and steps:
 *
 * - Co-Simulation (doStep): phact's own RK4 at the scenario's step on one grid from the start
 *   time, whatever the communication step; a communication point between grid points is
 *   reached by a partial step and the next step goes back onto the grid (as
 *   phact.fmu.cosimulation.CoSimulation.do_step does). Inputs are held over each step.
 * - Model Exchange: the importer integrates the system's rates (getDerivatives); its guard
 *   functions are the event indicators, and an event applies the system's post_step (stick,
 *   slip, end stops, the range checks), as does a completed integrator step that would
 *   change a mode.
 *
 * A run that leaves its physical range, or a kernel that raised, gives an error status with
 * the reason in the importer's log. */
#include <math.h>
#include <string.h>

#include "config.h"
#include "model.h"
#include "cosimulation.h"
#include "phact_data.h"
#include "phact_kernels.h"

#define N_Y PHACT_N_Y
#define N_MODE PHACT_N_MODE
#define N_P PHACT_N_P
#define N_OUT PHACT_N_OUT
#define N_G PHACT_N_G

/* The kernel's error flag, read and cleared after every call. */
static Status kernel_status(ModelInstance *comp, const char *what) {
    if (phact_kernel_failed) {
        phact_kernel_failed = 0;
        logError(comp, "phact's compiled %s raised an error at t = %.9g s", what, comp->time);
        return Error;
    }
    return OK;
}

/* The parameter array the kernels read: the tunable parameters as set, the inputs added. */
static void apply_inputs(ModelInstance *comp) {
    memcpy(M(p), M(p_set), sizeof M(p));
    for (int i = 0; i < PHACT_N_INPUTS; i++) {
        for (int k = phact_input_first[i]; k < phact_input_first[i + 1]; k++) {
            M(p)[phact_input_target[k]] += M(input)[i];
        }
    }
    M(row_stale) = true;
}

Status setStartValues(ModelInstance *comp) {
    memcpy(M(y), phact_y0, sizeof M(y));
    memcpy(M(mode), phact_mode0, sizeof M(mode));
    memcpy(M(p_set), phact_p0, sizeof M(p_set));
    memset(M(input), 0, sizeof M(input));
    memset(M(row), 0, sizeof M(row));
    M(grid_start) = 0.0;
    M(started) = false;
    apply_inputs(comp);
    comp->isDirtyValues = true;
    return OK;
}

/* The outputs now: in Co-Simulation those of the last communication point (before the first
 * step, the start state with its modes settled, as the first step will take it); in Model
 * Exchange those of the importer's present time and state. */
static Status refresh_row(ModelInstance *comp) {
    if (comp->type == CoSimulation && M(started)) return OK;
    if (!M(row_stale) && M(row_time) == comp->time) return OK;
    double y[N_Y], mode[N_MODE], scratch[N_Y];
    memcpy(y, M(y), sizeof y);
    memcpy(mode, M(mode), sizeof mode);
    if (comp->type != ModelExchange) {
        phact_post_step(comp->time, y, mode, M(p), N_Y, N_MODE, N_P);
    }
    phact_output_row(comp->time, y, mode, M(p), M(row), scratch, N_Y, N_MODE, N_P, N_OUT);
    M(row_time) = comp->time;
    M(row_stale) = false;
    return kernel_status(comp, "outputs");
}

Status calculateValues(ModelInstance *comp) {
    return refresh_row(comp);
}

Status getFloat64(ModelInstance *comp, ValueReference vr, double values[], size_t nValues,
                  size_t *index) {
    ASSERT_NVALUES(1);
    if (vr >= PHACT_N_VR) {
        logError(comp, "No variable has the value reference %u.", vr);
        return Error;
    }
    const int at = phact_vr_index[vr];
    double value = 0.0;
    switch (phact_vr_kind[vr]) {
    case PHACT_TIME:
        value = comp->time;
        break;
    case PHACT_OUTPUT: {
        const Status status = refresh_row(comp);
        if (status != OK) return status;
        value = M(row)[at];
        break;
    }
    case PHACT_INPUT:
        value = M(input)[at];
        break;
    case PHACT_PARAMETER:
        value = M(p_set)[at];
        break;
    case PHACT_STATE:
        value = M(y)[at];
        break;
    case PHACT_DERIVATIVE: {
        double dy[N_Y];
        phact_derivatives(comp->time, M(y), M(mode), M(p), dy, N_Y, N_MODE, N_P);
        value = dy[at];
        const Status status = kernel_status(comp, "rates");
        if (status != OK) return status;
        break;
    }
    case PHACT_INDICATOR: {
        double g[N_G];
        phact_guards(comp->time, M(y), M(mode), M(p), g, N_Y, N_MODE, N_P, N_G);
        value = g[at];
        const Status status = kernel_status(comp, "guards");
        if (status != OK) return status;
        break;
    }
    }
    values[(*index)++] = value;
    return OK;
}

/* Whether a tunable parameter may be set now: before the run, in Event Mode, or between
 * communication steps; never while an importer integrates (Continuous-Time Mode). */
static bool tunable_now(ModelInstance *comp) {
#if FMI_VERSION == 2
    return comp->state & (Instantiated | InitializationMode | EventMode | StepComplete);
#else
    return comp->state & (Instantiated | InitializationMode | EventMode | StepMode);
#endif
}

static bool before_run(ModelInstance *comp) {
    return comp->state & (Instantiated | InitializationMode);
}

Status setFloat64(ModelInstance *comp, ValueReference vr, const double values[],
                  size_t nValues, size_t *index) {
    ASSERT_NVALUES(1);
    if (vr >= PHACT_N_VR) {
        logError(comp, "No variable has the value reference %u.", vr);
        return Error;
    }
    const double value = values[(*index)++];
    const char *name = phact_vr_name[vr];
    const int at = phact_vr_index[vr];
    if (!isfinite(value)) {
        logError(comp, "%s = %g: must be a finite number (SI units).", name, value);
        return Error;
    }
    switch (phact_vr_kind[vr]) {
    case PHACT_INPUT:
        M(input)[at] = value;
        break;
    case PHACT_PARAMETER:
        if (!tunable_now(comp)) {
            logError(comp, "%s: a tunable parameter is set before the run, in Event Mode or "
                     "between communication steps, not while the importer integrates.", name);
            return Error;
        }
        if (phact_vr_sign[vr] == PHACT_POSITIVE && !(value > 0.0)) {
            logError(comp, "%s = %g: must be > 0 (SI units), as phact checks it.", name, value);
            return Error;
        }
        if (phact_vr_sign[vr] == PHACT_NON_NEGATIVE && !(value >= 0.0)) {
            logError(comp, "%s = %g: must be >= 0 (SI units), as phact checks it.", name, value);
            return Error;
        }
        M(p_set)[at] = value;
        break;
    case PHACT_STATE:
        if (!before_run(comp)) {
            logError(comp, "%s: a state's start value is set before the run.", name);
            return Error;
        }
        M(y)[at] = value;
        break;
    default:
        logError(comp, "%s is computed by the model and cannot be set.", name);
        return Error;
    }
    apply_inputs(comp);
    return OK;
}

/* ----- Co-Simulation: phact's RK4 on its own grid --------------------------------------- */

/* n steps of dt from t0 (n = 0: the modes settled at t0 and the row there). */
static Status advance(ModelInstance *comp, double t0, long n, double dt) {
    for (int j = 0; j < 2 * N_OUT; j++) M(out)[j] = NAN;
    const int64_t done = phact_advance(M(y), M(mode), M(p), (double *)phact_plan, t0, dt, n,
                                       M(out), M(work), N_Y, N_MODE, N_P, N_OUT,
                                       PHACT_N_PLAN);
    const Status status = kernel_status(comp, "RK4 step");
    if (status != OK) return status;
    const double *last = isnan(M(out)[N_OUT]) ? M(out) : M(out) + N_OUT;
    memcpy(M(row), last, sizeof M(row));
    if (done < n) {
        logError(comp, "the run left its physical range at t = %.6g s (a chamber or a line "
                 "emptied below vacuum, or a state became NaN): check the inputs and the "
                 "parameters, or build the FMU from a scenario with a smaller step", last[0]);
        return Error;
    }
    return OK;
}

Status doStep(ModelInstance *comp, double target) {
    const double h = phact_step;
    const double tiny = 1e-9 * h;
    Status status = OK;
    if (!M(started)) {
        M(grid_start) = comp->time;
        status = advance(comp, comp->time, 0, h);
        if (status != OK) return status;
        M(started) = true;
    }
    while (target - comp->time > tiny) {
        const double steps_done = (comp->time - M(grid_start)) / h;
        const double grid = round(steps_done);
        if (fabs(steps_done - grid) * h <= tiny) {
            /* On the grid: whole steps to the last grid point before the target, then (if
             * the target is between grid points) a partial step to it. */
            const long whole = (long)floor((target - M(grid_start)) / h + 1e-9) - (long)grid;
            if (whole >= 1) {
                status = advance(comp, M(grid_start) + grid * h, whole, h);
                comp->time = M(grid_start) + (grid + whole) * h;
            } else {
                status = advance(comp, comp->time, 1, target - comp->time);
                comp->time = target;
            }
        } else {
            /* Off the grid (after a partial step): back onto it, or to the target first. */
            const double following = M(grid_start) + ceil(steps_done) * h;
            const double end = following <= target + tiny ? following : target;
            status = advance(comp, comp->time, 1, end - comp->time);
            comp->time = end;
        }
        if (status != OK) return status;
    }
    comp->time = target;
    return OK;
}

/* ----- Model Exchange -------------------------------------------------------------------- */

size_t getNumberOfEventIndicators(ModelInstance *comp) {
    UNUSED(comp);
    return N_G;
}

size_t getNumberOfContinuousStates(ModelInstance *comp) {
    UNUSED(comp);
    return N_Y;
}

Status getContinuousStates(ModelInstance *comp, double x[], size_t nx) {
    ASSERT_SIZE_T(nx, (size_t)N_Y);
    memcpy(x, M(y), sizeof M(y));
    return OK;
}

Status setContinuousStates(ModelInstance *comp, const double x[], size_t nx) {
    ASSERT_SIZE_T(nx, (size_t)N_Y);
    memcpy(M(y), x, sizeof M(y));
    M(row_stale) = true;
    comp->isDirtyValues = true;
    return OK;
}

Status getNominalsOfContinuousStates(ModelInstance *comp, double nominals[], size_t nx) {
    ASSERT_SIZE_T(nx, (size_t)N_Y);
    memcpy(nominals, phact_nominals, sizeof phact_nominals);
    return OK;
}

Status getDerivatives(ModelInstance *comp, double dx[], size_t nx) {
    ASSERT_SIZE_T(nx, (size_t)N_Y);
    phact_derivatives(comp->time, M(y), M(mode), M(p), dx, N_Y, N_MODE, N_P);
    return kernel_status(comp, "rates");
}

Status getEventIndicators(ModelInstance *comp, double z[], size_t nz) {
    ASSERT_SIZE_T(nz, (size_t)N_G);
    phact_guards(comp->time, M(y), M(mode), M(p), z, N_Y, N_MODE, N_P, N_G);
    return kernel_status(comp, "guards");
}

static Status range_left(ModelInstance *comp, double status) {
    logError(comp, "the run left its physical range at t = %.6g s (status %g: a chamber or a "
             "line emptied below vacuum, or a state became NaN): check the inputs and the "
             "parameters", comp->time, status);
    return Error;
}

/* An event: the system's post_step, which may switch the modes and set states (a ram that
 * sticks stops). */
Status eventUpdate(ModelInstance *comp) {
    double before[N_Y];
    memcpy(before, M(y), sizeof before);
    const double status = phact_post_step(comp->time, M(y), M(mode), M(p), N_Y, N_MODE, N_P);
    const Status failed = kernel_status(comp, "events");
    if (failed != OK) return failed;
    if (status != 0.0) return range_left(comp, status);
    comp->valuesOfContinuousStatesChanged = memcmp(before, M(y), sizeof before) != 0;
    comp->newDiscreteStatesNeeded = false;
    comp->nominalsOfContinuousStatesChanged = false;
    comp->terminateSimulation = false;
    comp->nextEventTimeDefined = false;
    M(row_stale) = true;
    comp->isDirtyValues = true;
    return OK;
}

/* After each of the importer's steps, as phact's RK4 after each of its own: would post_step
 * change a mode or a state here? Then the importer is asked for an event. */
Status completedIntegratorStep(ModelInstance *comp, bool *enterEventMode,
                               bool *terminateSimulation) {
    double y[N_Y], mode[N_MODE];
    memcpy(y, M(y), sizeof y);
    memcpy(mode, M(mode), sizeof mode);
    const double status = phact_post_step(comp->time, y, mode, M(p), N_Y, N_MODE, N_P);
    const Status failed = kernel_status(comp, "events");
    if (failed != OK) return failed;
    if (status != 0.0) return range_left(comp, status);
    *terminateSimulation = false;
    *enterEventMode = memcmp(y, M(y), sizeof y) != 0 || memcmp(mode, M(mode), sizeof mode) != 0;
    return OK;
}
