/* D* Lite in C; see lattice_dstarlite.h and planners/spec/dstarlite.py.
 *
 * The three lattice searches are one translation unit: this file includes
 * lattice_thetastar.c, which includes lattice_astar.c, so D* Lite uses the
 * A*'s node table (blocks behind a hash of block keys) and its per-slot
 * neighbour tables to name its nodes, its 4-ary heap's entries and order (keys
 * (k1, k2) in the entries' f and h, the push counter deciding the rest), its
 * convergence phase (converge) and its point and key arithmetic, not copies.  What happens when obstacles become known is in
 * lattice_dstarlite_update.c, included below.  setup.py therefore compiles
 * this file, and none of the others on its own.
 *
 * The specification's dictionaries become a block of D* Lite data beside each
 * block of the node table (same index): g, rhs, the position of a node's
 * queue entry (-1: not queued), its edge mask and flags.  A node is in
 * the specification's rhs dictionary when F_TOUCHED is set, in its mask
 * dictionary when F_CHECKED is.  Every iteration over a dictionary in the
 * specification is over sorted packed keys here too.
 */
#include "lattice_thetastar.c"

#include "lattice_dstarlite.h"

#define F_TOUCHED 1u
#define F_CHECKED 2u
#define F_REGION 4u
#define F_REGION_VALID 8u
#define F_TAIL_FAILED 16u
/* the specification's HEURISTIC_SCALE, NEAR_MARGIN and TAIL_REACH */
#define HEURISTIC_SCALE (1.0 - 1e-9)
#define NEAR_MARGIN 1e-6
#define BP_GOAL (-1)
#define BP_NONE (-2)

typedef struct {
    double g, rhs;
    int at;             /* its queue entry's position in the heap, -1 when not queued */
    unsigned int mask;  /* valid edges, bit n for direction n (F_CHECKED: known) */
    unsigned char flags;
    signed char bp;     /* where rhs comes from: a direction, BP_GOAL or BP_NONE */
} dl_node;

typedef struct {
    dl_node node[BLOCK_NODES];  /* one node's data together: one cache line */
} dl_block;

typedef struct {
    long long *items;
    long long len, capacity;
} key_list;


struct dl_search {
    dl_params p;
    la_params lp;        /* what the A*'s helpers read: start = anchor, goal, step, tolerance */
    node_table table;
    dl_block *data;      /* data[b] belongs to table.blocks[b] */
    int data_capacity;
    heap open;
    long long counter;
    double km;
    long long s_start, s_last;  /* packed keys; s_start < 0 before the first call */
    long long start_index[3];   /* s_start's lattice index, for the keys' heuristic */
    double move_cost[3];        /* an axis move, a face diagonal, a cube diagonal (edge_cost 12, 9, 0) */
    key_list region;     /* lattice nodes within the convergence radius, in key order */
    long long touched;
    long long expanded, generated, convergence_steps;
    la_memory mem;       /* everything above is allocated within this cap */
    /* the call in progress */
    sc_world *world;
    la_result scratch;   /* checks asked of `world` (converge adds to it too) */
    search conv;         /* converge()'s view: world, lp, scratch, clock, memory, tail buffer */
    core_clock *clock;
    unsigned long long ticks;  /* for clock_every */
    long long delta_points, delta_motions;
};

static double INF_ = INFINITY;

/* a full list of `size`-byte items grown (doubled, within the cap): the items, or NULL (*capacity unchanged) */
static void *list_grow(la_memory *m, void *items, long long *capacity, size_t size)
{
    long long grown = *capacity ? 2 * *capacity : 256;
    void *more = mem_grow(m, items, (size_t)*capacity * size, (size_t)grown * size);
    if (more)
        *capacity = grown;
    return more;
}

static int keys_push(dl_search *s, key_list *list, long long key)
{
    if (list->len == list->capacity) {
        long long *items = (long long *)list_grow(&s->mem, list->items, &list->capacity, sizeof(long long));
        if (!items)
            return -1;
        list->items = items;
    }
    list->items[list->len++] = key;
    return 0;
}

static void keys_free(dl_search *s, key_list *list)
{
    mem_free(&s->mem, list->items, (size_t)list->capacity * sizeof(long long));
    list->items = NULL;
    list->len = list->capacity = 0;
}

/* ------------------------------------------------------------------ nodes */

