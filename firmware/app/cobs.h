/* Consistent Overhead Byte Stuffing (Cheshire & Baker 1999): removes every 0x00 so that 0x00
 * only ever delimits frames (docs/protocol.md §1). */
#ifndef COBS_H
#define COBS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Largest encoding of len bytes: one code byte per started block of 254. */
#define COBS_MAX_ENCODED(len) ((len) + (len) / 254u + 1u)

/* Encodes len bytes into out (no delimiters). Returns the encoded length, or 0 if out_cap is
 * too small. */
size_t cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t out_cap);

/* Decodes one run (the bytes between two delimiters). Returns false on a malformed run (a zero
 * byte, or a code byte that points past the end) or if out_cap is too small. */
bool cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t out_cap, size_t *out_len);

#endif
