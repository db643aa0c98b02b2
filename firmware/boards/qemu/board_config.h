#ifndef BOARD_CONFIG_H
#define BOARD_CONFIG_H
#define BOARD_NUM_IRQ 48 /* mps2-an385 has 32, lm3s6965 43 */
#endif
