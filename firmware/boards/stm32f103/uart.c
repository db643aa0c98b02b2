/*
 * The two protocol links, 115200 8N1, interrupt driven through byte rings (board_config.h):
 *   USART1 (PA9 TX, PA10 RX): the host, through a USB-UART bridge (CP2102 or FT232R class at
 *     3.3 V; the F103's own USB device is not used, so no USB stack is needed);
 *   USART3 (PB10 TX, PB11 RX): an XBee 802.15.4 module in transparent mode (AT), set to
 *     BD=7 (115200) to match.
 */
#include "board_config.h"
#include "hal.h"
#include "ring.h"
#include "stm32f103.h"

#define BAUD 115200u

static const uint32_t usart_base[HAL_LINK_COUNT] = {USART_BASE_1, USART_BASE_3};
static uint8_t rx_store[HAL_LINK_COUNT][BOARD_RX_RING_SIZE];
static uint8_t tx_store[HAL_LINK_COUNT][BOARD_TX_RING_SIZE];
static ring_t rx_ring[HAL_LINK_COUNT] = {RING_INIT(rx_store[0]), RING_INIT(rx_store[1])};
static ring_t tx_ring[HAL_LINK_COUNT] = {RING_INIT(tx_store[0]), RING_INIT(tx_store[1])};

void uart_init(void)
{
    RCC_APB2ENR |= 1u << 14; /* USART1 */
    RCC_APB1ENR |= 1u << 18; /* USART3 */
    /* BRR = f / baud (mantissa and 4-bit fraction together): 625 on APB2, 313 on APB1. */
    USART_BRR(USART_BASE_1) = (CPU_HZ + BAUD / 2u) / BAUD;
    USART_BRR(USART_BASE_3) = (APB1_HZ + BAUD / 2u) / BAUD;
    for (unsigned l = 0; l < HAL_LINK_COUNT; l++) {
        USART_CR1(usart_base[l]) = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE | USART_CR1_RXNEIE;
    }
    NVIC_IPR8(IRQ_USART1) = 0x40u;
    NVIC_IPR8(IRQ_USART3) = 0x40u;
    nvic_enable(IRQ_USART1);
    nvic_enable(IRQ_USART3);
}

void uart_irq(unsigned link)
{
    uint32_t b = usart_base[link];
    uint32_t sr = USART_SR(b);
    if (sr & (USART_SR_RXNE | 0x8u)) { /* RXNE or ORE: reading DR clears both */
        (void)ring_put(&rx_ring[link], (uint8_t)USART_DR(b));
    }
    if ((sr & USART_SR_TXE) && (USART_CR1(b) & USART_CR1_TXEIE)) {
        uint8_t byte;
        if (ring_get(&tx_ring[link], &byte)) {
            USART_DR(b) = byte;
        } else {
            USART_CR1(b) &= ~USART_CR1_TXEIE; /* ring empty: stop until the next write */
        }
    }
}

int uart_rx_waiting(void)
{
    return rx_ring[0].head != rx_ring[0].tail || rx_ring[1].head != rx_ring[1].tail;
}

size_t hal_link_read(hal_link_t link, uint8_t *buf, size_t cap)
{
    return ring_read(&rx_ring[link], buf, cap);
}

bool hal_link_write(hal_link_t link, const uint8_t *buf, size_t len)
{
    if (ring_free(&tx_ring[link]) < len) {
        return false; /* 6 ms of bytes already queued at 115200: drop the newest frame */
    }
    for (size_t i = 0; i < len; i++) {
        (void)ring_put(&tx_ring[link], buf[i]);
    }
    irq_disable();
    USART_CR1(usart_base[link]) |= USART_CR1_TXEIE; /* the TXE interrupt drains the ring */
    irq_enable();
    return true;
}
