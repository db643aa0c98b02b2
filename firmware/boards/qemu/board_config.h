#ifndef BOARD_CONFIG_H
#define BOARD_CONFIG_H
#define BOARD_NUM_IRQ 48 /* mps2-an385 has 32, lm3s6965 43 */
/* Receive rings: QEMU delivers bytes without a line rate, and the PL011 (lm3s6965) without
 * backpressure either. After a host stall the main loop spends several ms catching the
 * simulated plant up while the UART interrupt keeps filling the ring: 256 bytes overflowed
 * under a doubled test load (one byte of a 2 kB burst lost); 4 kB holds 100 ms at the
 * 40 kB/s measured. Transmit rings stay at 256 bytes (3 TELEM frames): a longer queue would
 * only hold stale telemetry. */
#define BOARD_RX_RING_SIZE 4096u
#define BOARD_TX_RING_SIZE 256u
#endif
