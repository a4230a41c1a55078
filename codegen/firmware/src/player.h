/* Servo setpoint player: Timer1 output-compare pulses, one pin per joint. */
#ifndef SYMFISH_PLAYER_H
#define SYMFISH_PLAYER_H
#include <stdint.h>

#define SRC_NONE 0u
#define SRC_FLASH 1u
#define SRC_RAM 2u
#define SRC_PERSISTED 3u  /* in RAM, the same as the EEPROM's valid record */

#define MODE_NEUTRAL 0u  /* every joint at its neutral pulse (safe) */
#define MODE_PLAYING 1u  /* the active table, one sample per frame */
#define MODE_MANUAL 2u   /* held set-single-setpoint values */

typedef struct {
    const uint16_t *data;  /* length x joints values, sample-major */
    uint16_t length;       /* samples */
    uint16_t crc;          /* CRC-16/XMODEM of the little-endian values */
    uint8_t rate_hz;       /* frame rate = sample rate (Hz) */
    uint8_t source;        /* SRC_* */
    uint16_t step_us[3];   /* largest change of each joint's pulse per frame (µs) */
} table_t;

typedef struct {
    uint8_t mode;
    uint16_t index;        /* sample the next frame plays */
    uint32_t frames;       /* frames started since boot */
    uint16_t pulse_us[4];  /* widths of the current frame (µs) */
    uint8_t ramping;       /* playing, but still moving to the table's first sample */
    uint8_t failsafe;      /* bit j: joint j's SET went stale and returned to neutral */
} player_status_t;

void player_init(const table_t *boot, uint8_t mode);
/* Swap in *t at the next frame boundary; returns after the swap. */
void player_swap(const table_t *t);
void player_set_mode(uint8_t mode);
/* Hold joint at pulse_us; it returns to neutral (within the slew limit)
 * when no SET refreshes it for timeout_ms (> 0). Entering manual mode
 * holds every joint at its present pulse under the same timeout. */
void player_set_manual(uint8_t joint, uint16_t pulse_us, uint16_t timeout_ms);
/* The playing table (changes only in player_swap, i.e. on a COMMIT). */
const table_t *player_active(void);
/* The table at data is now also the valid EEPROM record. */
void player_mark_persisted(const uint16_t *data);
void player_status(player_status_t *st);
const uint16_t *player_active_data(void);

#endif
