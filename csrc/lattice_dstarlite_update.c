/* D* Lite in C, when obstacles become known: the edges they block cleared at both ends and the rhs
 * those edges gave recomputed (planners/spec/dstarlite.py, ReferenceDStarLite.obstacles_appeared
 * and near_edges).  Part of lattice_dstarlite.c's translation unit, which includes this file after
 * the search's helpers; never compiled on its own.
 */

/* the checked nodes near the new obstacles, each with the edges that may meet one */
typedef struct {
    long long key;
    unsigned int near;  /* the node's edges that may meet a new obstacle */
} candidate;

typedef struct {
    candidate *items;
    long long len, capacity;
} candidate_list;

static int candidates_push(dl_search *s, candidate_list *list, long long key, unsigned int near)
{
    if (list->len == list->capacity) {
        candidate *items = (candidate *)list_grow(&s->mem, list->items, &list->capacity, sizeof(candidate));
        if (!items)
            return -1;
        list->items = items;
    }
    list->items[list->len++] = (candidate){key, near};
    return 0;
}

static void candidates_free(dl_search *s, candidate_list *list)
{
    mem_free(&s->mem, list->items, (size_t)list->capacity * sizeof(candidate));
    list->items = NULL;
    list->len = list->capacity = 0;
}

static int compare_candidates(const void *a, const void *b)
{
    long long x = ((const candidate *)a)->key, y = ((const candidate *)b)->key;
    return (x > y) - (x < y);
}

/* Sorted by key, one entry per node, its near edges the union of its entries': 0, -1 no memory, or 1
 * stopped by the clock.  A list can be as long as the node table: runs of SORT_RUN are sorted by qsort,
 * then merged pass by pass, the clock looked at between runs and every 65536 merged entries. */
#define SORT_RUN 2048
static int sort_candidates(dl_search *s, candidate_list *list)
{
    long long n = list->len;
    if (!n)
        return 0;
    for (long long at = 0; at < n; at += SORT_RUN) {
        if (clock_stop(s->clock))
            return 1;
        qsort(list->items + at, (size_t)(n - at < SORT_RUN ? n - at : SORT_RUN), sizeof(candidate),
              compare_candidates);
    }
    if (n > SORT_RUN) {
        size_t bytes = (size_t)n * sizeof(candidate);
        candidate *other = (candidate *)mem_grow(&s->mem, NULL, 0, bytes);
        if (!other)
            return -1;
        candidate *from = list->items, *to = other;
        for (long long width = SORT_RUN; width < n; width *= 2) {
            for (long long lo = 0; lo < n; lo += 2 * width) {
                long long mid = lo + width < n ? lo + width : n, hi = lo + 2 * width < n ? lo + 2 * width : n;
                long long a = lo, b = mid, out = lo;
                while (a < mid || b < hi) {
                    if (clock_every(s->clock, &s->ticks, 65536)) {
                        mem_free(&s->mem, other, bytes);  /* list->items holds every entry still */
                        return 1;
                    }
                    to[out++] = (b >= hi || (a < mid && from[a].key <= from[b].key)) ? from[a++] : from[b++];
                }
            }
            candidate *swap = from;
            from = to;
            to = swap;
        }
        if (from == other) {  /* the sorted entries are in the new block: it becomes the list */
            mem_free(&s->mem, list->items, (size_t)list->capacity * sizeof(candidate));
            list->items = other;
            list->capacity = n;
        } else {
            mem_free(&s->mem, other, bytes);
        }
    }
    long long kept = 1;
    for (long long i = 1; i < list->len; i++) {
        if (list->items[i].key == list->items[kept - 1].key)
            list->items[kept - 1].near |= list->items[i].near;
        else
            list->items[kept++] = list->items[i];
    }
    list->len = kept;
    return 0;
}

/* The new obstacles as obstacles_appeared tests them: centre, reach (r + margin) and the node
 * distance beyond which no edge can reach, (r + longest edge) + margin. */
typedef struct {
    const double *center;
    double reach, largest;
} near_test;

