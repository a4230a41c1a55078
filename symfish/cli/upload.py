"""``symfish upload TABLE --port PORT``: send a setpoint table to the board over serial."""

from __future__ import annotations

import argparse

from rich.console import Console

from symfish.export import read_table

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser("upload", help="upload a setpoint table (CSV or JSON) to the firmware",
                       description="Check a table against its servo limits, then upload it over "
                                   "the serial link (COBS frames, CRC-16, acknowledged chunks).")
    p.add_argument("table", help="table file written by `symfish export` (.csv or .json)")
    p.add_argument("--port", required=True, help="serial port, e.g. /dev/ttyACM0")
    p.add_argument("--dry-run", action="store_true", help="check and plan the upload, send nothing")
    p.add_argument("--start", action="store_true", help="start playing after the commit")
    p.add_argument("--timeout", type=float, default=0.3, help="reply timeout per frame (s)")
    p.add_argument("--retries", type=int, default=3, help="retransmissions per frame")
    return p


def run(args: argparse.Namespace) -> int:
    from symfish.link.upload import upload_table

    table = read_table(args.table)
    table.check_limits()  # the host refuses a bad table before anything is sent
    report = upload_table(args.port, table, dry_run=args.dry_run, start=args.start,
                          timeout_s=args.timeout, retries=args.retries)
    verb = "would send" if report.dry_run else "sent"
    Console().print(f"{verb} {report.frames} frames, {report.bytes_sent} bytes "
                    f"({report.line_s:.3f} s on the wire at 115200 baud), table CRC 0x{report.crc16:04x}, "
                    f"{report.retransmissions} retransmissions")
    return 0
