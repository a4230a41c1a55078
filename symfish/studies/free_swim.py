"""One free swim with its metrics, as the CLI's ``symfish swim`` runs it.


:func:`run_swim` builds the fish, swims from rest — ``duration_s``, or with
``max_duration_s`` at least ``duration_s`` and until steady
(:mod:`symfish.swim.steady`, :mod:`symfish.swim.settle`) — judges whether it
is steady, measures it over whole beats of the rule's last window (the last
whole beats in the second half of the swim where the rule does not apply)
and optionally writes ``swim.csv`` (the sampled state) and ``swim.png``
(trajectory, joint angles, speed) into a folder.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from symfish.infra.atomic import atomic_write_text
from symfish.infra.fileset import FileSet, remove_stale
from symfish.infra.labelled import check_formats, provenance, write_netcdf
from symfish.model.fish import FishModel
from symfish.model.read import load_model
from symfish.studies.animate import animate_dataset
from symfish.studies.swim_plots import swim_figure
from symfish.swim import metrics as M
from symfish.swim.fish import SwimWave, build_fish, wave_params
from symfish.swim.settle import simulate_until_steady, swim_steady
from symfish.swim.simulate import SwimResult, simulate
from symfish.swim.steady import Steady
from symfish.swim.track import LinkTrack, link_track, swim_dataset
from symfish.swim.units import udunits
from symfish.waves import DEFAULT_WAVE, Wave, wave_for

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["SwimMetrics", "SwimReport", "run_swim", "swim_metrics", "swim_wave", "yaw_chain"]


@dataclass(frozen=True)
class SwimMetrics:
    """Steady-swimming numbers: speed (m/s), stride (body lengths per beat), St (1),
    tail excursion (m, peak to peak), Froude efficiencies (1: simulated, from the
    chain's intended kinematics, continuous-wave (1 + U/c)/2), servo power (W),
    cost of transport (1), path length (m), deviation from a straight line (%).
    """

    mean_speed_m_s: float
    stride_L: float
    strouhal: float
    tail_excursion_m: float
    froude_efficiency: float
    froude_efficiency_chain: float
    froude_efficiency_lighthill: float
    mean_servo_power_W: float
    cost_of_transport: float
    path_length_m: float
    deviation_percent: float


@dataclass(frozen=True)
class SwimReport:
    """The sampled swim, its wave and metrics, the steady rule's verdict (``steady``); its
    link poses, model and the files written."""

    result: SwimResult
    wave: SwimWave
    metrics: SwimMetrics
    steady: Steady = field(default_factory=lambda: Steady(False, "not judged"), compare=False)
    track: LinkTrack | None = field(default=None, compare=False, repr=False)
    model: FishModel | None = field(default=None, compare=False, repr=False)
    files: tuple[Path, ...] = field(default=(), compare=False)

    def to_dataset(self, command: str | None = None) -> xr.Dataset:
        """The swim on (``time_s``, ``link``, ``joint``), the metrics as scalar variables, with units."""
        g = self.wave
        attrs = provenance(
            self.model,
            command,
            study="swim",
            family=g.family,
            f_hz=g.f_hz,
            wavelength_L=g.wavelength_L,
            tail_amplitude_L=g.tail_amplitude_L,
            swim_mode=self.result.meta.get("mode"),
        )
        ds = swim_dataset(self.result, self.track, attrs)
        for name, value in asdict(self.metrics).items():
            ds[name] = ((), value, {"units": udunits(name), "long_name": name.replace("_", " ")})
        s = self.steady
        ds["steady"] = (
            (),
            np.int8(-1 if s.steady is None else int(s.steady)),
            {
                "units": "1",
                "long_name": "steady by symfish.swim.steady: 1 yes, 0 no, -1 the rule does not apply (f = 0)",
                "reason": s.reason,
            },
        )
        if s.measured:
            ds["steady_from_s"] = ((), s.t_from_s, {"units": "s", "long_name": "start of the measured whole beats"})
        return ds


def yaw_chain(model: FishModel) -> tuple[np.ndarray, list[float]]:
    """The fish seen from above: each yaw joint's sign (0 for the others) and the length (m)
    from each yaw joint to the next (the links between them, pitch brackets included).

    For a planar fish every joint is a yaw joint and the lengths are the links' ``-a_m``.
    """
    kinds = model.joint_kinds()
    signs = np.array([float(sign) if kind == "yaw" else 0.0 for kind, sign in kinds])
    lengths: list[float] = []
    for j, joint in enumerate(model.joints):
        if kinds[j][0] == "yaw" or not lengths:
            lengths.append(-joint.a_m)
        else:
            lengths[-1] += -joint.a_m
    return signs, lengths


def _horizontal(
    result: SwimResult, sel: np.ndarray, model: FishModel | None, lengths_m: list[float]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, list[float]]:
    """(COM x y, tip x y, tail heading, yaw-joint angles, their lengths) of the selected samples."""
    nb, q = result.n_base, result.q[sel]
    if nb == 3 or model is None:
        return result.com[sel], result.tip[sel], q[:, nb - 1 :].sum(axis=1), q[:, nb:], lengths_m
    signs, lengths = yaw_chain(model)
    qy = q[:, nb:][:, signs != 0] * signs[signs != 0]
    return result.com[sel][:, :2], result.tip[sel][:, :2], q[:, 3] + qy.sum(axis=1), qy, lengths


def swim_metrics(
    result: SwimResult,
    wave: SwimWave,
    body_length_m: float,
    mass_kg: float,
    lengths_m: list[float],
    model: FishModel | None = None,
    steady: Steady | None = None,
) -> SwimMetrics:
    """Metrics over the whole beats of the steady rule's last window (``steady``, when it
    held both windows; its speed is the window's), else the last whole periods in the
    second half of ``result``.

    On a 6-DOF base (``model`` given) the tail kinematics are those seen from
    above (the yaw joints, :func:`yaw_chain`); speed and path length are 3-D.
    """
    f = wave.f_hz
    if steady is not None and steady.measured:
        sel = result.t >= steady.t_from_s - 1e-9
    else:
        T = 1.0 / f if f > 0 else result.t[-1] / 2
        n = max(1, int((result.t[-1] / 2) / T))
        sel = result.t >= result.t[-1] - n * T - 1e-9
    t, com3 = result.t[sel], result.com[sel]
    com, tip, psi, q_yaw, lengths_m = _horizontal(result, sel, model, lengths_m)
    U = steady.speed_m_s if steady is not None and steady.measured else M.mean_speed(t, com3)
    axis = np.c_[np.cos(psi), np.sin(psi)]
    A = M.tail_excursion(tip, com)
    moving = U > 1e-6 and f > 0
    eta = M.froude_efficiency(t[:-1], tip[:-1], axis[:-1], com[:-1]) if moving else 0.0
    eta_chain = M.chain_froude_efficiency(t[:-1], q_yaw[:-1], lengths_m, U) if moving else 0.0
    eta_lh = M.lighthill_efficiency(U, f, wave.wavelength_L * body_length_m) if moving else 0.0
    power = _mean_positive_power(result, sel)
    dist = M.straight_distance(com3[0], com3[-1])
    return _floats(
        mean_speed_m_s=U,
        stride_L=U / f / body_length_m if f > 0 else 0.0,
        strouhal=M.strouhal(f, A, U) if moving else 0.0,
        tail_excursion_m=A,
        froude_efficiency=eta,
        froude_efficiency_chain=eta_chain,
        froude_efficiency_lighthill=eta_lh,
        mean_servo_power_W=power,
        cost_of_transport=M.cost_of_transport(power * (t[-1] - t[0]), mass_kg, dist) if dist > 0 else 0.0,
        path_length_m=M.path_length(result.com),
        deviation_percent=M.deviation_percent(result.com) if dist > 0 else 0.0,
    )


def _mean_positive_power(result: SwimResult, sel: np.ndarray) -> float:
    """Mean positive servo power (W) over the selected samples: from the work integrated at
    the simulation rate when the swim has it (samples of a fast gait alias), else the samples."""
    t = result.t[sel]
    if result.servo_work is not None and t[-1] > t[0]:
        w = result.servo_work[sel]
        return float((w[-1] - w[0]) / (t[-1] - t[0]))
    return float(np.mean(np.maximum(result.servo_power[sel], 0.0)))


def _floats(**values: float) -> SwimMetrics:
    return SwimMetrics(**{k: float(v) for k, v in values.items()})


def swim_wave(wave: Wave, tail_amplitude_L: float | None = None) -> SwimWave:
    """The swimmer's :class:`SwimWave` of a :class:`~symfish.waves.Wave` (family and parameters).

    ``tail_amplitude_L`` (body lengths) rescales the envelope to that tail
    amplitude; ``None`` swims the wave as given.
    """
    f = wave.frequency_hz if wave.frequency_hz is not None else DEFAULT_WAVE.f_hz
    k = wave.wave_number
    lam = 2 * math.pi / (k * wave.L) if k else DEFAULT_WAVE.wavelength_L
    return SwimWave(wave.family, f, lam, tail_amplitude_L, dict(wave.params), wave.direction)


def run_swim(
    out_dir: str | Path | None = None,
    *,
    model: str | FishModel = "paper_fish",
    wave: Wave | None = None,
    family: str | None = None,
    f_hz: float | None = None,
    wavelength_L: float | None = None,
    tail_amplitude_L: float | None = None,
    duration_s: float = 20.0,
    max_duration_s: float | None = None,
    mode: str = "torque",
    dt_s: float = 1e-3,
    output_dt_s: float = 0.01,
    formats: Sequence[str] = ("csv",),
    animate: bool = False,
    command: str | None = None,
    compiled: bool | None = None,
) -> SwimReport:
    """Swim straight from rest; write the swim's files into ``out_dir`` if given (:func:`write_swim`).

    The wave is ``wave``, or :func:`symfish.waves.wave_for` of ``family``,
    ``f_hz`` and ``wavelength_L`` (default: :data:`symfish.waves.DEFAULT_WAVE`).
    ``tail_amplitude_L`` rescales its envelope to that tail amplitude (body
    lengths); ``None`` (default) swims it as given. ``dt_s`` bounds the integration
    step (chosen from the model). ``max_duration_s`` (s) swims at least ``duration_s``
    and on until steady, at most that long; ``None`` swims exactly ``duration_s``
    (the verdict says whether that was steady). Samples are taken every ``output_dt_s``, or at
    least 40 per tail beat, so the kinematic metrics see the whole beat.
    ``compiled`` (default: a planar fish yes, a 6-DOF fish no — its C build takes
    longer than an interpreted swim of a few tens of seconds) picks the simulator.
    """
    if out_dir is not None:
        remove_stale(out_dir, "swim")  # left by a killed run: gone before this one starts
    m = model if isinstance(model, FishModel) else load_model(model)
    if wave is None:
        wave = wave_for(m.body_length_m, family, None, wavelength_L, f_hz=f_hz)
    sw = swim_wave(wave, tail_amplitude_L)
    fish = build_fish(m, wave.family, mode=mode, direction=wave.direction)
    out_dt = min(output_dt_s, 1.0 / (40.0 * sw.f_hz)) if sw.f_hz > 0 else output_dt_s
    compiled = m.base == "planar" if compiled is None else compiled
    formats = check_formats(formats)
    w = wave_params(fish.model, sw)
    if max_duration_s is None:
        r = simulate(fish.system, w, duration_s, dt_s=dt_s, output_dt_s=out_dt, compiled=compiled)
        verdict = swim_steady(r, sw.f_hz)
    else:
        r, verdict = simulate_until_steady(
            fish.system, w, sw.f_hz, duration_s, max_duration_s, dt_s=dt_s, output_dt_s=out_dt, compiled=compiled
        )
    lengths = [-j.a_m for j in fish.model.joints]
    rep = SwimReport(
        r,
        sw,
        swim_metrics(r, sw, fish.model.body_length_m, fish.model.total_mass_kg, lengths, fish.model, verdict),
        verdict,
        link_track(fish.model, fish.dyn, r),
        fish.model,
    )
    if out_dir is not None:
        files = write_swim(rep, Path(out_dir), formats, animate=animate, command=command)
        rep = replace(rep, files=tuple(files))
    return rep


def write_swim(
    rep: SwimReport,
    out_dir: Path,
    formats: Sequence[str] = ("csv",),
    *,
    animate: bool = False,
    command: str | None = None,
) -> list[Path]:
    """As one set: ``swim.csv`` + ``swim_metrics.csv`` (CSV) and/or ``swim.nc`` (NetCDF,
    :meth:`SwimReport.to_dataset`), ``swim.png`` and with ``animate`` ``swim.gif``; the paths."""
    formats = check_formats(formats)
    with FileSet(out_dir, "swim") as fs:
        if "csv" in formats:
            _csv(rep, fs)
        ds = rep.to_dataset(command) if "nc" in formats or animate else None
        if "nc" in formats:
            write_netcdf(ds, fs.path("swim.nc"))
        swim_figure(rep, fs.path("swim.png"))
        if animate:
            animate_dataset(ds, fs.path("swim.gif"))
    return fs.paths


def _csv(rep: SwimReport, fs: FileSet) -> None:
    r = rep.result
    nj = r.tau.shape[1]
    base = ["x_m", "y_m", "psi_rad"] if r.n_base == 3 else ["x_m", "y_m", "z_m", "psi_rad", "theta_rad", "phi_rad"]
    axes = "xyz"[: r.com.shape[1]]
    head = (
        ["t_s", *base]
        + [f"q{i + 1}_rad" for i in range(nj)]
        + [f"tau{i + 1}_N_m" for i in range(nj)]
        + ["servo_power_W"]
        + [f"com_{a}_m" for a in axes]
        + [f"tip_{a}_m" for a in axes]
    )
    data = np.column_stack([r.t, r.q, r.tau, r.servo_power, r.com, r.tip])
    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    w.writerow(head)
    w.writerows([[f"{v:.9g}" for v in row] for row in data])
    atomic_write_text(fs.path("swim.csv"), fh.getvalue())
    fh = io.StringIO(newline="")
    w = csv.writer(fh)
    w.writerows(asdict(rep.metrics).items())
    s = rep.steady
    w.writerows(
        [
            ("steady", "n/a" if s.steady is None else int(s.steady)),
            ("swim_s", f"{r.t[-1]:.9g}"),
            ("steady_from_s", f"{s.t_from_s:.9g}" if s.measured else "n/a"),
        ]
    )
    atomic_write_text(fs.path("swim_metrics.csv"), fh.getvalue())
