/* The cost of one fmi2DoStep of 1 ms (Co-Simulation, one RK4 step at the default max_step)
 * and of one fmi2GetDerivatives (Model Exchange, after fmi2SetContinuousStates, which is
 * timed alone too) of an unzipped FMU of `flexarm fmu`, in CPU time of the calling thread
 * (robust to other work on shared cores), 5 rounds of 20 000 calls:
 *   gcc -O2 -o fmi2_cost fmu/bench/fmi2_cost.c -ldl
 *   ./fmi2_cost DIR GUID   (DIR: the unzipped FMU, GUID: its modelDescription.xml guid) */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
typedef void *C;
typedef struct { void (*logger)(void *, const char *, int, const char *, const char *, ...); void *a, *f, *s, *e; } CB;
static void logger(void *e, const char *n, int s, const char *c, const char *m, ...) { va_list v; va_start(v, m); vprintf(m, v); printf("\n"); va_end(v); }
static double now(void) { struct timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
int main(int argc, char **argv) {
  char path[4096], uri[4096];
  snprintf(path, sizeof path, "%s/binaries/linux64/flexarm_arm.so", argv[1]);
  snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
  void *lib = dlopen(path, RTLD_NOW);
  C (*inst)(const char *, int, const char *, const char *, const CB *, int, int) = dlsym(lib, "fmi2Instantiate");
  int (*setup)(C, int, double, double, int, double) = dlsym(lib, "fmi2SetupExperiment");
  int (*enter)(C) = dlsym(lib, "fmi2EnterInitializationMode");
  int (*exit_)(C) = dlsym(lib, "fmi2ExitInitializationMode");
  int (*setr)(C, const unsigned *, size_t, const double *) = dlsym(lib, "fmi2SetReal");
  int (*dostep)(C, double, double, int) = dlsym(lib, "fmi2DoStep");
  int (*setx)(C, const double *, size_t) = dlsym(lib, "fmi2SetContinuousStates");
  int (*getdx)(C, double *, size_t) = dlsym(lib, "fmi2GetDerivatives");
  int (*ectm)(C) = dlsym(lib, "fmi2EnterContinuousTimeMode");
  CB cb = {logger, 0, 0, 0, 0};
  int n = 20000, rounds = 5;
  unsigned tau[2] = {0, 1};
  double torque[2] = {0.2, 0.2};
  for (int r = 0; r < rounds; r++) {
    C cs = inst("cs", 1, argv[2], uri, &cb, 0, 0);
    setup(cs, 0, 0, 0, 0, 0); enter(cs); exit_(cs); setr(cs, tau, 2, torque);
    double t0 = now();
    for (int k = 0; k < n; k++) if (dostep(cs, k * 1e-3, 1e-3, 1)) { printf("step failed\n"); return 1; }
    double t1 = now();
    C me = inst("me", 0, argv[2], uri, &cb, 0, 0);
    setup(me, 0, 0, 0, 0, 0); enter(me); exit_(me); ectm(me); setr(me, tau, 2, torque);
    double x[12] = {0.3, 0.2, 0.01, 0, 0.01, 0, 1, -1, 0.1, 0, 0.1, 0}, dx[12], sum = 0;
    double t2 = now();
    for (int k = 0; k < n; k++) { x[0] = 1e-6 * k; setx(me, x, 12); getdx(me, dx, 12); sum += dx[6]; }
    double t3 = now();
    for (int k = 0; k < n; k++) { x[0] = 1e-6 * k; setx(me, x, 12); }
    double t4 = now();
    printf("round %d: fmi2DoStep(1 ms) %.3f us; fmi2SetContinuousStates+fmi2GetDerivatives %.3f us, SetContinuousStates alone %.3f us (%g)\n", r + 1, 1e6 * (t1 - t0) / n, 1e6 * (t3 - t2) / n, 1e6 * (t4 - t3) / n, sum);
  }
  return 0;
}
