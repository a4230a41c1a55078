"""Upload a :class:`~symfish.export.table.SetpointTable` to a board.

The host refuses a table before sending any of it when it breaks its own servo
limits (:meth:`SetpointTable.check_limits`, :class:`ExportError`), when no
board of the firmware contract (:mod:`symfish.export.firmware`: rate 40..100
Hz, joints, RAM buffer, pulse range) can play it, or (after HELLO) when it does
not fit the board that answered: its MCU, joint count, RAM buffer length and
compiled-in limits.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from rich.progress import Progress

from symfish.errors import BadValue, ExportError, LinkError
from symfish.export.firmware import MCUS, RATE_MAX_HZ, RATE_MIN_HZ, check_playable
from symfish.export.table import SetpointTable
from symfish.link.board import Board
from symfish.link.messages import BoardInfo
from symfish.link.protocol import (
    MAX_CHUNK_VALUES,
    Frame,
    MsgType,
    begin_payload,
    chunk_payload,
    encode_frame,
)

__all__ = ["RATE_MIN_HZ", "RATE_MAX_HZ", "UploadReport", "plan_upload", "check_for_board",
           "upload", "upload_table"]

@dataclass(frozen=True)
class UploadReport:
    """What an upload did (or, with ``dry_run``, would do).

    ``line_s`` is the time the request bytes take on the wire at 115200 baud
    (s); ``wall_s`` the measured duration (0 for a dry run).
    """

    frames: int
    bytes_sent: int
    line_s: float
    wall_s: float
    retransmissions: int
    crc16: int
    dry_run: bool


def plan_upload(table: SetpointTable) -> list[tuple[MsgType, bytes]]:
    """Check ``table`` and build every request of its upload (begin, chunks, commit)."""
    table.check_limits()
    check_playable(table, compiled=False, consequence="nothing sent")
    rate = int(round(float(table.rate_hz)))
    values = np.ascontiguousarray(table.pulses_us, dtype=np.int64).ravel().tolist()
    plan = [(MsgType.BEGIN, begin_payload(table.joints, rate, table.length, table.crc16))]
    for off in range(0, len(values), MAX_CHUNK_VALUES):
        plan.append((MsgType.CHUNK, chunk_payload(off, values[off:off + MAX_CHUNK_VALUES])))
    plan.append((MsgType.COMMIT, b""))
    return plan


def check_for_board(table: SetpointTable, info: BoardInfo, port: str) -> None:
    """Refuse a table this board cannot take, before any of it is sent."""
    if info.mcu in {m.name for m in MCUS.values()}:
        check_playable(table, info.mcu, compiled=False,
                       consequence=f"nothing sent to the board on {port}")
    if table.joints != info.joints:
        raise LinkError(
            f"board on {port} drives {info.joints} joints, the table has {table.joints}")
    if table.length > info.max_samples:
        raise LinkError(
            f"board on {port} ({info.mcu}) holds at most {info.max_samples} samples, "
            f"the table has {table.length}"
        )
    pulses = np.asarray(table.pulses_us)
    problems = []
    for j, name in enumerate(table.joint_names):
        lo, hi = info.min_us[j], info.max_us[j]
        bad = np.nonzero((pulses[:, j] < lo) | (pulses[:, j] > hi))[0]
        if bad.size:
            problems.append(BadValue(f"joint {name} (sample {int(bad[0])}, {bad.size} in all)",
                                    int(pulses[bad[0], j]), f"board limits [{lo}, {hi}] µs"))
    if problems:
        raise ExportError(f"table exceeds the limits compiled into the board on {port}; "
                          "nothing sent", problems)


def upload(board: Board, table: SetpointTable, *, progress: bool = True,
           start: bool = False) -> UploadReport:
    """Upload ``table`` over an open session; it plays from the next frame on.

    The board swaps the table in at a frame boundary only after its whole-table
    CRC checks; a failed upload leaves the old table playing.
    """
    plan = plan_upload(table)
    info = board.hello()
    check_for_board(table, info, board.port)
    t0, retx0 = time.monotonic(), board.retransmissions
    with Progress(disable=not progress, transient=True) as bar:
        task = bar.add_task(f"upload to {board.port}", total=len(plan))
        for kind, payload in plan:
            board.request(kind, payload)
            bar.advance(task)
    if start:
        board.start()
    return _report(plan, time.monotonic() - t0, board.retransmissions - retx0, table.crc16, False)


def _report(plan: list[tuple[MsgType, bytes]], wall: float, retx: int, crc: int,
            dry: bool) -> UploadReport:
    sent = sum(len(encode_frame(Frame(0, int(k), p))) for k, p in plan)
    return UploadReport(frames=len(plan), bytes_sent=sent, line_s=sent * 10 / 115200,
                        wall_s=wall, retransmissions=retx, crc16=crc, dry_run=dry)


def upload_table(port: str, table: SetpointTable, *, dry_run: bool = False,
                 progress: bool = True, start: bool = False, timeout_s: float = 0.3,
                 retries: int = 3, connect_timeout_s: float = 3.0) -> UploadReport:
    """Check ``table``, then (unless ``dry_run``) open ``port`` and upload it."""
    plan = plan_upload(table)
    if dry_run:
        return _report(plan, 0.0, 0, table.crc16, True)
    with Board(port, timeout_s=timeout_s, retries=retries,
               connect_timeout_s=connect_timeout_s) as board:
        return upload(board, table, progress=progress, start=start)
