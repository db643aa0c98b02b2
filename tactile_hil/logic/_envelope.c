/* The compiled evaluate_envelope: the limits of tactile_hil/logic/envelope.py for one sample.
 *
 * Nothing here is an aircraft: Envelope() takes the aircraft's numbers, the limits' names and
 * units, the FlightData type and fields to read and the two result types from envelope.py
 * (compile_envelope reads them from an AircraftConfig once). This file only does the
 * arithmetic of envelope.py's evaluate_envelope, operation for operation: the same order, the
 * same comparisons (Python's min and max keep the first of equals, so py_min/py_max), the
 * same libm calls (asin; pow for `** 2`, with float_pow's overflow error), built with
 * -ffp-contract=off (no fused multiply-add), so that every float is the Python's bit for bit
 * (tests/test_envelope_core.py).
 *
 * evaluate(fd) returns a new EnvelopeStatus of eight new LimitStatus, their fields set as
 * their dataclass __init__ sets them, without running that Python (constructing those nine
 * is most of the Python stage's ~80 us of thread CPU after an idle wait). The fields are
 * slots (the dataclasses have slots=True), so they are written, and a FlightData's read, at
 * the offsets of their member descriptors, found by name when the Envelope is built
 * (tactile_hil/_slots.h): a call would otherwise make 69 trips through the generic attribute
 * machinery.
 */
#include "_slots.h"
#include <errno.h>
#include <math.h>

/* The numbers, in the order envelope.py's NUMBERS names them. */
enum {
    N_K, N_VNE, N_VS, N_VS_INV, N_POS, N_NEG,  /* eq 12-14 and the V-n diagram */
    N_PITCH_MAX, N_PITCH_MIN, N_BANK_MAX,       /* the attitude limits */
    N_MIN_IAS, N_GROUND,                        /* the ground guard */
    N_WL_BELOW, N_RAMP_H, N_RAMP_BANK, N_WL_TOL, /* eq 15 */
    N_BAND_GAMMA, N_BAND_PITCH, N_BAND_BANK, N_BAND_NZ,
    N_KT_TO_MPS, N_G, N_RAD_TO_DEG,             /* units: what envelope.py multiplies by */
    N_COUNT
};
/* The limits, in the order of EnvelopeStatus.limits. */
enum { L_GAMMA_UP, L_GAMMA_LO, L_BANK_H, L_BANK, L_PITCH_UP, L_PITCH_LO, L_NZ_UP, L_NZ_LO, L_COUNT };
/* The FlightData fields read, in the order of envelope.py's READ. */
enum { F_GAMMA, F_NX, F_IAS, F_BANK, F_HEIGHT, F_PITCH, F_NZ, F_COUNT };
enum { LIMIT_FIELDS = 7 };  /* name, unit, limit, value, margin, proximity, binds */
enum { STATUS_FIELDS = 6 }; /* limits, gamma_prox, pitch_prox, bank_prox, envelope_prox, binding */

typedef struct {
    double limit, margin, proximity;
    int binds;
    int value; /* which field read is the limit's value (F_...) */
} Limit;

typedef struct {
    PyObject_HEAD
    double n[N_COUNT];
    PyObject *names, *units; /* tuples of L_COUNT str */
    PyObject *none;          /* `binding` when no limit is near */
    PyObject *read;          /* tuple of F_COUNT attribute names */
    PyTypeObject *fd_type, *limit_type, *status_type;
    Py_ssize_t fd_at[F_COUNT], limit_at[LIMIT_FIELDS], status_at[STATUS_FIELDS]; /* offsets */
} Envelope;

/* ------------------------------------------------------------------------ the arithmetic */

static double py_min(double a, double b) { return b < a ? b : a; }
static double py_max(double a, double b) { return b > a ? b : a; }

static double proximity(double margin, double band) {
    if (margin <= 0.0) return 1.0;
    return py_max(0.0, 1.0 - margin / band);
}

static void status(Limit *l, int value, double limit, double margin, double band) {
    *l = (Limit){limit, margin, proximity(margin, band), 1, value};
}

static void unbound(Limit *l, int value) { *l = (Limit){NAN, INFINITY, 0.0, 0, value}; }

