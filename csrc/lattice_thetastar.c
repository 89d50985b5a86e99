/* Lazy Theta* in C; see lattice_thetastar.h and planners/spec/thetastar.py.
 *
 * The two lattice searches are one translation unit: this file includes
 * lattice_astar.c, so Lazy Theta* uses the A*'s node table (blocks of g,
 * parent and closed bits behind a hash of block keys), its 4-ary heap, its
 * convergence phase (converge), its path reconstruction (reconstruct) and
 * its search loop (lattice_search) themselves, not copies: this file holds
 * only what Lazy Theta* does differently, the line-of-sight parent
 * (set_vertex) and the tail's joining (attach_tail).  setup.py therefore
 * compiles lattice_astar.c through this file, never on its own.
 */
#include "lattice_astar.c"

#include "lattice_thetastar.h"

/* |a - b| for lattice index differences (di, dj, dk): step * sqrt(di^2 + dj^2 + dk^2),
 * the integer sum exact, then one sqrt and one product, as the reference computes it */
static double lattice_distance(const la_params *p, long long di, long long dj, long long dk)
{
    return p->step * sqrt((double)(di * di + dj * dj + dk * dk));
}

/* Lazy Theta*'s SetVertex for node `id` at lattice index (i, j, k), position `point`:
 * 1 when its parent is in line of sight (or was replaced by the best closed
 * neighbour in line of sight), 0 when no closed neighbour is visible. */
static int set_vertex(sc_world *w, const la_params *params, la_result *result, node_table *t, int id,
                      long long i, long long j, long long k, const double point[3])
{
    block *home = &t->blocks[NODE_BLOCK(id)];
    int slot = NODE_SLOT(id);
    int via = home->parent[slot];
    if (via < 0)
        return 1;  /* the start is its own parent */
    long long vi, vj, vk;
    index_of(key_of(t, via), &vi, &vj, &vk);
    double from[3];
    point_of(params, vi, vj, vk, from);
    result->motion_checks++;
    if (sc_motion_valid(w, from, point))
        return 1;
    /* path 1: the closed neighbour in line of sight with the least g + edge cost */
    long long key = key_of(t, id);
    double targets[26 * 3];
    unsigned char visible[26];
    int neighbour[26], neighbour_id[26], count = 0;
    for (int n = 0; n < 26; n++) {
        long long block_key;
        int s;
        split_key(key + OFFSET[n], &block_key, &s);
        int index = block_find(t, block_key);
        if (index < 0 || !((t->blocks[index].closed >> s) & 1ULL))
            continue;
        neighbour[count] = n;
        neighbour_id[count] = index * BLOCK_NODES + s;
        point_of(params, i + DIR[n][0], j + DIR[n][1], k + DIR[n][2], targets + 3 * count);
        count++;
    }
    if (count) {
        sc_motions_from(w, point, targets, count, visible);
        result->motion_checks += count;
    }
    int best = -1;
    double best_g = INFINITY;
    for (int c = 0; c < count; c++) {
        if (!visible[c])
            continue;
        int other = neighbour_id[c];
        double g = t->blocks[NODE_BLOCK(other)].g[NODE_SLOT(other)] + params->edge_cost[neighbour[c]];
        if (g < best_g) {  /* the first of equals: direction order */
            best = other;
            best_g = g;
        }
    }
    if (best < 0)
        return 0;
    home->parent[slot] = best;
    home->g[slot] = best_g;
    return 1;
}

/* The convergence tail joins the path with Theta*'s path 2, checked at once (a chain has
 * nothing to defer): each tail point takes the parent of the point before it when the
 * segment from there passes, else that point itself.  Rows lattice.. of result->path are
 * the tail; the path is compacted in place. */
static void attach_tail(sc_world *w, la_result *result, long long lattice)
{
    double *path = result->path;
    long long kept = lattice;
    for (long long row = lattice; row < result->path_len; row++) {
        const double *q = path + 3 * row;
        if (kept >= 2) {
            result->motion_checks++;
            if (sc_motion_valid(w, path + 3 * (kept - 2), q)) {
                memmove(path + 3 * (kept - 1), q, 3 * sizeof(double));
                continue;
            }
        }
        memmove(path + 3 * kept, q, 3 * sizeof(double));
        kept++;
    }
    result->path_len = kept;
}

void lt_search(sc_world *w, const la_params *params, la_result *result, int (*poll)(void *), void *poll_arg)
{
    lattice_search(w, params, result, poll, poll_arg, 1);
}
