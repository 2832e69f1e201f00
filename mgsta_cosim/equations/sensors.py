"""The robot plant's sensors (issue 20): what the encoders and velocity
sensors report, as pure functions.

Measurement model at the communication point t_k = k h (k counts the
plant's doSteps, 0 before the first):

    m_k = quantize(x_k + n_k),   n_k = sigma * gauss(seed, k, channel),

x_k the true state (q_k, q'_k) (m, m, rad; m/s, m/s, rad/s) and the
reported value at k is m_{k-d}, d = delay_steps (m_0 while k < d).
quantize(x) = step * floor(x / step + 0.5) per channel; a sigma of 0 adds
no noise and a step of 0 does not quantize, so at the defaults
m_k = x_k exactly (a copy: no arithmetic at all).

The noise is counter based: gauss(seed, k, channel) is a pure function of
its three integers (splitmix64 of a 64-bit key, two uniforms in (0, 1),
Box-Muller), so it is reproducible from the seed, independent of how often
or in which order outputs are read, and the native twin's mirror
(fmu_sources/native/omnirobot/sensor_noise.h) gives the same bits: integer
arithmetic modulo 2^64, exact conversions, and libm's log and cos (which
Python's math module calls) and the correctly rounded sqrt.

Channels: 0, 1, 2 are q = x, y, theta; 3, 4, 5 are q' = x', y', theta'.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math

__all__ = ["CHANNELS", "MAX_DELAY_STEPS", "SensorModel", "delayed_index", "gauss", "key",
           "measure", "measured_state", "quantize", "splitmix64", "uniforms"]

MASK = (1 << 64) - 1
"""Integers modulo 2^64 (uint64_t in C)."""
GOLDEN = 0x9E3779B97F4A7C15
"""splitmix64's increment (2^64 / golden ratio, odd)."""
TWO_PI = 6.283185307179586
"""2 pi as a double (math.tau), the same literal in C."""
UNIT = 2.0 ** -53
"""The weight of the 53-bit integer of a uniform."""
CHANNELS = 6
"""q[1..3] are channels 0..2, dq[1..3] are channels 3..5."""
MAX_DELAY_STEPS = 1000
"""The largest delay_steps (a count of communication steps)."""


@dataclass(frozen=True)
class SensorModel:
    """The sensors of the plant; the defaults report the true state.

    Parameters
    ----------
    noise_q : standard deviation of the position noise, (m, m, rad), each >= 0
    noise_dq : standard deviation of the velocity noise, (m/s, m/s, rad/s), each >= 0
    noise_seed : the noise's seed, an integer (an fmi2Integer)
    quant_q : encoder quantization step, (m, m, rad), each >= 0, 0 = none
    quant_dq : velocity quantization step, (m/s, m/s, rad/s), each >= 0, 0 = none
    delay_steps : the reports' delay, a count of communication steps in [0, MAX_DELAY_STEPS]
    """

    noise_q: tuple = field(default=(0.0, 0.0, 0.0))     # m, m, rad
    noise_dq: tuple = field(default=(0.0, 0.0, 0.0))    # m/s, m/s, rad/s
    noise_seed: int = 1
    quant_q: tuple = field(default=(0.0, 0.0, 0.0))     # m, m, rad
    quant_dq: tuple = field(default=(0.0, 0.0, 0.0))    # m/s, m/s, rad/s
    delay_steps: int = 0


def splitmix64(x: int) -> int:
    """splitmix64's output for the state x (Steele, Lea and Flood 2014).

    Parameters
    ----------
    x : an integer, taken modulo 2^64

    Returns
    -------
    an integer in [0, 2^64)
    """
    z = (x + GOLDEN) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def key(seed: int, k: int, channel: int) -> int:
    """The 64-bit key of the draw (seed, k, channel).

    splitmix64(splitmix64(splitmix64(seed) ^ k) ^ channel), seed taken
    modulo 2^64 (a negative seed as its two's complement).

    Parameters
    ----------
    seed : the noise seed, an integer
    k : the communication point's index, a count >= 0
    channel : 0..5 (`CHANNELS`)
    """
    return splitmix64(splitmix64(splitmix64(seed & MASK) ^ (k & MASK)) ^ (channel & MASK))