/* Python's `r ** 2` for a float r (float_pow): libm pow on |r|, an overflow an error. */
static int py_square(double r, double *out) {
    if (r == 0.0 || r == 1.0 || !isfinite(r)) {
        *out = r * r; /* float_pow's special cases: 0.0, 1.0, inf, nan */
        return 0;
    }
    volatile double two = 2.0; /* a constant 2.0 lets the compiler make pow(r, 2.0) r * r */
    errno = 0;
    double y = pow(fabs(r), two);
    if (errno == 0 && isinf(y)) errno = ERANGE;
    else if (errno == ERANGE && y == 0.0) errno = 0;
    if (errno != 0) {
        PyErr_SetFromErrno(errno == ERANGE ? PyExc_OverflowError : PyExc_ValueError);
        return -1;
    }
    *out = y;
    return 0;
}

static void gamma_limits(const double *n, const double *x, int airborne, Limit *lim) {
    double g = x[F_GAMMA], band = n[N_BAND_GAMMA];
    if (!(airborne && isfinite(x[F_NX]) && isfinite(g))) {
        unbound(&lim[L_GAMMA_LO], F_GAMMA);
        unbound(&lim[L_GAMMA_UP], F_GAMMA);
        return;
    }
    double v = x[F_IAS] * n[N_KT_TO_MPS];
    double arg_l = x[F_NX] - n[N_K] * (n[N_VNE] * n[N_KT_TO_MPS] - v) / n[N_G];
    double arg_u = x[F_NX] - n[N_K] * (n[N_VS] * n[N_KT_TO_MPS] - v) / n[N_G];
    if (arg_l < -1.0) {
        unbound(&lim[L_GAMMA_LO], F_GAMMA);
    } else {
        double l = arg_l > 1.0 ? 90.0 : asin(arg_l) * n[N_RAD_TO_DEG];
        status(&lim[L_GAMMA_LO], F_GAMMA, l, g - l, band);
    }
    if (arg_u > 1.0) {
        unbound(&lim[L_GAMMA_UP], F_GAMMA);
    } else {
        double l = arg_u < -1.0 ? -90.0 : asin(arg_u) * n[N_RAD_TO_DEG];
        status(&lim[L_GAMMA_UP], F_GAMMA, l, l - g, band);
    }
}

static void bank_limits(const double *n, const double *x, Limit *lim) {
    double phi = fabs(x[F_BANK]), band = n[N_BAND_BANK], h = x[F_HEIGHT];
    if (!isfinite(phi)) {
        unbound(&lim[L_BANK_H], F_BANK);
        unbound(&lim[L_BANK], F_BANK);
        return;
    }
    double overall = n[N_BANK_MAX];
    status(&lim[L_BANK], F_BANK, overall, overall - phi, py_min(band, overall));
    if (!isfinite(h)) {
        unbound(&lim[L_BANK_H], F_BANK);
        return;
    }
    double by_height =
        h <= n[N_WL_BELOW] ? 0.0 : n[N_RAMP_BANK] * (h - n[N_WL_BELOW]) / n[N_RAMP_H];
    if (by_height >= overall) {
        unbound(&lim[L_BANK_H], F_BANK);
        return;
    }
    double l = py_max(n[N_WL_TOL], by_height);
    status(&lim[L_BANK_H], F_BANK, l, l - phi, py_min(band, l));
}

static void pitch_limits(const double *n, const double *x, Limit *lim) {
    double th = x[F_PITCH], band = n[N_BAND_PITCH];
    if (!isfinite(th)) {
        unbound(&lim[L_PITCH_UP], F_PITCH);
        unbound(&lim[L_PITCH_LO], F_PITCH);
        return;
    }
    double up = n[N_PITCH_MAX], lo = n[N_PITCH_MIN];
    status(&lim[L_PITCH_UP], F_PITCH, up, up - th, band);
    status(&lim[L_PITCH_LO], F_PITCH, lo, th - lo, band);
}

