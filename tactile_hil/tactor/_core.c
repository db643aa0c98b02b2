/* The compiled core of TactorBank: the per-tick numerics of every motor, many ticks a call.
 *
 * One control tick, for each motor, in the order of tactile_hil/tactor/bank.py:
 *   sense (encoder.py's Encoder.read, or the plant's speed: an ideal sensor),
 *   the law (control.py's law_steps and _switch_hold, controllers 0-3),
 *   the plant period (plant.py's TactorPlant.run_clamped),
 *   the encoder's edge capture (Encoder.record).
 *
 * Nothing here is a constant of the model: the plant's matrices, its friction and gravity
 * terms, the encoder's pitch and the law's constants are computed in Python (plant.py,
 * encoder.py, control.py) and handed over; this file only does the arithmetic of a period.
 * It mirrors the Python operation for operation (same order, clamps written
 * `a > b ? a : b` as numpy's maximum), and is built with -ffp-contract=off so that no
 * multiply-add is fused: the laws then agree with control.py bit for bit (the controller
 * vectors replay identically), and the plant agrees with numpy up to the summation order
 * of its matrix products (~1e-13 rad/s; tests/test_tactor_core.py).
 *
 * The state lives in float64 numpy arrays that the Python side allocates and reads
 * (tactile_hil/tactor/core.py); this object writes into them through the buffer protocol.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

/* The LawState fields, in their order there. */
enum { L_INTEG, L_HOLD, L_REF, L_DRIVE, L_OMEGA_HAT, L_FIELDS };
/* The state arrays, in the order Core() takes them. */
enum { S_THETA, S_OMEGA, S_THETA_GRID, S_OMEGA_GRID, S_MEASURED, S_AGE, S_LAW,
       S_LAST_EDGE, S_PERIOD, S_EDGES, S_COUNT };

typedef struct {
    int controller;
    double kp, ki;
    double inv_g, v_c, tau, v_max, dt, decay, age_margin;
    /* switch-hold's derived values, as _switch_hold computes them */
    double g, inv_tau, rest, db_gain, tau_kp, kiv_dt;
} Law;

typedef struct {
    PyObject_HEAD
    Py_ssize_t n, rows;
    double *lin, *gravity, *trap; /* (3 rows, 3), (2 rows, rows), (rows, rows) */
    Py_ssize_t *gravity_end, *trap_end; /* per row: 1 + its last nonzero column */
    double period_s, step_s, v_f, a_v, g_m, f_c, band, two_pi;
    long marks; /* 0: an ideal speed sensor */
    double pitch, per_rad, timeout_us;
    Law law;
    Py_buffer buf[S_COUNT];
    double *s[S_COUNT];
    double *scratch; /* per motor: lin (3 rows), sin θ (rows); per motor: θ0 (n) */
} Core;

/* ------------------------------------------------------------------ the law (control.py) */

static void law_derive(Law *k) {
    k->g = 1.0 / k->inv_g;
    k->inv_tau = 1.0 / k->tau;
    k->rest = 1.0 - k->decay;
    k->db_gain = k->inv_g / (1.0 - k->decay);
    k->tau_kp = k->tau * k->kp;
    k->kiv_dt = k->tau * k->ki * k->inv_g * k->dt;
}

/* law_steps for controllers 0-2, one motor; st is its LawState, updated in place. */
static void law_published(const Law *k, double target, double measured, double *st) {
    double integ = st[L_INTEG], v;
    int on = target > 0.0;
    if (!on) target = 0.0;
    if (k->controller == 0) {
        v = target * k->inv_g + k->v_c;
    } else {
        double err = target - measured;
        integ = on ? integ + err * k->dt : 0.0;
        double p_term = k->controller == 1 ? k->kp * err : -k->kp * measured;
        double u = p_term + k->ki * integ;
        v = (measured + k->tau * u) * k->inv_g + k->v_c;
    }
    if (on) {
        v = v > 0.0 ? v : 0.0;
        v = v < k->v_max ? v : k->v_max;
    } else {
        v = 0.0;
    }
    st[L_INTEG] = integ;
    st[L_REF] = target;
    st[L_DRIVE] = v;
}

