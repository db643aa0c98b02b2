/*
 * Cortex-M3 vector table and reset handler shared by both boards. Every external interrupt
 * goes through one dispatcher that reads its number from IPSR, so a board implements a single
 * board_irq_handler(irq) instead of a table of weak symbols.
 */
#include <stdint.h>

#include "board_config.h"
#include "cortex_m3.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;

void Reset_Handler(void);
void HardFault_Handler(void);

void Reset_Handler(void)
{
    uint32_t *src = &_sidata;
    for (uint32_t *dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (uint32_t *dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0u;
    }
    (void)main();
    board_fault();
}

void HardFault_Handler(void) { board_fault(); }

static void irq_dispatch(void)
{
    uint32_t ipsr;
    __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
    board_irq_handler(ipsr - 16u);
}

typedef void (*vector_t)(void);

__attribute__((section(".isr_vector"), used)) static const vector_t vectors[16 + BOARD_NUM_IRQ] = {
    [0] = (vector_t)(uintptr_t)&_estack,
    [1] = Reset_Handler,
    [2] = NMI_Handler,
    [3] = HardFault_Handler, /* MemManage, BusFault and UsageFault escalate to it */
    [4] = HardFault_Handler,
    [5] = HardFault_Handler,
    [6] = HardFault_Handler,
    [11] = HardFault_Handler, /* SVCall: unused */
    [14] = HardFault_Handler, /* PendSV: unused */
    [15] = SysTick_Handler,
    [16 ... 16 + BOARD_NUM_IRQ - 1] = irq_dispatch,
};
