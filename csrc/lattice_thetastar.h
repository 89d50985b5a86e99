/* Lazy Theta* (Nash, Koenig and Tovey, AAAI 2010) on the A*'s 26-connected lattice, in C.
 *
 * A step-for-step port of planners/spec/thetastar.py (the plain Python
 * search, which is the specification): the A*'s lattice, packed keys,
 * direction order, heap order, close list, exact motion checks and accurate
 * convergence phase, with any earlier node in exact line of sight as a
 * parent.  Successors inherit their parent's parent without a check (path 2);
 * on expansion the segment parent -> node is checked exactly and, when it is
 * blocked, the node takes the best closed neighbour in line of sight (the
 * SetVertex of Nash et al.).  The convergence tail joins the path the same
 * way, each point taking its predecessor's parent when the segment from there
 * passes.  The node table, the open list, the convergence phase and the path
 * reconstruction are the A*'s own (lattice_astar.c), and so are the parameter
 * and result structures.
 */
#ifndef LATTICE_THETASTAR_H
#define LATTICE_THETASTAR_H

#include "lattice_astar.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Run one search; the same parameters, results and poll contract as la_search.
 * params->edge_cost[n] is the cost of the lattice move n (SetVertex's path 1). */
void lt_search(sc_world *w, const la_params *params, la_result *result,
               int (*poll)(void *), void *poll_arg);

#ifdef __cplusplus
}
#endif

#endif
