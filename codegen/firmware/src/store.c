/* The persisted table in EEPROM (see store.h for the record layout). */
#include <avr/eeprom.h>
#include "store.h"
#include "board.h"
#include "crc.h"

#define NJ BOARD_JOINTS
#define MARK_VALID 0xA5u
#define MARK_WRITING 0x00u
#define MARK_BLANK 0xFFu
#define EE(a) ((uint8_t *)(uintptr_t)(a))

static uint8_t state;
static const table_t *src;    /* the table being written: the active one */
static uint16_t pos, total, crc_run;

static uint16_t ee16(uint16_t a)
{
    return (uint16_t)(eeprom_read_byte(EE(a)) | ((uint16_t)eeprom_read_byte(EE(a + 1)) << 8));
}

/* CRC-16/XMODEM of EEPROM bytes [from, to). */
static uint16_t ee_crc(uint16_t from, uint16_t to)
{
    uint16_t crc = 0;
    for (uint16_t a = from; a < to; a++)
        crc = _crc_xmodem_update(crc, eeprom_read_byte(EE(a)));
    return crc;
}

/* Header fields, length, and the record CRC of a marked-valid record. */
static uint8_t check_record(uint16_t cap, uint16_t *values)
{
    uint8_t rate = eeprom_read_byte(EE(3));
    uint16_t length = ee16(4);
    if (eeprom_read_byte(EE(1)) != STORE_FORMAT)
        return STORE_BAD_VERSION;
    if (eeprom_read_byte(EE(2)) != NJ || rate < SYMFISH_RATE_MIN || rate > SYMFISH_RATE_MAX
        || length == 0 || length > cap / NJ)
        return STORE_BAD_SHAPE;
    *values = (uint16_t)(length * NJ);
    uint16_t end = (uint16_t)(STORE_HEADER_BYTES + 2u * *values);
    if (end + 2u > E2END + 1u || ee_crc(1, end) != ee16(end))
        return STORE_BAD_CRC;
    return STORE_VALID;
}

uint8_t store_load(uint16_t *buf, uint16_t cap, table_t *t)
{
    uint8_t mark = eeprom_read_byte(EE(0));
    uint16_t n = 0, crc = 0;
    if (mark == MARK_BLANK)
        return state = STORE_NONE;
    if (mark != MARK_VALID)
        return state = STORE_INCOMPLETE;
    if ((state = check_record(cap, &n)) != STORE_VALID)
        return state;
    for (uint16_t i = 0; i < n; i++) {
        uint16_t v = ee16((uint16_t)(STORE_HEADER_BYTES + 2u * i));
        uint8_t j = (uint8_t)(i % NJ);
        if (v < board_min_us[j] || v > board_max_us[j])
            return state = STORE_OUT_OF_LIMITS;
        buf[i] = v;
        crc = _crc_xmodem_update(crc, (uint8_t)v);
        crc = _crc_xmodem_update(crc, (uint8_t)(v >> 8));
    }
    if (crc != ee16(6))
        return state = STORE_BAD_CRC;
    t->data = buf;
    t->length = ee16(4);
    t->crc = crc;
    t->rate_hz = eeprom_read_byte(EE(3));
    t->source = SRC_PERSISTED;
    for (uint8_t j = 0; j < 3; j++) {
        uint16_t s = ee16((uint16_t)(8u + 2u * j));
        t->step_us[j] = s ? s : 1u;
    }
    return state;
}

uint16_t store_begin(void)
{
    const table_t *t = src = player_active();
    pos = 0;
    crc_run = 0;
    total = (uint16_t)STORE_BYTES(t->length * NJ);
    state = STORE_WRITING;
    return total;
}

/* Byte k of the record (k >= 1): header, values, then the record CRC. */
static uint8_t record_byte(uint16_t k)
{
    uint16_t v;
    if (k == 1)
        return STORE_FORMAT;
    if (k == 2)
        return NJ;
    if (k == 3)
        return src->rate_hz;
    if (k < 8)
        v = k < 6 ? src->length : src->crc;
    else if (k < STORE_HEADER_BYTES)
        v = src->step_us[(k - 8u) / 2u];
    else if (k < total - 2u)
        v = src->data[(k - STORE_HEADER_BYTES) / 2u];
    else
        v = crc_run;
    return (uint8_t)((k & 1u) ? v >> 8 : v);  /* even offsets hold the low byte */
}

void store_poll(void)
{
    if (state != STORE_WRITING || !eeprom_is_ready())
        return;
    if (pos == 0) {
        eeprom_write_byte(EE(0), MARK_WRITING);
    } else if (pos < total) {
        uint8_t b = record_byte(pos);
        if (pos < total - 2u)
            crc_run = _crc_xmodem_update(crc_run, b);
        eeprom_update_byte(EE(pos), b);
    } else if (pos == total) {
        /* everything written: read it back, then mark it valid */
        uint16_t end = (uint16_t)(total - 2u);
        if (ee_crc(1, end) != ee16(end) || ee16(6) != src->crc) {
            state = STORE_BAD_CRC;
            return;
        }
        eeprom_write_byte(EE(0), MARK_VALID);
    } else {                  /* the marker is written */
        state = STORE_VALID;
        player_mark_persisted(src->data);
        return;
    }
    pos++;
}

void store_forget(void)
{
    eeprom_write_byte(EE(0), MARK_BLANK);
    eeprom_busy_wait();   /* 3.3 ms, well within the watchdog */
    state = STORE_NONE;
}

uint8_t store_state(void) { return state; }
uint16_t store_written(void) { return pos < total ? pos : total; }
uint16_t store_total(void) { return total; }
uint16_t store_crc(void)
{
    if (state == STORE_WRITING)
        return src->crc;
    return state == STORE_VALID ? ee16(6) : 0u;
}
