#include "supervisor.h"

void sup_init(supervisor_t *s, uint32_t now_ms, uint16_t lost_warn_ms)
{
    s->armed = false;
    s->tripped = false;
    s->trip_count = 0;
    s->lost_warn_ms = lost_warn_ms;
    s->last_feed_ms = now_ms;
}

void sup_feed(supervisor_t *s, uint32_t now_ms) { s->last_feed_ms = now_ms; }

bool sup_arm(supervisor_t *s, bool arm, uint16_t token)
{
    if (!arm) {
        s->armed = false;
        return true;
    }
    if (token != s->trip_count) {
        return false;
    }
    s->armed = true;
    s->tripped = false;
    return true;
}

sup_outputs_t sup_update(supervisor_t *s, uint32_t now_ms)
{
    if (!s->armed) {
        return SUP_OUTPUTS_OFF;
    }
    uint32_t silent_ms = now_ms - s->last_feed_ms;
    if (silent_ms >= SUP_TRIP_MS) {
        s->armed = false;
        s->tripped = true;
        s->trip_count++;
        return SUP_OUTPUTS_OFF;
    }
    if (s->lost_warn_ms != 0u && silent_ms >= s->lost_warn_ms) {
        return SUP_OUTPUTS_LOST;
    }
    return SUP_OUTPUTS_COMMANDED;
}
