/* Request handlers of the serial link (one reply per valid frame). */
#ifndef SYMFISH_LINK_H
#define SYMFISH_LINK_H
#include <stdint.h>
#include "frame.h"
void link_init(uint8_t reset_flags, uint8_t flash_ok);
void link_handle(const frame_t *f);
void link_bad_frame(void);
/* Bytes of RAM the stack has never reached since boot (main.c). */
uint16_t stack_free_bytes(void);
#endif
