"""Optimisation scenarios as data: ``ocp/*.toml`` → a validated :class:`Scenario`.

A scenario names the model, the wave family, the objective, the servo limits,
the decision variables (bounds, initial guess, scale), the discretisation and
the solver options. :func:`load_scenario` checks the whole file and raises one
:class:`~symfish.infra.errors.ScenarioError` listing every problem.

On a calibrated model (:mod:`symfish.model.band`) the tail-beat frequency ``f`` is
kept inside the model's fitted band by default: its bounds are clipped to it
(a fixed ``f`` outside it is refused), and :attr:`Scenario.band_note` says so;
``[limits] calibrated_band = "widen"`` keeps the file's bounds and sets
:attr:`Scenario.band_warning` when they leave the band.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from symfish.gait.options import ENVELOPES
from symfish.infra.atomic import atomic_write_text
from symfish.infra.errors import BadValue, ModelError, ScenarioError, WaveError
from symfish.model.band import keep_in_band
from symfish.model.bounds import SWIM_POSITION_M
from symfish.model.fish import FishModel
from symfish.model.read import load_model
from symfish.model.validate import Reader, read_toml
from symfish.waves import get_family

__all__ = [
    "Variable",
    "Scenario",
    "load_scenario",
    "scenario_with_model",
    "model_source",
    "KINDS",
    "OBJECTIVES",
    "ENVELOPES",
    "CONTROL_VARIABLES",
]

KINDS = ("point-to-point", "periodic")
OBJECTIVES = ("path-length", "time", "energy", "cost-of-transport", "max-speed")
#: decision variables that are not wave parameters
CONTROL_VARIABLES = ("gain", "duration_s", "tail_beats")
#: Largest magnitude of a variable's bound, start or fixed value (SI): no wave parameter, gain or
#: duration of a fish's swim comes near 1e6 (a frequency of 1 MHz, a swim of 11 days)
_VALUE_LIMIT = 1.0e6


@dataclass(frozen=True)
class Variable:
    """A decision variable in SI units: bounds, initial guess and scale (≈ its size)."""

    name: str
    lower: float
    upper: float
    initial: float
    scale: float


@dataclass(frozen=True)
class Scenario:
    """A validated optimisation scenario (SI units; see the module docstring)."""

    name: str
    description: str
    path: str
    model: FishModel
    wave: str
    kind: str
    objective: str
    start_m: tuple[float, ...]
    start_heading_rad: float
    target_m: tuple[float, ...] | None
    target_tolerance_m: float
    envelope: str
    torque_scale: float
    speed_scale: float
    min_mean_speed_m_s: float
    limit_margin: float
    variables: tuple[Variable, ...]
    fixed: dict[str, float]
    steps_per_period: int
    periods: float
    time_weight: float
    max_iter: int
    tol: float
    hessian: str
    multistart: int
    seed: int
    start_headings_rad: tuple[float, ...]
    band_note: str = ""
    band_warning: str = ""

    def variable(self, name: str) -> Variable:
        """The decision variable called ``name``."""
        for v in self.variables:
            if v.name == name:
                return v
        raise ScenarioError(f"{self.path}: scenario has no variable {name!r}")


def _variables(r: Reader, table: dict, allowed: tuple[str, ...]) -> tuple[tuple[Variable, ...], dict[str, float]]:
    out, fixed = [], {}
    for name, spec in table.items():
        path = f"variables.{name}"
        if name not in allowed:
            r.fail(
                path,
                name,
                "not a parameter of the wave family nor one of "
                + ", ".join(CONTROL_VARIABLES)
                + f"; allowed: {', '.join(allowed)}",
            )
            continue
        if isinstance(spec, int | float) and not isinstance(spec, bool):
            fixed[name] = r.number(table, name, "variables", lo=-_VALUE_LIMIT, hi=_VALUE_LIMIT)
            continue
        if not isinstance(spec, dict):
            r.fail(path, spec, "must be a number (fixed) or a table {lower, upper, initial[, scale]}")
            continue
        r.unknown_keys(spec, {"lower", "upper", "initial", "scale"}, path)
        lo, hi = (r.number(spec, k, path, lo=-_VALUE_LIMIT, hi=_VALUE_LIMIT) for k in ("lower", "upper"))
        init = r.number(spec, "initial", path, lo=-_VALUE_LIMIT, hi=_VALUE_LIMIT)
        if not lo < hi:
            r.fail(f"{path}.upper", hi, f"must exceed lower = {lo:g}")
        elif not lo <= init <= hi:
            r.fail(f"{path}.initial", init, f"must lie in [{lo:g}, {hi:g}]")
        scale = r.number(
            spec, "scale", path, lo=0.0, hi=_VALUE_LIMIT, strict_lo=True, default=max(abs(lo), abs(hi)) or 1.0
        )
        out.append(Variable(name, lo, hi, init, scale))
    return tuple(out), fixed


def _frequency(wave: str) -> str:
    """The name of the family's frequency-role parameter ("" if none or unknown)."""
    try:
        return get_family(wave).frequency or ""
    except WaveError:
        return ""  # reported by _family_parameters


