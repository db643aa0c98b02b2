/* The compiled flight_data: tactile_hil/logic/flightdata.py's AircraftState -> FlightData.
 *
 * Nothing here is a field name, a bound or a constant: Core() takes the fields to read and
 * their PLAUSIBLE bounds (model.py), the constants and the three types with their field
 * names (flightdata.py builds it once). This file only does flight_data's steps, operation
 * for operation and in its order: AircraftState.read's one pass (a value, or NaN when
 * flagged in `bad` or not plausible; not FRESH when so, never stamped, older than the ttl or
 * stamped NaN), gamma, the track, the turn rate (from the NED accelerations, else the
 * low-passed difference and its first-sample rule), n_x, the stale names in the same order,
 * and the memory rule. Python's float `%` is float_rem (py_mod); math.degrees and
 * math.radians are one multiplication by the factors Core is given; the hypotenuses are
 * math.hypot itself (called, not rewritten: its algorithm is not libm's hypot and differs
 * from it in the last bit on about one pair in 160); built with -ffp-contract=off. So every
 * float is the Python's bit for bit (tests/test_flightdata_core.py).
 *
 * A value the state holds is passed on as that object (as the Python does), as are the
 * memory's track and turn rate when they are kept; the memory comes back as the same
 * object unless the sample is accepted.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>

#include "_slots.h"

/* The fields read, in the order of flightdata.py's _READ: _CORE first (in its order). */
enum {
    R_VN, R_VE, R_VD, R_IAS, R_TAS, R_PITCH, R_ROLL, R_AGL, R_NZ, /* _CORE */
    R_NX, R_NY, R_ALPHA, R_BETA,                                  /* the rest of _NX_BODY */
    R_AN, R_AE, R_AD,                                             /* _A_NED */
    R_LAT, R_LON, R_MSL,                                          /* passed on */
    R_COUNT
};
enum { S_T = R_COUNT, S_STAMP, S_BAD, S_COUNT }; /* the state's other slots */
/* FlightData's fields, in the order of flightdata.py's _FD_FIELDS. */
enum {
    F_T, F_GAMMA, F_TURN, F_TRACK, F_NX, F_GROUND, F_NZ, F_IAS, F_TAS, F_PITCH, F_BANK,
    F_HEIGHT, F_LAT, F_LON, F_MSL, F_VALID, F_STALE, F_COUNT
};
enum { M_T, M_TRACK, M_TURN, M_COUNT }; /* TrackerMemory's */
enum { N_MIN_GROUND, N_TAU, N_G, N_RAD_TO_DEG, N_DEG_TO_RAD, N_COUNT };

#define BIT(r) (UINT32_C(1) << (r))
#define CORE_BITS (BIT(R_NZ + 1) - 1)
#define BODY_BITS (BIT(R_NX) | BIT(R_NY) | BIT(R_NZ) | BIT(R_ALPHA) | BIT(R_BETA))
#define ACC_BITS (BIT(R_AN) | BIT(R_AE) | BIT(R_AD))
#define FIRST_BITS (BIT(R_AN) | BIT(R_AE)) /* _FIRST_SAMPLE */

typedef struct {
    PyObject_HEAD
    double n[N_COUNT];
    double lo[R_COUNT], hi[R_COUNT];
    PyObject *state_fields;    /* tuple of S_COUNT names: R_ ones first, the stale names */
    PyObject *fd_fields;       /* "t_s" and "turn_rate_dps" are stale names too */
    PyObject *memory_fields;
    PyObject *nan, *hypot;     /* math.nan, math.hypot */
    PyTypeObject *state_type, *fd_type, *memory_type;
    Py_ssize_t state_at[S_COUNT], fd_at[F_COUNT], memory_at[M_COUNT];
} Core;

/* One sample's fields as AircraftState.read gives them. */
typedef struct {
    PyObject *v[R_COUNT]; /* borrowed: the state's value, or the core's NaN */
    double x[R_COUNT];
    uint32_t old; /* BIT(r): field r is not FRESH */
} Sample;

