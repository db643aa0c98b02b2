/*
 * Runs the host unit tests (firmware/tests, unchanged; test_main.c is built with
 * -Dmain=test_main) on the emulated Cortex-M3: the same checks under the target's ABI,
 * soft-float library and 64-bit division helpers. Output and the exit status go through
 * newlib's semihosting (rdimon), so QEMU exits with the tests' verdict.
 */
#include <stdlib.h>

#include "cortex_m3.h"
#include "semihost.h"

int test_main(void);
void initialise_monitor_handles(void);

int main(void)
{
    initialise_monitor_handles();
    exit(test_main()); /* newlib's exit() ends QEMU through SYS_EXIT_EXTENDED */
}

void SysTick_Handler(void) {}
void NMI_Handler(void) {}
void board_irq_handler(unsigned irq) { (void)irq; }
void board_fault(void) { semihost_exit(70u); }