#define NODE(s, id) (&(s)->data[NODE_BLOCK(id)].node[NODE_SLOT(id)])

static int find_node(dl_search *s, long long key)
{
    long long block_key;
    int slot;
    split_key(key, &block_key, &slot);
    int index = block_find(&s->table, block_key);
    return index < 0 ? -1 : index * BLOCK_NODES + slot;
}

/* the node of `key`, its block (and D* Lite data) created if need be; -1 when out of memory */
static int make_node(dl_search *s, long long key)
{
    long long block_key;
    int slot;
    split_key(key, &block_key, &slot);
    int index = block_find(&s->table, block_key);
    if (index < 0) {
        if ((index = block_add(&s->table, block_key)) < 0)
            return -1;
        if (index >= s->data_capacity) {
            int capacity = s->table.capacity;
            dl_block *data = (dl_block *)mem_grow(&s->mem, s->data, (size_t)s->data_capacity * sizeof(dl_block),
                                                  (size_t)capacity * sizeof(dl_block));
            if (!data)
                return -1;
            s->data = data;
            s->data_capacity = capacity;
        }
        dl_block *d = &s->data[index];
        for (int n = 0; n < BLOCK_NODES; n++) {
            d->node[n] = (dl_node){INF_, INF_, -1, 0u, 0u, BP_NONE};
        }
    }
    return index * BLOCK_NODES + slot;
}

/* the specification's touch(): the node exists with an rhs (+inf until set) */
static int touch(dl_search *s, long long key)
{
    int id = make_node(s, key);
    if (id < 0)
        return -1;
    dl_node *d = NODE(s, id);
    if (!(d->flags & F_TOUCHED)) {
        d->flags |= F_TOUCHED;
        s->touched++;
    }
    return id;
}

static void point_of_key(const dl_search *s, long long key, double out[3])
{
    long long i, j, k;
    index_of(key, &i, &j, &k);
    point_of(&s->lp, i, j, k, out);
}

/* the free lattice's distance for index differences (di, dj, dk), shrunk by HEURISTIC_SCALE: with the
 * absolute differences sorted x >= y >= z, z cube diagonals, y - z face diagonals and x - y axis moves */
static double lattice_metric(const dl_search *s, long long di, long long dj, long long dk)
{
    long long x = di < 0 ? -di : di, y = dj < 0 ? -dj : dj, z = dk < 0 ? -dk : dk, t;
    if (x < y) { t = x; x = y; y = t; }
    if (y < z) { t = y; y = z; z = t; }
    if (x < y) { t = x; x = y; y = t; }
    return ((s->move_cost[2] * (double)z + s->move_cost[1] * (double)(y - z)) + s->move_cost[0] * (double)(x - y))
           * HEURISTIC_SCALE;
}

static double heuristic(const dl_search *s, long long a, long long b)
{
    long long ai, aj, ak, bi, bj, bk;
    index_of(a, &ai, &aj, &ak);
    index_of(b, &bi, &bj, &bk);
    return lattice_metric(s, ai - bi, aj - bj, ak - bk);
}

/* ------------------------------------------------------------------ the queue */

static int key_less(double a1, double a2, double b1, double b2)
{
    return a1 < b1 || (a1 == b1 && a2 < b2);
}

static void set_start(dl_search *s, long long start)
{
    s->s_start = start;
    index_of(start, &s->start_index[0], &s->start_index[1], &s->start_index[2]);
}

static void calc_key(dl_search *s, int id, long long key, double *k1, double *k2)
{
    const dl_node *d = NODE(s, id);
    double g = d->g, rhs = d->rhs;
    double m = rhs < g ? rhs : g;
    long long i, j, k;
    index_of(key, &i, &j, &k);  /* heuristic(s_start, key), with s_start's index at hand */
    *k1 = (m + lattice_metric(s, s->start_index[0] - i, s->start_index[1] - j, s->start_index[2] - k)) + s->km;
    *k2 = m;
}

/* The queue holds one entry per queued node, its position in the node's `at`: a node whose key
 * changes has its entry replaced in place (the new key, the new push's counter) and moved up or
 * down, and a node taken off the queue has its entry removed, where the specification's heapq
 * pushes a second entry and drops the first as stale when it surfaces.  The queued entries and their
 * keys are the same in both and their order is total (the push counter decides every tie), so the
 * least one is the same: the same nodes come out in the same order, without the stale ones. */

