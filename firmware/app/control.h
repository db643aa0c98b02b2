/*
 * Per-motor speed controllers, one 1 kHz update: a port of law_step in
 * tactile_hil/tactor/control.py (ids as in PARAMS: 0 open loop, 1 eq 9, 2 eq 10, 3 switch-hold,
 * docs/tactor-control.md). Every law drives through the corrected eq 8 inverse law without the
 * theta term (erm-tactor-physics.md §3):
 *     V = [(K_T^2 + R b) w + R c sign w + J R u] / K_T = (w + tau u)/G + V_c
 * with sign w = 1 whenever the motor is commanded on (a half-bridge only drives forward).
 *
 * The arithmetic is the Python's with every term in volts (see ctl_num.h): eq 9/10 keep their
 * integral as the voltage tau ki integ / G, with gains kp_v = tau kp / G and
 * ki_v = tau ki dt / G; switch-hold's integral is a voltage already. Same algebra, so results
 * differ from the Python only by rounding (tests/test_control.c states by how much).
 */
#ifndef CONTROL_H
#define CONTROL_H

#include <stdbool.h>
#include <stdint.h>

#include "ctl_num.h"
#include "speed_est.h"

#define CTL_OPEN_LOOP 0u
#define CTL_EQ9 1u
#define CTL_EQ10 2u
#define CTL_SWITCH_HOLD 3u
#define CTL_COUNT 4u

/* Switch-hold's bound on kp x measurement age (rad): AGE_MARGIN of control.py. Its
 * KI_SCALE_POWER (1.5) is built into ctl_pow15; tests/test_control.c checks both against the
 * reference vectors. */
#define CTL_AGE_MARGIN 0.35f
#define CTL_KI_SCALE_POWER 1.5

/* Model constants of the controllers (LawConstants): nominal parameter set, 1 ms period. */
typedef struct {
    ctl_k_t inv_gain;    /* 1/G, V per rad/s */
    ctl_t gain;          /* G, rad/s per V */
    ctl_t v_friction;    /* V_c, V */
    ctl_t v_max;         /* supply, V */
    ctl_k_t decay;       /* a = e^(-dt/tau) */
    ctl_k_t one_minus_decay;
    ctl_k_t db_target;   /* (1/G) / (1 - a): deadbeat gain on the target */
    ctl_k_t db_measured; /* a (1/G) / (1 - a): deadbeat gain on the speed estimate */
    ctl_k_t age_per_tau; /* (0.5 us / tau) per half microsecond of age, times 2^-12 */
    float tau_s;
    float inv_gain_f;    /* 1/G for the PARAMS conversions */
    float dt_s;
} ctl_model_t;

/* Controller selection and gains in volt form (ctl_gains_from_params). */
typedef struct {
    uint8_t law;
    ctl_k_t kp_v;          /* eq 9/10: tau kp / G, V per rad/s */
    ctl_k_t ki_v;          /* tau ki dt / G, V per rad/s per update */
    ctl_t tau_kp;          /* switch-hold: tau kp, dimensionless */
    uint32_t age_limit_q8; /* switch-hold: age at which kp age = AGE_MARGIN, 1/256 half-us */
} ctl_gains_t;

/* Per-motor memory (LawState): the integral as a voltage, the switch-hold phase, the previous
 * target (a change restarts the switch), the previous drive and speed estimate. */
typedef struct {
    ctl_t integ_v;
    bool hold;
    ctl_t ref;
    ctl_t drive;
    ctl_t omega_hat;
} ctl_state_t;

/* The model constants of the build's parameter set (build/gen/tactor_params.h) at 1 kHz. */
extern const ctl_model_t CTL_MODEL;

/* Gains from a PARAMS message: false (and *out untouched) for an unknown law or a gain that
 * is not finite or outside +-1e5 1/s (kp) or +-1e8 1/s^2 (ki), the ranges the fixed-point
 * gains hold. */
bool ctl_gains_from_params(const ctl_model_t *m, uint8_t law, float kp_per_s, float ki_per_s2,
                           ctl_gains_t *out);

void ctl_reset(ctl_state_t *s);

/* One update of one motor from the speed estimate (speed_est.h), which is turned into a value
 * by the caller: drive voltage in [0, v_max]. A target <= 0 turns the motor off (0 V); eq 9/10
 * then clear their integral, switch-hold keeps it (a learned correction). */
ctl_t ctl_step(const ctl_model_t *m, const ctl_gains_t *g, ctl_state_t *s, ctl_t target,
               ctl_t measured, uint32_t age_2us);

#endif
