#include "sim_plant.h"

#include <string.h>

#include "tactor_params.h"

#define PI_F 3.14159265358979f
#define TWO_PI_F 6.28318530717959f
#define PERIOD_US 1000u
#define G_MPS2 9.81 /* as tactile_hil/tactor/params.py */
#define DAMPING (TACTOR_K_T * TACTOR_K_T / TACTOR_R + TACTOR_B)
#define TAU_S (TACTOR_J / DAMPING)
#define H_S (1e-3 / SIM_SUBSTEPS)
#define XH (H_S / TAU_S)

static const float A_V = (float)(TACTOR_K_T / (TACTOR_J * TACTOR_R)); /* rad/s^2 per V */
static const float F_C = (float)(TACTOR_C / TACTOR_J);                 /* rad/s^2 */
static const float G_M = (float)(TACTOR_M * G_MPS2 * TACTOR_R_ECC / TACTOR_J);
static const float TAU = (float)TAU_S;
static const float H = (float)H_S;
/* e^(-h/tau) by its series (h/tau = 0.00625): a constant expression, no libm at run time. */
static const float DECAY = (float)(1.0 - XH + XH * XH / 2.0 - XH * XH * XH / 6.0);
static const float PITCH = (float)(6.283185307179586 / TACTOR_MARKS_PER_REV);
static const float INV_PITCH = (float)(TACTOR_MARKS_PER_REV / 6.283185307179586);
static const float H_US = (float)(H_S * 1e6);
#define STICK_BAND_RAD_S 1.0f

/* sin on [0, 2 pi) by an odd 7th-order polynomial on [-pi/2, pi/2]: error under 2e-4, i.e.
 * 0.6 rad/s^2 of a 3300 rad/s^2 gravity term, for a tenth of newlib's sinf cost. */
static float sim_sin(float x)
{
    if (x > PI_F) {
        x -= TWO_PI_F;
    }
    if (x > 0.5f * PI_F) {
        x = PI_F - x;
    } else if (x < -0.5f * PI_F) {
        x = -PI_F - x;
    }
    float x2 = x * x;
    return x * (1.0f - x2 * (1.0f / 6.0f - x2 * (1.0f / 120.0f - x2 * (1.0f / 5040.0f))));
}

void sim_plant_init(sim_plant_t *p, uint32_t now_us)
{
    memset(p, 0, sizeof *p);
    p->period_start_us = now_us;
}

void sim_plant_set_mv(sim_plant_t *p, unsigned motor, uint16_t mv)
{
    float v = (float)mv * 1e-3f;
    p->motor[motor].volts = v > (float)TACTOR_V_SUPPLY ? (float)TACTOR_V_SUPPLY : v;
}

static void record_edge(hal_capture_t *cap, uint32_t stamp_us)
{
    cap->prev_edge_us = cap->last_edge_us;
    cap->last_edge_us = stamp_us;
    if (cap->edges != UINT32_MAX) {
        cap->edges++;
    }
}

static void substep(sim_motor_t *m, uint32_t t0_us, float t0_frac_us)
{
    float w0 = m->omega_rad_s;
    float applied = A_V * m->volts - G_M * sim_sin(m->theta_rad);
    float dir;
    if (w0 < STICK_BAND_RAD_S && w0 > -STICK_BAND_RAD_S) {
        if (applied <= F_C && applied >= -F_C) {
            m->omega_rad_s = 0.0f; /* stuck: friction holds it */
            return;
        }
        dir = applied > 0.0f ? 1.0f : -1.0f;
    } else {
        dir = w0 > 0.0f ? 1.0f : -1.0f;
    }
    float w_inf = TAU * (applied - dir * F_C);
    float w1 = w_inf + (w0 - w_inf) * DECAY;
    if (w1 * dir <= 0.0f) {
        w1 = 0.0f; /* decelerated through zero: sticks */
    }
    float th0 = m->theta_rad;
    float th1 = th0 + 0.5f * (w0 + w1) * H;
    m->omega_rad_s = w1;
    /* Marks at multiples of PITCH; theta only grows (the half-bridge never reverses). */
    int32_t k0 = (int32_t)(th0 * INV_PITCH);
    int32_t k1 = (int32_t)(th1 * INV_PITCH);
    if (k1 > k0) { /* a mark passed: rare next to the substeps, so the division is here */
        float us_per_rad = H_US / (th1 - th0);
        for (int32_t k = k0 + 1; k <= k1; k++) {
            float t_us = t0_frac_us + ((float)k * PITCH - th0) * us_per_rad;
            record_edge(&m->cap, t0_us + (uint32_t)t_us); /* stamps are whole microseconds */
        }
    }
    if (th1 >= TWO_PI_F) {
        th1 -= TWO_PI_F; /* a whole number of pitches: no mark moves */
    } else if (th1 < 0.0f) {
        th1 += TWO_PI_F;
    }
    m->theta_rad = th1;
}

void sim_plant_run_period(sim_plant_t *p)
{
    for (unsigned i = 0; i < HAL_NUM_MOTORS; i++) {
        for (unsigned s = 0; s < SIM_SUBSTEPS; s++) {
            substep(&p->motor[i], p->period_start_us, (float)s * H_US);
        }
    }
    p->period_start_us += PERIOD_US;
}
