"""Frames of the symfish serial link (host side of codegen/firmware/src/protocol.h).

On the wire a frame is ``0x00 COBS(raw) 0x00`` with
``raw = seq:u8 type:u8 len:u8 payload crc:u16le`` and ``crc`` the CRC-16
of everything before it with the XMODEM polynomial (:func:`binascii.crc_hqx`,
avr-libc ``_crc_xmodem_update`` on the board) seeded with 0xFFFF, i.e.
CRC-16/CCITT-FALSE: XMODEM's zero seed cannot see a lost leading 0x00. (The
whole-table CRC of BEGIN is :attr:`SetpointTable.crc16`, CRC-16/XMODEM.)
The leading delimiter ends whatever a reset cut short (on either side) before
the frame starts, so a truncated frame never merges with the next one;
receivers skip empty frames. Every request is answered with ACK or NAK
carrying the request's ``seq``; the reply payload starts with the request
type, a NAK adds ``reason:u8 detail:u16le``.
Pulse widths are in microseconds.
"""

from __future__ import annotations

import binascii
import struct
from dataclasses import dataclass
from enum import IntEnum

from cobs import cobs

from symfish.infra.errors import LinkError

__all__ = [
    "PROTO_VERSION",
    "DEFAULT_SET_TIMEOUT_MS",
    "MAX_PAYLOAD",
    "MAX_CHUNK_VALUES",
    "SEQ_UNSOLICITED",
    "CRC_INIT",
    "MsgType",
    "Reason",
    "Frame",
    "FrameError",
    "encode_frame",
    "decode_frame",
    "FrameSplitter",
    "begin_payload",
    "chunk_payload",
    "set_payload",
    "reason_text",
]

PROTO_VERSION = 3  # v3: slew limits in BEGIN, failsafe timeout in SET, PERSIST, STATUS v3
DEFAULT_SET_TIMEOUT_MS = 250
MAX_PAYLOAD = 66
MAX_CHUNK_VALUES = 32
SEQ_UNSOLICITED = 0xFF
CRC_INIT = 0xFFFF
_MAX_RAW = 3 + MAX_PAYLOAD + 2


class MsgType(IntEnum):
    """Message types; requests go host → board, ACK/NAK board → host."""

    HELLO = 0x01
    BEGIN = 0x02
    CHUNK = 0x03
    COMMIT = 0x04
    START = 0x05
    STOP = 0x06
    SET = 0x07
    STATUS = 0x08
    CLEAR_RESET = 0x09
    PERSIST = 0x0A
    FORGET = 0x0B
    ACK = 0x80
    NAK = 0x81


class Reason(IntEnum):
    """Why the board rejected a request (NAK reason codes)."""

    BAD_FRAME = 1
    UNKNOWN_TYPE = 2
    BAD_LENGTH = 3
    BAD_JOINTS = 4
    BAD_RATE = 5
    TOO_BIG = 6
    NO_UPLOAD = 7
    BAD_OFFSET = 8
    OUT_OF_LIMITS = 9
    INCOMPLETE = 10
    BAD_TABLE_CRC = 11
    NO_TABLE = 12
    BAD_JOINT = 13
    SLEW = 14
    BUSY = 15
    BAD_TIMEOUT = 16
    BAD_STEP = 17


_REASON_TEXT = {
    Reason.BAD_FRAME: "frame corrupted on the line (COBS, CRC or length)",
    Reason.UNKNOWN_TYPE: "unknown message type",
    Reason.BAD_LENGTH: "payload length wrong for the message",
    Reason.BAD_JOINTS: "joint count differs from the board's (detail: board joints)",
    Reason.BAD_RATE: "table rate outside 40..100 Hz (detail: rate)",
    Reason.TOO_BIG: "table empty or longer than the board's RAM buffer (detail: max samples)",
    Reason.NO_UPLOAD: "no begin-table before this chunk/commit",
    Reason.BAD_OFFSET: "chunk not at the next expected value (detail: expected offset)",
    Reason.OUT_OF_LIMITS: "pulse outside the board's per-joint limits (detail: value index or µs)",
    Reason.INCOMPLETE: "commit before the whole table arrived (detail: values received)",
    Reason.BAD_TABLE_CRC: "whole-table CRC mismatch (detail: CRC the board computed)",
    Reason.NO_TABLE: "no valid table to start",
    Reason.BAD_JOINT: "joint index out of range (detail: joint)",
    Reason.SLEW: "a step between consecutive samples (or from the last back to the first) "
    "exceeds the joint's slew limit (detail: value index)",
    Reason.BUSY: "the board is writing its EEPROM (detail: bytes left)",
    Reason.BAD_TIMEOUT: "SET failsafe timeout of 0 ms",
    Reason.BAD_STEP: "slew limit of 0 µs per frame (detail: joint)",
}