static void make_near_tests(const dl_search *s, const double *centers, const double *grown, int n_new, double margin,
                            near_test *tests)
{
    double longest = s->p.edge_cost[0];  /* direction 0, (-1, -1, -1): a cube diagonal, the longest move */
    for (int o = 0; o < n_new; o++) {
        tests[o].center = centers + 3 * o;
        tests[o].reach = grown[o] + margin;
        tests[o].largest = (grown[o] + longest) + margin;
    }
}

/* the specification's near_edges: the edges of `bits` at node `key` whose segment comes within
 * r + margin of a new obstacle's centre (a broad phase; the checker decides) */
static unsigned int near_edges(const dl_search *s, long long key, unsigned int bits, const near_test *tests, int n_new)
{
    if (!bits)
        return 0;
    long long i, j, k;
    index_of(key, &i, &j, &k);
    double p[3];
    point_of(&s->lp, i, j, k, p);
    double slack = NEAR_MARGIN * s->p.step;
    unsigned int near = 0;
    for (int o = 0; o < n_new; o++) {
        const double *c = tests[o].center;
        double dx = p[0] - c[0], dy = p[1] - c[1], dz = p[2] - c[2];
        double largest = tests[o].largest, reach = tests[o].reach;
        double d2 = (dx * dx + dy * dy) + dz * dz;
        if (d2 > largest * largest)
            continue;
        double rx = c[0] - p[0], ry = c[1] - p[1], rz = c[2] - p[2];
        for (int n = 0; n < 26; n++) {
            if (!((bits >> n) & 1u) || ((near >> n) & 1u))
                continue;
            /* shortcuts the specification's test takes the same way: farther than reach + this edge
             * (with slack far above rounding) cannot come within reach; an edge pointing away has
             * its closest point at p, where the test is d2 <= reach^2 */
            double limit = (reach + s->p.edge_cost[n]) + slack;
            if (d2 > limit * limit)
                continue;
            double q[3];
            point_of(&s->lp, i + DIR[n][0], j + DIR[n][1], k + DIR[n][2], q);
            double ex = q[0] - p[0], ey = q[1] - p[1], ez = q[2] - p[2];
            double dot = (rx * ex + ry * ey) + rz * ez;
            if (!(dot > 0.0)) {
                if (d2 <= reach * reach)
                    near |= 1u << n;
                continue;
            }
            double dd = (ex * ex + ey * ey) + ez * ez;
            double t = dot / dd;
            if (t > 1.0)
                t = 1.0;
            double fx = c[0] - (p[0] + t * ex), fy = c[1] - (p[1] + t * ey), fz = c[2] - (p[2] + t * ez);
            if ((fx * fx + fy * fy) + fz * fz <= reach * reach)
                near |= 1u << n;
        }
    }
    return near;
}

/* Edges blocked by the new obstacles cleared at both ends, the ends' rhs recomputed: 0, -1 no memory, or 1
 * stopped by the clock (half done: the caller starts the search over).  Every loop here is as long as
 * the node table or the goal region at most, and looks at the clock. */
