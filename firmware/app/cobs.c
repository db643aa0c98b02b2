#include "cobs.h"

size_t cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t out_cap)
{
    if (out_cap < COBS_MAX_ENCODED(len)) {
        return 0;
    }
    size_t code_at = 0; /* where the code byte of the current block goes */
    size_t o = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < len; i++) {
        if (in[i] == 0u) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
            continue;
        }
        out[o++] = in[i];
        code++;
        /* A full block of 254 data bytes ends without an implied zero; a new block starts only
         * if data follows (254 bytes encode as FF + 254 bytes, no trailing 01). */
        if (code == 0xFFu && i + 1u < len) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        }
    }
    out[code_at] = code;
    return o;
}

bool cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t out_cap, size_t *out_len)
{
    size_t i = 0;
    size_t o = 0;
    while (i < len) {
        uint8_t code = in[i++];
        if (code == 0u || (size_t)(code - 1u) > len - i) {
            return false;
        }
        for (uint8_t k = 1; k < code; k++) {
            if (in[i] == 0u || o >= out_cap) {
                return false;
            }
            out[o++] = in[i++];
        }
        /* A block shorter than 254 bytes implies a zero, except at the very end. */
        if (code != 0xFFu && i < len) {
            if (o >= out_cap) {
                return false;
            }
            out[o++] = 0u;
        }
    }
    *out_len = o;
    return true;
}