/* What the memory holds: new references in `obj`, the numbers in the rest. */
typedef struct {
    PyObject *obj[M_COUNT];
    int started; /* t_s is not None */
    double t_s, track_deg, turn_rate_dps;
} Memory;

/* ------------------------------------------------------------------------ the arithmetic */

/* Python's float `%` (float_rem): the remainder takes the divisor's sign. */
static double py_mod(double x, double m) {
    double r = fmod(x, m);
    if (r != 0.0 || isnan(r)) {
        if ((m < 0.0) != (r < 0.0)) r += m;
    } else {
        r = copysign(0.0, m);
    }
    return r;
}

static double wrap180(double angle_deg) { return py_mod(angle_deg + 180.0, 360.0) - 180.0; }

/* flightdata.py's _differenced: the low-passed rate of the track since the memory's sample. */
static double differenced(const double *n, double track_deg, double t_s, const Memory *m) {
    double dt = t_s - m->t_s;
    double delta = wrap180(track_deg - m->track_deg);
    if (dt >= n[N_TAU]) return delta / dt;
    return m->turn_rate_dps + (delta - m->turn_rate_dps * dt) / n[N_TAU];
}

/* nx_path_from_body, with math.radians as the multiplication it is. */
static double nx_from_body(const double *n, const double *x) {
    double a = x[R_ALPHA] * n[N_DEG_TO_RAD], b = x[R_BETA] * n[N_DEG_TO_RAD];
    return x[R_NX] * cos(a) * cos(b) + x[R_NY] * sin(b) - x[R_NZ] * sin(a) * cos(b);
}

/* ------------------------------------------------------------------------ reading */

static double as_double(PyObject *o) {
    return PyFloat_CheckExact(o) ? PyFloat_AS_DOUBLE(o) : PyFloat_AsDouble(o);
}

/* Whether `stamps` (a mapping) has a stamp for `name` that is fresh at now_s: 1, 0, -1. */
static int fresh(PyObject *stamps, PyObject *name, double now_s, double ttl_s) {
    PyObject *stamp;
    int own = !PyDict_CheckExact(stamps);
    if (own) stamp = PyObject_CallMethod(stamps, "get", "O", name);
    else stamp = PyDict_GetItemWithError(stamps, name);
    if (stamp == NULL) return PyErr_Occurred() ? -1 : 0;
    int out = 0;
    if (stamp != Py_None) {
        double s = as_double(stamp);
        if (s == -1.0 && PyErr_Occurred()) out = -1;
        else out = now_s - s <= ttl_s; /* NaN is not fresh */
    }
    if (own) Py_DECREF(stamp);
    return out;
}

static int flagged(PyObject *bad, PyObject *name) {
    if (PyFrozenSet_CheckExact(bad) && PySet_GET_SIZE(bad) == 0) return 0;
    return PySequence_Contains(bad, name);
}

/* AircraftState.read(_READ, now_s, ttl_s) from the state's slots `held`. */
static int read_sample(const Core *c, PyObject **held, double now_s, double ttl_s, Sample *s) {
    s->old = 0;
    for (int r = 0; r < R_COUNT; r++) {
        PyObject *name = PyTuple_GET_ITEM(c->state_fields, r);
        double x = as_double(held[r]);
        if (x == -1.0 && PyErr_Occurred()) return -1;
        int ok = c->lo[r] <= x && x <= c->hi[r];
        if (ok) {
            int is_bad = flagged(held[S_BAD], name);
            if (is_bad < 0) return -1;
            ok = !is_bad;
        }
        if (!ok) {
            s->v[r] = c->nan;
            s->x[r] = PyFloat_AS_DOUBLE(c->nan);
            s->old |= BIT(r);
            continue;
        }
        s->v[r] = held[r];
        s->x[r] = x;
        int f = fresh(held[S_STAMP], name, now_s, ttl_s);
        if (f < 0) return -1;
        if (!f) s->old |= BIT(r);
    }
    return 0;
}

