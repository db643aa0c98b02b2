#include "speed_est.h"

uint32_t speed_pitch_us_q8(unsigned marks)
{
    /* 256 * 2 pi * 1e6 = 1608495438.6, rounded; divided by marks with rounding. */
    return (uint32_t)((1608495439u + marks / 2u) / marks);
}

speed_t speed_est(const hal_capture_t *cap, uint32_t now_us, uint32_t pitch_us_q8)
{
    speed_t s = {0, 0};
    if (cap->edges < 2u) {
        return s;
    }
    uint32_t silence_us = now_us - cap->last_edge_us;
    if (silence_us > SPEED_TIMEOUT_US) {
        return s;
    }
    uint32_t period_us = cap->last_edge_us - cap->prev_edge_us;
    uint32_t interval_us = period_us > silence_us ? period_us : silence_us;
    if (interval_us == 0u) {
        interval_us = 1u; /* two edges in one microsecond: the Python clamps the same way */
    }
    s.speed_q8 = (pitch_us_q8 + interval_us / 2u) / interval_us;
    if (s.speed_q8 != 0u) {
        s.age_2us = period_us >= silence_us ? 2u * silence_us + period_us : silence_us;
    }
    return s;
}
