#include "control.h"

#include "tactor_params.h"

/* Derived quantities of tactile_hil/tactor/params.py, evaluated by the compiler. */
#define DAMPING (TACTOR_K_T * TACTOR_K_T / TACTOR_R + TACTOR_B) /* N m s */
#define TAU_S (TACTOR_J / DAMPING)
#define INV_GAIN (TACTOR_R * DAMPING / TACTOR_K_T) /* 1/G, V per rad/s */
#define V_FRICTION (TACTOR_C * TACTOR_R / TACTOR_K_T)
#define DT_S 1e-3
/* e^(-dt/tau) to double precision by its series (dt/tau = 0.025: the seventh term is below
 * 1e-15), so a constant expression keeps libm and soft-float out of the image. */
#define X_ (DT_S / TAU_S)
#define DECAY (1.0 - X_ * (1.0 - X_ / 2.0 * (1.0 - X_ / 3.0 * (1.0 - X_ / 4.0 * \
               (1.0 - X_ / 5.0 * (1.0 - X_ / 6.0))))))


const ctl_model_t CTL_MODEL = {
    .inv_gain = CTL_GAIN(INV_GAIN),
    .gain = CTL_VAL(1.0 / INV_GAIN),
    .v_friction = CTL_VAL(V_FRICTION),
    .v_max = CTL_VAL(TACTOR_V_SUPPLY),
    .decay = CTL_GAIN(DECAY),
    .one_minus_decay = CTL_GAIN(1.0 - DECAY),
    .db_target = CTL_GAIN(INV_GAIN / (1.0 - DECAY)),
    .db_measured = CTL_GAIN(DECAY * INV_GAIN / (1.0 - DECAY)),
#ifdef CTL_FLOAT
    .age_per_tau = (float)(0.5e-6 / TAU_S),
#else
    .age_per_tau = CTL_GAIN(0.5e-6 / TAU_S * 4096.0),
#endif
    .tau_s = (float)TAU_S,
    .inv_gain_f = (float)INV_GAIN,
    .dt_s = (float)DT_S,
};

/* Integral clamp, V: far beyond anything the 5 V output can use, and it keeps every sum of
 * volt terms inside Q16.16 (+-32768). The Python law has no clamp; the two differ only once
 * the integral passes 8 kV, i.e. after seconds of a stalled motor under eq 9. */
#define INTEG_LIMIT CTL_VAL(8192.0)
/* Ages past 2^26 half-us (33 s) read as that: keeps age / tau in range. */
#define AGE_CLAMP_2US (1u << 26)

bool ctl_gains_from_params(const ctl_model_t *m, uint8_t law, float kp_per_s, float ki_per_s2,
                           ctl_gains_t *out)
{
    bool kp_ok = kp_per_s >= -1e5f && kp_per_s <= 1e5f; /* false for NaN too */
    bool ki_ok = ki_per_s2 >= -1e8f && ki_per_s2 <= 1e8f;
    if (law >= CTL_COUNT || !kp_ok || !ki_ok) {
        return false;
    }
    float tau_over_g = m->tau_s * m->inv_gain_f;
    out->law = law;
    out->kp_v = CTL_GAIN_FROM_FLOAT(tau_over_g * kp_per_s);
    out->ki_v = CTL_GAIN_FROM_FLOAT(tau_over_g * ki_per_s2 * m->dt_s);
    out->tau_kp = CTL_VAL_FROM_FLOAT(m->tau_s * kp_per_s);
    /* kp age <= AGE_MARGIN  <=>  age <= AGE_MARGIN / kp; kp <= 0 never scales (control.py
     * floors kp age at 1e-9). */
    /* In 1/256 half-us: whole half-us would round 1977.4 to 1977, a 2e-4 error in the gain
     * scale. Saturating is exact: past 8 s the limit is never reached (ages stop at 0.1 s). */
    float limit_q8 = kp_per_s > 0.0f ? CTL_AGE_MARGIN / kp_per_s * 2e6f * 256.0f : 4e9f;
    out->age_limit_q8 = limit_q8 >= 4e9f ? UINT32_MAX : (uint32_t)(limit_q8 + 0.5f);
    return true;
}

void ctl_reset(ctl_state_t *s)
{
    s->integ_v = 0;
    s->hold = false;
    s->ref = 0;
    s->drive = 0;
    s->omega_hat = 0;
}

static ctl_t integ_add(ctl_t integ, ctl_t delta)
{
    ctl_t sum = integ + delta;
    if (sum > INTEG_LIMIT) {
        return INTEG_LIMIT;
    }
    return sum < -INTEG_LIMIT ? -INTEG_LIMIT : sum;
}

