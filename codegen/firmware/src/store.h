/* The persisted table: one record in EEPROM, written in the background.
 *
 * Layout (bytes, little-endian): 0 marker (0xA5 valid, 0x00 being written,
 * 0xFF blank), 1 format (STORE_FORMAT), 2 joints, 3 rate Hz, 4 length u16,
 * 6 table CRC u16, 8 step_us u16 x 3, 14 values u16 x length x joints,
 * then a record CRC-16/XMODEM over bytes 1 .. end of the values. The marker
 * goes to 0x00 before anything else is written and to 0xA5 only after the
 * whole record and its CRC were written and read back, so a power loss at
 * any point leaves no valid record, never half a table. */
#ifndef SYMFISH_STORE_H
#define SYMFISH_STORE_H
#include <stdint.h>
#include "player.h"

#define STORE_HEADER_BYTES 14u
#define STORE_BYTES(values) (STORE_HEADER_BYTES + 2u * (values) + 2u)

/* At boot: check the record and copy a valid one into buf (cap values);
 * returns STORE_* and fills *t (source SRC_PERSISTED) when valid. */
uint8_t store_load(uint16_t *buf, uint16_t cap, table_t *t);
/* Start writing the active table (no COMMIT may swap it until the write is
 * done: BEGIN is refused meanwhile); returns the record's size in bytes. */
uint16_t store_begin(void);
/* One main-loop step: writes at most one byte, only when the EEPROM is
 * ready (never waits, ~3.3 ms per byte). */
void store_poll(void);
/* Invalidate the record (marker back to blank); waits for that one byte. */
void store_forget(void);
uint8_t store_state(void);
uint16_t store_written(void);  /* bytes of the record written so far */
uint16_t store_total(void);    /* bytes of the record being (or last) written */
uint16_t store_crc(void);      /* table CRC of the valid or written record */
#endif
