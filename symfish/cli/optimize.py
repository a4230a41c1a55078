"""``symfish optimize SCENARIO``: multistart IPOPT on a scenario, report, plots, optional export."""

from __future__ import annotations

import argparse
from pathlib import Path

from rich.console import Console
from rich.table import Table

from symfish.cli.args import positive_int
from symfish.optimize.run import OptimizeReport, run_optimize

__all__ = ["add_parser", "run", "print_report"]


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = sub.add_parser("optimize", help="optimise waveform parameters for a scenario (ocp/*.toml)",
                       description="Solve a scenario with IPOPT (exact CasADi derivatives) from several "
                                   "starts, verify the optimum by a 1 ms re-simulation, write result.json "
                                   "and plots, and with --export the servo setpoint tables.")
    p.add_argument("scenario", help="scenario file, e.g. ocp/paper_p2p.toml")
    p.add_argument("--out", help="folder for results (default optimize-<scenario>)")
    p.add_argument("--starts", type=positive_int, help="number of starts (default: the scenario's solver.multistart)")
    p.add_argument("--scheduler", help="Dask scheduler address tcp://host:port (default: local processes)")
    p.add_argument("--export", action="store_true", help="write CSV/JSON/C-header tables of the optimum")
    p.add_argument("--verbose", action="store_true", help="print IPOPT's iteration log")
    p.add_argument("--format", choices=("json", "nc"), default="json", dest="result_format",
                   help="json: result.json only (default); nc: also multistart.nc, every start as an "
                        "xarray Dataset (parameters, objective, status)")
    return p


def print_report(console: Console, report: OptimizeReport) -> None:
    """Status, objective, iterations, time, values, active constraints with margins, checks."""
    best, sc = report.best, report.problem.scenario
    console.print(f"[bold]{sc.name}[/]: {sc.objective} with {sc.wave}, {len(report.solutions)} feasible of "
                  f"{len(report.solutions) + len(report.failures)} starts")
    console.print(f"best: {best.status}, objective {best.objective:.6g}, {best.iterations} iterations, "
                  f"{best.wall_s:.2f} s; spread of objectives: "
                  + ", ".join(f"{s.objective:.5f}" for s in report.solutions), highlight=False)
    values = Table(title="optimal parameters")
    for name in ("name", "value", "lower", "upper"):
        values.add_column(name)
    for var in report.problem.variables:
        values.add_row(var.name, f"{best.values[var.name]:.6g}", f"{var.lower:g}", f"{var.upper:g}")
    console.print(values)
    margins = Table(title="constraints (margin: fraction of the limit left, 0 = active; peak: exact node maximum)")
    margins.add_column("constraint")
    margins.add_column("margin", justify="right")
    margins.add_column("peak", justify="right")
    margins.add_column("active")
    for m in sorted(best.margins, key=lambda m: m.margin):
        margins.add_row(m.name, f"{m.margin:.4f}", f"{m.peak:.4f}", "yes" if m.active else "")
    console.print(margins)
    c = report.check
    console.print(f"1 ms re-simulation: {'passed' if c.passed else 'FAILED'}; path {c.path_length_m:.5f} m, "
                  f"end {100 * c.end_error_m:.2f} cm from the target, peak envelope use "
                  + ", ".join(f"{u:.3f}" for u in c.envelope_use) + ("; " + "; ".join(c.notes) if c.notes else ""),
                  highlight=False)
    if report.baseline_path_m is not None:
        gain = 100 * (report.baseline_path_m - c.path_length_m) / report.baseline_path_m
        console.print(f"initial guess (scenario's coefficients): path {report.baseline_path_m:.5f} m; "
                      f"optimum is {gain:.2f} % shorter", highlight=False)
    for h, d in report.heading_checks.items():
        console.print(f"start heading {h:+.2f} rad: closest approach {100 * d:.2f} cm", highlight=False)
    for path in report.files:
        console.print(f"wrote {path}", highlight=False)


def run(args: argparse.Namespace) -> int:
    console = Console(soft_wrap=True)
    out = Path(args.out or f"optimize-{Path(args.scenario).stem}")
    with console.status("optimising (building the compiled solver on first use)…"):
        report = run_optimize(args.scenario, out, starts=args.starts, scheduler=args.scheduler,
                              export=args.export, verbose=args.verbose,
                              formats=("nc",) if args.result_format == "nc" else (),
                              command=args.command_line)
    print_report(console, report)
    return 0 if report.check.passed else 1
