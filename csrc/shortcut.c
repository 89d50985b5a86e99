/* Exact shortcutting in C; see shortcut.h and planners/spec/shortcut.py (the
 * specification: each function here has its namesake there). */
#include "shortcut.h"  /* first: core_clock.h sets _POSIX_C_SOURCE */

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ------------------------------------------------------------------ points */

typedef struct {
    double *xyz;         /* rows of 3 */
    long long n, capacity;
} points;

static int points_reserve(points *p, long long capacity)
{
    if (capacity <= p->capacity)
        return 0;
    long long grown = p->capacity ? 2 * p->capacity : 64;
    if (grown < capacity)
        grown = capacity;
    double *xyz = (double *)realloc(p->xyz, (size_t)grown * 3 * sizeof(double));
    if (!xyz)
        return -1;
    p->xyz = xyz;
    p->capacity = grown;
    return 0;
}

static int points_push(points *p, const double q[3])
{
    if (points_reserve(p, p->n + 1) < 0)
        return -1;
    memcpy(p->xyz + 3 * p->n++, q, 3 * sizeof(double));
    return 0;
}

#define ROW(p, i) ((p)->xyz + 3 * (i))

/* ------------------------------------------------------------------ arithmetic, as the specification's */

static double norm(double x, double y, double z)
{
    return sqrt((x * x + y * y) + z * z);
}

