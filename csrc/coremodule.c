/* spherebench._core: CPython bindings of the C checker, the lattice A*, Lazy Theta*, D* Lite and the shortcutting.
 *
 * Python code uses it only through toolkit/validity.py (the Checker) and
 * planners/lattice/astar.py (lattice_astar), planners/lattice/thetastar.py (lattice_thetastar),
 * planners/lattice/dstarlite.py (DStarLite) and planners/lattice/shortcut.py (shortcut); see those
 * modules for the contract.
 * No numpy C API: arrays cross as buffers (float64 in, bool/uint8 out), so the
 * extension builds against nothing but Python's headers.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

#include "lattice_astar.h"
#include "lattice_dstarlite.h"
#include "lattice_thetastar.h"
#include "shortcut.h"
#include "sphere_checker.h"

/* Use after free: a search runs with the GIL held, but its Ctrl-C check (PyErr_CheckSignals) runs
 * Python signal handlers, which may call anything.  So an object a running search uses counts it in
 * `busy`, and every call that would free or replace what the search reads refuses while busy > 0. */
typedef struct {
    PyObject_HEAD
    sc_world world;
    int ready;
    int busy;                /* searches running on this checker's world */
    long long points, motions, clearances;  /* the shared check counters */
} CheckerObject;

static int refuse_if_busy(int busy, const char *what)
{
    if (busy) {
        PyErr_Format(PyExc_RuntimeError, "%s is in use by a running search; it cannot be re-initialised or "
                                         "used by another search until that search returns", what);
        return -1;
    }
    return 0;
}

/* a ValueError naming the entry point, when `error` (a range check's answer) is not NULL */
static int refuse_if(const char *error, const char *entry)
{
    if (!error)
        return 0;
    PyErr_Format(PyExc_ValueError, "%s: %s", entry, error);
    return -1;
}

static PyObject *INDEX[3];  /* 0, 1, 2 as Python ints: state[i] without building them per call */
static PyObject *CENTER, *RADIUS;  /* interned attribute names */

/* ------------------------------------------------------------------ buffers */

