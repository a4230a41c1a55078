"""A serial-port stand-in that answers frames through a Python responder."""

from __future__ import annotations

import struct
from collections.abc import Callable

from symfish.link.protocol import (
    PROTO_VERSION,
    Frame,
    FrameError,
    FrameSplitter,
    MsgType,
    decode_frame,
    encode_frame,
)

Responder = Callable[[Frame], bytes]


def hello_payload(
    proto: int = PROTO_VERSION, joints: int = 2, max_samples: int = 128, lo: int = 900, hi: int = 2100
) -> bytes:
    """The ACK payload of HELLO as the firmware builds it."""
    head = bytes([MsgType.HELLO, proto, 1, 0, 1, joints]) + struct.pack("<HB", max_samples, 1)
    return head + b"".join(struct.pack("<HHH", lo, hi, 1500) for _ in range(joints))


def status_payload(
    joints: int = 2,
    source: int = 2,
    rate: int = 50,
    length: int = 0,
    crc: int = 0,
    steps: tuple[int, ...] = (),
    stored: int = 0,
    stored_crc: int = 0,
    written: int = 0,
    total: int = 0,
) -> bytes:
    """The ACK data of STATUS (v3) as the firmware builds it (mode neutral, pulses 1500)."""
    head = struct.pack(
        "<BBBBHHHIBHHHBHBHHHBB",
        0,
        source,
        joints,
        rate,
        length,
        crc,
        0,
        0,
        0,
        0,
        0,
        0,
        0,
        512,
        stored,
        stored_crc,
        written,
        total,
        0,
        0,
    )
    steps = steps or (1,) * joints
    return head + struct.pack(f"<{joints}H{joints}H", *steps, *([1500] * joints))


def ack(req: Frame, data: bytes = b"") -> bytes:
    return encode_frame(Frame(req.seq, MsgType.ACK, bytes([req.type]) + data))


def nak(req: Frame, reason: int, detail: int = 0) -> bytes:
    return encode_frame(Frame(req.seq, MsgType.NAK, struct.pack("<BBH", req.type, reason, detail)))


class FakeSerial:
    """Collects written frames in ``requests``; queues the responder's bytes."""

    def __init__(self, responder: Responder) -> None:
        self.responder = responder
        self.requests: list[Frame] = []
        self._rx = bytearray()
        self._split = FrameSplitter()

    @property
    def in_waiting(self) -> int:
        return len(self._rx)

    def read(self, n: int = 1) -> bytes:
        out = bytes(self._rx[:n])
        del self._rx[:n]
        return out

    def write(self, data: bytes) -> int:
        for enc in self._split.feed(data):
            try:
                frame = decode_frame(enc)
            except FrameError:
                continue
            self.requests.append(frame)
            self._rx += self.responder(frame)
        return len(data)

    def flush(self) -> None:
        pass

    def close(self) -> None:
        pass


class TableBoard:
    """A responder that models the firmware's upload rules (for host tests)."""

    def __init__(self, **hello: int) -> None:
        self.hello = hello_payload(**hello)
        self.values: list[int] = []
        self.committed = False
        self.begin: tuple[int, ...] = ()
        self.persisted = False

    def __call__(self, f: Frame) -> bytes:
        if f.type == MsgType.HELLO:
            return ack(f, self.hello[1:])
        if f.type == MsgType.BEGIN:
            self.values = []
            self.begin = struct.unpack(f"<BBHH{f.payload[0]}H", f.payload)
            return ack(f)
        if f.type == MsgType.CHUNK:
            off, *vals = struct.unpack(f"<H{(len(f.payload) - 2) // 2}H", f.payload)
            if off != len(self.values):
                return nak(f, 8, len(self.values))
            self.values += vals
            return ack(f, struct.pack("<H", len(self.values)))
        if f.type == MsgType.COMMIT:
            self.committed = True
            return ack(f, b"\0\0")
        if f.type == MsgType.STATUS:
            joints, rate, length, crc, *steps = self.begin or (2, 50, 0, 0, 1, 1)
            size = 16 + 2 * length * joints
            return ack(
                f,
                status_payload(
                    joints,
                    3 if self.persisted else 2,
                    rate,
                    length,
                    crc,
                    tuple(steps),
                    1 if self.persisted else 0,
                    crc,
                    size if self.persisted else 0,
                    size,
                ),
            )
        if f.type == MsgType.PERSIST:
            self.persisted = True
            return ack(f, struct.pack("<H", 16 + 2 * len(self.values)))
        return ack(f)