static int nz_limits(const double *n, const double *x, int airborne, Limit *lim) {
    double nz = x[F_NZ], band = n[N_BAND_NZ], upright, inverted;
    if (!(airborne && isfinite(nz))) {
        unbound(&lim[L_NZ_UP], F_NZ);
        unbound(&lim[L_NZ_LO], F_NZ);
        return 0;
    }
    if (py_square(x[F_IAS] / n[N_VS], &upright) < 0 ||
        py_square(x[F_IAS] / n[N_VS_INV], &inverted) < 0)
        return -1;
    double n_max = py_min(n[N_POS], upright), n_min = py_max(n[N_NEG], -inverted);
    status(&lim[L_NZ_UP], F_NZ, n_max, n_max - nz, band);
    status(&lim[L_NZ_LO], F_NZ, n_min, nz - n_min, band);
    return 0;
}

static int evaluate(const double *n, const double *x, Limit *lim) {
    int airborne = x[F_IAS] >= n[N_MIN_IAS] && x[F_HEIGHT] > n[N_GROUND];
    gamma_limits(n, x, airborne, lim);
    bank_limits(n, x, lim);
    pitch_limits(n, x, lim);
    return nz_limits(n, x, airborne, lim);
}

/* ------------------------------------------------------------------------ the Python face */

static PyObject *new_ref(PyObject *o) {
    Py_INCREF(o);
    return o;
}

static PyObject *make_limit(const Envelope *e, int k, const Limit *l, PyObject *value) {
    PyObject *v[LIMIT_FIELDS] = {
        new_ref(PyTuple_GET_ITEM(e->names, k)), new_ref(PyTuple_GET_ITEM(e->units, k)),
        PyFloat_FromDouble(l->limit),           new_ref(value),
        PyFloat_FromDouble(l->margin),          PyFloat_FromDouble(l->proximity),
        PyBool_FromLong(l->binds),
    };
    return slots_build(e->limit_type, e->limit_at, v, LIMIT_FIELDS);
}

static PyObject *make_status(const Envelope *e, const Limit *lim, PyObject **read) {
    PyObject *limits = PyTuple_New(L_COUNT);
    if (limits == NULL) return NULL;
    for (int k = 0; k < L_COUNT; k++) {
        PyObject *item = make_limit(e, k, &lim[k], read[lim[k].value]);
        if (item == NULL) {
            Py_DECREF(limits);
            return NULL;
        }
        PyTuple_SET_ITEM(limits, k, item);
    }
    int top = 0; /* max(limits, key=proximity): the first of the highest */
    for (int k = 1; k < L_COUNT; k++)
        if (lim[k].proximity > lim[top].proximity) top = k;
    PyObject *v[STATUS_FIELDS] = {
        limits,
        PyFloat_FromDouble(py_max(lim[L_GAMMA_UP].proximity, lim[L_GAMMA_LO].proximity)),
        PyFloat_FromDouble(py_max(lim[L_PITCH_UP].proximity, lim[L_PITCH_LO].proximity)),
        PyFloat_FromDouble(py_max(lim[L_BANK_H].proximity, lim[L_BANK].proximity)),
        PyFloat_FromDouble(py_max(lim[L_NZ_UP].proximity, lim[L_NZ_LO].proximity)),
        new_ref(lim[top].proximity > 0.0 ? PyTuple_GET_ITEM(e->names, top) : e->none),
    };
    return slots_build(e->status_type, e->status_at, v, STATUS_FIELDS);
}

static PyObject *Envelope_evaluate(Envelope *e, PyObject *fd) {
    if (e->read == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Envelope was not initialised");
        return NULL;
    }
    PyObject *read[F_COUNT] = {NULL};
    double x[F_COUNT];
    Limit lim[L_COUNT];
    PyObject *out = NULL;
    int k = 0, own_slots = Py_IS_TYPE(fd, e->fd_type);
    for (; k < F_COUNT; k++) {
        PyObject *name = PyTuple_GET_ITEM(e->read, k);
        read[k] = own_slots ? slots_read(fd, e->fd_at[k], name) : PyObject_GetAttr(fd, name);
        if (read[k] == NULL) break;
        x[k] = PyFloat_CheckExact(read[k]) ? PyFloat_AS_DOUBLE(read[k]) : PyFloat_AsDouble(read[k]);
        if (x[k] == -1.0 && PyErr_Occurred()) break;
    }
    if (k == F_COUNT && evaluate(e->n, x, lim) == 0) out = make_status(e, lim, read);
    for (k = 0; k < F_COUNT; k++) Py_XDECREF(read[k]);
    return out;
}

