/* The modified A* in C; see lattice_astar.h and planners/astar_reference.py. */
#define _POSIX_C_SOURCE 199309L  /* clock_gettime under -std=c99 */
#include "lattice_astar.h"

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

/* Packed keys exactly as planners/astar.py packs them: 21 bits per axis, biased. */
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

/* ------------------------------------------------------------------ nodes and their index */

typedef struct {
    long long key;
    double g;
    int parent;      /* node id, -1 for the start */
    int closed;
} node;

typedef struct {
    node *nodes;
    int count, capacity;
    int *slots;      /* hash table of node ids, -1 empty; capacity a power of two */
    unsigned long long slot_mask;
    int slot_bits;
} node_table;

static unsigned long long slot_of(const node_table *t, long long key)
{
    return ((unsigned long long)key * 0x9E3779B97F4A7C15ULL) >> (64 - t->slot_bits);
}

static int table_init(node_table *t)
{
    t->count = 0;
    t->capacity = 1024;
    t->slot_bits = 11;
    t->slot_mask = (1ULL << t->slot_bits) - 1;
    t->nodes = (node *)malloc((size_t)t->capacity * sizeof(node));
    t->slots = (int *)malloc(((size_t)t->slot_mask + 1) * sizeof(int));
    if (!t->nodes || !t->slots)
        return -1;
    memset(t->slots, 0xff, ((size_t)t->slot_mask + 1) * sizeof(int));
    return 0;
}

static void table_free(node_table *t)
{
    free(t->nodes);
    free(t->slots);
}

static int table_find(const node_table *t, long long key)
{
    unsigned long long s = slot_of(t, key);
    for (;;) {
        int id = t->slots[s];
        if (id < 0 || t->nodes[id].key == key)
            return id;
        s = (s + 1) & t->slot_mask;
    }
}

static int table_grow_slots(node_table *t)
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
    for (int id = 0; id < t->count; id++) {
        unsigned long long s = slot_of(t, t->nodes[id].key);
        while (t->slots[s] >= 0)
            s = (s + 1) & t->slot_mask;
        t->slots[s] = id;
    }
    return 0;
}

/* a new node for a key known to be absent; returns its id or -1 (no memory) */
static int table_add(node_table *t, long long key)
{
    if (t->count == t->capacity) {
        if (t->capacity > (1 << 29))
            return -1;
        node *grown = (node *)realloc(t->nodes, (size_t)t->capacity * 2 * sizeof(node));
        if (!grown)
            return -1;
        t->nodes = grown;
        t->capacity *= 2;
    }
    if ((unsigned long long)(t->count + 1) * 2 > t->slot_mask + 1 && table_grow_slots(t) < 0)
        return -1;
    int id = t->count++;
    t->nodes[id].key = key;
    t->nodes[id].g = INFINITY;
    t->nodes[id].parent = -1;
    t->nodes[id].closed = 0;
    unsigned long long s = slot_of(t, key);
    while (t->slots[s] >= 0)
        s = (s + 1) & t->slot_mask;
    t->slots[s] = id;
    return id;
}

/* ------------------------------------------------------------------ the open list */

typedef struct {
    double f, h;
    long long counter;
    int id;
} entry;

typedef struct {
    entry *items;
    size_t size, capacity;
} heap;

/* Python's tuple order on (f, h, counter, key): counter is unique, so this is total. */
static int before(const entry *a, const entry *b)
{
    if (a->f != b->f)
        return a->f < b->f;
    if (a->h != b->h)
        return a->h < b->h;
    return a->counter < b->counter;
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
        size_t up = (i - 1) / 2;
        if (!before(&e, &q->items[up]))
            break;
        q->items[i] = q->items[up];
        i = up;
    }
    q->items[i] = e;
    return 0;
}

