"""Command line: ``python -m study COMMAND``. A thin shell over the package.

Bad input (a malformed design, an unknown name, a bad option) prints one line naming the bad
value to stderr and exits with status 2; no traceback.

One module per command (``study.app.cli.bench`` ... ``study.app.cli.spacing``), each with its
``add_arguments(sub)`` (its parser, options and the folders it writes) and its ``run(args)``;
what they share is in ``study.app.cli.options``. A new command is a new module: :data:`COMMANDS`
is every module here that has ``add_arguments`` and ``run``.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

from study.app.cli.choose import choose_table as _choose_table  # noqa: F401  (the tests' name)
from study.app.cli.options import check_folders
from study.app.cli.options import recommended_deg as _recommended_deg  # noqa: F401  (the tests' name)
from study.app.cli.options import row_design as _row_design  # noqa: F401  (the tests' name)
from study.errors import InputError


def _commands() -> tuple:
    """Every public module of this package that defines both ``add_arguments`` and ``run`` (all
    but ``options``), by name: a new command is its module alone."""
    found = (importlib.import_module(f"{__name__}.{m.name}") for m in pkgutil.iter_modules(__path__)
             if not m.name.startswith("_"))  # fmt: skip
    return tuple(
        m for m in found if callable(getattr(m, "add_arguments", None)) and callable(getattr(m, "run", None))
    )


#: the commands, in the order of ``--help`` (by name)
COMMANDS = _commands()


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error in one line and exits 2."""

    def error(self, message: str):  # noqa: D102
        raise InputError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: each command of :data:`COMMANDS` adds its own."""
    p = _Parser(prog="python -m study", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for command in COMMANDS:
        command.add_arguments(sub)
    return p


#: exit status after the reader closed the pipe (as a Unix tool killed by SIGPIPE: 128 + 13)
EXIT_BROKEN_PIPE = 141


def main(argv: list[str] | None = None) -> int:
    """Run one command; return the exit status (0 done, 2 bad input, 141 closed pipe)."""
    import matplotlib

    matplotlib.use("Agg")  # the command line draws into files only
    try:
        args = build_parser().parse_args(argv)
        check_folders(args)
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
        return status
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader (`| head`) has gone: stop quietly, and keep the interpreter's own final
        # flush of stdout from raising again
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return EXIT_BROKEN_PIPE
