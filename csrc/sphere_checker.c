/* The contract's validity rule in C; see sphere_checker.h. */
#include "sphere_checker.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Cells per obstacle the grid may spend, and the per-axis cap (memory stays O(n)). */
#define CELLS_PER_OBSTACLE 8.0
#define MAX_DIMS 512
/* Listings (obstacle-in-cell entries) allowed before the grid is coarsened. */
#define LISTINGS_PER_OBSTACLE 64

static int cell_of(const sc_world *w, double v, int axis)
{
    /* monotone in v, so a point inside a box always lands in the box's cell range */
    double f = (v - w->origin[axis]) * w->inv_cell;
    if (!(f >= 0.0))
        return 0;
    if (f >= (double)w->axis_dims[axis])
        return w->axis_dims[axis] - 1;
    return (int)f;
}

static void cell_range(const sc_world *w, const double lo[3], const double hi[3], int a[3], int b[3])
{
    for (int axis = 0; axis < 3; axis++) {
        a[axis] = cell_of(w, lo[axis] - w->margin, axis);
        b[axis] = cell_of(w, hi[axis] + w->margin, axis);
    }
}

/* The cells (inclusive index ranges a..b) that obstacle k's grown box touches. */
static void obstacle_cells(const sc_world *w, int k, int a[3], int b[3])
{
    const double *c = w->xyz + 3 * k;
    double lo[3], hi[3];
    for (int axis = 0; axis < 3; axis++) {
        lo[axis] = c[axis] - w->grown[k];
        hi[axis] = c[axis] + w->grown[k];
    }
    cell_range(w, lo, hi, a, b);
}

/* Can obstacle k matter at all?  Only points within the wall (the shrunk ball or box) are ever
 * tested against it. */
static int obstacle_reachable(const sc_world *w, int k)
{
    const double *c = w->xyz + 3 * k;
    double reach = w->grown[k] + w->margin;
    if (w->arena.box) {
        /* the distance from c to the shrunk box, squared */
        double gap2 = 0.0;
        for (int axis = 0; axis < 3; axis++) {
            double gap = c[axis] < w->lo[axis] ? w->lo[axis] - c[axis] : (c[axis] > w->hi[axis] ? c[axis] - w->hi[axis] : 0.0);
            gap2 += gap * gap;
        }
        return gap2 <= reach * reach * (1.0 + 1e-9);
    }
    double dx = c[0] - w->center[0], dy = c[1] - w->center[1], dz = c[2] - w->center[2];
    reach += w->wall;
    return (dx * dx + dy * dy) + dz * dz <= reach * reach * (1.0 + 1e-9);
}

/* the index of cell (i, j, l) in the compressed rows */
static inline size_t cell_index(const sc_world *w, int i, int j, int l)
{
    return ((size_t)i * w->axis_dims[1] + j) * w->axis_dims[2] + l;
}

/* Every reachable obstacle in every cell its grown box touches: fill NULL counts them into
 * cell_start[cell + 1] (and *total), stopping with 1 once more than `most` listings are counted;
 * else each is written to items[fill[cell]++] (ascending obstacle index within a cell).  0 when done. */
static int list_obstacles(sc_world *w, int32_t *fill, size_t most, size_t *total)
{
    size_t listed = 0;
    for (int k = 0; k < w->n; k++) {
        if (!obstacle_reachable(w, k))
            continue;
        int a[3], b[3];
        obstacle_cells(w, k, a, b);
        for (int i = a[0]; i <= b[0]; i++)
            for (int j = a[1]; j <= b[1]; j++)
                for (int l = a[2]; l <= b[2]; l++) {
                    size_t cell = cell_index(w, i, j, l);
                    if (fill)
                        w->items[fill[cell]++] = k;
                    else
                        w->cell_start[cell + 1]++;
                }
        listed += (size_t)(b[0] - a[0] + 1) * (b[1] - a[1] + 1) * (b[2] - a[2] + 1);
        if (listed > most)
            return 1;
    }
    *total = listed;
    return 0;
}

