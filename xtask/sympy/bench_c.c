/* Timing harness for the SymPy-generated VOM kernel (xtask/sympy/out/sympy_vom3.c).
 *
 * Build and run (from the repo root):
 *   gcc -O2 -o /tmp/bench_c xtask/sympy/bench_c.c xtask/sympy/out/sympy_vom3.c -lm
 *   /tmp/bench_c [rounds]
 * For another n, regenerate with vom_sympy.py --torso n --emit-c ... and add
 * -DVOM_TORSO=n. The kernel is in its own translation unit, so it is not inlined into
 * the loop. Reports ns per call (min and median over rounds; each round sweeps all
 * states several times) and a checksum that keeps the calls alive.
 *
 * Parameters are docs/model.md section 9 (50th-percentile male) in SI for n = 3, plausible
 * generic values otherwise, in the order documented in vom_sympy.py:
 *   per torso element m, I, J, K, l; then t_0..t_{n-1}; then head m, I, J, K, r, d; then g.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define PI 3.14159265358979323846

#ifndef VOM_TORSO
#define VOM_TORSO 3
#endif
#define NT VOM_TORSO
#define N (12 + 3 * (NT - 1))
#define NP (6 * NT + 7)
#define NSTATES 256
#define SWEEPS 40

void sympy_vom(const double *q, const double *qd, const double *p, double *G, double *f);

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double urand(double lo, double hi)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return lo + (hi - lo) * ((rng_state >> 11) * (1.0 / 9007199254740992.0));
}

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e9 + ts.tv_nsec;
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    int rounds = argc > 1 ? atoi(argv[1]) : 25;
    if (rounds < 1) rounds = 1;
    const double inch = 0.0254, slug = 14.593903, ixx = 0.11298483;
    double p[NP];
    int k = 0;
    for (int i = 0; i < NT; i++) {
        static const double m3[] = {1.383, 0.630, 0.795}, I3[] = {2.45, 0.673, 0.932},
                            J3[] = {1.81, 0.383, 0.568}, K3[] = {1.80, 0.822, 1.035},
                            l3[] = {11.33, 5.17, 6.5};
        int s = NT == 3;
        p[k++] = (s ? m3[i] : 0.9 + 0.1 * i) * slug;
        p[k++] = (s ? I3[i] : 1.2 + 0.1 * i) * ixx;
        p[k++] = (s ? J3[i] : 0.9 + 0.1 * i) * ixx;
        p[k++] = (s ? K3[i] : 1.1 + 0.1 * i) * ixx;
        p[k++] = (s ? l3[i] : 8.0 - 0.5 * i) * inch;
    }
    for (int j = 0; j < NT; j++) p[k++] = 4.6 * inch;
    p[k++] = 0.490 * slug; p[k++] = 0.3672 * ixx; p[k++] = 0.4420 * ixx; p[k++] = 0.2210 * ixx;
    p[k++] = 6 * inch; p[k++] = 2.125 * inch; p[k++] = 9.80665;

    static double q[NSTATES][N], qd[NSTATES][N];
    for (int s = 0; s < NSTATES; s++) {
        for (int i = 0; i < N; i++) { q[s][i] = urand(-1, 1); qd[s][i] = urand(-3, 3); }
        for (int b = 0; b <= NT; b++) { /* Euler triples of torso 1..n and head */
            int e = 3 + 3 * b;
            q[s][e] = urand(-PI, PI); q[s][e + 1] = urand(-1.2, 1.2); q[s][e + 2] = urand(-PI, PI);
        }
        q[s][N - 3] = urand(-0.05, 0.05); q[s][N - 2] = urand(-0.05, 0.05); q[s][N - 1] = urand(-0.12, -0.08);
    }
    static double G[N * N], f[N];
    double sum = 0.0;
    for (int s = 0; s < NSTATES; s++) { sympy_vom(q[s], qd[s], p, G, f); sum += G[0] + f[N - 1]; } /* warm-up */
    double *per = malloc(sizeof(double) * rounds);
    for (int r = 0; r < rounds; r++) {
        double t0 = now_ns();
        for (int w = 0; w < SWEEPS; w++)
            for (int s = 0; s < NSTATES; s++) {
                sympy_vom(q[s], qd[s], p, G, f);
                sum += G[(s * 7) % (N * N)] + f[s % N];
            }
        per[r] = (now_ns() - t0) / ((double)SWEEPS * NSTATES);
    }
    qsort(per, rounds, sizeof(double), cmpd);
    printf("sympy_vom n=%d N=%d: %d states x %d sweeps x %d rounds; ns/call min %.1f median %.1f "
           "(checksum %.6g)\n", NT, N, NSTATES, SWEEPS, rounds, per[0], per[rounds / 2], sum);
    free(per);
    return 0;
}