static ALWAYS_INLINE void queue_place(dl_search *s, size_t i, entry e)
{
    s->open.items[i] = e;
    NODE(s, ENTRY_ID(e))->at = (int)i;
}

static void queue_up(dl_search *s, size_t i, entry e)
{
    entry *items = s->open.items;
    while (i > 0) {
        size_t up = (i - 1) / 4;
        if (!before(&e, &items[up]))
            break;
        queue_place(s, i, items[up]);
        i = up;
    }
    queue_place(s, i, e);
}

static void queue_down(dl_search *s, size_t i, entry e)
{
    entry *items = s->open.items;
    size_t n = s->open.size;
    for (;;) {
        size_t first = 4 * i + 1;
        if (first >= n)
            break;
        size_t best = first, end = first + 4 < n ? first + 4 : n;
        for (size_t child = first + 1; child < end; child++)
            if (before(&items[child], &items[best]))
                best = child;
        if (!before(&items[best], &e))
            break;
        queue_place(s, i, items[best]);
        i = best;
    }
    queue_place(s, i, e);
}

/* entry e at position i, where an entry stood (or the last, new one): moved up or down to its place */
static void queue_settle(dl_search *s, size_t i, entry e)
{
    if (i > 0 && before(&e, &s->open.items[(i - 1) / 4]))
        queue_up(s, i, e);
    else
        queue_down(s, i, e);
}

static int push(dl_search *s, int id, double k1, double k2)
{
    if (++s->counter > (long long)MAX_COUNTER)
        return -1;
    s->generated++;
    entry e = ENTRY(k1, k2, s->counter, id);
    dl_node *d = NODE(s, id);
    if (d->at >= 0) {
        queue_settle(s, (size_t)d->at, e);
        return 0;
    }
    heap *q = &s->open;
    if (q->size == q->capacity) {
        size_t capacity = q->capacity ? 2 * q->capacity : 1024;
        entry *items = (entry *)mem_grow(q->mem, q->items, q->capacity * sizeof(entry), capacity * sizeof(entry));
        if (!items)
            return -1;
        q->items = items;
        q->capacity = capacity;
    }
    queue_up(s, q->size++, e);
    return 0;
}

/* node `id`'s entry taken off the queue */
static void dequeue(dl_search *s, int id)
{
    dl_node *d = NODE(s, id);
    size_t i = (size_t)d->at;
    d->at = -1;
    entry last = s->open.items[--s->open.size];
    if (i < s->open.size)
        queue_settle(s, i, last);
}

/* the entry with the least key: 1 (in *top), or 0 when the queue is empty */
static int top(dl_search *s, entry *out)
{
    if (!s->open.size)
        return 0;
    *out = s->open.items[0];
    return 1;
}

static int update_vertex(dl_search *s, int id, long long key)
{
    dl_node *d = NODE(s, id);
    if (d->g != d->rhs) {
        double k1, k2;
        calc_key(s, id, key, &k1, &k2);
        if (d->at >= 0 && s->open.items[d->at].f == k1 && s->open.items[d->at].h == k2)
            return 0;  /* queued with this very key already */
        return push(s, id, k1, k2);
    }
    if (d->at >= 0)
        dequeue(s, id);
    return 0;
}

/* ------------------------------------------------------------------ edges and rhs */

/* the specification's touch() of a neighbour whose id neighbour_ids found (or -1: create it) */
static int touch_at(dl_search *s, int id, long long key)
{
    if (id < 0)
        return touch(s, key);
    dl_node *d = NODE(s, id);
    if (!(d->flags & F_TOUCHED)) {
        d->flags |= F_TOUCHED;
        s->touched++;
    }
    return id;
}

/* the node ids of `key`'s 26 neighbours (-1 for a node whose block does not exist) through the A*'s
 * per-slot tables, each of the at most 8 blocks they lie in looked up once; the node's own id (-1:
 * its block does not exist) is returned, its block being one of them */
static int neighbour_ids(dl_search *s, long long key, int ids[26])
{
    long long block_key;
    int slot;
    split_key(key, &block_key, &slot);
    int near[27];
    for (int c = 0; c < NEAR_CODE_COUNT[slot]; c++) {
        int code = NEAR_CODES[slot][c];
        near[code] = block_find(&s->table, block_key + BLOCK_OFFSET[code]);
    }
    const unsigned char *near_slot = NEAR_SLOT[slot], *near_block = NEAR_BLOCK[slot];
    for (int n = 0; n < 26; n++) {
        int b = near[near_block[n]];
        ids[n] = b < 0 ? -1 : b * BLOCK_NODES + near_slot[n];
    }
    return near[13] < 0 ? -1 : near[13] * BLOCK_NODES + slot;  /* 13: the own block, every slot has a neighbour in it */
}

