/* The compiled storage of StateAssembler (tactile_hil/sim/xplane/assemble.py): every field's
 * latest value, stamp and BAD flag, and the AircraftState built from them.
 *
 * Nothing here is X-Plane: Assembler() takes the fields (AircraftState's value fields, in
 * order), their PLAUSIBLE bounds, the RREF index of the first subscription and, per
 * subscription, its field and scale, and the AircraftState type; assemble.py reads them from
 * the version map and the model once. This file only does what ReferenceCore in assemble.py
 * does, step for step: a taken value is raw * scale (one double multiply, as Python's), kept
 * if lo <= value <= hi, else NaN, the field BAD and counted in `rejected`; the stamp is the
 * now_s object given, and stamp_s lists the fields in the order they were first stamped, as
 * the reference's dict does (tests/test_xplane_assemble_core.py).
 *
 * Why compiled: per datagram the Python storage made ~20 dict writes and a set update per
 * field, and state() built a 23-field frozen dataclass through its __init__; after an idle
 * wait that cold code cost tens of us a datagram. state() builds the AircraftState at its
 * slots' offsets (tactile_hil/_slots.h), without running its __init__.
 */
#include "_slots.h"
#include <math.h>
#include <stdint.h>
#include <string.h>

enum { MAX_FIELDS = 64 };  /* AircraftState has 20 value fields */
enum { ON_STACK = 256 };   /* pairs read without an allocation (X-Plane sends <= 183) */
enum { EXTRA = 3 };        /* t_s, stamp_s, bad: the state's fields beside the values */

typedef struct {
    PyObject_HEAD
    int ready;                 /* set by a complete init */
    Py_ssize_t n;              /* fields */
    PyObject *names;           /* tuple of n str */
    double lo[MAX_FIELDS], hi[MAX_FIELDS], value[MAX_FIELDS];
    PyObject *stamp[MAX_FIELDS]; /* the now_s of each field's latest take; NULL: never */
    char bad[MAX_FIELDS];
    int order[MAX_FIELDS];     /* the fields stamped, in the order of their first stamp */
    Py_ssize_t n_stamped;
    long first;                /* the RREF index of subscription 0 */
    Py_ssize_t n_index;        /* subscriptions */
    int index_field[MAX_FIELDS];
    double index_scale[MAX_FIELDS];
    PyTypeObject *state_type;
    Py_ssize_t state_at[MAX_FIELDS + EXTRA]; /* t_s, the n values, stamp_s, bad */
    Py_ssize_t rejected;       /* values not plausible */
} Assembler;

/* ------------------------------------------------------------------------ the storage */

static void store(Assembler *a, int f, double v, PyObject *now) {
    if (a->stamp[f] == NULL) a->order[a->n_stamped++] = f;
    Py_INCREF(now);
    Py_XSETREF(a->stamp[f], now);
    if (a->lo[f] <= v && v <= a->hi[f]) { /* false for NaN and +-inf: the bounds are finite */
        a->value[f] = v;
        a->bad[f] = 0;
    } else {
        a->value[f] = NAN;
        a->bad[f] = 1;
        a->rejected++;
    }
}

/* The (int, float) pairs of sequence `pairs` into idx/val (cap of them, or allocated): how
 * many, or -1 with an error. Nothing is stored before every pair has been read. */
static Py_ssize_t read_pairs(PyObject *pairs, long **idx, double **val, Py_ssize_t cap) {
    PyObject *seq = PySequence_Fast(pairs, "need a sequence of (int, float) pairs");
    if (seq == NULL) return -1;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    if (n > cap) {
        *idx = PyMem_Malloc((size_t)n * sizeof(long));
        *val = PyMem_Malloc((size_t)n * sizeof(double));
        if (*idx == NULL || *val == NULL) {
            PyErr_NoMemory();
            n = -1;
        }
    }
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *pair = PySequence_Fast_GET_ITEM(seq, k);
        if (!PyTuple_Check(pair) || PyTuple_GET_SIZE(pair) != 2) {
            PyErr_SetString(PyExc_TypeError, "need a sequence of (int, float) pairs");
            n = -1;
            break;
        }
        (*idx)[k] = PyLong_AsLong(PyTuple_GET_ITEM(pair, 0));
        if ((*idx)[k] == -1 && PyErr_Occurred()) n = -1;
        PyObject *v = PyTuple_GET_ITEM(pair, 1);
        if (n >= 0) (*val)[k] = PyFloat_CheckExact(v) ? PyFloat_AS_DOUBLE(v) : PyFloat_AsDouble(v);
        if (n >= 0 && (*val)[k] == -1.0 && PyErr_Occurred()) n = -1;
        if (n < 0) break;
    }
    Py_DECREF(seq);
    return n;
}

