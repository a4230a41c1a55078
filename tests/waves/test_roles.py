"""Parameter roles, not names (issue 24 item 1).

``test-omega-cubic`` is the Lighthill cubic written with its frequency called
``omega`` and its wave number ``kappa``, the parameters in another order
(omega first). Declared by role, every verb must treat it exactly as lh-cubic:
gait, export, swim, sweep and the optimiser's NLP give lh-cubic's numbers for
the same frequency and wavelength (before the roles: the gait refused it, the
swim and optimiser took 1 Hz and ignored ``--f``/``--wavelength``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from symfish.infra.errors import WaveError
from symfish.waves import (
    DEFAULT_WAVE,
    FREQUENCY,
    WAVE_NUMBER,
    ParamSpec,
    get_family,
    make_wave,
    register_family,
    wave_for,
)
from symfish.waves.builtin import lh_cubic

OMEGA = "test-omega-cubic"
L = 0.45  # paper fish body length (m)


def _omega_builder(x, t, p, L):  # noqa: ANN001, ANN202
    return lh_cubic(x, t, {"c1": p["c1"], "c2": p["c2"], "c3": p["c3"], "k": p["kappa"], "f": p["omega"]}, L)


def _register() -> None:
    register_family(
        OMEGA,
        _omega_builder,
        [
            ParamSpec("omega", lo=0.0, lo_open=True, doc="tail-beat frequency"),
            "c1",
            ParamSpec("c2", "1/m"),
            ParamSpec("c3", "1/m^2"),
            ParamSpec("kappa", "rad/m", lo=0.0),
        ],
        {k: v for k, v in DEFAULT_WAVE.params.items() if k != "f"} | {"omega": 1.1},
        convention="paper",
        replace=True,
        roles={FREQUENCY: "omega", WAVE_NUMBER: "kappa"},
        study=False,
    )


_register()


@pytest.fixture(scope="module")
def model():
    from symfish.model import load_model

    return load_model("paper_fish")


def _pair(f: float = 1.3, wavelength_L: float = 1.1):
    """The lh-cubic wave and its omega twin at f (Hz) and λ (body lengths), built by role."""
    ref = wave_for(L, "lh-cubic", None, wavelength_L, f_hz=f)
    twin = wave_for(L, OMEGA, None, wavelength_L, f_hz=f)
    return ref, twin


def test_roles_are_declared_with_units():
    fam = get_family(OMEGA)
    assert (fam.frequency, fam.wave_number) == ("omega", "kappa")
    assert fam.params[0].unit == "Hz"  # the frequency role's unit, given to a unitless spec
    assert fam.role_index(FREQUENCY) == 0 and fam.role_index(WAVE_NUMBER) == 4
    lh = get_family("lh-cubic")
    assert (lh.frequency, lh.wave_number) == ("f", "k")
    assert get_family(DEFAULT_WAVE.family).frequency == DEFAULT_WAVE.frequency  # the CLI's light copy


def test_bad_roles_are_refused_naming_them():
    def b(x, t, p, L):  # noqa: ANN001, ANN202
        return p["a"] * x * t

    with pytest.raises(WaveError, match="bad parameter roles") as e:
        register_family("test-bad-role", b, ["a"], roles={"speed": "a"})
    assert "speed" in str(e.value)
    with pytest.raises(WaveError, match="bad parameter roles"):
        register_family("test-bad-role", b, ["a"], roles={FREQUENCY: "nope"})
    with pytest.raises(WaveError, match="rad/m"):
        register_family("test-bad-role", b, [ParamSpec("a", "m")], roles={WAVE_NUMBER: "a"})
    with pytest.raises(WaveError, match="held by"):
        register_family("test-bad-role", b, [ParamSpec("a", role=FREQUENCY), ParamSpec("b", role=FREQUENCY)])


def test_a_name_is_not_a_role():
    """A parameter called f without the frequency role is just a parameter: no period."""
    register_family(
        "test-f-not-role", lambda x, t, p, L: p["a"] * x + 0 * t, ["a", "f"], {"a": 0.01, "f": 2.0}, replace=True
    )
    w = make_wave("test-f-not-role", L=L)
    assert w.frequency_hz is None
    with pytest.raises(WaveError, match="frequency"):
        _ = w.period
    with pytest.raises(WaveError, match="has no frequency parameter"):
        wave_for(L, "test-f-not-role", f_hz=1.0)


def test_wave_reads_its_roles():
    ref, twin = _pair()
    assert twin.params["omega"] == 1.3 and twin.params["kappa"] == pytest.approx(2 * math.pi / (1.1 * L))
    assert twin.frequency_hz == ref.frequency_hz == 1.3 and twin.period == ref.period
    x, t = np.linspace(0, L, 9)[:, None], np.linspace(0, 1, 7)[None, :]
    np.testing.assert_allclose(twin.h(x, t), ref.h(x, t), rtol=1e-13, atol=1e-16)


def test_gait_and_export_by_role(model):
    from symfish.export import gait_table
    from symfish.gait import GaitOptions, solve_gait

    ref, twin = _pair()
    ga, gb = solve_gait(model, ref, rate_hz=200.0), solve_gait(model, twin, rate_hz=200.0)
    assert ga.duration_s == gb.duration_s == pytest.approx(1 / 1.3) and gb.periodic
    np.testing.assert_allclose(gb.q, ga.q, rtol=0, atol=1e-12)
    opts = GaitOptions(method="chord")
    ta, tb = gait_table(model, ref, options=opts), gait_table(model, twin, options=opts)
    np.testing.assert_array_equal(tb.table.pulses_us, ta.table.pulses_us)
    assert tb.played_hz == ta.played_hz


def test_swim_by_role(model):
    from symfish.studies import run_swim

    ref, twin = _pair()
    a = run_swim(model=model, wave=ref, tail_amplitude_L=0.08, duration_s=2.0, compiled=False)
    b = run_swim(model=model, wave=twin, tail_amplitude_L=0.08, duration_s=2.0, compiled=False)
    np.testing.assert_allclose(b.result.com, a.result.com, rtol=0, atol=1e-12)
    assert b.metrics.mean_speed_m_s == pytest.approx(a.metrics.mean_speed_m_s, rel=1e-9)


def test_sweep_by_role():
    from symfish.infra.executor import LocalExecutor
    from symfish.studies.ore import SweepSpec, run_sweep, sweep_params

    f, lam = np.array([0.9, 1.6]), np.array([1.0])
    spec = SweepSpec(duration_s=2.0, max_duration_s=2.0, measure_s=1.0, chunk=2, tail_amplitude_L=0.08)
    twin_spec = SweepSpec(
        family=OMEGA, params=(), duration_s=2.0, max_duration_s=2.0, measure_s=1.0, chunk=2, tail_amplitude_L=0.08
    )
    wa, wb = sweep_params(spec, f, lam), sweep_params(twin_spec, f, lam)
    assert list(wb[:, 0]) == [0.9, 1.6]  # omega leads its family's vector
    a = run_sweep(f, lam, spec=spec, executor=LocalExecutor(1))
    b = run_sweep(f, lam, spec=twin_spec, executor=LocalExecutor(1))
    assert wa.shape == wb.shape
    np.testing.assert_allclose(b.speed, a.speed, rtol=0, atol=1e-12)
    assert np.all(a.speed[0] != a.speed[0][::-1])  # the two frequencies swim differently


def test_optimiser_by_role(tmp_path):
    """The omega scenario's NLP is the lh-cubic one's: same objective and constraints at the start."""
    from symfish.optimize import build_problem, load_scenario

    src = (_ROOT / "ocp" / "cruise_max_speed.toml").read_text()
    twin = (
        src.replace('wave = "lh-cubic"', f'wave = "{OMEGA}"')
        .replace("\nk = {", "\nkappa = {")
        .replace("\nf = {", "\nomega = {")
    )
    assert twin != src
    (tmp_path / "a.toml").write_text(src)
    (tmp_path / "b.toml").write_text(twin)
    pa, pb = (build_problem(load_scenario(tmp_path / n)) for n in ("a.toml", "b.toml"))
    names = [n.replace("kappa", "k").replace("omega", "f") for n in pb.names]
    assert names == list(pa.names)
    z = pa.initial()
    np.testing.assert_array_equal(pb.initial(), z)
    for fn in ("objective", "constraints", "trajectory"):
        outs = zip(
            pa.functions[fn].call([z, pa.parameters()]), pb.functions[fn].call([z, pb.parameters()]), strict=True
        )
        for out_a, out_b in outs:
            np.testing.assert_allclose(np.asarray(out_b), np.asarray(out_a), rtol=1e-12, atol=1e-12)
    assert float(pb.functions["trajectory"].call([z, pb.parameters()])[-1]) == pytest.approx(4 / 1.1)  # T = periods/f


def test_cli_verbs_by_role(tmp_path, capsys):
    from symfish.cli import main

    base = ["--wave", OMEGA, "--f", "1.3", "--wavelength", "1.1"]
    assert main(["families", OMEGA]) == 0
    listed = capsys.readouterr().out
    assert "frequency" in listed and "wave number" in listed
    assert main(["gait", "paper_fish", *base, "--rate", "200", "--out", str(tmp_path / "g")]) in (0, 1)
    assert "omega=1.3" in capsys.readouterr().out
    assert main(["export", "paper_fish", *base, "--out", str(tmp_path / "t.csv")]) == 0
    assert "1.3" in (tmp_path / "t.csv").read_text()
    assert (
        main(["swim", "paper_fish", *base, "--duration", "1", "--max-duration", "1", "--out", str(tmp_path / "s")]) == 0
    )
    out = capsys.readouterr().out
    assert "omega=1.3" in out and "kappa=12.69" in out


from pathlib import Path  # noqa: E402

_ROOT = Path(__file__).resolve().parents[2]
