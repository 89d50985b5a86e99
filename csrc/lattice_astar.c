/* The modified A* in C; see lattice_astar.h and planners/spec/astar.py. */
#include "core_clock.h"  /* first: it sets _POSIX_C_SOURCE for clock_gettime */
#include "lattice_astar.h"

#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Packed keys exactly as planners/lattice/astar.py packs them: 21 bits per axis, biased. */
#define BITS 21
#define BIAS (1LL << (BITS - 1))
#define MASK ((1LL << BITS) - 1)
#if defined(__GNUC__) || defined(__clang__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

/* expansions between two looks at the clock (as in the reference) */
#define CLOCK_EVERY 64

static int DIR[26][3];
static long long OFFSET[26];
static int tables_ready = 0;
/* For a node in slot `slot` of its block (see "nodes, in blocks"), neighbour n lies in slot
 * NEAR_SLOT[slot][n] of the block whose offset from the node's own is NEAR_BLOCK[slot][n]
 * (0..26: (bx + 1) * 9 + (by + 1) * 3 + (bz + 1), 13 the node's own block), so a search finds
 * the 26 neighbours with at most 8 block lookups instead of 26 key splits and lookups. */
static unsigned char NEAR_SLOT[64][26], NEAR_BLOCK[64][26];
static long long BLOCK_OFFSET[27];
/* the distinct NEAR_BLOCK codes of a slot (1, 2, 4 or 8 of them) */
static unsigned char NEAR_CODES[64][8], NEAR_CODE_COUNT[64];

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
                /* products, not shifts: a left shift of a negative value is undefined */
                OFFSET[n] = (long long)dx * (1LL << (2 * BITS)) + (long long)dy * (1LL << BITS) + dz;
                n++;
            }
    for (int b = 0; b < 27; b++)
        BLOCK_OFFSET[b] = (long long)(b / 9 - 1) * (1LL << (2 * BITS)) + (long long)(b / 3 % 3 - 1) * (1LL << BITS)
                          + (b % 3 - 1);
    for (int slot = 0; slot < 64; slot++) {
        int local[3] = {slot >> 4, (slot >> 2) & 3, slot & 3};
        for (int m = 0; m < 26; m++) {
            int code = 0, near = 0;
            for (int axis = 0; axis < 3; axis++) {
                int v = local[axis] + DIR[m][axis];  /* -1 .. 4 */
                int shift = v < 0 ? -1 : (v > 3 ? 1 : 0);
                code = 3 * code + shift + 1;
                near = 4 * near + (v - 4 * shift);
            }
            NEAR_SLOT[slot][m] = (unsigned char)near;
            NEAR_BLOCK[slot][m] = (unsigned char)code;
            int seen = 0;
            for (int c = 0; c < NEAR_CODE_COUNT[slot]; c++)
                seen |= NEAR_CODES[slot][c] == code;
            if (!seen)
                NEAR_CODES[slot][NEAR_CODE_COUNT[slot]++] = (unsigned char)code;
        }
    }
    tables_ready = 1;
}

static long long pack(long long i, long long j, long long k)
{
    return ((i + BIAS) << (2 * BITS)) | ((j + BIAS) << BITS) | (k + BIAS);
}

/* ------------------------------------------------------------------ the memory cap
 *
 * Every table, heap and list a search grows is allocated through mem_grow, which refuses (and sets
 * `reached`) a growth that would take what the search holds past its cap.  realloc may hold the old
 * and the new block at once while it copies, so a growth counts both: the cap bounds the peak.
 */

typedef struct {
    size_t used, peak, limit;
    int reached;
} la_memory;

static la_memory memory_cap(double limit_bytes)
{
    la_memory m = {0, 0, (size_t)limit_bytes, 0};
    return m;
}

