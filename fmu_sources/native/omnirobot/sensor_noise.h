/* The plant's measurement model, the C mirror of
 * mgsta_cosim/equations/sensors.py (same integer steps, same IEEE double
 * operations in the same order, libm's log and cos, correctly rounded
 * sqrt): m_k = quantize(x_k + sigma gauss(seed, k, channel)), channels
 * 0..2 for q (m, m, rad), 3..5 for dq (m/s, m/s, rad/s). A sigma of 0
 * adds no noise, a step of 0 does not quantize (x itself: no arithmetic).
 */
#ifndef SENSOR_NOISE_H
#define SENSOR_NOISE_H

#include <math.h>
#include <stdint.h>

#define SENSOR_CHANNELS 6
#define SENSOR_MAX_DELAY_STEPS 1000  /* sensors.MAX_DELAY_STEPS */
#define SENSOR_TWO_PI 6.283185307179586  /* sensors.TWO_PI (math.tau) */

/* splitmix64's output for the state x (sensors.splitmix64). */
static inline uint64_t sensor_splitmix64(uint64_t x) {
    uint64_t z = x + 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* The key of the draw (seed, k, channel) (sensors.key); a negative seed
 * as its two's complement modulo 2^64. */
static inline uint64_t sensor_key(int seed, uint64_t k, uint64_t channel) {
    uint64_t s = (uint64_t)(int64_t)seed;
    return sensor_splitmix64(sensor_splitmix64(sensor_splitmix64(s) ^ k) ^ channel);
}

/* A standard normal draw (sensors.gauss): Box-Muller on two uniforms
 * u = ((r >> 11) | 1) 2^-53 in (0, 1). */
static inline double sensor_gauss(int seed, uint64_t k, uint64_t channel) {
    uint64_t r1 = sensor_splitmix64(sensor_key(seed, k, channel));
    uint64_t r2 = sensor_splitmix64(r1);
    double u1 = (double)((r1 >> 11) | 1u) * 0x1p-53;
    double u2 = (double)((r2 >> 11) | 1u) * 0x1p-53;
    return sqrt(-2.0 * log(u1)) * cos(SENSOR_TWO_PI * u2);
}

/* step floor(x / step + 0.5); x itself if step is 0 (sensors.quantize). */
static inline double sensor_quantize(double x, double step) {
    if (step == 0.0) return x;
    return step * floor(x / step + 0.5);
}

/* m[i] = quantize(x[i] + sigma[i] gauss(seed, k, first_channel + i)) for
 * i < n, the noise only where sigma[i] is not 0 (sensors.measure). */
static inline void sensor_measure(const double *x, const double *sigma, const double *step,
                                  int n, int seed, uint64_t k, int first_channel, double *m) {
    for (int i = 0; i < n; i++) {
        double v = x[i];
        if (sigma[i] != 0.0) v = v + sigma[i] * sensor_gauss(seed, k, (uint64_t)(first_channel + i));
        m[i] = sensor_quantize(v, step[i]);
    }
}

#endif
