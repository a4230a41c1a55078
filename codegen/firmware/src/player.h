/* Servo setpoint player: Timer1 output-compare pulses, one pin per joint. */
#ifndef SYMFISH_PLAYER_H
#define SYMFISH_PLAYER_H
#include <stdint.h>

#define SRC_NONE 0u
#define SRC_FLASH 1u
#define SRC_RAM 2u

#define MODE_NEUTRAL 0u  /* every joint at its neutral pulse (safe) */
#define MODE_PLAYING 1u  /* the active table, one sample per frame */
#define MODE_MANUAL 2u   /* held set-single-setpoint values */

typedef struct {
    const uint16_t *data;  /* length x joints values, sample-major */
    uint16_t length;       /* samples */
    uint16_t crc;          /* CRC-16/XMODEM of the little-endian values */
    uint8_t rate_hz;       /* frame rate = sample rate (Hz) */
    uint8_t source;        /* SRC_* */
} table_t;

typedef struct {
    table_t active;
    uint8_t mode;
    uint16_t index;        /* sample the next frame plays */
    uint32_t frames;       /* frames started since boot */
    uint16_t pulse_us[4];  /* widths of the current frame (µs) */
} player_status_t;

void player_init(const table_t *boot, uint8_t mode);
/* Swap in a new table at the next frame boundary; returns after the swap. */
void player_swap(const table_t *t);
void player_set_mode(uint8_t mode);
void player_set_manual(uint8_t joint, uint16_t pulse_us);
void player_status(player_status_t *st);
const uint16_t *player_active_data(void);

#endif
