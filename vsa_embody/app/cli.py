"""Command line ``vsa-embody``: the parser and the dispatch, nothing else.

Each sub-command's parser and runner live beside its implementation, in
``<command>_cmd.py`` (``create_command_parser(sub)`` and ``run(args)``); the problem
and engine flags and their layering over a scenario file are
:mod:`vsa_embody.app.scenario`'s, generated from the settings registry
(:mod:`vsa_embody.settings`).  Errors are one line on stderr: exit status 2 for bad
input, 1 for an infeasible problem.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import warnings
from collections.abc import Sequence

from .. import defaults as D
from ..errors import InfeasibleError, ProblemError, VsaError
from ..settings import DeprecatedNameWarning
from . import (
    bound_cmd,
    build_fmus_cmd,
    design_cmd,
    optimize_cmd,
    reproduce_cmd,
    simulate_cmd,
    sweep_cmd,
    verify_cmd,
)

PROG = D.PROG

#: The sub-commands in the order ``--help`` lists them.
COMMANDS = (reproduce_cmd, optimize_cmd, simulate_cmd, verify_cmd, bound_cmd, build_fmus_cmd,
            design_cmd, sweep_cmd)

#: A negative number as argparse should take it: also ``-1e-1``, ``-1.5E+3``, ``-.5``.
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


class _Parser(argparse.ArgumentParser):
    """ArgumentParser that reads ``-1e-1`` as a negative number, not as an option, reports
    a usage error in one line (argparse prints the whole usage first), and fails when the
    help or the version cannot be written (a full stdout)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message: str):
        """Exit 2 with ``PROG COMMAND: error: MESSAGE (see --help)`` on one line."""
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} "
                     f"(see {self.prog} --help)\n")

    def _print_message(self, message: str, file=None) -> None:
        """Print like argparse, but a help or version text that cannot be written (a full
        or closed stdout) is one line on stderr and exit 1, not exit 0."""
        if not message:
            return
        file = file or sys.stderr
        try:
            file.write(message)
            file.flush()
        except OSError as exc:
            if file is sys.stderr:
                raise
            print(f"{PROG}: error: cannot write to stdout: {exc.strerror or exc}",
                  file=sys.stderr)
            raise SystemExit(1) from None


def build_parser() -> argparse.ArgumentParser:
    """The parser of every sub-command (each adds its own, see :data:`COMMANDS`)."""
    parser = _Parser(
        prog=PROG, description="Embody a desired periodic motion in a variable stiffness "
        "actuator with the least control effort (Visser, Stramigioli, Bicchi).")
    from .. import __version__
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.create_command_parser(sub)
    return parser


def _one_line(exc: BaseException) -> str:
    """An exception's message on one line (library messages may wrap)."""
    return " ".join(str(exc).split())


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """A deprecated name (e.g. ``--engine native``) as one line on stderr."""
    print(f"{PROG}: warning: {_one_line(message)}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status.

    Every failure is one line on stderr, never a traceback: 2 for bad input, 1 for an
    infeasible problem or a failure of the system (an OS error, an internal error;
    ``VSA_EMBODY_TRACEBACK=1`` shows the traceback of the latter), 130 on SIGINT.
    Numerical warnings are not printed: the results are checked for finiteness; a
    deprecated name is a one-line warning.  numpy and scipy are first imported here,
    inside that handling (``vsa_embody`` and this module import them lazily), so a
    SIGINT while they load is also exit 130.
    """
    try:
        args = build_parser().parse_args(argv)
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            warnings.simplefilter("always", DeprecatedNameWarning)
            warnings.showwarning = _show_warning
            return args.func(args)
    except ProblemError as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except InfeasibleError as exc:
        print(f"{PROG}: infeasible: {_one_line(exc)}", file=sys.stderr)
        return 1
    except VsaError as exc:  # e.g. a native build that failed
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    except RecursionError:
        print(f"{PROG}: error: input nested too deeply", file=sys.stderr)
        return 2
    except OSError as exc:
        where = f" {exc.filename!r}" if exc.filename else ""
        print(f"{PROG}: error:{where} {exc.strerror or exc}", file=sys.stderr)
        return 1
    except (ArithmeticError, MemoryError) as exc:
        print(f"{PROG}: error: numbers out of range ({type(exc).__name__}: {exc})",
              file=sys.stderr)
        return 1
    except Exception as exc:  # last line of defence: one line, never a traceback
        if os.environ.get("VSA_EMBODY_TRACEBACK"):
            raise
        print(f"{PROG}: internal error: {type(exc).__name__}: {_one_line(exc)}",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
