/* Deterministic corrupted-corpus run of the firmware's frame receiver.
 *
 *   corpus_run [N] [SEED]
 *
 * For each of N random valid frames it feeds the frame itself (must be
 * accepted, same content) and one corruption of it (must be rejected):
 * 1-3 bit flips, truncation, random noise, a byte inserted or deleted, or
 * a wrong length byte. Built with -fsanitize=address,undefined. Prints one
 * JSON line; exit status 1 if any valid frame is lost or corrupted one taken.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "frame.h"

static uint64_t state;
static uint32_t rnd(void)   /* xorshift64* */
{
    state ^= state >> 12;
    state ^= state << 25;
    state ^= state >> 27;
    return (uint32_t)((state * 2685821657736338717ULL) >> 32);
}

/* Feed bytes (then a delimiter); count accepted frames, keep the last. */
static int feed(frame_rx_t *rx, const uint8_t *b, size_t n, frame_t *last)
{
    int ok = 0;
    for (size_t i = 0; i <= n; i++)
        if (frame_rx_feed(rx, i < n ? b[i] : 0, last) == FRAME_OK)
            ok++;
    return ok;
}

static size_t corrupt(uint8_t *b, size_t n, int kind)
{
    size_t body = n - 1;     /* without the delimiter */
    switch (kind) {
    case 0: { int flips = 1 + (int)(rnd() % 3);   /* distinct bits */
              size_t used[3];
              for (int k = 0; k < flips; k++) {
                  size_t bit;
                  int again;
                  do {
                      bit = rnd() % (body * 8);
                      again = 0;
                      for (int q = 0; q < k; q++) again |= used[q] == bit;
                  } while (again);
                  used[k] = bit;
                  b[bit / 8] ^= (uint8_t)(1u << (bit % 8));
              }
              return body; }
    case 1: return rnd() % body;                                  /* truncated */
    case 2: { size_t m = 1 + rnd() % (SYMFISH_ENC_MAX + 8);        /* noise */
              for (size_t k = 0; k < m; k++) b[k] = (uint8_t)rnd();
              return m; }
    case 3: { size_t at = rnd() % body;                            /* insert */
              memmove(b + at + 1, b + at, body - at); b[at] = (uint8_t)(1 + rnd() % 255);
              return body + 1; }
    case 4: { size_t at = rnd() % body;                            /* delete */
              memmove(b + at, b + at + 1, body - at - 1); return body - 1; }
    default: return body;    /* wrong length byte: done by the caller */
    }
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 1000000L;
    state = argc > 2 ? strtoull(argv[2], NULL, 10) : 0x5eedULL;
    if (state == 0) state = 1;
    long accepted_bad = 0, lost_good = 0, per_kind[6] = {0};
    frame_rx_t rx;
    frame_t f;
    uint8_t enc[2 * SYMFISH_ENC_MAX + 16], payload[SYMFISH_MAX_PAYLOAD];
    clock_t t0 = clock();
    frame_rx_init(&rx);
    for (long i = 0; i < n; i++) {
        uint8_t len = (uint8_t)(rnd() % (SYMFISH_MAX_PAYLOAD + 1)), seq = (uint8_t)rnd(),
                type = (uint8_t)rnd();
        for (int k = 0; k < len; k++) payload[k] = (uint8_t)(rnd() % 4 ? rnd() : 0);
        int kind = (int)(rnd() % 6);
        size_t m;
        if (kind == 5) {     /* re-encode with a length byte that lies */
            uint8_t raw_len = (uint8_t)(len + 1 + rnd() % 3);
            m = frame_encode(seq, type, payload, len, enc);
            /* build raw by hand: seq type wrong_len payload crc, then COBS */
            uint8_t raw[SYMFISH_RAW_MAX + 4];
            raw[0] = seq; raw[1] = type; raw[2] = raw_len; memcpy(raw + 3, payload, len);
            uint16_t crc = frame_crc(SYMFISH_CRC_INIT, raw, (uint16_t)(len + 3));
            raw[len + 3] = (uint8_t)crc; raw[len + 4] = (uint8_t)(crc >> 8);
            /* COBS-encode */
            size_t o = 1, code_at = 0; uint8_t code = 1;
            for (size_t k = 0; k < (size_t)len + 5; k++) {
                if (raw[k] == 0) { enc[code_at] = code; code_at = o++; code = 1; }
                else { enc[o++] = raw[k]; code++; }
            }
            enc[code_at] = code;
            m = o;
        } else {
            m = frame_encode(seq, type, payload, len, enc);
            memmove(enc, enc + 1, --m);   /* drop the leading delimiter */
            if (feed(&rx, enc, m - 1, &f) != 1 || f.seq != seq || f.type != type ||
                f.len != len || memcmp(f.payload, payload, len))
                lost_good++;
            m = corrupt(enc, m, kind);
        }
        per_kind[kind]++;
        { int a = feed(&rx, enc, m, &f); accepted_bad += a; if (a && getenv("CORPUS_DEBUG")) fprintf(stderr, "kind %d len %d m %zu\n", kind, len, m); }
    }
    double secs = (double)(clock() - t0) / CLOCKS_PER_SEC;
    printf("{\"frames\": %ld, \"valid_lost\": %ld, \"corrupted_accepted\": %ld, "
           "\"bitflip\": %ld, \"truncated\": %ld, \"noise\": %ld, \"inserted\": %ld, "
           "\"deleted\": %ld, \"wrong_length\": %ld, \"cpu_s\": %.3f}\n",
           n, lost_good, accepted_bad, per_kind[0], per_kind[1], per_kind[2],
           per_kind[3], per_kind[4], per_kind[5], secs);
    return lost_good || accepted_bad ? 1 : 0;
}
