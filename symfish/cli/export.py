"""``symfish export MODEL --wave FAMILY ... --format csv|json|h``: gait → setpoint table file.

One period of the checked gait is resampled to the table rate (a periodic
spline; when the period is not a whole number of table samples it is played
slightly stretched, and the played frequency is printed), repeated
``--periods`` times, calibrated to pulse widths and written atomically with
deterministic bytes. A gait that fails the servo check, or any setpoint
outside a joint's limits, is refused (exit 2, nothing written) unless
``--clip``. A C header the firmware cannot play (rate, joints, size, pulse
range; :mod:`symfish.export.firmware`) is refused with the reason and the board
it would fit; ``--mcu`` checks for one board (also for CSV/JSON, which are
otherwise only warned about).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console

from symfish.cli.args import positive_float, positive_int
from symfish.cli.gait import (
    CheckedGait,
    add_gait_arguments,
    gait_progress,
    print_check,
    solve_checked,
)
from symfish.errors import BadValue, ExportError
from symfish.export import (
    MCUS,
    TABLE_FORMATS,
    PeriodicSamples,
    SetpointTable,
    build_table,
    check_playable,
    clipped_count,
    resample_periodic,
    write_table,
)
from symfish.export.firmware import boards_for
from symfish.export.formats import format_for_path

__all__ = ["add_parser", "run", "checked_table", "one_period", "table_metadata",
           "servo_problems"]

#: Gait samples per period used to build the table (resampled to the table rate).
GAIT_RATE_HZ = 1000.0


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "export", help="write a gait's servo setpoint table (CSV, JSON or C header)",
        description="Solve and check the gait of a body wave, resample one period to the table "
                    "rate and write it. Refuses (nothing written) when the servo check fails or "
                    "a setpoint is outside its limits, unless --clip.")
    add_gait_arguments(p, rate_hz=50.0, rate_help="table rate")
    p.add_argument("--periods", type=positive_int, default=1,
                   help="periods in the table (the one-period loop repeated; default 1)")
    p.add_argument("--format", choices=TABLE_FORMATS,
                   help="table format (default: from the --out suffix, else csv)")
    p.add_argument("--out", metavar="FILE",
                   help="output file (default <model>-<wave>.<format> in the current folder)")
    p.add_argument("--mcu", choices=tuple(MCUS),
                   help="board the table is for (uno: 2 joints, mega: 3); refuses a table it "
                        "cannot play (default: any board, C header only)")
    p.add_argument("--clip", action="store_true",
                   help="clip out-of-limit setpoints and export despite a failed servo check "
                        "(prints how many samples changed)")
    p.add_argument("--gait-rate", type=positive_float, default=GAIT_RATE_HZ, help=argparse.SUPPRESS)
    return p


def servo_problems(cg: CheckedGait) -> list[BadValue]:
    """One problem per exceeded limit: joint, limit, usage and the first time it is exceeded."""
    problems = []
    for j in cg.check.joints:
        for limit in j.violated:
            first = float(j.violations[limit][0])
            problems.append(BadValue(f"joint {j.name}, {limit} limit",
                                    f"{100 * j.usage[limit]:.1f} % (first at t = {first:.3f} s)",
                                    "<= 100 % of the limit"))
    return problems


def one_period(cg: CheckedGait, rate_hz: float) -> tuple[PeriodicSamples, bool]:
    """One period of the gait at ``rate_hz``, and whether it had to be stretched."""
    gait = cg.gait
    if not gait.periodic:
        raise ExportError(f"the {cg.wave.family} gait is not periodic, so it cannot loop "
                          "as a table",
                          [BadValue("wave", cg.wave.family, "a family periodic in t")])
    period = cg.wave.period
    exact = period * rate_hz
    stretch = abs(exact - round(exact)) > 1e-6 * max(exact, 1.0)
    return resample_periodic(gait.t, gait.q, period, rate_hz, stretch=stretch), stretch


def table_metadata(cg: CheckedGait, samples: PeriodicSamples, periods: int) -> dict[str, Any]:
    """Wave family + parameters, and how the table was made from the gait."""
    return {
        "wave": {"family": cg.wave.family, "parameters": dict(cg.wave.params),
                 "direction": cg.wave.direction},
        "gait": {"method": cg.gait.method, "head": cg.gait.head, "periods": periods,
                 "played_f_hz": 1.0 / samples.period_s},
        "servo_check": {"envelope": cg.check.envelope, "passed": cg.check.passed},
    }


def _out_path(args: argparse.Namespace, cg: CheckedGait) -> tuple[Path, str | None]:
    if args.out:
        return Path(args.out), args.format
    fmt = args.format or "csv"
    return Path(f"{cg.model.name}-{cg.wave.family}.{fmt}"), fmt


def checked_table(console: Console, cg: CheckedGait, rate_hz: float, periods: int = 1,
                  clip: bool = False) -> SetpointTable:
    """The table of ``periods`` loops of the gait at ``rate_hz``; ExportError if it fails a check.

    Refuses a gait that fails the servo check unless ``clip`` (then warns);
    prints the played frequency when the period had to be stretched.
    """
    if not cg.check.passed:
        if not clip:
            raise ExportError("the gait fails the servo check; nothing written "
                              "(--clip exports it anyway)", servo_problems(cg))
        console.print("[yellow]warning:[/] the gait fails the servo check; exporting it "
                      "because of --clip")
    samples, stretched = one_period(cg, rate_hz)
    n = samples.angles_rad.shape[0]
    if stretched:
        console.print(f"one period ({cg.wave.period:.6g} s) is {cg.wave.period * rate_hz:.4g} "
                      f"samples at {rate_hz:g} Hz: played as {n} samples, i.e. at "
                      f"{1.0 / samples.period_s:.6g} Hz instead of {cg.wave.params['f']:.6g} Hz",
                      highlight=False, soft_wrap=True)
    angles = np.tile(samples.angles_rad, (periods, 1))
    return build_table(cg.model, angles, rate_hz,
                       metadata=table_metadata(cg, samples, periods), clip=clip)


def _check_uploadable(console: Console, table: SetpointTable, mcu: str | None) -> None:
    """CSV/JSON are for uploads: refuse for ``--mcu``'s board, else warn if no board takes it."""
    if mcu is not None:
        check_playable(table, mcu, compiled=False)
    elif not boards_for(table, compiled=False):
        try:
            check_playable(table, compiled=False)
        except ExportError as exc:
            reasons = "; ".join(str(p) for p in exc.problems)
            console.print(f"[yellow]note:[/] no symfish board can take this table as an "
                          f"upload ({reasons})", highlight=False, soft_wrap=True)


