/* The modified A* in C; see lattice_astar.h and planners/spec/astar.py. */
#define _POSIX_C_SOURCE 199309L  /* clock_gettime under -std=c99 */
#include "lattice_astar.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifdef _WIN32
#include <windows.h>
static double now_s(void)
{
    LARGE_INTEGER count, frequency;
    QueryPerformanceCounter(&count);
    QueryPerformanceFrequency(&frequency);
    return (double)count.QuadPart / (double)frequency.QuadPart;
}
#else
#include <time.h>
static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
#endif

/* Packed keys exactly as planners/lattice/astar.py packs them: 21 bits per axis, biased. */
#define BITS 21
#define BIAS (1LL << (BITS - 1))
#define MASK ((1LL << BITS) - 1)
/* expansions between two looks at the clock (as in the reference) */
#define CLOCK_EVERY 64

static int DIR[26][3];
static long long OFFSET[26];
static int tables_ready = 0;

static void make_tables(void)
{
    if (tables_ready)
        return;
    int n = 0;
    for (int dx = -1; dx <= 1; dx++)      /* x slowest: the reference's order */
        for (int dy = -1; dy <= 1; dy++)
            for (int dz = -1; dz <= 1; dz++) {
                if (!dx && !dy && !dz)
                    continue;
                DIR[n][0] = dx; DIR[n][1] = dy; DIR[n][2] = dz;
                OFFSET[n] = ((long long)dx << (2 * BITS)) + ((long long)dy << BITS) + dz;
                n++;
            }
    tables_ready = 1;
}

static long long pack(long long i, long long j, long long k)
{
    return ((i + BIAS) << (2 * BITS)) | ((j + BIAS) << BITS) | (k + BIAS);
}

/* ------------------------------------------------------------------ nodes, in blocks
 *
 * Nodes live in 4x4x4 blocks of the lattice, created when a search first
 * reaches them and found through a hash table of block keys.  The 26
 * neighbours of a node mostly share its block, and A* expands nodes near the
 * last one, so the lookups of the close-list and g checks stay in cache.  A
 * node is (block, slot); it exists once its g is finite.
 */

#define BLOCK_BITS 2
#define ID_BITS 31                 /* node ids: block index * BLOCK_NODES + slot < 2^31 */
#define MAX_COUNTER ((1ULL << (64 - ID_BITS)) - 1)
#define BLOCK_SIDE (1 << BLOCK_BITS)
#define BLOCK_NODES (BLOCK_SIDE * BLOCK_SIDE * BLOCK_SIDE)
#define LOCAL_MASK (BLOCK_SIDE - 1)

typedef struct {
    long long key;                 /* block coordinates, packed */
    unsigned long long closed;     /* bit per slot: expanded */
    double g[BLOCK_NODES];         /* +inf until reached */
    int parent[BLOCK_NODES];       /* node id of the parent, -1 for the start */
} block;

typedef struct {
    block *blocks;
    int count, capacity;
    int *slots;                    /* hash table of block indices, -1 empty; a power of two long */
    unsigned long long slot_mask;
    int slot_bits;
    long long last_key;            /* one-entry memo of the last block looked up */
    int last_index;
} node_table;

/* node id = block index * BLOCK_NODES + slot */
#define NODE_BLOCK(id) ((id) >> (3 * BLOCK_BITS))
#define NODE_SLOT(id) ((id) & (BLOCK_NODES - 1))

static void split_key(long long key, long long *block_key, int *slot)
{
    long long fi = (key >> (2 * BITS)) & MASK, fj = (key >> BITS) & MASK, fk = key & MASK;  /* biased, >= 0 */
    *block_key = ((fi >> BLOCK_BITS) << (2 * BITS)) | ((fj >> BLOCK_BITS) << BITS) | (fk >> BLOCK_BITS);
    *slot = (int)(((fi & LOCAL_MASK) << (2 * BLOCK_BITS)) | ((fj & LOCAL_MASK) << BLOCK_BITS) | (fk & LOCAL_MASK));
}

