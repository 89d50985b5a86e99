/* The contract's validity rule for sphere worlds, in plain C99.
 *
 * Shared by the Python extension (spherebench._core) and the C++ OMPL harness in
 * benchmarks/perf/, so both sides of every speed ratio answer with the same
 * code.  Decisions are the closed form of toolkit/geometry.py, written in the
 * same order of operations (compile with -ffp-contract=off so no fused
 * multiply-add changes a rounding):
 *
 *   point p valid   iff p inside the wall  and  |p - c_k| > r_k + rim for all k
 *   motion p->q     iff p, q valid and dist(segment, c_k) > r_k + rim for all k
 *
 * "Inside the wall": |p - C| <= R - rim for the paper's ball; for an
 * axis-aligned box, min + rim <= p <= max - rim on every axis, exactly: the
 * shrunk faces are rounded inward once, to the nearest doubles on the valid
 * side of the exact min + rim and max - rim (sc_init_box), so the comparison
 * of a double p with them is the rational rule itself.  Both arenas are
 * convex, so valid endpoints keep a whole segment inside.
 *
 * Broad phase: a uniform grid of cubic cells over the arena's bounding box
 * (a cube round the ball; the box itself), cells about one obstacle across,
 * capped at ~8 cells per obstacle (memory O(n)).  Each
 * obstacle is listed in every cell its grown bounding box (plus a margin)
 * touches, so the cells a query's box touches hold every obstacle that can
 * matter: a superset, decided exactly afterwards.  For obstacles spread
 * through the arena a query looks at O(1) of them, whatever their number.
 *
 * Nothing here counts checks; callers count, so the count means the same
 * thing for every planner (see toolkit/validity.py).
 */
#ifndef SPHERE_CHECKER_H
#define SPHERE_CHECKER_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The arena: the paper's ball (center, radius) or an axis-aligned box (min, max).  For a ball,
 * min and max are its bounding cube, center +- radius. */
typedef struct {
    int box;              /* 0: ball, 1: box */
    double center[3];     /* the ball's centre C (a box: its midpoint, for nothing but reference) */
    double radius;        /* the ball's radius R (a box: 0) */
    double min[3], max[3];  /* the arena's bounding box */
} sc_arena;

typedef struct {
    double center[3];     /* boundary centre C (a box: its midpoint) */
    double wall;          /* R - rim: the largest valid |p - C| (a box: unused) */
    sc_arena arena;
    double lo[3], hi[3];  /* a box: the faces shrunk by the rim, rounded inward (the valid p are lo <= p <= hi) */
    double margin;        /* slack added to every box, far above rounding error */
    int n;                /* obstacle count */
    double *xyz;          /* (n, 3) centres */
    double *grown;        /* (n,) radius + rim */
    /* grid */
    double origin[3];
    double inv_cell;
    int dims;             /* cells along the longest axis (the ball: along every axis) */
    int axis_dims[3];     /* cells along each axis (cubic cells) */
    int32_t *cell_start;  /* (cells + 1) CSR offsets into items */
    int32_t *items;       /* obstacle indices, cell by cell */
    uint32_t *stamp;      /* (n,) last query that listed each obstacle: de-duplication */
    uint32_t epoch;
    int32_t *scratch;     /* (n,) candidate buffer */
} sc_world;

/* Build the checker for a ball arena.  xyz (n*3) and grown (n) are copied.  Returns 0, or -1 when
 * out of memory. */
int sc_init(sc_world *w, const double *xyz, const double *grown, int n,
            const double center[3], double radius, double wall, double margin);

/* Build the checker for the box arena [min, max] (min < max on every axis) with safety rim `rim`
 * (2 rim < max - min on every axis).  Returns 0, or -1 when out of memory. */
int sc_init_box(sc_world *w, const double *xyz, const double *grown, int n,
                const double min[3], const double max[3], double rim, double margin);
void sc_free(sc_world *w);

/* Obstacles whose grown sphere may meet the box [lo, hi] (a superset), written to
 * out (room for n); returns how many.  Order: grid order, each index once. */
int sc_candidates(sc_world *w, const double lo[3], const double hi[3], int32_t *out);

/* |p - C| <= R - rim (a box: lo <= p <= hi on every axis): the boundary half of the point rule. */
int sc_inside_wall(const sc_world *w, const double p[3]);

/* how far p lies inside the wall (R - rim - |p - C| for a ball; for a box the least of
   p - (min + rim) and (max - rim) - p over the axes); negative outside */
double sc_wall_clearance(const sc_world *w, const double p[3]);

/* The arena's diameter (2 R; a box: its diagonal) and the farthest any point of the arena lies
 * from p (|p - C| + R; a box: the distance to its farthest corner): the lattice searches' ranges. */
double sc_arena_diameter(const sc_arena *arena);
double sc_arena_reach(const sc_arena *arena, const double p[3]);

/* The point rule. */
int sc_point_valid(sc_world *w, const double p[3]);

/* The motion rule (both endpoints and the exact segment). */
int sc_motion_valid(sc_world *w, const double p[3], const double q[3]);

/* out[i] = motion rule for p -> targets[i] (targets: n*3), one broad-phase query per SC_CHUNK targets. */
void sc_motions_from(sc_world *w, const double p[3], const double *targets, int n, unsigned char *out);

/* sc_motions_from for at most SC_CHUNK targets whose box [lo, hi] (holding p and every target) and
 * an upper bound reach2 on every |target - p|^2 as computed in doubles, (dx*dx + dy*dy) + dz*dz,
 * the caller knows (a lattice search knows them from the lattice): the same answers. */
#define SC_CHUNK 32
void sc_motions_within(sc_world *w, const double p[3], const double *targets, int n, const double lo[3],
                       const double hi[3], double reach2, unsigned char *out);

#ifdef __cplusplus
}
#endif

#endif
