/*
 * Motor speed from the encoder captures, as tactile_hil/tactor/encoder.py (Encoder.read)
 * defines it for the firmware. With P the time between the two newest edges and silence the
 * time since the newest:
 *     omega = (2 pi / marks) / max(P, silence, 1 us)
 * (no edge for longer than the last period means the motor is at most that fast: the timeout
 * bound); omega = 0 before the second edge or when silence > SPEED_TIMEOUT_US. The age of the
 * speed (from the middle of the interval it averages) is silence + P/2 for a period
 * measurement, silence/2 for the timeout bound, 0 when the speed reads 0.
 * Integer only: one UDIV on the Cortex-M3.
 */
#ifndef SPEED_EST_H
#define SPEED_EST_H

#include <stdint.h>

#include "hal.h"

/* The same 100 ms of silence flags a driven tactor faulty (docs/protocol.md §2). */
#define SPEED_TIMEOUT_US 100000u

/* Speeds in 1/256 rad/s: 1/256 rad/s is 0.26 mV of the switch-hold deadbeat voltage, and
 * 256 * 2pi * 1e6 still fits 32 bits with one mark per revolution. */
#define SPEED_Q8_ONE 256u

typedef struct {
    uint32_t speed_q8; /* 1/256 rad/s */
    uint32_t age_2us;  /* age of the speed in half microseconds (P/2 is exact) */
} speed_t;

/* pitch_us_q8 = 256 * (2 pi / marks) * 1e6: one mark's angle times 1e6, in 1/256 rad. */
uint32_t speed_pitch_us_q8(unsigned marks);

/* Speed and its age at now_us. */
speed_t speed_est(const hal_capture_t *cap, uint32_t now_us, uint32_t pitch_us_q8);

#endif
