/* The C entry points of phact's compiled system (phact.fmu.machine_code emits them as one
 * object file: numba cfuncs over flat buffers of doubles). Sizes are counts of doubles. */
#ifndef phact_kernels_h
#define phact_kernels_h

#include <stdint.h>

/* n_steps RK4 steps of dt from (t0, y), with event location, as phact simulate steps; rows
 * at t0 and at the end (where a failed run stopped) into out (2 x n_out); returns the steps
 * done (fewer than n_steps: the run left its physical range). plan (n_plan): the linear
 * plan of phact.engine.exponential with the step it was made for appended. */
int64_t phact_advance(double *y, double *mode, double *p, double *plan, double t0,
                      double dt, int64_t n_steps, double *out, double *work, int64_t n_y,
                      int64_t n_mode, int64_t n_p, int64_t n_out, int64_t n_plan);

/* Every state's rate at (t, y) into dy: the system's rhs. */
void phact_derivatives(double t, double *y, double *mode, double *p, double *dy, int64_t n_y,
                       int64_t n_mode, int64_t n_p);

/* The guard functions whose sign change calls for an event into g (n_g of them). */
void phact_guards(double t, double *y, double *mode, double *p, double *g, int64_t n_y,
                  int64_t n_mode, int64_t n_p, int64_t n_g);

/* The discrete events at (t, y) applied to mode (and y); returns the status, 0 = ok. */
double phact_post_step(double t, double *y, double *mode, double *p, int64_t n_y,
                       int64_t n_mode, int64_t n_p);

/* One recorded row (time, states, current, command, forces) at (t, y) into row. */
void phact_output_row(double t, double *y, double *mode, double *p, double *row,
                      double *scratch, int64_t n_y, int64_t n_mode, int64_t n_p,
                      int64_t n_out);

/* Raised (non-zero) by the stand-ins of numba_stand_ins.c when a kernel took an error path;
 * the caller reads and clears it after each call. */
extern _Thread_local int phact_kernel_failed;

#endif
