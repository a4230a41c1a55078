/* Servo pulses from Timer1 in NORMAL mode with the OC1x outputs in TOGGLE
 * mode: each compare ISR re-arms its channel by advancing OCR1x to the next
 * edge. Edges are made by the timer hardware, so ISR latency (UART, main
 * loop) never moves them: no jitter. Timer clock F_CPU/8 = 2 MHz (0.5 µs).
 * Channel j rises STAGGER_US * j after channel 0, and STAGGER_US is the
 * longest pulse the firmware plays (SYMFISH_PULSE_MAX_US), so pulses never overlap
 * (and the servos' inrush currents are spread); channel 0's rising edge is
 * the frame boundary where the next sample is latched and tables swap.
 * Frame period = 1 / table rate (40..100 Hz; 50 Hz when no table).
 * Slew: no joint's pulse changes by more than the active table's step_us per
 * frame, whatever the target (table sample, SET, neutral): START and a swap
 * while playing hold the table at its first sample until every joint got
 * there (a ramp), then play it. SET setpoints older than their timeout go
 * back to neutral (failsafe); table playback has no timeout.
 */
#include <avr/io.h>
#include <avr/interrupt.h>
#include <avr/pgmspace.h>
#include <avr/wdt.h>
#include <util/atomic.h>
#include "player.h"
#include "board.h"

#define TICKS_PER_US (F_CPU / 8000000UL)
#define STAGGER_US SYMFISH_PULSE_MAX_US
#define NJ BOARD_JOINTS

static table_t active;
static const table_t *pending;   /* the caller's, while player_swap waits */
static uint16_t pending_period;
static volatile uint8_t swap_pending;
static volatile uint8_t mode;
static volatile uint16_t index_;
static volatile uint32_t frames;
static volatile uint8_t ramping, failsafe;
static uint16_t manual_us[NJ], set_stamp[NJ], set_timeout[NJ];
static uint16_t current_us[NJ];
static uint16_t width_ticks[NJ];
static uint16_t rise_at[NJ];
static uint8_t is_high[NJ];
static uint16_t period_ticks = (uint16_t)(F_CPU / 8UL / 50UL);

static uint16_t sample(uint16_t i, uint8_t j)
{
    const uint16_t *p = active.data + (uint16_t)(i * NJ + j);
    return active.source == SRC_FLASH ? pgm_read_word(p) : *p;
}

/* from moved towards to by at most step. */
static uint16_t slew(uint16_t from, uint16_t to, uint16_t step)
{
    if (to > from)
        return (uint16_t)(to - from > step ? from + step : to);
    return (uint16_t)(from - to > step ? from - step : to);
}

/* Where joint j should go this frame: table sample, held SET or neutral. */
static uint16_t target(uint8_t j, uint16_t now)
{
    if (mode == MODE_PLAYING)
        return sample(index_, j);
    if (mode == MODE_MANUAL) {
        if ((uint16_t)(now - set_stamp[j]) >= set_timeout[j])
            failsafe |= (uint8_t)(1u << j);
        if (!(failsafe & (1u << j)))
            return manual_us[j];
    }
    return board_neutral_us[j];
}

static void frame_tick(void)
{
    if (swap_pending) {
        active = *pending;
        period_ticks = pending_period;
        index_ = 0;
        swap_pending = 0;
        ramping = 1;
    }
    uint8_t arrived = 1;
    for (uint8_t j = 0; j < NJ; j++) {
        uint16_t goal = target(j, (uint16_t)frames);
        uint16_t us = slew(current_us[j], goal, active.step_us[j]);
        arrived &= (uint8_t)(us == goal);
        current_us[j] = us;
        width_ticks[j] = (uint16_t)(us * TICKS_PER_US);
    }
    if (mode == MODE_PLAYING) {
        if (ramping && arrived)
            ramping = 0;   /* this frame played sample 0 */
        if (!ramping && ++index_ >= active.length)
            index_ = 0;
    }
    frames++;
}

#define CHANNEL_ISR(vect, ocr, j)                            \
    ISR(vect)                                                \
    {                                                        \
        if (!is_high[j]) {  /* the pin just rose */          \
            if ((j) == 0)                                    \
                frame_tick();                                \
            ocr = (uint16_t)(rise_at[j] + width_ticks[j]);   \
            is_high[j] = 1;                                  \
        } else {            /* the pin just fell */          \
            rise_at[j] = (uint16_t)(rise_at[j] + period_ticks); \
            ocr = rise_at[j];                                \
            is_high[j] = 0;                                  \
        }                                                    \
    }

