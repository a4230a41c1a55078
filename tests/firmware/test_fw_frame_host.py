"""The firmware's C frame code and the Python link agree byte for byte."""

from __future__ import annotations

import random
import subprocess

from symfish.link.protocol import Frame, decode_frame, encode_frame
from tests.helpers.firmware import FIRMWARE, require

MAIN = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "frame.h"
/* argv: seq type payloadhex -> prints the encoded frame, then the decode of
 * stdin's hex line ("OK seq type len" or "BAD") */
int main(int argc, char **argv) {
    uint8_t p[SYMFISH_MAX_PAYLOAD], out[SYMFISH_WIRE_MAX], in[512];
    size_t n = strlen(argv[3]) / 2;
    for (size_t i = 0; i < n; i++) sscanf(argv[3] + 2 * i, "%2hhx", &p[i]);
    uint8_t m = frame_encode((uint8_t)atoi(argv[1]), (uint8_t)atoi(argv[2]), p, (uint8_t)n, out);
    for (int i = 0; i < m; i++) printf("%02x", out[i]);
    printf("\n");
    char line[1100];
    if (!fgets(line, sizeof line, stdin)) return 1;
    size_t k = strlen(line) / 2;
    for (size_t i = 0; i < k; i++) sscanf(line + 2 * i, "%2hhx", &in[i]);
    frame_t f;
    if (k < 256 && frame_decode(in, (uint8_t)k, &f) == FRAME_OK)
        printf("OK %d %d %d\n", f.seq, f.type, f.len);
    else
        printf("BAD\n");
    return 0;
}
"""


def test_c_and_python_frames_are_identical(tmp_path):
    require(["gcc"])
    src = tmp_path / "x.c"
    src.write_text(MAIN)
    exe = tmp_path / "x"
    subprocess.run(
        ["gcc", "-O1", "-I", str(FIRMWARE / "src"), "-o", str(exe), str(src), str(FIRMWARE / "src" / "frame.c")],
        check=True,
    )
    rng = random.Random(5)
    for _ in range(60):
        frame = Frame(
            rng.randrange(256),
            rng.randrange(256),
            bytes(rng.choice([0, rng.randrange(256)]) for _ in range(rng.randrange(67))),
        )
        py = encode_frame(frame)
        other = encode_frame(Frame(frame.seq ^ 1, frame.type, frame.payload))[1:-1]
        bad = bytearray(py[1:-1])
        bad[-1] ^= 0x40 if bad[-1] != 0x40 else 0x41
        for probe, want in ((other, f"OK {frame.seq ^ 1} {frame.type} {len(frame.payload)}"), (bytes(bad), "BAD")):
            out = subprocess.run(
                [str(exe), str(frame.seq), str(frame.type), frame.payload.hex()],
                input=probe.hex() + "\n",
                capture_output=True,
                text=True,
                check=True,
            ).stdout.split("\n")
            assert bytes.fromhex(out[0]) == py  # C encoder == Python encoder
            assert out[1] == want  # C decoder takes Python frames, drops bad ones
        assert decode_frame(bytes.fromhex(out[0])) == frame


STREAM = r"""
#include <stdio.h>
#include <string.h>
#include "frame.h"
/* argv[1]: a hex byte stream -> one line per frame_rx_feed result but NONE */
int main(int argc, char **argv) {
    frame_rx_t rx; frame_t f; unsigned b;
    frame_rx_init(&rx);
    for (const char *h = argv[1]; h[0] && sscanf(h, "%2x", &b) == 1; h += 2) {
        int r = frame_rx_feed(&rx, (uint8_t)b, &f);
        if (r == FRAME_OK) printf("OK %d %d %d\n", f.seq, f.type, f.len);
        else if (r == FRAME_BAD) printf("BAD\n");
    }
    return 0;
}
"""


def test_firmware_parser_takes_the_frame_after_a_cut_one(tmp_path):
    # issue 11, defect 6 on the board's side: bytes of a frame cut by a reset
    # of the host, then the next request; leading and repeated delimiters idle
    require(["gcc"])
    src = tmp_path / "s.c"
    src.write_text(STREAM)
    exe = tmp_path / "s"
    subprocess.run(
        ["gcc", "-O1", "-I", str(FIRMWARE / "src"), "-o", str(exe), str(src), str(FIRMWARE / "src" / "frame.c")],
        check=True,
    )
    cut = encode_frame(Frame(3, 0x03, bytes(range(1, 40))))
    full = encode_frame(Frame(4, 0x08, b""))
    for k in range(2, len(cut) - 1):
        stream = cut[:k] + full + b"\x00\x00" + full
        out = subprocess.run([str(exe), stream.hex()], capture_output=True, text=True, check=True).stdout.split()
        assert " ".join(out) == "BAD OK 4 8 0 OK 4 8 0", k