/* rref: pairs are (RREF index, raw), those of other indices skipped; take: (field, value). */
static PyObject *apply(Assembler *a, PyObject *const *args, Py_ssize_t nargs, int rref) {
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "need (pairs, now_s)");
        return NULL;
    }
    if (!a->ready) {
        PyErr_SetString(PyExc_RuntimeError, "Assembler was not initialised");
        return NULL;
    }
    long idx_s[ON_STACK], *idx = idx_s;
    double val_s[ON_STACK], *val = val_s;
    Py_ssize_t n = read_pairs(args[0], &idx, &val, ON_STACK), taken = 0;
    for (Py_ssize_t k = 0; !rref && k < n; k++)
        if (idx[k] < 0 || idx[k] >= a->n) {
            PyErr_Format(PyExc_IndexError, "field %ld outside [0, %zd)", idx[k], a->n);
            n = -1;
        }
    for (Py_ssize_t k = 0; k < n; k++) {
        long s = idx[k] - a->first;
        if (!rref) store(a, (int)idx[k], val[k], args[1]);
        else if (idx[k] >= a->first && s < a->n_index)
            store(a, a->index_field[s], val[k] * a->index_scale[s], args[1]);
        else continue;
        taken++;
    }
    if (idx != idx_s) PyMem_Free(idx);
    if (val != val_s) PyMem_Free(val);
    return n < 0 ? NULL : PyLong_FromSsize_t(taken);
}

static PyObject *Assembler_rref(Assembler *a, PyObject *const *args, Py_ssize_t nargs) {
    return apply(a, args, nargs, 1);
}

static PyObject *Assembler_take(Assembler *a, PyObject *const *args, Py_ssize_t nargs) {
    return apply(a, args, nargs, 0);
}

/* An RREF reply as it arrived, the common case taken without a Python object per pair: the
 * prologue "RREF" and one byte, then little-endian (int32 index, float32 value) pairs, as
 * codec.py's PROLOGUE_LEN, _PAIR and RREF_MAX_PAIRS say (the module exports its copies for
 * tests/test_xplane_assemble_core.py to compare). Taken only if every index is one of this
 * core's subscriptions and in `subscribed`; anything else is left whole to the codec and the
 * intake, which count it (-1), so that nothing is taken or counted twice. */
enum { PROLOGUE_LEN = 5, PAIR_LEN = 8, MAX_PAIRS = 183 };

static long le_int32(const unsigned char *p) {
    uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
    int32_t i;
    memcpy(&i, &u, sizeof i);
    return i;
}

static double le_float32(const unsigned char *p) {
    uint32_t u = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
    float f;
    memcpy(&f, &u, sizeof f);
    return (double)f; /* as struct's "<f" widens it */
}

/* How many of the pairs at p are this core's and subscribed: all n, or -1 (none taken);
 * -2 with an error. */
static Py_ssize_t owned_pairs(const Assembler *a, const unsigned char *p, Py_ssize_t n,
                              PyObject *subscribed) {
    for (Py_ssize_t k = 0; k < n; k++) {
        long index = le_int32(p + k * PAIR_LEN);
        if (index < a->first || index - a->first >= a->n_index) return -1;
        PyObject *key = PyLong_FromLong(index);
        int known = key == NULL ? -1 : PySet_Contains(subscribed, key);
        Py_XDECREF(key);
        if (known <= 0) return known < 0 ? -2 : -1;
    }
    return n;
}