/* The arena's longest side: the side of the grid's cubic cells times the cells along it. */
static double grid_span(const sc_world *w)
{
    if (!w->arena.box)
        return 2.0 * w->arena.radius;
    double span = 0.0;
    for (int axis = 0; axis < 3; axis++)
        if (w->arena.max[axis] - w->arena.min[axis] > span)
            span = w->arena.max[axis] - w->arena.min[axis];
    return span;
}

static int build_grid(sc_world *w, int dims)
{
    double span = grid_span(w);
    w->dims = dims;
    w->inv_cell = (double)dims / span;
    for (int axis = 0; axis < 3; axis++) {
        w->origin[axis] = w->arena.box ? w->arena.min[axis] : w->center[axis] - w->arena.radius;
        int along = dims;
        if (w->arena.box) {
            /* cubic cells: a shorter side gets fewer of them (at least one) */
            double wanted = ceil((w->arena.max[axis] - w->arena.min[axis]) * w->inv_cell);
            along = wanted < 1.0 ? 1 : (wanted > (double)dims ? dims : (int)wanted);
        }
        w->axis_dims[axis] = along;
    }
    size_t cells = (size_t)w->axis_dims[0] * w->axis_dims[1] * w->axis_dims[2];
    free(w->cell_start);
    free(w->items);
    w->items = NULL;
    w->cell_start = (int32_t *)calloc(cells + 1, sizeof(int32_t));
    if (!w->cell_start)
        return -1;
    /* pass 1 counts the listings per cell (the compressed-row layout needs every count before any
     * listing can be placed), pass 2 places them */
    size_t total = 0, most = dims > 1 ? (size_t)LISTINGS_PER_OBSTACLE * w->n + (1u << 20) : (size_t)-1;
    if (list_obstacles(w, NULL, most, &total) > 0)
        return 1;  /* too fine for these obstacles: the caller coarsens */
    for (size_t cell = 0; cell < cells; cell++)
        w->cell_start[cell + 1] += w->cell_start[cell];
    w->items = (int32_t *)malloc((total ? total : 1) * sizeof(int32_t));
    int32_t *fill = (int32_t *)malloc((cells + 1) * sizeof(int32_t));
    if (!w->items || !fill) {
        free(fill);
        return -1;
    }
    memcpy(fill, w->cell_start, (cells + 1) * sizeof(int32_t));
    list_obstacles(w, fill, (size_t)-1, &total);
    free(fill);
    return 0;
}

/* The obstacles' copies and the grid, for an arena already set in w. */
static int init_common(sc_world *w, const double *xyz, const double *grown, int n, double margin)
{
    w->margin = margin;
    w->n = n;
    size_t count = n > 0 ? (size_t)n : 1;
    w->xyz = (double *)malloc(3 * count * sizeof(double));
    w->grown = (double *)malloc(count * sizeof(double));
    w->stamp = (uint32_t *)calloc(count, sizeof(uint32_t));
    w->scratch = (int32_t *)malloc(count * sizeof(int32_t));
    if (!w->xyz || !w->grown || !w->stamp || !w->scratch) {
        sc_free(w);
        return -1;
    }
    if (n > 0) {
        memcpy(w->xyz, xyz, 3 * (size_t)n * sizeof(double));
        memcpy(w->grown, grown, (size_t)n * sizeof(double));
    }
    w->epoch = 0;
    /* cells about one mean obstacle diameter across, at most ~8 cells per obstacle */
    int dims = 1;
    if (n > 0) {
        double sum = 0.0;
        for (int k = 0; k < n; k++)
            sum += w->grown[k];
        double diameter = 2.0 * sum / n;
        double wanted = diameter > 0 ? ceil(grid_span(w) / diameter) : 1.0;
        double cap = floor(cbrt(CELLS_PER_OBSTACLE * n));
        if (cap < 1)
            cap = 1;
        if (wanted > cap)
            wanted = cap;
        if (wanted > MAX_DIMS)
            wanted = MAX_DIMS;
        dims = wanted < 1 ? 1 : (int)wanted;
    }
    for (;;) {
        int status = build_grid(w, dims);
        if (status == 0)
            return 0;
        if (status < 0 || dims == 1) {
            sc_free(w);
            return -1;
        }
        dims = dims / 2 > 0 ? dims / 2 : 1;
    }
}

