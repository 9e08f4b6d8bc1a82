/* Instantiate / initialize / step / get+set+free FMU state / terminate / free an FMU's
 * binary N times, for valgrind memcheck (tests/python/test_memory.py). Plain C on
 * purpose: the host is not Rust or Python, and leaks are the FMU's own.
 *
 * usage: lifecycle LIB.so GUID N STEPS
 */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi2Component;
typedef void *fmi2FMUstate;
typedef int fmi2Status;
typedef struct {
    void *logger, *allocateMemory, *freeMemory, *stepFinished, *componentEnvironment;
} fmi2CallbackFunctions;

#define LOAD(name, type) __typeof__(type) name = (__typeof__(type))dlsym(lib, #name); if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }

int main(int argc, char **argv) {
    if (argc != 5) { fprintf(stderr, "usage: %s LIB GUID N STEPS\n", argv[0]); return 2; }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    LOAD(fmi2Instantiate, fmi2Component (*)(const char *, int, const char *, const char *, const fmi2CallbackFunctions *, int, int));
    LOAD(fmi2FreeInstance, void (*)(fmi2Component));
    LOAD(fmi2SetupExperiment, fmi2Status (*)(fmi2Component, int, double, double, int, double));
    LOAD(fmi2EnterInitializationMode, fmi2Status (*)(fmi2Component));
    LOAD(fmi2ExitInitializationMode, fmi2Status (*)(fmi2Component));
    LOAD(fmi2DoStep, fmi2Status (*)(fmi2Component, double, double, int));
    LOAD(fmi2Terminate, fmi2Status (*)(fmi2Component));
    LOAD(fmi2Reset, fmi2Status (*)(fmi2Component));
    LOAD(fmi2GetFMUstate, fmi2Status (*)(fmi2Component, fmi2FMUstate *));
    LOAD(fmi2SetFMUstate, fmi2Status (*)(fmi2Component, fmi2FMUstate));
    LOAD(fmi2FreeFMUstate, fmi2Status (*)(fmi2Component, fmi2FMUstate *));
    LOAD(fmi2SerializedFMUstateSize, fmi2Status (*)(fmi2Component, fmi2FMUstate, size_t *));
    LOAD(fmi2SerializeFMUstate, fmi2Status (*)(fmi2Component, fmi2FMUstate, char *, size_t));
    LOAD(fmi2DeSerializeFMUstate, fmi2Status (*)(fmi2Component, const char *, size_t, fmi2FMUstate *));
    int n = atoi(argv[3]), steps = atoi(argv[4]);
    fmi2CallbackFunctions cb; memset(&cb, 0, sizeof cb);
    for (int k = 0; k < n; k++) {
        fmi2Component c = fmi2Instantiate("leak", 1, argv[2], "", &cb, 0, 0);
        if (!c) { fprintf(stderr, "instantiate failed\n"); return 1; }
        if (fmi2SetupExperiment(c, 0, 0, 0, 0, 0) || fmi2EnterInitializationMode(c) || fmi2ExitInitializationMode(c)) return 1;
        double t = 0;
        fmi2FMUstate s = NULL, s2 = NULL;
        for (int i = 0; i < steps; i++, t += 0.01) {
            if (fmi2DoStep(c, t, 0.01, 1)) { fprintf(stderr, "doStep failed\n"); return 1; }
            if (i == steps / 2) {
                size_t size = 0;
                if (fmi2GetFMUstate(c, &s) || fmi2SerializedFMUstateSize(c, s, &size)) return 1;
                char *buf = malloc(size);
                if (fmi2SerializeFMUstate(c, s, buf, size) || fmi2DeSerializeFMUstate(c, buf, size, &s2)) return 1;
                free(buf);
                if (fmi2DeSerializeFMUstate(c, "garbage", 7, &s2) != 3) return 1; /* refused, s2 kept */
            }
        }
        if (fmi2SetFMUstate(c, s2) || fmi2FreeFMUstate(c, &s) || fmi2FreeFMUstate(c, &s2)) return 1;
        if (k % 2) fmi2Reset(c); else fmi2Terminate(c);
        fmi2FreeInstance(c);
    }
    /* an instance freed in the middle of a run, with a live FMU state */
    fmi2Component c = fmi2Instantiate("leak", 1, argv[2], "", &cb, 0, 0);
    fmi2FMUstate s = NULL;
    fmi2EnterInitializationMode(c); fmi2ExitInitializationMode(c); fmi2DoStep(c, 0, 0.01, 1);
    fmi2GetFMUstate(c, &s); fmi2FreeFMUstate(c, &s);
    fmi2FreeInstance(c);
    /* No dlclose: the FMU's one-time statics (its variable table) stay reachable, as they
     * would in any host that keeps the library loaded; unloading would turn them into a
     * one-block "definite" report that is not a per-instance leak. */
    printf("ok %d cycles\n", n);
    return 0;
}
