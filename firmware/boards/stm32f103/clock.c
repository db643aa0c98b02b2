#include "stm32f103.h"

/* 8 MHz HSE crystal x 9 = 72 MHz SYSCLK; AHB 72 MHz, APB1 36 MHz (its limit), APB2 72 MHz.
 * The timers on APB1 run at 2 x 36 = 72 MHz because APB1 is divided (RM0008 §7.2). */
void clock_init(void)
{
    RCC_CR |= 1u << 16; /* HSEON */
    while (!(RCC_CR & (1u << 17))) {
        /* HSERDY: without a crystal this never ends and the IWDG resets (it is started
         * before this), which is the right outcome for a board that cannot keep time. */
    }
    FLASH_ACR = 0x10u | 2u; /* prefetch on, 2 wait states for 48-72 MHz */
    RCC_CFGR = (7u << 18)   /* PLLMUL x9 */
               | (1u << 16) /* PLLSRC = HSE */
               | (4u << 8); /* PPRE1 = /2 */
    RCC_CR |= 1u << 24;     /* PLLON */
    while (!(RCC_CR & (1u << 25))) {
    }
    RCC_CFGR |= 2u; /* SW = PLL */
    while ((RCC_CFGR & 0xCu) != 0x8u) {
    }
}