int sc_init(sc_world *w, const double *xyz, const double *grown, int n,
            const double center[3], double radius, double wall, double margin)
{
    memset(w, 0, sizeof(*w));
    for (int axis = 0; axis < 3; axis++) {
        w->center[axis] = center[axis];
        w->arena.center[axis] = center[axis];
        w->arena.min[axis] = center[axis] - radius;
        w->arena.max[axis] = center[axis] + radius;
    }
    w->arena.radius = radius;
    w->wall = wall;
    return init_common(w, xyz, grown, n, margin);
}

/* a + b rounded to the nearest double on the side `direction` (+1: >= the exact sum, -1: <=).
 * Knuth's two-sum gives the rounding error exactly (no overflow here: |a + b| is below the box's
 * largest coordinate), so a double p is >= (<=) the result iff it is >= (<=) the exact a + b. */
static double sum_rounded(double a, double b, int direction)
{
    double s = a + b;
    double bb = s - a;
    double error = (a - (s - bb)) + (b - bb);  /* exact: a + b = s + error */
    if (direction > 0 && error > 0)
        return nextafter(s, INFINITY);
    if (direction < 0 && error < 0)
        return nextafter(s, -INFINITY);
    return s;
}

int sc_init_box(sc_world *w, const double *xyz, const double *grown, int n,
                const double min[3], const double max[3], double rim, double margin)
{
    memset(w, 0, sizeof(*w));
    w->arena.box = 1;
    for (int axis = 0; axis < 3; axis++) {
        w->arena.min[axis] = min[axis];
        w->arena.max[axis] = max[axis];
        w->arena.center[axis] = w->center[axis] = min[axis] / 2 + max[axis] / 2;
        w->lo[axis] = sum_rounded(min[axis], rim, +1);
        w->hi[axis] = sum_rounded(max[axis], -rim, -1);
    }
    return init_common(w, xyz, grown, n, margin);
}

double sc_arena_diameter(const sc_arena *arena)
{
    if (!arena->box)
        return 2 * arena->radius;
    double d[3];
    for (int axis = 0; axis < 3; axis++)
        d[axis] = arena->max[axis] - arena->min[axis];
    return sqrt((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]);
}

double sc_arena_reach(const sc_arena *arena, const double p[3])
{
    if (!arena->box) {
        double dx = p[0] - arena->center[0], dy = p[1] - arena->center[1], dz = p[2] - arena->center[2];
        return sqrt((dx * dx + dy * dy) + dz * dz) + arena->radius;
    }
    double d[3];
    for (int axis = 0; axis < 3; axis++) {
        double below = fabs(p[axis] - arena->min[axis]), above = fabs(arena->max[axis] - p[axis]);
        d[axis] = below > above ? below : above;
    }
    return sqrt((d[0] * d[0] + d[1] * d[1]) + d[2] * d[2]);
}

void sc_free(sc_world *w)
{
    free(w->xyz);
    free(w->grown);
    free(w->cell_start);
    free(w->items);
    free(w->stamp);
    free(w->scratch);
    memset(w, 0, sizeof(*w));
}

/* The obstacles to decide for the box [lo, hi]: a cell's own list when the box
 * sits in one cell (no copy), else a de-duplicated list in w->scratch. */
static int near_list(sc_world *w, const double lo[3], const double hi[3], const int32_t **list)
{
    int a[3], b[3];
    cell_range(w, lo, hi, a, b);
    if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) {
        size_t cell = cell_index(w, a[0], a[1], a[2]);
        *list = w->items + w->cell_start[cell];
        return w->cell_start[cell + 1] - w->cell_start[cell];
    }
    if (++w->epoch == 0) {  /* wrapped: forget every stamp */
        memset(w->stamp, 0, (size_t)(w->n > 0 ? w->n : 1) * sizeof(uint32_t));
        w->epoch = 1;
    }
    uint32_t epoch = w->epoch;
    int count = 0;
    for (int i = a[0]; i <= b[0]; i++)
        for (int j = a[1]; j <= b[1]; j++)
            for (int l = a[2]; l <= b[2]; l++) {
                size_t cell = cell_index(w, i, j, l);
                for (int32_t s = w->cell_start[cell]; s < w->cell_start[cell + 1]; s++) {
                    int32_t k = w->items[s];
                    if (w->stamp[k] != epoch) {
                        w->stamp[k] = epoch;
                        w->scratch[count++] = k;
                    }
                }
            }
    *list = w->scratch;
    return count;
}

