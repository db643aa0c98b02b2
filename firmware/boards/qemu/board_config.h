#ifndef BOARD_CONFIG_H
#define BOARD_CONFIG_H
#define BOARD_NUM_IRQ 32 /* mps2-an385 */
#endif