/* the valid edges of `key` as a bit mask, checked once, and its neighbours' ids (neighbour_ids);
 * the node's id (touched), or -1 when out of memory */
static int edges(dl_search *s, long long key, unsigned int *out, int ids[26])
{
    int id = neighbour_ids(s, key, ids);
    if (id >= 0 && (NODE(s, id)->flags & F_CHECKED)) {
        *out = NODE(s, id)->mask;
        return id;
    }
    unsigned int bits = 0;
    int unknown[26], n_unknown = 0;
    double targets[26 * 3];
    long long i, j, k;
    index_of(key, &i, &j, &k);
    /* the neighbours' coordinates along each axis, start + step * index as point_of computes them */
    double along[3][3];
    for (int a = 0; a < 3; a++) {
        along[0][a] = s->lp.start[0] + s->lp.step * (double)(i + a - 1);
        along[1][a] = s->lp.start[1] + s->lp.step * (double)(j + a - 1);
        along[2][a] = s->lp.start[2] + s->lp.step * (double)(k + a - 1);
    }
    for (int n = 0; n < 26; n++) {
        int other = ids[n];
        if (other < 0 || !(NODE(s, other)->flags & F_CHECKED)) {
            double *q = targets + 3 * n_unknown;
            q[0] = along[0][DIR[n][0] + 1];
            q[1] = along[1][DIR[n][1] + 1];
            q[2] = along[2][DIR[n][2] + 1];
            unknown[n_unknown++] = n;
        } else if ((NODE(s, other)->mask >> (25 - n)) & 1u) {
            bits |= 1u << n;
        }
    }
    if (n_unknown) {
        double point[3] = {along[0][1], along[1][1], along[2][1]};
        unsigned char valid[26];
        double lo[3], hi[3], reach2;
        along_box(along, point, lo, hi, &reach2);
        sc_motions_within(s->world, point, targets, n_unknown, lo, hi, reach2, valid);
        s->scratch.point_checks += n_unknown;
        s->scratch.motion_checks += n_unknown;
        for (int slot = 0; slot < n_unknown; slot++)
            if (valid[slot])
                bits |= 1u << unknown[slot];
    }
    if ((id = touch_at(s, id, key)) < 0)
        return -1;
    NODE(s, id)->mask = bits;
    NODE(s, id)->flags |= F_CHECKED;
    *out = bits;
    return id;
}

/* g of the neighbour with id `id` (-1: no node, +inf) */
static double g_at(const dl_search *s, int id)
{
    return id < 0 ? INF_ : NODE(s, id)->g;
}

/* the goal's cost at node `id` (its key `key`): its distance to the goal when it is a valid goal
 * node whose tail has not failed, else +inf */
static double goal_cost(dl_search *s, int id, long long key)
{
    unsigned char flags = NODE(s, id)->flags;
    if (!(flags & F_REGION_VALID) || (flags & F_TAIL_FAILED))
        return INF_;
    double point[3];
    point_of_key(s, key, point);
    return goal_distance(&s->lp, point);
}

/* min(goal cost, min over valid edges of cost + g(neighbour)) at `key` in *cost, and where it comes from
 * in *direction (-1: the goal, else the first direction of equals); the node's id (touched), or -1
 * when out of memory.  edges() first: it touches the node, and changes none of the flags goal_cost reads */
static int best_successor(dl_search *s, long long key, double *cost, int *direction)
{
    unsigned int bits;
    int ids[26];
    int id = edges(s, key, &bits, ids);
    if (id < 0)
        return -1;
    double best = goal_cost(s, id, key);
    int where = -1;
    for (int n = 0; n < 26; n++)
        if ((bits >> n) & 1u) {
            double through = s->p.edge_cost[n] + g_at(s, ids[n]);
            if (through < best) {
                best = through;
                where = n;
            }
        }
    *cost = best;
    *direction = where;
    return id;
}

/* the specification's recompute(): rhs = min(goal cost, min over valid edges of cost + g(neighbour)) and
 * the back pointer to where it came from; the node's id, or -1 when out of memory */
