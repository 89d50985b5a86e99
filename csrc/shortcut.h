/* Exact, deterministic shortcutting of a valid path, in C.
 *
 * A step-for-step port of planners/spec/shortcut.py (the plain Python
 * specification): string pulling by exact line of sight, relaxation of each
 * interior vertex toward the point that makes its two segments shortest (the
 * nearest point of its chord, or the apex over the grown ball the chord goes
 * deepest into) with merges of neighbouring vertices, and refinement passes
 * that cut every corner as deep as the exact check allows.  Every new segment
 * is asked of the world's checker (sphere_checker.h) and counted; every
 * distance is sqrt((x*x + y*y) + z*z) and every sum runs left to right, as in
 * the specification, so both give the same path bit for bit.
 */
#ifndef SHORTCUT_H
#define SHORTCUT_H

#include "core_clock.h"
#include "sphere_checker.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    double tolerance;         /* MOVE_TOLERANCE times the boundary radius */
    double relax_resolution;  /* RELAX_RESOLUTION */
    int max_sweeps;           /* MAX_SWEEPS */
    int pass_sweeps;          /* PASS_SWEEPS */
    double min_sweep_gain;    /* MIN_SWEEP_GAIN */
    int cut_halvings;         /* CUT_HALVINGS */
    double corner_excess;     /* CORNER_EXCESS */
    int pull_window;          /* PULL_WINDOW */
    int max_passes;           /* MAX_PASSES */
    double min_pass_gain;     /* MIN_PASS_GAIN */
} sp_params;

/* NULL when params are in range, else what is wrong: tolerance and relax_resolution finite and > 0; the
 * gains and corner_excess finite and >= 0; max_sweeps, pass_sweeps, max_passes 0 to 1000; cut_halvings
 * 0 to 64; pull_window >= 1 (or -1: no window). */
const char *sp_params_error(const sp_params *params);

/* Shortcut path (n rows of 3, finite) in world w.  On success returns 0 and sets *out (malloc'd,
 * *out_n rows of 3); -1 when out of memory; CLOCK_TIMEOUT or CLOCK_INTERRUPTED when `clock` stopped
 * it (*out NULL: the caller keeps the path it had).  *motions gets the motion checks asked. */
int sp_shortcut(sc_world *w, const sp_params *params, const double *path, long long n, core_clock *clock,
                double **out, long long *out_n, long long *motions);

#ifdef __cplusplus
}
#endif

#endif
