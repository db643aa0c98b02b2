/* Rhythm scheduler: on/off cycles, phase kept across identical commands, restart on change. */
#include "check.h"
#include "rhythm.h"

static proto_cmd_all_t one(uint16_t freq, uint8_t on, uint8_t off)
{
    proto_cmd_all_t c = {0};
    c.tactor[0].freq_dhz = freq;
    c.tactor[0].on_10ms = on;
    c.tactor[0].off_10ms = off;
    return c;
}

void test_rhythm(void)
{
    rhythm_t r;
    rhythm_init(&r, 1000);
    CHECK(rhythm_freq_dhz(&r, 0, 1000) == 0);

    proto_cmd_all_t pulse = one(2500, 5, 15); /* 50 ms on, 150 ms off */
    rhythm_apply(&r, &pulse, 1000);
    CHECK(rhythm_freq_dhz(&r, 0, 1000) == 2500);
    CHECK(rhythm_freq_dhz(&r, 0, 1049) == 2500);
    CHECK(rhythm_freq_dhz(&r, 0, 1050) == 0);
    CHECK(rhythm_freq_dhz(&r, 0, 1199) == 0);
    CHECK(rhythm_freq_dhz(&r, 0, 1200) == 2500);
    CHECK(rhythm_freq_dhz(&r, 1, 1000) == 0); /* other tactors stay off */

    /* The same command every 20 ms keeps the phase, so the pulse ends at 1050 ms. */
    for (uint32_t t = 1020; t <= 1100; t += 20) {
        rhythm_apply(&r, &pulse, t);
    }
    CHECK(rhythm_freq_dhz(&r, 0, 1060) == 0);

    /* A new frequency alone applies at once, phase unchanged. */
    proto_cmd_all_t faster = one(3000, 5, 15);
    rhythm_apply(&r, &faster, 1210);
    CHECK(rhythm_freq_dhz(&r, 0, 1210) == 3000);
    CHECK(rhythm_freq_dhz(&r, 0, 1250) == 0);

    /* A change of on/off restarts the cycle at the start of an on-period. */
    proto_cmd_all_t alert = one(3000, 15, 5);
    rhythm_apply(&r, &alert, 1300);
    CHECK(rhythm_freq_dhz(&r, 0, 1300) == 3000);
    CHECK(rhythm_freq_dhz(&r, 0, 1449) == 3000);
    CHECK(rhythm_freq_dhz(&r, 0, 1450) == 0);
    CHECK(rhythm_freq_dhz(&r, 0, 1500) == 3000);

    /* off = 0 with on > 0 is continuous; on = 0 is off whatever the frequency. */
    proto_cmd_all_t cont = one(800, 1, 0);
    rhythm_apply(&r, &cont, 2000);
    CHECK(rhythm_freq_dhz(&r, 0, 2000 + 123456) == 800);
    proto_cmd_all_t off = one(800, 0, 10);
    rhythm_apply(&r, &off, 3000);
    CHECK(rhythm_freq_dhz(&r, 0, 3000) == 0);

    /* The phase survives the wrap of the ms counter. */
    rhythm_init(&r, 0);
    rhythm_apply(&r, &pulse, UINT32_MAX - 9u);
    CHECK(rhythm_freq_dhz(&r, 0, 30) == 2500);  /* 40 ms after the start */
    CHECK(rhythm_freq_dhz(&r, 0, 45) == 0);     /* 55 ms after the start */
}