def reason_text(code: int) -> str:
    """A readable description of a NAK reason code."""
    try:
        return f"{Reason(code).name}: {_REASON_TEXT[Reason(code)]}"
    except ValueError:
        return f"unknown reason code {code}"


class FrameError(LinkError):
    """Bytes that do not form a valid frame (COBS, CRC or length)."""


@dataclass(frozen=True)
class Frame:
    """One decoded frame: sequence number, message type, payload bytes."""

    seq: int
    type: int
    payload: bytes = b""


def encode_frame(frame: Frame) -> bytes:
    """The wire bytes of ``frame``: COBS-encoded between two 0x00 delimiters."""
    if not (0 <= frame.seq <= 0xFF and 0 <= frame.type <= 0xFF):
        raise FrameError(f"seq {frame.seq} / type {frame.type} do not fit one byte")
    if len(frame.payload) > MAX_PAYLOAD:
        raise FrameError(f"payload of {len(frame.payload)} bytes exceeds {MAX_PAYLOAD}")
    body = bytes([frame.seq, frame.type, len(frame.payload)]) + frame.payload
    raw = body + struct.pack("<H", binascii.crc_hqx(body, CRC_INIT))
    return b"\x00" + cobs.encode(raw) + b"\x00"


def decode_frame(data: bytes) -> Frame:
    """Decode one frame (with or without its delimiters).

    Raises :class:`FrameError` for anything but a valid frame; nothing else
    escapes, whatever the input bytes.
    """
    data = data[1:] if data.startswith(b"\x00") else data
    data = data[:-1] if data.endswith(b"\x00") else data
    if b"\x00" in data:
        raise FrameError("a zero byte inside a COBS frame")
    try:
        raw = cobs.decode(data)
    except cobs.DecodeError as exc:
        raise FrameError(f"COBS decoding failed: {exc}") from None
    if not 5 <= len(raw) <= _MAX_RAW:
        raise FrameError(f"decoded frame of {len(raw)} bytes, allowed 5..{_MAX_RAW}")
    if raw[2] != len(raw) - 5:
        raise FrameError(f"length byte {raw[2]} but {len(raw) - 5} payload bytes")
    (crc,) = struct.unpack("<H", raw[-2:])
    if binascii.crc_hqx(raw[:-2], CRC_INIT) != crc:
        raise FrameError("CRC-16 mismatch")
    return Frame(seq=raw[0], type=raw[1], payload=bytes(raw[3:-2]))


class FrameSplitter:
    """Cut a byte stream at 0x00 delimiters into encoded frames.

    Leading and repeated delimiters (empty frames) are skipped; bytes cut
    short by a reset come out as one (invalid) frame of their own.
    """

    def __init__(self, max_len: int = 4 * _MAX_RAW) -> None:
        self._buf = bytearray()
        self._max = max_len

    def feed(self, data: bytes) -> list[bytes]:
        """Add received bytes; return the complete (non-empty) encoded frames."""
        out: list[bytes] = []
        for b in data:
            if b == 0:
                if self._buf:
                    out.append(bytes(self._buf))
                self._buf.clear()
            elif len(self._buf) < self._max:
                self._buf.append(b)
        return out


def begin_payload(joints: int, rate_hz: int, length: int, crc16: int, max_step_us: tuple[int, ...]) -> bytes:
    """BEGIN payload: joint count, rate (Hz), samples, whole-table CRC, slew limit per joint.

    ``max_step_us[j]`` is the largest change of joint j's pulse per frame (µs,
    1..65535) the board plays or accepts between consecutive samples.
    """
    if len(max_step_us) != joints:
        raise FrameError(f"{len(max_step_us)} slew limits for {joints} joints")
    return struct.pack(f"<BBHH{joints}H", joints, rate_hz, length, crc16, *max_step_us)


def chunk_payload(offset: int, values: list[int]) -> bytes:
    """CHUNK payload: offset (value index, sample-major) and pulse widths (µs)."""
    if not 1 <= len(values) <= MAX_CHUNK_VALUES:
        raise FrameError(f"a chunk holds 1..{MAX_CHUNK_VALUES} values, got {len(values)}")
    return struct.pack(f"<H{len(values)}H", offset, *values)


def set_payload(joint: int, pulse_us: int, timeout_ms: int = DEFAULT_SET_TIMEOUT_MS) -> bytes:
    """SET payload: joint index, pulse width (µs), failsafe timeout (ms, 1..65535)."""
    return struct.pack("<BHH", joint, pulse_us, timeout_ms)
