#ifndef BOARD_CONFIG_H
#define BOARD_CONFIG_H
#define BOARD_NUM_IRQ 64 /* STM32F103: 60 used (RM0008 table 63), rounded up */
#endif
