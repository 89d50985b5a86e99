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

/* LA_NO_MEMORY: malloc failed; LA_MEMORY_LIMIT: the search reached its memory cap (memory_limit_bytes) */
enum { LA_EXACT = 0, LA_TIMEOUT = 1, LA_INFEASIBLE = 2, LA_NO_MEMORY = -1, LA_INTERRUPTED = -2, LA_MEMORY_LIMIT = -4 };

/* Lattice indices stay within +-LA_INDEX_SPAN so that every packed key and every neighbour's key is
 * representable (21 bits per axis, biased by 2^20); la_params_error and dl_params_error enforce it. */
#define LA_INDEX_SPAN ((1LL << 20) - 3)
/* the memory cap's range, in MiB (and its default on the Python side: 2048) */
#define LA_MEMORY_MIN_MB 1.0
#define LA_MEMORY_MAX_MB 1048576.0
#define LA_WEIGHT_MAX 100.0

typedef struct {
    double start[3], goal[3];
    double step, weight;
    double convergence_radius;  /* h at or below which convergence is tried */
    double tolerance;        /* final goal distance */
    int convergence;         /* accurate-convergence phase on/off */
    double h_start;          /* |goal - start| as the caller computed it */
    double edge_cost[26];    /* step * |direction n|, as the caller computed them */
    double time_left_s;      /* budget left when the search starts */
    double memory_limit_bytes;  /* cap on what the search allocates (tables, heap, tail, path) */
} la_params;

typedef struct {
    int status;
    long long expanded, generated, convergence_steps;
    long long point_checks, motion_checks;   /* checks this search asked for */
    double *path;            /* (path_len, 3), malloc'd; NULL unless LA_EXACT */
    long long path_len;
    long long peak_bytes;    /* the most the search held at once (growths counted old + new) */
} la_result;

/* NULL when params are in range for a world with this arena (a ball or a box), else what is
 * wrong (a static string).  The ranges, with D the arena's diameter (2 radius; a box's diagonal):
 * start, goal finite; 0 < step <= D; 1 <= weight <= 100; 0 < tolerance, convergence_radius <= D;
 * h_start finite >= 0; edge costs finite > 0; time_left_s not NaN; memory cap 1 MiB to 1 TiB; every
 * lattice index the search can touch, max(reach, |goal - start| + convergence_radius) / step, within
 * LA_INDEX_SPAN, where reach is |start - centre| + radius (a box: the distance from the start to its
 * farthest corner). */
const char *la_params_error(const la_params *params, const sc_arena *arena);

/* Run one search.  poll(poll_arg) is called whenever the clock is read; a
 * nonzero answer stops the search with LA_INTERRUPTED (for Ctrl-C). */
void la_search(sc_world *w, const la_params *params, la_result *result,
               int (*poll)(void *), void *poll_arg);

#ifdef __cplusplus
}
#endif

#endif