static int read_doubles(PyObject *obj, Py_buffer *view, Py_ssize_t multiple, const char *what)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0)
        return -1;
    if (view->itemsize != 8 || !view->format || strcmp(view->format, "d") != 0
        || (view->len / 8) % multiple != 0) {
        PyErr_Format(PyExc_TypeError, "%s must be a C-contiguous float64 buffer of %zd-vectors", what, multiple);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static int write_bytes(PyObject *obj, Py_buffer *view, Py_ssize_t n, const char *what)
{
    if (PyObject_GetBuffer(obj, view, PyBUF_C_CONTIGUOUS | PyBUF_WRITABLE) < 0)
        return -1;
    if (view->itemsize != 1 || view->len != n) {
        PyErr_Format(PyExc_ValueError, "%s must be a writable 1-byte buffer of length %zd", what, n);
        PyBuffer_Release(view);
        return -1;
    }
    return 0;
}

static int read_xyz(PyObject *const *args, double out[3])
{
    for (int axis = 0; axis < 3; axis++) {
        out[axis] = PyFloat_AsDouble(args[axis]);
        if (out[axis] == -1.0 && PyErr_Occurred())
            return -1;
    }
    return 0;
}

/* state[0], state[1], state[2] of any indexable object (an OMPL state, a tuple, an array) */
static int read_state(PyObject *state, double out[3])
{
    if ((PyTuple_CheckExact(state) && PyTuple_GET_SIZE(state) == 3)
        || (PyList_CheckExact(state) && PyList_GET_SIZE(state) == 3)) {
        PyObject **items = PySequence_Fast_ITEMS(state);
        for (int axis = 0; axis < 3; axis++) {
            out[axis] = PyFloat_AsDouble(items[axis]);
            if (out[axis] == -1.0 && PyErr_Occurred())
                return -1;
        }
        return 0;
    }
    for (int axis = 0; axis < 3; axis++) {
        PyObject *item = PyObject_GetItem(state, INDEX[axis]);
        if (!item)
            return -1;
        out[axis] = PyFloat_AsDouble(item);
        Py_DECREF(item);
        if (out[axis] == -1.0 && PyErr_Occurred())
            return -1;
    }
    return 0;
}

static int need_args(const char *name, Py_ssize_t nargs, Py_ssize_t low, Py_ssize_t high)
{
    if (nargs < low || nargs > high) {
        if (low == high)
            PyErr_Format(PyExc_TypeError, "%s() takes %zd arguments (%zd given)", name, low, nargs);
        else
            PyErr_Format(PyExc_TypeError, "%s() takes %zd to %zd arguments (%zd given)", name, low, high, nargs);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------------ Checker */

/* obstacles[k].center[0..2] and obstacles[k].radius + rim, read straight from the World's
 * Sphere objects: no numpy on the way in, which matters in a freshly forked run */
static int read_obstacles(PyObject *obstacles, double rim, double **xyz_out, double **grown_out, Py_ssize_t *n_out)
{
    PyObject *seq = PySequence_Fast(obstacles, "obstacles must be a sequence of spheres");
    if (!seq)
        return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    double *xyz = (double *)malloc((size_t)(n > 0 ? n : 1) * 3 * sizeof(double));
    double *grown = (double *)malloc((size_t)(n > 0 ? n : 1) * sizeof(double));
    if (!xyz || !grown) {
        free(xyz);
        free(grown);
        Py_DECREF(seq);
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *sphere = PySequence_Fast_GET_ITEM(seq, k);
        PyObject *center = PyObject_GetAttr(sphere, CENTER);
        PyObject *radius = center ? PyObject_GetAttr(sphere, RADIUS) : NULL;
        int bad = !radius || read_state(center, xyz + 3 * k) < 0;
        if (!bad) {
            double r = PyFloat_AsDouble(radius);
            bad = r == -1.0 && PyErr_Occurred();
            grown[k] = r + rim;  /* the same single rounding as numpy's radii + rim */
            if (!bad && !(isfinite(xyz[3 * k]) && isfinite(xyz[3 * k + 1]) && isfinite(xyz[3 * k + 2])
                          && isfinite(r) && r > 0 && isfinite(grown[k]))) {
                PyErr_Format(PyExc_ValueError, "Checker: obstacles[%zd]: centre and radius must be finite and "
                             "the radius > 0", k);
                bad = 1;
            }
        }
        Py_XDECREF(center);
        Py_XDECREF(radius);
        if (bad) {
            free(xyz);
            free(grown);
            Py_DECREF(seq);
            return -1;
        }
    }
    Py_DECREF(seq);
    *xyz_out = xyz;
    *grown_out = grown;
    *n_out = n;
    return 0;
}

/* Checker(obstacles, rim, center, radius, wall, margin): the paper's ball; Checker(obstacles, rim,
 * margin=m, box=((min x, y, z), (max x, y, z))): an axis-aligned box, whose faces the core shrinks by
 * the rim itself (rounded inward, see sc_init_box). */
static int Checker_init(CheckerObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"obstacles", "rim", "center", "radius", "wall", "margin", "box", NULL};
    PyObject *obstacles, *center_obj = NULL, *radius_obj = NULL, *wall_obj = NULL, *box_obj = NULL;
    double rim, center[3] = {0, 0, 0}, radius = 0, wall = 0, margin = -1, min[3], max[3];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "Od|OOOd$O", keywords, &obstacles, &rim, &center_obj,
                                     &radius_obj, &wall_obj, &margin, &box_obj))
        return -1;
    if (refuse_if_busy(self->busy, "Checker") < 0)
        return -1;
    int box = box_obj != NULL && box_obj != Py_None;
    if (box) {
        if (center_obj || radius_obj || wall_obj) {
            PyErr_SetString(PyExc_TypeError, "Checker: give center, radius and wall (a ball) or box, not both");
            return -1;
        }
        PyObject *corners = PySequence_Fast(box_obj, "Checker: box must be (min, max)");
        if (!corners)
            return -1;
        int bad = PySequence_Fast_GET_SIZE(corners) != 2;
        if (bad)
            PyErr_SetString(PyExc_TypeError, "Checker: box must be (min, max)");
        bad = bad || read_state(PySequence_Fast_GET_ITEM(corners, 0), min) < 0
              || read_state(PySequence_Fast_GET_ITEM(corners, 1), max) < 0;
        Py_DECREF(corners);
        if (bad)
            return -1;
        for (int axis = 0; axis < 3; axis++)
            if (!(isfinite(min[axis]) && isfinite(max[axis]) && min[axis] < max[axis])
                || !isfinite(max[axis] - min[axis])) {
                PyErr_SetString(PyExc_ValueError, "Checker: box: min and max must be finite, min < max on every "
                                                  "axis and max - min finite");
                return -1;
            }
    } else {
        if (!center_obj || !radius_obj || !wall_obj) {
            PyErr_SetString(PyExc_TypeError, "Checker: needs center, radius and wall (a ball), or box");
            return -1;
        }
        if (read_state(center_obj, center) < 0)
            return -1;
        radius = PyFloat_AsDouble(radius_obj);
        if (radius == -1.0 && PyErr_Occurred())
            return -1;
        wall = PyFloat_AsDouble(wall_obj);
        if (wall == -1.0 && PyErr_Occurred())
            return -1;
        if (!(isfinite(radius) && radius > 0) || !(isfinite(wall) && wall <= radius)
            || !(isfinite(center[0]) && isfinite(center[1]) && isfinite(center[2]))) {
            PyErr_SetString(PyExc_ValueError, "Checker: centre, radius, rim, wall and margin must be finite, "
                                              "radius > 0, rim >= 0, margin >= 0 and wall <= radius");
            return -1;
        }
    }
    if (!(isfinite(margin) && margin >= 0) || !(isfinite(rim) && rim >= 0)) {
        PyErr_SetString(PyExc_ValueError, "Checker: centre, radius, rim, wall and margin must be finite, radius > 0, "
                                          "rim >= 0, margin >= 0 and wall <= radius");
        return -1;
    }
    double *xyz, *grown;
    Py_ssize_t n;
    if (read_obstacles(obstacles, rim, &xyz, &grown, &n) < 0)
        return -1;
    if (n >= INT32_MAX) {
        free(xyz);
        free(grown);
        PyErr_SetString(PyExc_ValueError, "too many obstacles");
        return -1;
    }
    if (self->ready)
        sc_free(&self->world);
    self->ready = 0;
    int status = box ? sc_init_box(&self->world, xyz, grown, (int)n, min, max, rim, margin)
                     : sc_init(&self->world, xyz, grown, (int)n, center, radius, wall, margin);
    free(xyz);
    free(grown);
    if (status < 0) {
        PyErr_NoMemory();
        return -1;
    }
    if (box)
        for (int axis = 0; axis < 3; axis++)
            if (!(self->world.lo[axis] <= self->world.hi[axis])) {
                sc_free(&self->world);
                PyErr_SetString(PyExc_ValueError, "Checker: box: the rim leaves no free space (2 rim >= max - min)");
                return -1;
            }
    self->ready = 1;
    self->points = self->motions = self->clearances = 0;
    return 0;
}