/* _switch_hold, one motor. */
static void law_switch_hold(const Law *k, double target, double measured, double age_s,
                            double *st) {
    double integ = st[L_INTEG], hold = st[L_HOLD], ref = st[L_REF];
    double omega_hat = st[L_OMEGA_HAT], feedback, v;
    double omega_inf = (st[L_DRIVE] - k->v_c) * k->g;
    if (measured > 0.0) {
        omega_hat = measured + age_s * k->inv_tau * (omega_inf - measured);
        feedback = measured;
    } else {
        omega_hat = k->decay * omega_hat + k->rest * omega_inf;
        omega_hat = omega_hat > 0.0 ? omega_hat : 0.0;
        feedback = omega_hat;
    }
    if (!(target > 0.0)) {
        st[L_HOLD] = 0.0;
        st[L_REF] = 0.0;
        st[L_DRIVE] = 0.0;
        st[L_OMEGA_HAT] = omega_hat;
        return;
    }
    double err = target - feedback;
    double scale = k->kp * age_s;
    scale = k->age_margin / (scale > 1e-9 ? scale : 1e-9);
    scale = scale < 1.0 ? scale : 1.0;
    double base = k->v_c + integ;
    if (hold > 0.0 && target == ref) {
        double k_v = k->tau_kp * scale - 1.0;
        k_v = (k_v > 0.0 ? k_v : 0.0) * k->inv_g;
        v = target * k->inv_g + base + k_v * err;
        if (0.0 < v && v < k->v_max) { /* conditional integration */
            double step = k->kiv_dt * (scale * sqrt(scale)) * err;
            v = v + step;
            integ = integ + step;
        }
        hold = 1.0;
    } else {
        v = (target - k->decay * omega_hat) * k->db_gain;
        v += base;
        hold = 0.0 <= v && v <= k->v_max ? 1.0 : 0.0;
    }
    v = v > 0.0 ? v : 0.0;
    v = v < k->v_max ? v : k->v_max;
    st[L_INTEG] = integ;
    st[L_HOLD] = hold;
    st[L_REF] = target;
    st[L_DRIVE] = v;
    st[L_OMEGA_HAT] = omega_hat;
}

static void law_step(const Law *k, double target, double measured, double age_s, double *st) {
    if (k->controller == 3)
        law_switch_hold(k, target, measured, age_s, st);
    else
        law_published(k, target, measured, st);
}

/* ----------------------------------------------------------------- the sensor (encoder.py) */

static void sense(Core *c, double now_s) {
    double *measured = c->s[S_MEASURED], *age = c->s[S_AGE];
    if (c->marks == 0) {
        memcpy(measured, c->s[S_OMEGA], (size_t)c->n * sizeof(double));
        memset(age, 0, (size_t)c->n * sizeof(double));
        return;
    }
    double now_us = floor(now_s * 1e6);
    for (Py_ssize_t i = 0; i < c->n; i++) {
        double last = c->s[S_LAST_EDGE][i], period = c->s[S_PERIOD][i];
        double silence = now_us - last;
        double interval = silence > period ? silence : period;
        double speed = 0.0;
        if (silence <= c->timeout_us)
            speed = c->pitch / ((interval > 1.0 ? interval : 1.0) * 1e-6);
        measured[i] = speed;
        if (speed > 0.0) {
            double age_us = period >= silence ? silence + 0.5 * period : 0.5 * silence;
            age[i] = age_us * 1e-6;
        } else {
            age[i] = 0.0;
        }
    }
}