static entry heap_pop(heap *q)
{
    entry top = q->items[0];
    entry last = q->items[--q->size];
    size_t i = 0, n = q->size;
    for (;;) {
        size_t child = 2 * i + 1;
        if (child >= n)
            break;
        if (child + 1 < n && before(&q->items[child + 1], &q->items[child]))
            child++;
        if (!before(&q->items[child], &last))
            break;
        q->items[i] = q->items[child];
        i = child;
    }
    if (n)
        q->items[i] = last;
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
    for (int at = id; at >= 0; at = t->nodes[at].parent)
        lattice++;
    long long total = lattice + s->tail_len;
    double *path = (double *)malloc((size_t)total * 3 * sizeof(double));
    if (!path)
        return -1;
    long long row = lattice - 1;
    for (int at = id; at >= 0; at = t->nodes[at].parent, row--) {
        long long i, j, k;
        index_of(t->nodes[at].key, &i, &j, &k);
        point_of(s->params, i, j, k, path + 3 * row);
    }
    if (s->tail_len)
        memcpy(path + 3 * lattice, s->tail, (size_t)s->tail_len * 3 * sizeof(double));
    s->result->path = path;
    s->result->path_len = total;
    return 0;
}

void la_search(sc_world *w, const la_params *params, la_result *result, int (*poll)(void *), void *poll_arg)
{
    make_tables();
    memset(result, 0, sizeof(*result));
    search s = {w, params, result, now_s() + params->time_left_s, NULL, 0, 0};
    node_table t;
    heap open = {NULL, 0, 0};
    result->status = LA_NO_MEMORY;
    if (table_init(&t) < 0)
        goto done;
    int start = table_add(&t, pack(0, 0, 0));
    if (start < 0)
        goto done;
    t.nodes[start].g = 0.0;
    long long counter = 0;
    if (heap_push(&open, (entry){params->weight * params->h_start, params->h_start, counter, start}) < 0)
        goto done;

    double targets[26 * 3];
    double successor_h[26];
    unsigned char valid[26];
    int fresh[26];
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
        node *here = &t.nodes[top.id];
        if (here->closed)
            continue;  /* a stale entry: this node was already expanded with a better g */
        here->closed = 1;
        long long key = here->key, i, j, k;
        index_of(key, &i, &j, &k);
        double point[3];
        point_of(params, i, j, k, point);
        if (top.h <= params->trigger) {
            int outcome = converge(&s, point, top.h);
            if (outcome < 0)
                break;
            if (outcome > 0) {
                result->status = reconstruct(&s, &t, top.id) < 0 ? LA_NO_MEMORY : LA_EXACT;
                break;
            }
        }
        result->expanded++;
        /* close-list check first: it is free, the geometric checks are not */
        int n_fresh = 0;
        for (int n = 0; n < 26; n++) {
            int id = table_find(&t, key + OFFSET[n]);
            if (id < 0 || !t.nodes[id].closed) {
                fresh[n_fresh] = n;
                point_of(params, i + DIR[n][0], j + DIR[n][1], k + DIR[n][2], targets + 3 * n_fresh);
                n_fresh++;
            }
        }
        if (!n_fresh)
            continue;
        sc_motions_from(w, point, targets, n_fresh, valid);
        result->point_checks += n_fresh;
        result->motion_checks += n_fresh;
        double g_here = t.nodes[top.id].g;
        for (int slot = 0; slot < n_fresh; slot++) {
            if (!valid[slot])
                continue;
            int n = fresh[slot];
            long long next_key = key + OFFSET[n];
            double g_next = g_here + params->edge_cost[n];
            int id = table_find(&t, next_key);
            if (id >= 0 && !(g_next < t.nodes[id].g))
                continue;
            if (id < 0 && (id = table_add(&t, next_key)) < 0)
                goto done;
            t.nodes[id].g = g_next;
            t.nodes[id].parent = top.id;
            counter++;
            result->generated++;
            successor_h[slot] = goal_distance(params, targets + 3 * slot);
            double h = successor_h[slot];
            if (heap_push(&open, (entry){g_next + params->weight * h, h, counter, id}) < 0)
                goto done;
        }
    }
done:
    table_free(&t);
    free(open.items);
    free(s.tail);
}