static void Checker_dealloc(CheckerObject *self)
{
    if (self->ready)
        sc_free(&self->world);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static int ready(CheckerObject *self)
{
    if (!self->ready) {
        PyErr_SetString(PyExc_RuntimeError, "Checker was not initialised");
        return 0;
    }
    return 1;
}

static PyObject *Checker_point_valid_xyz(CheckerObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double p[3];
    if (!ready(self) || need_args("point_valid_xyz", nargs, 3, 3) < 0 || read_xyz(args, p) < 0)
        return NULL;
    self->points++;
    return PyBool_FromLong(sc_point_valid(&self->world, p));
}

static PyObject *Checker_motion_valid_xyz(CheckerObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double p[3], q[3];
    if (!ready(self) || need_args("motion_valid_xyz", nargs, 6, 6) < 0 || read_xyz(args, p) < 0
        || read_xyz(args + 3, q) < 0)
        return NULL;
    self->motions++;
    return PyBool_FromLong(sc_motion_valid(&self->world, p, q));
}

static PyObject *Checker_state_valid(CheckerObject *self, PyObject *state)
{
    double p[3];
    if (!ready(self) || read_state(state, p) < 0)
        return NULL;
    self->points++;
    return PyBool_FromLong(sc_point_valid(&self->world, p));
}

static PyObject *Checker_motion_valid_states(CheckerObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    /* (a, b) or (a, b, last_valid): the third is OMPL's out-parameter, left untouched */
    double p[3], q[3];
    if (!ready(self) || need_args("motion_valid_states", nargs, 2, 3) < 0 || read_state(args[0], p) < 0
        || read_state(args[1], q) < 0)
        return NULL;
    self->motions++;
    return PyBool_FromLong(sc_motion_valid(&self->world, p, q));
}

static PyObject *Checker_points_valid(CheckerObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    Py_buffer points, out;
    if (!ready(self) || need_args("points_valid", nargs, 2, 2) < 0)
        return NULL;
    if (read_doubles(args[0], &points, 3, "points") < 0)
        return NULL;
    Py_ssize_t n = points.len / 24;
    if (write_bytes(args[1], &out, n, "out") < 0) {
        PyBuffer_Release(&points);
        return NULL;
    }
    const double *p = (const double *)points.buf;
    unsigned char *o = (unsigned char *)out.buf;
    for (Py_ssize_t i = 0; i < n; i++)
        o[i] = (unsigned char)sc_point_valid(&self->world, p + 3 * i);
    self->points += n;
    PyBuffer_Release(&points);
    PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

static PyObject *Checker_motions_valid_from(CheckerObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    /* (origin, targets, out, count_points) */
    Py_buffer origin, targets, out;
    if (!ready(self) || need_args("motions_valid_from", nargs, 4, 4) < 0)
        return NULL;
    int count_points = PyObject_IsTrue(args[3]);
    if (count_points < 0 || read_doubles(args[0], &origin, 3, "origin") < 0)
        return NULL;
    if (origin.len != 24) {
        PyBuffer_Release(&origin);
        PyErr_SetString(PyExc_ValueError, "origin must hold 3 numbers");
        return NULL;
    }
    if (read_doubles(args[1], &targets, 3, "targets") < 0) {
        PyBuffer_Release(&origin);
        return NULL;
    }
    Py_ssize_t n = targets.len / 24;
    if (n > INT32_MAX || write_bytes(args[2], &out, n, "out") < 0) {
        PyBuffer_Release(&origin);
        PyBuffer_Release(&targets);
        if (!PyErr_Occurred())
            PyErr_SetString(PyExc_ValueError, "too many targets");
        return NULL;
    }
    sc_motions_from(&self->world, (const double *)origin.buf, (const double *)targets.buf, (int)n,
                    (unsigned char *)out.buf);
    self->motions += n;
    if (count_points)
        self->points += n;
    PyBuffer_Release(&origin);
    PyBuffer_Release(&targets);
    PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

static PyObject *Checker_candidates(CheckerObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double lo[3], hi[3];
    if (!ready(self) || need_args("candidates", nargs, 6, 6) < 0 || read_xyz(args, lo) < 0
        || read_xyz(args + 3, hi) < 0)
        return NULL;
    for (int axis = 0; axis < 3; axis++)
        if (!isfinite(lo[axis]) || !isfinite(hi[axis])) {
            PyErr_SetString(PyExc_ValueError, "candidates: the box must be finite");
            return NULL;
        }
    int32_t *found = (int32_t *)malloc((size_t)(self->world.n > 0 ? self->world.n : 1) * sizeof(int32_t));
    if (!found)
        return PyErr_NoMemory();
    int count = sc_candidates(&self->world, lo, hi, found);
    PyObject *list = PyList_New(count);
    for (int s = 0; list && s < count; s++) {
        PyObject *value = PyLong_FromLong(found[s]);
        if (!value) {
            Py_CLEAR(list);
            break;
        }
        PyList_SET_ITEM(list, s, value);
    }
    free(found);
    return list;
}

static PyObject *Checker_wall_clearance(CheckerObject *self, PyObject *state)
{
    double p[3];
    if (!ready(self) || read_state(state, p) < 0)
        return NULL;
    return PyFloat_FromDouble(sc_wall_clearance(&self->world, p));
}

static PyObject *Checker_get_shrunk_box(CheckerObject *self, void *closure)
{
    if (!self->ready || !self->world.arena.box)
        Py_RETURN_NONE;
    const double *lo = self->world.lo, *hi = self->world.hi;
    return Py_BuildValue("((ddd)(ddd))", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
}

static PyObject *Checker_get_cells_per_axis(CheckerObject *self, void *closure)
{
    return PyLong_FromLong(self->ready ? self->world.dims : 0);
}

/* A checker a search is about to use: held (a reference and `busy`) until release_checker.  NULL for
 * None.  Refused (-1, exception set) if not initialised. */
static int hold_checker(CheckerObject *checker)
{
    if (!checker)
        return 0;
    if (!ready(checker))
        return -1;
    Py_INCREF(checker);
    checker->busy++;
    return 0;
}

static void release_checker(CheckerObject *checker)
{
    if (!checker)
        return;
    checker->busy--;
    Py_DECREF(checker);
}

static PyMethodDef Checker_methods[] = {
    {"point_valid_xyz", (PyCFunction)(void (*)(void))Checker_point_valid_xyz, METH_FASTCALL,
     "point_valid_xyz(x, y, z) -> bool: the point rule; counts one point check."},
    {"motion_valid_xyz", (PyCFunction)(void (*)(void))Checker_motion_valid_xyz, METH_FASTCALL,
     "motion_valid_xyz(ax, ay, az, bx, by, bz) -> bool: the motion rule; counts one motion check."},
    {"state_valid", (PyCFunction)Checker_state_valid, METH_O,
     "state_valid(state) -> bool: the point rule for state[0..2]; counts one point check."},
    {"motion_valid_states", (PyCFunction)(void (*)(void))Checker_motion_valid_states, METH_FASTCALL,
     "motion_valid_states(a, b[, ignored]) -> bool: the motion rule for a[0..2] -> b[0..2]; counts one motion."},
    {"points_valid", (PyCFunction)(void (*)(void))Checker_points_valid, METH_FASTCALL,
     "points_valid(points, out): out[i] = point rule for row i of points (n, 3); counts n point checks."},
    {"motions_valid_from", (PyCFunction)(void (*)(void))Checker_motions_valid_from, METH_FASTCALL,
     "motions_valid_from(origin, targets, out, count_points): out[i] = motion rule origin -> targets[i]."},
    {"wall_clearance", (PyCFunction)Checker_wall_clearance, METH_O,
     "wall_clearance(state) -> float: how far state[0..2] lies inside the wall shrunk by the rim (negative "
     "outside); counts nothing."},
    {"candidates", (PyCFunction)(void (*)(void))Checker_candidates, METH_FASTCALL,
     "candidates(lox, loy, loz, hix, hiy, hiz) -> list: obstacles whose grown sphere may meet the box."},
    {NULL}
};

static PyMemberDef Checker_members[] = {
    {"points", T_LONGLONG, offsetof(CheckerObject, points), 0, "point checks answered"},
    {"motions", T_LONGLONG, offsetof(CheckerObject, motions), 0, "motion checks answered"},
    {"clearances", T_LONGLONG, offsetof(CheckerObject, clearances), 0, "clearance queries answered"},
    {NULL}
};

static PyGetSetDef Checker_getset[] = {
    {"cells_per_axis", (getter)Checker_get_cells_per_axis, NULL, "grid resolution of the broad phase (cells along the longest axis)", NULL},
    {"shrunk_box", (getter)Checker_get_shrunk_box, NULL, "a box arena: ((lo x, y, z), (hi x, y, z)), its faces shrunk by the rim and rounded inward; None for a ball", NULL},
    {NULL}
};

static PyTypeObject CheckerType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "spherebench._core.Checker",
    .tp_basicsize = sizeof(CheckerObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "Checker(obstacles, rim, center, radius, wall, margin) for a ball arena, or Checker(obstacles, rim, margin=m, box=(min, max)) for a box: the contract's validity rule in C; obstacles: objects with .center (3) and .radius.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Checker_init,
    .tp_dealloc = (destructor)Checker_dealloc,
    .tp_methods = Checker_methods,
    .tp_members = Checker_members,
    .tp_getset = Checker_getset,
};

/* ------------------------------------------------------------------ lattice_astar, lattice_thetastar */

static int check_signals(void *unused)
{
    return PyErr_CheckSignals() < 0;
}

static int read_vector(PyObject *obj, double *out, Py_ssize_t n, const char *what)
{
    PyObject *seq = PySequence_Fast(obj, what);
    if (!seq)
        return -1;
    if (PySequence_Fast_GET_SIZE(seq) != n) {
        PyErr_Format(PyExc_ValueError, "%s must hold %zd numbers", what, n);
        Py_DECREF(seq);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq, i));
        if (out[i] == -1.0 && PyErr_Occurred()) {
            Py_DECREF(seq);
            return -1;
        }
    }
    Py_DECREF(seq);
    return 0;
}

/* A search's status as the Python side names it, or NULL with the exception set (the path freed then) */
static const char *status_name(int status, double *path)
{
    switch (status) {
    case LA_EXACT:
        return "exact";
    case LA_TIMEOUT:
        return "timeout";
    case LA_INFEASIBLE:
        return "infeasible";
    case DL_BROKEN:
        return "broken";
    case LA_MEMORY_LIMIT:
        return "memory";
    case LA_INTERRUPTED:
        free(path);
        return NULL;  /* the signal handler's exception (KeyboardInterrupt) is set */
    default:
        free(path);
        PyErr_NoMemory();
        return NULL;
    }
}

/* A search's malloc'd path (rows of 3 doubles) as a bytearray, or None for NULL; the path is freed either way */
static PyObject *path_bytes(double *points, long long rows)
{
    if (!points)
        return Py_NewRef(Py_None);
    PyObject *bytes = PyByteArray_FromStringAndSize((const char *)points, (Py_ssize_t)(rows * 3 * sizeof(double)));
    free(points);
    return bytes;
}

/* the memory cap of a lattice search when the caller gives none, in MiB (the planners' default) */
#define DEFAULT_MEMORY_MB 2048.0

typedef void (*lattice_search)(sc_world *, const la_params *, la_result *, int (*)(void *), void *);

/* lattice_astar and lattice_thetastar: the same arguments, the same answer */
static PyObject *run_lattice_search(lattice_search searcher, const char *name, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"checker", "start", "goal", "step", "weight", "convergence_radius", "tolerance",
                               "convergence", "h_start", "edge_costs", "time_left_s", "memory_limit_mb", NULL};
    CheckerObject *checker;
    PyObject *start, *goal, *edge_costs;
    la_params params;
    double memory_limit_mb = DEFAULT_MEMORY_MB;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "O!OOddddpdOd|d", keywords, &CheckerType, &checker,
                                     &start, &goal, &params.step, &params.weight, &params.convergence_radius,
                                     &params.tolerance, &params.convergence, &params.h_start, &edge_costs,
                                     &params.time_left_s, &memory_limit_mb))
        return NULL;
    params.memory_limit_bytes = memory_limit_mb * 1048576.0;
    if (!ready(checker) || read_vector(start, params.start, 3, "start") < 0
        || read_vector(goal, params.goal, 3, "goal") < 0
        || read_vector(edge_costs, params.edge_cost, 26, "edge_costs") < 0)
        return NULL;
    if (refuse_if(la_params_error(&params, &checker->world.arena), name) < 0
        || hold_checker(checker) < 0)
        return NULL;
    la_result result;
    searcher(&checker->world, &params, &result, check_signals, NULL);
    release_checker(checker);
    checker->points += result.point_checks;
    checker->motions += result.motion_checks;
    const char *status = status_name(result.status, result.path);
    if (!status)
        return NULL;
    PyObject *path = path_bytes(result.path, result.path_len);
    if (!path)
        return NULL;
    return Py_BuildValue("sNLLLL", status, path, result.expanded, result.generated, result.convergence_steps,
                         result.peak_bytes);
}

