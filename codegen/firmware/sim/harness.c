/* simavr harness for the symfish firmware.
 *
 *   harness [-m MCU] [-f HZ] [-t SECONDS] [-p] [-o OUT] [-e EEPROM] FIRMWARE.elf
 *
 * Loads the ELF into libsimavr and records, in simulated CPU cycles:
 *   P <joint> <rise_cycle> <width_cycles>   one line per servo pulse
 *   T <cycle> <byte hex>                    a byte the firmware sent
 *   R <cycle> <byte hex>                    a byte injected into its UART
 *   X <cycle> <mcusr hex>                   the MCU was reset (watchdog, or -p's
 *                                           SIGUSR1 = the reset pin)
 *   # end cycle=<n> state=<s>               last line
 * Cycles count from power-on and keep counting across resets (simavr itself
 * restarts avr->cycle at 0 on a reset).
 * -p opens a pseudo-terminal, prints "PTY <path>" on stdout and bridges it to
 * USART0; simulated time is then held to wall-clock time (so host timeouts
 * mean what they say) and injected bytes are paced at the line rate. Without
 * -p the simulation runs as fast as it can (sleep callback replaced by a
 * no-op). SIGTERM/SIGINT end the run cleanly; SIGUSR1 pulls the reset pin
 * (an external reset, EXTRF), as pressing the Arduino's reset button.
 * -e keeps the EEPROM in a file across runs: loaded at power-on (when the
 * file exists; a new chip's EEPROM is all 0xFF) and saved when the run ends,
 * however it ends (time up, SIGTERM, SIGINT), so ending a run is a power cut
 * and the next run with the same file a power-on with that EEPROM.
 * simavr 1.6 writes an EEPROM byte at once and clears EEPE right away; the
 * harness keeps EEPE set for 3.4 ms after each byte (the datasheets give
 * 3.3 ms per byte), so firmware that polls it runs at the real chip's pace.
 *
 * A reset in simavr 1.6 cancels every cycle timer (the pty reader and the
 * real-time throttle would stop: the run would race ahead and the pty go
 * deaf) and empties the UART input FIFO without signalling XON (injection
 * would stay blocked). A hook on avr->reset notes the reset; the run loop
 * then re-arms the timer, releases the flow control and carries the cycle
 * count over.
 */
#include <errno.h>
#include <fcntl.h>
#include <pty.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <sim_avr.h>
#include <sim_elf.h>
#include <sim_irq.h>
#include <sim_io.h>
#include <sim_cycle_timers.h>
#include <avr_ioport.h>
#include <avr_uart.h>
#include <avr_eeprom.h>

#define MAX_CH 3
/* EECR (I/O 0x1F, data 0x3F) on both MCUs: EEPE bit 1, EEMPE bit 2. */
#define EECR_DATA 0x3F
static FILE *out;
static avr_t *avr;
static volatile sig_atomic_t stop, reset_pin;
static void (*core_reset)(avr_t *);
static avr_cycle_count_t cycle_base, reset_at;
static int reset_seen, resets;
static int pty_fd = -1;
static avr_cycle_count_t rise[MAX_CH], byte_cycles, next_inject;
static int level[MAX_CH];
static uint8_t pending[4096];
static size_t pend_head, pend_tail;
static int uart_off;
static avr_irq_t *uart_in;
static struct timespec wall0;

static void on_signal(int s) { (void)s; stop = 1; }
static void on_usr1(int s) { (void)s; reset_pin = 1; }

/* Simulated cycles since power-on, across resets. */
static avr_cycle_count_t now(void) { return cycle_base + avr->cycle; }
static void no_sleep(avr_t *a, avr_cycle_count_t n) { (void)a; (void)n; }

static void on_pin(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq;
    int ch = (int)(intptr_t)param, v = value ? 1 : 0;
    if (v == level[ch])
        return;
    level[ch] = v;
    if (v)
        rise[ch] = now();
    else
        fprintf(out, "P %d %llu %llu\n", ch, (unsigned long long)rise[ch],
                (unsigned long long)(now() - rise[ch]));
}

static void on_tx(struct avr_irq_t *irq, uint32_t value, void *param)
{
    (void)irq; (void)param;
    uint8_t b = (uint8_t)value;
    fprintf(out, "T %llu %02x\n", (unsigned long long)now(), b);
    if (pty_fd >= 0 && write(pty_fd, &b, 1) != 1)
        fprintf(out, "# pty write failed: %s\n", strerror(errno));
}

static void on_xon(struct avr_irq_t *i, uint32_t v, void *p) { (void)i; (void)v; (void)p; uart_off = 0; }
static void on_xoff(struct avr_irq_t *i, uint32_t v, void *p) { (void)i; (void)v; (void)p; uart_off = 1; }

static double wall_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)(t.tv_sec - wall0.tv_sec) + 1e-9 * (double)(t.tv_nsec - wall0.tv_nsec);
}

