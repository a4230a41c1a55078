/* The compiled-in setpoint table and per-joint limits, from the exported
 * header (copied to the build directory as symfish_table.h). Build with
 * -DSYMFISH_NO_TABLE to keep the header's limits but no table: the board
 * then boots to neutral and waits for an upload. */
#include <stdint.h>
#include "board.h"

#if SYMFISH_TABLE_JOINTS < 1
#error "the table needs at least one joint"
#endif
#if SYMFISH_TABLE_JOINTS > BOARD_MAX_JOINTS
#error "more joints than Timer1 output-compare channels on this MCU (Uno: 2, Mega: 3)"
#endif
#if SYMFISH_TABLE_RATE_HZ < SYMFISH_RATE_MIN || SYMFISH_TABLE_RATE_HZ > SYMFISH_RATE_MAX
#error "table rate must be an integer in [40, 100] Hz (one sample per servo frame)"
#endif

const uint16_t *const board_min_us = symfish_min_us;
const uint16_t *const board_max_us = symfish_max_us;
const uint16_t *const board_neutral_us = symfish_neutral_us;

#ifdef SYMFISH_NO_TABLE
const uint16_t *const board_flash_table = 0;
const uint16_t board_flash_length = 0;
#else
const uint16_t *const board_flash_table = &symfish_table[0][0];
const uint16_t board_flash_length = SYMFISH_TABLE_LENGTH;
#endif
const uint16_t board_flash_crc = SYMFISH_TABLE_CRC16;
const uint8_t board_flash_rate = SYMFISH_TABLE_RATE_HZ;
