/* symfish setpoint-table player for Arduino Uno (ATmega328P) and Mega
 * (ATmega2560) at 16 MHz: boots to neutral, checks the persisted table in
 * EEPROM and the compiled-in table (CRC and limits) and, after a power-on
 * reset only, ramps into the persisted one if valid, else the compiled one;
 * after a watchdog, external or brown-out reset it stays at neutral and
 * reports the cause until the host clears it. The serial link can upload, swap, start,
 * stop and hold single setpoints. A 250 ms watchdog guards the main loop,
 * which does a bounded amount of work per pass (at most one frame, and only
 * when its reply fits the TX ring), so no input stream can starve it. */
#include <avr/io.h>
#include <avr/interrupt.h>
#include <avr/pgmspace.h>
#include <avr/sleep.h>
#include <avr/wdt.h>
#include "board.h"
#include "crc.h"
#include "frame.h"
#include "link.h"
#include "player.h"
#include "store.h"
#include "uart.h"

#ifndef SYMFISH_AUTOSTART
#define SYMFISH_AUTOSTART 1   /* play a valid compiled-in table at power-on */
#endif

/* Only a power-on reset may start the servos by itself. */
static uint8_t powered_on(uint8_t mcusr)
{
    return (mcusr & _BV(PORF)) && !(mcusr & _BV(WDRF));
}

/* One main-loop pass of serial work: bytes until one frame is complete (at
 * most a frame's worth), and only while a whole reply fits the TX ring;
 * otherwise the bytes wait in the RX ring (back-pressure). */
static void serve(frame_rx_t *rx, frame_t *frame)
{
    for (uint8_t n = 0; n < SYMFISH_WIRE_MAX; n++) {
        if (uart_tx_free() < SYMFISH_WIRE_MAX)
            return;
        int16_t c = uart_getc();
        if (c < 0)
            return;
        int8_t r = frame_rx_feed(rx, (uint8_t)c, frame);
        if (r == FRAME_OK) {
            link_handle(frame);
            return;
        }
        if (r == FRAME_BAD) {
            link_bad_frame();
            return;
        }
    }
}

uint8_t mcusr_at_boot __attribute__((section(".noinit")));

/* Runs before main: keep the reset cause and stop a watchdog left running. */
void early_init(void) __attribute__((naked, used, section(".init3")));
void early_init(void)
{
    mcusr_at_boot = MCUSR;
    MCUSR = 0;
    wdt_disable();
}

/* Stack high-water mark: paint the free RAM once, count what stayed painted. */
#define STACK_PAINT 0xC5u
extern uint8_t __heap_start;

static void __attribute__((noinline)) stack_paint(void)
{
    uint8_t *p = &__heap_start, *top = (uint8_t *)SP - 16;
    while (p < top)
        *p++ = STACK_PAINT;
}

uint16_t stack_free_bytes(void)
{
    const uint8_t *p = &__heap_start;
    while (p <= (const uint8_t *)RAMEND && *p == STACK_PAINT)
        p++;
    return (uint16_t)(p - &__heap_start);
}

/* Check the compiled-in table (limits, CRC); its largest step from one
 * sample to the next (cyclically, at least SYMFISH_DEFAULT_STEP_US) becomes
 * its slew limit in step[]. */
static uint8_t flash_table_ok(uint16_t *step)
{
    uint16_t n = (uint16_t)(board_flash_length * BOARD_JOINTS), crc = 0;
    if (board_flash_length == 0)
        return 0;
    for (uint16_t i = 0; i < n; i++) {
        uint16_t v = pgm_read_word(board_flash_table + i);
        uint8_t j = (uint8_t)(i % BOARD_JOINTS);
        uint16_t next = pgm_read_word(board_flash_table + (i + BOARD_JOINTS) % n);
        uint16_t d = v > next ? v - next : next - v;
        if (v < board_min_us[j] || v > board_max_us[j])
            return 0;
        if (d > step[j])
            step[j] = d;
        crc = _crc_xmodem_update(crc, (uint8_t)v);
        crc = _crc_xmodem_update(crc, (uint8_t)(v >> 8));
    }
    return crc == board_flash_crc;
}

/* Pick and start the boot table; its locals leave the stack afterwards. */
static void __attribute__((noinline)) start_player(void)
{
    table_t boot = {0, 0, 0, 50, SRC_NONE,
                    {SYMFISH_DEFAULT_STEP_US, SYMFISH_DEFAULT_STEP_US, SYMFISH_DEFAULT_STEP_US}};
    uint8_t ok = flash_table_ok(boot.step_us);
    if (ok) {
        boot.data = board_flash_table;
        boot.length = board_flash_length;
        boot.crc = board_flash_crc;
        boot.rate_hz = board_flash_rate;
        boot.source = SRC_FLASH;
    }
    /* a valid persisted table takes the compiled table's place */
    uint8_t persisted = store_load(link_buffer(0), BOARD_RAM_VALUES, &boot) == STORE_VALID;
    uint8_t start = (ok || persisted) && SYMFISH_AUTOSTART && powered_on(mcusr_at_boot);
    player_init(&boot, start ? MODE_PLAYING : MODE_NEUTRAL);
    link_init(mcusr_at_boot, ok);
}

int main(void)
{
    static frame_t frame;
    static frame_rx_t rx;
    stack_paint();
    start_player();
    frame_rx_init(&rx);
    uart_init();
    wdt_enable(WDTO_250MS);
    set_sleep_mode(SLEEP_MODE_IDLE);
    sei();
    for (;;) {
#ifdef SYMFISH_TEST_HANG
        /* test builds only: the main loop hangs after 0.5 s, the watchdog
         * must reset the board */
        player_status_t st;
        player_status(&st);
        if (st.frames > 25)
            for (;;)
                ;
#endif
        wdt_reset();
        serve(&rx, &frame);
        store_poll();
        cli();
        /* no sleep while the EEPROM is written: its ready flag wakes nothing */
        if ((!uart_rx_pending() || uart_tx_free() < SYMFISH_WIRE_MAX)
            && store_state() != STORE_WRITING) {
            sleep_enable();
            sei();
            sleep_cpu();      /* woken by the timer or the UART (RX or TX) */
            sleep_disable();
        }
        sei();
    }
}
