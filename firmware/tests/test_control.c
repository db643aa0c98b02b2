/* Speed controllers: values of the inverse law, and closed-loop steps on the simulated plant
 * with the estimator the firmware uses. Runs for both number formats (make test). */
#include <math.h>

#include "check.h"
#include "control.h"
#include "sim_plant.h"
#include "speed_est.h"
#include "tactor_controller_vectors.h"
#include "tactor_params.h"

static double volts(ctl_t v) { return (double)CTL_TO_MILLI(v) * 1e-3; }

static void open_loop_values(void)
{
    ctl_gains_t g;
    CHECK(ctl_gains_from_params(&CTL_MODEL, CTL_OPEN_LOOP, 0.0f, 0.0f, &g));
    ctl_state_t s;
    ctl_reset(&s);
    /* erm-tactor-physics.md §2: 700 rad/s needs 2.06 V (V_700 = 2.059 V). */
    double v = volts(ctl_step(&CTL_MODEL, &g, &s, CTL_VAL(700.0), 0, 0));
    CHECK_MSG(fabs(v - 2.059) < 0.002, "V_700 = %.4f", v);
    CHECK(ctl_step(&CTL_MODEL, &g, &s, 0, CTL_VAL(700.0), 0) == 0);     /* off */
    CHECK(ctl_step(&CTL_MODEL, &g, &s, CTL_VAL(5000.0), 0, 0) == CTL_MODEL.v_max);
}

static void params_validation(void)
{
    ctl_gains_t g = {0};
    CHECK(!ctl_gains_from_params(&CTL_MODEL, 4, 1.0f, 1.0f, &g));
    CHECK(!ctl_gains_from_params(&CTL_MODEL, 2, NAN, 1.0f, &g));
    CHECK(!ctl_gains_from_params(&CTL_MODEL, 2, 1.0f, INFINITY, &g));
    CHECK(!ctl_gains_from_params(&CTL_MODEL, 2, 2e5f, 1.0f, &g));
    CHECK(ctl_gains_from_params(&CTL_MODEL, 2, 354.0f, 31343.0f, &g));
    /* kp_v = tau kp / G = 0.040 s * 1.691e-3 V s * 354 /s = 0.0239 V per rad/s */
    CHECK(g.law == 2);
}

typedef struct {
    double ts2_ms;   /* last time outside +-2 % of the target, ms */
    double peak_rad_s;
    double final_rad_s;
    double max_v;
} step_result_t;

/* Step 0 -> target on the simulated plant, the firmware's estimator in the loop. */
static step_result_t closed_step(uint8_t law, double target_rad_s, unsigned ms)
{
    ctl_gains_t g;
    (void)ctl_gains_from_params(&CTL_MODEL, law, 354.0f, 31343.0f, &g);
    ctl_state_t s;
    ctl_reset(&s);
    static sim_plant_t plant;
    sim_plant_init(&plant, 0);
    uint32_t pitch = speed_pitch_us_q8(TACTOR_MARKS_PER_REV);
    step_result_t r = {0};
    for (unsigned k = 0; k < ms; k++) {
        speed_t sp = speed_est(&plant.motor[0].cap, 1000u * k, pitch);
        ctl_t v = ctl_step(&CTL_MODEL, &g, &s, CTL_VAL(target_rad_s), CTL_FROM_Q8(sp.speed_q8),
                           sp.age_2us);
        uint16_t mv = (uint16_t)CTL_TO_MILLI(v);
        sim_plant_set_mv(&plant, 0, mv);
        sim_plant_run_period(&plant);
        double w = plant.motor[0].omega_rad_s;
        if (fabs(w - target_rad_s) > 0.02 * target_rad_s) {
            r.ts2_ms = k + 1;
        }
        r.peak_rad_s = fmax(r.peak_rad_s, w);
        r.max_v = fmax(r.max_v, mv * 1e-3);
        r.final_rad_s = w;
    }
    return r;
}

static void closed_loop_steps(void)
{
    /* Open loop: about 172 ms to settle within 2 % (physics note §4). */
    step_result_t ol = closed_step(CTL_OPEN_LOOP, 700.0, 400);
    CHECK_MSG(ol.ts2_ms > 140 && ol.ts2_ms < 200, "open loop ts2 %.0f ms", ol.ts2_ms);
    /* Switch-hold with 8 marks: the Python bank gives ts2 about 20 ms and a 3 % peak. */
    step_result_t sh = closed_step(CTL_SWITCH_HOLD, 700.0, 300);
    CHECK_MSG(sh.ts2_ms < 30, "switch-hold ts2 %.0f ms", sh.ts2_ms);
    CHECK_MSG(sh.peak_rad_s < 700.0 * 1.05, "switch-hold peak %.1f", sh.peak_rad_s);
    CHECK_MSG(fabs(sh.final_rad_s - 700.0) < 7.0, "switch-hold final %.1f", sh.final_rad_s);
    CHECK(sh.max_v <= 5.0);
    /* Eq 9 overshoots (physics note §4: 40.8 % with an ideal sensor). */
    step_result_t e9 = closed_step(CTL_EQ9, 700.0, 300);
    CHECK_MSG(e9.peak_rad_s > 700.0 * 1.1, "eq 9 peak %.1f", e9.peak_rad_s);
    printf("  steps 0->700 rad/s (8 marks): open loop ts2 %.0f ms, switch-hold ts2 %.0f ms "
           "peak %.1f, eq 9 peak %.1f, eq 10 final %.1f\n",
           ol.ts2_ms, sh.ts2_ms, sh.peak_rad_s, e9.peak_rad_s,
           closed_step(CTL_EQ10, 700.0, 300).final_rad_s);
}