static int recompute(dl_search *s, long long key)
{
    double best;
    int where;
    int id = best_successor(s, key, &best, &where);
    if (id < 0)
        return -1;
    dl_node *d = NODE(s, id);
    d->rhs = best;
    d->bp = (signed char)(best < INF_ ? (where < 0 ? BP_GOAL : where) : BP_NONE);
    return id;
}

/* ------------------------------------------------------------------ the search */

/* the goal region and its sources: 0, -1 no memory, or 1 stopped by the clock (the caller then starts over) */
static int initialize(dl_search *s, long long start)
{
    set_start(s, start);
    s->s_last = start;
    long long lo[3], hi[3];
    for (int axis = 0; axis < 3; axis++) {
        double offset = s->p.goal[axis] - s->p.anchor[axis];
        lo[axis] = (long long)floor((offset - s->p.convergence_radius) / s->p.step) - 1;
        hi[axis] = (long long)ceil((offset + s->p.convergence_radius) / s->p.step) + 1;
    }
    for (long long i = lo[0]; i <= hi[0]; i++)
        for (long long j = lo[1]; j <= hi[1]; j++)
            for (long long k = lo[2]; k <= hi[2]; k++) {
                if (clock_every(s->clock, &s->ticks, 4096))
                    return 1;
                long long key = pack(i, j, k);
                double point[3];
                point_of(&s->lp, i, j, k, point);
                double h = goal_distance(&s->lp, point);
                if (!(h <= s->p.convergence_radius))
                    continue;
                if (keys_push(s, &s->region, key) < 0)
                    return -1;
                int valid = sc_point_valid(s->world, point);
                s->scratch.point_checks++;
                int id = touch(s, key);
                if (id < 0)
                    return -1;
                NODE(s, id)->flags |= F_REGION | (valid ? F_REGION_VALID : 0u);
                if (valid) {
                    NODE(s, id)->rhs = h;
                    NODE(s, id)->bp = BP_GOAL;
                    double k1, k2;
                    calc_key(s, id, key, &k1, &k2);
                    if (push(s, id, k1, k2) < 0)
                        return -1;
                }
            }
    return 0;
}

/* Figure 4's ComputeShortestPath: 1 done, 0 stopped by the clock, -1 no memory, DL_BROKEN */
static int compute_shortest_path(dl_search *s)
{
    long long loops = 0;
    long long start = s->s_start;
    int start_id = find_node(s, start);  /* touched before the search: ids never move */
    for (;;) {
        if (loops % CLOCK_EVERY == 0 && clock_stop(s->clock))
            return 0;
        loops++;
        entry e;
        int have = top(s, &e);
        double t1 = have ? e.f : INF_, t2 = have ? e.h : INF_;
        double s1, s2;
        calc_key(s, start_id, start, &s1, &s2);
        const dl_node *sd = NODE(s, start_id);
        if (!(key_less(t1, t2, s1, s2) || sd->rhs > sd->g))
            return 1;
        if (!have)
            return DL_BROKEN;
        int u = ENTRY_ID(e);
        long long key = key_of(&s->table, u);
        double n1, n2;
        calc_key(s, u, key, &n1, &n2);
        if (key_less(t1, t2, n1, n2)) {
            if (push(s, u, n1, n2) < 0)
                return -1;
            continue;
        }
        double g_u = NODE(s, u)->g, rhs_u = NODE(s, u)->rhs;
        s->expanded++;
        /* lowered (g > rhs): u takes its rhs, and each neighbour may take a path through it; else u's
         * g becomes +inf, and each neighbour whose rhs came from u recomputes it, then u itself */
        int lowered = g_u > rhs_u;
        if (lowered) {
            NODE(s, u)->g = rhs_u;
            dequeue(s, u);
        } else {
            NODE(s, u)->g = INF_;
        }
        unsigned int bits;
        int ids[26];
        if (edges(s, key, &bits, ids) < 0)
            return -1;
        for (int n = 0; n < 26; n++) {
            if (!((bits >> n) & 1u))
                continue;
            long long other = key + OFFSET[n];
            int id = touch_at(s, ids[n], other);
            if (id < 0)
                return -1;
            if (lowered) {
                double cost = s->p.edge_cost[n] + rhs_u;
                if (cost < NODE(s, id)->rhs) {
                    NODE(s, id)->rhs = cost;
                    NODE(s, id)->bp = (signed char)(25 - n);
                    if (update_vertex(s, id, other) < 0)
                        return -1;
                }
            } else if (NODE(s, id)->bp == 25 - n) {  /* its rhs came from u */
                double before = NODE(s, id)->rhs;
                if (recompute(s, other) < 0)
                    return -1;
                if (NODE(s, id)->rhs != before && update_vertex(s, id, other) < 0)
                    return -1;
            }
        }
        if (!lowered && update_vertex(s, u, key) < 0)
            return -1;
    }
}