/* realloc(p, new_bytes) for a block of old_bytes (0 for a new one), within the cap; NULL when refused */
static void *mem_grow(la_memory *m, void *p, size_t old_bytes, size_t new_bytes)
{
    if (new_bytes > m->limit || m->used > m->limit - new_bytes) {
        m->reached = 1;
        return NULL;
    }
    void *q = realloc(p, new_bytes ? new_bytes : 1);
    if (!q)
        return NULL;
    if (m->used + new_bytes > m->peak)
        m->peak = m->used + new_bytes;
    m->used = m->used - old_bytes + new_bytes;
    return q;
}

/* Giving a large block back to the kernel takes time: unmapping 600 MB of touched pages took 90 ms
 * here, after a search had stopped at its deadline.  Blocks of RELEASE_LATER bytes or more are freed by
 * a detached thread instead, so that a call returns at its deadline (the thread needs no lock: it only
 * calls free).  Without threads, or when one cannot start, they are freed at once. */
#define RELEASE_LATER ((size_t)32 << 20)
#ifndef _WIN32
#include <pthread.h>
static void *free_block(void *p)
{
    free(p);
    return NULL;
}
#endif

static void give_back(void *p, size_t bytes)
{
#ifndef _WIN32
    pthread_t thread;
    pthread_attr_t attributes;
    if (bytes >= RELEASE_LATER && pthread_attr_init(&attributes) == 0) {
        int started = pthread_attr_setdetachstate(&attributes, PTHREAD_CREATE_DETACHED) == 0
                      && pthread_create(&thread, &attributes, free_block, p) == 0;
        pthread_attr_destroy(&attributes);
        if (started)
            return;
    }
#endif
    free(p);
}

