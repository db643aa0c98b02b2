/*
 * QEMU mps2-an385 board: the HAL on the machine's CMSDK peripherals, with the 16 motors and
 * encoders simulated (sim/sim_plant.c) because QEMU models no PWM or capture hardware.
 *   UART0 (0x40004000, IRQ 0 RX / 1 TX): host link, the first -serial of the QEMU command
 *   UART1 (0x40005000, IRQ 2 RX / 3 TX): XBee link, the second -serial (null if not given)
 *   SysTick at 1 kHz from the 25 MHz core clock: time; the plant catches up to it
 *   in hal_encoder_snapshot
 *   CMSDK watchdog (0x40008000): NMI after 0.5 s without a kick, reset after 1 s; with
 *   -no-reboot the reset ends QEMU, so a hung firmware cannot pass a test by staying silent.
 * Why mps2-an385: see firmware/README.md (QEMU machine choice).
 */
#include <stdbool.h>

#include "cortex_m3.h"
#include "hal.h"
#include "ring.h"
#include "semihost.h"
#include "sim_plant.h"
#include "tactor_params.h"

#define CPU_HZ 25000000u

/* CMSDK APB UART (ARM DDI 0479, 4.3) */
#define UART_BASE(n) (0x40004000u + 0x1000u * (n))
#define UART_DATA(n) REG32(UART_BASE(n) + 0x00u)
#define UART_STATE(n) REG32(UART_BASE(n) + 0x04u)
#define UART_CTRL(n) REG32(UART_BASE(n) + 0x08u)
#define UART_INT(n) REG32(UART_BASE(n) + 0x0Cu) /* INTSTATUS read, INTCLEAR write */
#define UART_BAUDDIV(n) REG32(UART_BASE(n) + 0x10u)
#define UART_STATE_TXFULL 1u
#define UART_STATE_RXFULL 2u
#define UART_CTRL_TXEN 1u
#define UART_CTRL_RXEN 2u
#define UART_CTRL_TXINT 4u
#define UART_CTRL_RXINT 8u
#define UART_INT_TX 1u
#define UART_INT_RX 2u

/* CMSDK APB watchdog (ARM DDI 0479, 4.6) */
#define WDOG_LOAD REG32(0x40008000u)
#define WDOG_CTRL REG32(0x40008008u)
#define WDOG_INTCLR REG32(0x4000800Cu)
#define WDOG_LOCK REG32(0x40008C00u)
#define WDOG_UNLOCK_KEY 0x1ACCE551u

static ring_t rx_ring[HAL_LINK_COUNT];
static ring_t tx_ring[HAL_LINK_COUNT];
static volatile uint32_t ticks_ms;
static sim_plant_t plant;

static void uart_init(unsigned n)
{
    /* QEMU ignores the baud rate but warns below 16; 25 MHz / 217 = 115200 on real silicon. */
    UART_BAUDDIV(n) = CPU_HZ / 115200u;
    UART_CTRL(n) = UART_CTRL_TXEN | UART_CTRL_RXEN | UART_CTRL_TXINT | UART_CTRL_RXINT;
    nvic_enable(2u * n);      /* RX */
    nvic_enable(2u * n + 1u); /* TX */
}

/* Moves queued bytes into the 1-byte TX buffer; from the TX interrupt, or from the main loop
 * with interrupts masked (the ring has one consumer at a time). */
static void uart_tx_pump(unsigned n)
{
    uint8_t byte;
    while (!(UART_STATE(n) & UART_STATE_TXFULL) && ring_get(&tx_ring[n], &byte)) {
        UART_DATA(n) = byte;
    }
}

void board_irq_handler(unsigned irq)
{
    unsigned n = irq / 2u;
    if (n >= HAL_LINK_COUNT) {
        return;
    }
    if ((irq & 1u) == 0u) {
        /* Clear first, then drain: a byte landing after the last read raises a new edge
         * (firmware-pil.md §4.1 found the reverse order stalls RX on a FIFO UART). */
        UART_INT(n) = UART_INT_RX;
        while (UART_STATE(n) & UART_STATE_RXFULL) {
            (void)ring_put(&rx_ring[n], (uint8_t)UART_DATA(n));
        }
    } else {
        UART_INT(n) = UART_INT_TX;
        uart_tx_pump(n);
    }
}

