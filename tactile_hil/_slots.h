/* Building and reading instances of slotted dataclasses from C, at their slots' offsets.
 *
 * The compiled cores (tactile_hil/logic/_envelope.c, tactile_hil/logic/flc/_core.c, and
 * whichever comes next) return frozen dataclasses with slots=True and read them. Each slot is
 * an object member at a fixed offset of the instance; its member descriptor on the type says
 * where. The offsets are looked up by name once, when a core is built (slots_offsets), and
 * then an instance is built (slots_build) or read (slots_read) without a trip through the
 * generic attribute machinery: after an idle wait each such trip costs ~0.15 us of cold code.
 * slots_build sets what the dataclass __init__ would set, without running that Python (no
 * __post_init__, no defaults: every field is given).
 *
 * Three functions, static inline so that a core uses what it needs without an unused-function
 * warning. Include with #include "_slots.h" (setup.py puts tactile_hil/ on the include path).
 */
#ifndef TACTILE_HIL_SLOTS_H
#define TACTILE_HIL_SLOTS_H

#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>

#define SLOTS_AT(obj, at) (*(PyObject **)((char *)(obj) + (at)))

/* The offsets at[0..n-1] of `type`'s slots named by the n str of tuple `names`: each a
 * writable object member, anything else (a property, a class attribute, a read-only or a
 * non-object member) refused with a TypeError. */
static inline int slots_offsets(PyTypeObject *type, PyObject *names, Py_ssize_t *at,
                                Py_ssize_t n) {
    if (!PyTuple_Check(names) || PyTuple_GET_SIZE(names) != n) {
        PyErr_Format(PyExc_ValueError, "need %zd field names, got %zd", n,
                     PyTuple_Check(names) ? PyTuple_GET_SIZE(names) : (Py_ssize_t)-1);
        return -1;
    }
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *name = PyTuple_GET_ITEM(names, k);
        PyObject *d = PyObject_GetAttr((PyObject *)type, name);
        if (d == NULL) return -1;
        int ok = Py_IS_TYPE(d, &PyMemberDescr_Type) &&
                 ((PyMemberDescrObject *)d)->d_member->type == T_OBJECT_EX &&
                 !(((PyMemberDescrObject *)d)->d_member->flags & READONLY);
        if (ok) at[k] = ((PyMemberDescrObject *)d)->d_member->offset;
        Py_DECREF(d);
        if (!ok) {
            PyErr_Format(PyExc_TypeError, "%s.%U is not a slot (need slots=True)", type->tp_name,
                         name);
            return -1;
        }
    }
    return 0;
}

/* A new `type` holding values[0..n-1] in its slots at[0..n-1] (offsets from slots_offsets of
 * this type). The values are new references and are taken, also on failure; a NULL among them
 * (a failed PyFloat_FromDouble, say) makes the result NULL with that error kept. */
static inline PyObject *slots_build(PyTypeObject *type, const Py_ssize_t *at, PyObject **values,
                                    Py_ssize_t n) {
    PyObject *out = NULL;
    Py_ssize_t k = 0;
    while (k < n && values[k] != NULL) k++;
    if (k == n) out = type->tp_alloc(type, 0);
    for (k = 0; k < n; k++) {
        if (out != NULL) SLOTS_AT(out, at[k]) = values[k]; /* tp_alloc zeroed the slots */
        else Py_XDECREF(values[k]);
    }
    return out;
}

/* A new reference to the value in `obj`'s slot at offset `at` (from slots_offsets of obj's
 * exact type), or NULL with an AttributeError naming `name` when the slot is unset. */
static inline PyObject *slots_read(PyObject *obj, Py_ssize_t at, PyObject *name) {
    PyObject *v = SLOTS_AT(obj, at);
    if (v == NULL) {
        PyErr_SetObject(PyExc_AttributeError, name);
        return NULL;
    }
    Py_INCREF(v);
    return v;
}

#endif
