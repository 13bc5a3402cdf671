"""The console entry point (``vsa-embody`` and ``python -m vsa_embody``).

It imports the command line inside its own SIGINT handling, so a Ctrl-C while the CLI
module loads is one line and exit status 130, as it is once :func:`vsa_embody.app.cli.main`
runs.  What remains outside is only the interpreter's start and this package's small
``__init__`` (no numpy, no scipy).
"""

from __future__ import annotations

import sys

from .defaults import PROG


def main() -> int:
    """Import the CLI and run it; 130 when interrupted while importing."""
    try:
        from .app.cli import main as cli_main
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
    return cli_main()