int sc_candidates(sc_world *w, const double lo[3], const double hi[3], int32_t *out)
{
    const int32_t *list;
    int count = near_list(w, lo, hi, &list);
    if (list != out)
        memmove(out, list, (size_t)count * sizeof(int32_t));
    return count;
}

/* |c - p| > g, as geometry.py computes it: sqrt(((c-p)x^2 + (c-p)y^2) + (c-p)z^2). */
static inline int clear_of_point(const double *c, double g, const double p[3])
{
    double ex = c[0] - p[0], ey = c[1] - p[1], ez = c[2] - p[2];
    return sqrt((ex * ex + ey * ey) + ez * ez) > g;
}

/* dist(segment p -> p + d, c) > g, as geometry.segment_point_distances computes it. */
static inline int clear_of_segment(const double *c, double g, const double p[3], const double d[3], double dd)
{
    double t = 0.0;
    if (dd != 0.0) {
        double rx = c[0] - p[0], ry = c[1] - p[1], rz = c[2] - p[2];
        t = ((rx * d[0] + ry * d[1]) + rz * d[2]) / dd;
        t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    }
    double ex = c[0] - (p[0] + t * d[0]);
    double ey = c[1] - (p[1] + t * d[1]);
    double ez = c[2] - (p[2] + t * d[2]);
    return sqrt((ex * ex + ey * ey) + ez * ez) > g;
}

int sc_inside_wall(const sc_world *w, const double p[3])
{
    if (w->arena.box)  /* false for NaN too */
        return p[0] >= w->lo[0] && p[0] <= w->hi[0] && p[1] >= w->lo[1] && p[1] <= w->hi[1]
               && p[2] >= w->lo[2] && p[2] <= w->hi[2];
    double dx = p[0] - w->center[0], dy = p[1] - w->center[1], dz = p[2] - w->center[2];
    return sqrt((dx * dx + dy * dy) + dz * dz) <= w->wall;
}

double sc_wall_clearance(const sc_world *w, const double p[3])
{
    if (w->arena.box) {
        double least = INFINITY;
        for (int axis = 0; axis < 3; axis++) {
            double below = p[axis] - w->lo[axis], above = w->hi[axis] - p[axis];
            if (below < least)
                least = below;
            if (above < least)
                least = above;
        }
        return least;
    }
    double dx = p[0] - w->center[0], dy = p[1] - w->center[1], dz = p[2] - w->center[2];
    return w->wall - sqrt((dx * dx + dy * dy) + dz * dz);
}

