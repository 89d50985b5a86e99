/* The paper's modified A* on the 26-connected lattice, in C.
 *
 * A line-for-line port of planners/spec/astar.py (the plain Python
 * search, which is the specification): same lattice (start + step*(i,j,k),
 * packed integer keys), same 26 directions in the same order, same heap order
 * (f, then h, then push counter), same close list, same accurate-convergence
 * phase, same exact motion check of every edge, same counters and statuses.
 * Nodes are created only when first reached (an open-addressing hash table
 * keyed by the packed lattice key), so work and memory grow with the search,
 * never with the arena.
 */
#ifndef LATTICE_ASTAR_H
#define LATTICE_ASTAR_H

#include "sphere_checker.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { LA_EXACT = 0, LA_TIMEOUT = 1, LA_INFEASIBLE = 2, LA_NO_MEMORY = -1, LA_INTERRUPTED = -2 };

typedef struct {
    double start[3], goal[3];
    double step, weight;
    double convergence_radius;  /* h at or below which convergence is tried */
    double tolerance;        /* final goal distance */
    int convergence;         /* accurate-convergence phase on/off */
    double h_start;          /* |goal - start| as the caller computed it */
    double edge_cost[26];    /* step * |direction n|, as the caller computed them */
    double time_left_s;      /* budget left when the search starts */
} la_params;

typedef struct {
    int status;
    long long expanded, generated, convergence_steps;
    long long point_checks, motion_checks;   /* checks this search asked for */
    double *path;            /* (path_len, 3), malloc'd; NULL unless LA_EXACT */
    long long path_len;
} la_result;

/* Run one search.  poll(poll_arg) is called whenever the clock is read; a
 * nonzero answer stops the search with LA_INTERRUPTED (for Ctrl-C). */
void la_search(sc_world *w, const la_params *params, la_result *result,
               int (*poll)(void *), void *poll_arg);

#ifdef __cplusplus
}
#endif

#endif