/* ------------------------------------------------------------------------ construction */

static int sized(PyObject *tuple, Py_ssize_t n, const char *what) {
    if (PyTuple_GET_SIZE(tuple) == n) return 0;
    PyErr_Format(PyExc_ValueError, "need %zd %s, got %zd", n, what, PyTuple_GET_SIZE(tuple));
    return -1;
}

static int Envelope_init(Envelope *e, PyObject *args, PyObject *kwds) {
    PyObject *numbers, *limit_fields, *status_fields;
    PyObject **keep[] = {&e->names, &e->units, &e->none, &e->read};
    PyTypeObject **types[] = {&e->fd_type, &e->limit_type, &e->status_type};
    (void)kwds;
    if (e->read != NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Envelope is already initialised");
        return -1;
    }
    PyObject *got[4];
    PyTypeObject *type[3];
    if (!PyArg_ParseTuple(args, "O!O!O!UO!O!O!O!O!O!", &PyTuple_Type, &numbers, &PyTuple_Type,
                          &got[0], &PyTuple_Type, &got[1], &got[2], &PyType_Type, &type[0],
                          &PyTuple_Type, &got[3], &PyType_Type, &type[1], &PyTuple_Type,
                          &limit_fields, &PyType_Type, &type[2], &PyTuple_Type, &status_fields))
        return -1;
    if (sized(numbers, N_COUNT, "numbers") < 0 || sized(got[0], L_COUNT, "names") < 0 ||
        sized(got[1], L_COUNT, "units") < 0 ||
        slots_offsets(type[0], got[3], e->fd_at, F_COUNT) < 0 ||
        slots_offsets(type[1], limit_fields, e->limit_at, LIMIT_FIELDS) < 0 ||
        slots_offsets(type[2], status_fields, e->status_at, STATUS_FIELDS) < 0)
        return -1;
    for (int k = 0; k < N_COUNT; k++) {
        e->n[k] = PyFloat_AsDouble(PyTuple_GET_ITEM(numbers, k));
        if (e->n[k] == -1.0 && PyErr_Occurred()) return -1;
        if (!isfinite(e->n[k])) {
            PyErr_Format(PyExc_ValueError, "number %d is not finite", k);
            return -1;
        }
    }
    for (int k = 0; k < 4; k++) {
        Py_INCREF(got[k]);
        *keep[k] = got[k];
    }
    for (int k = 0; k < 3; k++) {
        Py_INCREF(type[k]);
        *types[k] = type[k];
    }
    return 0;
}

static void Envelope_dealloc(Envelope *e) {
    Py_XDECREF(e->names);
    Py_XDECREF(e->units);
    Py_XDECREF(e->none);
    Py_XDECREF(e->read);
    Py_XDECREF(e->fd_type);
    Py_XDECREF(e->limit_type);
    Py_XDECREF(e->status_type);
    Py_TYPE(e)->tp_free((PyObject *)e);
}

static PyMethodDef Envelope_methods[] = {
    {"evaluate", (PyCFunction)Envelope_evaluate, METH_O,
     "evaluate(fd): evaluate_envelope(fd, aircraft) for the aircraft it was built from."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject EnvelopeType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "tactile_hil.logic._envelope.Envelope",
    .tp_doc = "The limits of one aircraft, compiled (see tactile_hil/logic/envelope.py).",
    .tp_basicsize = sizeof(Envelope),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Envelope_init,
    .tp_dealloc = (destructor)Envelope_dealloc,
    .tp_methods = Envelope_methods,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_envelope", "The compiled evaluate_envelope.", -1,
    NULL, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__envelope(void) {
    if (PyType_Ready(&EnvelopeType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&EnvelopeType);
    if (PyModule_AddObject(m, "Envelope", (PyObject *)&EnvelopeType) < 0) {
        Py_DECREF(&EnvelopeType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
