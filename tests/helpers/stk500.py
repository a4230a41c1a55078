"""Stand-ins for the Arduino bootloaders behind a pty, for tests with the real avrdude.

:class:`Optiboot` (Uno) answers the subset of STK500 v1 that Optiboot
implements (sync, parameters, device setup, load address, program/read page,
read signature, universal); :class:`Stk500v2Boot` (Mega) the subset of
STK500 v2 that the Mega's stk500boot implements (sign-on, parameters, ISP
program mode, load address, program/read flash, signature and fuse reads).
Both keep the flash they were sent, so a test can run avrdude with the
exact ``-c arduino -p m328p`` / ``-c wiring -p m2560 -D`` options and compare
what arrived with the hex.
"""

from __future__ import annotations

import os
import pty
import select
import threading
import tty

INSYNC, OK, EOP = 0x14, 0x10, 0x20
SIGNATURE_M328P = bytes([0x1E, 0x95, 0x0F])
#: command byte → fixed argument bytes before the EOP (PROG_PAGE is variable)
ARGS = {0x30: 0, 0x41: 1, 0x42: 20, 0x45: 5, 0x50: 0, 0x51: 0, 0x55: 2, 0x56: 4, 0x74: 3, 0x75: 0}


class _PtyDevice:
    """A pty whose other end a thread serves; ``.port`` is its path, ``.flash`` the memory."""

    def __init__(self, flash_bytes: int) -> None:
        self.flash = bytearray(b"\xff" * flash_bytes)
        self.commands: list[int] = []
        self._address = 0
        self._buf = bytearray()
        self._stop = threading.Event()
        self._master, self._slave = pty.openpty()
        tty.setraw(self._slave)
        self.port = os.ttyname(self._slave)
        self._thread = threading.Thread(target=self._serve, daemon=True)

    def __enter__(self) -> Optiboot:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        os.close(self._master)
        os.close(self._slave)

    def _serve(self) -> None:
        while not self._stop.is_set():
            ready, _, _ = select.select([self._master], [], [], 0.05)
            if not ready:
                continue
            try:
                self._buf += os.read(self._master, 4096)
            except OSError:
                return
            while (reply := self._next()) is not None:
                os.write(self._master, reply)

    def _next(self) -> bytes | None:  # pragma: no cover - each protocol defines it
        raise NotImplementedError


class Optiboot(_PtyDevice):
    """The Uno's bootloader (STK500 v1, ATmega328P); a context manager."""

    def __init__(self) -> None:
        super().__init__(32 * 1024)

    def _next(self) -> bytes | None:
        """The reply to the first whole command in the buffer (None: incomplete)."""
        buf = self._buf
        if not buf:
            return None
        cmd = buf[0]
        if cmd == 0x64:  # PROG_PAGE: size (big endian), memory type, data
            if len(buf) < 4:
                return None
            n = 5 + (buf[1] << 8 | buf[2])
        else:
            n = 2 + ARGS.get(cmd, 0)
        if len(buf) < n:
            return None
        frame, self._buf = bytes(buf[:n]), buf[n:]
        self.commands.append(cmd)
        if frame[-1] != EOP:
            return bytes([0x15])  # NOSYNC, as Optiboot's verifySpace would reset
        return bytes([INSYNC]) + self._answer(cmd, frame[1:-1]) + bytes([OK])

    def _answer(self, cmd: int, args: bytes) -> bytes:
        if cmd == 0x41:  # GET_PARAMETER: hardware/software version, else 3
            return bytes([{0x81: 8, 0x82: 3}.get(args[0], 3)])
        if cmd == 0x55:  # LOAD_ADDRESS (little endian, words)
            self._address = 2 * (args[0] | args[1] << 8)
        elif cmd == 0x56:  # UNIVERSAL: Optiboot answers 0
            return b"\x00"
        elif cmd == 0x64 and args[2:3] == b"F":
            data = args[3:]
            self.flash[self._address : self._address + len(data)] = data
        elif cmd == 0x74:
            size = args[0] << 8 | args[1]
            return bytes(self.flash[self._address : self._address + size])
        elif cmd == 0x75:
            return SIGNATURE_M328P
        return b""


SIGNATURE_M2560 = bytes([0x1E, 0x98, 0x01])


class Stk500v2Boot(_PtyDevice):
    """The Mega's bootloader (STK500 v2 messages, ATmega2560); a context manager.

    Message: 0x1B, seq, size (big endian), 0x0E, body, XOR checksum of all
    the bytes before it; the answer repeats seq, its body is the command
    byte, a status (0 = OK) and any data.
    """

    def __init__(self) -> None:
        super().__init__(256 * 1024)

    def _next(self) -> bytes | None:
        buf = self._buf
        start = buf.find(0x1B)
        if start < 0:
            self._buf.clear()
            return None
        del buf[:start]
        if len(buf) < 5:
            return None
        size = buf[2] << 8 | buf[3]
        if len(buf) < 6 + size:
            return None
        msg, self._buf = bytes(buf[: 6 + size]), buf[6 + size :]
        body = msg[5:-1]
        self.commands.append(body[0])
        answer = bytes([body[0], 0x00]) + self._answer(body)
        head = bytes([0x1B, msg[1], len(answer) >> 8, len(answer) & 0xFF, 0x0E]) + answer
        check = 0
        for b in head:
            check ^= b
        return head + bytes([check])

    def _answer(self, body: bytes) -> bytes:
        cmd = body[0]
        if cmd == 0x01:  # SIGN_ON
            return bytes([8]) + b"AVRISP_2"
        if cmd == 0x03:  # GET_PARAMETER: hardware 2, software 2.10, others 0
            return bytes([{0x90: 2, 0x91: 2, 0x92: 10}.get(body[1], 0)])
        if cmd == 0x06:  # LOAD_ADDRESS: big-endian word address, bit 31 = extended
            self._address = 2 * (int.from_bytes(body[1:5], "big") & 0x7FFFFFFF)
        elif cmd == 0x13:  # PROGRAM_FLASH_ISP: size, mode, delay, 3 cmds, 2 polls, data
            n = body[1] << 8 | body[2]
            self.flash[self._address : self._address + n] = body[10 : 10 + n]
            self._address += n
        elif cmd == 0x14:  # READ_FLASH_ISP
            n = body[1] << 8 | body[2]
            data = bytes(self.flash[self._address : self._address + n])
            self._address += n
            return data + b"\x00"
        elif cmd == 0x1B:  # READ_SIGNATURE_ISP: index in the 3rd SPI byte
            return bytes([SIGNATURE_M2560[body[4] % 3], 0x00])
        elif cmd in (0x18, 0x1A):  # READ_FUSE_ISP / READ_LOCK_ISP
            return b"\xff\x00"
        elif cmd == 0x1D:  # SPI_MULTI: numTx, numRx, rxStart, tx...
            return bytes(body[2]) + b"\x00"
        return b""