int sc_point_valid(sc_world *w, const double p[3])
{
    if (!sc_inside_wall(w, p))
        return 0;  /* also refuses NaN and infinities before the grid sees them */
    const int32_t *list;
    int count = near_list(w, p, p, &list);
    for (int s = 0; s < count; s++) {
        int32_t k = list[s];
        if (!clear_of_point(w->xyz + 3 * k, w->grown[k], p))
            return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------ the fast decision
 *
 * Deciding a segment against an obstacle exactly (clear_of_point at both ends, clear_of_segment)
 * costs a division and three square roots.  Most pairs are far from the boundary case: the segment
 * passes well clear of the grown ball, or well inside it.  decide() first computes the squared
 * distance from the centre to the segment without a division or a root, D2 = |r - lambda d|^2
 * (r = c - p, d = q - p, lambda = clamp((r . d) * (1 / |d|^2), 0, 1)), and answers from it when
 * D2 lies outside the band ((g - sigma)^2, (g + sigma)^2); inside the band (and for d = 0, NaN or
 * infinities, where every comparison is false) it runs the exact tests.  The answer is always the
 * exact tests' answer:
 *
 * Let S = |p|_1 + |c|_1 + |d| + g: every coordinate of p, q, c, r and of every intermediate is at
 * most S in size; u = 2^-53.  Each quantity is a short chain of correctly rounded operations on such
 * numbers, so each distance the exact tests compute differs from the true distance D between the
 * segment [p, q] and c (real arithmetic on the given doubles) by less than 40 u S, and D2 differs
 * from D^2 by less than 64 u S^2 = 2^-47 S^2 (the computed lambda may miss the true minimiser by a
 * few u |r| / |d|, which moves the point by a few u |r| along the segment: inside that bound).
 * sigma = margin + 2^-18 S, so gap = 3 sigma^2 / 4 >= 0.75 * 2^-36 S^2, over 1500 times 2^-47 S^2:
 *   D2 > (g + sigma)^2  ==>  D^2 > (g + sigma)^2 - 2^-47 S^2 > (g + sigma/2)^2 (the difference of the
 *        squares is g sigma + gap)  ==>  every exact distance > g + sigma/2 - 40 u S > g: both
 *        endpoints (on the segment) and the segment are clear;
 *   D2 < (g - sigma)^2, used only when g > sigma  ==>  D^2 < (g - sigma/2)^2 (the difference is
 *        g sigma - gap > sigma^2 / 4)  ==>  the exact segment distance < g - sigma/2 + 40 u S < g: the
 *        segment test fails, blocked.
 * tests/test_compiled_checker.py puts segments at, just inside and just beyond the band's edges
 * and at the exact boundary, against the closed form in spherebench.geometry. */

/* 2^-18: sigma's share of the magnitudes (see above) */
#define BAND_SCALE 3.814697265625e-06

/* The exact answer for obstacle c (grown radius g) and segment p -> p + d (q = p + d as given):
 * 1 clear, 0 blocked. */
static inline int decide_exact(const double *c, double g, const double p[3], const double q[3], const double d[3],
                               double dd)
{
    return clear_of_point(c, g, p) && clear_of_point(c, g, q) && clear_of_segment(c, g, p, d, dd);
}

/* The band's edges for obstacle (c, g) seen from p with motions up to `reach` long */
static inline void band(const sc_world *w, const double *c, double g, const double p[3], double reach, double *lo2,
                        double *hi2)
{
    double size = fabs(p[0]) + fabs(p[1]) + fabs(p[2]) + fabs(c[0]) + fabs(c[1]) + fabs(c[2]) + reach + g;
    double sigma = w->margin + BAND_SCALE * size;
    *hi2 = (g + sigma) * (g + sigma);
    *lo2 = g > sigma ? (g - sigma) * (g - sigma) : -1.0;
}

/* D2 for r = c - p and the motion d (dd = |d|^2, inv = 1 / dd) */
static inline double fast_d2(const double r[3], const double d[3], double inv)
{
    double s = (r[0] * d[0] + r[1] * d[1]) + r[2] * d[2];
    double lambda = s * inv;
    lambda = lambda > 0.0 ? lambda : 0.0;
    lambda = lambda < 1.0 ? lambda : 1.0;
    double ex = r[0] - lambda * d[0], ey = r[1] - lambda * d[1], ez = r[2] - lambda * d[2];
    return (ex * ex + ey * ey) + ez * ez;
}

/* d2[i] = fast_d2(r, (dx[i], dy[i], dz[i]), inv[i]) for i < m, the same operations two at a time
 * where the compiler has vectors (the arrays are CHUNK long, so the pair past an odd m is there;
 * its answer is not used) */
#if defined(__GNUC__) || defined(__clang__)
typedef double pair __attribute__((vector_size(16)));
typedef long long pair_mask __attribute__((vector_size(16)));
static inline pair pick(pair_mask take, pair yes, pair no)
{
    return (pair)((take & (pair_mask)yes) | (~take & (pair_mask)no));
}
static void fast_d2_many(const double r[3], const double *dx, const double *dy, const double *dz, const double *inv,
                         int m, double *d2)
{
    const pair rx = {r[0], r[0]}, ry = {r[1], r[1]}, rz = {r[2], r[2]}, zero = {0.0, 0.0}, one = {1.0, 1.0};
    for (int i = 0; i < m; i += 2) {
        pair x, y, z, v;
        memcpy(&x, dx + i, sizeof(x));
        memcpy(&y, dy + i, sizeof(y));
        memcpy(&z, dz + i, sizeof(z));
        memcpy(&v, inv + i, sizeof(v));
        pair lambda = ((rx * x + ry * y) + rz * z) * v;
        lambda = pick(lambda > zero, lambda, zero);  /* as lambda > 0 ? lambda : 0 (NaN: 0) */
        lambda = pick(lambda < one, lambda, one);
        pair ex = rx - lambda * x, ey = ry - lambda * y, ez = rz - lambda * z;
        pair out = (ex * ex + ey * ey) + ez * ez;
        memcpy(d2 + i, &out, sizeof(out));
    }
}
#else
static void fast_d2_many(const double r[3], const double *dx, const double *dy, const double *dz, const double *inv,
                         int m, double *d2)
{
    for (int i = 0; i < m; i++) {
        double d[3] = {dx[i], dy[i], dz[i]};
        d2[i] = fast_d2(r, d, inv[i]);
    }
}
#endif

/* Every point within `reach` of p passes sc_inside_wall when this holds (p's clearance exceeds the
 * reach by a slack far above the rounding of |q - C| or of q - lo and hi - q, as for the band above): the
 * region inside the wall, ball or box, is convex and sc_wall_clearance is the distance to its edge. */
static inline int wall_clears(const sc_world *w, const double p[3], double reach)
{
    double size = fabs(p[0]) + fabs(p[1]) + fabs(p[2]) + fabs(w->center[0]) + fabs(w->center[1]) + fabs(w->center[2])
                  + fabs(w->wall) + reach;
    if (w->arena.box)  /* a box's clearance is p - lo or hi - p: their size matters, not a wall radius */
        for (int axis = 0; axis < 3; axis++)
            size += fabs(w->lo[axis]) + fabs(w->hi[axis]);
    return sc_wall_clearance(w, p) > reach + w->margin + BAND_SCALE * size;
}

int sc_motion_valid(sc_world *w, const double p[3], const double q[3])
{
    if (!sc_inside_wall(w, p) || !sc_inside_wall(w, q))
        return 0;  /* the ball and the box are convex: the whole segment is inside too */
    double lo[3], hi[3], d[3];
    for (int axis = 0; axis < 3; axis++) {
        lo[axis] = p[axis] < q[axis] ? p[axis] : q[axis];
        hi[axis] = p[axis] < q[axis] ? q[axis] : p[axis];
        d[axis] = q[axis] - p[axis];
    }
    double dd = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
    double inv = 1.0 / dd, reach = sqrt(dd);
    const int32_t *list;
    int count = near_list(w, lo, hi, &list);
    for (int s = 0; s < count; s++) {
        int32_t k = list[s];
        const double *c = w->xyz + 3 * k;
        double g = w->grown[k];
        double r[3] = {c[0] - p[0], c[1] - p[1], c[2] - p[2]};
        double d2 = fast_d2(r, d, inv), lo2, hi2;
        band(w, c, g, p, reach, &lo2, &hi2);
        if (d2 > hi2)
            continue;
        if (d2 < lo2 || !decide_exact(c, g, p, q, d, dd))
            return 0;
    }
    return 1;
}

#define CHUNK SC_CHUNK

void sc_motions_within(sc_world *w, const double p[3], const double *targets, int n, const double lo[3],
                       const double hi[3], double reach2, unsigned char *out)
{
    if (n <= 0)
        return;
    /* p's own point rule: the wall here, the obstacles from the candidates below (the box holds p, so
     * they include every obstacle of p's own query) */
    if (!sc_inside_wall(w, p)) {
        memset(out, 0, (size_t)n);
        return;
    }
    double dx[CHUNK], dy[CHUNK], dz[CHUNK], dd[CHUNK], inv[CHUNK], d2[CHUNK];
    int m = n;
    /* a NaN or infinite reach (or target, below) takes the exact wall rule */
    double reach = sqrt(reach2);
    uint32_t ok = 0;  /* bit i: motion i passes so far */
    if (reach < INFINITY && wall_clears(w, p, reach))
        ok = m == 32 ? 0xffffffffu : (1u << m) - 1u;
    else
        for (int i = 0; i < m; i++)
            ok |= (uint32_t)sc_inside_wall(w, targets + 3 * i) << i;
    int prepared = 0;  /* the motions' arrays are filled at the first obstacle that needs them */
    const int32_t *list;
    int count = near_list(w, lo, hi, &list);
    for (int s = 0; s < count && ok; s++) {
        int32_t k = list[s];
        const double *c = w->xyz + 3 * k;
        double g = w->grown[k];
        double r[3] = {c[0] - p[0], c[1] - p[1], c[2] - p[2]};
        double rr = (r[0] * r[0] + r[1] * r[1]) + r[2] * r[2];
        /* A sphere farther from p than g + the longest motion clears every motion and
         * endpoint by a wide margin (1e-9 relative, far above rounding): skip it. */
        double far = g + reach + w->margin;
        if (rr > far * far * (1.0 + 1e-9))
            continue;
        if (!(sqrt(rr) > g)) {  /* clear_of_point(c, g, p): p itself is invalid */
            memset(out, 0, (size_t)n);
            return;
        }
        if (!prepared) {
            for (int i = 0; i < m; i++) {
                const double *q = targets + 3 * i;
                dx[i] = q[0] - p[0];
                dy[i] = q[1] - p[1];
                dz[i] = q[2] - p[2];
                dd[i] = (dx[i] * dx[i] + dy[i] * dy[i]) + dz[i] * dz[i];
                inv[i] = 1.0 / dd[i];
            }
            if (m % 2)  /* the pair past an odd m: initialised, unused */
                dx[m] = dy[m] = dz[m] = inv[m] = 0.0;
            prepared = 1;
        }
        double lo2, hi2;
        band(w, c, g, p, reach, &lo2, &hi2);
        /* the fast decision for every motion; the exact tests only for those whose D2 fell in the band */
        fast_d2_many(r, dx, dy, dz, inv, m, d2);
        uint32_t blocked = 0, unsure = 0;
        for (int i = 0; i < m; i++) {
            blocked |= (uint32_t)(d2[i] < lo2) << i;
            unsure |= (uint32_t)!(d2[i] > hi2) << i;
        }
        ok &= ~blocked;
        unsure &= ok;
        for (int i = 0; unsure && i < m; i++) {
            if (!((unsure >> i) & 1u))
                continue;
            const double *q = targets + 3 * i;
            double d[3] = {dx[i], dy[i], dz[i]};
            if (!clear_of_point(c, g, q) || !clear_of_segment(c, g, p, d, dd[i]))
                ok &= ~(1u << i);
        }
    }
    for (int i = 0; i < m; i++)
        out[i] = (unsigned char)((ok >> i) & 1u);
}

void sc_motions_from(sc_world *w, const double p[3], const double *targets, int n, unsigned char *out)
{
    for (int first = 0; first < n; first += SC_CHUNK) {
        int m = n - first < SC_CHUNK ? n - first : SC_CHUNK;
        const double *chunk = targets + 3 * first;
        double lo[3] = {p[0], p[1], p[2]}, hi[3] = {p[0], p[1], p[2]};
        double reach2 = 0.0;
        for (int i = 0; i < m; i++) {
            const double *q = chunk + 3 * i;
            double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
            double length2 = (dx * dx + dy * dy) + dz * dz;
            if (!(length2 <= reach2))  /* NaN too: it reaches sc_motions_within as the reach */
                reach2 = reach2 != reach2 ? reach2 : length2;
            for (int axis = 0; axis < 3; axis++) {
                if (q[axis] < lo[axis]) lo[axis] = q[axis];
                if (q[axis] > hi[axis]) hi[axis] = q[axis];
            }
        }
        sc_motions_within(w, p, chunk, m, lo, hi, reach2, out + first);
    }
}