#ifdef CTL_FLOAT
static ctl_t to_ctl(double x) { return (float)x; }
static double from_ctl(ctl_t v) { return (double)v; }
static double from_gain(ctl_k_t k) { return (double)k; }
/* float32 reaches the file's own tolerances. */
#define TOL_V VEC_TOL_V
#define TOL_STATE_ABS 1e-5 /* V or rad/s: the relative bound alone is void near 0 */
#define TOL_GAIN_REL 1e-6
#else
static ctl_t to_ctl(double x) { return (int32_t)lround(x * 65536.0); }
static double from_ctl(ctl_t v) { return (double)v / 65536.0; }
static double from_gain(ctl_k_t k) { return (double)k / 268435456.0; }
/* Q16.16: values resolve 15 uV or 15 urad/s, gains 4e-9 (Q4.28) */
#define TOL_V 2e-3
#define TOL_STATE_ABS 2e-3
#define TOL_GAIN_REL 1e-6
#endif

static int close_rel(double got, double want, double rel, double abs_floor)
{
    return fabs(got - want) <= abs_floor + rel * fabs(want);
}

/* The model constants the firmware derives from the YAML at build time are those the Python
 * derived from it (tactile_hil.tactor.params). */
static void model_matches_python(void)
{
    const ctl_model_t *m = &CTL_MODEL;
    CHECK(close_rel(from_gain(m->inv_gain), VEC_K_INV_GAIN_V_S_PER_RAD, TOL_GAIN_REL, 0));
    CHECK(close_rel(from_ctl(m->v_friction), VEC_K_V_FRICTION_V, 0, 2e-5));
    CHECK(close_rel(from_ctl(m->v_max), VEC_K_V_MAX_V, 0, 2e-5));
    CHECK(close_rel(from_gain(m->decay), VEC_K_DECAY, TOL_GAIN_REL, 0));
    CHECK(close_rel((double)m->tau_s, VEC_K_TAU_S, 1e-6, 0));
    CHECK(close_rel((double)m->dt_s, VEC_K_DT_S, 1e-6, 0));
    CHECK(close_rel((double)CTL_AGE_MARGIN, VEC_K_AGE_MARGIN, 1e-6, 0));
    CHECK(VEC_K_KI_SCALE_POWER == CTL_KI_SCALE_POWER);
}

/* Every case of tests/vectors/tactor-controller.json, replayed in order from a zero state. */
static void reference_vectors(void)
{
    double worst_v = 0.0;
    for (size_t c = 0; c < sizeof VEC_CASES / sizeof VEC_CASES[0]; c++) {
        const vec_case_t *vc = &VEC_CASES[c];
        ctl_gains_t g;
        CHECK(ctl_gains_from_params(&CTL_MODEL, vc->controller, vc->kp, vc->ki, &g));
        ctl_state_t s;
        ctl_reset(&s);
        /* eq 9/10 keep I (rad) as the voltage tau ki I / G */
        double integ_scale = vc->controller == CTL_EQ9 || vc->controller == CTL_EQ10
                                 ? VEC_K_TAU_S * (double)vc->ki * VEC_K_INV_GAIN_V_S_PER_RAD
                                 : 1.0;
        int bad = 0;
        for (size_t k = 0; k < vc->n && bad < 3; k++) {
            const vec_step_t *st = &vc->steps[k];
            CHECK(st->in[3] == VEC_K_DT_S);
            uint32_t age_2us = (uint32_t)lround(st->in[2] * 2e6);
            double v = from_ctl(ctl_step(&CTL_MODEL, &g, &s, to_ctl(st->in[0]), to_ctl(st->in[1]),
                                         age_2us));
            double integ = from_ctl(s.integ_v);
            double want_integ = st->out[1] * integ_scale;
            int ok = fabs(v - st->out[0]) <= TOL_V &&
                     close_rel(integ, want_integ, VEC_TOL_STATE_REL, TOL_STATE_ABS) &&
                     (s.hold ? 1.0 : 0.0) == st->out[2] &&
                     (vc->controller != CTL_SWITCH_HOLD ||
                      close_rel(from_ctl(s.omega_hat), st->out[3], VEC_TOL_STATE_REL,
                                TOL_STATE_ABS));
            CHECK_MSG(ok, "%s (%u marks) step %zu: V %.5f want %.5f, integ %.6f want %.6f, "
                      "hold %d want %.0f, omega_hat %.4f want %.4f",
                      vc->name, vc->marks, k, v, st->out[0], integ, want_integ, s.hold,
                      st->out[2], from_ctl(s.omega_hat), st->out[3]);
            bad += !ok;
            worst_v = fmax(worst_v, fabs(v - st->out[0]));
        }
    }
    printf("  reference vectors: largest drive difference %.2e V (tolerance %.0e V)\n", worst_v,
           TOL_V);
}

void test_control(void)
{
    model_matches_python();
    reference_vectors();
    open_loop_values();
    params_validation();
    closed_loop_steps();
}
