/* Serial link request handlers: hello, begin-table, chunk, commit, start,
 * stop, set-single-setpoint, status, clear-reset, persist. Uploads go into
 * the RAM buffer that is not playing; chunks and commit check every step
 * between consecutive samples (and from the last back to the first) against
 * the upload's slew limit, commit checks the whole-table CRC and swaps it in
 * at a frame boundary, so a bad or interrupted upload leaves the old table
 * playing. */
#include <string.h>
#include <avr/pgmspace.h>
#include <avr/wdt.h>
#include "link.h"
#include "board.h"
#include "crc.h"
#include "player.h"
#include "store.h"
#include "uart.h"

#define NJ BOARD_JOINTS
#define UP_IDLE 0u
#define UP_RECEIVING 1u

static uint16_t ram[2][BOARD_RAM_VALUES];
static struct {
    uint8_t state, buf, rate;
    uint16_t length, crc, total, received;
    uint16_t step[NJ];
} up;
/* The last reply, as sent: a retried request is answered from it. Replies
 * are built in place, payload at reply + 5 (frame_encode's raw layout), so
 * no handler needs a second buffer on the stack. */
static uint8_t reply[SYMFISH_WIRE_MAX], reply_len, last_seq, last_type, have_last;
#define OUT (reply + 6)   /* ACK data, after the echoed request type */
static uint8_t reset_flags, flash_valid;
static uint16_t bad_frames;

static uint16_t get16(const uint8_t *p) { return (uint16_t)(p[0] | ((uint16_t)p[1] << 8)); }
static uint8_t *put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    return p + 2;
}

/* Encode the n payload bytes at reply + 5 and queue them (never blocks: the
 * main loop only hands over a frame when a whole reply fits the TX ring). */
static void finish(uint8_t seq, uint8_t type, uint8_t n)
{
    reply_len = frame_encode(seq, type, reply + 5, n, reply);
    uart_write(reply, reply_len);
}

/* ACK with the n data bytes the handler wrote at OUT. */
static void ack(const frame_t *f, uint8_t n)
{
    reply[5] = f->type;
    finish(f->seq, MSG_ACK, (uint8_t)(n + 1));
}

static void nak(uint8_t seq, uint8_t type, uint8_t reason, uint16_t detail)
{
    reply[5] = type;
    reply[6] = reason;
    put16(reply + 7, detail);
    finish(seq, MSG_NAK, 4);
}

static uint8_t in_limits(uint8_t j, uint16_t us)
{
    return us >= board_min_us[j] && us <= board_max_us[j];
}

/* Does going from a to b break joint j's slew limit of the upload? */
static uint8_t jumps(uint8_t j, uint16_t a, uint16_t b)
{
    return (uint16_t)(a > b ? a - b : b - a) > up.step[j];
}

uint16_t *link_buffer(uint8_t i)
{
    return ram[i];
}

static void on_hello(const frame_t *f)
{
    uint8_t *q = OUT;
    *q++ = SYMFISH_PROTO_VERSION;
    *q++ = SYMFISH_FW_MAJOR;
    *q++ = SYMFISH_FW_MINOR;
    *q++ = BOARD_MCU_ID;
    *q++ = NJ;
    q = put16(q, BOARD_RAM_VALUES / NJ);
    *q++ = flash_valid;
    for (uint8_t j = 0; j < NJ; j++) {
        q = put16(q, board_min_us[j]);
        q = put16(q, board_max_us[j]);
        q = put16(q, board_neutral_us[j]);
    }
    ack(f, (uint8_t)(q - OUT));
}

static void on_begin(const frame_t *f)
{
    const uint8_t *p = f->payload;
    uint16_t length = get16(p + 2);
    up.state = UP_IDLE;
    if (f->len < 6 || f->len != 6u + 2u * p[0])   /* a slew limit per joint */
        return nak(f->seq, f->type, R_BAD_LENGTH, f->len);
    if (store_state() == STORE_WRITING)   /* the table being persisted must stay */
        return nak(f->seq, f->type, R_BUSY, (uint16_t)(store_total() - store_written()));
    if (p[0] != NJ)
        return nak(f->seq, f->type, R_BAD_JOINTS, NJ);
    if (p[1] < SYMFISH_RATE_MIN || p[1] > SYMFISH_RATE_MAX)
        return nak(f->seq, f->type, R_BAD_RATE, p[1]);
    if (length == 0 || length > BOARD_RAM_VALUES / NJ)
        return nak(f->seq, f->type, R_TOO_BIG, BOARD_RAM_VALUES / NJ);
    for (uint8_t j = 0; j < NJ; j++)
        if ((up.step[j] = get16(p + 6 + 2 * j)) == 0)
            return nak(f->seq, f->type, R_BAD_STEP, j);
    const uint16_t *playing = player_active_data();
    up.buf = playing == ram[0] ? 1 : 0;
    up.rate = p[1];
    up.length = length;
    up.crc = get16(p + 4);
    up.total = (uint16_t)(length * NJ);
    up.received = 0;
    up.state = UP_RECEIVING;
    ack(f, 0);
}