static PyObject *lattice_astar(PyObject *module, PyObject *args, PyObject *kwargs)
{
    return run_lattice_search(la_search, "lattice_astar", args, kwargs);
}

static PyObject *lattice_thetastar(PyObject *module, PyObject *args, PyObject *kwargs)
{
    return run_lattice_search(lt_search, "lattice_thetastar", args, kwargs);
}

/* ------------------------------------------------------------------ DStarLite */

/* One D* Lite search kept between calls (lattice_dstarlite.c); it holds no Python object. */
typedef struct {
    PyObject_HEAD
    dl_search *search;
    int busy;                /* replan is running */
} DStarLiteObject;

static int DStarLite_init(DStarLiteObject *self, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"anchor", "goal", "step", "tolerance", "convergence_radius", "edge_costs",
                               "memory_limit_mb", NULL};
    PyObject *anchor, *goal, *edge_costs;
    dl_params params;
    double memory_limit_mb = DEFAULT_MEMORY_MB;
    if (refuse_if_busy(self->busy, "DStarLite") < 0)
        return -1;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOdddO|d", keywords, &anchor, &goal, &params.step,
                                     &params.tolerance, &params.convergence_radius, &edge_costs, &memory_limit_mb))
        return -1;
    params.memory_limit_bytes = memory_limit_mb * 1048576.0;
    if (read_vector(anchor, params.anchor, 3, "anchor") < 0 || read_vector(goal, params.goal, 3, "goal") < 0
        || read_vector(edge_costs, params.edge_cost, 26, "edge_costs") < 0)
        return -1;
    if (refuse_if(dl_params_error(&params), "DStarLite") < 0)
        return -1;
    dl_free(self->search);
    self->search = dl_new(&params);
    if (!self->search) {
        PyErr_NoMemory();
        return -1;
    }
    return 0;
}

