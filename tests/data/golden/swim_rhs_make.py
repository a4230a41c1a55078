"""Write tests/data/golden/swim_rhs.npz: every built swim Function of every swim variant at random inputs.

Generated with the ``build_swim`` of commit fa957ab (before the swim was described by a
:class:`symfish.swim.spec.SwimSpec` and composed from parts), which the composed swims must
reproduce (``tests/swim/test_swim_spec.py``). A variant is a row of :data:`VARIANTS`: the
model (planar ``paper_fish``, 6-DOF ``paper_fish_3d``), the joint drive (prescribed or servo),
the water (the model's own, or a caller's Function with 2 Gauss points), runtime coefficients,
the heading controller, the lean planar Newton–Euler path, the servo envelope. The joint motion
is a plain travelling sine (:func:`sine_motion`), so the wave stage does not enter.
Usage: ``python swim_rhs_make.py OUT.npz``; ``python swim_rhs_make.py OUT.npz --only MODEL``
records that model's variants again at the same random inputs and keeps the rest of ``OUT.npz``.

``paper_fish_3d``'s variants were recorded again so (2026-12-25, stop 39) when a neutrally
buoyant link's net weight became exactly 0 (:func:`symfish.derive.params.net_weight`): its
links' rounding residue (1.4e-16 N) had moved those values by up to 1.7e-11 of their largest,
while the composed swims of that commit, given the residue back, gave fa957ab's records to 5e-15.
``paper_fish``'s records are fa957ab's.
"""

from __future__ import annotations

import itertools
import sys
import zlib

import casadi as ca
import numpy as np

from symfish.compile.build import build_dynamics
from symfish.model import load_model
from symfish.swim.control import HeadingController
from symfish.swim.system import ServoModel, build_swim
from symfish.water.hydro import HydroOptions, build_hydro

#: (model, mode, own water, coefficients, controller, lean, servo envelope)
VARIANTS = [
    *(
        ("paper_fish", "prescribed", own, coef, ctrl, lean, "dc")
        for own, coef, ctrl, lean in itertools.product((True, False), repeat=4)
    ),
    *(
        ("paper_fish", "torque", own, coef, ctrl, False, "dc")
        for own, coef, ctrl in itertools.product((True, False), repeat=3)
    ),
    ("paper_fish", "torque", True, False, False, False, "envelope"),
    ("paper_fish", "torque", True, True, True, False, "flat"),
    *(
        ("paper_fish_3d", mode, own, coef, ctrl, False, "dc")
        for mode, own, coef, ctrl in itertools.product(("prescribed", "torque"), *[(True, False)] * 3)
    ),
]
#: random inputs per variant
SAMPLES = 2


def tag(variant: tuple) -> str:
    """The variant's key prefix in the .npz."""
    name, mode, own, coef, ctrl, lean, envelope = variant
    return f"{name}-{mode}-{'own' if own else 'given'}-c{int(coef)}-h{int(ctrl)}-l{int(lean)}-{envelope}"


def sine_motion(n_joints: int) -> ca.Function:
    """``(t, p) → (q_j, q̇_j, q̈_j)`` (rad, rad/s, rad/s²): ``q_i = a (1 + 0.3 i) sin(2π f t − φ i)``,
    ``p = (a rad, f Hz, φ rad)``."""
    t, p = ca.SX.sym("t"), ca.SX.sym("p", 3)
    q = ca.vertcat(*[p[0] * (1 + 0.3 * i) * ca.sin(2 * np.pi * p[1] * t - p[2] * i) for i in range(n_joints)])
    dq = ca.jacobian(q, t)
    return ca.Function("joint_motion", [t, p], [q, dq, ca.jacobian(dq, t)], ["t", "p"], ["q", "dq", "ddq"])


def given_water(model, dyn, coefficients: bool) -> ca.Function:  # noqa: ANN001
    """A caller's water Function: the model's loads at 2 Gauss points per link."""
    return build_hydro(model, dyn, HydroOptions(gauss_points=2), coefficients=coefficients)


def servo(model, envelope: str) -> ServoModel:  # noqa: ANN001
    """The model's servos with the given envelope."""
    return ServoModel.from_model(model, envelope=envelope)


