/* Request handlers of the serial link (one reply per frame, queued on the
 * TX ring: call only when uart_tx_free() >= SYMFISH_WIRE_MAX). */
#ifndef SYMFISH_LINK_H
#define SYMFISH_LINK_H
#include <stdint.h>
#include "frame.h"
/* mcusr: the reset cause at boot, reported in STATUS until CLEAR_RESET. */
void link_init(uint8_t mcusr, uint8_t flash_ok);
void link_handle(const frame_t *f);
void link_bad_frame(void);
/* RAM table buffer i (0 or 1) of BOARD_RAM_VALUES values. */
uint16_t *link_buffer(uint8_t i);
/* Bytes of RAM the stack has never reached since boot (main.c). */
uint16_t stack_free_bytes(void);
#endif