def _in_band(
    r: Reader, model: FishModel | None, variables: tuple[Variable, ...], fixed: dict[str, float], how: str, fname: str
) -> tuple[tuple[Variable, ...], str, str]:
    """The frequency (parameter ``fname``) kept in a calibrated model's band (module docstring):
    (variables, note, warning)."""
    f = next((v for v in variables if v.name == fname), None) if fname else None
    given = (f.lower, f.upper) if f is not None else (fixed[fname],) * 2 if fname in fixed else None
    if model is None or given is None:
        return variables, "", ""
    (lo, hi), _, note, warning = keep_in_band(model, given, None, widen=how == "widen")
    if not note:
        return variables, "", ""
    if f is None:
        if (lo, hi) != given:
            r.fail(f"variables.{fname}", fixed[fname], f"in [{lo:g}, {hi:g}] Hz, {note}")
        return variables, f"{fname} = {fixed[fname]:g} Hz: {note}", warning
    kept = Variable(fname, lo, hi, min(max(f.initial, lo), hi), f.scale)
    note = f"{fname} in {lo:.4g}–{hi:.4g} Hz: {note}; the optimiser does not bound the tail amplitude"
    return tuple(kept if v is f else v for v in variables), note, warning


def _family_parameters(r: Reader, wave: str) -> tuple[str, ...]:
    try:
        return tuple(p.name for p in get_family(wave).params)
    except WaveError as exc:
        r.fail("scenario.wave", wave, str(exc).splitlines()[0])
        return ()


def model_source(name: str, base: Path) -> str | Path:
    """Where ``scenario.model`` points: a bundled name, or a path from the scenario's folder.

    A value ending in ``.toml`` or holding a ``/`` is a file path, read relative
    to the folder of the scenario file (an absolute path stays as it is);
    anything else is the name of a bundled model.
    """
    if name.endswith(".toml") or "/" in name or "\\" in name:
        return base / name
    return name


def _model(r: Reader, name: str, base: Path) -> FishModel | None:
    try:
        return load_model(model_source(name, base))
    except ModelError as exc:
        r.fail("scenario.model", name, str(exc).splitlines()[0])
        return None