/* ------------------------------------------------------------------ new obstacles (a file of its own) */

#include "lattice_dstarlite_update.c"

/* follow the least c + g from the robot's node to a goal node: 1 (keys in *path, its last the goal
 * node), 0 when no path can be followed, -1 no memory, 2 stopped by the clock */
static int extract(dl_search *s, key_list *path)
{
    long long key = s->s_start;
    long long limit = s->touched + 1;
    path->len = 0;
    if (keys_push(s, path, key) < 0)
        return -1;
    for (;;) {
        if (clock_every(s->clock, &s->ticks, 64))
            return 2;
        double best_cost;
        int best;
        if (best_successor(s, key, &best_cost, &best) < 0)
            return -1;
        if (best_cost == INF_ || path->len > limit)
            return 0;
        if (best < 0)
            return 1;
        key += OFFSET[best];
        if (keys_push(s, path, key) < 0)
            return -1;
    }
}

const char *dl_params_error(const dl_params *p)
{
    if (!finite3(p->anchor) || !finite3(p->goal))
        return "anchor and goal must be finite";
    return lattice_error(p->step, p->tolerance, p->convergence_radius, p->edge_cost, p->memory_limit_bytes);
}

const char *dl_arena_error(const dl_search *s, const sc_arena *arena)
{
    const char *error = arena_error(s->p.step, s->p.tolerance, s->p.convergence_radius, arena);
    return error ? error : span_error(s->p.anchor, s->p.goal, s->p.step, s->p.convergence_radius, arena);
}

dl_search *dl_new(const dl_params *params)
{
    make_tables();
    dl_search *s = (dl_search *)calloc(1, sizeof(dl_search));
    if (!s)
        return NULL;
    s->p = *params;
    s->move_cost[0] = params->edge_cost[12];
    s->move_cost[1] = params->edge_cost[9];
    s->move_cost[2] = params->edge_cost[0];
    memcpy(s->lp.start, params->anchor, sizeof(s->lp.start));
    memcpy(s->lp.goal, params->goal, sizeof(s->lp.goal));
    s->lp.step = params->step;
    s->lp.tolerance = params->tolerance;
    s->s_start = s->s_last = -1;
    s->mem = memory_cap(params->memory_limit_bytes);
    s->open.mem = &s->mem;
    s->conv.mem = &s->mem;
    if (table_init(&s->table, &s->mem) < 0) {
        table_free(&s->table);
        free(s);
        return NULL;
    }
    return s;
}

/* everything the search holds, released (the counters since dl_new stay) */
static void release(dl_search *s)
{
    table_free(&s->table);
    mem_free(&s->mem, s->data, (size_t)s->data_capacity * sizeof(dl_block));
    s->data = NULL;
    s->data_capacity = 0;
    heap_free(&s->open);
    keys_free(s, &s->region);
    tail_free(&s->conv);
}

/* Back to the state of dl_new: the next call initialises again, on the world it is given.  Used
 * when a call stops where the kept search would not be consistent (initialisation or the new
 * obstacles' update cut short, or the memory cap reached). */
static int start_over(dl_search *s)
{
    release(s);
    s->s_start = s->s_last = -1;
    s->km = 0.0;
    s->counter = s->touched = 0;
    s->mem.reached = 0;
    return table_init(&s->table, &s->mem);
}

void dl_free(dl_search *s)
{
    if (!s)
        return;
    release(s);
    free(s);
}

void dl_counts(const dl_search *s, long long *expanded, long long *generated, long long *convergence_steps)
{
    *expanded = s->expanded;
    *generated = s->generated;
    *convergence_steps = s->convergence_steps;
}

void dl_memory(const dl_search *s, long long *held, long long *peak)
{
    *held = (long long)s->mem.used;
    *peak = (long long)s->mem.peak;
}

