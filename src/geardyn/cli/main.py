"""Entry point of the ``geardyn`` command.

Each sub-command lives in its own module of this package and exposes ``register(sub)``,
which adds its parser and sets ``func``; adding a command means adding it to ``_COMMANDS``.
Every :class:`~geardyn.errors.GeardynError` and every usage error becomes one line on
stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings
from collections.abc import Sequence

from geardyn import __version__
from geardyn.cli import common
from geardyn.errors import GeardynError

# module names under geardyn.cli, in the order they appear in --help
_COMMANDS = (
    "presets_cmd", "stiffness_cmd", "modes_cmd", "simulate_cmd", "frequency_response_cmd", "analyze_cmd", "sensitivity_cmd", "sweep_cmd", "fe_cmd", "paper_cmd",
)


class UsageError(GeardynError, ValueError):
    """Bad command-line usage."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit code 2, as for every other bad input
        raise UsageError(f"{message} (see '{self.prog} --help')")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="geardyn",
        description="Spur-gear dynamics with tooth pitting.",
    )
    parser.add_argument("--version", action="version", version=f"geardyn {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in _COMMANDS:
        importlib.import_module(f"geardyn.cli.{name}").register(sub)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """One line per warning on stderr (no source excerpt); also kept for ``--json``."""
    text = str(message)
    common.WARNINGS.append(text)
    print(f"geardyn: warning: {text}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if getattr(args, "func", None) is None:
            parser.print_help(sys.stderr)
            return 2
        with warnings.catch_warnings():
            warnings.simplefilter("default")  # each distinct warning once
            warnings.showwarning = _show_warning
            common.WARNINGS.clear()
            return int(args.func(args) or 0)
    except GeardynError as exc:
        print(f"geardyn: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("geardyn: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # the reader went away (``geardyn modes | head``): stop quietly, and keep Python from
        # complaining again when it flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
