/* The firmware's main loop: the only application code that calls the HAL. */
#ifndef APP_MAIN_H
#define APP_MAIN_H

#include <stdint.h>

/* Runs forever: reads the links, runs one control update per new millisecond, sends
 * telemetry, feeds the hardware watchdog, and sleeps until the next interrupt. */
void app_run(void);

/* Counters a debugger (or the QEMU tests' memory peek) can read; not on the wire. */
typedef struct {
    uint32_t loops;
    uint32_t missed_ticks;  /* control updates skipped because the loop was late */
    uint32_t telem_dropped; /* telemetry frames the TX ring had no room for */
} app_counters_t;

extern app_counters_t app_counters;

#endif
