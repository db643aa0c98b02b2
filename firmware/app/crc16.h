/* CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, not reflected, no final xor): docs/protocol.md §1. */
#ifndef CRC16_H
#define CRC16_H

#include <stddef.h>
#include <stdint.h>

uint16_t crc16_ccitt_false(const uint8_t *data, size_t len);

#endif