static ctl_t max0(ctl_t x) { return x > 0 ? x : 0; }

/* age / tau, dimensionless */
static ctl_t age_over_tau(const ctl_model_t *m, uint32_t age_2us)
{
    if (age_2us > AGE_CLAMP_2US) {
        age_2us = AGE_CLAMP_2US;
    }
#ifdef CTL_FLOAT
    return (float)age_2us * m->age_per_tau;
#else
    /* age_per_tau is (0.5e-6/tau) * 2^12 in Q28, i.e. 2^-12-scaled Q16: one 64-bit product. */
    return (int32_t)(((int64_t)age_2us * m->age_per_tau + (1 << 23)) >> 24);
#endif
}

/* _estimate of control.py: the measurement carried over its age by the model, or with no
 * measurement the model's one-period prediction from the previous estimate. */
static ctl_t estimate(const ctl_model_t *m, const ctl_state_t *s, ctl_t measured,
                      uint32_t age_2us)
{
    ctl_t omega_inf = CTL_MUL(m->gain, s->drive - m->v_friction);
    if (measured > 0) {
        return measured + CTL_MUL(age_over_tau(m, age_2us), omega_inf - measured);
    }
    return max0(CTL_MULK(m->decay, s->omega_hat) + CTL_MULK(m->one_minus_decay, omega_inf));
}

/* _switch_hold of control.py (docs/tactor-control.md §3): the one-period deadbeat voltage
 * until it is inside the supply range, then V_ss + V_i + K_v e with conditional integration,
 * gains shrunk with the age of the measurement. Returns the unclamped voltage. */
static ctl_t switch_hold(const ctl_model_t *m, const ctl_gains_t *g, ctl_state_t *s, bool on,
                         ctl_t target, ctl_t measured, uint32_t age_2us)
{
    ctl_t omega_hat = estimate(m, s, measured, age_2us);
    ctl_t feedback = measured > 0 ? measured : omega_hat;
    ctl_t scale = ctl_age_scale(g->age_limit_q8, age_2us);
    ctl_k_t k_v = CTL_MUL(max0(CTL_MUL(g->tau_kp, scale) - CTL_ONE), m->inv_gain);
    ctl_k_t k_iv = CTL_MUL(ctl_pow15(scale), g->ki_v);
    ctl_t v_ss = CTL_MULK(m->inv_gain, target) + m->v_friction;
    ctl_t err = target - feedback;
    ctl_t v_hold = v_ss + s->integ_v + CTL_MULK(k_v, err);
    bool holding = s->hold && target == s->ref;
    /* Conditional integration: the correction moves only while the hold voltage is inside
     * the supply range. */
    bool integrate = holding && v_hold > 0 && v_hold < m->v_max;
    ctl_t step = integrate ? CTL_MULK(k_iv, err) : 0;
    ctl_t v_db = CTL_MULK(m->db_target, target) - CTL_MULK(m->db_measured, omega_hat) +
                 m->v_friction + s->integ_v;
    bool reachable = v_db >= 0 && v_db <= m->v_max;
    s->integ_v = integ_add(s->integ_v, step);
    s->hold = on && (holding || reachable);
    s->omega_hat = omega_hat;
    return holding ? v_hold + step : v_db;
}

ctl_t ctl_step(const ctl_model_t *m, const ctl_gains_t *g, ctl_state_t *s, ctl_t target,
               ctl_t measured, uint32_t age_2us)
{
    bool on = target > 0;
    if (!on) {
        target = 0;
    }
    ctl_t v;
    switch (g->law) {
    case CTL_OPEN_LOOP:
        v = CTL_MULK(m->inv_gain, target) + m->v_friction;
        break;
    case CTL_EQ9:
    case CTL_EQ10: {
        ctl_t err = target - measured;
        s->integ_v = on ? integ_add(s->integ_v, CTL_MULK(g->ki_v, err)) : 0;
        ctl_t p_v = g->law == CTL_EQ9 ? CTL_MULK(g->kp_v, err) : -CTL_MULK(g->kp_v, measured);
        /* (w + tau (p + ki integ))/G + V_c with both tau/G products folded into the gains */
        v = CTL_MULK(m->inv_gain, measured) + p_v + s->integ_v + m->v_friction;
        break;
    }
    default:
        v = switch_hold(m, g, s, on, target, measured, age_2us);
        break;
    }
    if (!on || v < 0) {
        v = 0;
    } else if (v > m->v_max) {
        v = m->v_max;
    }
    s->ref = target;
    s->drive = v;
    return v;
}