void SysTick_Handler(void) { ticks_ms++; }

void NMI_Handler(void)
{
    /* Watchdog first stage: the main loop missed 0.5 s of kicks. The motors are simulated,
     * so there is nothing to switch off; the second stage resets. */
}

void board_fault(void) { semihost_exit(70u); /* EX_SOFTWARE: ends the QEMU run visibly */ }

uint32_t hal_now_ms(void) { return ticks_ms; }

void hal_idle(uint32_t seen_ms)
{
    /* Not the cpsid / check / wfi / cpsie of the STM32 board: QEMU 7.2 does not wake a wfi for
     * an interrupt that PRIMASK masks (measured: the loop saw ticks up to 999 us late, and the
     * switch-hold loop oscillated). Unmasked, an interrupt between the check and the wfi would
     * cost one tick, but QEMU takes interrupts only between translation blocks and the wfi
     * ends this one, so the window does not exist on this machine. */
    bool waiting = rx_ring[0].head != rx_ring[0].tail || rx_ring[1].head != rx_ring[1].tail;
    if (!waiting && ticks_ms == seen_ms) {
        wait_for_interrupt();
    }
}

size_t hal_link_read(hal_link_t link, uint8_t *buf, size_t cap)
{
    return ring_read(&rx_ring[link], buf, cap);
}

bool hal_link_write(hal_link_t link, const uint8_t *buf, size_t len)
{
    if (ring_free(&tx_ring[link]) < len) {
        return false;
    }
    for (size_t i = 0; i < len; i++) {
        (void)ring_put(&tx_ring[link], buf[i]);
    }
    irq_disable();
    uart_tx_pump(link);
    irq_enable();
    return true;
}

void hal_motor_set_mv(unsigned motor, uint16_t mv) { sim_plant_set_mv(&plant, motor, mv); }

unsigned hal_encoder_marks(void) { return TACTOR_MARKS_PER_REV; }

/* The simulated world advances here, in the main loop, up to the tick count: one plant
 * period per elapsed ms at the drive set after the previous update (speed read at k, drive
 * from k, plant [k, k+1), as TactorBank does). Doing it in the SysTick handler instead let a
 * late tick (QEMU wakes the vCPU up to ~1 ms late on a loaded host) land between the reads
 * and the drive writes of one update. The capture timebase is the plant's own clock: SysTick's
 * counter is host wall time, and a "now" taken from it aged every stamp by the wake-up delay,
 * which made the switch-hold loop oscillate between 400 and 1000 rad/s. */
void hal_encoder_snapshot(hal_capture_t caps[HAL_NUM_MOTORS], uint32_t *now_us)
{
    uint32_t until_us = ticks_ms * 1000u;
    while ((int32_t)(until_us - plant.period_start_us) > 0) {
        sim_plant_run_period(&plant);
    }
    for (unsigned i = 0; i < HAL_NUM_MOTORS; i++) {
        caps[i] = plant.motor[i].cap;
    }
    *now_us = plant.period_start_us;
}

void hal_watchdog_kick(void)
{
    /* While locked the watchdog ignores every write, the kick included. */
    WDOG_LOCK = WDOG_UNLOCK_KEY;
    WDOG_INTCLR = 1u; /* clears the interrupt and reloads the counter */
    WDOG_LOCK = 0u;
}

static void watchdog_init(void)
{
    WDOG_LOCK = WDOG_UNLOCK_KEY;
    WDOG_LOAD = CPU_HZ / 2u; /* 0.5 s to the NMI, as long again to the reset */
    WDOG_CTRL = 3u;          /* INTEN | RESEN */
    WDOG_LOCK = 0u;
}

#include "app_main.h"

int main(void)
{
    sim_plant_init(&plant, 0);
    uart_init(HAL_LINK_HOST);
    uart_init(HAL_LINK_XBEE);
    SYST_RVR = CPU_HZ / 1000u - 1u;
    SYST_CVR = 0u;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_TICKINT | SYST_CSR_CLKSOURCE;
    watchdog_init();
    app_run();
    return 0;
}