def scenario_with_model(
    path: str | Path, model: str | Path, out: str | Path, settings: Mapping[str, int | float] | None = None
) -> Path:
    """Write a copy of the scenario at ``path`` to ``out`` with ``scenario.model`` = ``model``.

    ``model`` is a bundled name or a model file (written as an absolute path);
    the scenario is renamed ``<model name>_<scenario name>`` unless the model is
    the scenario's own. ``settings`` replaces the values of top-level keys of
    its tables by name (e.g. ``{"steps_per_period": 4}``; a key the file lacks
    is an error), so the copy is the scenario actually solved. The copy is
    validated (:func:`load_scenario`) before it is returned, so a model or a
    setting the scenario cannot use fails here.
    """
    path, out = Path(path), Path(out)
    text = path.read_text(encoding="utf-8")
    for key, value in (settings or {}).items():
        text, n = re.subn(
            rf"(?m)^({re.escape(key)}\s*=\s*)[^#\n]*?(\s*(#.*)?)$",
            lambda m, v=value: f"{m.group(1)}{v!r}{m.group(2)}",
            text,
            count=1,
        )
        if n != 1:
            raise bad(str(path), key, "missing", f"a {key} = ... line to replace")
    original = load_scenario(path)
    chosen = load_model(model)
    ref = str(Path(model).resolve()) if Path(model).is_file() else str(model)
    line = f"model = {json.dumps(ref)}"
    text, n = re.subn(r'(?m)^model\s*=\s*"[^"]*"', lambda _: line, text, count=1)
    if n != 1:
        raise bad(str(path), "scenario.model", "missing", 'a model = "..." line to replace')
    if chosen.sha256 != original.model.sha256:
        text = re.sub(r'(?m)^name\s*=\s*"([^"]*)"', f'name = "{chosen.name}_\\1"', text, count=1)
    atomic_write_text(out, text)
    load_scenario(out)
    return out


def _point(r: Reader, t: dict, key: str, path: str, model: FishModel | None) -> tuple[float, ...]:
    """(x, y) for a planar fish; (x, y, z) on a 6-DOF base, where a 2-D point means z = 0."""
    spatial = model is not None and model.base != "planar"
    value = t.get(key) if isinstance(t, dict) else None
    if spatial and isinstance(value, list) and len(value) == 2:
        return (*r.vector(t, key, path, 2, SWIM_POSITION_M), 0.0)
    if spatial:
        return r.vector(t, key, path, 3, SWIM_POSITION_M)
    if isinstance(value, list) and len(value) == 3:
        r.fail(f"{path}.{key}", value, "must be a list of 2 finite numbers (x, y): a planar fish swims in the plane")
        return (0.0, 0.0)
    return r.vector(t, key, path, 2, SWIM_POSITION_M)