CHANNEL_ISR(TIMER1_COMPA_vect, OCR1A, 0)
#if NJ > 1
CHANNEL_ISR(TIMER1_COMPB_vect, OCR1B, 1)
#endif
#if NJ > 2
CHANNEL_ISR(TIMER1_COMPC_vect, OCR1C, 2)
#endif

/* Timer ticks per frame; computed outside the ISR (a 32-bit division). */
static uint16_t frame_period(const table_t *t)
{
    return (uint16_t)(F_CPU / 8UL / (t->source ? t->rate_hz : 50u));
}

void player_init(const table_t *boot, uint8_t start_mode)
{
    active = *boot;
    period_ticks = frame_period(boot);
    mode = start_mode;
    ramping = 1;               /* a power-on start ramps in from neutral */
    for (uint8_t j = 0; j < NJ; j++)
        current_us[j] = board_neutral_us[j];
    TCCR1B = 0;
    TCCR1A = 0;
    TCNT1 = 0;
    BOARD_SERVO_DDR |= BOARD_SERVO_MASK;
    uint8_t com = _BV(COM1A0), irq = _BV(OCIE1A);
    for (uint8_t j = 0; j < NJ; j++)
        rise_at[j] = (uint16_t)((100u + j * STAGGER_US) * TICKS_PER_US);
    OCR1A = rise_at[0];
#if NJ > 1
    OCR1B = rise_at[1];
    com |= _BV(COM1B0);
    irq |= _BV(OCIE1B);
#endif
#if NJ > 2
    OCR1C = rise_at[2];
    com |= _BV(COM1C0);
    irq |= _BV(OCIE1C);
#endif
    TCCR1A = com;              /* normal mode, toggle OC1x on compare match */
    TIFR1 = 0xFF;              /* clear stale compare flags */
    TIMSK1 = irq;
    TCCR1B = _BV(CS11);        /* clk/8: 0.5 µs per tick */
}

void player_swap(const table_t *t)
{
    uint16_t period = frame_period(t);
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        pending = t;
        pending_period = period;
        swap_pending = 1;
    }
    while (swap_pending)       /* at most one frame (<= 25 ms) */
        wdt_reset();
}

void player_set_mode(uint8_t m)
{
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        if (m == MODE_PLAYING && mode != MODE_PLAYING) {
            index_ = 0;
            ramping = 1;
        }
        mode = m;
    }
}

void player_set_manual(uint8_t joint, uint16_t pulse_us, uint16_t timeout_ms)
{
    uint8_t rate = active.rate_hz ? active.rate_hz : 50u;
    uint16_t n = (uint16_t)(((uint32_t)timeout_ms * rate + 999u) / 1000u);
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        uint16_t now = (uint16_t)frames;
        if (mode != MODE_MANUAL) {
            for (uint8_t j = 0; j < NJ; j++) {
                manual_us[j] = current_us[j];
                set_stamp[j] = now;
                set_timeout[j] = n;
            }
            failsafe = 0;
            mode = MODE_MANUAL;
        }
        manual_us[joint] = pulse_us;
        set_stamp[joint] = now;
        set_timeout[joint] = n;
        failsafe &= (uint8_t)~(1u << joint);
    }
}

const table_t *player_active(void)
{
    return &active;
}

void player_mark_persisted(const uint16_t *data)
{
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        if (active.data == data)
            active.source = SRC_PERSISTED;
    }
}

void player_status(player_status_t *st)
{
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        st->mode = mode;
        st->index = index_;
        st->frames = frames;
        st->ramping = (uint8_t)(mode == MODE_PLAYING && ramping);
        st->failsafe = (uint8_t)(mode == MODE_MANUAL ? failsafe : 0u);
        for (uint8_t j = 0; j < NJ; j++)
            st->pulse_us[j] = current_us[j];
    }
}

const uint16_t *player_active_data(void)
{
    const uint16_t *d;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        d = swap_pending ? pending->data : active.data;
    }
    return d;
}
