"""Running a sweep on Dask (``dask.distributed``), resumably, with a progress bar.

:func:`run_sweep` skips the points already in the store, submits the rest as tasks
(chunks of ``spec.chunk`` points, or :func:`.spec.auto_chunk`'s,
:func:`.evaluate.evaluate_chunk`) to a Dask
cluster — by default a ``LocalCluster`` with one single-threaded worker process per
core of this machine, or the existing cluster at ``scheduler`` — and stores every
task's rows the moment it completes.  The client is the only writer, so workers
need no shared file system; a remote cluster needs ``vsa_embody`` installed on its
workers.  A worker that dies mid-task has its task rerun by Dask on another
worker; on SIGINT the client stops, keeps what is stored and merges it, and a rerun
continues where it stopped.

Before any cluster starts, the grid's size and ``workers`` are checked against the
registry's caps, the output folder is checked and locked (:meth:`.store.SweepStore.lock`,
held until the tables are written), and the store is read.  An existing scheduler is
probed first with Dask's own comm handshake under a deadline
(``limits.scheduler_timeout``): ``dask.distributed`` bounds the TCP connect but not the
handshake read after it, so a server that accepts and never answers would hang the
client, and one that answers in another protocol (HTTP) has its first bytes read as a
frame length.
"""

from __future__ import annotations

import asyncio
import logging
import math
import os
import socket
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from ... import settings as S
from ...errors import ProblemError, VsaError
from .evaluate import evaluate_chunk
from .spec import SweepSpec, auto_chunk, check_grid_size, check_workers
from .store import SweepStore


@dataclass
class SweepSummary:
    """What :func:`run_sweep` did.

    Attributes:
        total: grid points; skipped: already stored before this run; computed: finished
            in this run; failed: tasks that raised (not stored; a rerun retries them).
        counts: grid points by status after the run (ok, infeasible, invalid, pending).
        interrupted: whether SIGINT stopped the run.
        workers: Dask workers used; scheduler: its address.
        startup_seconds: time to start or connect to the cluster; compute_seconds: from
            the first submission to the last stored result; worker_seconds: the sum of
            the points' own wall times (the per-point cost times the points);
            cpu_seconds: the sum of their CPU times (less than worker_seconds when the
            workers share their cores with other work).
        tables: the Parquet and CSV written; table: the same rows as an Arrow table
            (what the plots are drawn from); errors: messages of failed tasks.
        dashboard: the address of the cluster's Dask dashboard ("" without one).
    """

    total: int
    skipped: int
    computed: int = 0
    failed: int = 0
    counts: dict[str, int] = field(default_factory=dict)
    interrupted: bool = False
    workers: int = 0
    scheduler: str = ""
    startup_seconds: float = 0.0
    compute_seconds: float = 0.0
    worker_seconds: float = 0.0
    cpu_seconds: float = 0.0
    tables: tuple = ()
    table: object = field(default=None, repr=False)
    errors: list[str] = field(default_factory=list)
    dashboard: str = ""

    @property
    def throughput(self) -> float:
        """Points per second of wall time over this run's computation."""
        return self.computed / self.compute_seconds if self.compute_seconds > 0 else math.nan


class Progress:
    """A one-line progress bar with ETA on stderr (a line per 10 % when not a terminal)."""

    def __init__(self, total: int, stream=None, width: int = 30) -> None:
        self.total, self.done, self.infeasible = total, 0, 0
        self.stream = sys.stderr if stream is None else stream
        self.width = width
        self.t0 = time.perf_counter()
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self._last_decile = -1

    def update(self, rows: list[dict]) -> None:
        """Count the rows of a finished task and redraw."""
        self.done += len(rows)
        self.infeasible += sum(r.get("status") != "ok" for r in rows)
        self.draw()

    def draw(self, final: bool = False) -> None:
        elapsed = time.perf_counter() - self.t0
        frac = self.done / self.total if self.total else 1.0
        eta = elapsed / frac * (1 - frac) if frac > 0 else math.nan
        bar = "#" * int(round(frac * self.width))
        line = (f"[{bar:<{self.width}}] {self.done}/{self.total} points "
                f"({self.infeasible} not ok) {frac:4.0%}  elapsed {_clock(elapsed)}  "
                f"ETA {_clock(eta)}")
        if self.tty:
            print("\r" + line, end="\n" if final else "", file=self.stream, flush=True)
        elif final or int(frac * 10) > self._last_decile:
            self._last_decile = int(frac * 10)
            print(line, file=self.stream, flush=True)