/* New references to `obj`'s fields `names` (n of them) in out[]: at their slots' offsets
 * when obj is a `type`, else by name (a duck-typed object reads the same). */
static int fields_of(PyObject *obj, PyTypeObject *type, const Py_ssize_t *at, PyObject *names,
                     PyObject **out, int n) {
    int exact = Py_IS_TYPE(obj, type);
    for (int k = 0; k < n; k++) {
        PyObject *name = PyTuple_GET_ITEM(names, k);
        out[k] = exact ? slots_read(obj, at[k], name) : PyObject_GetAttr(obj, name);
        if (out[k] == NULL) {
            while (k-- > 0) Py_CLEAR(out[k]);
            return -1;
        }
    }
    return 0;
}

static void release(PyObject **objs, int n) {
    for (int k = 0; k < n; k++) Py_CLEAR(objs[k]);
}

static int read_memory(const Core *c, PyObject *memory, Memory *m) {
    if (fields_of(memory, c->memory_type, c->memory_at, c->memory_fields, m->obj, M_COUNT) < 0)
        return -1;
    m->started = m->obj[M_T] != Py_None;
    m->t_s = m->started ? as_double(m->obj[M_T]) : 0.0;
    m->track_deg = as_double(m->obj[M_TRACK]);
    m->turn_rate_dps = as_double(m->obj[M_TURN]);
    if (!PyErr_Occurred()) return 0;
    release(m->obj, M_COUNT);
    return -1;
}

/* ------------------------------------------------------------------------ deriving */

/* What flight_data derives from a sample and the memory (new references). */
typedef struct {
    PyObject *ground, *track, *turn, *nx;
    double gamma_rad;
    uint32_t first;   /* the first sample's missing accelerations (stale names) */
    uint32_t missing; /* the body fields n_x lacks (stale names), none if it is known */
} Derived;

static PyObject *new_ref(PyObject *o) {
    Py_INCREF(o);
    return o;
}

/* math.hypot(*args) as a number, or -1 with an error set (never a valid hypotenuse). */
static double hypot_of(const Core *c, PyObject **args, size_t n, PyObject **keep) {
    PyObject *h = PyObject_Vectorcall(c->hypot, args, n, NULL);
    if (h == NULL) return -1.0;
    double out = PyFloat_AsDouble(h);
    if (keep != NULL) *keep = h;
    else Py_DECREF(h);
    return out;
}

/* flight_data's turn rate: from the NED accelerations, else _turn_rate_without_acceleration. */
static PyObject *turn_rate(const Core *c, const Sample *s, double ground, int moving,
                           double track, double t_s, const Memory *m, uint32_t *first) {
    const double *x = s->x;
    uint32_t acc_stale = s->old & ACC_BITS;
    if (!acc_stale && moving) {
        double chi_dot = (x[R_VN] * x[R_AE] - x[R_VE] * x[R_AN]) / (ground * ground);
        return PyFloat_FromDouble(chi_dot * c->n[N_RAD_TO_DEG]);
    }
    if (m->started && t_s > m->t_s && moving)
        return PyFloat_FromDouble(differenced(c->n, track, t_s, m));
    if (m->started && t_s == m->t_s) return new_ref(m->obj[M_TURN]);
    if (!m->started && moving) *first = FIRST_BITS & acc_stale;
    return PyFloat_FromDouble(0.0);
}

