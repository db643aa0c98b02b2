/* The few Cortex-M3 core registers both boards use (ARMv7-M ARM, B3): no CMSIS needed. */
#ifndef CORTEX_M3_H
#define CORTEX_M3_H

#include <stdint.h>

#define REG32(addr) (*(volatile uint32_t *)(addr))

#define SYST_CSR REG32(0xE000E010u)
#define SYST_RVR REG32(0xE000E014u)
#define SYST_CVR REG32(0xE000E018u)
#define SYST_CSR_ENABLE 1u
#define SYST_CSR_TICKINT 2u
#define SYST_CSR_CLKSOURCE 4u /* core clock */
#define SYST_CSR_COUNTFLAG (1u << 16)

#define NVIC_ISER(n) REG32(0xE000E100u + 4u * (n))
#define NVIC_IPR8(irq) (*(volatile uint8_t *)(0xE000E400u + (irq)))
#define SCB_ICSR REG32(0xE000ED04u)
#define SCB_ICSR_PENDSTSET (1u << 26)
#define SCB_SHPR3 REG32(0xE000ED20u) /* SysTick priority in bits 31:24 */

static inline void nvic_enable(unsigned irq) { NVIC_ISER(irq / 32u) = 1u << (irq % 32u); }
static inline void irq_disable(void) { __asm__ volatile("cpsid i" ::: "memory"); }
static inline void irq_enable(void) { __asm__ volatile("cpsie i" ::: "memory"); }
static inline void wait_for_interrupt(void) { __asm__ volatile("wfi"); }

/* The board's handlers, placed in the vector table by startup.c. */
void SysTick_Handler(void);
void NMI_Handler(void);
void board_irq_handler(unsigned irq);
/* A fault or a return from main: the board decides (outputs off and wait for the watchdog on
 * the STM32; a semihosting exit on QEMU so that the run ends visibly). */
void board_fault(void);

/* Board entry after .data/.bss are set up. */
int main(void);

#endif
