/* USART0 driver: interrupt-driven receive and transmit rings. Nothing here
 * waits on the line, except uart_write when the caller did not check
 * uart_tx_free first (it then feeds the watchdog while the ring drains). */
#include <avr/io.h>
#include <avr/interrupt.h>
#include <avr/wdt.h>
#include "uart.h"
#include "board.h"

#define RX_SIZE 128u                 /* powers of two */
#define TX_SIZE SYMFISH_TX_RING
static volatile uint8_t rx_buf[RX_SIZE], tx_buf[TX_SIZE];
static volatile uint8_t rx_head, rx_tail, tx_head, tx_tail;
volatile uint16_t uart_overruns;

ISR(BOARD_UART_RX_vect)
{
    uint8_t status = UCSR0A;
    uint8_t b = UDR0;
    uint8_t next = (uint8_t)((rx_head + 1u) & (RX_SIZE - 1u));
    if ((status & (_BV(DOR0) | _BV(FE0))) || next == rx_tail) {
        uart_overruns++;
        return;
    }
    rx_buf[rx_head] = b;
    rx_head = next;
}

ISR(BOARD_UART_UDRE_vect)
{
    if (tx_tail == tx_head) {
        UCSR0B &= (uint8_t)~_BV(UDRIE0);   /* ring empty: stop asking */
        return;
    }
    UDR0 = tx_buf[tx_tail];
    tx_tail = (uint8_t)((tx_tail + 1u) & (TX_SIZE - 1u));
}

void uart_init(void)
{
    /* simavr computes the baud rate when UBRR0L is written: set U2X0 and
     * the frame format first. 8N1. */
    UCSR0A = _BV(U2X0);
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
    UBRR0H = 0;
    UBRR0L = (uint8_t)(F_CPU / 8UL / 115200UL - 1UL);
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);
}

uint8_t uart_rx_pending(void)
{
    return rx_head != rx_tail;
}

int16_t uart_getc(void)
{
    if (rx_head == rx_tail)
        return -1;
    uint8_t b = rx_buf[rx_tail];
    rx_tail = (uint8_t)((rx_tail + 1u) & (RX_SIZE - 1u));
    return b;
}

uint8_t uart_tx_free(void)
{
    return (uint8_t)((tx_tail - tx_head - 1u) & (TX_SIZE - 1u));
}

void uart_write(const uint8_t *data, uint8_t n)
{
    while (n--) {
        uint8_t next = (uint8_t)((tx_head + 1u) & (TX_SIZE - 1u));
        while (next == tx_tail)     /* full: only if the caller skipped uart_tx_free */
            wdt_reset();
        tx_buf[tx_head] = *data++;
        tx_head = next;
        UCSR0B |= _BV(UDRIE0);      /* the ISR is the only one to clear it */
    }
}