/* flight_data's _nx: n_x along the flight path, or NaN and the body fields it lacks. */
static PyObject *nx_along_path(const Core *c, const Sample *s, double gamma_rad,
                               uint32_t *missing) {
    const double *n = c->n, *x = s->x;
    uint32_t body_stale = s->old & BODY_BITS;
    if (!body_stale) return PyFloat_FromDouble(nx_from_body(n, x));
    PyObject *v[3] = {s->v[R_VN], s->v[R_VE], s->v[R_VD]};
    double speed_mps = hypot_of(c, v, 3, NULL);
    if (speed_mps == -1.0 && PyErr_Occurred()) return NULL;
    if (!(s->old & ACC_BITS) && speed_mps >= n[N_MIN_GROUND]) {
        double along = x[R_VN] * x[R_AN] + x[R_VE] * x[R_AE] + x[R_VD] * x[R_AD];
        return PyFloat_FromDouble(along / speed_mps / n[N_G] + sin(gamma_rad));
    }
    *missing = body_stale;
    return new_ref(c->nan);
}

static int derive(const Core *c, const Sample *s, double t_s, const Memory *m, Derived *d) {
    const double *n = c->n, *x = s->x;
    PyObject *v[2] = {s->v[R_VN], s->v[R_VE]};
    double ground = hypot_of(c, v, 2, &d->ground);
    if (d->ground == NULL) return -1;
    PyObject *w[2] = {d->ground, s->v[R_VD]};
    double moves = hypot_of(c, w, 2, NULL);
    if (moves == -1.0 && PyErr_Occurred()) return -1;
    int moving = ground >= n[N_MIN_GROUND];
    d->gamma_rad = moves >= n[N_MIN_GROUND] ? atan2(-x[R_VD], ground) : 0.0;
    double track = m->track_deg;
    if (moving) {
        track = py_mod(atan2(x[R_VE], x[R_VN]) * n[N_RAD_TO_DEG], 360.0);
        d->track = PyFloat_FromDouble(track);
    } else {
        d->track = new_ref(m->obj[M_TRACK]);
    }
    if (d->track == NULL) return -1;
    d->turn = turn_rate(c, s, ground, moving, track, t_s, m, &d->first);
    if (d->turn == NULL) return -1;
    d->nx = nx_along_path(c, s, d->gamma_rad, &d->missing);
    return d->nx == NULL ? -1 : 0;
}

/* ------------------------------------------------------------------------ the result */

/* stale_fields: flight_data's list, in its order. */
static PyObject *stale_names(const Core *c, const Sample *s, double t_s, const Derived *d) {
    PyObject *names[S_COUNT + 2];
    int k = 0;
    for (int r = 0; r <= R_NZ; r++)
        if (s->old & BIT(r)) names[k++] = PyTuple_GET_ITEM(c->state_fields, r);
    if (!isfinite(t_s)) names[k++] = PyTuple_GET_ITEM(c->fd_fields, F_T);
    for (int r = R_AN; r <= R_AE; r++)
        if (d->first & BIT(r)) names[k++] = PyTuple_GET_ITEM(c->state_fields, r);
    if (!isfinite(PyFloat_AsDouble(d->turn))) names[k++] = PyTuple_GET_ITEM(c->fd_fields, F_TURN);
    const int body[] = {R_NX, R_NY, R_ALPHA, R_BETA}; /* R_NZ is named by now if stale */
    for (int j = 0; j < 4; j++)
        if (d->missing & BIT(body[j])) names[k++] = PyTuple_GET_ITEM(c->state_fields, body[j]);
    PyObject *out = PyTuple_New(k);
    if (out == NULL) return NULL;
    for (int j = 0; j < k; j++) PyTuple_SET_ITEM(out, j, new_ref(names[j]));
    return out;
}

