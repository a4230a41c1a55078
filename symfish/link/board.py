"""A pyserial session with a symfish table-player board.

:class:`Board` sends one request at a time and waits for its ACK/NAK
(stop-and-wait), retransmitting the same sequence number on a timeout or when
the board reports a corrupted frame; the board answers a repeated sequence
number (and type) from its reply cache, so a retry never runs a request
twice. Every session starts with HELLO (sent automatically if needed), which
clears that cache, so a new session never receives an old session's reply. Every
failure is a :class:`~symfish.infra.errors.LinkError` naming the port and the reason.
"""

from __future__ import annotations

import random
import time
from types import TracebackType
from typing import Any

import serial

from symfish.infra.errors import LinkError
from symfish.link.messages import BoardInfo, BoardStatus
from symfish.link.protocol import (
    DEFAULT_SET_TIMEOUT_MS,
    PROTO_VERSION,
    SEQ_UNSOLICITED,
    Frame,
    FrameError,
    FrameSplitter,
    MsgType,
    decode_frame,
    encode_frame,
    reason_text,
    set_payload,
)

__all__ = ["Board", "RejectedError", "BAUDRATE"]

BAUDRATE = 115200


def _name(kind: int) -> str:
    try:
        return MsgType(kind).name
    except ValueError:
        return f"message type 0x{kind:02x}"


class RejectedError(LinkError):
    """The board answered a request with NAK; ``reason`` and ``detail`` say why."""

    def __init__(self, port: str, request: int, reason: int, detail: int) -> None:
        self.port, self.request, self.reason, self.detail = port, request, reason, detail
        super().__init__(f"board on {port} rejected {_name(request)}: {reason_text(reason)} (detail {detail})")