static void DStarLite_dealloc(DStarLiteObject *self)
{
    dl_free(self->search);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *DStarLite_replan(DStarLiteObject *self, PyObject *args)
{
    CheckerObject *checker;
    PyObject *delta_obj, *centers_obj, *grown_obj;
    long long start[3];
    double time_left_s;
    if (!PyArg_ParseTuple(args, "O!OOOLLLd", &CheckerType, &checker, &delta_obj, &centers_obj, &grown_obj, &start[0],
                          &start[1], &start[2], &time_left_s))
        return NULL;
    if (!self->search) {
        PyErr_SetString(PyExc_RuntimeError, "DStarLite was not initialised");
        return NULL;
    }
    if (refuse_if_busy(self->busy, "DStarLite") < 0)
        return NULL;
    if (isnan(time_left_s)) {
        PyErr_SetString(PyExc_ValueError, "replan: time_left_s must be a number");
        return NULL;
    }
    CheckerObject *delta = NULL;
    if (delta_obj != Py_None) {
        if (!PyObject_TypeCheck(delta_obj, &CheckerType)) {
            PyErr_SetString(PyExc_TypeError, "delta must be a Checker or None");
            return NULL;
        }
        delta = (CheckerObject *)delta_obj;
        if (!ready(delta))
            return NULL;
    }
    if (!ready(checker) || refuse_if(dl_arena_error(self->search, &checker->world.arena), "replan") < 0)
        return NULL;
    for (int axis = 0; axis < 3; axis++)
        if (start[axis] <= -(1LL << 20) + 1 || start[axis] >= (1LL << 20) - 1) {
            PyErr_SetString(PyExc_ValueError, "start: lattice index out of range");
            return NULL;
        }
    Py_buffer centers, grown;
    if (read_doubles(centers_obj, &centers, 3, "centers") < 0)
        return NULL;
    if (read_doubles(grown_obj, &grown, 1, "grown") < 0) {
        PyBuffer_Release(&centers);
        return NULL;
    }
    Py_ssize_t n_new = grown.len / 8;
    const char *error = centers.len != 24 * n_new || n_new > INT32_MAX ? "centers must hold 3 numbers per grown radius"
                                                                       : NULL;
    for (Py_ssize_t o = 0; !error && o < n_new; o++) {
        const double *c = (const double *)centers.buf + 3 * o, g = ((const double *)grown.buf)[o];
        if (!(isfinite(c[0]) && isfinite(c[1]) && isfinite(c[2]) && isfinite(g) && g > 0))
            error = "centers and grown radii must be finite, the radii > 0";
    }
    if (refuse_if(error, "replan") < 0 || hold_checker(checker) < 0) {
        PyBuffer_Release(&centers);
        PyBuffer_Release(&grown);
        return NULL;
    }
    hold_checker(delta);  /* ready: checked above */
    Py_INCREF(self);
    self->busy = 1;
    dl_result result;
    dl_replan(self->search, &checker->world, delta ? &delta->world : NULL, (const double *)centers.buf,
              (const double *)grown.buf, (int)n_new, start, time_left_s, &result, check_signals, NULL);
    self->busy = 0;
    Py_DECREF(self);
    release_checker(checker);
    release_checker(delta);
    PyBuffer_Release(&centers);
    PyBuffer_Release(&grown);
    checker->points += result.point_checks;
    checker->motions += result.motion_checks;
    if (delta) {
        delta->points += result.delta_point_checks;
        delta->motions += result.delta_motion_checks;
    }
    const char *status = status_name(result.status, result.path);
    if (!status)
        return NULL;
    PyObject *path = path_bytes(result.path, result.path_len);
    if (!path)
        return NULL;
    long long expanded, generated, convergence_steps;
    dl_counts(self->search, &expanded, &generated, &convergence_steps);
    return Py_BuildValue("sNLLLL", status, path, result.lattice_count, expanded, generated, convergence_steps);
}

static PyObject *DStarLite_get_memory(DStarLiteObject *self, void *which)
{
    long long held = 0, peak = 0;
    if (self->search)
        dl_memory(self->search, &held, &peak);
    return PyLong_FromLongLong(which ? peak : held);
}

static PyGetSetDef DStarLite_getset[] = {
    {"held_bytes", (getter)DStarLite_get_memory, NULL, "bytes the kept search holds now (within its memory cap)",
     NULL},
    {"peak_bytes", (getter)DStarLite_get_memory, NULL, "the most bytes the search has held at once", (void *)1},
    {NULL}
};

static PyMethodDef DStarLite_methods[] = {
    {"replan", (PyCFunction)DStarLite_replan, METH_VARARGS,
     "replan(checker, delta, centers, grown, i, j, k, time_left_s) -> (status, path bytes or None, lattice_count, "
     "expanded, generated, convergence_steps): planners/spec/dstarlite.py's replan in C (counters since "
     "creation)."},
    {NULL}
};

static PyTypeObject DStarLiteType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "spherebench._core.DStarLite",
    .tp_basicsize = sizeof(DStarLiteObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "DStarLite(anchor, goal, step, tolerance, convergence_radius, edge_costs): a D* Lite search on the "
              "lattice anchor + step*(i, j, k), kept between replan() calls.",
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)DStarLite_init,
    .tp_dealloc = (destructor)DStarLite_dealloc,
    .tp_methods = DStarLite_methods,
    .tp_getset = DStarLite_getset,
};

