/* Board description: MCU pins, UART registers, joint count and limits. */
#ifndef SYMFISH_BOARD_H
#define SYMFISH_BOARD_H
#include <stdint.h>
#include <avr/io.h>
#include "protocol.h"
#include "symfish_table.h"  /* only its macros are used outside table.c */

#define BOARD_JOINTS SYMFISH_TABLE_JOINTS

#if defined(__AVR_ATmega328P__)
/* Uno: OC1A = PB1 (D9), OC1B = PB2 (D10); Timer1 has two channels. */
#define BOARD_MCU_ID MCU_ID_ATMEGA328P
#define BOARD_MAX_JOINTS 2
#define BOARD_SERVO_DDR DDRB
#define BOARD_SERVO_MASK (_BV(PB1) | _BV(PB2))
#define BOARD_UART_RX_vect USART_RX_vect
#define BOARD_UART_UDRE_vect USART_UDRE_vect
#define BOARD_RAM_VALUES 200u   /* per RAM table buffer (two): 100 x 2 samples */
#elif defined(__AVR_ATmega2560__)
/* Mega: OC1A = PB5 (D11), OC1B = PB6 (D12), OC1C = PB7 (D13). */
#define BOARD_MCU_ID MCU_ID_ATMEGA2560
#define BOARD_MAX_JOINTS 3
#define BOARD_SERVO_DDR DDRB
#define BOARD_SERVO_MASK (_BV(PB5) | _BV(PB6) | _BV(PB7))
#define BOARD_UART_RX_vect USART0_RX_vect
#define BOARD_UART_UDRE_vect USART0_UDRE_vect
#define BOARD_RAM_VALUES 1500u  /* 2 x 750 or 3 x 500 samples per buffer */
#else
#error "symfish firmware supports atmega328p (Uno) and atmega2560 (Mega) only"
#endif

/* More joints than Timer1 channels: table.c stops the build with that reason
 * (and the Makefile refuses such a table before compiling anything); clamping
 * here keeps the other files from burying it under undefined-OCR1C errors. */
#if BOARD_JOINTS > BOARD_MAX_JOINTS
#undef BOARD_JOINTS
#define BOARD_JOINTS BOARD_MAX_JOINTS
#endif

#ifndef F_CPU
#error "F_CPU must be set (16000000UL)"
#endif

/* Per-joint pulse limits and neutral (µs) from the header; an upload can
 * never widen them. */
extern const uint16_t *const board_min_us;
extern const uint16_t *const board_max_us;
extern const uint16_t *const board_neutral_us;

/* The compiled-in table (flash); length 0 when built with SYMFISH_NO_TABLE. */
extern const uint16_t *const board_flash_table;
extern const uint16_t board_flash_length;
extern const uint16_t board_flash_crc;
extern const uint8_t board_flash_rate;

#endif
