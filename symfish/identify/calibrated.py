"""Write the calibrated model file: the input model's text with fitted [water] values and provenance.

The input file is edited line by line (comments and layout kept): in its
``[water]`` table the fitted coefficients replace the old values (a missing
key is added), ``source`` says where they come from, and a ``[provenance]``
table records the recordings (file name and SHA-256), the date, the
residuals, the standard errors, the covariance of the fitted values (inflated
for correlated frames, :mod:`symfish.identify.uncertainty`, with its factor)
and the fitted band: the recordings' measured tail-beat frequency (Hz) and
tail amplitude (m) ranges (``band_tail_beat_hz``, ``band_tail_amplitude_m``;
:mod:`symfish.model.band` defines them and hands them to the optimiser and the studies). The text is checked with
:func:`symfish.model.parse_model` before it is written (atomically); the input
model is never overwritten.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from symfish.identify.results import Fit
from symfish.infra.atomic import atomic_write_text
from symfish.infra.errors import BadValue, IdentifyError
from symfish.model.fish import FishModel
from symfish.model.read import parse_model
from symfish.water.catalogue import CORE
from symfish.water.records import record

__all__ = ["WATER_KEYS", "Calibration", "calibrated_text", "read_calibration", "write_calibrated"]

#: today's coefficient names → [water] key (every model's: its records' ``key``)
WATER_KEYS = {s.name: s.key for s in CORE}


def _toml_value(v: object) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(type(v))


def _set_in_table(lines: list[str], table: str, values: dict[str, object]) -> list[str]:
    """Replace or add ``key = value`` lines inside ``[table]`` (a replaced line's inline comment and its
    indented continuation lines go with the old value)."""
    start = next((i for i, line in enumerate(lines) if line.strip() == f"[{table}]"), None)
    if start is None:
        raise IdentifyError(f"the model file has no [{table}] table line to edit")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].lstrip().startswith("[")), len(lines))
    todo, dropped = dict(values), set()
    for i in range(start + 1, end):
        m = re.match(r"\s*([A-Za-z0-9_]+)\s*=", lines[i])
        if m and m.group(1) in todo:
            lines[i] = f"{m.group(1)} = {_toml_value(todo.pop(m.group(1)))}"
            j = i + 1  # its comment's indented continuation lines described the old value: they go too
            while j < end and re.match(r"\s+#", lines[j]):
                dropped.add(j)
                j += 1
    lines = [line for i, line in enumerate(lines) if i not in dropped]
    end -= len(dropped)
    insert = [f"{k} = {_toml_value(v)}" for k, v in todo.items()]
    while end > start + 1 and not lines[end - 1].strip():
        end -= 1
    return lines[:end] + insert + lines[end:]


@dataclass(frozen=True)
class Calibration:
    """What a calibrated file's [provenance] says: fitted names, values, covariance (or None), fitted band."""

    fitted: tuple[str, ...]
    values: tuple[float, ...]
    covariance: np.ndarray | None
    tail_beat_hz: tuple[float, float] | None
    tail_amplitude_m: tuple[float, float] | None


def read_calibration(model: FishModel) -> Calibration | None:
    """The calibration recorded in ``model``'s file ([provenance] of ``symfish identify``), None if none.

    A file written before covariance and band were recorded gives None for them.
    """
    if not model.path or not Path(model.path).is_file():
        return None
    prov = tomllib.loads(Path(model.path).read_text(encoding="utf-8")).get("provenance")
    if not isinstance(prov, dict) or "fitted" not in prov:
        return None
    cov = prov.get("covariance")
    k = len(prov["fitted"])
    cov_arr = np.asarray(cov, dtype=float) if cov is not None else None
    if cov_arr is not None and cov_arr.shape != (k, k):
        raise IdentifyError(
            f"{model.path}: invalid calibration covariance",
            [BadValue("provenance.covariance", list(cov_arr.shape), f"{k}×{k} (one per fitted)", str(model.path))],
        )
    band = {
        key: tuple(float(v) for v in prov[key]) if key in prov else None
        for key in ("band_tail_beat_hz", "band_tail_amplitude_m")
    }
    return Calibration(
        tuple(prov["fitted"]),
        tuple(float(v) for v in prov.get("values", [])),
        cov_arr,
        band["band_tail_beat_hz"],
        band["band_tail_amplitude_m"],
    )  # type: ignore[arg-type]


