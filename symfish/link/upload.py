"""Upload a :class:`~symfish.export.table.SetpointTable` to a board.

The host refuses a table before sending any of it when it breaks its own servo
limits (:meth:`SetpointTable.check_limits`, :class:`ExportError`), when it
moves faster than the slew limit sent with it (:mod:`symfish.link.slew`), when
no board of the firmware contract (:mod:`symfish.export.firmware`: rate 40..100
Hz, joints, RAM buffer, pulse range) can play it, or (after HELLO) when it does
not fit the board that answered: its MCU, joint count, RAM buffer length and
compiled-in limits. After the commit it reads STATUS back and requires the
board's active table to be this one (CRC, length, rate, joints, slew limits);
with ``persist`` it then has the board write it to EEPROM and waits, with
progress, until the board reports the record valid with this table's CRC.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np
from rich.progress import Progress

from symfish.export.firmware import MCUS, RATE_MAX_HZ, RATE_MIN_HZ, check_playable
from symfish.export.table import SetpointTable
from symfish.infra.errors import BadValue, ExportError, LinkError
from symfish.link.board import Board
from symfish.link.messages import BoardInfo, BoardStatus
from symfish.link.protocol import (
    MAX_CHUNK_VALUES,
    Frame,
    MsgType,
    begin_payload,
    chunk_payload,
    encode_frame,
)
from symfish.link.slew import check_slew, default_max_step_us

__all__ = [
    "RATE_MIN_HZ",
    "RATE_MAX_HZ",
    "UploadReport",
    "plan_upload",
    "check_for_board",
    "verify_active",
    "persist_active",
    "upload",
    "upload_table",
]

STALL_S = 5.0
"""An EEPROM write whose progress stops for this long (s) is reported as failed."""


@dataclass(frozen=True)
class UploadReport:
    """What an upload did (or, with ``dry_run``, would do).

    ``line_s`` is the time the request bytes take on the wire at 115200 baud
    (s); ``wall_s`` the measured duration (0 for a dry run); ``max_step_us``
    the slew limit sent (µs per frame, per joint); ``persisted_bytes`` the
    EEPROM record written (0 without ``persist``) in ``persist_s`` seconds.
    """

    frames: int
    bytes_sent: int
    line_s: float
    wall_s: float
    retransmissions: int
    crc16: int
    dry_run: bool
    max_step_us: tuple[int, ...] = ()
    persisted_bytes: int = 0
    persist_s: float = 0.0


def _steps(table: SetpointTable, max_step_us: tuple[int, ...] | None) -> tuple[int, ...]:
    if max_step_us is None:
        return default_max_step_us(table.joints, table.rate_hz)
    return tuple(int(s) for s in max_step_us)


def plan_upload(table: SetpointTable, max_step_us: tuple[int, ...] | None = None) -> list[tuple[MsgType, bytes]]:
    """Check ``table`` and build every request of its upload (begin, chunks, commit).

    ``max_step_us``: the slew limit per joint (µs per frame), e.g.
    :func:`~symfish.link.slew.model_max_step_us`; default
    :func:`~symfish.link.slew.default_max_step_us`.
    """
    table.check_limits()
    check_playable(table, compiled=False, consequence="nothing sent")
    steps = _steps(table, max_step_us)
    check_slew(table, steps, "nothing sent")
    rate = int(round(float(table.rate_hz)))
    values = np.ascontiguousarray(table.pulses_us, dtype=np.int64).ravel().tolist()
    plan = [(MsgType.BEGIN, begin_payload(table.joints, rate, table.length, table.crc16, steps))]
    for off in range(0, len(values), MAX_CHUNK_VALUES):
        plan.append((MsgType.CHUNK, chunk_payload(off, values[off : off + MAX_CHUNK_VALUES])))
    plan.append((MsgType.COMMIT, b""))
    return plan


def check_for_board(table: SetpointTable, info: BoardInfo, port: str) -> None:
    """Refuse a table this board cannot take, before any of it is sent."""
    if info.mcu in {m.name for m in MCUS.values()}:
        check_playable(table, info.mcu, compiled=False, consequence=f"nothing sent to the board on {port}")
    if table.joints != info.joints:
        raise LinkError(f"board on {port} drives {info.joints} joints, the table has {table.joints}")
    if table.length > info.max_samples:
        raise LinkError(
            f"board on {port} ({info.mcu}) holds at most {info.max_samples} samples, the table has {table.length}"
        )
    pulses = np.asarray(table.pulses_us)
    problems = []
    for j, name in enumerate(table.joint_names):
        lo, hi = info.min_us[j], info.max_us[j]
        bad = np.nonzero((pulses[:, j] < lo) | (pulses[:, j] > hi))[0]
        if bad.size:
            problems.append(
                BadValue(
                    f"joint {name} (sample {int(bad[0])}, {bad.size} in all)",
                    int(pulses[bad[0], j]),
                    f"board limits [{lo}, {hi}] µs",
                )
            )
    if problems:
        raise ExportError(f"table exceeds the limits compiled into the board on {port}; nothing sent", problems)


def verify_active(board: Board, table: SetpointTable, max_step_us: tuple[int, ...]) -> BoardStatus:
    """STATUS after a commit; :class:`LinkError` unless the active table is ``table``."""
    st = board.status()
    rate = int(round(float(table.rate_hz)))
    checks = [
        ("source", st.source in ("ram", "persisted"), st.source, "ram or persisted"),
        ("CRC", st.crc16 == table.crc16, f"0x{st.crc16:04x}", f"0x{table.crc16:04x}"),
        ("length", st.length == table.length, st.length, table.length),
        ("rate", st.rate_hz == rate, f"{st.rate_hz} Hz", f"{rate} Hz"),
        ("joints", st.joints == table.joints, st.joints, table.joints),
        ("slew limit", st.max_step_us == tuple(max_step_us), st.max_step_us, tuple(max_step_us)),
    ]
    wrong = [f"{name} {got} (expected {want})" for name, ok, got, want in checks if not ok]
    if wrong:
        raise LinkError(f"board on {board.port} does not play the uploaded table after the commit: {', '.join(wrong)}")
    return st


def persist_active(
    board: Board, table: SetpointTable, *, progress: bool = True, poll_s: float = 0.05, stall_s: float = STALL_S
) -> tuple[int, float]:
    """Have the board write its active table (``table``) to EEPROM; wait until it is valid.

    Returns (record bytes, seconds). The board writes about 3.3 ms a byte
    and keeps answering; the wait ends when STATUS reports the record valid
    with ``table``'s CRC, and fails (:class:`LinkError`) when the board
    reports it invalid or its progress stops for ``stall_s`` seconds.
    """
    t0 = time.monotonic()
    total = board.persist()
    last, moved = -1, time.monotonic()
    with Progress(disable=not progress, transient=True) as bar:
        task = bar.add_task(f"EEPROM of {board.port}", total=total)
        while True:
            st = board.status()
            bar.update(task, completed=st.store_written)
            if st.stored == "valid" and st.stored_crc16 == table.crc16 and st.store_total == total:
                return total, time.monotonic() - t0
            if st.stored != "writing":
                raise LinkError(
                    f"board on {board.port} did not persist the table: its EEPROM "
                    f"record is {st.stored} (CRC 0x{st.stored_crc16:04x}, "
                    f"expected 0x{table.crc16:04x})"
                )
            if st.store_written != last:
                last, moved = st.store_written, time.monotonic()
            elif time.monotonic() - moved > stall_s:
                raise LinkError(
                    f"board on {board.port} stopped writing its EEPROM at byte {last} of {total} for {stall_s:g} s"
                )
            time.sleep(poll_s)


def upload(
    board: Board,
    table: SetpointTable,
    *,
    progress: bool = True,
    start: bool = False,
    persist: bool = False,
    max_step_us: tuple[int, ...] | None = None,
) -> UploadReport:
    """Upload ``table`` over an open session; it plays from the next frame on.

    The board swaps the table in at a frame boundary only after its whole-table
    CRC checks; a failed upload leaves the old table playing. The host then
    checks the board plays it (:func:`verify_active`); ``persist`` also writes
    it to the board's EEPROM (:func:`persist_active`), where it replaces the
    compiled-in table at power-on.
    """
    steps = _steps(table, max_step_us)
    plan = plan_upload(table, steps)
    info = board.hello()
    check_for_board(table, info, board.port)
    t0, retx0 = time.monotonic(), board.retransmissions
    with Progress(disable=not progress, transient=True) as bar:
        task = bar.add_task(f"upload to {board.port}", total=len(plan))
        for kind, payload in plan:
            board.request(kind, payload)
            bar.advance(task)
    verify_active(board, table, steps)
    stored, persist_s = persist_active(board, table, progress=progress) if persist else (0, 0.0)
    if start:
        board.start()
    report = _report(plan, time.monotonic() - t0, board.retransmissions - retx0, table.crc16, False)
    return dataclasses.replace(report, max_step_us=steps, persisted_bytes=stored, persist_s=persist_s)


def _report(plan: list[tuple[MsgType, bytes]], wall: float, retx: int, crc: int, dry: bool) -> UploadReport:
    sent = sum(len(encode_frame(Frame(0, int(k), p))) for k, p in plan)
    return UploadReport(
        frames=len(plan),
        bytes_sent=sent,
        line_s=sent * 10 / 115200,
        wall_s=wall,
        retransmissions=retx,
        crc16=crc,
        dry_run=dry,
    )


def upload_table(
    port: str,
    table: SetpointTable,
    *,
    dry_run: bool = False,
    progress: bool = True,
    start: bool = False,
    persist: bool = False,
    max_step_us: tuple[int, ...] | None = None,
    timeout_s: float = 0.3,
    retries: int = 3,
    connect_timeout_s: float = 3.0,
) -> UploadReport:
    """Check ``table``, then (unless ``dry_run``) open ``port`` and upload it."""
    steps = _steps(table, max_step_us)
    plan = plan_upload(table, steps)
    if dry_run:
        return dataclasses.replace(_report(plan, 0.0, 0, table.crc16, True), max_step_us=steps)
    with Board(port, timeout_s=timeout_s, retries=retries, connect_timeout_s=connect_timeout_s) as board:
        return upload(board, table, progress=progress, start=start, persist=persist, max_step_us=steps)
