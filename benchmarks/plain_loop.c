/* The paper's closed loop as one plain C loop: the physical limit of a
 * co-simulation step (benchmarks/bench_native.py).
 *
 * The same equations the native FMUs run (fmu_sources/native/mgsta and
 * omnirobot), called directly, in the co-simulation's order: at t_k = k h
 * the controller's outputs from q_k and q_d(t_k) (eq:GSTA), then v by
 * explicit Euler and the robot by one Euler step with nu held (eq:rob).
 *
 *   plain_loop STEPS H REPEAT   prints "ns_per_step x y theta" (final q)
 */
#define _POSIX_C_SOURCE 199309L  /* clock_gettime under -std=c99 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "mgsta_model.h"
#include "robot_model.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv) {
    long steps = argc > 1 ? atol(argv[1]) : 10000;
    double h = argc > 2 ? atof(argv[2]) : 1e-3;
    int repeat = argc > 3 ? atoi(argv[3]) : 20;
    MgstaParameters par = {42.0, 13.0, 1.0, 1.0, 3.0, 0.4, {2.0, 2.0, 2.0},
                           {7.7341, 7.7341, 7.7341}, 0.0130, 1.9, 57.0, 0.11, 0.042};
    RobotParameters plant = {2.8, 0.38, 0.0608, 3.24e-4, 4.69e-4, 0.11, 0.1524, 0.1505, 0.042,
                             5.7e-7, 0.013, 1.9, 58.0, {1e-4, 1e-4, 1e-4}, {1e-4, 1e-4, 1e-4}};
    RobotDisturbance none = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    const double start[3] = {0.0, 0.0, 0.7853981633974483}, velocity[3] = {0.5, 0.5, 0.0};
    RobotConstants k;
    double q[3], dq[3], best = 1e300;
    robot_constants(&plant, &k);
    for (int r = 0; r < repeat; r++) {
        double v[3] = {0, 0, 0}, t0 = now();
        for (int i = 0; i < 3; i++) q[i] = dq[i] = 0.0;
        for (long n = 0; n < steps; n++) {
            double t = n * h, qd[3], rate[3];
            MgstaOutputs out;
            for (int i = 0; i < 3; i++) qd[i] = start[i] + velocity[i] * t;
            mgsta_outputs(&par, q, dq, qd, velocity, v, &out);
            mgsta_integrator_rate(&par, out.s, rate);
            for (int i = 0; i < 3; i++) v[i] = v[i] + h * rate[i];
            robot_advance(&k, &none, out.nu, t, h, 1, ROBOT_EULER, q, dq);
        }
        double elapsed = now() - t0;
        if (elapsed < best) best = elapsed;
    }
    printf("%.3f %.17g %.17g %.17g\n", 1e9 * best / steps, q[0], q[1], q[2]);
    return 0;
}
