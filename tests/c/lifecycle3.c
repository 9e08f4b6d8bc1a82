/* The FMI 3.0 twin of lifecycle.c: instantiate / initialize / step / get+set+free FMU state /
 * serialize / terminate or reset / free an FMU's binary through its fmi3* functions N times,
 * for valgrind memcheck (tests/python/test_memory.py). Also calls functions that do not apply
 * (model exchange, event mode, clocks) and checks they are refused without leaking.
 *
 * usage: lifecycle3 LIB.so TOKEN N STEPS
 */
#include <dlfcn.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef void *fmi3Instance;
typedef void *fmi3FMUState;
typedef int fmi3Status;
typedef void (*fmi3LogMessageCallback)(void *, fmi3Status, const char *, const char *);

#define LOAD(name, type) __typeof__(type) name = (__typeof__(type))dlsym(lib, #name); if (!name) { fprintf(stderr, "missing %s\n", #name); return 2; }
#define CHECK(call) do { if ((call) != 0) { fprintf(stderr, "%s failed\n", #call); return 1; } } while (0)

int main(int argc, char **argv) {
    if (argc != 5) { fprintf(stderr, "usage: %s LIB TOKEN N STEPS\n", argv[0]); return 2; }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "%s\n", dlerror()); return 2; }
    LOAD(fmi3InstantiateCoSimulation, fmi3Instance (*)(const char *, const char *, const char *, bool, bool, bool, bool,
         const uint32_t *, size_t, void *, fmi3LogMessageCallback, void *));
    LOAD(fmi3InstantiateModelExchange, fmi3Instance (*)(const char *, const char *, const char *, bool, bool, void *,
         fmi3LogMessageCallback));
    LOAD(fmi3FreeInstance, void (*)(fmi3Instance));
    LOAD(fmi3EnterInitializationMode, fmi3Status (*)(fmi3Instance, bool, double, double, bool, double));
    LOAD(fmi3ExitInitializationMode, fmi3Status (*)(fmi3Instance));
    LOAD(fmi3DoStep, fmi3Status (*)(fmi3Instance, double, double, bool, bool *, bool *, bool *, double *));
    LOAD(fmi3Terminate, fmi3Status (*)(fmi3Instance));
    LOAD(fmi3Reset, fmi3Status (*)(fmi3Instance));
    LOAD(fmi3EnterEventMode, fmi3Status (*)(fmi3Instance));
    LOAD(fmi3GetClock, fmi3Status (*)(fmi3Instance, const uint32_t *, size_t, bool *));
    LOAD(fmi3GetFloat64, fmi3Status (*)(fmi3Instance, const uint32_t *, size_t, double *, size_t));
    LOAD(fmi3GetFMUState, fmi3Status (*)(fmi3Instance, fmi3FMUState *));
    LOAD(fmi3SetFMUState, fmi3Status (*)(fmi3Instance, fmi3FMUState));
    LOAD(fmi3FreeFMUState, fmi3Status (*)(fmi3Instance, fmi3FMUState *));
    LOAD(fmi3SerializedFMUStateSize, fmi3Status (*)(fmi3Instance, fmi3FMUState, size_t *));
    LOAD(fmi3SerializeFMUState, fmi3Status (*)(fmi3Instance, fmi3FMUState, uint8_t *, size_t));
    LOAD(fmi3DeserializeFMUState, fmi3Status (*)(fmi3Instance, const uint8_t *, size_t, fmi3FMUState *));
    int n = atoi(argv[3]), steps = atoi(argv[4]);
    bool event, terminate, early;
    double last;
    uint32_t vr0 = 0;
    for (int k = 0; k < n; k++) {
        fmi3Instance c = fmi3InstantiateCoSimulation("leak", argv[2], NULL, false, false, false, false, NULL, 0, NULL, NULL, NULL);
        if (!c) { fprintf(stderr, "instantiate failed\n"); return 1; }
        CHECK(fmi3EnterInitializationMode(c, false, 0, 0, false, 0));
        CHECK(fmi3ExitInitializationMode(c));
        double t = 0;
        fmi3FMUState s = NULL, s2 = NULL;
        for (int i = 0; i < steps; i++, t += 0.01) {
            CHECK(fmi3DoStep(c, t, 0.01, true, &event, &terminate, &early, &last));
            if (event || terminate || early) { fprintf(stderr, "unexpected doStep flags\n"); return 1; }
            if (i == steps / 2) {
                size_t size = 0;
                CHECK(fmi3GetFMUState(c, &s));
                CHECK(fmi3SerializedFMUStateSize(c, s, &size));
                uint8_t *buf = malloc(size);
                CHECK(fmi3SerializeFMUState(c, s, buf, size));
                CHECK(fmi3DeserializeFMUState(c, buf, size, &s2));
                free(buf);
                if (fmi3DeserializeFMUState(c, (const uint8_t *)"garbage", 7, &s2) != 3) return 1; /* refused, s2 kept */
                double y[2];
                if (fmi3GetFloat64(c, &vr0, 1, y, 2) != 3) return 1; /* arrays refused */
                bool clock;
                if (fmi3EnterEventMode(c) != 3 || fmi3GetClock(c, &vr0, 1, &clock) != 3) return 1; /* not provided */
            }
        }
        CHECK(fmi3SetFMUState(c, s2));
        CHECK(fmi3FreeFMUState(c, &s));
        CHECK(fmi3FreeFMUState(c, &s2));
        if (k % 2) CHECK(fmi3Reset(c)); else CHECK(fmi3Terminate(c));
        fmi3FreeInstance(c);
    }
    /* refused instantiations, an instance freed in the middle of a run with a live FMU state */
    if (fmi3InstantiateModelExchange("leak", argv[2], NULL, false, false, NULL, NULL)) return 1;
    if (fmi3InstantiateCoSimulation("leak", argv[2], NULL, false, false, true, false, NULL, 0, NULL, NULL, NULL)) return 1;
    fmi3Instance c = fmi3InstantiateCoSimulation("leak", argv[2], NULL, false, false, false, false, NULL, 0, NULL, NULL, NULL);
    fmi3FMUState s = NULL;
    fmi3EnterInitializationMode(c, false, 0, 0, false, 0); fmi3ExitInitializationMode(c);
    fmi3DoStep(c, 0, 0.01, true, &event, &terminate, &early, &last);
    fmi3GetFMUState(c, &s); fmi3FreeFMUState(c, &s);
    fmi3FreeInstance(c);
    /* No dlclose: see lifecycle.c. */
    printf("ok %d cycles\n", n);
    return 0;
}