static long long key_of(const node_table *t, int id)
{
    long long bk = t->blocks[NODE_BLOCK(id)].key;
    int slot = NODE_SLOT(id);
    long long fi = (((bk >> (2 * BITS)) & MASK) << BLOCK_BITS) | (slot >> (2 * BLOCK_BITS));
    long long fj = (((bk >> BITS) & MASK) << BLOCK_BITS) | ((slot >> BLOCK_BITS) & LOCAL_MASK);
    long long fk = ((bk & MASK) << BLOCK_BITS) | (slot & LOCAL_MASK);
    return (fi << (2 * BITS)) | (fj << BITS) | fk;
}

static unsigned long long slot_of(const node_table *t, long long block_key)
{
    return ((unsigned long long)block_key * 0x9E3779B97F4A7C15ULL) >> (64 - t->slot_bits);
}

static int table_init(node_table *t)
{
    t->count = 0;
    t->capacity = 64;
    t->slot_bits = 8;
    t->slot_mask = (1ULL << t->slot_bits) - 1;
    t->last_key = -1;
    t->last_index = -1;
    t->blocks = (block *)malloc((size_t)t->capacity * sizeof(block));
    t->slots = (int *)malloc(((size_t)t->slot_mask + 1) * sizeof(int));
    if (!t->blocks || !t->slots)
        return -1;
    memset(t->slots, 0xff, ((size_t)t->slot_mask + 1) * sizeof(int));
    return 0;
}

static void table_free(node_table *t)
{
    free(t->blocks);
    free(t->slots);
}

static int block_find(node_table *t, long long block_key)
{
    if (block_key == t->last_key)
        return t->last_index;
    unsigned long long s = slot_of(t, block_key);
    for (;;) {
        int index = t->slots[s];
        if (index < 0)
            return -1;
        if (t->blocks[index].key == block_key) {
            t->last_key = block_key;
            t->last_index = index;
            return index;
        }
        s = (s + 1) & t->slot_mask;
    }
}

static int grow_slots(node_table *t)
{
    int bits = t->slot_bits + 1;
    unsigned long long size = 1ULL << bits;
    int *slots = (int *)malloc((size_t)size * sizeof(int));
    if (!slots)
        return -1;
    memset(slots, 0xff, (size_t)size * sizeof(int));
    free(t->slots);
    t->slots = slots;
    t->slot_bits = bits;
    t->slot_mask = size - 1;
    for (int index = 0; index < t->count; index++) {
        unsigned long long s = slot_of(t, t->blocks[index].key);
        while (t->slots[s] >= 0)
            s = (s + 1) & t->slot_mask;
        t->slots[s] = index;
    }
    return 0;
}

/* a new, empty block for a key known to be absent; its index, or -1 (no memory) */
static int block_add(node_table *t, long long block_key)
{
    if (t->count == t->capacity) {
        if (t->capacity >= (int)((1LL << ID_BITS) >> (3 * BLOCK_BITS)) / 2)
            return -1;
        block *grown = (block *)realloc(t->blocks, (size_t)t->capacity * 2 * sizeof(block));
        if (!grown)
            return -1;
        t->blocks = grown;
        t->capacity *= 2;
    }
    if ((unsigned long long)(t->count + 1) * 2 > t->slot_mask + 1 && grow_slots(t) < 0)
        return -1;
    int index = t->count++;
    block *b = &t->blocks[index];
    b->key = block_key;
    b->closed = 0;
    for (int slot = 0; slot < BLOCK_NODES; slot++) {
        b->g[slot] = INFINITY;
        b->parent[slot] = -1;
    }
    unsigned long long s = slot_of(t, block_key);
    while (t->slots[s] >= 0)
        s = (s + 1) & t->slot_mask;
    t->slots[s] = index;
    t->last_key = block_key;
    t->last_index = index;
    return index;
}

/* ------------------------------------------------------------------ the open list
 *
 * A 4-ary heap: half the depth of a binary one, and the four children of an
 * entry share one or two cache lines.  Any correct priority queue pops in the
 * same order here, because the order is total (the counter is unique).
 */

/* 24 bytes: the push counter (unique, so it decides every remaining tie) in the high
 * bits of `order`, the node id in the low 31 */
typedef struct {
    double f, h;
    unsigned long long order;
} entry;

#define ENTRY(f, h, counter, id) ((entry){(f), (h), ((unsigned long long)(counter) << ID_BITS) | (unsigned)(id)})
#define ENTRY_ID(e) ((int)((e).order & ((1ULL << ID_BITS) - 1)))