def inputs(system, rng: np.random.Generator) -> dict[str, np.ndarray]:  # noqa: ANN001
    """Random state, parameters, pose, time and speed for ``system``."""
    nb, nx = system.n_base, system.n_x
    x = rng.normal(size=nx) * 0.3
    x[0] = rng.uniform(0.2, 2.0)
    wave = np.array([0.3, 1.1, 1.0]) * (1 + 0.2 * rng.normal(size=3))
    coef = np.asarray(system.default_coefficients) * (1 + 0.2 * rng.normal(size=len(system.default_coefficients)))
    p = system.params(wave, coef if coef.size else None)
    if system.controller is not None:  # a target and gains near the defaults
        nw = system.n_wave_params
        p[nw : nw + 2] += rng.normal(size=2)
    return {"x": x, "p": p, "pose": rng.normal(size=nb) * 0.3, "t": np.array(x[0]), "u": np.array(0.2)}


def evaluate(system, arg: dict[str, np.ndarray]) -> dict[str, np.ndarray]:  # noqa: ANN001
    """Every Function of ``system`` at ``arg``."""
    f, x, p = system.functions, arg["x"], arg["p"]
    out = {
        "rhs": f["rhs"](x, p),
        "output": f["output"](x, p),
        "initial": f["initial"](arg["pose"], p),
        "probe": f["probe"](arg["t"], arg["pose"], arg["u"], p),
        "power": f["power"](x, p),
    }
    if "stiff" in f:
        for i, v in enumerate(f["stiff"](x, p)):
            out[f"stiff{i}"] = v
    if "time_terms" in f:
        T = f["time_terms"](x[0], p)
        out |= {"time_terms": T, "rhs_cached": f["rhs_cached"](x, p, T), "power_cached": f["power_cached"](x, p, T)}
    return {k: np.array(ca.DM(v)) for k, v in out.items()}


def layout(system) -> dict[str, np.ndarray]:  # noqa: ANN001
    """The system's sizes, output rows and function names."""
    s = system.output_slices
    return {
        "sizes": np.array([system.n_x, system.n_p, system.n_q, system.n_base, system.n_wave_params]),
        "slices": np.array([[v.start, v.stop] for v in s.values()]),
        "names": np.array(" ".join(s) + " | " + " ".join(sorted(system.functions))),
    }


def build(variant: tuple, models: dict):  # noqa: ANN201
    """The variant's system through ``build_swim`` (the form of commit fa957ab)."""
    name, mode, own, coef, ctrl, lean, envelope = variant
    model, dyn = models[name]
    return build_swim(
        model,
        dyn,
        sine_motion(model.n_joints),
        mode=mode,
        hydro=None if own else given_water(model, dyn, coef),
        servo=servo(model, envelope) if mode == "torque" else None,
        controller=HeadingController() if ctrl else None,
        coefficients=coef,
        lean=lean,
    )


def models() -> dict:
    """Each model with its dynamics."""
    out = {}
    for name in ("paper_fish", "paper_fish_3d"):
        m = load_model(name)
        out[name] = (m, build_dynamics(m))
    return out


def record(system, rng: np.random.Generator) -> dict[str, np.ndarray]:  # noqa: ANN001
    """:data:`SAMPLES` random inputs and every Function's values there, each stacked over the samples."""
    rows: dict[str, list] = {}
    for _ in range(SAMPLES):
        arg = inputs(system, rng)
        for k, v in [*(("in/" + k, v) for k, v in arg.items()), *evaluate(system, arg).items()]:
            rows.setdefault(k, []).append(np.asarray(v, dtype=float))
    return {k: np.stack(v) for k, v in rows.items()}


def main(path: str, only: str | None = None) -> None:
    """Write ``path``; ``only``: record that model's variants again and keep the rest of ``path``."""
    ms = models()
    out = {}
    if only is not None:
        with np.load(path) as kept:
            out = {k: kept[k] for k in kept.files if not k.startswith(f"{only}-")}
    for variant in VARIANTS:
        if only is not None and variant[0] != only:
            continue
        system, key = build(variant, ms), tag(variant)
        rng = np.random.default_rng(zlib.crc32(key.encode()))
        out |= {f"{key}/{k}": v for k, v in {**layout(system), **record(system, rng)}.items()}
    np.savez_compressed(path, **out)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[sys.argv.index("--only") + 1] if "--only" in sys.argv else None)
