"""``symfish identify`` and ``symfish predict`` end to end on recordings the paper fish made itself."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest

from symfish.cli import main
from symfish.gait.chain import planar_chain
from symfish.identify.calibrated import read_calibration
from symfish.identify.replay import ReplayCase
from symfish.identify.track import run_case
from symfish.infra.labelled import open_result
from symfish.markers.gait import MeasuredGait, fourier_basis
from symfish.markers.midline import chain_polyline
from symfish.model import bundled_model_path, load_model

FPS, N, WARM = 30.0, 121, 60
FRICTION = 0.045  # the synthetic water: the file's values except Cf


def _recording(replay, path, f: float) -> None:
    """Markers (nose, head, four on the tail) of the paper fish swimming with true Cf, in mm."""
    model = replay.model
    chain = planar_chain(model)
    amp = 0.5
    coeffs = np.array([[0.0, amp * 0.6, 0.0], [0.0, amp * math.cos(1.2), amp * math.sin(1.2)]])
    t = np.arange(N) / FPS
    gait = MeasuredGait("truth", f, 1, coeffs, 0, 0, 0, (0,), t, np.zeros((N, 2)))
    x0 = np.array([-WARM / FPS, 0.0, 0.0, 0.0, 0.15, 0.0, 0.0])

    class Truth:
        recording = type("R", (), {"n_frames": WARM + N, "file": "truth"})()
        track = type("T", (), {"xy": np.zeros((WARM + N, 2)), "yaw": np.zeros(WARM + N)})()

    truth = ReplayCase(None, gait, None, x0, 0.1)  # type: ignore[arg-type]
    Truth.gait, Truth.x0, Truth.head_distance_m = gait, x0, 0.1
    c = np.array([1.0, 1.5, FRICTION, 1.0])
    poses = run_case(replay, Truth, c, with_jacobian=False).poses[WARM:]
    assert truth.gait is gait
    V = chain_polyline(chain, fourier_basis(t, f, 1) @ coeffs.T)  # nose, joint 1, joint 2, tip
    local = np.stack(
        [
            V[:, 0],
            np.stack([np.full(N, 0.1), np.zeros(N)], 1),
            (V[:, 1] + V[:, 2]) / 2,
            V[:, 2],
            (V[:, 2] + V[:, 3]) / 2,
            V[:, 3],
        ],
        1,
    )
    e = np.stack([np.cos(poses[:, 2]), np.sin(poses[:, 2])], 1)
    n = np.stack([-e[:, 1], e[:, 0]], 1)
    nose = poses[:, :2] + model.links[0].length_m * e
    xy = nose[:, None] - local[..., :1] * e[:, None] - local[..., 1:] * n[:, None]
    xy += np.random.default_rng(int(f * 10)).normal(0, 0.001, xy.shape)
    path.write_text("\n".join(",".join(f"{1000 * v:.2f}" for v in row) for row in xy.reshape(N, -1)) + "\n")


@pytest.fixture(scope="module")
def recordings(paper_replay, tmp_path_factory):
    folder = tmp_path_factory.mktemp("recordings")
    paths = [folder / "slow.csv", folder / "fast.csv"]
    for p, f in zip(paths, (0.9, 1.6), strict=True):
        _recording(paper_replay, p, f)
    return paths


def test_identify_then_predict(recordings, tmp_path, capsys):
    before = hashlib.sha256(bundled_model_path("paper_fish").read_bytes()).hexdigest()
    args = []
    for p in recordings:
        args += ["--markers", str(p)]
    common = args + ["--fps", "30", "--scale", "0,1=0.1", "--head", "0,1"]
    assert main(["identify", "paper_fish", *common, "--out", str(tmp_path), "--fit", "friction"]) == 0
    out = capsys.readouterr().out
    assert "friction" in out and "rollouts" in out
    doc = json.loads((tmp_path / "identify.json").read_text())
    assert doc["fitted"] == ["friction"]
    # measured: 0.0376 (−16 %): the gait is rebuilt from the markers (cubic midline through a two-link
    # body with a 0.5 rad kink), and the friction absorbs the thrust that reconstruction loses
    assert doc["values"][0] == pytest.approx(FRICTION, rel=0.25)
    assert doc["rollouts"] >= 2 and doc["jacobian_evaluations"] >= 1
    assert (tmp_path / "identify.png").stat().st_size > 10_000
    for rec in doc["recordings"]:  # within a beat: the replay is the recording
        b = rec["within_beat"]
        assert b["tip_amplitude_ratio"] == pytest.approx(1.0, abs=0.03) and abs(b["tip_phase_deg"]) < 5.0
        # measured: 16.3° / 16.9° and 16.4° / 16.9° (the fitted water is the truth's to ~16 % in Cf)
        assert b["yaw_amplitude_simulated_deg"] == pytest.approx(b["yaw_amplitude_measured_deg"], rel=0.1)
    calibrated = load_model(tmp_path / "paper_fish-calibrated.toml")  # round-trips through load_model
    assert calibrated.water.friction_coefficient == pytest.approx(doc["values"][0], rel=1e-12)
    assert hashlib.sha256(bundled_model_path("paper_fish").read_bytes()).hexdigest() == before
    text = (tmp_path / "paper_fish-calibrated.toml").read_text()
    assert "[provenance]" in text and hashlib.sha256(recordings[0].read_bytes()).hexdigest() in text

    ds = open_result(tmp_path / "identify.nc")  # the fit as a labelled Dataset
    assert list(ds["value"].coords["coefficient"].values) == ["friction"]
    assert ds["value"].values[0] == doc["values"][0] and ds["std_error"].values[0] == doc["std_errors"][0]
    assert ds["correlation"].dims == ("coefficient", "coefficient_2") and ds["value"].attrs["units"] == "1"
    assert list(ds["recording"].values) == [p.name for p in recordings]
    assert ds["residual_rms"].attrs["units"] == "m" and ds.attrs["model_sha256"] == before
    assert list(ds["recording_sha256"].values) == [hashlib.sha256(p.read_bytes()).hexdigest() for p in recordings]

    js, nc = tmp_path / "predict.json", tmp_path / "predict.nc"
    assert (
        main(
            [
                "predict",
                str(tmp_path / "paper_fish-calibrated.toml"),
                *common,
                "--json",
                str(js),
                "--nc",
                str(nc),
                "--plot",
                str(tmp_path / "speeds.png"),
            ]
        )
        == 0
    )
    rows = json.loads(js.read_text())["recordings"]
    pred = open_result(nc)
    assert pred["predicted_speed"].attrs["units"] == "m/s" and pred.attrs["study"] == "predict"
    assert pred["error"].values.tolist() == [r["error_pct"] for r in rows]
    assert pred["measured_speed"].values.tolist() == [r["measured_speed_m_s"] for r in rows]
    assert [set(r) for r in rows] == [
        {
            "file",
            "tail_beat_hz",
            "measured_speed_m_s",
            "predicted_speed_m_s",
            "predicted_speed_low_m_s",
            "predicted_speed_high_m_s",
            "error_pct",
        }
    ] * 2
    assert all(abs(r["error_pct"]) < 5 for r in rows)
    for r in rows:  # the calibrated file's covariance gives the bands
        assert r["predicted_speed_low_m_s"] < r["predicted_speed_m_s"] < r["predicted_speed_high_m_s"]
    assert pred["predicted_speed_low"].values.tolist() == [r["predicted_speed_low_m_s"] for r in rows]
    cal = read_calibration(calibrated)
    assert cal.covariance.shape == (1, 1) and cal.covariance[0, 0] == pytest.approx(doc["covariance"][0][0])
    assert cal.tail_beat_hz == tuple(doc["band"]["tail_beat_hz"]) and cal.tail_beat_hz[0] < cal.tail_beat_hz[1]
    assert main(["predict", "paper_fish", *common, "--json", str(js)]) == 0  # no calibration: no bands
    assert "no 95 % bands" in capsys.readouterr().out
    assert all(r["predicted_speed_low_m_s"] is None for r in json.loads(js.read_text())["recordings"])
    assert (tmp_path / "speeds.png").is_file()


def test_the_page_and_the_beats_replay_each_recording_as_fitted(recordings, tmp_path, monkeypatch):
    """identify.png's simulated tracks and identify.json's within-beat figures come from the fit's own
    replays: its coefficients and each recording's fitted start velocities (vx0, vy0, wz0), not the
    measured start the fit only began from (on the bundled srl pair the measured start gave f1_00's
    simulated surge 12.9 mm/s where the fitted replay's is 9.0). The poses are the fit's last
    evaluation's (``Fit.poses``), which a fresh replay at those inputs gives bit for bit."""
    import symfish.identify.run as run_module
    from symfish.identify.track import run_case

    fits, beats = [], []
    real_identify, real_beats = run_module.identify, run_module.beat_figures

    def identify(*a, **k):
        fits.append(real_identify(*a, **k))
        return fits[-1]

    def spy_beats(replay, case, poses):
        beats.append((replay, case, np.array(poses)))
        return real_beats(replay, case, poses)

    monkeypatch.setattr(run_module, "identify", identify)
    monkeypatch.setattr(run_module, "beat_figures", spy_beats)
    args = [a for p in recordings for a in ("--markers", str(p))]
    common = args + ["--fps", "30", "--scale", "0,1=0.1", "--head", "0,1", "--fit", "friction"]
    assert main(["identify", "paper_fish", *common, "--out", str(tmp_path)]) == 0
    (fit,) = fits
    assert len(beats) == len(recordings) == len(fit.start_velocities) == len(fit.poses)
    for (replay, case, poses), v0, fitted in zip(beats, fit.start_velocities, fit.poses, strict=True):
        again = run_case(replay, case, fit.coefficients, with_jacobian=False, v0=v0).poses
        np.testing.assert_array_equal(poses, again)
        np.testing.assert_array_equal(poses, fitted)
        measured = run_case(replay, case, fit.coefficients, with_jacobian=False).poses  # the measured start
        assert not np.array_equal(poses, measured)


def test_bad_recording_is_one_clean_error(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("x0,y0,x1,y1\n1,2,3,4\n")
    assert main(["identify", "paper_fish", "--markers", str(bad), "--fps", "30", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "header" in err and "row 1" in err and "Traceback" not in err


def test_the_job_runs_uncollected_and_hands_its_objects_to_the_oldest_generation():
    """cli.identify._uncollected: the collector off during the job, on after; what the job made is not
    left for the youngest generation's next pass to traverse, yet its garbage is still collected."""
    import gc
    import weakref

    from symfish.cli import identify as verb

    class Node:
        pass

    assert gc.isenabled()
    gone = []
    with verb._uncollected():
        assert not gc.isenabled()
        a, b = Node(), Node()
        a.other, b.other = b, a  # a cycle: only the collector frees it
        kept = [Node() for _ in range(100)]
        weakref.finalize(a, gone.append, "freed")
        del a, b
    assert gc.isenabled()
    young = {id(o) for o in gc.get_objects(0)} | {id(o) for o in gc.get_objects(1)}
    assert not young & {id(o) for o in kept}
    gc.collect()
    assert gone == ["freed"]


def test_objects_frozen_before_the_job_stay_frozen():
    import gc

    from symfish.cli import identify as verb

    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        with verb._uncollected():
            pass
        assert gc.get_freeze_count() == frozen and gc.isenabled()
    finally:
        gc.unfreeze()
