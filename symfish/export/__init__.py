"""Setpoint tables: calibration (rad → µs), periodic resampling, export formats.

Data flow: joint angles (rad, N × J) → :func:`build_table` (limits checked,
or clipped on request) → :class:`SetpointTable` → :func:`write_table` (CSV,
JSON or C header; atomic, deterministic bytes). :mod:`.firmware` states what
the firmware plays (rates, joints per board, table sizes, pulse range).
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "gait_table",
    "GaitTable",
    "FreeSwimCheck",
    "servo_problems",
    "write_tables",
    "TABLE_FORMATS",
    "MCUS",
    "Mcu",
    "check_playable",
    "get_mcu",
    "playable_problems",
    "SetpointTable",
    "table_crc16",
    "table_sha256",
    "angles_to_pulses",
    "pulses_to_angles",
    "build_table",
    "clipped_count",
    "resample_periodic",
    "PeriodicSamples",
    "atomic_write_bytes",
    "atomic_write_text",
    "write_table",
    "read_table",
    "render_table",
    "write_csv",
    "write_json",
    "write_c_header",
    "read_csv",
    "read_json",
    "table_to_csv",
    "table_to_json",
    "table_to_c_header",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.export.atomic": ("atomic_write_bytes", "atomic_write_text"),
        "symfish.export.calibrate": ("angles_to_pulses", "build_table", "clipped_count", "pulses_to_angles"),
        "symfish.export.firmware": ("MCUS", "Mcu", "check_playable", "get_mcu", "playable_problems"),
        "symfish.export.formats": (
            "TABLE_FORMATS",
            "read_csv",
            "read_json",
            "read_table",
            "render_table",
            "table_to_c_header",
            "table_to_csv",
            "table_to_json",
            "write_c_header",
            "write_csv",
            "write_json",
            "write_table",
        ),
        "symfish.export.gait_tables": (
            "FreeSwimCheck",
            "GaitTable",
            "gait_table",
            "servo_problems",
            "write_tables",
        ),
        "symfish.export.resample": ("PeriodicSamples", "resample_periodic"),
        "symfish.export.table": ("SetpointTable", "table_crc16", "table_sha256"),
    },
)