def calibrated_text(
    model: FishModel,
    fit: Fit,
    files: dict[str, str],
    when: str | None = None,
    band: dict[str, tuple[float, float]] | None = None,
) -> str:
    """The calibrated model file's text (``files``: recording path → SHA-256; ``band``: the recordings'
    ``tail_beat_hz`` and ``tail_amplitude_m`` ranges)."""
    if not model.path:
        raise IdentifyError("the model has no source file to calibrate")
    raw = Path(model.path).read_text(encoding="utf-8")
    lines = raw.splitlines()
    values: dict[str, object] = {record(model, n).key: float(v) for n, v in zip(fit.names, fit.values, strict=True)}
    if model.water.friction_law != "quadratic":  # the law swum, and its coefficient even when not fitted
        values.setdefault("friction_coefficient", float(model.water.friction_coefficient))
        values["friction_law"] = model.water.friction_law
    if model.water.terms:  # the optional terms swum (their coefficients' keys come with the fitted values)
        values["terms"] = list(model.water.terms)
    values["source"] = f"symfish identify on {', '.join(Path(f).name for f in files)}"
    lines = _set_in_table(lines, "water", values)
    when = when or _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    prov = [
        "",
        "# Written by `symfish identify` (the values above in [water] are fitted; see identify.json).",
        "[provenance]",
        f"calibrated_from = {_toml_value(Path(model.path).name)}",
        # the input file's own hash (a model changed in memory, e.g. another friction law, carries a suffix)
        f"calibrated_from_sha256 = {_toml_value(model.sha256.split(':', 1)[0])}",
        f"date = {_toml_value(when)}",
        f"recordings = {_toml_value([Path(f).name for f in files])}",
        f"recordings_sha256 = {_toml_value(list(files.values()))}",
        f"fitted = {_toml_value(list(fit.names))}",
        f"values = {_toml_value([float(v) for v in fit.values])}",
        f"std_errors = {_toml_value([float(v) for v in fit.std_errors])}",
        # each fitted coefficient's physical range (its record's), in the order of `fitted`
        f"ranges = {_toml_value([list(record(model, n).range) for n in fit.names])}",
        f"residual_rms_m = {_toml_value([float(v) for v in fit.residual_rms_m.values()])}",
        f"warnings = {_toml_value(list(fit.warnings))}",
    ]
    if fit.covariance is not None:
        prov += [
            f"covariance = {_toml_value([[float(v) for v in row] for row in fit.covariance])}",
            f"covariance_inflation = {_toml_value(float(fit.inflation))}",
        ]
    for key, (lo, hi) in (band or {}).items():
        prov.append(f"band_{key} = {_toml_value([float(lo), float(hi)])}")
    if any(line.strip() == "[provenance]" for line in lines):
        cut = next(i for i, line in enumerate(lines) if line.strip() == "[provenance]")
        lines = lines[:cut]
    text = "\n".join(lines + prov) + "\n"
    try:
        parse_model(tomllib.loads(text), "<calibrated>", hashlib.sha256(text.encode()).hexdigest())
    except tomllib.TOMLDecodeError as exc:  # pragma: no cover - the writer's own bug
        raise IdentifyError(
            "the calibrated model text is not valid TOML", [BadValue("toml", str(exc), "valid")]
        ) from None
    return text


def write_calibrated(
    model: FishModel,
    fit: Fit,
    files: dict[str, str],
    out_dir: str | Path,
    band: dict[str, tuple[float, float]] | None = None,
) -> Path:
    """Write ``out_dir/<model>-calibrated.toml``; refuse to overwrite the input model."""
    target = Path(out_dir) / f"{model.name}-calibrated.toml"
    if model.path and target.resolve() == Path(model.path).resolve():
        raise IdentifyError(
            "refusing to overwrite the input model",
            [BadValue("out", str(out_dir), "a folder other than the model file's, or another name")],
        )
    return atomic_write_text(target, calibrated_text(model, fit, files, band=band))