static void on_chunk(const frame_t *f)
{
    uint16_t offset = get16(f->payload);
    uint8_t n = (uint8_t)((f->len - 2u) / 2u);
    if (f->len < 4 || (f->len & 1u))
        return nak(f->seq, f->type, R_BAD_LENGTH, f->len);
    if (up.state != UP_RECEIVING)
        return nak(f->seq, f->type, R_NO_UPLOAD, 0);
    if (offset != up.received || up.received + n > up.total)
        return nak(f->seq, f->type, R_BAD_OFFSET, up.received);
    for (uint8_t k = 0; k < n; k++) {
        uint16_t v = get16(f->payload + 2 + 2 * k), i = (uint16_t)(offset + k);
        uint8_t j = (uint8_t)(i % NJ);
        if (!in_limits(j, v) || (i >= NJ && jumps(j, ram[up.buf][i - NJ], v))) {
            up.state = UP_IDLE;   /* the whole upload is void */
            return nak(f->seq, f->type, in_limits(j, v) ? R_SLEW : R_OUT_OF_LIMITS, i);
        }
        ram[up.buf][i] = v;
    }
    up.received = (uint16_t)(up.received + n);
    put16(OUT, up.received);
    ack(f, 2);
}

static void on_commit(const frame_t *f)
{
    if (up.state != UP_RECEIVING)
        return nak(f->seq, f->type, R_NO_UPLOAD, 0);
    if (up.received != up.total)
        return nak(f->seq, f->type, R_INCOMPLETE, up.received);
    uint16_t crc = 0;
    for (uint16_t i = 0; i < up.total; i++) {
        crc = _crc_xmodem_update(crc, (uint8_t)ram[up.buf][i]);
        crc = _crc_xmodem_update(crc, (uint8_t)(ram[up.buf][i] >> 8));
    }
    up.state = UP_IDLE;
    if (crc != up.crc)
        return nak(f->seq, f->type, R_BAD_TABLE_CRC, crc);
    uint16_t last = (uint16_t)(up.total - NJ);
    table_t t = {ram[up.buf], up.length, crc, up.rate, SRC_RAM, {1, 1, 1}};
    for (uint8_t j = 0; j < NJ; j++) {
        if (jumps(j, ram[up.buf][last + j], ram[up.buf][j]))   /* the loop's wrap */
            return nak(f->seq, f->type, R_SLEW, (uint16_t)(last + j));
        t.step_us[j] = up.step[j];
    }
    player_swap(&t);
    put16(OUT, crc);
    ack(f, 2);
}

static void on_set(const frame_t *f)
{
    uint8_t j = f->payload[0];
    uint16_t us = get16(f->payload + 1), timeout_ms = get16(f->payload + 3);
    if (j >= NJ)
        return nak(f->seq, f->type, R_BAD_JOINT, j);
    if (!in_limits(j, us))
        return nak(f->seq, f->type, R_OUT_OF_LIMITS, us);
    if (timeout_ms == 0)
        return nak(f->seq, f->type, R_BAD_TIMEOUT, 0);
    player_set_manual(j, us, timeout_ms);
    ack(f, 0);
}

/* Write the active uploaded table to EEPROM, in the background; the host
 * polls STATUS for the progress and the result. */
static void on_persist(const frame_t *f)
{
    const table_t *t = player_active();   /* swaps happen only inside COMMIT */
    if (store_state() == STORE_WRITING)
        return nak(f->seq, f->type, R_BUSY, (uint16_t)(store_total() - store_written()));
    if (t->source != SRC_RAM && t->source != SRC_PERSISTED)
        return nak(f->seq, f->type, R_NO_TABLE, t->source);
    if (STORE_BYTES(t->length * NJ) > E2END + 1u)   /* never, for these buffers */
        return nak(f->seq, f->type, R_TOO_BIG, (uint16_t)(E2END + 1u));
    put16(OUT, store_begin());
    ack(f, 2);
}