void dl_replan(dl_search *s, sc_world *world, sc_world *delta, const double *centers, const double *grown, int n_new,
               const long long start_index[3], double time_left_s, dl_result *result, int (*poll)(void *),
               void *poll_arg)
{
    make_tables();
    memset(result, 0, sizeof(*result));
    result->status = LA_NO_MEMORY;
    memset(&s->scratch, 0, sizeof(s->scratch));
    s->delta_points = s->delta_motions = 0;
    s->world = world;
    core_clock clock = clock_for(time_left_s, poll, poll_arg);
    s->clock = &clock;
    s->ticks = 0;
    s->conv.world = world;
    s->conv.params = &s->lp;
    s->conv.result = &s->scratch;
    s->conv.clock = &clock;
    int kept = 0;  /* 1 once the search is consistent again, whatever stops the call */
    key_list path = {NULL, 0, 0};
    long long start = pack(start_index[0], start_index[1], start_index[2]);
    if (s->s_start < 0) {
        if (initialize(s, start) != 0)
            goto done;
    } else {
        if (start != s->s_last) {
            s->km += heuristic(s, s->s_last, start);
            s->s_last = start;
        }
        set_start(s, start);
        if (delta && obstacles_appeared(s, delta, centers, grown, n_new) != 0)
            goto done;
    }
    if (touch(s, start) < 0)
        goto done;
    kept = 1;
    for (;;) {
        int outcome = compute_shortest_path(s);
        if (outcome == 0 || outcome == DL_BROKEN) {
            result->status = outcome == 0 ? LA_TIMEOUT : DL_BROKEN;  /* the clock's reason overrides LA_TIMEOUT */
            break;
        }
        if (outcome < 0)
            break;
        int start_id = find_node(s, start);
        if (NODE(s, start_id)->rhs == INF_) {
            result->status = LA_INFEASIBLE;
            break;
        }
        int found = extract(s, &path);
        if (found < 0 || found == 2)
            break;
        if (found == 0) {
            result->status = DL_BROKEN;
            break;
        }
        long long end = path.items[path.len - 1];
        double point[3];
        point_of_key(s, end, point);
        int tail = converge(&s->conv, point, goal_distance(&s->lp, point));
        if (tail < 0)
            break;
        if (tail > 0) {
            long long total = path.len + s->conv.tail_len;
            size_t bytes = (size_t)total * 3 * sizeof(double);
            double *points = (double *)mem_grow(&s->mem, NULL, 0, bytes);
            if (!points)
                break;
            for (long long row = 0; row < path.len; row++)
                point_of_key(s, path.items[row], points + 3 * row);
            if (s->conv.tail_len)
                memcpy(points + 3 * path.len, s->conv.tail, (size_t)s->conv.tail_len * 3 * sizeof(double));
            s->mem.used -= bytes;  /* the caller owns and frees the path from here on */
            result->path = points;
            result->path_len = total;
            result->lattice_count = path.len;
            result->status = LA_EXACT;
            break;
        }
        if (clock_stop(&clock))
            break;
        int id = find_node(s, end);
        NODE(s, id)->flags |= F_TAIL_FAILED;
        if ((id = recompute(s, end)) < 0 || update_vertex(s, id, end) < 0)
            break;
    }
done:
    keys_free(s, &path);
    if (clock.stopped && result->status != LA_EXACT)
        result->status = clock.stopped;  /* LA_TIMEOUT or LA_INTERRUPTED */
    else if (result->status == LA_NO_MEMORY && s->mem.reached)
        result->status = LA_MEMORY_LIMIT;
    result->peak_bytes = (long long)s->mem.peak;
    /* a search cut short by the cap, a failed malloc or a stop in a phase that cannot stop half way is
     * started over by the next call; a repaired one (a timeout in its main loop) is kept */
    if (!kept || result->status == LA_MEMORY_LIMIT || result->status == LA_NO_MEMORY)
        if (start_over(s) < 0 && result->status != LA_MEMORY_LIMIT)
            result->status = LA_NO_MEMORY;
    s->clock = NULL;
    s->conv.clock = NULL;
    s->convergence_steps += s->scratch.convergence_steps;
    result->point_checks = s->scratch.point_checks;
    result->motion_checks = s->scratch.motion_checks;
    result->delta_point_checks = s->delta_points;
    result->delta_motion_checks = s->delta_motions;
}
