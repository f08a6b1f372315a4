/* A minimal FMI 2.0 co-simulation importer in C: a host that is not Python, as Simulink's FMU
 * Import block or OpenModelica are. tests/system/test_fmu.py compiles it against FMPy's copy of the
 * standard's headers and runs it on an unzipped phact FMU.
 *
 *   fmi_host BINARY RESOURCE_URI GUID STOP STEP VR...
 *
 * loads BINARY, instantiates it, steps it from 0 to STOP by STEP and prints one line per
 * communication point: the time, then the reals of the value references VR. */

#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#include "fmi2FunctionTypes.h"

static void logger(fmi2ComponentEnvironment environment, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    va_list arguments;
    va_start(arguments, message);
    fprintf(stderr, "[%s %d %s] ", instance, (int)status, category);
    vfprintf(stderr, message, arguments);
    fprintf(stderr, "\n");
    va_end(arguments);
}

static void *symbol(void *library, const char *name) {
    void *found = dlsym(library, name);
    if (found == NULL) {
        fprintf(stderr, "fmi_host: no %s in the binary\n", name);
        exit(3);
    }
    return found;
}

int main(int argc, char **argv) {
    if (argc < 7) {
        fprintf(stderr, "usage: fmi_host BINARY RESOURCE_URI GUID STOP STEP VR...\n");
        return 2;
    }
    void *library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (library == NULL) {
        fprintf(stderr, "fmi_host: %s\n", dlerror());
        return 3;
    }
    fmi2InstantiateTYPE *instantiate = symbol(library, "fmi2Instantiate");
    fmi2SetupExperimentTYPE *setup = symbol(library, "fmi2SetupExperiment");
    fmi2EnterInitializationModeTYPE *enter = symbol(library, "fmi2EnterInitializationMode");
    fmi2ExitInitializationModeTYPE *leave = symbol(library, "fmi2ExitInitializationMode");
    fmi2DoStepTYPE *do_step = symbol(library, "fmi2DoStep");
    fmi2GetRealTYPE *get_real = symbol(library, "fmi2GetReal");
    fmi2TerminateTYPE *terminate = symbol(library, "fmi2Terminate");
    fmi2FreeInstanceTYPE *release = symbol(library, "fmi2FreeInstance");

    fmi2CallbackFunctions callbacks = {logger, calloc, free, NULL, NULL};
    fmi2Component fmu = instantiate("host", fmi2CoSimulation, argv[3], argv[2], &callbacks,
                                    fmi2False, fmi2False);
    if (fmu == NULL) {
        fprintf(stderr, "fmi_host: fmi2Instantiate failed\n");
        return 4;
    }
    double stop = atof(argv[4]), step = atof(argv[5]);
    int count = argc - 6;
    fmi2ValueReference *references = calloc(count, sizeof *references);
    double *values = calloc(count, sizeof *values);
    for (int i = 0; i < count; i++) references[i] = (fmi2ValueReference)atoi(argv[6 + i]);

    if (setup(fmu, fmi2False, 0.0, 0.0, fmi2True, stop) > fmi2Warning
        || enter(fmu) > fmi2Warning || leave(fmu) > fmi2Warning) {
        fprintf(stderr, "fmi_host: initialization failed\n");
        return 5;
    }
    long steps = (long)(stop / step + 0.5);
    for (long k = 0; k <= steps; k++) {
        double time = k * step;
        if (get_real(fmu, references, count, values) > fmi2Warning) return 6;
        printf("%.17g", time);
        for (int i = 0; i < count; i++) printf(" %.17g", values[i]);
        printf("\n");
        fflush(stdout);
        if (k < steps && do_step(fmu, time, step, fmi2True) > fmi2Warning) {
            fprintf(stderr, "fmi_host: fmi2DoStep failed at t = %g\n", time);
            return 7;
        }
    }
    fprintf(stderr, "fmi_host: stepped to %g\n", stop);
    terminate(fmu);
    release(fmu);
    fprintf(stderr, "fmi_host: freed\n");
    return 0;
}
