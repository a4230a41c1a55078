/* USART0 driver: interrupt-driven receive ring, polled transmit. */
#include <avr/io.h>
#include <avr/interrupt.h>
#include "uart.h"
#include "board.h"

#define RX_SIZE 128u                 /* power of two */
static volatile uint8_t rx_buf[RX_SIZE];
static volatile uint8_t rx_head, rx_tail;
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

void uart_write(const uint8_t *data, uint8_t n)
{
    while (n--) {
        while (!(UCSR0A & _BV(UDRE0)))
            ;
        UDR0 = *data++;
    }
}
