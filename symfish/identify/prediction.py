"""The predict job (one library function; the CLI and demo call it), and its files.

:func:`run_predict` swims a model with each recording's measured kinematics
and compares the cruising speeds (:class:`~symfish.identify.results.Prediction`
rows, a speed-vs-frequency plot); :func:`write_predictions` writes them as
``predict.json``, :func:`write_predictions_netcdf` as a labelled Dataset.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from symfish.identify.calibrated import read_calibration
from symfish.identify.fit import predict
from symfish.identify.labelled import predictions_dataset
from symfish.identify.results import Prediction
from symfish.identify.run import Progress, load_cases
from symfish.infra.atomic import atomic_write_text
from symfish.infra.labelled import write_netcdf
from symfish.markers.read import MarkerScale
from symfish.model.read import load_model
from symfish.water.records import default_coefficients

__all__ = ["run_predict", "write_predictions", "write_predictions_netcdf"]


def run_predict(
    model_source: str | Path,
    files: Sequence[str | Path],
    fps: float,
    scale: MarkerScale | None,
    head: tuple[int, int],
    plot: str | Path | None = None,
    repair: bool = False,
    progress: Progress | None = None,
) -> list[Prediction]:
    """Measured vs predicted cruising speed of each recording swum by ``model_source``.

    A calibrated model (its file records the fit's covariance, :func:`read_calibration`) gives each
    prediction its 95 % band; any other model gives none (the JSON fields are null).
    """
    model = load_model(model_source)
    replay, cases, _ = load_cases(model, files, fps, scale, head, repair, progress=progress)
    cal = read_calibration(model)
    with_band = cal is not None and cal.covariance is not None
    preds = predict(
        replay,
        cases,
        default_coefficients(model),
        cal.covariance if with_band else None,
        cal.fitted if with_band else (),
    )
    if plot is not None:
        from symfish.identify.plots import plot_speeds  # Matplotlib: only when a plot is asked for

        plot_speeds(preds, plot, f"{model.name}: measured vs predicted speed")
    return preds


def write_predictions(preds: Sequence[Prediction], path: str | Path) -> Path:
    """``{"recordings": [{file, tail_beat_hz, measured_speed_m_s, predicted_speed_m_s, predicted_speed_low_m_s,
    predicted_speed_high_m_s, error_pct}], "mean_abs_error_pct", "band_coverage"}`` (the band fields null, and
    ``band_coverage`` null, without a calibration covariance; coverage = the fraction of measured speeds
    inside their band)."""
    rows = [p.as_dict() for p in preds]
    mean = float(np.mean([abs(p.error_pct) for p in preds])) if preds else None
    banded = [p for p in preds if p.predicted_speed_low_m_s is not None]
    coverage = (
        float(
            np.mean([p.predicted_speed_low_m_s <= p.measured_speed_m_s <= p.predicted_speed_high_m_s for p in banded])
        )
        if banded
        else None
    )
    return atomic_write_text(
        path, json.dumps({"recordings": rows, "mean_abs_error_pct": mean, "band_coverage": coverage}, indent=2) + "\n"
    )


def write_predictions_netcdf(model_source: str | Path, preds: Sequence[Prediction], path: str | Path) -> Path:
    """The predictions as a labelled NetCDF Dataset (:func:`~symfish.identify.labelled.predictions_dataset`)."""
    return write_netcdf(predictions_dataset(load_model(model_source), preds), path)
