#include "ring.h"

bool ring_put(ring_t *r, uint8_t byte)
{
    uint32_t head = r->head;
    if (head - r->tail >= r->size) {
        r->dropped++;
        return false;
    }
    r->buf[head & (r->size - 1u)] = byte;
    __asm__ volatile("dmb" ::: "memory"); /* the byte is stored before the index moves */
    r->head = head + 1u;
    return true;
}

bool ring_get(ring_t *r, uint8_t *byte)
{
    uint32_t tail = r->tail;
    if (tail == r->head) {
        return false;
    }
    *byte = r->buf[tail & (r->size - 1u)];
    __asm__ volatile("dmb" ::: "memory");
    r->tail = tail + 1u;
    return true;
}

size_t ring_free(const ring_t *r) { return r->size - (size_t)(r->head - r->tail); }

size_t ring_read(ring_t *r, uint8_t *out, size_t cap)
{
    size_t n = 0;
    while (n < cap && ring_get(r, &out[n])) {
        n++;
    }
    return n;
}