def uniforms(seed: int, k: int, channel: int) -> tuple[float, float]:
    """Two uniform doubles in (0, 1) of the draw (seed, k, channel).

    r1 = splitmix64(key), r2 = splitmix64(r1); each gives
    u = ((r >> 11) | 1) * 2^-53: its top 53 bits, the lowest set to 1, so
    u lies in [2^-53, 1 - 2^-53] and is exact (an odd integer < 2^53 times
    a power of two).

    Parameters
    ----------
    seed, k, channel : as in `key`
    """
    r1 = splitmix64(key(seed, k, channel))
    r2 = splitmix64(r1)
    return float((r1 >> 11) | 1) * UNIT, float((r2 >> 11) | 1) * UNIT


def gauss(seed: int, k: int, channel: int) -> float:
    """A standard normal draw (mean 0, variance 1, no unit) for (seed, k, channel).

    Box-Muller on `uniforms`: sqrt(-2 log u1) * cos(2 pi u2), in this order
    of operations (-2.0 * log(u1), its sqrt, TWO_PI * u2, its cos, the product).

    Parameters
    ----------
    seed, k, channel : as in `key`
    """
    u1, u2 = uniforms(seed, k, channel)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(TWO_PI * u2)


def quantize(x: float, step: float) -> float:
    """x rounded to the grid of `step`: step * floor(x / step + 0.5); x itself if step is 0.

    Parameters
    ----------
    x : the value, in the channel's unit
    step : the grid step, same unit, >= 0
    """
    if step == 0.0:
        return x
    return step * float(math.floor(x / step + 0.5))


def measure(x, sigma, step, seed: int, k: int, first_channel: int) -> list:
    """m = quantize(x + sigma gauss) channel by channel (the measurement model).

    Channel i gets x_i + sigma_i * gauss(seed, k, first_channel + i) if
    sigma_i is not 0 (else x_i untouched), then `quantize` with step_i.

    Parameters
    ----------
    x : the true values, e.g. q (m, m, rad) or q' (m/s, m/s, rad/s)
    sigma : their noise standard deviations, same units, each >= 0
    step : their quantization steps, same units, each >= 0
    seed : the noise seed
    k : the communication point's index, a count >= 0
    first_channel : the channel of x[0] (0 for q, 3 for q')

    Returns
    -------
    a list of floats, one per element of x
    """
    out = []
    for i in range(len(x)):
        v = float(x[i])
        if sigma[i] != 0.0:
            v = v + float(sigma[i]) * gauss(seed, k, first_channel + i)
        out.append(quantize(v, float(step[i])))
    return out


def measured_state(q, dq, sensors: SensorModel, k: int) -> tuple[list, list]:
    """The measurement m_k = (qm, dqm) of the true state (q, q') at point k.

    Parameters
    ----------
    q : configuration, (m, m, rad)
    dq : velocity, (m/s, m/s, rad/s)
    sensors : the SensorModel
    k : the communication point's index, a count >= 0

    Returns
    -------
    (qm, dqm), lists of 3 floats in the units of q and q'
    """
    return (measure(q, sensors.noise_q, sensors.quant_q, sensors.noise_seed, k, 0),
            measure(dq, sensors.noise_dq, sensors.quant_dq, sensors.noise_seed, k, 3))


def delayed_index(k: int, delay_steps: int) -> int:
    """The index of the measurement reported at point k: max(k - d, 0).

    Parameters
    ----------
    k : the communication point's index, a count >= 0
    delay_steps : the delay d, a count >= 0
    """
    return k - delay_steps if k >= delay_steps else 0
