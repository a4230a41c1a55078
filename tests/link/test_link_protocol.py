"""Frame encoding/decoding; the Python parser fuzzed with hypothesis."""

from __future__ import annotations

import binascii
import random
import struct
import time

import pytest
from cobs import cobs
from hypothesis import given, settings
from hypothesis import strategies as st

from symfish.link.protocol import (
    CRC_INIT,
    MAX_PAYLOAD,
    Frame,
    FrameError,
    FrameSplitter,
    MsgType,
    chunk_payload,
    decode_frame,
    encode_frame,
    reason_text,
)

frames = st.builds(
    Frame,
    seq=st.integers(0, 255),
    type=st.integers(0, 255),
    payload=st.binary(max_size=MAX_PAYLOAD),
)


@given(frames)
def test_roundtrip(frame):
    wire = encode_frame(frame)
    assert wire[0] == wire[-1] == 0 and b"\x00" not in wire[1:-1]
    assert decode_frame(wire) == frame == decode_frame(wire[1:-1])


@given(frames)
def test_layout_is_seq_type_len_payload_crc(frame):
    raw = cobs.decode(encode_frame(frame)[1:-1])
    body = bytes([frame.seq, frame.type, len(frame.payload)]) + frame.payload
    assert raw == body + struct.pack("<H", binascii.crc_hqx(body, CRC_INIT))


def _flip(body: bytes, bits: list[int]) -> bytes:
    """``body`` (a frame without its delimiters) with ``bits`` flipped."""
    out = bytearray(body)
    for b in bits:
        out[b // 8] ^= 1 << (b % 8)
    return bytes(out)


@settings(max_examples=500)
@given(frames, st.data())
def test_bit_flips_are_rejected(frame, data):
    body = encode_frame(frame)[1:-1]
    bits = data.draw(st.lists(st.integers(0, 8 * len(body) - 1), min_size=1, max_size=3, unique=True))
    corrupted = _flip(body, bits)
    for part in corrupted.split(b"\x00"):  # a flip to 0x00 splits the frame
        with pytest.raises(FrameError):
            decode_frame(part)


@settings(max_examples=500)
@given(frames, st.data())
def test_truncated_inserted_deleted_are_rejected(frame, data):
    body = encode_frame(frame)[1:-1]
    cut = data.draw(st.integers(0, len(body) - 1))
    at = data.draw(st.integers(0, len(body) - 1))
    extra = data.draw(st.integers(1, 255))
    for bad in (body[:cut], body[:at] + bytes([extra]) + body[at:], body[:at] + body[at + 1 :]):
        with pytest.raises(FrameError):
            decode_frame(bad)


@settings(max_examples=1000)
@given(st.binary(max_size=200))
def test_noise_raises_only_frame_error(noise):
    try:
        frame = decode_frame(noise)
    except FrameError:
        return
    # only a truly valid frame, with at most one delimiter on each side
    assert encode_frame(frame) in (noise, b"\x00" + noise, noise + b"\x00", b"\x00" + noise + b"\x00")


def test_hundred_thousand_corrupted_frames_none_accepted():
    rng = random.Random(6)
    accepted, t0 = 0, time.monotonic()
    for i in range(100_000):
        payload = rng.randbytes(rng.randint(0, MAX_PAYLOAD))
        body = encode_frame(Frame(rng.randrange(256), rng.randrange(256), payload))[1:-1]
        kind = i % 4
        if kind == 0:
            bits = rng.sample(range(8 * len(body)), rng.randint(1, 3))
            bad = _flip(body, bits).split(b"\x00")
        elif kind == 1:
            bad = [body[: rng.randrange(len(body))]]
        elif kind == 2:
            at = rng.randrange(len(body))
            bad = [body[:at] + body[at + 1 :]]
        else:
            bad = [bytes(rng.randint(1, 255) for _ in range(rng.randint(1, 80)))]
        for part in bad:
            try:
                decode_frame(part)
                accepted += 1
            except FrameError:
                pass
    assert accepted == 0
    assert time.monotonic() - t0 < 30


def test_splitter_cuts_at_delimiters_and_skips_empty_frames():
    a, b = encode_frame(Frame(1, 2, b"x")), encode_frame(Frame(3, 4, b""))
    split = FrameSplitter()
    stream = b"\x00\x00" + a + b
    got = split.feed(stream[:5]) + split.feed(stream[5:])
    assert [decode_frame(g) for g in got] == [Frame(1, 2, b"x"), Frame(3, 4, b"")]


def test_a_reply_cut_short_does_not_swallow_the_next_frame():
    # issue 11, defect 6: a reset cut a reply; the next frame must still decode.
    # Without the leading delimiter the cut bytes and the next frame were one
    # (invalid) frame, and both were lost.
    cut = encode_frame(Frame(7, MsgType.ACK, bytes([MsgType.STATUS]) + bytes(range(1, 31))))
    full = Frame(8, MsgType.ACK, bytes([MsgType.HELLO, 2, 1, 1]))
    for k in range(2, len(cut) - 1):  # every cut that keeps the leading delimiter
        got = FrameSplitter().feed(cut[:k] + encode_frame(full) + b"\x00\x00")
        decoded = []
        for enc in got:
            try:
                decoded.append(decode_frame(enc))
            except FrameError:
                pass
        assert decoded == [full], k


def test_limits_of_the_encoder():
    with pytest.raises(FrameError, match="exceeds 66"):
        encode_frame(Frame(0, 1, bytes(MAX_PAYLOAD + 1)))
    with pytest.raises(FrameError, match="1..32 values"):
        chunk_payload(0, [1500] * 33)
    assert "BAD_TABLE_CRC" in reason_text(11) and "unknown reason" in reason_text(99)