/* bisect.bisect_left on column i of the (rows, n) grid, the same probes in the same order. */
static Py_ssize_t bisect_left(const double *grid, Py_ssize_t rows, Py_ssize_t n, Py_ssize_t i,
                              double x) {
    Py_ssize_t lo = 0, hi = rows;
    while (lo < hi) {
        Py_ssize_t mid = (lo + hi) / 2;
        if (grid[mid * n + i] < x)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* Encoder.record: the edges of the period just run, per motor. */
static void record(Core *c, double start_s) {
    Py_ssize_t n = c->n, rows = c->rows;
    const double *grid = c->s[S_THETA_GRID];
    double start_us = start_s * 1e6, step_us = c->step_s * 1e6;
    for (Py_ssize_t i = 0; i < n; i++) {
        double k_last = floor(grid[(rows - 1) * n + i] * c->per_rad);
        double new = k_last - floor(grid[i] * c->per_rad);
        if (new == 0.0) continue;
        c->s[S_EDGES][i] += new;
        if (new < 0.0) continue;
        double stamps[2];
        int marks = new >= 2.0 ? 2 : 1;
        for (int m = 0; m < marks; m++) {
            double mark = (k_last - m) * c->pitch;
            Py_ssize_t j = bisect_left(grid, rows, n, i, mark);
            j = j >= rows || j < 1 ? 1 : j;
            double lo = grid[(j - 1) * n + i];
            double frac = (mark - lo) / (grid[j * n + i] - lo + 1e-300);
            stamps[m] = floor(start_us + ((double)(j - 1) + frac) * step_us);
        }
        double previous = marks == 2 ? stamps[1] : c->s[S_LAST_EDGE][i];
        c->s[S_PERIOD][i] = stamps[0] - previous;
        c->s[S_LAST_EDGE][i] = stamps[0];
    }
}

/* --------------------------------------------------------------------- the plant (plant.py) */

/* numpy's remainder(x, 2π): fmod, moved into [0, 2π) for a negative x, +0 for a zero. */
static double wrap(double x, double two_pi) {
    double mod = fmod(x, two_pi);
    if (mod != 0.0) {
        if (mod < 0.0) mod += two_pi;
    } else {
        mod = 0.0;
    }
    return mod;
}

static double sign(double x) { return x > 0.0 ? 1.0 : x < 0.0 ? -1.0 : 0.0; }

/* One motor's period by the folded matrices; returns whether it crossed zero (Karnopp). */
static int motor_period(Core *c, Py_ssize_t i, double theta0, double omega0, double u,
                        double direction, double *lin, double *sin_theta) {
    Py_ssize_t n = c->n, rows = c->rows;
    double *theta = c->s[S_THETA_GRID], *omega = c->s[S_OMEGA_GRID];
    for (Py_ssize_t r = 0; r < 3 * rows; r++) {
        const double *row = c->lin + 3 * r;
        lin[r] = row[0] * theta0 + row[1] * omega0 + row[2] * u;
    }
    for (Py_ssize_t r = 0; r < rows; r++) sin_theta[r] = sin(lin[r]);
    int below = 0;
    for (Py_ssize_t r = 0; r < 2 * rows; r++) {
        const double *row = c->gravity + rows * r;
        double acc = 0.0;
        for (Py_ssize_t m = 0; m < c->gravity_end[r]; m++) acc += row[m] * sin_theta[m];
        double value = lin[rows + r] - acc;
        if (r < rows) {
            theta[r * n + i] = value;
            continue;
        }
        Py_ssize_t k = r - rows;
        /* Karnopp: a motor that reaches zero sticks there for the rest of the period. */
        if (k >= 1 && (below || value * direction < 0.0)) {
            below = 1;
            value = 0.0;
        }
        omega[k * n + i] = value;
    }
    return below;
}

/* TactorPlant.run_clamped for all motors; volts within [0, v_max] (a law's output). */
static void plant_period(Core *c) {
    Py_ssize_t n = c->n, rows = c->rows;
    double *theta_grid = c->s[S_THETA_GRID], *omega_grid = c->s[S_OMEGA_GRID];
    double *lin = c->scratch, *sin_theta = lin + 3 * rows, *theta0s = sin_theta + rows;
    int any_below = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        double volts = c->s[S_LAW][i * L_FIELDS + L_DRIVE];
        double theta0 = wrap(c->s[S_THETA][i], c->two_pi), omega0 = c->s[S_OMEGA][i];
        double direction = 1.0;
        theta0s[i] = theta0;
        if (omega0 < c->band) {
            direction = sign(omega0);
            if (fabs(omega0) < c->band) {
                double applied = c->a_v * volts - c->g_m * sin(theta0);
                if (fabs(applied) <= c->f_c) { /* stuck: it stays put, exactly */
                    for (Py_ssize_t r = 0; r < rows; r++) {
                        theta_grid[r * n + i] = theta0;
                        omega_grid[r * n + i] = 0.0;
                    }
                    continue;
                }
                direction = sign(applied);
            }
        }
        double u = volts - direction * c->v_f;
        any_below |= motor_period(c, i, theta0, omega0, u, direction, lin, sin_theta);
    }
    if (any_below) { /* as plant.py: θ of every motor again, the trapezoid integral of ω */
        for (Py_ssize_t r = 0; r < rows; r++) {
            const double *row = c->trap + rows * r;
            for (Py_ssize_t i = 0; i < n; i++) {
                double acc = 0.0;
                for (Py_ssize_t m = 0; m < c->trap_end[r]; m++)
                    acc += row[m] * omega_grid[m * n + i];
                theta_grid[r * n + i] = theta0s[i] + acc;
            }
        }
    }
    memcpy(c->s[S_THETA], theta_grid + (rows - 1) * n, (size_t)n * sizeof(double));
    memcpy(c->s[S_OMEGA], omega_grid + (rows - 1) * n, (size_t)n * sizeof(double));
}

/* ------------------------------------------------------------------------------ the type */

static int read_targets(PyObject *seq, Py_ssize_t n, double *out) {
    PyObject *fast = PySequence_Fast(seq, "targets must be a sequence of floats");
    if (fast == NULL) return -1;
    if (PySequence_Fast_GET_SIZE(fast) != n) {
        PyErr_Format(PyExc_ValueError, "need %zd targets", n);
        Py_DECREF(fast);
        return -1;
    }
    PyObject **items = PySequence_Fast_ITEMS(fast);
    for (Py_ssize_t i = 0; i < n; i++) {
        out[i] = PyFloat_AsDouble(items[i]);
        if (out[i] == -1.0 && PyErr_Occurred()) {
            Py_DECREF(fast);
            return -1;
        }
    }
    Py_DECREF(fast);
    return 0;
}

static PyObject *Core_run(Core *c, PyObject *args) {
    PyObject *targets_seq;
    long long first_tick, count;
    if (!PyArg_ParseTuple(args, "OLL", &targets_seq, &first_tick, &count)) return NULL;
    if (c->scratch == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Core was not initialised");
        return NULL;
    }
    double stack[64];
    double *targets = c->n <= 64 ? stack : PyMem_Malloc((size_t)c->n * sizeof(double));
    if (targets == NULL) return PyErr_NoMemory();
    if (read_targets(targets_seq, c->n, targets) < 0) {
        if (targets != stack) PyMem_Free(targets);
        return NULL;
    }
    for (long long tick = first_tick; tick < first_tick + count; tick++) {
        double now_s = (double)tick * c->period_s;
        sense(c, now_s);
        for (Py_ssize_t i = 0; i < c->n; i++)
            law_step(&c->law, targets[i], c->s[S_MEASURED][i], c->s[S_AGE][i],
                     c->s[S_LAW] + i * L_FIELDS);
        plant_period(c);
        if (c->marks > 0) record(c, now_s);
    }
    if (targets != stack) PyMem_Free(targets);
    Py_RETURN_NONE;
}

static int parse_law(PyObject *args, Law *k) {
    return PyArg_ParseTuple(args, "idd(dddddd)d", &k->controller, &k->kp, &k->ki, &k->inv_g,
                            &k->v_c, &k->tau, &k->v_max, &k->dt, &k->decay, &k->age_margin);
}

static PyObject *Core_set_law(Core *c, PyObject *args) {
    Law k;
    if (!parse_law(args, &k)) return NULL;
    law_derive(&k);
    c->law = k;
    Py_RETURN_NONE;
}

static int take_matrix(PyObject *obj, Py_ssize_t rows, Py_ssize_t cols, double **out,
                       Py_ssize_t **end) {
    Py_buffer view;
    if (PyObject_GetBuffer(obj, &view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return -1;
    int ok = view.itemsize == 8 && view.format != NULL && strcmp(view.format, "d") == 0 &&
             view.len == (Py_ssize_t)(rows * cols * 8);
    if (!ok) {
        PyBuffer_Release(&view);
        PyErr_Format(PyExc_ValueError, "need a C-contiguous float64 (%zd, %zd) matrix", rows,
                     cols);
        return -1;
    }
    *out = PyMem_Malloc((size_t)view.len);
    if (*out == NULL) {
        PyBuffer_Release(&view);
        PyErr_NoMemory();
        return -1;
    }
    memcpy(*out, view.buf, (size_t)view.len);
    PyBuffer_Release(&view);
    if (end == NULL) return 0;
    *end = PyMem_Malloc((size_t)rows * sizeof(Py_ssize_t));
    if (*end == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    for (Py_ssize_t r = 0; r < rows; r++) {
        (*end)[r] = 0;
        for (Py_ssize_t m = 0; m < cols; m++)
            if ((*out)[r * cols + m] != 0.0) (*end)[r] = m + 1;
    }
    return 0;
}

static int take_state(Core *c, PyObject *arrays) {
    const Py_ssize_t n = c->n, grid = c->rows * c->n;
    const Py_ssize_t sizes[S_COUNT] = {n, n, grid, grid, n, n, n * L_FIELDS, n, n, n};
    if (!PyTuple_Check(arrays) || PyTuple_GET_SIZE(arrays) != S_COUNT) {
        PyErr_Format(PyExc_ValueError, "need a tuple of %d state arrays", S_COUNT);
        return -1;
    }
    for (int k = 0; k < S_COUNT; k++) {
        Py_buffer *view = &c->buf[k];
        int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | PyBUF_WRITABLE;
        if (PyObject_GetBuffer(PyTuple_GET_ITEM(arrays, k), view, flags) < 0) return -1;
        c->s[k] = view->buf;
        if (view->itemsize != 8 || view->format == NULL || strcmp(view->format, "d") != 0 ||
            view->len != sizes[k] * 8) {
            PyErr_Format(PyExc_ValueError, "state array %d: need %zd writable float64", k,
                         sizes[k]);
            return -1;
        }
    }
    return 0;
}

static int Core_init(Core *c, PyObject *args, PyObject *kwds) {
    PyObject *lin, *gravity, *trap, *state;
    (void)kwds;
    if (c->lin != NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Core is already initialised");
        return -1;
    }
    if (!PyArg_ParseTuple(args, "nnOOO(dddddddd)(lddd)O", &c->n, &c->rows, &lin, &gravity,
                          &trap, &c->period_s, &c->step_s, &c->v_f, &c->a_v, &c->g_m, &c->f_c,
                          &c->band, &c->two_pi, &c->marks, &c->pitch, &c->per_rad,
                          &c->timeout_us, &state))
        return -1;
    if (c->n < 1 || c->rows < 2 || c->marks < 0) {
        PyErr_SetString(PyExc_ValueError, "need n >= 1, rows >= 2 and marks >= 0");
        return -1;
    }
    if (take_matrix(lin, 3 * c->rows, 3, &c->lin, NULL) < 0 ||
        take_matrix(gravity, 2 * c->rows, c->rows, &c->gravity, &c->gravity_end) < 0 ||
        take_matrix(trap, c->rows, c->rows, &c->trap, &c->trap_end) < 0 ||
        take_state(c, state) < 0)
        return -1;
    c->scratch = PyMem_Malloc((size_t)(4 * c->rows + c->n) * sizeof(double));
    if (c->scratch == NULL) {
        PyErr_NoMemory();
        return -1;
    }
    c->law.controller = 0; /* set_law before the first run: open loop until then */
    c->law.inv_g = c->law.tau = 1.0;
    law_derive(&c->law);
    return 0;
}

static void Core_dealloc(Core *c) {
    for (int k = 0; k < S_COUNT; k++)
        if (c->buf[k].obj != NULL) PyBuffer_Release(&c->buf[k]);
    PyMem_Free(c->lin);
    PyMem_Free(c->gravity);
    PyMem_Free(c->trap);
    PyMem_Free(c->gravity_end);
    PyMem_Free(c->trap_end);
    PyMem_Free(c->scratch);
    Py_TYPE(c)->tp_free((PyObject *)c);
}

static PyMethodDef Core_methods[] = {
    {"run", (PyCFunction)Core_run, METH_VARARGS,
     "run(targets, first_tick, count): count control ticks from first_tick."},
    {"set_law", (PyCFunction)Core_set_law, METH_VARARGS,
     "set_law(controller, kp, ki, constants, age_margin): the law of the next ticks."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject CoreType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "tactile_hil.tactor._core.Core",
    .tp_doc = "The per-tick numerics of a bank of motors (see tactile_hil/tactor/core.py).",
    .tp_basicsize = sizeof(Core),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Core_init,
    .tp_dealloc = (destructor)Core_dealloc,
    .tp_methods = Core_methods,
};

/* law_step(controller, kp, ki, constants, age_margin, target, measured, age, state) */
static PyObject *py_law_step(PyObject *self, PyObject *args) {
    Law k;
    double target, measured, age, st[L_FIELDS];
    (void)self;
    if (!PyArg_ParseTuple(args, "idd(dddddd)dddd(ddddd)", &k.controller, &k.kp, &k.ki, &k.inv_g,
                          &k.v_c, &k.tau, &k.v_max, &k.dt, &k.decay, &k.age_margin, &target,
                          &measured, &age, &st[0], &st[1], &st[2], &st[3], &st[4]))
        return NULL;
    law_derive(&k);
    law_step(&k, target, measured, age, st);
    return Py_BuildValue("(ddddd)", st[0], st[1], st[2], st[3], st[4]);
}

static PyMethodDef module_methods[] = {
    {"law_step", py_law_step, METH_VARARGS,
     "One control update of one motor, as tactile_hil.tactor.control.law_step."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_core", "The compiled core of tactile_hil.tactor.bank.", -1,
    module_methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__core(void) {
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
