"""``vsa-embody sweep``: its flags and its runner (the study is :mod:`.sweep`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import defaults as D
from ..errors import ProblemError
from .io import check_output_dir


def create_command_parser(sub) -> None:
    p = sub.add_parser("sweep", help="a design study: optimise every point of a grid on Dask "
                       "(resumable; Parquet, CSV, plots)")
    p.add_argument("spec", metavar="SPEC.toml", help="sweep spec: [base] settings, [axes] "
                   "(see docs/sweeps.md)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on this existing Dask cluster (default: the spec's, else a "
                   "local cluster)")
    p.add_argument("--workers", type=int, help="local cluster: worker processes (default: the "
                   "spec's, else this machine's cores)")
    p.add_argument("--out", metavar="DIR", help="output folder (default: the spec's out, else "
                   "results/sweep-<spec name>)")
    p.add_argument("--no-plots", action="store_true", help="skip the plots")
    p.add_argument("--plot-only", action="store_true", help="compute nothing: redraw the "
                   "plots from the points stored so far (safe while the sweep runs)")
    p.add_argument("--no-dashboard", action="store_true", help="local cluster: start no "
                   "Dask dashboard (its address is printed at start otherwise)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """A design study on Dask: every grid point of SPEC optimised, stored, plotted.

    The flags and the spec are checked first, then the output folder is locked (held
    through the plots), and only then does a cluster start."""
    from .sweep import SweepStore, load_spec, run_sweep
    from .sweep.plots import plot_names, plot_sweep
    from .sweep.spec import check_workers
    check_workers(args.workers, "--workers")
    if args.plot_only and args.no_plots:
        raise ProblemError("--plot-only draws the plots and --no-plots skips them: give one")
    if args.out is not None:
        check_output_dir(args.out, "--out")
    spec = load_spec(args.spec)
    out = Path(args.out) if args.out is not None else spec.out
    if args.plot_only:
        return plot_only(spec, out)
    plots_to_write = [] if args.no_plots else [f"plots/{n}" for n in plot_names(spec)]
    with SweepStore(out).lock(plots_to_write):
        res = run_sweep(spec, scheduler=args.scheduler, workers=args.workers, out=out,
                        progress=not args.quiet, dashboard=not args.no_dashboard,
                        fork_server=True)
        plots = []
        if not args.no_plots and res.computed + res.skipped > 0:
            plots = plot_sweep(spec, res.table, f"{out}/plots")
    counts = ", ".join(f"{n} {s}" for s, n in res.counts.items())
    per_point = res.worker_seconds / res.computed if res.computed else float("nan")
    ran = (f", {res.computed} computed in {res.compute_seconds:.1f} s on {res.workers} "
           f"workers ({per_point:.3g} s per point on a worker)" if res.computed else "")
    print(f"{res.total} points: {counts}; {res.skipped} were already finished{ran}\n"
          f"wrote {res.tables[0]}, {res.tables[1]}"
          + (f" and {len(plots)} plot(s) in {out}/plots" if plots else ""))
    for message in res.errors[:5]:
        print(f"{D.PROG}: task failed (rerun to retry): {message}", file=sys.stderr)
    if res.interrupted:
        print(f"{D.PROG}: interrupted; {res.computed + res.skipped} of {res.total} points are "
              f"stored, rerun the same command to continue", file=sys.stderr)
        return 130
    return 1 if res.failed else 0


def plot_only(spec, out: Path) -> int:
    """Redraw the plots of ``spec`` from what ``out``'s store holds now; compute nothing.

    It takes no lock: a running sweep holds it, and this only reads.  The store's files are
    written whole and renamed into place, so every file read is a complete task; points not
    stored yet are grey (pending).  The plots are written atomically too, so a viewer never
    sees half an image, and the sweep's own final plots replace them."""
    from .sweep import SweepStore
    from .sweep.plots import plot_names, plot_sweep
    store = SweepStore(out)
    if not store.points_dir.is_dir():
        raise ProblemError(f"no sweep store in {str(out)!r} (no points/ folder): run "
                           f"`{D.PROG} sweep {spec.source or 'SPEC'}` first, or give its --out")
    store.check([f"plots/{n}" for n in plot_names(spec)])
    table = store.table(spec)
    statuses = table.column("status").to_pylist()
    done = len(statuses) - statuses.count("pending")
    if not done:
        print(f"{len(statuses)} points, none finished yet in {store.points_dir}: nothing to plot")
        return 0
    (out / "plots").mkdir(exist_ok=True)
    plots = plot_sweep(spec, table, out / "plots")
    print(f"{done} of {len(statuses)} points finished ({statuses.count('ok')} ok); wrote "
          f"{len(plots)} plot(s) in {out}/plots")
    return 0
