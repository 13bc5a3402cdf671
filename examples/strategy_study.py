"""What the actuator should do after a disturbance: the strategies on the paper's Duffing case.

Pulses of 0.1 s on the load that add or remove 5 % and 20 % of the desired energy E_d, at two
phases of the orbit, against the strategies of :mod:`vsa_embody.simulate.strategies`
(paper, reembody, restore, limitcycle).  For each: the time from the pulse's end until E
stays within 1 % of E_d ("never"; limitcycle: the cycle's measure), J over the horizon
against the strategy's undisturbed J, and the motor work of the physical plant
(antagonistic-quadratic design, the compiled engine where built) under the same law and
force.  Prints the Markdown table and draws E(t), x3(t) and x4(t) per strategy for one case.

    python examples/strategy_study.py [FIGURE.png] [--horizon T] [--quick] [--table FILE]

``--table FILE`` also writes the undisturbed lines and the table as Markdown, for
``python build_scripts/update_docs.py strategies=FILE`` (docs/disturbance.md).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from vsa_embody import Motion, Problem
from vsa_embody.app.io import write_text
from vsa_embody.app.plotting import plt, save_figure
from vsa_embody.designs.registry import get_design
from vsa_embody.simulate.disturbance import Disturbance
from vsa_embody.simulate.strategies import (
    STRATEGIES,
    make_strategy,
    orbit_action,
    physical_strategy,
    pulse_for,
    run_strategy,
    settle_time,
)

X3_0 = -0.11667          # the best v = 0 embodiment of the paper case (docs/problem1.md)
DURATION = 0.1
PHASES = (0.25, 0.6)     # of the period, from the pulse's start time's whole period


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("figure", nargs="?", default="docs/images/strategies.png")
    ap.add_argument("--horizon", type=float, default=100.0, help="T [s] (the paper's 100)")
    ap.add_argument("--quick", action="store_true", help="one case, no physical plant")
    ap.add_argument("--table", help="also write the table (Markdown) to this file")
    ap.add_argument("--phases", type=float, nargs="+", default=list(PHASES),
                    help="phases of the pulse's start, fractions of the period")
    args = ap.parse_args()
    p = Problem(Motion.duffing(), horizon=args.horizon)
    _, P = orbit_action(p)
    design = get_design("antagonistic-quadratic")
    fractions = (0.2,) if args.quick else (0.05, 0.2, -0.05, -0.2)
    phases = args.phases[:1] if args.quick else args.phases
    base = {}
    for name in STRATEGIES:
        s = make_strategy(name, p, X3_0)
        none = Disturbance("pulse", 0.0, 2 * P, DURATION)
        base[name] = (run_strategy(s, none, n_out=2).J,
                      None if args.quick else physical_strategy(s, none, design))
    lines: list[str] = []

    def emit(line: str) -> None:
        print(line, flush=True)
        lines.append(line)

    lc = make_strategy("limitcycle", p, X3_0)
    cyc = lc.cycle
    emit(f"- limit cycle: mu = {cyc.mu:.6g}, omega = {cyc.omega:.6g} rad/s, a = {cyc.a:.6g}, "
          f"x0 = {cyc.x0:.6g} (period {cyc.period:.6g} s, amplitude {cyc.amplitude:.6g}, fit "
          f"residual {cyc.residual:.2g}); its x3° = {lc.x3_0:.6g}, x4° = {lc.x4_0:.6g}")
    for name, (J, W) in base.items():
        emit(f"- undisturbed {name} (T = {p.horizon:g} s): J = {J:.4f}, motor work "
              + ("-" if W is None else f"{W:.1f} J"))
    emit("")
    emit("| pulse | strategy | E after pulse | E at T | within 1 % after | J | J / J_undist. "
         "| motor work [J] |")
    emit("|---|---|---:|---:|---:|---:|---:|---:|")
    def own(name: str) -> str:
        """The undisturbed run of the strategy's embodiment: the paper's law on its motion."""
        return "limitcycle" if name == "limitcycle" else "paper"

    shown = None
    for phase in phases:
        start = 2 * P + phase * P
        for frac in fractions:
            d = pulse_for(p, X3_0, frac, start, DURATION)
            runs = {}
            for name in STRATEGIES:
                t0 = time.perf_counter()
                s = make_strategy(name, p, X3_0)
                r = run_strategy(s, d)
                work = None if args.quick else physical_strategy(s, d, design)
                settle = settle_time(r, d.end)
                i_end = int((r.t <= d.end).sum())
                emit(f"| {frac:+.0%} at {phase:g} P ({d.amplitude:+.3f} N) | {name} | "
                     f"{r.energy[i_end]:.4f} | {r.energy[-1]:.4f} | "
                     + ("never" if math.isinf(settle) else f"{settle:.2f} s")
                     + f" | {r.J:.4f} | {r.J / base[own(name)][0]:.4f} | "
                     + ("" if work is None else f"{work:.1f}") + " |")
                runs[name] = r
                print(f"  ({name}: {time.perf_counter() - t0:.1f} s)", file=sys.stderr,
                      flush=True)
            if shown is None or (frac == 0.2 and phase == phases[0]):
                shown = (d, frac, phase, runs)
    d, frac, phase, runs = shown
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    for name, r in runs.items():
        w = r.t <= min(p.horizon, 40.0)          # the pulse and the settling, legibly
        axes[0].plot(r.t[w], r.energy[w], label=name, lw=1)
        axes[1].plot(r.t[w], r.x[2][w], label=name, lw=0.8)
        axes[2].plot(r.t[w], r.x[3][w], label=name, lw=0.8)
    E_d = runs["paper"].E_d
    axes[0].axhspan(0.99 * E_d, 1.01 * E_d, color="0.85", zorder=0)
    for ax in axes:
        ax.axvline(d.start, color="0.5", ls=":", lw=0.8)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("E = x2²/2 − Φ(x1)\n(limitcycle: its measure)")
    axes[1].set_ylabel("x3 = r̄ [m]")
    axes[2].set_ylabel("x4 = k [N/m]")
    axes[2].set_xlabel("t [s]")
    axes[0].legend(fontsize=8)
    axes[0].set_title(f"pulse {d.amplitude:+.3f} N for {d.duration:g} s at {d.start:.2f} s "
                      f"({frac:+.0%} of E_d); grey: E within 1 % of E_d; the first "
                      f"{min(p.horizon, 40.0):g} s of {p.horizon:g}", fontsize=9)
    fig.tight_layout()
    out = save_figure(fig, args.figure, dpi=80)
    plt.close(fig)
    if out.suffix.lower() == ".png":
        _shrink_png(out)
    written = [str(out)]
    if args.table:
        written.append(str(write_text(args.table, "\n".join(lines) + "\n")))
    print(f"wrote {', '.join(written)}")


def _shrink_png(path) -> None:
    """Rewrite the PNG with a 64-colour palette (about 40 kB instead of 150 kB: the lines'
    antialiasing makes the full-colour file large)."""
    from PIL import Image  # matplotlib's own dependency
    with Image.open(path) as im:
        small = im.convert("RGB").quantize(colors=64, method=Image.Quantize.MAXCOVERAGE)
    small.save(path, optimize=True)


if __name__ == "__main__":
    main()