/* ------------------------------------------------------------------ shortcut */

static PyObject *shortcut(PyObject *module, PyObject *args)
{
    CheckerObject *checker;
    PyObject *path_obj;
    sp_params params;
    double time_left_s = INFINITY;
    if (!PyArg_ParseTuple(args, "O!Oddiididiid|d", &CheckerType, &checker, &path_obj, &params.tolerance,
                          &params.relax_resolution, &params.max_sweeps, &params.pass_sweeps, &params.min_sweep_gain,
                          &params.cut_halvings, &params.corner_excess, &params.pull_window, &params.max_passes,
                          &params.min_pass_gain, &time_left_s))
        return NULL;
    if (!ready(checker) || refuse_if(sp_params_error(&params), "shortcut") < 0
        || refuse_if(isnan(time_left_s) ? "time_left_s must be a number" : NULL, "shortcut") < 0)
        return NULL;
    Py_buffer path;
    if (read_doubles(path_obj, &path, 3, "path") < 0)
        return NULL;
    const double *rows = (const double *)path.buf;
    for (Py_ssize_t v = 0; v < path.len / 8; v++)
        if (!isfinite(rows[v])) {
            PyBuffer_Release(&path);
            PyErr_SetString(PyExc_ValueError, "shortcut: the path's points must be finite");
            return NULL;
        }
    hold_checker(checker);
    double *out;
    long long out_n, motions;
    core_clock clock = clock_for(time_left_s, check_signals, NULL);
    int status = sp_shortcut(&checker->world, &params, rows, (long long)(path.len / 24), &clock, &out, &out_n,
                             &motions);
    release_checker(checker);
    PyBuffer_Release(&path);
    checker->motions += motions;
    if (status == CLOCK_INTERRUPTED)
        return NULL;  /* the signal handler's exception is set */
    if (status == CLOCK_TIMEOUT)
        Py_RETURN_NONE;
    if (status < 0)
        return PyErr_NoMemory();
    PyObject *result = PyByteArray_FromStringAndSize((const char *)out, (Py_ssize_t)(out_n * 3 * sizeof(double)));
    free(out);
    return result;
}

