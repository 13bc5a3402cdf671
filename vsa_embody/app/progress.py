"""Progress lines on stderr: each optimiser simulation, and one long simulation throttled."""

from __future__ import annotations

import sys
import time

from .. import defaults as D


def optimizer_progress(enabled: bool):
    """``optimize -v``: a reporter printing every simulation (x3°, J), or None."""
    if not enabled:
        return None
    count = [0]

    def report(x3: float, J: float) -> None:
        count[0] += 1
        print(f"  simulation {count[0]}: x3° = {x3:+.6f}  J = {J:.6g}", file=sys.stderr)

    return report


class RunProgress:
    """Throttled progress of one long simulation on stderr (``simulate``).

    A line at each tenth of the horizon T once :data:`defaults.PROGRESS_SECONDS` passed
    since the previous line (so a short run prints nothing and a long one at most nine
    lines), and one every :data:`defaults.PROGRESS_STALL_SECONDS` without a line, while t
    stands still ("stalled") or crawls within a tenth ("slow").
    Each line names the run's caps, so a crawling run says how far it is from its error.
    """

    def __init__(self, horizon: float, unit: str, caps: str) -> None:
        self.horizon, self.unit, self.caps = horizon, unit, caps
        self.last = time.monotonic()
        self.t = 0.0
        self.next_tenth = 1

    def __call__(self, t: float, count: int, seconds: float) -> None:
        now = time.monotonic()
        tenth = int(10.0 * t / self.horizon) if self.horizon > 0 else 0
        advanced = tenth >= self.next_tenth and now - self.last >= D.PROGRESS_SECONDS
        # the heartbeat: a line every PROGRESS_STALL_SECONDS without one, whether t stands
        # still or crawls within one tenth of the horizon
        quiet = now - self.last >= D.PROGRESS_STALL_SECONDS
        stalled = quiet and t <= self.t
        self.t = max(self.t, t)
        if not (advanced or quiet):
            return
        self.last = now
        self.next_tenth = max(self.next_tenth, tenth + 1)
        print(f"  simulate: t = {self.t:.6g} of {self.horizon:g} s "
              f"({100.0 * self.t / self.horizon:.0f} %), {seconds:.0f} s wall, "
              f"{count} {self.unit}{self._state(advanced, stalled)}; "
              f"caps {self.caps}", file=sys.stderr, flush=True)


    @staticmethod
    def _state(advanced: bool, stalled: bool) -> str:
        """`` (stalled)`` while t stands still, `` (slow)`` while it crawls, else ``""``."""
        if advanced:
            return ""
        return " (stalled)" if stalled else " (slow)"


def run_progress(args, horizon: float, engine: str) -> RunProgress | None:
    """The progress reporter of ``simulate`` (None when it is off): on when stderr is a
    terminal or with ``--progress``, off with ``-q``; the engine's caps in each line."""
    if args.quiet or not (args.progress or sys.stderr.isatty()):
        return None
    if engine == "fmu":
        return RunProgress(horizon, "communication steps",
                           f"{D.MAX_COSIM_STEPS:g} steps per horizon")
    return RunProgress(horizon, "rhs evaluations",
                       f"max_rhs = {D.REFERENCE_MAX_RHS:g} evaluations, max_seconds = "
                       f"{D.REFERENCE_MAX_SECONDS:g} s")
