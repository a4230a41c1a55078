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


def hello_payload(proto: int = PROTO_VERSION, joints: int = 2, max_samples: int = 128,
                  lo: int = 900, hi: int = 2100) -> bytes:
    """The ACK payload of HELLO as the firmware builds it."""
    head = bytes([MsgType.HELLO, proto, 1, 0, 1, joints]) + struct.pack("<HB", max_samples, 1)
    return head + b"".join(struct.pack("<HHH", lo, hi, 1500) for _ in range(joints))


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

    def __call__(self, f: Frame) -> bytes:
        if f.type == MsgType.HELLO:
            return ack(f, self.hello[1:])
        if f.type == MsgType.BEGIN:
            self.values = []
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
        return ack(f)
