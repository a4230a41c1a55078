"""Serial link to the symfish table-player firmware (codegen/firmware).

- :mod:`.protocol`: frames (COBS, CRC-16/XMODEM, sequence numbers, types, reasons);
- :mod:`.board`: a pyserial session (hello, status, start, stop, setpoints);
- :mod:`.upload`: checked table uploads with progress bar and dry run;
- :mod:`.simulator`: the firmware in simavr, behind a pty, for tests and demos.
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "Board",
    "BoardInfo",
    "BoardStatus",
    "Frame",
    "FrameError",
    "MsgType",
    "Reason",
    "RejectedError",
    "UploadReport",
    "decode_frame",
    "encode_frame",
    "plan_upload",
    "upload",
    "upload_table",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.link.board": ("Board", "RejectedError"),
        "symfish.link.messages": ("BoardInfo", "BoardStatus"),
        "symfish.link.protocol": ("Frame", "FrameError", "MsgType", "Reason", "decode_frame", "encode_frame"),
        "symfish.link.upload": ("UploadReport", "plan_upload", "upload", "upload_table"),
    },
)