/* Every 50 µs of simulated time (and at each byte's time while bytes wait):
 * read the pty, inject one byte paced at the line rate, and keep simulated
 * time from running ahead of the wall clock. */
static avr_cycle_count_t pty_tick(avr_t *a, avr_cycle_count_t when, void *param)
{
    (void)param;
    if (pend_tail - pend_head < sizeof pending / 2) {
        uint8_t buf[256];
        ssize_t n = read(pty_fd, buf, sizeof buf);
        for (ssize_t k = 0; k < n; k++)
            pending[(pend_tail++) % sizeof pending] = buf[k];
    }
    if (pend_head != pend_tail && !uart_off && when >= next_inject) {
        uint8_t b = pending[(pend_head++) % sizeof pending];
        fprintf(out, "R %llu %02x\n", (unsigned long long)(cycle_base + when), b);
        avr_raise_irq(uart_in, b);
        next_inject = when + byte_cycles;
    }
    double ahead = (double)(cycle_base + when) / a->frequency - wall_s();
    if (ahead > 0.001) {
        struct timespec ts = {0, (long)(ahead * 1e9)};
        nanosleep(&ts, NULL);
    }
    avr_cycle_count_t next = when + a->frequency / 20000;
    if (pend_head != pend_tail && next_inject > when && next_inject < next)
        next = next_inject;   /* the next byte exactly at the line rate */
    return next;
}

/* avr->reset hook: runs inside avr_reset, after simavr cancelled the cycle
 * timers and before it restarts avr->cycle, so only take note here. */
static void on_reset(avr_t *a)
{
    if (core_reset)
        core_reset(a);
    reset_at = a->cycle;
    reset_seen = 1;
}

/* After a reset: keep the cycle count going, re-arm the pty timer, release
 * the UART flow control simavr left blocked, and log the reset cause. */
static void after_reset(void)
{
    reset_seen = 0;
    if (avr->cycle < reset_at)
        cycle_base += reset_at - avr->cycle;
    next_inject = 0;
    uart_off = 0;
    avr->data[EECR_DATA] &= (uint8_t)~0x02;   /* its completion timer is gone */
    if (pty_fd >= 0)
        avr_cycle_timer_register(avr, avr->frequency / 20000, pty_tick, NULL);
    resets++;
    /* MCUSR is I/O register 0x34 (data address 0x54) on both MCUs */
    fprintf(out, "X %llu %02x\n", (unsigned long long)now(), avr->data[0x54]);
}

static avr_io_write_t ee_write_core;
static void *ee_param;

static avr_cycle_count_t ee_done(avr_t *a, avr_cycle_count_t when, void *param)
{
    (void)when; (void)param;
    a->data[EECR_DATA] &= (uint8_t)~0x02;
    return 0;
}

static void ee_write(avr_t *a, avr_io_addr_t addr, uint8_t v, void *param)
{
    (void)param;
    uint8_t armed = a->data[EECR_DATA] & 0x04;
    ee_write_core(a, addr, v, ee_param);
    if (armed && (v & 0x02)) {   /* a byte was written: busy for 3.4 ms */
        a->data[EECR_DATA] |= 0x02;
        avr_cycle_timer_register_usec(a, 3400, ee_done, NULL);
    }
}

static void slow_eeprom(void)
{
    int io = AVR_DATA_TO_IO(EECR_DATA);
    ee_write_core = avr->io[io].w.c;
    ee_param = avr->io[io].w.param;
    avr->io[io].w.c = ee_write;
}

/* The EEPROM image: loaded before the first instruction, saved at the end
 * (written to PATH.tmp and renamed, so a killed harness never leaves half a file). */
static int eeprom_io(const char *path, int save)
{
    static uint8_t img[4096];
    avr_eeprom_desc_t d = {.ee = img, .offset = 0, .size = avr->e2end + 1};
    if (d.size > sizeof img)
        return -1;
    if (save) {
        char tmp[4096];
        snprintf(tmp, sizeof tmp, "%s.tmp", path);
        avr_ioctl(avr, AVR_IOCTL_EEPROM_GET, &d);
        FILE *f = fopen(tmp, "wb");
        if (!f || fwrite(d.ee, 1, d.size, f) != d.size || fclose(f) != 0)
            return -1;
        return rename(tmp, path);
    }
    FILE *f = fopen(path, "rb");
    if (!f)
        return errno == ENOENT ? 0 : -1;
    memset(img, 0xFF, sizeof img);
    size_t n = fread(img, 1, d.size, f);
    fclose(f);
    (void)n;
    avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &d);
    return 0;
}

static void pull_reset_pin(void)
{
    reset_pin = 0;
    avr_reset(avr);
    avr_regbit_set(avr, avr->reset_flags.extrf);
}