static double dist(const double p[3], const double q[3])
{
    return norm(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
}

static double dot(const double u[3], const double v[3])
{
    return (u[0] * v[0] + u[1] * v[1]) + u[2] * v[2];
}

static double length_of(const points *p)
{
    double total = 0.0;
    for (long long i = 0; i + 1 < p->n; i++)
        total += dist(ROW(p, i), ROW(p, i + 1));
    return total;
}

static double two_segments(const double a[3], const double x[3], const double b[3])
{
    return dist(a, x) + dist(x, b);
}

/* the unit vector along the part of w across the unit vector e1; 0 if w is (nearly) along e1 */
static int across(const double w[3], const double e1[3], double out[3])
{
    double along = dot(w, e1);
    double off[3] = {w[0] - along * e1[0], w[1] - along * e1[1], w[2] - along * e1[2]};
    double size = sqrt(dot(off, off));
    if (!(size > 1e-12 * sqrt(dot(w, w))))
        return 0;
    for (int m = 0; m < 3; m++)
        out[m] = off[m] / size;
    return 1;
}

static void turn(double x, double y, double angle, double out[2])
{
    double c = cos(angle), s = sin(angle);
    out[0] = c * x - s * y;
    out[1] = s * x + c * y;
}

static void corner(const double a[3], const double v[3], const double b[3], double s, double p[3], double q[3])
{
    for (int m = 0; m < 3; m++) {
        p[m] = v[m] + s * (a[m] - v[m]);
        q[m] = v[m] + s * (b[m] - v[m]);
    }
}

/* ------------------------------------------------------------------ the shortcutting */

typedef struct {
    sc_world *w;
    const sp_params *p;
    long long motions;
    int32_t *near;           /* most_blocking's candidates: room for every obstacle */
    core_clock *clock;       /* looked at before every vertex and every PULL_CHUNK motions */
} shortcut;

/* pull asks the motions from one vertex to all later ones in chunks of this many, looking at the clock
 * between them: a long path's first vertex alone would otherwise be a long call */
#define PULL_CHUNK 4096
/* what the steps return when the clock stopped them */
#define STOPPED 1

static int clear(shortcut *s, const double p[3], const double q[3])
{
    s->motions++;
    return sc_motion_valid(s->w, p, q);
}

/* from each kept vertex, the farthest later vertex (within window; < 0: any) in exact line of sight:
 * 0, -1 no memory, or STOPPED */
static int pull(shortcut *s, const points *in, int window, points *out)
{
    out->n = 0;
    if (points_push(out, ROW(in, 0)) < 0)
        return -1;
    long long here = 0, last = in->n - 1;
    while (here < last) {
        long long end = window < 0 || here + window > last ? last : here + window;
        long long count = end - here;
        /* The farthest vertex in sight, asked from the far end back: the first that passes is the
         * answer (the batched query the specification makes gives the same), and all `count`
         * motions are counted as the specification asks them. */
        long long reached = 0;  /* the next vertex is always in sight */
        for (long long k = count - 1; k > 0; k--) {
            if ((count - 1 - k) % PULL_CHUNK == 0 && clock_stop(s->clock))
                return STOPPED;
            if (sc_motion_valid(s->w, ROW(in, here), ROW(in, here + 1 + k))) {
                reached = k;
                break;
            }
        }
        s->motions += count;
        here += 1 + reached;
        if (points_push(out, ROW(in, here)) < 0)
            return -1;
    }
    return 0;
}

/* the obstacle whose grown ball segment ab goes deepest into (the first of equals), or -1 */
static int most_blocking(const shortcut *s, const double a[3], const double b[3])
{
    sc_world *w = s->w;
    if (w->n <= 0)
        return -1;
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double dd = (d[0] * d[0] + d[1] * d[1]) + d[2] * d[2];
    /* Only a ball that meets the segment has a gap <= 0, and every such ball is among the checker's
     * candidates for the segment's box (a superset; the rest clear it by the grid's margin, far above
     * rounding, so their computed gaps are > 0): the least gap is found among them, ties to the
     * lowest index as in the specification's scan of every obstacle. */
    double lo[3], hi[3];
    for (int m = 0; m < 3; m++) {
        lo[m] = a[m] < b[m] ? a[m] : b[m];
        hi[m] = a[m] < b[m] ? b[m] : a[m];
    }
    int count = sc_candidates(w, lo, hi, s->near);
    int best = -1;
    double best_gap = INFINITY;
    for (int item = 0; item < count; item++) {
        int k = s->near[item];
        const double *c = w->xyz + 3 * k;
        double distance;
        if (dd == 0.0) {
            distance = norm(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
        } else {
            double t = (((c[0] - a[0]) * d[0] + (c[1] - a[1]) * d[1]) + (c[2] - a[2]) * d[2]) / dd;
            t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
            distance = norm(c[0] - (a[0] + t * d[0]), c[1] - (a[1] + t * d[1]), c[2] - (a[2] + t * d[2]));
        }
        double gap = distance - w->grown[k];
        if (gap < best_gap || (gap == best_gap && k < best)) {
            best = k;
            best_gap = gap;
        }
    }
    return best_gap > 0.0 ? -1 : best;
}

/* the apexes over ball k between a and b (see the specification), the one nearer to x first; how many */
static int apexes(const shortcut *s, const double a[3], const double x[3], const double b[3], int k,
                  double tops[2][3])
{
    const double *centre = s->w->xyz + 3 * k;
    double radius = s->w->grown[k];
    double span = dist(b, a);
    double e1[3] = {(b[0] - a[0]) / span, (b[1] - a[1]) / span, (b[2] - a[2]) / span};
    double w[3] = {centre[0] - a[0], centre[1] - a[1], centre[2] - a[2]};
    double e2[3];
    if (!across(w, e1, e2)) {
        double ax[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]};
        if (!across(ax, e1, e2))
            return 0;
    }
    double cx = dot(w, e1), cy = dot(w, e2);
    double da = sqrt(cx * cx + cy * cy);
    double db = sqrt((cx - span) * (cx - span) + cy * cy);
    if (!(da > radius && db > radius))
        return 0;
    double turn_a = asin(radius / da), turn_b = asin(radius / db);
    double distance[2];
    int found = 0;
    for (int side = 0; side < 2; side++) {
        double sign = side == 0 ? 1.0 : -1.0;
        double ua[2], ub[2];
        turn(cx / da, cy / da, sign * turn_a, ua);
        turn((cx - span) / db, cy / db, -sign * turn_b, ub);
        double cross = ua[0] * ub[1] - ua[1] * ub[0];
        if (fabs(cross) < 1e-12)
            continue;
        double sa = span * ub[1] / cross, tb = span * ua[1] / cross;
        if (!(sa > 0.0 && tb > 0.0))
            continue;
        double p[3];
        for (int m = 0; m < 3; m++)
            p[m] = a[m] + sa * ua[0] * e1[m] + sa * ua[1] * e2[m];
        double stretch = 1.0 + s->p->tolerance / dist(p, centre);
        for (int m = 0; m < 3; m++)
            tops[found][m] = centre[m] + (p[m] - centre[m]) * stretch;
        distance[found] = dist(tops[found], x);
        found++;
    }
    if (found == 2) {
        /* Python's order of (distance, point) tuples */
        int swap = distance[1] < distance[0];
        if (distance[1] == distance[0])
            for (int m = 0; m < 3; m++)
                if (tops[1][m] != tops[0][m]) {
                    swap = tops[1][m] < tops[0][m];
                    break;
                }
        if (swap) {
            double keep[3];
            memcpy(keep, tops[0], sizeof(keep));
            memcpy(tops[0], tops[1], sizeof(keep));
            memcpy(tops[1], keep, sizeof(keep));
        }
    }
    return found;
}

typedef struct {
    double target[3];
    int bisect;
} move;

/* where vertex x (between a and b) tries to go, in order; how many */
static int moves(const shortcut *s, const double a[3], const double x[3], const double b[3], move out[2])
{
    double ex = b[0] - a[0], ey = b[1] - a[1], ez = b[2] - a[2];
    double ee = (ex * ex + ey * ey) + ez * ez;
    if (ee == 0.0)
        return 0;
    int ball = most_blocking(s, a, b);
    if (ball < 0) {
        double t = (((x[0] - a[0]) * ex + (x[1] - a[1]) * ey) + (x[2] - a[2]) * ez) / ee;
        t = t > 0.0 ? t : 0.0;  /* Python's min(1.0, max(0.0, t)) */
        t = t < 1.0 ? t : 1.0;
        out[0].target[0] = a[0] + t * ex;
        out[0].target[1] = a[1] + t * ey;
        out[0].target[2] = a[2] + t * ez;
        out[0].bisect = 1;
        return 1;
    }
    double tops[2][3];
    int found = apexes(s, a, x, b, ball, tops);
    if (found == 0)
        return 0;
    if (found == 2 && two_segments(a, tops[1], b) < two_segments(a, tops[0], b)) {
        memcpy(out[0].target, tops[1], sizeof(tops[1]));
        out[0].bisect = 0;  /* the other way round: a jump, no bisection */
        memcpy(out[1].target, tops[0], sizeof(tops[0]));
        out[1].bisect = 1;
        return 2;
    }
    memcpy(out[0].target, tops[0], sizeof(tops[0]));
    out[0].bisect = 1;
    return 1;
}

/* the furthest valid point from x toward target (see the specification): 1 and there, distance; or 0 */
static int furthest_move(shortcut *s, const double a[3], const double x[3], const double target[3],
                         const double b[3], int bisect, double there[3], double *distance)
{
    double tolerance = s->p->tolerance;
    double dx = target[0] - x[0], dy = target[1] - x[1], dz = target[2] - x[2];
    double span = norm(dx, dy, dz);
    if (span <= tolerance)
        return 0;
    double q[3] = {x[0] + 1.0 * dx, x[1] + 1.0 * dy, x[2] + 1.0 * dz};
    if (clear(s, a, q) && clear(s, q, b)) {
        memcpy(there, q, sizeof(q));
        *distance = span;
        return 1;
    }
    if (!bisect)
        return 0;
    double low = tolerance / span, high = 1.0;
    q[0] = x[0] + low * dx;
    q[1] = x[1] + low * dy;
    q[2] = x[2] + low * dz;
    if (!(clear(s, a, q) && clear(s, q, b)))
        return 0;
    while ((high - low) * span > tolerance && high - low > s->p->relax_resolution) {
        double middle = 0.5 * (low + high);
        q[0] = x[0] + middle * dx;
        q[1] = x[1] + middle * dy;
        q[2] = x[2] + middle * dz;
        if (clear(s, a, q) && clear(s, q, b))
            low = middle;
        else
            high = middle;
    }
    there[0] = x[0] + low * dx;
    there[1] = x[1] + low * dy;
    there[2] = x[2] + low * dz;
    *distance = low * span;
    return 1;
}

static double relax_vertex(shortcut *s, points *p, long long i)
{
    const double *a = ROW(p, i - 1), *b = ROW(p, i + 1);
    double *x = ROW(p, i);
    move tries[2];
    int count = moves(s, a, x, b, tries);
    double moved = 0.0;
    for (int m = 0; m < count; m++) {
        double there[3], distance;
        if (!furthest_move(s, a, x, tries[m].target, b, tries[m].bisect, there, &distance))
            continue;
        if (two_segments(a, there, b) < two_segments(a, x, b)) {
            memcpy(x, there, sizeof(there));
            moved += distance;
        }
    }
    return moved;
}

/* replace vertices i and i + 1 by one apex between i - 1 and i + 2, if valid and shorter */
static int merge(shortcut *s, points *p, long long i)
{
    const double *a = ROW(p, i - 1), *v = ROW(p, i), *w = ROW(p, i + 1), *b = ROW(p, i + 2);
    int ball = most_blocking(s, a, b);
    if (ball < 0)
        return 0;
    double middle[3] = {(v[0] + w[0]) / 2, (v[1] + w[1]) / 2, (v[2] + w[2]) / 2};
    double before = dist(a, v) + dist(v, w) + dist(w, b);
    double tops[2][3];
    int found = apexes(s, a, middle, b, ball, tops);
    int order[2] = {0, 1};
    if (found == 2 && two_segments(a, tops[1], b) < two_segments(a, tops[0], b)) {
        order[0] = 1;
        order[1] = 0;
    }
    for (int f = 0; f < found; f++) {
        const double *top = tops[order[f]];
        if (two_segments(a, top, b) < before && clear(s, a, top) && clear(s, top, b)) {
            memcpy(ROW(p, i), top, 3 * sizeof(double));
            memmove(ROW(p, i + 1), ROW(p, i + 2), (size_t)(p->n - i - 2) * 3 * sizeof(double));
            p->n--;
            return 1;
        }
    }
    return 0;
}

/* 0, or STOPPED (every move made so far is valid: the path stays valid) */
static int relax(shortcut *s, points *p, int sweeps)
{
    double length = length_of(p);
    for (int sweep = 0; sweep < sweeps; sweep++) {
        double moved = 0.0;
        for (long long i = 1; i < p->n - 1; i++) {
            if (clock_stop(s->clock))
                return STOPPED;
            double step = relax_vertex(s, p, i);
            if (step > moved)
                moved = step;
            if (i + 2 < p->n && merge(s, p, i))
                moved = INFINITY;
        }
        double shorter = length_of(p);
        if (moved <= s->p->tolerance || length - shorter < s->p->min_sweep_gain * shorter)
            return 0;
        length = shorter;
    }
    return 0;
}

/* [v + s (a - v), v + s (b - v)] for the largest s <= 1/2 that passes: 2 points, or 1 (v) */
static int deepest_cut(shortcut *s, const double a[3], const double v[3], const double b[3], double cut[2][3])
{
    double low = 0.0, high = 0.5, p[3], q[3];
    corner(a, v, b, high, p, q);
    if (clear(s, p, q)) {
        low = high;
    } else {
        for (int h = 0; h < s->p->cut_halvings; h++) {
            double middle = 0.5 * (low + high);
            corner(a, v, b, middle, p, q);
            if (clear(s, p, q))
                low = middle;
            else
                high = middle;
        }
    }
    if (low != 0.0) {
        corner(a, v, b, low, p, q);
        if (clear(s, a, p) && clear(s, q, b)) {
            memcpy(cut[0], p, sizeof(p));
            memcpy(cut[1], q, sizeof(q));
            return 2;
        }
    }
    memcpy(cut[0], v, 3 * sizeof(double));
    return 1;
}

/* 0, -1 no memory, or STOPPED */
static int cut_corners(shortcut *s, const points *in, double straight, points *out)
{
    out->n = 0;
    if (points_push(out, ROW(in, 0)) < 0)
        return -1;
    for (long long i = 1; i < in->n - 1; i++) {
        if (clock_stop(s->clock))
            return STOPPED;
        double a[3];
        memcpy(a, ROW(out, out->n - 1), sizeof(a));
        const double *v = ROW(in, i), *b = ROW(in, i + 1);
        if (dist(a, v) + dist(v, b) - dist(a, b) < straight) {
            if (points_push(out, v) < 0)
                return -1;
            continue;
        }
        double cut[2][3];
        int count = deepest_cut(s, a, v, b, cut);
        for (int c = 0; c < count; c++)
            if (points_push(out, cut[c]) < 0)
                return -1;
    }
    return points_push(out, ROW(in, in->n - 1));
}

const char *sp_params_error(const sp_params *p)
{
    if (!(isfinite(p->tolerance) && p->tolerance > 0) || !(isfinite(p->relax_resolution) && p->relax_resolution > 0))
        return "tolerance and relax_resolution must be finite and > 0";
    if (!(isfinite(p->min_sweep_gain) && p->min_sweep_gain >= 0) || !(isfinite(p->min_pass_gain) && p->min_pass_gain >= 0)
        || !(isfinite(p->corner_excess) && p->corner_excess >= 0))
        return "min_sweep_gain, min_pass_gain and corner_excess must be finite and >= 0";
    if (p->max_sweeps < 0 || p->max_sweeps > 1000 || p->pass_sweeps < 0 || p->pass_sweeps > 1000 || p->max_passes < 0
        || p->max_passes > 1000)
        return "max_sweeps, pass_sweeps and max_passes must be between 0 and 1000";
    if (p->cut_halvings < 0 || p->cut_halvings > 64)
        return "cut_halvings must be between 0 and 64";
    if (p->pull_window < 1 && p->pull_window != -1)
        return "pull_window must be >= 1, or -1 for no window";
    return NULL;
}

int sp_shortcut(sc_world *w, const sp_params *params, const double *path, long long n, core_clock *clock,
                double **out, long long *out_n, long long *motions)
{
    shortcut s = {w, params, 0, NULL, clock};
    points current = {NULL, 0, 0}, other = {NULL, 0, 0}, refined = {NULL, 0, 0};
    int status = -1, step;
    *out = NULL;
    *out_n = 0;
    s.near = (int32_t *)malloc((size_t)(w->n > 0 ? w->n : 1) * sizeof(int32_t));
    if (!s.near || points_reserve(&current, n > 0 ? n : 1) < 0)
        goto done;
    memcpy(current.xyz, path, (size_t)n * 3 * sizeof(double));
    current.n = n;
    /* every step below returns 0, -1 (no memory) or STOPPED; `step` keeps the first that is not 0 */
    if (n >= 3) {
        if ((step = pull(&s, &current, -1, &other)) != 0 || (step = relax(&s, &other, params->max_sweeps)) != 0
            || (step = pull(&s, &other, -1, &current)) != 0)
            goto stopped;
        double length = length_of(&current);
        for (int pass = 0; pass < params->max_passes; pass++) {
            if (current.n < 3)
                break;
            if ((step = cut_corners(&s, &current, params->corner_excess * length, &other)) != 0
                || (step = relax(&s, &other, params->pass_sweeps)) != 0
                || (step = pull(&s, &other, params->pull_window, &refined)) != 0)
                goto stopped;
            double shorter = length_of(&refined);
            if (!(shorter < length))
                break;
            double gain = length - shorter;
            points swap = current;
            current = refined;
            refined = swap;
            length = shorter;
            if (gain < params->min_pass_gain * length)
                break;
        }
    }
    *out = current.xyz;
    *out_n = current.n;
    current.xyz = NULL;
    status = 0;
    goto done;
stopped:
    status = step < 0 ? -1 : clock->stopped;
done:
    *motions = s.motions;
    free(current.xyz);
    free(other.xyz);
    free(refined.xyz);
    free(s.near);
    return status;
}
