"""``vsa-embody ARGS`` run in this process, as the entry point calls it (tests/test_cli.py,
test_cli_inputs_property.py, test_cli_bad_input.py): no interpreter start and numpy/scipy
import per case."""

from __future__ import annotations

import contextlib
import io
import subprocess


def run_cli(*args: str) -> subprocess.CompletedProcess:
    """main()'s exit status and what it printed on stdout and stderr."""
    from vsa_embody.app.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(list(args))
        except SystemExit as exc:  # argparse: a usage error (2), --help (0)
            code = exc.code if isinstance(exc.code, int) else int(exc.code is not None)
    return subprocess.CompletedProcess(["vsa-embody", *args], code, out.getvalue(),
                                       err.getvalue())
