#include "rhythm.h"

#include <string.h>

void rhythm_init(rhythm_t *r, uint32_t now_ms)
{
    memset(r, 0, sizeof *r);
    for (unsigned i = 0; i < PROTO_NUM_TACTORS; i++) {
        r->tactor[i].cycle_start_ms = now_ms;
    }
}

void rhythm_apply(rhythm_t *r, const proto_cmd_all_t *cmd, uint32_t now_ms)
{
    for (unsigned i = 0; i < PROTO_NUM_TACTORS; i++) {
        rhythm_tactor_t *t = &r->tactor[i];
        const proto_tactor_t *c = &cmd->tactor[i];
        if (c->on_10ms != t->cmd.on_10ms || c->off_10ms != t->cmd.off_10ms) {
            t->cycle_start_ms = now_ms;
        }
        t->cmd = *c;
    }
}

uint16_t rhythm_freq_dhz(const rhythm_t *r, unsigned i, uint32_t now_ms)
{
    const rhythm_tactor_t *t = &r->tactor[i];
    if (t->cmd.freq_dhz == 0u || t->cmd.on_10ms == 0u) {
        return 0;
    }
    if (t->cmd.off_10ms == 0u) {
        return t->cmd.freq_dhz; /* continuous */
    }
    uint32_t on_ms = 10u * t->cmd.on_10ms;
    uint32_t period_ms = on_ms + 10u * t->cmd.off_10ms;
    /* Unsigned subtraction keeps the phase right across the 49.7-day wrap of the ms tick. */
    uint32_t phase_ms = (now_ms - t->cycle_start_ms) % period_ms;
    return phase_ms < on_ms ? t->cmd.freq_dhz : 0u;
}
