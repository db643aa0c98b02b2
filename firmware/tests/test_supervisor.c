/* Arming with the token and the two-stage watchdog, in the supervisor's own time. */
#include "check.h"
#include "supervisor.h"

void test_supervisor(void)
{
    supervisor_t s;
    sup_init(&s, 0, 100);
    CHECK(!s.armed && !s.tripped && s.trip_count == 0);
    CHECK(sup_update(&s, 10) == SUP_OUTPUTS_OFF);
    CHECK(!sup_arm(&s, true, 1)); /* wrong token */
    CHECK(!s.armed);
    CHECK(sup_arm(&s, true, 0));
    sup_feed(&s, 1000);

    CHECK(sup_update(&s, 1099) == SUP_OUTPUTS_COMMANDED);
    CHECK(sup_update(&s, 1100) == SUP_OUTPUTS_LOST); /* first stage at lost_warn_ms */
    sup_feed(&s, 1150);                              /* the host comes back in time */
    CHECK(sup_update(&s, 1151) == SUP_OUTPUTS_COMMANDED);

    CHECK(sup_update(&s, 1399) == SUP_OUTPUTS_LOST);
    CHECK(sup_update(&s, 1400) == SUP_OUTPUTS_OFF);  /* 250 ms of silence */
    CHECK(s.tripped && !s.armed && s.trip_count == 1);

    /* Latched: new frames feed the watchdog but do not re-arm; the old token is refused. */
    sup_feed(&s, 1500);
    CHECK(sup_update(&s, 1501) == SUP_OUTPUTS_OFF);
    CHECK(!sup_arm(&s, true, 0));
    CHECK(s.tripped);
    CHECK(sup_arm(&s, true, 1));
    CHECK(s.armed && !s.tripped);
    CHECK(sup_update(&s, 1502) == SUP_OUTPUTS_COMMANDED);

    /* Disarm works with any token; a disarmed unit never trips. */
    CHECK(sup_arm(&s, false, 999));
    CHECK(sup_update(&s, 100000) == SUP_OUTPUTS_OFF);
    CHECK(s.trip_count == 1 && !s.tripped);

    /* lost_warn_ms = 0 disables the first stage only. */
    sup_init(&s, 0, 0);
    CHECK(sup_arm(&s, true, 0));
    CHECK(sup_update(&s, 249) == SUP_OUTPUTS_COMMANDED);
    CHECK(sup_update(&s, 250) == SUP_OUTPUTS_OFF);

    /* Silence measured across the wrap of the ms counter. */
    sup_init(&s, UINT32_MAX - 100u, 100);
    CHECK(sup_arm(&s, true, 0));
    CHECK(sup_update(&s, 148) == SUP_OUTPUTS_LOST);
    CHECK(sup_update(&s, 149) == SUP_OUTPUTS_OFF);
}