def run(args: argparse.Namespace) -> int:
    if args.periods < 1:
        raise ExportError("invalid table length", [BadValue("--periods", args.periods, ">= 1")])
    console = Console(soft_wrap=True)
    cg = solve_checked(args, args.gait_rate, 1.0, progress=gait_progress())
    print_check(console, cg)
    table = checked_table(console, cg, args.rate, args.periods, args.clip)
    path, fmt = _out_path(args, cg)
    fmt = format_for_path(path, fmt)
    if fmt == "h":
        written = write_table(table, path, fmt, mcu=args.mcu)
    else:
        _check_uploadable(console, table, args.mcu)
        written = write_table(table, path, fmt)
    console.print(f"table: {written} ({table.length} samples × {table.joints} joints at "
                  f"{table.rate_hz:g} Hz, CRC-16 0x{table.crc16:04x})", highlight=False,
                  soft_wrap=True)
    if fmt == "h":
        boards = " or ".join(m.label for m in boards_for(table, compiled=True))
        console.print(f"plays on {boards}: symfish flash {written} --mcu "
                      f"{args.mcu or boards_for(table, compiled=True)[0].key} --port PORT",
                      highlight=False, soft_wrap=True)
    if args.clip:
        per_joint = table.metadata.get("clipped_per_joint", {})
        console.print(f"clipped {clipped_count(table)} sample(s) to the joint and servo limits "
                      f"(per joint: {per_joint})", highlight=False, soft_wrap=True)
    return 0