static void on_status(const frame_t *f)
{
    player_status_t st;
    const table_t *t = player_active();   /* swaps happen only inside COMMIT */
    uint8_t *q = OUT;
    player_status(&st);
    *q++ = st.mode;
    *q++ = t->source;
    *q++ = NJ;
    *q++ = t->rate_hz;
    q = put16(q, t->length);
    q = put16(q, t->crc);
    q = put16(q, st.index);
    q = put16(q, (uint16_t)st.frames);
    q = put16(q, (uint16_t)(st.frames >> 16));
    *q++ = up.state;
    q = put16(q, up.received);
    q = put16(q, bad_frames);
    q = put16(q, uart_overruns);
    *q++ = reset_flags;
    q = put16(q, stack_free_bytes());
    *q++ = store_state();
    q = put16(q, store_crc());
    q = put16(q, store_written());
    q = put16(q, store_total());
    *q++ = st.ramping;
    *q++ = st.failsafe;
    for (uint8_t j = 0; j < NJ; j++)
        q = put16(q, t->step_us[j]);
    for (uint8_t j = 0; j < NJ; j++)
        q = put16(q, st.pulse_us[j]);
    ack(f, (uint8_t)(q - OUT));
}

/* Invalidate the persisted table. If it is the one playing, restart (the
 * watchdog, 15 ms after the ACK left the TX ring): the board comes up
 * stopped with the compiled table, as after any reset but a power-on. */
static void on_forget(const frame_t *f)
{
    if (store_state() == STORE_WRITING)
        return nak(f->seq, f->type, R_BUSY, (uint16_t)(store_total() - store_written()));
    uint8_t playing = player_active()->source == SRC_PERSISTED;
    store_forget();
    OUT[0] = playing;
    ack(f, 1);
    if (!playing)
        return;
    while (uart_tx_free() != SYMFISH_TX_RING - 1u)
        wdt_reset();
    wdt_enable(WDTO_15MS);
    for (;;)
        ;
}

/* The host has seen the reset: report the flags once more and clear them. */
static void on_clear_reset(const frame_t *f)
{
    OUT[0] = reset_flags;
    reset_flags = 0;
    ack(f, 1);
}

static const uint8_t want_len[] PROGMEM = {0, 0, 0xFF, 0xFF, 0, 0, 0, 5, 0, 0, 0, 0};

void link_handle(const frame_t *f)
{
    if (f->type == MSG_HELLO) {
        have_last = 0;         /* a new host session: no replay */
    } else if (have_last && f->seq == last_seq && f->type == last_type) {
        uart_write(reply, reply_len);   /* a retry: answer again, run once */
        return;
    }
    if (f->type < MSG_HELLO || f->type > MSG_FORGET)
        nak(f->seq, f->type, R_UNKNOWN_TYPE, 0);
    else if (pgm_read_byte(&want_len[f->type]) != 0xFF
             && f->len != pgm_read_byte(&want_len[f->type]))
        nak(f->seq, f->type, R_BAD_LENGTH, f->len);
    else if (f->type == MSG_HELLO)
        on_hello(f);
    else if (f->type == MSG_BEGIN)
        on_begin(f);
    else if (f->type == MSG_CHUNK)
        on_chunk(f);
    else if (f->type == MSG_COMMIT)
        on_commit(f);
    else if (f->type == MSG_START && player_active_data() == 0)
        nak(f->seq, f->type, R_NO_TABLE, 0);
    else if (f->type == MSG_START || f->type == MSG_STOP) {
        player_set_mode(f->type == MSG_START ? MODE_PLAYING : MODE_NEUTRAL);
        ack(f, 0);
    } else if (f->type == MSG_SET)
        on_set(f);
    else if (f->type == MSG_STATUS)
        on_status(f);
    else if (f->type == MSG_PERSIST)
        on_persist(f);
    else if (f->type == MSG_FORGET)
        on_forget(f);
    else
        on_clear_reset(f);
    last_seq = f->seq;
    last_type = f->type;
    have_last = 1;
}

void link_bad_frame(void)
{
    /* Own buffer: the cached reply must survive for a retried request. */
    uint8_t out[16];
    bad_frames++;
    uint8_t p[4] = {0, R_BAD_FRAME, (uint8_t)bad_frames, (uint8_t)(bad_frames >> 8)};
    uart_write(out, frame_encode(SYMFISH_SEQ_UNSOLICITED, MSG_NAK, p, 4, out));
}

void link_init(uint8_t mcusr, uint8_t flash_ok)
{
    reset_flags = (uint8_t)(mcusr | SYMFISH_RESET_UNSEEN);
    flash_valid = flash_ok;
}
