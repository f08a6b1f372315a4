/* Stand-ins for the symbols of Python's C API and numba's runtime that the compiled kernels
 * name on their error paths only (a kernel that raises: phact's compute with
 * error_model="numpy" and allocate nothing, so none should). numba's cfunc wrapper reports
 * an error by taking the GIL, setting a Python exception and writing it as unraisable: here
 * each of these raises phact_kernel_failed, which the FMI layer turns into an error status.
 * The FMU therefore needs no Python. Each returns what its caller reads as a failure
 * (NULL, -1). Linked with -z defs, a symbol missing here fails the build, not the import. */
#include <stddef.h>

#include "phact_kernels.h"

#define HIDDEN __attribute__((visibility("hidden")))

_Thread_local int phact_kernel_failed = 0;

/* Python's exception types: only their addresses are taken. */
HIDDEN void *PyExc_RuntimeError[1];
HIDDEN void *PyExc_StopIteration[1];
HIDDEN void *PyExc_SystemError[1];
HIDDEN void *PyExc_ZeroDivisionError[1];
HIDDEN void *PyExc_ValueError[1];
HIDDEN void *PyExc_IndexError[1];
HIDDEN void *PyExc_OverflowError[1];
HIDDEN void *PyExc_TypeError[1];
HIDDEN void *PyExc_NotImplementedError[1];

HIDDEN void PyErr_SetString(void *type, const char *message) {
    (void)type; (void)message;
    phact_kernel_failed = 1;
}
HIDDEN void PyErr_SetNone(void *type) { (void)type; phact_kernel_failed = 1; }
HIDDEN void PyErr_WriteUnraisable(void *object) { (void)object; phact_kernel_failed = 1; }
HIDDEN void PyErr_Clear(void) {}
HIDDEN void Py_DecRef(void *object) { (void)object; }
HIDDEN void *PyBytes_FromStringAndSize(const char *data, ptrdiff_t size) {
    (void)data; (void)size;
    phact_kernel_failed = 1;
    return NULL;
}
HIDDEN void *PyUnicode_FromString(const char *text) {
    (void)text;
    phact_kernel_failed = 1;
    return NULL;
}

/* numba's helpers for raising and for the GIL. */
HIDDEN int numba_gil_ensure(void *state) { (void)state; return 0; }
HIDDEN void numba_gil_release(void *state) { (void)state; }
HIDDEN int numba_do_raise(void *packed) { (void)packed; phact_kernel_failed = 1; return 0; }
HIDDEN void *numba_unpickle(const char *data, int size, const char *hashed) {
    (void)data; (void)size; (void)hashed;
    phact_kernel_failed = 1;
    return NULL;
}
HIDDEN void *numba_runtime_build_excinfo_struct(void *first, void *second) {
    (void)first; (void)second;
    phact_kernel_failed = 1;
    return NULL;
}

/* numba's reference-counted memory: the kernels view the FMU's own buffers (no meminfo), so
 * a destructor or a free is never due. */
HIDDEN void NRT_MemInfo_call_dtor(void *meminfo) { (void)meminfo; phact_kernel_failed = 1; }
HIDDEN void NRT_Free(void *pointer) { (void)pointer; phact_kernel_failed = 1; }
