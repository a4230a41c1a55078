"""The ``symfish`` command line: one thin module per verb.

Each verb module defines ``add_parser(subparsers)`` and ``run(args) -> int``;
``main`` parses, dispatches, and turns a :class:`~symfish.infra.errors.SymfishError`
into a one-paragraph message and exit status 2 (never a traceback).
"""

from __future__ import annotations

import argparse
import importlib
import shlex
import sys

from rich.markup import escape

from symfish import __version__
from symfish.cli.args import resolve_model
from symfish.cli.console import make_console
from symfish.infra.errors import SymfishError

__all__ = ["main", "VERBS"]

#: verb name → module (under symfish.cli) that implements it
VERBS = {
    "derive": "derive",
    "gait": "gait",
    "export": "export",
    "swim": "swim",
    "p2p": "p2p",
    "sweep": "sweep",
    "optimize": "optimize",
    "demo": "demo",
    "families": "families",
    "upload": "upload",
    "flash": "flash",
    "status": "status",
    "animate": "animate",
    "export-model": "export_model",
    "import-model": "import_model",
    "identify": "identify",
    "predict": "predict",
}


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every verb's sub-parser."""
    parser = argparse.ArgumentParser(
        prog="symfish", description="Robotic-fish dynamics → optimal servo setpoint tables."
    )
    parser.add_argument("--version", action="version", version=f"symfish {__version__}")
    sub = parser.add_subparsers(dest="verb", required=True, metavar="VERB")
    for module_name in VERBS.values():
        module = importlib.import_module(f"symfish.cli.{module_name}")
        p = module.add_parser(sub)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``symfish`` console script; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    resolve_model(args, parser)
    args.command_line = shlex.join(["symfish", *(sys.argv[1:] if argv is None else argv)])
    try:
        return int(args._run(args) or 0)
    except SymfishError as exc:
        # the message quotes the user's values: a "[/x]" in them is text, not rich markup
        make_console(stderr=True).print(
            f"[bold red]symfish {args.verb}:[/] {escape(str(exc))}", markup=True, highlight=False
        )
        return 2
    except OSError as exc:  # a file or folder the user named cannot be read or written
        where = f" {exc.filename}" if exc.filename else ""
        make_console(stderr=True).print(
            f"[bold red]symfish {args.verb}:[/] cannot use{escape(f'{where}: {exc.strerror or exc}')}",
            markup=True,
            highlight=False,
        )
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
