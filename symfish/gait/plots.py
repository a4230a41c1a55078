"""Figures of a gait: the fitted chain on the midline, joint angles and torques against limits.

Each function draws one PNG (Agg backend, through :func:`symfish.infra.plots.save`)
and returns its path. Units on the axes: m, s, rad, rad/s, N·m.

* :func:`plot_midline` — the body-wave midline ``h(x, t)`` at a few instants
  of the first period, with the chain the IK fitted to it (wave frame, x from
  the nose; the lateral axis is exaggerated); top and side views for a model
  with pitch joints;
* :func:`plot_joint_angles` — ``q(t)`` and ``q̇(t)`` per joint with the joint
  angle limits and the servo no-load speed;
* :func:`plot_torques` — ``τ(t)`` per joint with the flat torque limit, and the
  samples in the (``|q̇|``, ``|τ|``) plane under the servo's torque–speed line.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from symfish.gait.chain import chain_points, planar_chain
from symfish.gait.fit import head_pose
from symfish.gait.gait import Gait
from symfish.gait.plots3d import plot_midline_3d, snapshot_indices
from symfish.gait.spatial import is_planar_model, spatial_chain
from symfish.gait.torques import Torques
from symfish.infra.plots import save  # also selects the Agg backend
from symfish.model.fish import FishModel
from symfish.waves import Wave

__all__ = ["plot_midline", "plot_joint_angles", "plot_torques", "plot_gait"]


def plot_midline(model: FishModel, wave: Wave, gait: Gait, path: str | Path, snapshots: int = 6) -> Path:
    """Midline and fitted chain at ``snapshots`` instants evenly spread over the first period.

    A model with pitch joints gets the top and side views of
    :func:`~symfish.gait.plots3d.plot_midline_3d`.
    """
    if not is_planar_model(model):
        return plot_midline_3d(model.name, spatial_chain(model), wave, gait, path, snapshots)
    chain = planar_chain(model)
    idx = snapshot_indices(wave, gait, snapshots)
    t = gait.t[idx]
    px, py = chain_points(chain, gait.q[idx], include_fixed=True, pose=head_pose(chain, wave, t, gait.head))
    x = np.linspace(0.0, wave.L, 200)
    fig, ax = plt.subplots(figsize=(8, 4))
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, idx.size))
    for k, colour in enumerate(colours):
        ax.plot(x, wave.h(x, t[k]), "-", color=colour, lw=1.0, alpha=0.7)
        ax.plot(px[k], py[k], "o-", color=colour, ms=4, lw=2.0, label=f"t = {t[k]:.3f} s")
    ax.set_xlabel("x from the nose (m)")
    ax.set_ylabel("lateral displacement h (m)")
    ax.set_title(
        f"{model.name}, {wave.family}: midline (thin) and fitted chain (dots); "
        f"max residual {1e3 * gait.max_residual_m:.2f} mm",
        fontsize=9,
    )
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    return save(fig, path)


def plot_joint_angles(model: FishModel, gait: Gait, path: str | Path) -> Path:
    """Joint angles (rad) and speeds (rad/s) over time, with angle limits and no-load speeds."""
    fig, axes = plt.subplots(2, gait.n_joints, figsize=(4.5 * gait.n_joints, 6), squeeze=False, sharex=True)
    for i, joint in enumerate(model.joints):
        a_ax, s_ax = axes[0, i], axes[1, i]
        a_ax.plot(gait.t, gait.q[:, i], label="q")
        for limit in (joint.angle_min_rad, joint.angle_max_rad):
            a_ax.axhline(limit, color="r", ls="--", lw=1)
        a_ax.set(title=f"{joint.name}: angle (limits dashed)", ylabel="q (rad)")
        w_max = joint.servo.no_load_speed_rad_s
        s_ax.plot(gait.t, gait.dq[:, i], color="tab:orange")
        for limit in (-w_max, w_max):
            s_ax.axhline(limit, color="r", ls="--", lw=1)
        s_ax.set(title=f"{joint.name}: speed (no-load speed dashed)", xlabel="t (s)", ylabel="q̇ (rad/s)")
        for ax in (a_ax, s_ax):
            ax.grid(alpha=0.3)
    fig.tight_layout()
    return save(fig, path)


def plot_torques(
    model: FishModel, gait: Gait, torques: Torques, path: str | Path, envelope: str = "torque-speed"
) -> Path:
    """Servo torque over time (flat limit dashed) and in the torque–speed plane (envelope line).

    ``envelope`` is the limit the servo check used ("torque-speed" or "flat"):
    it is drawn thick and named "checked" in the legends and the title; the
    other limit is drawn thin, for reference.
    """
    checked_line = envelope == "torque-speed"
    fig, axes = plt.subplots(2, gait.n_joints, figsize=(4.5 * gait.n_joints, 6.5), squeeze=False)
    for i, joint in enumerate(model.joints):
        servo = joint.servo
        flat = servo.torque_limit_fraction * servo.stall_torque_N_m
        t_ax, e_ax = axes[0, i], axes[1, i]
        t_ax.plot(torques.t, torques.tau[:, i], label="τ servo")
        t_ax.plot(torques.t, torques.tau_hydro[:, i], lw=0.8, label="τ hydro part")
        for n, limit in enumerate((-flat, flat)):
            t_ax.axhline(
                limit,
                color="r",
                ls="--",
                lw=0.8 if checked_line else 2.0,
                label=None if n else ("flat limit" + ("" if checked_line else " (checked)")),
            )
        t_ax.set(title=f"{joint.name}: torque", xlabel="t (s)", ylabel="τ (N·m)")
        t_ax.legend(fontsize=7)
        w0, stall = servo.no_load_speed_rad_s, servo.stall_torque_N_m
        e_ax.plot(
            [0.0, w0],
            [stall, 0.0],
            "r-",
            lw=2.0 if checked_line else 0.8,
            label="torque–speed envelope" + (" (checked)" if checked_line else ""),
        )
        e_ax.axhline(
            flat,
            color="r",
            ls="--",
            lw=0.8 if checked_line else 2.0,
            label="flat limit" + ("" if checked_line else " (checked)"),
        )
        e_ax.plot(np.abs(gait.dq[:, i]), np.abs(torques.tau[:, i]), ".", ms=2, label="samples")
        e_ax.set(title=f"{joint.name}: |τ| vs |q̇|", xlabel="|q̇| (rad/s)", ylabel="|τ| (N·m)")
        e_ax.set_xlim(left=0.0)
        e_ax.set_ylim(bottom=0.0)
        e_ax.legend(fontsize=7)
        for ax in (t_ax, e_ax):
            ax.grid(alpha=0.3)
    other = "flat torque limit" if checked_line else "torque–speed envelope"
    fig.suptitle(
        f"servo check against the {'torque–speed envelope' if checked_line else 'flat torque limit'}"
        f" (thick); the {other} thin, for reference"
    )
    fig.tight_layout()
    return save(fig, path)


def plot_gait(
    model: FishModel, wave: Wave, gait: Gait, torques: Torques, out_dir: str | Path, envelope: str = "torque-speed"
) -> list[Path]:
    """The three figures into ``out_dir``: midline.png, joint_angles.png, torques.png.

    ``envelope``: the servo limit that was checked (see :func:`plot_torques`).
    """
    out = Path(out_dir)
    return [
        plot_midline(model, wave, gait, out / "midline.png"),
        plot_joint_angles(model, gait, out / "joint_angles.png"),
        plot_torques(model, gait, torques, out / "torques.png", envelope),
    ]
