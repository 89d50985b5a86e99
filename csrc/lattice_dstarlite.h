/* D* Lite (Koenig and Likhachev, AAAI 2002, optimized version) on the A*'s 26-connected lattice, in C.
 *
 * A step-for-step port of planners/spec/dstarlite.py (the plain Python
 * search, which is the specification): the lattice anchored at the original
 * start (anchor + step*(i,j,k), the A*'s packed keys and direction order), a
 * backward search from a virtual goal joined to the valid lattice nodes
 * within the convergence radius of the goal (at their distance to the goal),
 * kept between calls.  Each call plans from the robot's lattice node on the
 * known world (the checker `world` answers for); the obstacles that became
 * known since the last call come with a checker of their own (`delta`), which
 * clears the kept edges they block before the search is repaired.  The node
 * table, the open list and the convergence phase are the A*'s own
 * (lattice_astar.c, included through lattice_thetastar.c), as are the status
 * codes.
 */
#ifndef LATTICE_DSTARLITE_H
#define LATTICE_DSTARLITE_H

#include "lattice_astar.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { DL_BROKEN = -3 };  /* no path could be followed from the robot's node (never expected) */

/* dl_replan's statuses are the lattice ones (LA_EXACT ... LA_MEMORY_LIMIT) and DL_BROKEN.  A call that
 * stops in its main loop (time, Ctrl-C) keeps the repaired search for the next call; one that stops
 * while initialising or updating for new obstacles, or that reaches the memory cap, releases it, and
 * the next call starts over on the world it is given. */

typedef struct {
    double anchor[3], goal[3];
    double step, tolerance, convergence_radius;
    double edge_cost[26];    /* step * |direction n|, as the caller computed them */
    double memory_limit_bytes;  /* cap on what the kept search holds (node table, queue, lists, tail) */
} dl_params;

typedef struct {
    int status;                                   /* LA_EXACT, LA_TIMEOUT, LA_INFEASIBLE, or < 0 */
    long long point_checks, motion_checks;        /* asked of `world` in this call */
    long long delta_point_checks, delta_motion_checks;  /* asked of `delta` in this call */
    double *path;            /* (path_len, 3), malloc'd; NULL unless LA_EXACT */
    long long path_len, lattice_count;
    long long peak_bytes;    /* the most the search has held at once, since dl_new */
} dl_result;

typedef struct dl_search dl_search;

/* NULL when params are in range (see la_params_error: the same ranges, anchor for start), else what is
 * wrong; dl_arena_error: the ranges that depend on the arena (boundary centre and radius), checked by
 * every dl_replan caller before the call. */
const char *dl_params_error(const dl_params *params);
const char *dl_arena_error(const dl_search *search, const sc_arena *arena);

/* A new search (NULL when out of memory); dl_free releases it. */
dl_search *dl_new(const dl_params *params);
void dl_free(dl_search *search);

/* Counters since dl_new: expansions, queue pushes, convergence steps. */
void dl_counts(const dl_search *search, long long *expanded, long long *generated, long long *convergence_steps);

/* Bytes the search holds now and the most it has held at once. */
void dl_memory(const dl_search *search, long long *held, long long *peak);

/* Plan from lattice node `start` (lattice index).  delta: NULL, or the new obstacles' checker, with their
 * n_new centres (n_new * 3) and grown radii.  poll(poll_arg) is called whenever the clock is read; a
 * nonzero answer stops the call with LA_INTERRUPTED. */
void dl_replan(dl_search *search, sc_world *world, sc_world *delta, const double *centers, const double *grown,
               int n_new, const long long start[3], double time_left_s, dl_result *result,
               int (*poll)(void *), void *poll_arg);

#ifdef __cplusplus
}
#endif

#endif