typedef struct {
    entry *items;
    size_t size, capacity;
} heap;

/* Python's tuple order on (f, h, counter, key) */
static int before(const entry *a, const entry *b)
{
    if (a->f != b->f)
        return a->f < b->f;
    if (a->h != b->h)
        return a->h < b->h;
    return a->order < b->order;
}

static int heap_push(heap *q, entry e)
{
    if (q->size == q->capacity) {
        size_t capacity = q->capacity ? 2 * q->capacity : 1024;
        entry *items = (entry *)realloc(q->items, capacity * sizeof(entry));
        if (!items)
            return -1;
        q->items = items;
        q->capacity = capacity;
    }
    size_t i = q->size++;
    while (i > 0) {
        size_t up = (i - 1) / 4;
        if (!before(&e, &q->items[up]))
            break;
        q->items[i] = q->items[up];
        i = up;
    }
    q->items[i] = e;
    return 0;
}

/* put e at position i of the first n items, moving it down past every child that comes before it */
static void sift_down(entry *items, size_t n, size_t i, entry e)
{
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
        items[i] = items[best];
        i = best;
    }
    items[i] = e;
}

static entry heap_pop(heap *q)
{
    entry top = q->items[0];
    entry last = q->items[--q->size];
    if (q->size)
        sift_down(q->items, q->size, 0, last);
    return top;
}

/* ------------------------------------------------------------------ the search */

typedef struct {
    sc_world *world;
    const la_params *params;
    la_result *result;
    double deadline;
    double *tail;          /* convergence points, (tail_len, 3) */
    long long tail_len, tail_capacity;
} search;

static void point_of(const la_params *p, long long i, long long j, long long k, double out[3])
{
    /* start + step * index, never accumulated: one exact position per node */
    out[0] = p->start[0] + p->step * (double)i;
    out[1] = p->start[1] + p->step * (double)j;
    out[2] = p->start[2] + p->step * (double)k;
}

static void index_of(long long key, long long *i, long long *j, long long *k)
{
    *i = ((key >> (2 * BITS)) & MASK) - BIAS;
    *j = ((key >> BITS) & MASK) - BIAS;
    *k = (key & MASK) - BIAS;
}

static double goal_distance(const la_params *p, const double q[3])
{
    /* numpy's row norm: sqrt((x^2 + y^2) + z^2) */
    double dx = q[0] - p->goal[0], dy = q[1] - p->goal[1], dz = q[2] - p->goal[2];
    return sqrt((dx * dx + dy * dy) + dz * dz);
}

static int tail_append(search *s, const double q[3])
{
    if (s->tail_len == s->tail_capacity) {
        long long capacity = s->tail_capacity ? 2 * s->tail_capacity : 64;
        double *tail = (double *)realloc(s->tail, (size_t)capacity * 3 * sizeof(double));
        if (!tail)
            return -1;
        s->tail = tail;
        s->tail_capacity = capacity;
    }
    memcpy(s->tail + 3 * s->tail_len++, q, 3 * sizeof(double));
    return 0;
}

/* Accurate convergence from `point` at goal distance `distance`: 1 done (tail
 * filled), 0 blocked (or out of time: the main loop then reports the timeout),
 * -1 no memory. */
static int converge(search *s, const double point[3], double distance)
{
    const la_params *p = s->params;
    double current[3] = {point[0], point[1], point[2]};
    double candidates[26 * 3];
    unsigned char valid[26];
    s->tail_len = 0;
    while (distance > p->tolerance) {
        if (now_s() > s->deadline)
            return 0;
        double half = distance / 2.0;
        for (int n = 0; n < 26; n++)
            for (int axis = 0; axis < 3; axis++)
                candidates[3 * n + axis] = current[axis] + half * (double)DIR[n][axis];
        sc_motions_from(s->world, current, candidates, 26, valid);
        s->result->point_checks += 26;
        s->result->motion_checks += 26;
        int best = 0;
        double best_remaining = INFINITY;
        for (int n = 0; n < 26; n++) {
            double remaining = valid[n] ? goal_distance(p, candidates + 3 * n) : INFINITY;
            if (n == 0 || remaining < best_remaining) {  /* first of equals: direction order */
                best = n;
                best_remaining = remaining;
            }
        }
        if (!(best_remaining < distance))
            return 0;
        memcpy(current, candidates + 3 * best, sizeof(current));
        distance = best_remaining;
        if (tail_append(s, current) < 0)
            return -1;
        s->result->convergence_steps++;
    }
    return 1;
}