def _clock(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "--:--"
    m, s = divmod(int(round(seconds)), 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m:02d}:{s:02d}"


def _log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def probe_scheduler(address: str, timeout: float | None = None) -> None:
    """Connect to the Dask scheduler at ``address`` and complete the comm handshake within
    ``timeout`` seconds (default ``limits.scheduler_timeout``), then close.

    Raises a one-line :class:`VsaError` if nothing answers, if the handshake does not
    finish in time, or if the answer is not the Dask protocol; a malformed address is a
    :class:`ProblemError`.
    """
    from distributed.comm import connect
    from distributed.comm.addressing import get_address_host_port
    from distributed.security import Security
    seconds = float(S.get("limits.scheduler_timeout", timeout))
    try:
        host, port = get_address_host_port(address)
    except (TypeError, ValueError) as exc:
        raise ProblemError(f"scheduler address {address!r} is not a Dask address "
                           f"(tcp://HOST:PORT): {exc}") from None
    try:  # first the connection alone, so that a timeout below is the handshake's
        socket.create_connection((host, port), timeout=seconds).close()
    except OSError as exc:
        raise VsaError(f"cannot connect to the Dask scheduler {address!r}: "
                       f"{exc.strerror or exc}") from None
    connection_args = Security().get_connection_args("client")

    async def handshake() -> None:
        comm = await connect(address, timeout=seconds, **connection_args)
        comm.abort()

    try:
        _run_coroutine(asyncio.wait_for(handshake(), seconds))
    except (TimeoutError, asyncio.TimeoutError):
        raise VsaError(f"the Dask scheduler {address!r} accepted the connection but did not "
                       f"answer the handshake within {seconds:g} s "
                       f"(limits.scheduler_timeout); is it a Dask scheduler?") from None
    except OSError as exc:  # refused, unreachable, closed (distributed's CommClosedError)
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise VsaError(f"cannot connect to the Dask scheduler {address!r}: {reason}") from None
    except Exception:  # the reply is not the Dask protocol (an HTTP server, ...)
        raise VsaError(f"the server at {address!r} is not a Dask scheduler: its answer to "
                       f"the handshake is not the Dask protocol") from None


def _run_coroutine(coroutine) -> None:
    """Run ``coroutine`` to its end on a new event loop; in a thread of its own when this
    thread already runs one (a notebook)."""
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        asyncio.run(coroutine)
        return
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(1) as pool:
        pool.submit(asyncio.run, coroutine).result()


def start_client(scheduler: str | None = None, workers: int | None = None,
                 timeout: float | None = None, probe: bool = True, dashboard: bool = False,
                 fork_server: bool = False):
    """A Dask client: on the cluster at ``scheduler`` (probed first unless ``probe`` is
    false, see :func:`probe_scheduler`; ``timeout`` [s], default
    ``limits.scheduler_timeout``), or on a new ``LocalCluster`` of ``workers``
    single-threaded worker processes (default: this machine's cores), with Dask's web
    dashboard on a free port when ``dashboard`` is true (it needs ``bokeh``, and starting
    it costs about a second: the command line asks for it, tests and scripts need not).
    ``fork_server``: fork the local workers from :func:`start_fork_server`'s server."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        if probe:
            probe_scheduler(scheduler, timeout)
        seconds = float(S.get("limits.scheduler_timeout", timeout))
        try:
            return Client(scheduler, timeout=seconds)
        except (OSError, TimeoutError, ValueError) as exc:
            raise VsaError(f"cannot connect to the Dask scheduler {scheduler!r}: {exc}") from None
    n = workers or os.cpu_count() or 1
    # Only CRITICAL from the cluster's own log: a failing task reaches the sweep through its
    # future (counted and reported in the summary), while the ERROR records of a cluster
    # shutting down after a Ctrl-C (a worker's heartbeat to the closed scheduler) are
    # tracebacks on the user's terminal that say nothing about the results.
    import dask
    forked = fork_server and start_fork_server()
    method = {"distributed.worker.multiprocessing-method": "forkserver"} if forked else {}
    with dask.config.set(method):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=":0" if dashboard else None,
                               silence_logs=logging.CRITICAL)
    return Client(cluster)


#: What a local worker imports, once, in the fork server that forks the workers.
WORKER_MODULES = ("distributed", "scipy.optimize", "vsa_embody.app.sweep.evaluate",
                  "vsa_embody.search.lockstep", "vsa_embody.search.motion",
                  "vsa_embody.simulate.compiled_physical", "vsa_embody.designs.registry")
def start_fork_server() -> bool:
    """Start the process that the local cluster's workers are forked from
    (``multiprocessing``'s fork server, once per process), with :data:`WORKER_MODULES`
    imported in it once; returns whether it runs (POSIX only).

    Dask spawns each worker as a fresh interpreter that imports numpy, scipy, distributed
    and this package on its own: seconds of CPU per worker, and as many again to tear it
    down.  Forked from the server, the workers start with those imports done.  The server
    keeps the environment it starts with (``$VSA_EMBODY_MODELS``, ...): the command line
    uses it; a process that changes its environment later (a test suite) should not."""
    import multiprocessing
    if "forkserver" not in multiprocessing.get_all_start_methods():
        return False
    from multiprocessing import forkserver
    multiprocessing.get_context("forkserver").set_forkserver_preload(list(WORKER_MODULES))
    forkserver.ensure_running()
    import distributed.utils as du
    if hasattr(du, "_forkserver_preload_set"):
        du._forkserver_preload_set = True  # distributed would replace the preload list
    return True


def run_sweep(spec: SweepSpec, *, scheduler: str | None = None, workers: int | None = None,
              out=None, progress: bool = True, dashboard: bool = False,
              fork_server: bool = False,
              log: Callable[[str], None] | None = _log) -> SweepSummary:
    """Run (or continue) ``spec``'s sweep; store, merge and return a summary.

    ``scheduler``, ``workers`` and ``out`` override the spec's.  Every grid point is
    computed once: stored points are skipped, each remaining point is in exactly one
    task, and a task's rows are stored once, when it completes.  ``dashboard``: start a
    local cluster with Dask's dashboard; its address (or that of an existing cluster's
    dashboard) is logged at start and kept in the summary.  ``fork_server``: fork the local
    cluster's workers from a preloaded server (:func:`start_fork_server`).
    """
    log = log or (lambda _m: None)
    store = SweepStore(out or spec.out)
    scheduler = scheduler or spec.scheduler
    workers = check_workers(workers or spec.workers)
    check_grid_size({a.name: len(a.values) for a in spec.axes})
    with store.lock():
        return _run_locked(spec, store, scheduler, workers, progress, log, dashboard,
                           fork_server)


def _say_engine(spec: SweepSpec, log: Callable[[str], None]) -> None:
    """Say so when a spec that names no engine will run on scipy: the workers would fall
    back to the reference engine (about 100 times slower per point) where the compiled one
    is not built, and their own warning never reaches the user's terminal."""
    if spec.base.get("engine") is not None:
        return
    from ...simulate.compiled import availability
    ok, why = availability()
    if not ok:
        log(f"sweep: {why}; the points run on the reference engine (scipy), about 100 times "
            f"slower per point")


def _run_locked(spec: SweepSpec, store: SweepStore, scheduler, workers, progress: bool,
                log: Callable[[str], None], dashboard: bool = False,
                fork_server: bool = False) -> SweepSummary:
    points = spec.points()
    done = store.finished()
    todo = [p for p in points if p.key not in done]
    summary = SweepSummary(total=len(points), skipped=len(points) - len(todo))
    if todo and scheduler:
        probe_scheduler(scheduler)  # a bad scheduler: its one line, before the plan's
    log(f"sweep: {len(points)} points ({' x '.join(map(str, spec.shape))} over "
        f"{', '.join(a.name for a in spec.axes)}), {summary.skipped} already finished in "
        f"{store.points_dir}, {len(todo)} to compute")
    if todo:
        if scheduler is None:  # local workers: they see the models folder this process does
            _say_engine(spec, log)
        _compute(spec, todo, store, summary, scheduler, workers, progress, log, dashboard,
                 fork_server)
    rows = store.finished()
    parquet, csv, table = store.write_tables(spec, rows)
    summary.tables, summary.table = (parquet, csv), table
    statuses = table.column("status").to_pylist()
    summary.counts = {s: statuses.count(s) for s in dict.fromkeys(statuses)}
    return summary


def _compute(spec: SweepSpec, todo, store: SweepStore, summary: SweepSummary,
             scheduler, workers, progress: bool, log, dashboard: bool = False,
             fork_server: bool = False) -> None:
    from dask.distributed import as_completed
    t0 = time.perf_counter()
    client = start_client(scheduler, workers, probe=False, dashboard=dashboard,
                          fork_server=fork_server)
    try:
        client.run(_warm_up)  # imports on every worker, so timing starts with work
        summary.startup_seconds = time.perf_counter() - t0
        summary.workers = len(client.scheduler_info().get("workers", {}))
        summary.scheduler = str(client.scheduler.address)
        size = spec.chunk or auto_chunk(len(todo), summary.workers)
        chunks = [todo[i:i + size] for i in range(0, len(todo), size)]
        payloads = [[{"index": p.index, "key": p.key, "values": p.values,
                      "settings": p.settings, "motor_work": spec.motor_work} for p in chunk]
                    for chunk in chunks]
        log(f"sweep: {len(chunks)} tasks on {summary.workers} Dask workers at "
            f"{summary.scheduler} (started in {summary.startup_seconds:.1f} s)")
        summary.dashboard = dashboard_link(client) if dashboard or scheduler else ""
        if summary.dashboard:
            log(f"sweep: Dask dashboard at {summary.dashboard} (progress, workers, load); "
                f"redraw the plots meanwhile with --plot-only")
        bar = Progress(len(todo)) if progress else None
        t1 = time.perf_counter()
        futures = [client.submit(evaluate_chunk, payload, pure=False) for payload in payloads]
        try:
            for future in as_completed(futures):
                try:
                    rows = future.result()
                except Exception as exc:  # a bug or a worker killed too often: not stored
                    summary.failed += 1
                    summary.errors.append(f"{type(exc).__name__}: {exc}")
                    continue
                store.save(rows)
                summary.computed += len(rows)
                summary.worker_seconds += sum(r["seconds"] for r in rows)
                summary.cpu_seconds += sum(r.get("cpu_seconds", 0.0) for r in rows)
                summary.compute_seconds = time.perf_counter() - t1
                if bar:
                    bar.update(rows)
        except KeyboardInterrupt:
            summary.interrupted = True
            client.cancel(futures)
        if bar and (bar.tty or bar.done < bar.total):
            bar.draw(final=True)
    finally:
        _close(client)


def dashboard_link(client) -> str:
    """The address of the cluster's Dask dashboard, or "" when it runs none."""
    services = client.scheduler_info().get("services", {})
    if "dashboard" not in services:
        return ""
    try:
        return str(client.dashboard_link)
    except Exception:  # a scheduler whose address Dask cannot format into a link
        return ""


def _warm_up() -> None:
    """Import what a point needs on a worker (the optimisers, scipy's Brent, the physical
    plant) and load the compiled engine where it is built."""
    import scipy.optimize  # noqa: F401  (minimize imports it on first use: ~0.5 s)

    from ...designs import registry  # noqa: F401
    from ...search import lockstep, motion  # noqa: F401
    from ...simulate import compiled_physical, physical  # noqa: F401
    from . import evaluate  # noqa: F401
    compiled_physical.availability()


def _close(client) -> None:
    cluster = getattr(client, "cluster", None)
    try:
        client.close(timeout=10)
        if cluster is not None:
            cluster.close(timeout=10)
    except Exception:  # shutting down: everything finished is stored already
        pass


__all__ = ["Progress", "SweepSummary", "WORKER_MODULES", "dashboard_link", "probe_scheduler",
           "run_sweep", "start_client", "start_fork_server"]
