"""Swim a model with a recording's measured body motion, and the exact sensitivities to the coefficients.

The swimmer is a :class:`symfish.swim.spec.SwimSpec` in prescribed mode (the lean path) with
the joint motion :func:`symfish.markers.gait.fourier_motion` and the
hydrodynamic coefficients as runtime inputs (:mod:`symfish.swim.coefficients`).
One compiled C library, ``frame(x, S, p) → (x⁺, S⁺)``, advances the state
``x`` and its sensitivity ``S = ∂x/∂(c, v₀)`` (n_x × 7: the 4 coefficients and
the 3 initial base velocities) by one video frame: ``substeps`` classical RK4
steps ``x ← G(x)``, and ``S ← G_x S + G_c E`` by the chain rule through the
four stages, each stage ``K = f_x S_stage + f_c E`` with ``f_x``, ``f_c`` the
exact (SX AD) Jacobians of the right-hand side at that stage (``E`` selects
the coefficient columns) — the derivative of the discrete swim itself, not a
finite difference. The same library serves every recording (the Fourier
coefficients and f are in ``p``) and every coefficient value. The swimmer is
built ``lean`` (the base rows by Newton–Euler, two dynamics for the added
mass), and each stage carries its own SX Jacobians rather than a
forward-mode ``jtimes`` of the whole step, so the C stays small; it is
compiled with clang -O1 (:data:`REPLAY_FLAGS`). A whole
recording is one call (:meth:`Replay.rollout`: CasADi loops the frames).
The library is cached with a manifest (its path and the parameter layout,
keyed by the model's description, the replay's settings and the symfish
sources it follows from): a later process loads it without deriving the
model or composing the swim (a warm ``symfish identify`` spent ~1 s there).

Start (the measured initial state): the base pose from the head markers at the
first frame, its velocity from a smooth fit (quadratic plus two harmonics of
the tail-beat frequency) over the first two beats, differentiated at t = 0.
The velocity is the least-known part of it (tracking noise, differentiated),
so :func:`symfish.identify.fit.identify` refines it per recording as a
nuisance parameter (``S``'s last three columns).
ASSUMED: the front head marker is at the nose; the simulated head markers sit
on the head axis at the nose and ``head_distance_m`` behind it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
from pathlib import Path

import casadi as ca
import numpy as np

from symfish import __version__
from symfish.compile.cache import build_library, cache_dir, generate_c, load_external, toolchain_key
from symfish.identify.cases import N_START, Replay, ReplayCase
from symfish.infra.atomic import atomic_write_text
from symfish.infra.errors import BadValue, IdentifyError, SymfishError
from symfish.markers.gait import fourier_motion
from symfish.markers.measured import MeasuredGait, fourier_basis
from symfish.markers.read import Recording
from symfish.markers.summary import HeadTrack, head_track
from symfish.model.fish import FishModel
from symfish.swim.spec import SwimSpec
from symfish.swim.swimmer import ParamLayout, SwimSystem
from symfish.water.records import coefficient_names

__all__ = ["build_replay", "replay_case", "initial_state"]


#: compiler flags of the replay's C: clang -O1 gave the shortest compile + fit of -O0 to -O2 and gcc
#: (the figures: benchmarks/HISTORY.md)
REPLAY_FLAGS = ("-O1", "-fPIC", "-shared")
REPLAY_COMPILERS = ("clang",)  #: tried before gcc; ``$CC`` still wins


def _stage(system: SwimSystem, nc: int) -> ca.Function:
    """``(x, p) → (f, ∂f/∂x', ∂f/∂c)``: the ODE's right-hand side and its exact Jacobians (SX AD,
    structural zeros skipped), ``x'`` the state without its first entry, time, and ``c`` the last
    ``nc`` entries of ``p``. Time depends on no coefficient nor start velocity (``S``'s time row
    stays zero), so ``∂f/∂t`` — a derivative through the whole prescribed gait, a quarter of
    the stage's instructions — is never needed: dropped, the sensitivities are the same bits.
    Common subexpressions are computed once (:func:`casadi.cse`)."""
    rhs = system.functions["rhs"]
    x, p = ca.SX.sym("x", system.n_x), ca.SX.sym("p", system.n_p)
    f = rhs(x, p)
    jacobians = [ca.jacobian(f, x[1:]), ca.jacobian(f, p[system.n_p - nc :])]
    # common subexpressions computed once (the Jacobians repeat the rhs's and each other's): the same
    # operations on the same operands, so the same bits, in ~17 % fewer instructions (srl_tendon_fish)
    return ca.Function("replay_stage", [x, p], ca.cse([f, *jacobians]))


def _rk4_frame(system: SwimSystem, nc: int, h: float) -> ca.Function:
    """One RK4 step of ``x`` and of ``S = ∂x/∂(c, v₀)``: each stage ``K = f_x S_stage + f_c E``
    (``f_x`` without the time column, ``S_stage`` without the time row: :func:`_stage`)."""
    stage, ns = _stage(system, nc), nc + N_START
    x, S, p = ca.MX.sym("x", system.n_x), ca.MX.sym("S", system.n_x, ns), ca.MX.sym("p", system.n_p)

    def at(xs: ca.MX, Ss: ca.MX) -> tuple[ca.MX, ca.MX]:
        f, fx, fc = stage(xs, p)
        return f, fx @ Ss[1:, :] + ca.horzcat(fc, ca.MX(system.n_x, N_START))

    k1, K1 = at(x, S)
    k2, K2 = at(x + h / 2 * k1, S + h / 2 * K1)
    k3, K3 = at(x + h / 2 * k2, S + h / 2 * K2)
    k4, K4 = at(x + h * k3, S + h * K3)
    return ca.Function(
        "replay_step", [x, S, p], [x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4), S + h / 6 * (K1 + 2 * K2 + 2 * K3 + K4)]
    )


def _system(model: FishModel, order: int) -> SwimSystem:
    """The replay's swimmer: prescribed mode, lean, runtime coefficients, the Fourier gait of ``order``."""
    # the derivation (SymEngine) and the swim's parts only when a replay is built, not when a cached
    # one is loaded
    from symfish.compile.build import build_dynamics
    from symfish.swim.compose import compose_swim

    spec = SwimSpec(model, build_dynamics(model), fourier_motion(model.n_joints, order), coefficients=True, lean=True)
    return compose_swim(spec)


#: the symfish sources a replay's C follows from (the model, its derivation and compilation, the swim,
#: the water, the gait and wave parts the swim uses, the infrastructure they share): a change to any
#: of them is a new cache entry
_SOURCES = ("compile", "derive", "gait", "infra", "markers", "model", "swim", "water", "waves")


def _code_hash() -> str:
    root = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    files = [root / "__init__.py", root / "identify" / "replay.py", root / "identify" / "cases.py"]
    for path in files + sorted(p for folder in _SOURCES for p in (root / folder).rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()


def _manifest(model: FishModel, fps: float, order: int, substeps: int) -> Path:
    """The cache manifest of this replay: keyed by the model's full description (not only its file's
    hash: a model changed in code is another model), the frame rate, order and substeps, the compiler
    choice and toolchain (:func:`~symfish.compile.cache.toolchain_key`), symfish's and CasADi's versions
    and :func:`_code_hash`."""
    ident = "|".join(
        [
            hashlib.sha256(repr(model).encode()).hexdigest(),
            model.sha256,
            repr(float(fps)),
            str(order),
            str(substeps),
            os.environ.get("CC", ""),
            *REPLAY_COMPILERS,
            *REPLAY_FLAGS,
            toolchain_key(REPLAY_FLAGS, REPLAY_COMPILERS),
            __version__,
            ca.__version__,
            _code_hash(),
        ]
    )
    return cache_dir() / f"replay_{model.name}_{order}-{hashlib.sha256(ident.encode()).hexdigest()[:16]}.json"


def _from_cache(model: FishModel, manifest: Path, fps: float, order: int, substeps: int) -> Replay | None:
    """The replay whose library and layout the manifest records, or None (missing, unreadable, stale)."""
    try:
        meta = json.loads(manifest.read_text())
        library, name = Path(meta["library"]), meta["name"]
        layout = ParamLayout(
            int(meta["n_wave_params"]),
            tuple(float(v) for v in meta["controller_params"]),
            tuple(str(v) for v in meta["coefficient_names"]),
            tuple(float(v) for v in meta["default_coefficients"]),
        )
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not library.is_file():
        return None
    frame = load_external([name], library)[name]
    return Replay(model, order, float(fps), int(substeps), frame, layout, lambda: _system(model, order))


def build_replay(model: FishModel, fps: float, order: int = 6, substeps: int = 1, compiled: bool = True) -> Replay:
    """The replay swimmer of ``model`` at ``fps`` frames/s, RK4 step ``1/(fps·substeps)`` s.

    Compiled, it is cached on disk (:func:`symfish.compile.cache.cache_dir`): a manifest names the
    library and the parameter layout, so a later process loads the step without deriving the model
    or composing the swim (its ``system`` is composed only if asked for).
    """
    manifest = _manifest(model, fps, order, substeps) if compiled else None
    if manifest is not None:
        cached = _from_cache(model, manifest, fps, order, substeps)
        if cached is not None:
            return cached
    system = _system(model, order)
    nx, npar, nc = system.n_x, system.n_p, len(coefficient_names(model))
    ns = nc + N_START
    x, S, p = ca.MX.sym("x", nx), ca.MX.sym("S", nx, ns), ca.MX.sym("p", npar)
    step = _rk4_frame(system, nc, 1.0 / (fps * substeps))
    Xs, Ss = step.mapaccum("frame", substeps, [0, 1], [0, 1])(x, S, p)  # every substep, side by side
    frame = ca.Function(
        f"replay_{model.name}_{order}", [x, S, p], [Xs[:, -1], Ss[:, -ns:]], ["x", "S", "p"], ["x_next", "S_next"]
    )
    layout = system.layout
    if manifest is not None:
        library = build_library(generate_c([frame]), frame.name(), REPLAY_FLAGS, REPLAY_COMPILERS)
        frame = load_external([frame.name()], library)[frame.name()]
        meta = {"library": str(library), "name": frame.name(), **dataclasses.asdict(layout)}
        atomic_write_text(manifest, json.dumps(meta, indent=1, sort_keys=True))
    replay = Replay(model, order, float(fps), int(substeps), frame, layout, lambda: system)
    return replay


def _smooth_start(t: np.ndarray, v: np.ndarray, f: float) -> tuple[float, float]:
    """Value and time derivative at t = 0 of a quadratic + two-harmonic fit over the first two beats."""
    n = max(8, min(len(t), int(math.ceil(2.0 / f * (len(t) - 1) / t[-1])) + 1))
    tt, vv = t[:n], v[:n]
    B = np.concatenate([np.stack([np.ones(n), tt, tt**2], 1), fourier_basis(tt, f, 2)[:, 1:]], axis=1)
    coef = np.linalg.lstsq(B, vv, rcond=None)[0]
    w = 2 * math.pi * f
    return float(coef[0] + coef[3] + coef[5]), float(coef[1] + w * coef[4] + 2 * w * coef[6])


def initial_state(model: FishModel, track: HeadTrack, f: float, head_distance_m: float) -> np.ndarray:
    """Prescribed-mode start state ``(t=0, X, Y, ψ, Ẋ, Ẏ, ψ̇)`` of frame 0 (joint 1) from the head track."""
    ahead = model.links[0].length_m - head_distance_m / 2  # joint 1 → head-marker midpoint
    origin = track.xy - ahead * track.axis
    pose, rate = zip(*(_smooth_start(track.t, v, f) for v in (origin[:, 0], origin[:, 1], track.yaw)), strict=True)
    return np.array([0.0, *pose, *rate])


def replay_case(replay: Replay, rec: Recording, gait: MeasuredGait) -> ReplayCase:
    """Prepare a recording for the fit and the prediction (:func:`symfish.identify.fit.identify`,
    :func:`symfish.identify.fit.predict`)."""
    if abs(rec.fps - replay.fps) > 1e-9:
        raise IdentifyError(
            "recordings must share the frame rate of the replay",
            [BadValue("fps", rec.fps, f"{replay.fps} (as the first recording)", rec.file)],
        )
    if gait.order > replay.order:
        raise IdentifyError(f"{rec.file}: gait order {gait.order} above the replay's {replay.order}")
    if replay.model.base != "planar":
        raise IdentifyError(
            "identification needs a planar model", [BadValue("model.base", replay.model.base, "planar")]
        )
    track = head_track(rec)
    d = float(np.median(np.linalg.norm(rec.xy[:, rec.head[0]] - rec.xy[:, rec.head[1]], axis=1)))
    try:
        x0 = initial_state(replay.model, track, gait.f_hz, d)
    except (ValueError, np.linalg.LinAlgError) as exc:  # pragma: no cover - defensive
        raise SymfishError(f"{rec.file}: cannot estimate the initial state ({exc})") from None
    return ReplayCase(rec, gait, track, x0, d)
