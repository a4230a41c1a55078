/* USART0 at 115200 baud (U2X, UBRR 16: 117647 baud, +2.1 %); RX and TX by
 * ISR through 128-byte rings. */
#ifndef SYMFISH_UART_H
#define SYMFISH_UART_H
#include <stdint.h>
#define SYMFISH_TX_RING 128u   /* bytes of the transmit ring */
void uart_init(void);
/* Next received byte (0..255), or -1 when none is waiting. */
int16_t uart_getc(void);
uint8_t uart_rx_pending(void);
/* Bytes uart_write can queue now without waiting. */
uint8_t uart_tx_free(void);
/* Queue n bytes for sending; returns at once when uart_tx_free() >= n. */
void uart_write(const uint8_t *data, uint8_t n);
extern volatile uint16_t uart_overruns;
#endif