static PyObject *Assembler_read_rref(Assembler *a, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 4 || !PyAnySet_Check(args[2])) {
        PyErr_SetString(PyExc_TypeError, "need (datagram, size, subscribed set, now_s)");
        return NULL;
    }
    if (!a->ready) {
        PyErr_SetString(PyExc_RuntimeError, "Assembler was not initialised");
        return NULL;
    }
    Py_ssize_t size = PyLong_AsSsize_t(args[1]);
    if (size == -1 && PyErr_Occurred()) return NULL;
    Py_buffer view;
    if (PyObject_GetBuffer(args[0], &view, PyBUF_SIMPLE) < 0) return NULL;
    Py_ssize_t n = -1;
    if (size < 0 || size > view.len) {
        PyErr_Format(PyExc_ValueError, "size %zd outside the datagram's %zd bytes", size,
                     view.len);
        n = -2;
    } else if (size > PROLOGUE_LEN && (size - PROLOGUE_LEN) % PAIR_LEN == 0 &&
               (size - PROLOGUE_LEN) / PAIR_LEN <= MAX_PAIRS && memcmp(view.buf, "RREF", 4) == 0) {
        const unsigned char *pairs = (const unsigned char *)view.buf + PROLOGUE_LEN;
        n = owned_pairs(a, pairs, (size - PROLOGUE_LEN) / PAIR_LEN, args[2]);
        for (Py_ssize_t k = 0; k < n; k++) {
            long s = le_int32(pairs + k * PAIR_LEN) - a->first;
            store(a, a->index_field[s], le_float32(pairs + k * PAIR_LEN + 4) * a->index_scale[s],
                  args[3]);
        }
    }
    PyBuffer_Release(&view);
    return n == -2 ? NULL : PyLong_FromSsize_t(n);
}

/* ------------------------------------------------------------------------ the state */

static PyObject *stamps(const Assembler *a) {
    PyObject *d = PyDict_New();
    for (Py_ssize_t k = 0; d != NULL && k < a->n_stamped; k++) {
        int f = a->order[k];
        if (PyDict_SetItem(d, PyTuple_GET_ITEM(a->names, f), a->stamp[f]) < 0) Py_CLEAR(d);
    }
    return d;
}

static PyObject *bad_set(const Assembler *a) {
    PyObject *s = PyFrozenSet_New(NULL);
    for (Py_ssize_t f = 0; s != NULL && f < a->n; f++)
        if (a->bad[f] && PySet_Add(s, PyTuple_GET_ITEM(a->names, f)) < 0) Py_CLEAR(s);
    return s;
}

static PyObject *Assembler_state(Assembler *a, PyObject *now) {
    if (!a->ready) {
        PyErr_SetString(PyExc_RuntimeError, "Assembler was not initialised");
        return NULL;
    }
    PyObject *v[MAX_FIELDS + EXTRA];
    Py_ssize_t n = a->n;
    v[0] = Py_NewRef(now);
    for (Py_ssize_t f = 0; f < n; f++) v[1 + f] = PyFloat_FromDouble(a->value[f]);
    v[n + 1] = stamps(a);
    v[n + 2] = bad_set(a);
    return slots_build(a->state_type, a->state_at, v, n + EXTRA);
}

/* ------------------------------------------------------------------------ construction */

static int bounds(Assembler *a, PyObject *given) {
    if (PyTuple_GET_SIZE(given) != a->n) {
        PyErr_Format(PyExc_ValueError, "need %zd bounds", a->n);
        return -1;
    }
    for (Py_ssize_t f = 0; f < a->n; f++) {
        PyObject *b = PyTuple_GET_ITEM(given, f);
        if (!PyTuple_Check(b) || !PyArg_ParseTuple(b, "dd", &a->lo[f], &a->hi[f])) {
            if (!PyErr_Occurred()) PyErr_SetString(PyExc_TypeError, "need (lo, hi) bounds");
            return -1;
        }
        if (!isfinite(a->lo[f]) || !isfinite(a->hi[f])) {
            PyErr_Format(PyExc_ValueError, "bounds %zd are not finite", f);
            return -1;
        }
    }
    return 0;
}

static int subscriptions(Assembler *a, PyObject *given) {
    a->n_index = PyTuple_GET_SIZE(given);
    if (a->n_index > MAX_FIELDS) {
        PyErr_Format(PyExc_ValueError, "at most %d subscriptions", MAX_FIELDS);
        return -1;
    }
    for (Py_ssize_t s = 0; s < a->n_index; s++) {
        PyObject *sub = PyTuple_GET_ITEM(given, s);
        if (!PyTuple_Check(sub) ||
            !PyArg_ParseTuple(sub, "id", &a->index_field[s], &a->index_scale[s])) {
            if (!PyErr_Occurred()) PyErr_SetString(PyExc_TypeError, "need (field, scale) pairs");
            return -1;
        }
        if (a->index_field[s] < 0 || a->index_field[s] >= a->n) {
            PyErr_Format(PyExc_ValueError, "subscription %zd: no field %d", s,
                         a->index_field[s]);
            return -1;
        }
    }
    return 0;
}

