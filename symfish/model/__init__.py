"""The fish model: its data (:mod:`~symfish.model.fish`), the file reader (:mod:`~symfish.model.read`),
the schema's field reader and physical bounds (:mod:`~symfish.model.validate`,
:mod:`~symfish.model.bounds`), the marker layout (:mod:`~symfish.model.markers`) and a
calibrated model's fitted band (:mod:`~symfish.model.band`).

All quantities are SI (m, kg, s, rad, N·m); the file names each unit in its keys.
``from symfish.model import FishModel, load_model`` loads only the module the name lives in.
"""

from symfish.infra.lazy import lazy_exports

__all__ = [
    "Water",
    "Servo",
    "Calibration",
    "Link",
    "Joint",
    "FishModel",
    "MarkerLayout",
    "load_model",
    "parse_model",
    "bundled_models",
    "bundled_model_path",
    "MAX_JOINTS",
    "BASES",
]

__getattr__, __dir__ = lazy_exports(
    __name__,
    {
        "symfish.model.fish": (
            "Water",
            "Servo",
            "Calibration",
            "Link",
            "Joint",
            "FishModel",
            "MarkerLayout",
            "MAX_JOINTS",
        ),
        "symfish.model.read": ("load_model", "parse_model", "bundled_models", "bundled_model_path"),
        "symfish.derive.options": ("BASES",),
    },
)
