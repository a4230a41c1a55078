"""Host link error paths and upload rules, against a fake serial port."""

from __future__ import annotations

import numpy as np
import pytest

from symfish.export.table import SetpointTable
from symfish.infra.errors import ExportError, LinkError
from symfish.link.board import Board, RejectedError
from symfish.link.messages import BoardInfo
from symfish.link.protocol import PROTO_VERSION, Frame, MsgType, Reason
from symfish.link.upload import plan_upload, upload, upload_table
from tests.helpers.fake_serial import (
    FakeSerial,
    TableBoard,
    ack,
    encode_frame,
    hello_payload,
    nak,
    status_payload,
)

PORT = "/dev/does-not-exist-symfish"


def table(n: int = 100, top: int = 1800, rate: float = 50.0) -> SetpointTable:
    """Joint a up from 1200 µs to ``top`` and back down (no jump at the wrap), b still."""
    ramp = np.concatenate([np.linspace(1200, top, n - n // 2), np.linspace(top, 1200, n // 2 + 2)[1:-1]])
    pulses = np.stack([ramp, np.full(n, 1500)], axis=1).round().astype(int)
    return SetpointTable(("a", "b"), rate, pulses, (900, 900), (2100, 2100), (1500, 1500))


def session(responder, greeted: bool = True, **kw) -> tuple[Board, FakeSerial]:
    """A Board on a fake port; ``greeted`` skips the automatic HELLO."""
    board = Board("fake0", timeout_s=kw.pop("timeout_s", 0.05), **kw)
    board._serial = FakeSerial(responder)
    if greeted:
        board.info = BoardInfo.from_payload(hello_payload()[1:])
    return board, board._serial


def test_missing_port_names_the_port():
    with pytest.raises(LinkError, match=f"cannot open serial port {PORT}"):
        Board(PORT).open()


def test_silent_board_times_out_after_retries():
    board, fake = session(lambda f: b"", retries=2, timeout_s=0.02)
    with pytest.raises(LinkError, match="fake0 did not answer STATUS .3 tries"):
        board.status()
    assert len(fake.requests) == 3 and board.retransmissions == 2
    assert len({f.seq for f in fake.requests}) == 1  # retries reuse the sequence number


def test_a_session_starts_with_hello_and_hello_keeps_trying():
    board, fake = session(lambda f: b"", greeted=False, timeout_s=0.02, connect_timeout_s=0.1)
    with pytest.raises(LinkError, match="fake0 did not answer HELLO .5 tries"):
        board.stop()
    assert {f.type for f in fake.requests} == {MsgType.HELLO}
    board, fake = session(TableBoard(), greeted=False)
    board.stop()
    assert [f.type for f in fake.requests] == [MsgType.HELLO, MsgType.STOP]


def test_version_mismatch_is_reported():
    board, _ = session(lambda f: ack(f, hello_payload(proto=7)[1:]), greeted=False)
    with pytest.raises(LinkError, match=f"protocol v7 .* this host speaks v{PROTO_VERSION}"):
        board.hello()


def test_rejection_carries_reason_and_detail():
    board, _ = session(lambda f: nak(f, Reason.OUT_OF_LIMITS, 5))
    with pytest.raises(RejectedError, match="fake0 rejected SET: OUT_OF_LIMITS.*detail 5") as e:
        board.set_setpoint(0, 1500)
    assert e.value.reason == Reason.OUT_OF_LIMITS and e.value.detail == 5


def test_corrupted_and_stale_replies_are_ignored_then_retried():
    calls = []

    def flaky(f: Frame) -> bytes:
        calls.append(f.seq)
        if len(calls) == 1:
            bad = bytearray(ack(f))
            bad[2] ^= 0x01
            return bytes(bad) + encode_frame(Frame((f.seq + 7) % 255, MsgType.ACK, b"\x08"))
        return ack(f, status_payload()[:-4] + bytes(4))  # pulses 0 µs

    board, _ = session(flaky)
    status = board.status()
    assert board.retransmissions == 1 and calls[0] == calls[1]
    assert status.mode == "neutral" and status.pulse_us == (0, 0)


def test_bad_frame_nak_triggers_an_immediate_retransmission():
    calls = []

    def noisy(f: Frame) -> bytes:
        calls.append(f)
        if len(calls) == 1:
            return encode_frame(Frame(0xFF, MsgType.NAK, bytes([0, Reason.BAD_FRAME, 1, 0])))
        return ack(f)

    board, _ = session(noisy, timeout_s=5.0)
    board.stop()
    assert board.retransmissions == 1 and len(calls) == 2


def test_out_of_limit_table_is_refused_before_the_port_is_opened():
    bad = table(top=2150)
    with pytest.raises(ExportError, match="outside the servo limits"):
        upload_table(PORT, bad)  # an ExportError, not "cannot open": nothing was tried


def test_rate_must_be_a_whole_number_of_hz_the_board_plays():
    with pytest.raises(ExportError, match="rate_hz"):
        plan_upload(table(rate=30.0))
    with pytest.raises(ExportError, match="rate_hz"):
        plan_upload(table(rate=50.5))


def test_dry_run_plans_without_a_port():
    report = upload_table(PORT, table(100), dry_run=True)
    assert report.dry_run and report.frames == 1 + 7 + 1  # 200 values in chunks of 32
    assert report.bytes_sent > 400 and 0 < report.line_s < 0.1


def test_board_limits_are_checked_before_any_table_byte():
    fake_board = TableBoard(lo=1000, hi=2000)
    board, fake = session(fake_board)
    with pytest.raises(ExportError, match="limits compiled into the board on fake0"):
        upload(board, table(top=2050), progress=False)
    assert [f.type for f in fake.requests] == [MsgType.HELLO]


def test_joint_count_and_length_must_fit_the_board():
    board, fake = session(TableBoard(joints=3))
    with pytest.raises(LinkError, match="drives 3 joints, the table has 2"):
        upload(board, table(), progress=False)
    board, fake = session(TableBoard(max_samples=64))
    with pytest.raises(LinkError, match="at most 64 samples"):
        upload(board, table(100), progress=False)


def test_upload_sends_every_value_in_order_with_progress():
    fake_board = TableBoard()
    board, fake = session(fake_board)
    t = table(100)
    report = upload(board, t, progress=True, start=True)
    assert fake_board.values == t.pulses_us.ravel().tolist() and fake_board.committed
    kinds = [f.type for f in fake.requests]
    # after the commit the host reads STATUS back (identity check), then starts
    assert kinds[:2] == [MsgType.HELLO, MsgType.BEGIN] and kinds[-3:] == [MsgType.COMMIT, MsgType.STATUS, MsgType.START]
    assert report.frames == 9 and report.retransmissions == 0 and report.crc16 == t.crc16


def test_setpoints_outside_the_boards_limits_are_never_sent():
    """The host checks the per-joint limits from HELLO, not only 0..65535 (issue 11)."""
    board, fake = session(lambda f: ack(f))  # limits [900, 2100] µs, 2 joints
    for joint, us, reason in [
        (0, 899, r"\[900, 2100\]"),
        (1, 2101, r"\[900, 2100\]"),
        (0, 70000, "outside"),
        (2, 1500, "joints 0..1"),
        (-1, 1500, "joints 0..1"),
    ]:
        with pytest.raises(LinkError, match=reason):
            board.set_setpoint(joint, us)
    assert fake.requests == []  # nothing went on the wire
    board.set_setpoint(1, 2100)
    assert [f.type for f in fake.requests] == [MsgType.SET]


def test_a_v2_board_is_refused_naming_both_versions():
    board, fake = session(lambda f: ack(f, hello_payload(proto=2)[1:]), greeted=False)
    with pytest.raises(LinkError, match=r"speaks link protocol v2 .* this host speaks v3") as e:
        upload(board, table(), progress=False)
    assert "nothing sent" in str(e.value)
    assert [f.type for f in fake.requests] == [MsgType.HELLO]


def test_upload_checks_the_boards_table_after_the_commit():
    class WrongTable(TableBoard):
        def __call__(self, f: Frame) -> bytes:
            if f.type == MsgType.STATUS:  # the board plays something else
                return ack(f, status_payload(crc=0x1234, length=100, steps=(60, 60)))
            return super().__call__(f)

    board, _ = session(WrongTable())
    with pytest.raises(
        LinkError,
        match=r"does not play the uploaded table after the commit: "
        r"CRC 0x1234 \(expected 0x[0-9a-f]{4}\)$",
    ):
        upload(board, table(), progress=False, max_step_us=(60, 60))


def test_persist_waits_for_the_board_and_reports_a_bad_record():
    board, fake = session(TableBoard())
    t = table()
    report = upload(board, t, progress=True, persist=True)
    assert report.persisted_bytes == 16 + 400
    assert MsgType.PERSIST in [f.type for f in fake.requests]

    class BadRecord(TableBoard):
        def __call__(self, f: Frame) -> bytes:
            if f.type == MsgType.STATUS and self.persisted:
                joints, rate, length, crc, *steps = self.begin
                return ack(f, status_payload(joints, 2, rate, length, crc, tuple(steps), 6))
            return super().__call__(f)

    board, _ = session(BadRecord())
    with pytest.raises(
        LinkError,
        match="did not persist the table: its EEPROM record is "
        r"invalid \(CRC mismatch\)",
    ):
        upload(board, t, progress=False, persist=True)


def test_set_carries_the_failsafe_timeout():
    board, fake = session(lambda f: ack(f))
    board.set_setpoint(0, 1600)
    board.set_setpoint(1, 1400, timeout_s=1.5)
    assert [f.payload for f in fake.requests] == [bytes([0, 0x40, 0x06, 250, 0]), bytes([1, 0x78, 0x05, 0xDC, 0x05])]
    with pytest.raises(LinkError, match="timeout 0 s"):
        board.set_setpoint(0, 1500, timeout_s=0)