static PyObject *flight_data_of(const Core *c, PyObject **held, const Sample *s,
                                const Derived *d, PyObject *stale) {
    PyObject *const *v = s->v;
    PyObject *f[F_COUNT] = {
        [F_T] = new_ref(held[S_T]),
        [F_GAMMA] = PyFloat_FromDouble(d->gamma_rad * c->n[N_RAD_TO_DEG]),
        [F_TURN] = new_ref(d->turn),
        [F_TRACK] = new_ref(d->track),
        [F_NX] = new_ref(d->nx),
        [F_GROUND] = new_ref(d->ground),
        [F_NZ] = new_ref(v[R_NZ]),
        [F_IAS] = new_ref(v[R_IAS]),
        [F_TAS] = new_ref(v[R_TAS]),
        [F_PITCH] = new_ref(v[R_PITCH]),
        [F_BANK] = new_ref(v[R_ROLL]),
        [F_HEIGHT] = new_ref(v[R_AGL]),
        [F_LAT] = new_ref(v[R_LAT]),
        [F_LON] = new_ref(v[R_LON]),
        [F_MSL] = new_ref(v[R_MSL]),
        [F_VALID] = PyBool_FromLong(PyTuple_GET_SIZE(stale) == 0),
        [F_STALE] = new_ref(stale),
    };
    return slots_build(c->fd_type, c->fd_at, f, F_COUNT);
}

/* (FlightData, memory): the memory kept unless the sample is accepted, or is the first of a
 * stream whose only fault is the turn rate it cannot show yet. */
static PyObject *result(const Core *c, PyObject **held, const Sample *s, const Derived *d,
                        PyObject *memory) {
    PyObject *stale = stale_names(c, s, PyFloat_AsDouble(held[S_T]), d);
    if (stale == NULL) return NULL;
    Py_ssize_t k = PyTuple_GET_SIZE(stale);
    int first_only = d->first && k == __builtin_popcount(d->first);
    PyObject *kept;
    if (k > 0 && !first_only) {
        kept = new_ref(memory);
    } else {
        PyObject *mv[M_COUNT] = {new_ref(held[S_T]), new_ref(d->track), new_ref(d->turn)};
        kept = slots_build(c->memory_type, c->memory_at, mv, M_COUNT);
    }
    PyObject *fd = flight_data_of(c, held, s, d, stale);
    Py_DECREF(stale);
    if (fd == NULL || kept == NULL) {
        Py_XDECREF(fd);
        Py_XDECREF(kept);
        return NULL;
    }
    PyObject *out = PyTuple_New(2);
    if (out == NULL) {
        Py_DECREF(fd);
        Py_DECREF(kept);
        return NULL;
    }
    PyTuple_SET_ITEM(out, 0, fd);
    PyTuple_SET_ITEM(out, 1, kept);
    return out;
}

/* ------------------------------------------------------------------------ the Python face */

static PyObject *Core_flight_data(Core *c, PyObject *const *args, Py_ssize_t nargs) {
    if (c->state_fields == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Core was not initialised");
        return NULL;
    }
    if (nargs != 4) {
        PyErr_Format(PyExc_TypeError, "flight_data takes 4 arguments, got %zd", nargs);
        return NULL;
    }
    double now_s = as_double(args[1]), ttl_s = as_double(args[2]);
    if (PyErr_Occurred()) return NULL;
    PyObject *held[S_COUNT], *out = NULL;
    Sample s;
    Memory m = {{NULL}, 0, 0.0, 0.0, 0.0};
    Derived d = {NULL, NULL, NULL, NULL, 0.0, 0, 0};
    if (fields_of(args[0], c->state_type, c->state_at, c->state_fields, held, S_COUNT) < 0)
        return NULL;
    double t_s = as_double(held[S_T]);
    if (!PyErr_Occurred() && read_sample(c, held, now_s, ttl_s, &s) == 0 &&
        read_memory(c, args[3], &m) == 0 && derive(c, &s, t_s, &m, &d) == 0)
        out = result(c, held, &s, &d, args[3]);
    PyObject *made[] = {d.ground, d.track, d.turn, d.nx};
    release(made, 4);
    release(m.obj, M_COUNT);
    release(held, S_COUNT);
    return out;
}

/* ------------------------------------------------------------------------ construction */