static int Assembler_init(Assembler *a, PyObject *args, PyObject *kwds) {
    PyObject *names, *given_bounds, *subs, *state_fields;
    PyTypeObject *state_type;
    (void)kwds;
    if (a->names != NULL) { /* once only, even after a failed init */
        PyErr_SetString(PyExc_RuntimeError, "Assembler is already initialised");
        return -1;
    }
    if (!PyArg_ParseTuple(args, "O!O!lO!O!O!", &PyTuple_Type, &names, &PyTuple_Type,
                          &given_bounds, &a->first, &PyTuple_Type, &subs, &PyType_Type,
                          &state_type, &PyTuple_Type, &state_fields))
        return -1;
    a->n = PyTuple_GET_SIZE(names);
    if (a->n > MAX_FIELDS) {
        PyErr_Format(PyExc_ValueError, "at most %d fields", MAX_FIELDS);
        return -1;
    }
    a->names = Py_NewRef(names); /* Assembler_dealloc releases it, also after a failed init */
    for (Py_ssize_t f = 0; f < a->n; f++) {
        a->value[f] = NAN;
        if (!PyUnicode_Check(PyTuple_GET_ITEM(names, f))) {
            PyErr_SetString(PyExc_TypeError, "the field names must be str");
            return -1;
        }
    }
    if (bounds(a, given_bounds) < 0 || subscriptions(a, subs) < 0 ||
        slots_offsets(state_type, state_fields, a->state_at, a->n + EXTRA) < 0)
        return -1;
    a->state_type = (PyTypeObject *)Py_NewRef(state_type);
    a->ready = 1;
    return 0;
}

static void Assembler_dealloc(Assembler *a) {
    for (Py_ssize_t f = 0; f < MAX_FIELDS; f++) Py_XDECREF(a->stamp[f]);
    Py_XDECREF(a->names);
    Py_XDECREF(a->state_type);
    Py_TYPE(a)->tp_free((PyObject *)a);
}

static PyMethodDef Assembler_methods[] = {
    {"rref", (PyCFunction)(void (*)(void))Assembler_rref, METH_FASTCALL,
     "rref(pairs, now_s): take the (index, raw) pairs of subscribed indices; how many."},
    {"take", (PyCFunction)(void (*)(void))Assembler_take, METH_FASTCALL,
     "take(pairs, now_s): take the (field, value) pairs; how many."},
    {"read_rref", (PyCFunction)(void (*)(void))Assembler_read_rref, METH_FASTCALL,
     "read_rref(datagram, size, subscribed, now_s): take the RREF reply in datagram[:size] if "
     "every index is a subscription and in subscribed: how many pairs; else -1, nothing taken."},
    {"state", (PyCFunction)Assembler_state, METH_O,
     "state(now_s): the AircraftState of the values taken so far."},
    {NULL, NULL, 0, NULL},
};

static PyMemberDef Assembler_members[] = {
    {"rejected", T_PYSSIZET, offsetof(Assembler, rejected), READONLY,
     "values not plausible, stored as NaN with the field BAD"},
    {NULL, 0, 0, 0, NULL},
};

static PyTypeObject AssemblerType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "tactile_hil.sim.xplane._assemble.Assembler",
    .tp_doc = "StateAssembler's storage, compiled (see tactile_hil/sim/xplane/assemble.py).",
    .tp_basicsize = sizeof(Assembler),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Assembler_init,
    .tp_dealloc = (destructor)Assembler_dealloc,
    .tp_methods = Assembler_methods,
    .tp_members = Assembler_members,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_assemble", "StateAssembler's compiled storage.", -1,
    NULL, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__assemble(void) {
    if (PyType_Ready(&AssemblerType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    if (PyModule_AddIntConstant(m, "PROLOGUE_LEN", PROLOGUE_LEN) < 0 ||
        PyModule_AddIntConstant(m, "PAIR_LEN", PAIR_LEN) < 0 ||
        PyModule_AddIntConstant(m, "MAX_PAIRS", MAX_PAIRS) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    Py_INCREF(&AssemblerType);
    if (PyModule_AddObject(m, "Assembler", (PyObject *)&AssemblerType) < 0) {
        Py_DECREF(&AssemblerType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