def _check_duration(
    r: Reader, kind: str, variables: tuple[Variable, ...], fixed: dict[str, float], periods: object
) -> None:
    """A point-to-point swim needs its length: ``tail_beats`` (T = beats / f) or ``duration_s``, not both.

    ``tail_beats`` may not exceed ``discretisation.periods``: the transcription
    has ``steps_per_period · periods`` RK4 steps, so every beat keeps at least
    ``steps_per_period`` of them.
    """
    if kind != "point-to-point":
        return
    given = {v.name: v.upper for v in variables} | fixed
    if ("tail_beats" in given) == ("duration_s" in given):
        r.fail("variables", sorted(given), "a point-to-point scenario needs exactly one of tail_beats, duration_s")
    elif (
        "tail_beats" in given
        and isinstance(periods, int | float)
        and not isinstance(periods, bool)
        and given["tail_beats"] > periods
    ):
        r.fail(
            "variables.tail_beats",
            given["tail_beats"],
            f"at most discretisation.periods = {periods:g} (each beat needs steps_per_period RK4 steps)",
        )


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file."""
    path = Path(path)
    data, _ = read_toml(path, ScenarioError, "scenario")
    r = Reader(str(path))
    r.unknown_keys(data, {"scenario", "start", "target", "limits", "variables", "discretisation", "solver"}, "")
    s = r.table(data, "scenario", "")
    r.unknown_keys(s, {"name", "description", "model", "wave", "kind", "objective"}, "scenario")
    kind = r.string(s, "kind", "scenario", choices=KINDS)
    wave = r.string(s, "wave", "scenario")
    model = _model(r, r.string(s, "model", "scenario"), path.parent)
    start = r.table(data, "start", "")
    r.unknown_keys(start, {"position_m", "heading_rad", "headings_rad"}, "start")
    target = r.table(data, "target", "", required=kind == "point-to-point")
    r.unknown_keys(target, {"position_m", "tolerance_m"}, "target")
    lim = r.table(data, "limits", "")
    r.unknown_keys(
        lim, {"envelope", "torque_scale", "speed_scale", "min_mean_speed_m_s", "margin", "calibrated_band"}, "limits"
    )
    disc = r.table(data, "discretisation", "")
    r.unknown_keys(disc, {"steps_per_period", "periods", "time_weight"}, "discretisation")
    sol = r.table(data, "solver", "", required=False)
    r.unknown_keys(sol, {"max_iter", "tol", "hessian", "multistart", "seed"}, "solver")
    variables, fixed = _variables(r, r.table(data, "variables", ""), _family_parameters(r, wave) + CONTROL_VARIABLES)
    _check_duration(r, kind, variables, fixed, disc.get("periods"))
    how = r.string(lim, "calibrated_band", "limits", choices=("keep", "widen"), default="keep")
    variables, band_note, band_warning = _in_band(r, model, variables, fixed, how, _frequency(wave))
    headings = start.get("headings_rad", [start.get("heading_rad", 0.0)])
    if (
        not isinstance(headings, list)
        or not headings
        or not all(isinstance(h, int | float) and not isinstance(h, bool) and abs(h) <= 3.2 for h in headings)
    ):
        r.fail("start.headings_rad", headings, "must be a non-empty list of angles in [-3.2, 3.2] (rad)")
        headings = [0.0]
    scenario = Scenario(
        name=r.string(s, "name", "scenario"),
        description=r.string(s, "description", "scenario", default="(no description)"),
        path=str(path),
        model=model,
        wave=wave,
        kind=kind,  # type: ignore[arg-type]
        objective=r.string(s, "objective", "scenario", choices=OBJECTIVES),
        start_m=_point(r, start, "position_m", "start", model),
        start_heading_rad=r.number(start, "heading_rad", "start", lo=-3.2, hi=3.2, default=0.0),
        target_m=_point(r, target, "position_m", "target", model) if kind == "point-to-point" else None,
        target_tolerance_m=r.number(target, "tolerance_m", "target", lo=0.0, hi=1.0, strict_lo=True, default=0.01),
        envelope=r.string(lim, "envelope", "limits", choices=ENVELOPES, default="torque-speed"),
        torque_scale=r.number(lim, "torque_scale", "limits", lo=0.0, hi=1.0, strict_lo=True, default=1.0),
        speed_scale=r.number(lim, "speed_scale", "limits", lo=0.0, hi=1.0, strict_lo=True, default=1.0),
        min_mean_speed_m_s=r.number(lim, "min_mean_speed_m_s", "limits", lo=0.0, hi=10.0, default=0.0),
        limit_margin=r.number(lim, "margin", "limits", lo=0.0, hi=0.5, default=0.05),
        variables=variables,
        fixed=fixed,
        steps_per_period=r.integer(disc, "steps_per_period", "discretisation", lo=4, hi=1000),
        periods=r.number(disc, "periods", "discretisation", lo=0.0, hi=1000.0, strict_lo=True),
        time_weight=r.number(disc, "time_weight", "discretisation", lo=0.0, hi=1e3, default=0.0),
        max_iter=int(r.number(sol, "max_iter", "solver", lo=1, hi=1e5, default=300)),
        tol=r.number(sol, "tol", "solver", lo=0.0, hi=1.0, strict_lo=True, default=1e-6),
        hessian=r.string(sol, "hessian", "solver", choices=("exact", "limited-memory"), default="exact"),
        multistart=int(r.number(sol, "multistart", "solver", lo=1, hi=1000, default=1)),
        seed=int(r.number(sol, "seed", "solver", lo=0, hi=2**31, default=0)),
        start_headings_rad=tuple(float(h) for h in headings),
        band_note=band_note,
        band_warning=band_warning,
    )
    r.raise_if_any(ScenarioError, f"invalid scenario file {path}")
    return scenario


def bad(path: str, field: str, value: object, allowed: str) -> ScenarioError:
    """A one-problem ScenarioError (for checks made after loading)."""
    return ScenarioError(f"invalid scenario file {path}", [BadValue(field, value, allowed, path)])