static int numbers(PyObject *tuple, double *out, Py_ssize_t n, const char *what) {
    if (PyTuple_GET_SIZE(tuple) != n) {
        PyErr_Format(PyExc_ValueError, "need %zd %s, got %zd", n, what, PyTuple_GET_SIZE(tuple));
        return -1;
    }
    for (Py_ssize_t k = 0; k < n; k++) {
        out[k] = PyFloat_AsDouble(PyTuple_GET_ITEM(tuple, k));
        if (out[k] == -1.0 && PyErr_Occurred()) return -1;
        if (!isfinite(out[k])) {
            PyErr_Format(PyExc_ValueError, "%s %zd is not finite", what, k);
            return -1;
        }
    }
    return 0;
}

static int Core_init(Core *c, PyObject *args, PyObject *kwds) {
    PyObject *nums, *bounds, *names[3], *nan, *hypot;
    PyTypeObject *type[3];
    double lohi[2 * R_COUNT];
    (void)kwds;
    if (c->state_fields != NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Core is already initialised");
        return -1;
    }
    if (!PyArg_ParseTuple(args, "O!O!O!O!O!O!O!O!O!O", &PyTuple_Type, &nums, &PyTuple_Type,
                          &bounds, &PyType_Type, &type[0], &PyTuple_Type, &names[0],
                          &PyType_Type, &type[1], &PyTuple_Type, &names[1], &PyType_Type,
                          &type[2], &PyTuple_Type, &names[2], &PyFloat_Type, &nan, &hypot))
        return -1;
    if (!isnan(PyFloat_AS_DOUBLE(nan)) || !PyCallable_Check(hypot)) {
        PyErr_SetString(PyExc_TypeError, "need math.nan and math.hypot");
        return -1;
    }
    if (numbers(nums, c->n, N_COUNT, "numbers") < 0 ||
        numbers(bounds, lohi, 2 * R_COUNT, "bounds") < 0 ||
        slots_offsets(type[0], names[0], c->state_at, S_COUNT) < 0 ||
        slots_offsets(type[1], names[1], c->fd_at, F_COUNT) < 0 ||
        slots_offsets(type[2], names[2], c->memory_at, M_COUNT) < 0)
        return -1;
    for (int r = 0; r < R_COUNT; r++) {
        c->lo[r] = lohi[2 * r];
        c->hi[r] = lohi[2 * r + 1];
    }
    PyObject **keep[] = {&c->state_fields, &c->fd_fields, &c->memory_fields, &c->nan, &c->hypot};
    PyObject *got[] = {names[0], names[1], names[2], nan, hypot};
    for (int k = 0; k < 5; k++) *keep[k] = new_ref(got[k]);
    PyTypeObject **types[] = {&c->state_type, &c->fd_type, &c->memory_type};
    for (int k = 0; k < 3; k++) *types[k] = (PyTypeObject *)new_ref((PyObject *)type[k]);
    return 0;
}

static void Core_dealloc(Core *c) {
    PyObject *refs[] = {c->state_fields, c->fd_fields, c->memory_fields, c->nan, c->hypot,
                        (PyObject *)c->state_type, (PyObject *)c->fd_type,
                        (PyObject *)c->memory_type};
    release(refs, 8);
    Py_TYPE(c)->tp_free((PyObject *)c);
}

static PyMethodDef Core_methods[] = {
    {"flight_data", (PyCFunction)(void (*)(void))Core_flight_data, METH_FASTCALL,
     "flight_data(state, now_s, ttl_s, memory) -> (FlightData, TrackerMemory)."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject CoreType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "tactile_hil.logic._flightdata.Core",
    .tp_doc = "flightdata.py's flight_data, compiled (see tactile_hil/logic/flightdata.py).",
    .tp_basicsize = sizeof(Core),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Core_init,
    .tp_dealloc = (destructor)Core_dealloc,
    .tp_methods = Core_methods,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_flightdata", "The compiled flight_data.", -1,
    NULL, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__flightdata(void) {
    if (PyType_Ready(&CoreType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&CoreType);
    if (PyModule_AddObject(m, "Core", (PyObject *)&CoreType) < 0) {
        Py_DECREF(&CoreType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
