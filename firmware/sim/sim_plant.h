/*
 * Simulated tactors for the QEMU board and the host tests: eq 3 of the paper with the
 * parameter set of build/gen/tactor_params.h, a half-bridge clamped to [0, V_supply] (0 V
 * shorts the motor, it does not coast), and an optical encoder stamping each mark in whole
 * microseconds, as tactile_hil/tactor/plant.py and encoder.py model them.
 *
 * Per SIM_SUBSTEPS substep the linear part with Coulomb friction of fixed sign is solved
 * exactly (exponential) and the gravity torque is held at its value at the substep start;
 * friction is Karnopp's, with the same 1 rad/s stick band as the Python plant.
 * Single precision: this runs on the emulated Cortex-M3 in soft-float, so it is built for
 * cost (one sine approximation per substep), not for the Python plant's accuracy; the PIL
 * test states the tolerance that follows.
 */
#ifndef SIM_PLANT_H
#define SIM_PLANT_H

#include <stdint.h>

#include "hal.h"

/* Two 500 us substeps: the plant costs about 60k soft-float instructions per period on the
 * emulated M3 (README, timing budget); linear interpolation of theta inside a substep places
 * an edge within a few us during a 5 V spin-up and well under 1 us at steady speed. */
#define SIM_SUBSTEPS 2u

typedef struct {
    float theta_rad; /* in [0, 2 pi) */
    float omega_rad_s;
    float volts;     /* drive held over the next period */
    hal_capture_t cap;
} sim_motor_t;

typedef struct {
    sim_motor_t motor[HAL_NUM_MOTORS];
    uint32_t period_start_us;
} sim_plant_t;

void sim_plant_init(sim_plant_t *p, uint32_t now_us);

/* Drive of one motor from the next period on, mV. */
void sim_plant_set_mv(sim_plant_t *p, unsigned motor, uint16_t mv);

/* Advances every motor by one 1 ms control period and records the encoder marks it passed. */
void sim_plant_run_period(sim_plant_t *p);

#endif