static void mem_free(la_memory *m, void *p, size_t bytes)
{
    if (!p)
        return;
    give_back(p, bytes);
    m->used -= bytes;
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
    la_memory *mem;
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

static int table_init(node_table *t, la_memory *mem)
{
    t->mem = mem;
    t->count = 0;
    t->capacity = 64;
    t->slot_bits = 8;
    t->slot_mask = (1ULL << t->slot_bits) - 1;
    t->last_key = -1;
    t->last_index = -1;
    t->slots = NULL;
    t->blocks = (block *)mem_grow(mem, NULL, 0, (size_t)t->capacity * sizeof(block));
    if (t->blocks)
        t->slots = (int *)mem_grow(mem, NULL, 0, ((size_t)t->slot_mask + 1) * sizeof(int));
    if (!t->blocks || !t->slots)
        return -1;
    memset(t->slots, 0xff, ((size_t)t->slot_mask + 1) * sizeof(int));
    return 0;
}

static void table_free(node_table *t)
{
    mem_free(t->mem, t->blocks, (size_t)t->capacity * sizeof(block));
    mem_free(t->mem, t->slots, ((size_t)t->slot_mask + 1) * sizeof(int));
    t->blocks = NULL;
    t->slots = NULL;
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
    int *slots = (int *)mem_grow(t->mem, NULL, 0, (size_t)size * sizeof(int));
    if (!slots)
        return -1;
    memset(slots, 0xff, (size_t)size * sizeof(int));
    mem_free(t->mem, t->slots, ((size_t)t->slot_mask + 1) * sizeof(int));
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
        block *grown = (block *)mem_grow(t->mem, t->blocks, (size_t)t->capacity * sizeof(block),
                                         (size_t)t->capacity * 2 * sizeof(block));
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
 * 4-ary heaps (the A*'s open list below, D* Lite's queue in lattice_dstarlite.c):
 * half the depth of a binary one, and the four children of an entry share one or
 * two cache lines.  Any correct priority queue pops in the same order here,
 * because the order is total (the counter is unique).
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
    la_memory *mem;
} heap;

static void heap_free(heap *q)
{
    mem_free(q->mem, q->items, q->capacity * sizeof(entry));
    q->items = NULL;
    q->size = q->capacity = 0;
}

/* Python's tuple order on (f, h, counter, key) */
static int before(const entry *a, const entry *b)
{
    if (a->f != b->f)
        return a->f < b->f;
    if (a->h != b->h)
        return a->h < b->h;
    return a->order < b->order;
}

/* ------------------------------------------------------------------ the A*'s open list
 *
 * lattice_search keeps one entry per open node: a node whose g improves has its entry's key
 * lowered in place (its f falls, its h stays, its counter becomes the new push's), where a heap
 * with lazy deletion (the specification's heapq) pushes a second entry and skips the first when it
 * surfaces.  The order of the live entries is the same in both, and a lowered key always comes
 * before the one it replaces (smaller f), so the nodes are expanded in the same order; only the
 * stale pops are gone.  `at` maps a node id to its position (-1: not in the list).
 */

typedef struct {
    entry *items;
    size_t size, capacity;
    int *at;
    size_t ids;            /* node ids `at` covers */
    la_memory *mem;
} open_list;

static void open_free(open_list *q)
{
    mem_free(q->mem, q->items, q->capacity * sizeof(entry));
    mem_free(q->mem, q->at, q->ids * sizeof(int));
    q->items = NULL;
    q->at = NULL;
    q->size = q->capacity = q->ids = 0;
}

static ALWAYS_INLINE void open_place(open_list *q, size_t i, entry e)
{
    q->items[i] = e;
    q->at[ENTRY_ID(e)] = (int)i;
}

static ALWAYS_INLINE void open_up(open_list *q, size_t i, entry e)
{
    while (i > 0) {
        size_t up = (i - 1) / 4;
        if (!before(&e, &q->items[up]))
            break;
        open_place(q, i, q->items[up]);
        i = up;
    }
    open_place(q, i, e);
}

/* e for its node: a new entry, or the node's entry with its key lowered; 0, or -1 (no memory) */
static ALWAYS_INLINE int open_push(open_list *q, entry e)
{
    size_t id = (size_t)ENTRY_ID(e);
    if (id >= q->ids) {
        size_t ids = q->ids ? 2 * q->ids : 1024;
        while (ids <= id)
            ids *= 2;
        int *at = (int *)mem_grow(q->mem, q->at, q->ids * sizeof(int), ids * sizeof(int));
        if (!at)
            return -1;
        memset(at + q->ids, 0xff, (ids - q->ids) * sizeof(int));
        q->at = at;
        q->ids = ids;
    }
    int where = q->at[id];
    if (where >= 0) {
        open_up(q, (size_t)where, e);
        return 0;
    }
    if (q->size == q->capacity) {
        size_t capacity = q->capacity ? 2 * q->capacity : 1024;
        entry *items = (entry *)mem_grow(q->mem, q->items, q->capacity * sizeof(entry), capacity * sizeof(entry));
        if (!items)
            return -1;
        q->items = items;
        q->capacity = capacity;
    }
    open_up(q, q->size++, e);
    return 0;
}

static ALWAYS_INLINE entry open_pop(open_list *q)
{
    entry top = q->items[0];
    q->at[ENTRY_ID(top)] = -1;
    entry e = q->items[--q->size];
    size_t n = q->size, i = 0;
    if (!n)
        return top;
    for (;;) {
        size_t first = 4 * i + 1;
        if (first >= n)
            break;
        size_t best = first, end = first + 4 < n ? first + 4 : n;
        for (size_t child = first + 1; child < end; child++)
            if (before(&q->items[child], &q->items[best]))
                best = child;
        if (!before(&q->items[best], &e))
            break;
        open_place(q, i, q->items[best]);
        i = best;
    }
    open_place(q, i, e);
    return top;
}

/* ------------------------------------------------------------------ the search */

typedef struct {
    sc_world *world;
    const la_params *params;
    la_result *result;
    core_clock *clock;
    la_memory *mem;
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
        double *tail = (double *)mem_grow(s->mem, s->tail, (size_t)s->tail_capacity * 3 * sizeof(double),
                                          (size_t)capacity * 3 * sizeof(double));
        if (!tail)
            return -1;
        s->tail = tail;
        s->tail_capacity = capacity;
    }
    memcpy(s->tail + 3 * s->tail_len++, q, 3 * sizeof(double));
    return 0;
}