static int obstacles_appeared(dl_search *s, sc_world *delta, const double *centers, const double *grown, int n_new)
{
    int status = -1, sorted;
    near_test *tests = NULL;
    size_t tests_bytes = (size_t)(n_new > 0 ? n_new : 1) * sizeof(near_test);
    double margin = NEAR_MARGIN * s->p.step;
    candidate_list checked = {NULL, 0, 0};
    candidate_list changed = {NULL, 0, 0};  /* keys only (near unused): the ends whose rhs must be recomputed */
    /* The checked nodes with an edge that can reach a new obstacle, in key order: the specification
     * looks at every checked node in key order, and those without such an edge do nothing.  They are
     * found by scanning the index box round each obstacle (each block it overlaps looked up once) or,
     * when that would visit more nodes than testing every node of the table against every obstacle,
     * the whole table; the same nodes either way. */
    double longest = 0.0;
    for (int n = 0; n < 26; n++)
        if (s->p.edge_cost[n] > longest)
            longest = s->p.edge_cost[n];
    tests = (near_test *)mem_grow(&s->mem, NULL, 0, tests_bytes);
    if (!tests)
        goto done;
    make_near_tests(s, centers, grown, n_new, margin, tests);
    double volume = 0.0;
    for (int o = 0; o < n_new; o++) {
        double side = 2.0 * ((grown[o] + longest) + margin) / s->p.step + 3.0;
        volume += side * side * side;
    }
    if (volume < (double)s->table.count * BLOCK_NODES * n_new) {  /* a scan tests every node against every obstacle */
        for (int o = 0; o < n_new; o++) {
            double reach = (grown[o] + longest) + margin;
            long long lo[3], hi[3];
            for (int axis = 0; axis < 3; axis++) {
                /* clamped (in floating point, before the conversion) to the indices a node can have */
                double offset = centers[3 * o + axis] - s->p.anchor[axis], edge = (double)(LA_INDEX_SPAN + 2);
                double low = floor((offset - reach) / s->p.step) - 1, high = ceil((offset + reach) / s->p.step) + 1;
                lo[axis] = (long long)(low < -edge ? -edge : low > edge ? edge : low);
                hi[axis] = (long long)(high < -edge ? -edge : high > edge ? edge : high);
            }
            /* the blocks the box overlaps, each looked up once, and their checked nodes inside it */
            long long blo[3], bhi[3];
            for (int axis = 0; axis < 3; axis++) {
                blo[axis] = (lo[axis] + BIAS) >> BLOCK_BITS;
                bhi[axis] = (hi[axis] + BIAS) >> BLOCK_BITS;
            }
            for (long long bx = blo[0]; bx <= bhi[0]; bx++)
                for (long long by = blo[1]; by <= bhi[1]; by++)
                    for (long long bz = blo[2]; bz <= bhi[2]; bz++) {
                        if (clock_every(s->clock, &s->ticks, 256)) {
                            status = 1;
                            goto done;
                        }
                        int b = block_find(&s->table, (bx << (2 * BITS)) | (by << BITS) | bz);
                        if (b < 0)
                            continue;
                        /* the block's lattice points inside the box (biased coordinates) */
                        long long from[3], to[3], base[3] = {bx << BLOCK_BITS, by << BLOCK_BITS, bz << BLOCK_BITS};
                        for (int axis = 0; axis < 3; axis++) {
                            long long first = lo[axis] + BIAS, last = hi[axis] + BIAS;
                            from[axis] = first > base[axis] ? first : base[axis];
                            to[axis] = last < base[axis] + LOCAL_MASK ? last : base[axis] + LOCAL_MASK;
                        }
                        for (long long fi = from[0]; fi <= to[0]; fi++)
                            for (long long fj = from[1]; fj <= to[1]; fj++)
                                for (long long fk = from[2]; fk <= to[2]; fk++) {
                                    int slot = (int)(((fi & LOCAL_MASK) << (2 * BLOCK_BITS))
                                                     | ((fj & LOCAL_MASK) << BLOCK_BITS) | (fk & LOCAL_MASK));
                                    const dl_node *d = &s->data[b].node[slot];
                                    if (!(d->flags & F_CHECKED) || !d->mask)
                                        continue;
                                    long long key = (fi << (2 * BITS)) | (fj << BITS) | fk;
                                    unsigned int near = near_edges(s, key, d->mask, tests + o, 1);
                                    if (near && candidates_push(s, &checked, key, near) < 0)
                                        goto done;
                                }
                    }
        }
    } else {
        for (int b = 0; b < s->table.count; b++) {
            if (clock_every(s->clock, &s->ticks, 64)) {
                status = 1;
                goto done;
            }
            for (int slot = 0; slot < BLOCK_NODES; slot++) {
                if (!(s->data[b].node[slot].flags & F_CHECKED))
                    continue;
                long long key = key_of(&s->table, b * BLOCK_NODES + slot);
                unsigned int near = near_edges(s, key, s->data[b].node[slot].mask, tests, n_new);
                if (near && candidates_push(s, &checked, key, near) < 0)
                    goto done;
            }
        }
    }
    if ((sorted = sort_candidates(s, &checked)) != 0) {
        status = sorted;
        goto done;
    }
    for (long long c = 0; c < checked.len; c++) {
        if (clock_every(s->clock, &s->ticks, 64)) {
            status = 1;
            goto done;
        }
        long long key = checked.items[c].key;
        int id = find_node(s, key);
        unsigned int bits = NODE(s, id)->mask;
        if (!bits)
            continue;
        long long i, j, k;
        index_of(key, &i, &j, &k);
        double p[3];
        point_of(&s->lp, i, j, k, p);
        unsigned int near = checked.items[c].near & bits;  /* the near test of each edge does not depend on the others */
        if (!near)
            continue;
        int directions[26], count = 0;
        double targets[26 * 3];
        for (int n = 0; n < 26; n++)
            if ((near >> n) & 1u) {
                point_of(&s->lp, i + DIR[n][0], j + DIR[n][1], k + DIR[n][2], targets + 3 * count);
                directions[count++] = n;
            }
        unsigned char valid[26];
        sc_motions_from(delta, p, targets, count, valid);
        s->delta_points += count;
        s->delta_motions += count;
        for (int slot = 0; slot < count; slot++) {
            if (valid[slot])
                continue;
            int n = directions[slot];
            /* Figure 4, lines 39-46: an end whose rhs the edge gave has it recomputed */
            id = find_node(s, key);
            NODE(s, id)->mask &= ~(1u << n);
            long long other = key + OFFSET[n];
            int oid = find_node(s, other);
            if (NODE(s, id)->bp == n && candidates_push(s, &changed, key, 0) < 0)
                goto done;
            if (oid >= 0 && (NODE(s, oid)->flags & F_CHECKED))
                NODE(s, oid)->mask &= ~(1u << (25 - n));
            if (oid >= 0 && NODE(s, oid)->bp == 25 - n && candidates_push(s, &changed, other, 0) < 0)
                goto done;
        }
    }
    for (long long r = 0; r < s->region.len; r++) {
        if (clock_every(s->clock, &s->ticks, 1024)) {
            status = 1;
            goto done;
        }
        long long key = s->region.items[r];
        int id = find_node(s, key);
        if (!(NODE(s, id)->flags & F_REGION_VALID))
            continue;
        double p[3];
        point_of_key(s, key, p);
        s->delta_points++;
        if (!sc_point_valid(delta, p)) {
            NODE(s, id)->flags &= (unsigned char)~F_REGION_VALID;
            if (candidates_push(s, &changed, key, 0) < 0)
                goto done;
        }
    }
    double tail_ball = (1.0 + sqrt(3.0) / 2.0) * s->p.convergence_radius;
    for (int o = 0; o < n_new; o++) {
        if (goal_distance(&s->lp, centers + 3 * o) - grown[o] <= tail_ball + margin) {
            for (long long r = 0; r < s->region.len; r++) {
                if (clock_every(s->clock, &s->ticks, 4096)) {
                    status = 1;
                    goto done;
                }
                int id = find_node(s, s->region.items[r]);
                NODE(s, id)->flags &= (unsigned char)~F_TAIL_FAILED;
                if (candidates_push(s, &changed, s->region.items[r], 0) < 0)
                    goto done;
            }
            break;
        }
    }
    if ((sorted = sort_candidates(s, &changed)) != 0) {
        status = sorted;
        goto done;
    }
    for (long long c = 0; c < changed.len; c++) {
        if (clock_every(s->clock, &s->ticks, 64)) {
            status = 1;
            goto done;
        }
        long long key = changed.items[c].key;
        int id = recompute(s, key);
        if (id < 0 || update_vertex(s, id, key) < 0)
            goto done;
    }
    status = 0;
done:
    mem_free(&s->mem, tests, tests_bytes);
    candidates_free(s, &checked);
    candidates_free(s, &changed);
    return status;
}
