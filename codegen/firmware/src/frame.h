/* COBS/CRC frame receiver and encoder; portable C (AVR and host). */
#ifndef SYMFISH_FRAME_H
#define SYMFISH_FRAME_H
#include <stdint.h>
#include "protocol.h"

typedef struct {
    uint8_t seq;
    uint8_t type;
    uint8_t len;                         /* payload bytes */
    uint8_t payload[SYMFISH_MAX_PAYLOAD];
} frame_t;

typedef struct {
    uint8_t buf[SYMFISH_ENC_MAX];
    uint8_t len;
    uint8_t overflow;
} frame_rx_t;

#define FRAME_NONE 0   /* need more bytes (or an empty frame was skipped) */
#define FRAME_OK 1     /* *out holds a valid frame */
#define FRAME_BAD -1   /* a delimited frame was malformed; it was dropped */

void frame_rx_init(frame_rx_t *rx);
/* Feed one received byte; returns FRAME_NONE, FRAME_OK or FRAME_BAD. */
int8_t frame_rx_feed(frame_rx_t *rx, uint8_t byte, frame_t *out);
/* Decode one COBS-encoded frame (without delimiters); FRAME_OK or FRAME_BAD. */
int8_t frame_decode(const uint8_t *enc, uint8_t n, frame_t *out);
/* Encode seq/type/payload into out (>= SYMFISH_WIRE_MAX bytes) as
 * 0x00 COBS(raw) 0x00; returns the byte count. payload may lie inside out
 * (e.g. at out + 5, where it ends up in the raw frame): no second buffer. */
uint8_t frame_encode(uint8_t seq, uint8_t type, const uint8_t *payload,
                     uint8_t len, uint8_t *out);
uint16_t frame_crc(uint16_t crc, const uint8_t *data, uint16_t n);

#endif