/* The box [lo, hi] of a node's 26 neighbours and the node (`point`), from `along` (the neighbours'
 * coordinates on each axis, start + step * (index - 1, index, index + 1) as point_of computes
 * them), and a bound reach2 on every motion's squared length as sc_motions_within asks: each
 * component of a motion is one of along - point's, and rounding is monotone, so none is longer
 * than the one made of the longest component on each axis, summed ((0 + x^2) + y^2) + z^2 as the
 * checker sums */
static void along_box(const double along[3][3], const double point[3], double lo[3], double hi[3], double *reach2)
{
    *reach2 = 0.0;
    for (int axis = 0; axis < 3; axis++) {
        lo[axis] = along[axis][0] < point[axis] ? along[axis][0] : point[axis];
        hi[axis] = along[axis][2] > point[axis] ? along[axis][2] : point[axis];
        double below = point[axis] - along[axis][0], above = along[axis][2] - point[axis];
        double longest = below > above ? below : above;
        *reach2 += longest * longest;
    }
}

/* Accurate convergence from `point` at goal distance `distance`: 1 done (tail
 * filled), 0 blocked (or stopped by the clock: s->clock says so), -1 no memory. */
static int converge(search *s, const double point[3], double distance)
{
    const la_params *p = s->params;
    double current[3] = {point[0], point[1], point[2]};
    double candidates[26 * 3];
    unsigned char valid[26];
    s->tail_len = 0;
    while (distance > p->tolerance) {
        if (clock_stop(s->clock))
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

static void tail_free(search *s)
{
    mem_free(s->mem, s->tail, (size_t)s->tail_capacity * 3 * sizeof(double));
    s->tail = NULL;
    s->tail_len = s->tail_capacity = 0;
}

/* The path from the start to node `id`, then the tail, into result->path: 0, -1 no memory, or 1
 * stopped by the clock (a path can be as long as the table is large: its walk looks at the clock) */
static int reconstruct(search *s, node_table *t, int id)
{
    unsigned long long ticks = 0;
    long long lattice = 0;
    for (int at = id; at >= 0; at = t->blocks[NODE_BLOCK(at)].parent[NODE_SLOT(at)])
        if (lattice++, clock_every(s->clock, &ticks, 4096))
            return 1;
    long long total = lattice + s->tail_len;
    size_t bytes = (size_t)total * 3 * sizeof(double);
    double *path = (double *)mem_grow(s->mem, NULL, 0, bytes);
    if (!path)
        return -1;
    long long row = lattice - 1;
    for (int at = id; at >= 0; at = t->blocks[NODE_BLOCK(at)].parent[NODE_SLOT(at)], row--) {
        if (clock_every(s->clock, &ticks, 4096)) {
            mem_free(s->mem, path, bytes);
            return 1;
        }
        long long i, j, k;
        index_of(key_of(t, at), &i, &j, &k);
        point_of(s->params, i, j, k, path + 3 * row);
    }
    if (s->tail_len)
        memcpy(path + 3 * lattice, s->tail, (size_t)s->tail_len * 3 * sizeof(double));
    s->mem->used -= bytes;  /* the caller owns and frees the path from here on */
    s->result->path = path;
    s->result->path_len = total;
    return 0;
}

/* ------------------------------------------------------------------ the ranges */

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static double distance3(const double a[3], const double b[3])
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt((dx * dx + dy * dy) + dz * dz);
}

/* NULL when a lattice anchored at `anchor` with this step keeps every index it can touch within
 * LA_INDEX_SPAN: the nodes inside the arena (as far as sc_arena_reach: |anchor - C| + R for the ball,
 * the farthest corner of a box) and the box round the goal's convergence ball; else what is wrong */
static const char *span_error(const double anchor[3], const double goal[3], double step, double convergence_radius,
                              const sc_arena *arena)
{
    double inside = sc_arena_reach(arena, anchor), near_goal = distance3(goal, anchor) + convergence_radius;
    double extent = inside > near_goal ? inside : near_goal;
    if (!(extent / step <= (double)LA_INDEX_SPAN))
        return "step is too small for this arena: the lattice would leave the 21-bit key range";
    return NULL;
}

/* the checks every lattice search shares: step, tolerance, convergence radius, edge costs, memory cap */
static const char *lattice_error(double step, double tolerance, double convergence_radius, const double edge_cost[26],
                                 double memory_limit_bytes)
{
    if (!(isfinite(step) && step > 0))
        return "step must be finite and > 0";
    if (!(isfinite(tolerance) && tolerance > 0))
        return "tolerance must be finite and > 0";
    if (!(isfinite(convergence_radius) && convergence_radius > 0))
        return "convergence_radius must be finite and > 0";
    for (int n = 0; n < 26; n++)
        if (!(isfinite(edge_cost[n]) && edge_cost[n] > 0))
            return "edge_costs must be finite and > 0";
    if (!(memory_limit_bytes >= LA_MEMORY_MIN_MB * 1048576.0 && memory_limit_bytes <= LA_MEMORY_MAX_MB * 1048576.0))
        return "memory_limit_mb must be between 1 and 1048576";
    return NULL;
}

/* the ranges that depend on the arena: step, tolerance and convergence radius at most its diameter
 * (2 R for the ball, the diagonal of a box) */
static const char *arena_error(double step, double tolerance, double convergence_radius, const sc_arena *arena)
{
    double diameter = sc_arena_diameter(arena);
    if (!(step <= diameter))
        return "step must be at most the arena's diameter";
    if (!(tolerance <= diameter) || !(convergence_radius <= diameter))
        return "tolerance and convergence_radius must be at most the arena's diameter";
    return NULL;
}

const char *la_params_error(const la_params *p, const sc_arena *arena)
{
    const char *error;
    if (!finite3(p->start) || !finite3(p->goal))
        return "start and goal must be finite";
    if ((error = lattice_error(p->step, p->tolerance, p->convergence_radius, p->edge_cost, p->memory_limit_bytes)))
        return error;
    if ((error = arena_error(p->step, p->tolerance, p->convergence_radius, arena)))
        return error;
    if (!(isfinite(p->weight) && p->weight >= 1 && p->weight <= LA_WEIGHT_MAX))
        return "weight must be between 1 and 100";
    if (!(isfinite(p->h_start) && p->h_start >= 0))
        return "h_start must be finite and >= 0";
    if (isnan(p->time_left_s))
        return "time_left_s must be a number";
    return span_error(p->start, p->goal, p->step, p->convergence_radius, arena);
}

/* Lazy Theta*'s own steps (lattice_thetastar.c, which includes this file: one translation unit) */
static int set_vertex(sc_world *w, const la_params *params, la_result *result, node_table *t, int id,
                      long long i, long long j, long long k, const double point[3]);
static void attach_tail(sc_world *w, la_result *result, long long lattice);
static double lattice_distance(const la_params *p, long long di, long long dj, long long dk);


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
    core_clock clock = clock_for(params->time_left_s, poll, poll_arg);
    la_memory mem = memory_cap(params->memory_limit_bytes);
    search s = {w, params, result, &clock, &mem, NULL, 0, 0};
    node_table t;
    open_list open = {NULL, 0, 0, NULL, 0, &mem};
    result->status = LA_NO_MEMORY;
    if (table_init(&t, &mem) < 0)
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
    if (open_push(&open, ENTRY(params->weight * params->h_start, params->h_start, counter, start)) < 0)
        goto done;

    double targets[26 * 3];
    unsigned char valid[26];
    int fresh[26], fresh_block[26], fresh_slot[26];
    int near[27];  /* the neighbouring blocks' indices, -1 absent */
    for (;;) {
        if (open.size == 0) {
            result->status = LA_INFEASIBLE;
            break;
        }
        if ((clock.stopped || result->expanded % CLOCK_EVERY == 0) && clock_stop(&clock))
            break;
        entry top = open_pop(&open);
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
                if (reconstruct(&s, &t, top_id) != 0)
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
        long long home_key = home->key;  /* block_add below may move the blocks */
        const unsigned char *near_slot = NEAR_SLOT[NODE_SLOT(top_id)], *near_block = NEAR_BLOCK[NODE_SLOT(top_id)];
        /* the blocks the neighbours lie in, looked up once each, and their close lists */
        unsigned long long closed_of[27];
        for (int c = 0; c < NEAR_CODE_COUNT[NODE_SLOT(top_id)]; c++) {
            int code = NEAR_CODES[NODE_SLOT(top_id)][c];
            int index = code == 13 ? NODE_BLOCK(top_id) : block_find(&t, home_key + BLOCK_OFFSET[code]);
            near[code] = index;
            closed_of[code] = index >= 0 ? t.blocks[index].closed : 0;
        }
        /* the nodes' coordinates along each axis, start + step * index as point_of computes them */
        double along[3][3];
        for (int a = 0; a < 3; a++) {
            along[0][a] = params->start[0] + params->step * (double)(i + a - 1);
            along[1][a] = params->start[1] + params->step * (double)(j + a - 1);
            along[2][a] = params->start[2] + params->step * (double)(k + a - 1);
        }
        for (int n = 0; n < 26; n++) {
            int code = near_block[n], slot = near_slot[n];
            if ((closed_of[code] >> slot) & 1ULL)
                continue;
            fresh[n_fresh] = n;
            fresh_block[n_fresh] = code;
            fresh_slot[n_fresh] = slot;
            double *q = targets + 3 * n_fresh;
            q[0] = along[0][DIR[n][0] + 1];
            q[1] = along[1][DIR[n][1] + 1];
            q[2] = along[2][DIR[n][2] + 1];
            n_fresh++;
        }
        if (!n_fresh)
            continue;
        double box_lo[3], box_hi[3], reach2;
        along_box(along, point, box_lo, box_hi, &reach2);
        sc_motions_within(w, point, targets, n_fresh, box_lo, box_hi, reach2, valid);
        result->point_checks += n_fresh;
        result->motion_checks += n_fresh;
        for (int f = 0; f < n_fresh; f++) {
            if (!valid[f])
                continue;
            int n = fresh[f];
            double g_next = any_angle ? g_via + lattice_distance(params, i + DIR[n][0] - vi, j + DIR[n][1] - vj,
                                                                 k + DIR[n][2] - vk)
                                      : g_via + params->edge_cost[n];
            int code = fresh_block[f], slot = fresh_slot[f];
            int index = near[code];
            if (index < 0) {  /* not created yet (an earlier successor may have created it since: near says) */
                if ((index = block_add(&t, home_key + BLOCK_OFFSET[code])) < 0)
                    goto done;
                near[code] = index;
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
            if (open_push(&open, ENTRY(g_next + params->weight * h, h, counter, index * BLOCK_NODES + slot)) < 0)
                goto done;
        }
    }
done:
    if (clock.stopped && result->status != LA_EXACT)
        result->status = clock.stopped;  /* LA_TIMEOUT or LA_INTERRUPTED */
    else if (result->status == LA_NO_MEMORY && mem.reached)
        result->status = LA_MEMORY_LIMIT;
    table_free(&t);
    open_free(&open);
    tail_free(&s);
    result->peak_bytes = (long long)mem.peak;
}

void la_search(sc_world *w, const la_params *params, la_result *result, int (*poll)(void *), void *poll_arg)
{
    lattice_search(w, params, result, poll, poll_arg, 0);
}