static PyMethodDef module_methods[] = {
    {"lattice_astar", (PyCFunction)(void (*)(void))lattice_astar, METH_VARARGS | METH_KEYWORDS,
     "lattice_astar(checker, start, goal, step, weight, convergence_radius, tolerance, convergence, h_start, edge_costs, "
     "time_left_s[, memory_limit_mb]) -> (status, path bytes or None, expanded, generated, convergence_steps, "
     "peak_bytes); status 'memory' when the search reached memory_limit_mb (default 2048)."},
    {"lattice_thetastar", (PyCFunction)(void (*)(void))lattice_thetastar, METH_VARARGS | METH_KEYWORDS,
     "lattice_thetastar(...) -> the same as lattice_astar, for Lazy Theta* on the same lattice."},
    {"shortcut", (PyCFunction)shortcut, METH_VARARGS,
     "shortcut(checker, path, tolerance, relax_resolution, max_sweeps, pass_sweeps, min_sweep_gain, cut_halvings, "
     "corner_excess, pull_window, max_passes, min_pass_gain[, time_left_s]) -> path bytes, or None when the time "
     "ran out: planners/spec/shortcut.py in C."},
    {NULL}
};

static struct PyModuleDef core_module = {
    PyModuleDef_HEAD_INIT, "spherebench._core",
    "The compiled core: the validity rule, the lattice A*, Lazy Theta*, D* Lite and the shortcutting (see "
    "toolkit/validity.py, planners/lattice/astar.py, planners/lattice/thetastar.py, planners/lattice/dstarlite.py, planners/lattice/shortcut.py).",
    -1, module_methods,
};

PyMODINIT_FUNC PyInit__core(void)
{
    if (PyType_Ready(&CheckerType) < 0 || PyType_Ready(&DStarLiteType) < 0)
        return NULL;
    for (int axis = 0; axis < 3; axis++)
        if (!INDEX[axis] && !(INDEX[axis] = PyLong_FromLong(axis)))
            return NULL;
    if ((!CENTER && !(CENTER = PyUnicode_InternFromString("center")))
        || (!RADIUS && !(RADIUS = PyUnicode_InternFromString("radius"))))
        return NULL;
    PyObject *module = PyModule_Create(&core_module);
    if (!module)
        return NULL;
    Py_INCREF(&CheckerType);
    if (PyModule_AddObject(module, "Checker", (PyObject *)&CheckerType) < 0) {
        Py_DECREF(&CheckerType);
        Py_DECREF(module);
        return NULL;
    }
    Py_INCREF(&DStarLiteType);
    if (PyModule_AddObject(module, "DStarLite", (PyObject *)&DStarLiteType) < 0) {
        Py_DECREF(&DStarLiteType);
        Py_DECREF(module);
        return NULL;
    }
    return module;
}
