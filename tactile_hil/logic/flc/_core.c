/* The compiled single evaluation of CompiledFlc: its three stages on tables built in Python.
 *
 * Nothing here is an FLC: the definition is compiled in tactile_hil/logic/flc/compiled.py
 * (interval lines, guarded ANDs, centroid pieces) and handed over as flat arrays in CSR form
 * (a `start` array of n + 1 offsets into a flat one), which Flc() copies and checks. This file
 * only does the arithmetic of CompiledFlc.evaluate_python, operation for operation: the same
 * order, the same comparisons, built with -ffp-contract=off (no fused multiply-add), so that
 * the result is the Python's bit for bit (tests/test_flc_core.py).
 *
 * evaluate(inputs, stats) reads the inputs' attributes, increments the stats' counters by
 * the names it was given, and returns a new output (a frozen dataclass, its fields set at
 * their slots' offsets as its __init__ sets them, without running that Python: ~10 us of a
 * call after an idle wait; tactile_hil/_slots.h), or the given safe one for a non-finite
 * input. It never raises for a float input.
 */
#include "_slots.h"
#include <math.h>
#include <string.h>

/* The tables, in the order Flc() takes them: 'd' float64, 'i' int32. */
enum {
    T_LO, T_HI,                   /* per input: its universe */
    T_BREAK_START, T_BREAKS,      /* per input: interval starts (CSR over inputs) */
    T_LINE_START, T_LINE_LIT,     /* per interval (all inputs): non-zero terms (CSR) */
    T_LINE_SLOPE, T_LINE_ICPT,    /* ... their lines, beside T_LINE_LIT */
    T_GUARD_START, T_GUARD_SLOT,  /* per literal: the ANDs it guards (CSR), their slot */
    T_OTHER_START, T_OTHERS,      /* per AND: its other literals (CSR) */
    T_SLOT_OUTPUT, T_FALLBACK,    /* per slot: its output; per output: its fallback */
    T_SUB_START, T_SUB_SIGN,      /* per slot: the subsets it leads (CSR), their sign */
    T_MEMBER_START, T_MEMBERS,    /* per subset: its other member slots (CSR) */
    T_PIECE_START, T_PIECES,      /* per subset: its pieces (CSR), 9 floats a piece */
    T_COUNT
};
static const char T_FORMAT[T_COUNT + 1] = "ddidiiddiiiiididiiid";
enum { C_EVALUATIONS, C_NONFINITE, C_CLAMPED, C_NO_RULE, C_COUNT }; /* the counters' names */
enum { PIECE = 9 }; /* s_hi, s_lo, a0, a1, a2, m0, m1, m2, m3 (geometry.py's Piece) */
enum { MAX_INPUTS = 16, MAX_OUTPUTS = 8 }; /* the sizes of two arrays on the stack */

typedef struct {
    PyObject_HEAD
    int ready; /* set by a complete init: the tables are checked */
    Py_ssize_t n_in, n_lit, n_slot, n_out, n_nonzero_max;
    void *t[T_COUNT];
    Py_ssize_t len[T_COUNT];
    PyObject *names;        /* tuple: the inputs' attribute names, in input order */
    PyObject *counter[C_COUNT];
    PyObject *output_type;  /* a dataclass of n_out floats and the fallback flag */
    Py_ssize_t field_at[MAX_OUTPUTS + 1]; /* the offsets of its fields (the flag last) */
    PyObject *safe;         /* returned as it is for a non-finite input */
    double *mu, *cut;       /* scratch: per literal, per slot */
    int *nonzero, *active, *n_active; /* n_nonzero_max; per output: up to n_slot slots */
} Flc;

#define D(c, k) ((const double *)(c)->t[k])
#define I(c, k) ((const int *)(c)->t[k])

/* ------------------------------------------------------------------------ the three stages */

