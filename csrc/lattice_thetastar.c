/* Lazy Theta* in C; see lattice_thetastar.h and planners/spec/thetastar.py.
 *
 * The two lattice searches are one translation unit: this file includes
 * lattice_astar.c, so Lazy Theta* uses the A*'s node table (blocks of g,
 * parent and closed bits behind a hash of block keys), its 4-ary heap, its
 * convergence phase (converge) and its path reconstruction (reconstruct)
 * themselves, not copies.  setup.py therefore compiles lattice_astar.c through
 * this file, never on its own.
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

/* Its set-up and clock checks mirror la_search's on purpose: the two loops differ in how a node
 * gets its parent (here the lazy line-of-sight step), and each keeps its own function so that
 * neither hot loop carries the other's branches. */
void lt_search(sc_world *w, const la_params *params, la_result *result, int (*poll)(void *), void *poll_arg)
{
    make_tables();
    memset(result, 0, sizeof(*result));
    search s = {w, params, result, now_s() + params->time_left_s, NULL, 0, 0};
    node_table t;
    heap open = {NULL, 0, 0};
    result->status = LA_NO_MEMORY;
    if (table_init(&t) < 0)
        goto done;
    long long start_block;
    int start_slot;
    split_key(pack(0, 0, 0), &start_block, &start_slot);
    int start_index = block_add(&t, start_block);
    if (start_index < 0)
        goto done;
    t.blocks[start_index].g[start_slot] = 0.0;
    int start = start_index * BLOCK_NODES + start_slot;
    long long counter = 0;
    if (heap_push(&open, ENTRY(params->weight * params->h_start, params->h_start, counter, start)) < 0)
        goto done;

    double targets[26 * 3];
    unsigned char valid[26];
    int fresh[26], fresh_block[26], fresh_slot[26];
    for (;;) {
        if (open.size == 0) {
            result->status = LA_INFEASIBLE;
            break;
        }
        if (result->expanded % CLOCK_EVERY == 0) {
            if (poll && poll(poll_arg)) {
                result->status = LA_INTERRUPTED;
                break;
            }
            if (now_s() > s.deadline) {
                result->status = LA_TIMEOUT;
                break;
            }
        }
        entry top = heap_pop(&open);
        int top_id = ENTRY_ID(top);
        block *home = &t.blocks[NODE_BLOCK(top_id)];
        unsigned long long bit = 1ULL << NODE_SLOT(top_id);
        if (home->closed & bit)
            continue;  /* a stale entry: this node was already expanded */
        home->closed |= bit;
        long long key = key_of(&t, top_id), i, j, k;
        index_of(key, &i, &j, &k);
        double point[3];
        point_of(params, i, j, k, point);
        if (!set_vertex(w, params, result, &t, top_id, i, j, k, point))
            continue;
        if (top.h <= params->convergence_radius) {
            int outcome = converge(&s, point, top.h);
            if (outcome < 0)
                break;
            if (outcome > 0) {
                if (reconstruct(&s, &t, top_id) < 0)
                    break;
                attach_tail(w, result, result->path_len - s.tail_len);
                result->status = LA_EXACT;
                break;
            }
        }
        result->expanded++;
        /* ComputeCost, path 2: successors get this node's parent (the start is its own) */
        int via = home->parent[NODE_SLOT(top_id)];
        if (via < 0)
            via = top_id;
        double g_via = t.blocks[NODE_BLOCK(via)].g[NODE_SLOT(via)];
        long long vi, vj, vk;
        index_of(key_of(&t, via), &vi, &vj, &vk);
        /* close-list check first: it is free, the geometric checks are not */
        int n_fresh = 0;
        for (int n = 0; n < 26; n++) {
            long long block_key;
            int slot;
            split_key(key + OFFSET[n], &block_key, &slot);
            int index = block_find(&t, block_key);
            if (index >= 0 && (t.blocks[index].closed >> slot) & 1ULL)
                continue;
            fresh[n_fresh] = n;
            fresh_block[n_fresh] = index;  /* -1: not created yet */
            fresh_slot[n_fresh] = slot;
            point_of(params, i + DIR[n][0], j + DIR[n][1], k + DIR[n][2], targets + 3 * n_fresh);
            n_fresh++;
        }
        if (!n_fresh)
            continue;
        sc_motions_from(w, point, targets, n_fresh, valid);
        result->point_checks += n_fresh;
        result->motion_checks += n_fresh;
        for (int f = 0; f < n_fresh; f++) {
            if (!valid[f])
                continue;
            int n = fresh[f];
            double g_next = g_via + lattice_distance(params, i + DIR[n][0] - vi, j + DIR[n][1] - vj,
                                                     k + DIR[n][2] - vk);
            int index = fresh_block[f], slot = fresh_slot[f];
            if (index < 0) {
                long long block_key;
                split_key(key + OFFSET[n], &block_key, &slot);
                /* an earlier successor of this node may have created the block since */
                if ((index = block_find(&t, block_key)) < 0 && (index = block_add(&t, block_key)) < 0)
                    goto done;
                fresh_block[f] = index;
            }
            block *b = &t.blocks[index];
            if (!(g_next < b->g[slot]))
                continue;
            b->g[slot] = g_next;
            b->parent[slot] = via;
            if (++counter > (long long)MAX_COUNTER)
                goto done;  /* 8.6e9 pushes: far beyond any search that fits in memory */
            result->generated++;
            double h = goal_distance(params, targets + 3 * f);
            if (heap_push(&open, ENTRY(g_next + params->weight * h, h, counter, index * BLOCK_NODES + slot)) < 0)
                goto done;
        }
    }
done:
    table_free(&t);
    free(open.items);
    free(s.tail);
}
