/*
 * Number type of the speed controller. The Cortex-M3 has no FPU, so by default the controller
 * runs in fixed point: values (rad/s, V, dimensionless factors) in Q16.16 and gains (V per
 * rad/s and the like, all below 8) in Q4.28, multiplied through 64 bits (SMULL). Building with
 * -DCTL_FLOAT gives the same source in soft-float binary32; the QEMU benchmark (README
 * "Timing budget") runs both to compare their cost, and the host tests run both against the
 * Python reference vectors.
 *
 * Why the gains are in volts: J R / K_T = 6.8e-5 V per rad/s^2 would be 4 LSB in Q16.16 and
 * u = K_p e reaches 1e5 rad/s^2, past the Q16.16 range. Folding tau/G = J R / K_T into the
 * gains (kp_v = tau kp / G, in V per rad/s) keeps every quantity in range with a relative
 * resolution of 1e-7 for the gains.
 */
#ifndef CTL_NUM_H
#define CTL_NUM_H

#include <stdint.h>

#ifdef CTL_FLOAT

#include <math.h>

typedef float ctl_t;   /* a value */
typedef float ctl_k_t; /* a gain */
#define CTL_VAL(x) ((float)(x))  /* value from a compile-time constant */
#define CTL_GAIN(x) ((float)(x)) /* gain from a compile-time constant */
#define CTL_ONE 1.0f
#define CTL_MULK(k, v) ((k) * (v)) /* gain x value -> value */
#define CTL_MUL(a, b) ((a) * (b))  /* value x value -> value; value x gain -> gain */
#define CTL_FROM_Q8(q) ((float)(q) * (1.0f / 256.0f))
#define CTL_TO_MILLI(v) ((int32_t)((v) * 1000.0f + 0.5f)) /* non-negative value, 1e-3 units */
#define CTL_VAL_FROM_FLOAT(f) (f)
#define CTL_GAIN_FROM_FLOAT(f) (f)

/* min(1, limit / age), limit in 1/256 of age's unit. */
static inline ctl_t ctl_age_scale(uint32_t limit_q8, uint32_t age)
{
    float limit = (float)limit_q8 * (1.0f / 256.0f);
    return (float)age <= limit ? 1.0f : limit / (float)age;
}

/* s^1.5 for s in [0, 1]. */
static inline ctl_t ctl_pow15(ctl_t s) { return s * sqrtf(s); }

#else

typedef int32_t ctl_t;   /* Q16.16 */
typedef int32_t ctl_k_t; /* Q4.28 */
#define CTL_VAL(x) ((int32_t)((x) * 65536.0 + ((x) >= 0 ? 0.5 : -0.5)))
#define CTL_GAIN(x) ((int32_t)((x) * 268435456.0 + ((x) >= 0 ? 0.5 : -0.5)))
#define CTL_ONE 65536
/* Rounded, not truncated: a truncating product biases an integral by up to 1 LSB per update
 * (15 mV per second at 1 kHz). */
#define CTL_MULK(k, v) ((int32_t)(((int64_t)(k) * (int64_t)(v) + (1 << 27)) >> 28))
/* Q16 x Q16 -> Q16, and Q16 x Q28 -> Q28: the shift removes the value's 16 fraction bits. */
#define CTL_MUL(a, b) ((int32_t)(((int64_t)(a) * (int64_t)(b) + (1 << 15)) >> 16))
/* Value from the speed estimator's 1/256 rad/s, clamped by the caller to 30000 rad/s. */
#define CTL_FROM_Q8(q) ((int32_t)(q) * 256)
#define CTL_TO_MILLI(v) ((int32_t)(((int64_t)(v) * 1000 + 32768) >> 16))
/* Runtime conversions of PARAMS-derived numbers (soft-float, once per PARAMS message); the
 * caller keeps them in range (values below 32768, gains below 8). */
#define CTL_VAL_FROM_FLOAT(f) ((int32_t)((f) * 65536.0f))
#define CTL_GAIN_FROM_FLOAT(f) ((int32_t)((f) * 268435456.0f))

static inline ctl_t ctl_age_scale(uint32_t limit_q8, uint32_t age)
{
    if (((uint64_t)age << 8) <= limit_q8) {
        return CTL_ONE;
    }
    /* A 32-bit UDIV when the numerator fits (kp above 2.7 /s), else the 64-bit library
     * division, which costs ten times as much. */
    if (limit_q8 < (1u << 24)) {
        return (int32_t)((limit_q8 << 8) / age);
    }
    return (int32_t)(((uint64_t)limit_q8 << 8) / age);
}

/* Integer square root of a 32-bit number, bit by bit (16 rounds of shifts and compares). */
static inline uint32_t ctl_isqrt32(uint32_t x)
{
    uint32_t root = 0;
    uint32_t bit = 1u << 30;
    while (bit > x) {
        bit >>= 2;
    }
    while (bit != 0u) {
        if (x >= root + bit) {
            x -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    return root;
}

/* s^1.5 = s sqrt(s) for s in [0, 1]: sqrt of a Q16 value is isqrt(s << 16) in Q16. */
static inline ctl_t ctl_pow15(ctl_t s)
{
    if (s >= CTL_ONE) {
        return CTL_ONE;
    }
    return CTL_MUL(s, (int32_t)ctl_isqrt32((uint32_t)s << 16));
}

#endif

#endif