/* bisect.bisect_right(a[0:n], x): the number of items <= x (a sorted). */
static Py_ssize_t bisect_right(const double *a, Py_ssize_t n, double x) {
    Py_ssize_t lo = 0, hi = n;
    while (lo < hi) {
        Py_ssize_t mid = (lo + hi) / 2;
        if (x < a[mid]) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

/* Stage 1: the non-zero memberships. 0: ok, 1: ok and clamped, -1: a non-finite input. */
static int fuzzify(Flc *c, const double *xs, Py_ssize_t *n_nonzero) {
    const double *lo = D(c, T_LO), *hi = D(c, T_HI), *breaks = D(c, T_BREAKS);
    const double *slope = D(c, T_LINE_SLOPE), *icpt = D(c, T_LINE_ICPT);
    const int *bs = I(c, T_BREAK_START), *ls = I(c, T_LINE_START), *lit = I(c, T_LINE_LIT);
    int clamped = 0;
    Py_ssize_t nz = 0;
    memset(c->mu, 0, (size_t)c->n_lit * sizeof(double));
    for (Py_ssize_t i = 0; i < c->n_in; i++) {
        double x = xs[i];
        if (!(lo[i] <= x && x <= hi[i])) {
            if (x != x || x == INFINITY || x == -INFINITY) return -1;
            x = x < lo[i] ? lo[i] : hi[i];
            clamped = 1;
        }
        Py_ssize_t g = bs[i] + bisect_right(breaks + bs[i], bs[i + 1] - bs[i], x) - 1;
        for (int l = ls[g]; l < ls[g + 1]; l++) {
            double v = slope[l] * x + icpt[l];
            if (v > 0.0) {
                c->mu[lit[l]] = v;
                c->nonzero[nz++] = lit[l];
            }
        }
    }
    *n_nonzero = nz;
    return clamped;
}

/* Stage 2: the guarded ANDs of the non-zero literals into the slots' cuts. */
static void fire(Flc *c, Py_ssize_t n_nonzero) {
    const int *gs = I(c, T_GUARD_START), *gslot = I(c, T_GUARD_SLOT);
    const int *os = I(c, T_OTHER_START), *others = I(c, T_OTHERS);
    const int *slot_output = I(c, T_SLOT_OUTPUT);
    const double *mu = c->mu;
    double *cut = c->cut;
    memset(cut, 0, (size_t)c->n_slot * sizeof(double));
    memset(c->n_active, 0, (size_t)c->n_out * sizeof(int));
    for (Py_ssize_t k = 0; k < n_nonzero; k++) {
        int li = c->nonzero[k];
        for (int e = gs[li]; e < gs[li + 1]; e++) {
            int slot = gslot[e];
            double v = mu[li];
            for (int o = os[e]; o < os[e + 1]; o++) {
                double w = mu[others[o]];
                if (w < v) v = w;
            }
            if (v > cut[slot]) {
                if (cut[slot] == 0.0) {
                    int out = slot_output[slot];
                    c->active[out * c->n_slot + c->n_active[out]++] = slot;
                }
                cut[slot] = v;
            }
        }
    }
}

/* Stage 3: the exact centroid of one output from its active slots; 0 when no rule fired. */
static int centroid(const Flc *c, int out, double *value) {
    const int *ss = I(c, T_SUB_START), *ms = I(c, T_MEMBER_START), *members = I(c, T_MEMBERS);
    const int *ps = I(c, T_PIECE_START);
    const double *sign = D(c, T_SUB_SIGN), *pieces = D(c, T_PIECES), *cut = c->cut;
    double area = 0.0, moment = 0.0;
    for (int a = 0; a < c->n_active[out]; a++) {
        int lead = c->active[out * c->n_slot + a];
        for (int s = ss[lead]; s < ss[lead + 1]; s++) {
            double h = cut[lead];
            for (int m = ms[s]; m < ms[s + 1]; m++) {
                double w = cut[members[m]];
                if (w < h) h = w;
            }
            if (h == 0.0) continue;
            for (int p = ps[s]; p < ps[s + 1]; p++) {
                const double *q = pieces + (Py_ssize_t)p * PIECE;
                if (h <= q[0]) {
                    double t = h - q[1];
                    area += sign[s] * (q[2] + t * (q[3] + t * q[4]));
                    moment += sign[s] * (q[5] + t * (q[6] + t * (q[7] + t * q[8])));
                    break;
                }
            }
        }
    }
    if (!(area > 0.0)) return 0;
    *value = moment / area;
    return 1;
}

/* ------------------------------------------------------------------------ the Python face */

static int count(Flc *c, PyObject *stats, int which) {
    PyObject *old = PyObject_GetAttr(stats, c->counter[which]);
    if (old == NULL) return -1;
    PyObject *one = PyLong_FromLong(1);
    PyObject *new = one == NULL ? NULL : PyNumber_Add(old, one);
    Py_DECREF(old);
    Py_XDECREF(one);
    if (new == NULL) return -1;
    int rc = PyObject_SetAttr(stats, c->counter[which], new);
    Py_DECREF(new);
    return rc;
}

static int read_inputs(const Flc *c, PyObject *inputs, double *xs) {
    for (Py_ssize_t i = 0; i < c->n_in; i++) {
        PyObject *v = PyObject_GetAttr(inputs, PyTuple_GET_ITEM(c->names, i));
        if (v == NULL) return -1;
        xs[i] = PyFloat_AsDouble(v);
        Py_DECREF(v);
        if (xs[i] == -1.0 && PyErr_Occurred()) return -1;
    }
    return 0;
}

/* A new output_type holding values[0..n_out-1] and fell_back (tactile_hil/_slots.h). */
static PyObject *make_output(const Flc *c, const double *values, int fell_back) {
    PyObject *v[MAX_OUTPUTS + 1];
    for (Py_ssize_t k = 0; k < c->n_out; k++) v[k] = PyFloat_FromDouble(values[k]);
    v[c->n_out] = PyBool_FromLong(fell_back);
    return slots_build((PyTypeObject *)c->output_type, c->field_at, v, c->n_out + 1);
}

static PyObject *Flc_evaluate(Flc *c, PyObject *const *args, Py_ssize_t nargs) {
    if (nargs != 2) {
        PyErr_SetString(PyExc_TypeError, "evaluate(inputs, stats)");
        return NULL;
    }
    if (!c->ready) {
        PyErr_SetString(PyExc_RuntimeError, "Flc was not initialised");
        return NULL;
    }
    /* The stages run with no Python code between them (it could call evaluate again and
     * overwrite the scratch): the inputs are read first, the counts come after. */
    PyObject *stats = args[1];
    double xs[MAX_INPUTS], values[MAX_OUTPUTS];
    if (count(c, stats, C_EVALUATIONS) < 0 || read_inputs(c, args[0], xs) < 0) return NULL;
    Py_ssize_t n_nonzero;
    int clamped = fuzzify(c, xs, &n_nonzero);
    if (clamped < 0) {
        if (count(c, stats, C_NONFINITE) < 0) return NULL;
        Py_INCREF(c->safe);
        return c->safe;
    }
    fire(c, n_nonzero);
    int fell_back = 0;
    memcpy(values, c->t[T_FALLBACK], (size_t)c->n_out * sizeof(double));
    for (int out = 0; out < c->n_out; out++)
        if (!centroid(c, out, &values[out])) fell_back = 1;
    if (clamped && count(c, stats, C_CLAMPED) < 0) return NULL;
    if (fell_back && count(c, stats, C_NO_RULE) < 0) return NULL;
    return make_output(c, values, fell_back);
}

/* ------------------------------------------------------------------------ construction */

static int take_table(Flc *c, int k, PyObject *obj) {
    Py_buffer view;
    if (PyObject_GetBuffer(obj, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return -1;
    char want = T_FORMAT[k];
    Py_ssize_t size = want == 'd' ? (Py_ssize_t)sizeof(double) : (Py_ssize_t)sizeof(int);
    if (view.itemsize != size || view.format == NULL || view.format[0] != want ||
        view.format[1] != '\0' || view.ndim != 1) {
        PyBuffer_Release(&view);
        PyErr_Format(PyExc_ValueError, "table %d: need a flat '%c' array", k, want);
        return -1;
    }
    c->len[k] = view.len / size;
    c->t[k] = PyMem_Malloc(view.len > 0 ? (size_t)view.len : 1);
    if (c->t[k] != NULL) memcpy(c->t[k], view.buf, (size_t)view.len);
    PyBuffer_Release(&view);
    if (c->t[k] == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    return 0;
}

/* Table `start` holds n + 1 non-decreasing offsets from 0 to the length of table `flat`. */
static int check_start(const Flc *c, int start, Py_ssize_t n, Py_ssize_t flat_len) {
    const int *s = I(c, start);
    int ok = c->len[start] == n + 1 && s[0] == 0 && s[n] == flat_len;
    for (Py_ssize_t k = 0; ok && k < n; k++) ok = s[k] <= s[k + 1];
    if (!ok)
        PyErr_Format(PyExc_ValueError, "table %d: need %zd offsets up to %zd", start, n + 1,
                     flat_len);
    return ok ? 0 : -1;
}

/* Every item of int table `k` indexes something of `bound` items. */
static int check_index(const Flc *c, int k, Py_ssize_t bound) {
    for (Py_ssize_t j = 0; j < c->len[k]; j++)
        if (I(c, k)[j] < 0 || I(c, k)[j] >= bound) {
            PyErr_Format(PyExc_ValueError, "table %d: index %d outside [0, %zd)", k, I(c, k)[j],
                         bound);
            return -1;
        }
    return 0;
}

static int check_tables(Flc *c) {
    Py_ssize_t n_in = c->len[T_LO];
    c->n_in = n_in;
    c->n_lit = c->len[T_GUARD_START] - 1;
    c->n_slot = c->len[T_SLOT_OUTPUT];
    c->n_out = c->len[T_FALLBACK];
    Py_ssize_t n_and = c->len[T_GUARD_SLOT], n_sub = c->len[T_SUB_SIGN];
    if (c->len[T_HI] != n_in || PyTuple_GET_SIZE(c->names) != n_in || n_in > MAX_INPUTS ||
        c->n_out < 1 || c->n_out > MAX_OUTPUTS ||
        c->len[T_LINE_SLOPE] != c->len[T_LINE_LIT] ||
        c->len[T_LINE_ICPT] != c->len[T_LINE_LIT] || c->len[T_PIECES] % PIECE != 0) {
        PyErr_SetString(PyExc_ValueError, "the tables' sizes disagree");
        return -1;
    }
    /* The breaks of an input are its intervals: one line range each, in input order. */
    if (check_start(c, T_BREAK_START, n_in, c->len[T_BREAKS]) < 0 ||
        check_start(c, T_LINE_START, c->len[T_BREAKS], c->len[T_LINE_LIT]) < 0 ||
        check_start(c, T_GUARD_START, c->n_lit, n_and) < 0 ||
        check_start(c, T_OTHER_START, n_and, c->len[T_OTHERS]) < 0 ||
        check_start(c, T_SUB_START, c->n_slot, n_sub) < 0 ||
        check_start(c, T_MEMBER_START, n_sub, c->len[T_MEMBERS]) < 0 ||
        check_start(c, T_PIECE_START, n_sub, c->len[T_PIECES] / PIECE) < 0 ||
        check_index(c, T_LINE_LIT, c->n_lit) < 0 || check_index(c, T_GUARD_SLOT, c->n_slot) < 0 ||
        check_index(c, T_OTHERS, c->n_lit) < 0 || check_index(c, T_SLOT_OUTPUT, c->n_out) < 0 ||
        check_index(c, T_MEMBERS, c->n_slot) < 0)
        return -1;
    /* Each input's intervals start at its lo (a clamped x finds one); fuzzify's list of
     * non-zero literals holds at most the most lines of an interval, summed over inputs. */
    const int *bs = I(c, T_BREAK_START), *ls = I(c, T_LINE_START);
    c->n_nonzero_max = 0;
    for (Py_ssize_t i = 0; i < n_in; i++) {
        if (bs[i] == bs[i + 1] || !(D(c, T_BREAKS)[bs[i]] <= D(c, T_LO)[i])) {
            PyErr_Format(PyExc_ValueError, "input %zd: no interval starts at its lo", i);
            return -1;
        }
        int most = 0;
        for (int g = bs[i]; g < bs[i + 1]; g++)
            if (ls[g + 1] - ls[g] > most) most = ls[g + 1] - ls[g];
        c->n_nonzero_max += most;
    }
    return 0;
}

static int Flc_init(Flc *c, PyObject *args, PyObject *kwds) {
    PyObject *names, *counters, *output_type, *fields, *safe, *tables;
    (void)kwds;
    if (c->safe != NULL) { /* once only, even after a failed init */
        PyErr_SetString(PyExc_RuntimeError, "Flc is already initialised");
        return -1;
    }
    if (!PyArg_ParseTuple(args, "O!O!O!O!OO!", &PyTuple_Type, &names, &PyTuple_Type, &counters,
                          &PyType_Type, &output_type, &PyTuple_Type, &fields, &safe,
                          &PyTuple_Type, &tables))
        return -1;
    if (PyTuple_GET_SIZE(counters) != C_COUNT || PyTuple_GET_SIZE(tables) != T_COUNT) {
        PyErr_Format(PyExc_ValueError, "need %d counter names and %d tables", C_COUNT, T_COUNT);
        return -1;
    }
    /* Held from here on (Flc_dealloc releases them, also after a failed init). */
    c->output_type = Py_NewRef(output_type);
    c->safe = Py_NewRef(safe);
    for (int k = 0; k < C_COUNT; k++) c->counter[k] = Py_NewRef(PyTuple_GET_ITEM(counters, k));
    for (int k = 0; k < T_COUNT; k++)
        if (take_table(c, k, PyTuple_GET_ITEM(tables, k)) < 0) return -1;
    c->names = Py_NewRef(names);
    if (check_tables(c) < 0 ||
        slots_offsets((PyTypeObject *)output_type, fields, c->field_at, c->n_out + 1) < 0)
        return -1;
    size_t nd = (size_t)(c->n_lit + c->n_slot);
    size_t ni = (size_t)(c->n_nonzero_max + c->n_out * c->n_slot + c->n_out);
    c->mu = PyMem_Malloc(nd * sizeof(double) + 1);
    c->nonzero = PyMem_Malloc(ni * sizeof(int) + 1);
    if (c->mu == NULL || c->nonzero == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    c->cut = c->mu + c->n_lit;
    c->active = c->nonzero + c->n_nonzero_max;
    c->n_active = c->active + c->n_out * c->n_slot;
    c->ready = 1;
    return 0;
}

static void Flc_dealloc(Flc *c) {
    for (int k = 0; k < T_COUNT; k++) PyMem_Free(c->t[k]);
    for (int k = 0; k < C_COUNT; k++) Py_XDECREF(c->counter[k]);
    Py_XDECREF(c->names);
    Py_XDECREF(c->output_type);
    Py_XDECREF(c->safe);
    PyMem_Free(c->mu);
    PyMem_Free(c->nonzero);
    Py_TYPE(c)->tp_free((PyObject *)c);
}

static PyMethodDef Flc_methods[] = {
    {"evaluate", (PyCFunction)(void (*)(void))Flc_evaluate, METH_FASTCALL,
     "evaluate(inputs, stats): the outputs for one input (CompiledFlc.evaluate)."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject FlcType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "tactile_hil.logic.flc._core.Flc",
    .tp_doc = "The single evaluation of a compiled FLC (see tactile_hil/logic/flc/compiled.py).",
    .tp_basicsize = sizeof(Flc),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Flc_init,
    .tp_dealloc = (destructor)Flc_dealloc,
    .tp_methods = Flc_methods,
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_core", "The compiled single evaluation of CompiledFlc.", -1,
    NULL, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__core(void) {
    if (PyType_Ready(&FlcType) < 0) return NULL;
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    Py_INCREF(&FlcType);
    if (PyModule_AddObject(m, "Flc", (PyObject *)&FlcType) < 0) {
        Py_DECREF(&FlcType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
