/* COBS/CRC-16 frame receiver and encoder (see protocol.h for the format). */
#include <string.h>
#include "frame.h"
#include "crc.h"

uint16_t frame_crc(uint16_t crc, const uint8_t *data, uint16_t n)
{
    while (n--)
        crc = _crc_xmodem_update(crc, *data++);
    return crc;
}

void frame_rx_init(frame_rx_t *rx)
{
    rx->len = 0;
    rx->overflow = 0;
}

int8_t frame_decode(const uint8_t *enc, uint8_t n, frame_t *out)
{
    uint8_t raw[SYMFISH_RAW_MAX];
    uint8_t r = 0, i = 0;
    while (i < n) {
        uint8_t code = enc[i++];
        if (code == 0)
            return FRAME_BAD;
        uint8_t run = (uint8_t)(code - 1);
        if (run > n - i || r + run > SYMFISH_RAW_MAX)
            return FRAME_BAD;
        for (uint8_t k = 0; k < run; k++) {
            if (enc[i] == 0)
                return FRAME_BAD;
            raw[r++] = enc[i++];
        }
        if (code != 0xFF && i < n) {
            if (r >= SYMFISH_RAW_MAX)
                return FRAME_BAD;
            raw[r++] = 0;
        }
    }
    if (r < 5 || raw[2] != r - 5)
        return FRAME_BAD;
    uint16_t want = (uint16_t)(raw[r - 2] | ((uint16_t)raw[r - 1] << 8));
    if (frame_crc(SYMFISH_CRC_INIT, raw, (uint16_t)(r - 2)) != want)
        return FRAME_BAD;
    out->seq = raw[0];
    out->type = raw[1];
    out->len = raw[2];
    memcpy(out->payload, raw + 3, out->len);
    return FRAME_OK;
}

int8_t frame_rx_feed(frame_rx_t *rx, uint8_t byte, frame_t *out)
{
    if (byte != 0) {
        if (rx->len < sizeof rx->buf)
            rx->buf[rx->len++] = byte;
        else
            rx->overflow = 1;
        return FRAME_NONE;
    }
    uint8_t n = rx->len, over = rx->overflow;
    frame_rx_init(rx);
    if (n == 0 && !over)
        return FRAME_NONE;          /* idle delimiter: resynchronisation */
    if (over)
        return FRAME_BAD;
    return frame_decode(rx->buf, n, out);
}

_Static_assert(SYMFISH_RAW_MAX < 254u, "one COBS block per frame");

uint8_t frame_encode(uint8_t seq, uint8_t type, const uint8_t *payload,
                     uint8_t len, uint8_t *out)
{
    /* The raw frame is built at out + 2 and COBS-encoded in place: the byte
     * written at out[o] is never ahead of the raw byte read (o == 2 + i). */
    if (len > SYMFISH_MAX_PAYLOAD)
        len = SYMFISH_MAX_PAYLOAD;
    uint8_t *raw = out + 2;
    memmove(raw + 3, payload, len);
    raw[0] = seq;
    raw[1] = type;
    raw[2] = len;
    uint16_t crc = frame_crc(SYMFISH_CRC_INIT, raw, (uint16_t)(len + 3));
    raw[len + 3] = (uint8_t)crc;
    raw[len + 4] = (uint8_t)(crc >> 8);
    uint8_t n = (uint8_t)(len + 5), o = 2, code_at = 1, code = 1;
    out[0] = 0;                     /* leading delimiter */
    for (uint8_t i = 0; i < n; i++) {
        uint8_t b = raw[i];
        if (b == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = b;
            code++;                 /* < 0xFF: frames are shorter than 254 */
        }
    }
    out[code_at] = code;
    out[o++] = 0;
    return o;
}