class Board:
    """One serial session with a board (use as a context manager).

    Parameters
    ----------
    port
        Serial device (``/dev/ttyACM0``, a pty path, or a pyserial URL).
    timeout_s
        How long to wait for each reply before a retry (s).
    retries
        Retransmissions of one request before giving up.
    connect_timeout_s
        How long :meth:`hello` keeps trying, e.g. while an Arduino reboots
        after the port opened (s).
    """

    def __init__(
        self,
        port: str,
        *,
        baudrate: int = BAUDRATE,
        timeout_s: float = 0.3,
        retries: int = 3,
        connect_timeout_s: float = 3.0,
    ) -> None:
        self.port = port
        self.baudrate = baudrate
        self.timeout_s = timeout_s
        self.retries = retries
        self.connect_timeout_s = connect_timeout_s
        self.retransmissions = 0
        self.info: BoardInfo | None = None
        self._seq = random.randrange(SEQ_UNSOLICITED)
        self._serial: Any = None
        self._splitter = FrameSplitter()

    # -- session --------------------------------------------------------------
    def open(self) -> Board:
        """Open the port (no bytes are sent)."""
        try:
            if "://" in self.port:
                self._serial = serial.serial_for_url(self.port, baudrate=self.baudrate, timeout=0)
            else:
                self._serial = serial.Serial(self.port, baudrate=self.baudrate, timeout=0)
        except (serial.SerialException, OSError, ValueError) as exc:
            raise LinkError(f"cannot open serial port {self.port}: {exc}") from None
        return self

    def close(self) -> None:
        """Close the port (idempotent)."""
        if self._serial is not None:
            self._serial.close()
            self._serial = None

    def __enter__(self) -> Board:
        return self.open() if self._serial is None else self

    def __exit__(self, t: type[BaseException] | None, e: BaseException | None, tb: TracebackType | None) -> None:
        self.close()

    # -- transport ------------------------------------------------------------
    def _write(self, data: bytes) -> None:
        try:
            self._serial.write(data)
            self._serial.flush()
        except (serial.SerialException, OSError) as exc:
            raise LinkError(f"writing to {self.port} failed: {exc}") from None

    def _read_reply(self, seq: int, deadline: float) -> Frame | None:
        """The reply with ``seq``, an unsolicited BAD_FRAME NAK, or None on timeout."""
        while True:
            try:
                waiting = self._serial.in_waiting
                data = self._serial.read(waiting or 1)
            except (serial.SerialException, OSError) as exc:
                raise LinkError(f"reading from {self.port} failed: {exc}") from None
            for enc in self._splitter.feed(data):
                try:
                    frame = decode_frame(enc)
                except FrameError:
                    continue  # a corrupted reply: wait, then retry
                if frame.seq in (seq, SEQ_UNSOLICITED) and frame.type in (MsgType.ACK, MsgType.NAK):
                    return frame
            if time.monotonic() >= deadline:
                return None
            if not data:
                time.sleep(0.0002)

    def request(
        self, kind: int, payload: bytes = b"", *, timeout_s: float | None = None, retries: int | None = None
    ) -> bytes:
        """Send one request; return the ACK payload after the echoed type.

        Raises :class:`RejectedError` on NAK and :class:`LinkError` when the
        board does not answer within ``retries`` retransmissions.
        """
        if self._serial is None:
            raise LinkError(f"serial port {self.port} is not open")
        if self.info is None and kind != MsgType.HELLO:
            self.hello()
        self._seq = (self._seq + 1) % SEQ_UNSOLICITED  # 0..254; 255 is unsolicited
        wire = encode_frame(Frame(self._seq, int(kind), payload))
        timeout = self.timeout_s if timeout_s is None else timeout_s
        tries = 1 + (self.retries if retries is None else retries)
        for attempt in range(tries):
            if attempt:
                self.retransmissions += 1
            self._write(wire)
            reply = self._read_reply(self._seq, time.monotonic() + timeout)
            if reply is None or reply.seq == SEQ_UNSOLICITED:
                continue
            if not reply.payload or reply.payload[0] != int(kind):
                continue
            if reply.type == MsgType.NAK:  # type, reason u8, detail u16le
                pad = reply.payload + bytes(3)
                raise RejectedError(self.port, kind, pad[1], int.from_bytes(pad[2:4], "little"))
            return reply.payload[1:]
        raise LinkError(
            f"board on {self.port} did not answer {_name(kind)} "
            f"({tries} tries, {timeout:.2f} s each): is the firmware running at "
            f"{self.baudrate} baud?"
        )

    # -- messages ---------------------------------------------------------------
    def hello(self) -> BoardInfo:
        """Greet the board (retrying for ``connect_timeout_s``) and check its version."""
        tries = max(1, int(self.connect_timeout_s / self.timeout_s))
        data = self.request(MsgType.HELLO, retries=tries - 1)
        info = BoardInfo.from_payload(data)
        if info.proto_version != PROTO_VERSION:
            raise LinkError(
                f"board on {self.port} speaks link protocol v{info.proto_version} "
                f"(firmware {info.fw_version[0]}.{info.fw_version[1]}), this host speaks "
                f"v{PROTO_VERSION}: flash the firmware of this symfish (symfish flash), "
                f"or use the symfish release that speaks v{info.proto_version}; nothing sent"
            )
        self.info = info
        return info

    def status(self) -> BoardStatus:
        """The board's mode, active table, frame counter and current pulses."""
        return BoardStatus.from_payload(self.request(MsgType.STATUS))

    def clear_reset(self) -> int:
        """Tell the board its last reset was seen; return the flags it cleared.

        Until then STATUS reports them (:attr:`BoardStatus.reset_cause`).
        """
        return self.request(MsgType.CLEAR_RESET)[0]

    def start(self) -> None:
        """Play the active table from its first sample."""
        self.request(MsgType.START)

    def stop(self) -> None:
        """Stop playing: every joint goes to its neutral pulse."""
        self.request(MsgType.STOP)

    def set_setpoint(self, joint: int, pulse_us: int, *, timeout_s: float = DEFAULT_SET_TIMEOUT_MS / 1000) -> None:
        """Stop the table and hold ``joint`` at ``pulse_us`` (µs); others hold.

        The board moves there within its slew limit, and returns the joint to
        neutral (within the limit) when no new setpoint for it arrives within
        ``timeout_s`` (s, 0.001..65.535): a host streaming setpoints must send
        each joint faster than that. Joints it does not send hold their pulse
        under the same timeout. Checked on the host first against the joint
        count and the per-joint limits the board reported on HELLO: an
        out-of-limit setpoint is never sent (:class:`LinkError`); the board
        checks again.
        """
        info = self.info if self.info is not None else self.hello()
        if not (isinstance(joint, int) and 0 <= joint < info.joints):
            raise LinkError(
                f"set-setpoint joint {joint!r}: the board on {self.port} drives "
                f"joints 0..{info.joints - 1}; nothing sent"
            )
        lo, hi = info.min_us[joint], info.max_us[joint]
        if not (isinstance(pulse_us, int) and lo <= pulse_us <= hi):
            raise LinkError(
                f"set-setpoint {pulse_us!r} µs for joint {joint} is outside the "
                f"limits of the board on {self.port}, [{lo}, {hi}] µs; nothing sent"
            )
        timeout_ms = round(float(timeout_s) * 1000)
        if not 1 <= timeout_ms <= 0xFFFF:
            raise LinkError(f"set-setpoint timeout {timeout_s!r} s: allowed 0.001..65.535 s; nothing sent")
        self.request(MsgType.SET, set_payload(joint, pulse_us, timeout_ms))

    def persist(self) -> int:
        """Start writing the active uploaded table to EEPROM; return the record's bytes.

        The board writes it in the background (about 3.3 ms a byte) and keeps
        serving requests; :attr:`BoardStatus.stored` says when it is ``valid``.
        """
        return int.from_bytes(self.request(MsgType.PERSIST)[:2], "little")

    def forget(self) -> bool:
        """Invalidate the board's persisted table, so the compiled one plays at power-on.

        Returns True when the persisted table was the one playing: the board
        then restarts (watchdog reset) and comes up stopped with the compiled
        table; the next request greets it again.
        """
        restarted = bool(self.request(MsgType.FORGET)[:1] == b"\x01")
        if restarted:
            self.info = None
        return restarted
