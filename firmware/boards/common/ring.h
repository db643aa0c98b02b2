/* Single-producer single-consumer byte ring between an interrupt handler and the main loop.
 * Indices run free and wrap; the size is a power of two so masking replaces a division, and
 * each side writes only its own index, so no lock is needed on a single core. The storage is
 * the caller's static array (no allocation), sized per use: see the boards. */
#ifndef RING_H
#define RING_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef struct {
    uint8_t *buf;
    uint32_t size; /* a power of two */
    volatile uint32_t head;    /* written by the producer */
    volatile uint32_t tail;    /* written by the consumer */
    volatile uint32_t dropped; /* bytes the producer found no room for */
} ring_t;

/* A ring over static storage: RING_INIT(array) for a uint8_t array of power-of-two length. */
#define RING_INIT(storage) {(storage), sizeof(storage), 0u, 0u, 0u}

bool ring_put(ring_t *r, uint8_t byte);                /* producer; false (and counted) if full */
bool ring_get(ring_t *r, uint8_t *byte);               /* consumer; false if empty */
size_t ring_free(const ring_t *r);
size_t ring_read(ring_t *r, uint8_t *out, size_t cap); /* consumer, many bytes */

#endif
