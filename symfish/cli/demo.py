"""``symfish demo``: the main job on the bundled paper fish, results into one folder."""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from rich.console import Console

from symfish.compile.build import build_dynamics, jit_dynamics, write_codegen
from symfish.model import load_model
from symfish.plots import plot_poses

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser("demo", help="run the whole pipeline on the bundled paper fish")
    p.add_argument("--out", default="demo-output", help="folder for results and plots")
    p.add_argument("--model", default="paper_fish", help="model file or bundled name")
    return p


def stage_derive(console: Console, model_name: str, out: Path) -> None:
    """Derive + compile, print a summary, write the C code and a pose plot."""
    model = load_model(model_name)
    t0 = time.perf_counter()
    dyn = build_dynamics(model)
    elapsed = time.perf_counter() - t0
    console.rule(f"1. dynamics of {model.name}")
    console.print(f"coordinates q = ({', '.join(dyn.names)}); D {dyn.n_q}×{dyn.n_q}, "
                  f"h and c {dyn.n_q}; derive + compile {1e3 * elapsed:.0f} ms")
    counts = dyn.instructions()
    console.print("instructions: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    paths = write_codegen(dyn, out / "codegen")
    _, cached = jit_dynamics(model)
    console.print(f"C code: {', '.join(str(p) for p in paths)} "
                  f"(shared library {'loaded from cache' if cached else 'compiled and cached'})")
    nose = model.links[0].length_m
    poses = [np.zeros(dyn.n_q)]
    for angles in ([0.3, -0.4], [-0.5, 0.6], [0.6, 0.6]):
        q = np.zeros(dyn.n_q)
        q[dyn.n_base:] = (angles * dyn.n_joints)[: dyn.n_joints]
        poses.append(q)
    plot = plot_poses(dyn, nose, poses, out / "poses.png")
    console.print(f"plot: {plot}")


def run(args: argparse.Namespace) -> int:
    console = Console()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stage_derive(console, args.model, out)
    console.print(f"[bold green]demo finished[/]: results in {out.resolve()}")
    return 0