static int reconstruct(search *s, node_table *t, int id)
{
    long long lattice = 0;
    for (int at = id; at >= 0; at = t->blocks[NODE_BLOCK(at)].parent[NODE_SLOT(at)])
        lattice++;
    long long total = lattice + s->tail_len;
    double *path = (double *)malloc((size_t)total * 3 * sizeof(double));
    if (!path)
        return -1;
    long long row = lattice - 1;
    for (int at = id; at >= 0; at = t->blocks[NODE_BLOCK(at)].parent[NODE_SLOT(at)], row--) {
        long long i, j, k;
        index_of(key_of(t, at), &i, &j, &k);
        point_of(s->params, i, j, k, path + 3 * row);
    }
    if (s->tail_len)
        memcpy(path + 3 * lattice, s->tail, (size_t)s->tail_len * 3 * sizeof(double));
    s->result->path = path;
    s->result->path_len = total;
    return 0;
}

/* Lazy Theta*'s own steps (lattice_thetastar.c, which includes this file: one translation unit) */
static int set_vertex(sc_world *w, const la_params *params, la_result *result, node_table *t, int id,
                      long long i, long long j, long long k, const double point[3]);
static void attach_tail(sc_world *w, la_result *result, long long lattice);
static double lattice_distance(const la_params *p, long long di, long long dj, long long dk);

#if defined(__GNUC__) || defined(__clang__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

/* The lattice search of both planners: the A* (any_angle 0) and Lazy Theta* (1) share the set-up, the
 * clock, the close list, the convergence phase and the successor scan; they differ in how a node gets
 * its parent.  The A*'s parent of a successor is the node expanded, at g + the lattice edge; Lazy
 * Theta*'s is the expanded node's own parent (path 2, at g + the straight distance), checked when the
 * successor is expanded (set_vertex), and its convergence tail joins by line of sight (attach_tail).
 * Inlined into each caller with a constant any_angle, so neither hot loop carries the other's branches. */
static ALWAYS_INLINE void lattice_search(sc_world *w, const la_params *params, la_result *result, int (*poll)(void *),
                                         void *poll_arg, const int any_angle)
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
            continue;  /* a stale entry: this node was already expanded with a better g */
        home->closed |= bit;
        long long key = key_of(&t, top_id), i, j, k;
        index_of(key, &i, &j, &k);
        double point[3];
        point_of(params, i, j, k, point);
        if (any_angle && !set_vertex(w, params, result, &t, top_id, i, j, k, point))
            continue;
        if (top.h <= params->convergence_radius) {
            int outcome = converge(&s, point, top.h);
            if (outcome < 0)
                break;
            if (outcome > 0) {
                if (reconstruct(&s, &t, top_id) < 0)
                    break;
                if (any_angle)
                    attach_tail(w, result, result->path_len - s.tail_len);
                result->status = LA_EXACT;
                break;
            }
        }
        result->expanded++;
        /* the successors' parent and the g and lattice index their cost starts from: the A*'s is this
         * node; Lazy Theta*'s (ComputeCost, path 2) this node's parent, the start being its own */
        int via = top_id;
        if (any_angle && home->parent[NODE_SLOT(top_id)] >= 0)
            via = home->parent[NODE_SLOT(top_id)];
        double g_via = t.blocks[NODE_BLOCK(via)].g[NODE_SLOT(via)];
        long long vi = i, vj = j, vk = k;
        if (any_angle)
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
            double g_next = any_angle ? g_via + lattice_distance(params, i + DIR[n][0] - vi, j + DIR[n][1] - vj,
                                                                 k + DIR[n][2] - vk)
                                      : g_via + params->edge_cost[n];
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

void la_search(sc_world *w, const la_params *params, la_result *result, int (*poll)(void *), void *poll_arg)
{
    lattice_search(w, params, result, poll, poll_arg, 0);
}