static int open_pty(void)
{
    int slave;
    char name[256];
    struct termios tio;
    if (openpty(&pty_fd, &slave, name, NULL, NULL) < 0)
        return -1;
    tcgetattr(slave, &tio);
    cfmakeraw(&tio);
    tcsetattr(slave, TCSANOW, &tio);   /* slave stays open: no EIO on close */
    fcntl(pty_fd, F_SETFL, fcntl(pty_fd, F_GETFL) | O_NONBLOCK);
    printf("PTY %s\n", name);
    fflush(stdout);
    /* nobody reads stdout after this line: keep later logs from blocking */
    int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) {
        dup2(devnull, STDOUT_FILENO);
        close(devnull);
    }
    return 0;
}

/* BEGIN generated by symfish.link.boards: do not edit */
/* The servo outputs (Timer1 compare pins) of each MCU: port, count, bits. */
static const struct { const char *mcu; char port; int n; int bits[3]; } SIM_BOARDS[] = {
    {"atmega328p", 'B', 2, {1, 2}},
    {"atmega2560", 'B', 3, {5, 6, 7}},
};
/* END generated by symfish.link.boards */

static int connect_pins(const char *mcu)
{
    for (size_t i = 0; i < sizeof SIM_BOARDS / sizeof SIM_BOARDS[0]; i++) {
        if (strcmp(mcu, SIM_BOARDS[i].mcu) != 0)
            continue;
        for (int ch = 0; ch < SIM_BOARDS[i].n; ch++) {
            avr_irq_t *irq = avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ(SIM_BOARDS[i].port),
                                           SIM_BOARDS[i].bits[ch]);
            avr_irq_register_notify(irq, on_pin, (void *)(intptr_t)ch);
        }
        return 0;
    }
    fprintf(stderr, "mcu %s: no servo pins in the harness's board table\n", mcu);
    return -1;
}

static void connect_uart(void)
{
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~AVR_UART_FLAG_STDIO;
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_tx, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_xon, NULL);
    avr_irq_register_notify(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_xoff, NULL);
    uart_in = avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
}

int main(int argc, char **argv)
{
    const char *mcu = "atmega328p", *outpath = NULL, *eeprom = NULL;
    unsigned long freq = 16000000UL;
    double seconds = 1.0;
    int use_pty = 0, c;
    while ((c = getopt(argc, argv, "m:f:t:po:e:")) != -1) {
        switch (c) {
        case 'm': mcu = optarg; break;
        case 'f': freq = strtoul(optarg, NULL, 10); break;
        case 't': seconds = atof(optarg); break;
        case 'p': use_pty = 1; break;
        case 'o': outpath = optarg; break;
        case 'e': eeprom = optarg; break;
        default: fprintf(stderr, "usage: %s [-m mcu] [-f hz] [-t s] [-p] [-o out] [-e eeprom] fw.elf\n", argv[0]); return 2;
        }
    }
    if (optind >= argc) { fprintf(stderr, "no firmware given\n"); return 2; }
    out = outpath ? fopen(outpath, "w") : stdout;
    if (!out) { perror(outpath); return 2; }
    static char obuf[1 << 20];
    setvbuf(out, obuf, _IOFBF, sizeof obuf);
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(argv[optind], &fw) != 0) { fprintf(stderr, "cannot read %s\n", argv[optind]); return 2; }
    avr = avr_make_mcu_by_name(mcu);
    if (!avr) { fprintf(stderr, "unknown mcu %s\n", mcu); return 2; }
    avr_init(avr);
    avr_load_firmware(avr, &fw);
    avr->frequency = (uint32_t)freq;
    if (eeprom && eeprom_io(eeprom, 0) != 0) { perror(eeprom); return 2; }
    slow_eeprom();
    avr->sleep = no_sleep;
    avr->log = 0;
    core_reset = avr->reset;
    avr->reset = on_reset;
    if (connect_pins(mcu) != 0) return 2;
    connect_uart();
    byte_cycles = freq * 10 / 117647 + 1;   /* one 8N1 character at 117647 baud */
    signal(SIGTERM, on_signal);
    signal(SIGINT, on_signal);
    signal(SIGUSR1, on_usr1);
    clock_gettime(CLOCK_MONOTONIC, &wall0);
    if (use_pty) {
        if (open_pty() < 0) { perror("openpty"); return 2; }
        avr_cycle_timer_register(avr, freq / 20000, pty_tick, NULL);
    }
    avr_cycle_count_t end = (avr_cycle_count_t)(seconds * (double)freq);
    int state = cpu_Running;
    while (!stop && now() < end) {
        if (reset_pin)
            pull_reset_pin();
        state = avr_run(avr);
        if (reset_seen)
            after_reset();
        if (state == cpu_Done || state == cpu_Crashed)
            break;
    }
    if (eeprom && eeprom_io(eeprom, 1) != 0)
        fprintf(out, "# eeprom save to %s failed: %s\n", eeprom, strerror(errno));
    fprintf(out, "# end cycle=%llu state=%d resets=%d\n", (unsigned long long)now(), state,
            resets);
    fclose(out);
    return state == cpu_Crashed ? 3 : 0;
}
