/* libFuzzer target: the firmware's frame receiver on arbitrary byte streams.
 * Built for the host with clang -fsanitize=fuzzer,address,undefined.
 * Every accepted frame must respect the size limits and re-encode to a frame
 * that decodes to the same content (the parser accepts only what the encoder
 * can produce). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "frame.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    frame_rx_t rx;
    frame_t f, g;
    uint8_t enc[SYMFISH_WIRE_MAX];
    frame_rx_init(&rx);
    for (size_t i = 0; i < size; i++) {
        if (frame_rx_feed(&rx, data[i], &f) != FRAME_OK)
            continue;
        if (f.len > SYMFISH_MAX_PAYLOAD)
            abort();
        uint8_t n = frame_encode(f.seq, f.type, f.payload, f.len, enc);
        if (n > sizeof enc || enc[0] != 0 || enc[n - 1] != 0)
            abort();
        if (frame_decode(enc + 1, (uint8_t)(n - 2), &g) != FRAME_OK || g.seq != f.seq ||
            g.type != f.type || g.len != f.len || memcmp(g.payload, f.payload, f.len))
            abort();
    }
    return 0;
}
