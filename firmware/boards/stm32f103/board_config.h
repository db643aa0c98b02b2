#ifndef BOARD_CONFIG_H
#define BOARD_CONFIG_H
#define BOARD_NUM_IRQ 64 /* STM32F103: 60 used (RM0008 table 63), rounded up */
/* 256 bytes: 22 ms of a 115200-baud line, and the main loop runs every 1 ms; on transmit,
 * 3 TELEM frames (a longer queue would only hold stale telemetry). */
#define BOARD_RX_RING_SIZE 256u
#define BOARD_TX_RING_SIZE 256u
#endif
