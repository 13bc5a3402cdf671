"""Reproduction of the paper's Section 6: the harmonic and the Duffing example.

:func:`reproduce` runs everything and returns a plain dictionary (the JSON
written by ``vsa-embody reproduce``); :func:`format_table` renders the table
beside the paper's printed numbers.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from .. import defaults as D
from ..model.problem import COST_PRESETS, Motion, Problem
from ..search.engines import CostEvaluator, default_engine
from ..search.methods import default_bounds, linesearch, minimize, scan
from ..simulate.reference import simulate
from . import plotting
from .io import write_json, write_text

#: The costs the paper prints in Section 6.2 (Table 1 parameters, T = 100 s).
PAPER_J = {
    (False, "linesearch"): 141.374, (False, "brute force"): 141.316,
    (True, "linesearch"): 158.397, (True, "brute force"): 155.998,
}

#: Harmonic starts (x1°, x2°) to check the a-priori optimum x3° = 0, x4° = m omega^2.
HARMONIC_STARTS = ((1.0, 0.0), (0.5, 0.8), (-1.3, -0.4))


def duffing_problem(cost: str = "reported", fixed_stiffness: bool = False,
                    horizon: float = D.HORIZON) -> Problem:
    """The paper's Duffing case of Table 1 (the library's defaults), over ``horizon``."""
    return Problem(Motion.duffing(), horizon=horizon, cost=cost,
                   fixed_stiffness=fixed_stiffness)


def harmonic_case() -> list[dict]:
    """Section 6.1: x3° = 0, x4° = 1 gives u = 0 and J = 0 from any (x1°, x2°)."""
    rows = []
    for x1, x2 in HARMONIC_STARTS:
        p = Problem(Motion.harmonic(1.0), mass=1.0, x1_0=x1, x2_0=x2, cost="eq13")
        r = simulate(p, 0.0, 1.0 if x1 == 0 else None)
        rows.append({"x1_0": x1, "x2_0": x2, "x3_0": r.x3_0, "x4_0": r.x4_0,
                     "max_abs_u": float(np.abs(r.u).max()), "max_abs_h": float(np.abs(r.h).max()),
                     "J_eq13": r.cost(COST_PRESETS["eq13"]),
                     "J_reported": r.cost(COST_PRESETS["reported"])})
    return rows


def _row(stiffness: str, cost: str, label: str, res, paper: float | None, seconds: float) -> dict:
    rel = None if paper is None else (res.J - paper) / paper
    return {"stiffness": stiffness, "cost": cost, "method": label, "engine": res.engine,
            "x3_0": res.x3_0,
            "x4_0": res.x4_0, "J": res.J, "paper_J": paper, "rel_diff": rel,
            "evaluations": res.evaluations, "seconds": seconds, "message": res.message,
            "travel": res.extra.get("travel"), "travel_bound": res.extra.get("travel_bound")}


def native_options() -> dict:
    """Engine options of the optimisations: the native engine's batches on every core
    where it is the default, else none (the pure-Python engines take no such option)."""
    if default_engine("reference") != "native":
        return {}
    return {"threads": max(1, min(os.cpu_count() or 1, 8))}


def reproduce(out: str | Path = "results", *, figures: bool = True,
              problem1: bool = True, log: Callable[[str], None] = print,
              horizon: float = D.HORIZON) -> dict:
    """Run Section 6 in full, write ``reproduction.json`` and figures into ``out``.

    ``horizon`` shortens the Duffing runs (a quick check of the pipeline); the paper's
    numbers are compared only at its own horizon, T = 100 s.  ``problem1`` adds Problem 1 in
    full (:func:`problem1_step`, a few minutes).
    """
    out = Path(out)
    t_start = time.perf_counter()
    log("harmonic oscillator (Section 6.1): x3° = 0, x4° = 1")
    harmonic = harmonic_case()
    for h in harmonic:
        log(f"  (x1°, x2°) = ({h['x1_0']}, {h['x2_0']}): max|u| = {h['max_abs_u']:.2e}, "
            f"J = {h['J_eq13']:.2e}")
    rows: list[dict] = []
    ls_results: dict[tuple[str, bool], object] = {}
    cases = [(cost, fixed) for cost in ("reported", "eq13") for fixed in (False, True)]
    methods = (("linesearch", linesearch, "linesearch"), ("brute force", scan, "brute force"),
               ("minimize", minimize, "brute force"))
    total, done = len(cases) * len(methods), 0
    opts = native_options()
    cpu = 0.0  # CPU seconds of the optimisations (all threads): the machine may be shared
    log(f"optimisations on the {default_engine('reference')} engine (scans: "
        f"{default_engine('batch')})" + (f", batches on {opts['threads']} threads" if opts else ""))
    for cost, fixed in cases:
        p = duffing_problem(cost, fixed, horizon)
        stiffness = "fixed" if fixed else "variable"
        for label, fn, paper_key in methods:
            done += 1
            t0, c0 = time.perf_counter(), time.process_time()
            res = fn(p, **opts)
            dt = time.perf_counter() - t0
            cpu += time.process_time() - c0
            paper = PAPER_J[(fixed, paper_key)] if horizon == D.HORIZON else None
            rows.append(_row(stiffness, cost, label, res, paper, dt))
            if label == "linesearch":
                ls_results[(cost, fixed)] = res
            log(f"[{done:2d}/{total}] Duffing {stiffness:8s} {cost:8s} {label:11s} "
                f"x3° = {res.x3_0:+.6f}  J = {res.J:10.4f}  ({res.evaluations} sims, {dt:.2f} s)")
    optimisation_seconds = sum(r["seconds"] for r in rows)
    log(f"{total} optimisations, {sum(r['evaluations'] for r in rows)} simulations: "
        f"{optimisation_seconds:.2f} s wall, {cpu:.2f} s CPU")
    result = {"harmonic": harmonic, "duffing": rows,
              "paper_J": {f"{'fixed' if f else 'variable'} {m}": v
                          for (f, m), v in PAPER_J.items()},
              "cost_presets": {k: list(v) for k, v in COST_PRESETS.items()},
              "optimisation_seconds": optimisation_seconds, "optimisation_cpu_seconds": cpu,
              "engines": sorted({r["engine"] for r in rows}), "seconds": None}
    result["horizon"] = horizon
    result["fmu_check"] = fmu_check(ls_results[("reported", False)], log, horizon=horizon)
    if problem1:
        result["problem1"] = problem1_step(out, figures=figures, log=log, horizon=horizon)
    if figures:
        log("figures: Fig. 1 (phase plane), Fig. 2 (x3, x4), cost curves")
        best = {f"{r['cost']} ({r['stiffness']} stiffness)": r["x3_0"]
                for r in rows if r["method"] == "brute force"}
        result["figures"] = [str(f) for f in _figures(out, ls_results[("reported", False)],
                                                      best, horizon)]
    result["seconds"] = time.perf_counter() - t_start
    write_json(out / "reproduction.json", result)
    write_text(out / "reproduction.md", format_table(result) + "\n")
    return result


def problem1_step(out: Path, *, figures: bool = True,
                  log: Callable[[str], None] = print, horizon: float = D.HORIZON) -> dict:
    """Problem 1 in full on the Duffing case: the `bound` table for both
    presets, its figures, and a periodic v(phase) run in the loop."""
    from ..problem1.periodic import periodic_study
    from .bound import bound_figure, bound_study, format_bound_table, study_dict
    log("Problem 1 in full (optimal v) on the Duffing case, both presets")
    studies = bound_study(duffing_problem(horizon=horizon), ("reported", "eq13"), log=log)
    data = study_dict(studies)
    data["table"] = format_bound_table(studies)
    data["periodic"] = {}
    for st in studies:
        best = st.rows[1]
        log(f"[{st.cost}] periodic v(phase), 20 harmonics, reference and sampled loops ...")
        ps = periodic_study(st.optimum, best.J, best.x3_0, harmonics=20, step=1e-3)
        data["periodic"][st.cost] = {**ps.__dict__, "kept_reference": ps.kept_reference,
                                     "kept_sampled": ps.kept_sampled}
        log(f"[{st.cost}]   J = {ps.J_reference:.4f} (reference), {ps.J_sampled:.4f} "
            f"(sampled, step 1e-3 s): keeps {100 * ps.kept_reference:.1f} % / "
            f"{100 * ps.kept_sampled:.1f} % of the gap")
    if figures:
        data["figures"] = [str(bound_figure(st, out / f"bound_{st.cost}.png"))
                           for st in studies]
    write_json(out / "bound.json", data)
    write_text(out / "bound.md", data["table"] + "\n")
    return data


def fmu_check(ls, log: Callable[[str], None], step: float = D.STEP,
              horizon: float = D.HORIZON) -> dict:
    """The Duffing optimum through the FMUs: co-simulated J of each kind against the
    reference at the line-search optimum, and the line search run on the native FMUs."""
    from ..cosim.master import cosimulate
    from ..errors import ProblemError
    p = duffing_problem("reported", False, horizon)
    ref = simulate(p, ls.x3_0, n_out=2).J
    check: dict = {"step": step, "x3_0": ls.x3_0, "reference_J": ref, "kinds": {}}
    for kind in ("native", "python"):
        try:
            res = cosimulate(p, ls.x3_0, step=step, fmus=kind)
        except ProblemError as exc:  # not built
            log(f"FMU check ({kind}): skipped: {exc}")
            check["kinds"][kind] = {"skipped": str(exc)}
            continue
        check["kinds"][kind] = {"J": res.J, "rel_diff": (res.J - ref) / ref,
                                "wall_time": res.wall_time}
        log(f"FMU check ({kind}, step {step:g} s): J = {res.J:.6f} against the reference "
            f"{ref:.6f} ({(res.J - ref) / ref:+.1e}), {res.wall_time:.2f} s")
    if "J" in check["kinds"].get("native", {}):
        t0 = time.perf_counter()
        fmu_ls = linesearch(p, engine="fmu", step=step)
        check["linesearch_native"] = {"x3_0": fmu_ls.x3_0, "J": fmu_ls.J,
                                      "evaluations": fmu_ls.evaluations,
                                      "seconds": time.perf_counter() - t0}
        log(f"line search on the native FMUs: x3° = {fmu_ls.x3_0:+.6f}, J = {fmu_ls.J:.4f} "
            f"({fmu_ls.evaluations} co-simulations)")
    return check


def _figures(out: Path, ls, best: dict[str, float], horizon: float) -> list[Path]:
    p = duffing_problem("reported", False, horizon)
    first = simulate(p, ls.extra["x3_init"], n_out=5001)
    optimum = simulate(p, ls.x3_0, n_out=5001)
    files = [plotting.phase_plane(first, optimum, out / "fig1_phase_plane.png"),
             plotting.equilibrium_and_stiffness(first, optimum,
                                                out / "fig2_equilibrium_stiffness.png")]
    lo, hi = default_bounds(p)
    grid = np.linspace(lo, hi, 201)
    engine, options = default_engine("batch"), native_options()
    curves = {}
    for c in ("reported", "eq13"):
        for f in (False, True):
            with CostEvaluator(duffing_problem(c, f), engine, **options) as ev:
                curves[f"{c} ({'fixed' if f else 'variable'} stiffness)"] = (grid, ev.many(grid))
    files.append(plotting.cost_curves(curves, best, out / "fig3_cost_curves.png"))
    return files


def format_table(result: dict) -> str:
    """Markdown table of the Duffing rows beside the paper's numbers."""
    lines = ["| stiffness | cost | method | x3° | x4° | J | paper J | rel. diff | sims |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|"]
    for r in result["duffing"]:
        rel = "" if r["rel_diff"] is None else f"{100 * r['rel_diff']:+.3f}%"
        lines.append(f"| {r['stiffness']} | {r['cost']} | {r['method']} | {r['x3_0']:.5f} | "
                     f"{r['x4_0']:.5f} | {r['J']:.3f} | "
                     f"{'' if r['paper_J'] is None else format(r['paper_J'], '.3f')} | {rel} | "
                     f"{r['evaluations']} |")
    h = result["harmonic"]
    worst_u = max(x["max_abs_u"] for x in h)
    worst_J = max(abs(x["J_eq13"]) for x in h)
    lines.append("")
    lines.append(f"Harmonic (x3° = 0, x4° = 1) from {len(h)} starts: max |u| = {worst_u:.1e}, "
                 f"max |J| = {worst_J:.1e}.")
    check = result.get("fmu_check")
    if check:
        lines.append("")
        lines.append(f"FMU co-simulation at the line-search optimum x3° = {check['x3_0']:.5f} "
                     f"(reported cost, step {check['step']:g} s; reference J = "
                     f"{check['reference_J']:.4f}):")
        for kind, c in check["kinds"].items():
            text = (f"J = {c['J']:.4f} ({c['rel_diff']:+.1e})" if "J" in c
                    else "not built (run `vsa-embody build-fmus`)")
            lines.append(f"- {kind} FMUs: {text}")
        if "linesearch_native" in check:
            ls = check["linesearch_native"]
            lines.append(f"- line search on the native FMUs: x3° = {ls['x3_0']:.5f}, "
                         f"J = {ls['J']:.3f} ({ls['evaluations']} co-simulations)")
    p1 = result.get("problem1")
    if p1:
        lines += ["", "Problem 1 in full (optimal null-space input v(t); gap = (J - J*)/J):",
                  "", p1["table"], ""]
        for cost, ps in p1["periodic"].items():
            lines.append(f"- {cost}: periodic v(phase) with {ps['harmonics']} harmonics in the "
                         f"loop: J = {ps['J_reference']:.4f} (reference), "
                         f"{ps['J_sampled']:.4f} (sampled, step {ps['step']:g} s), keeping "
                         f"{100 * ps['kept_reference']:.1f} % / {100 * ps['kept_sampled']:.1f} %"
                         f" of the gap")
    return "\n".join(lines)
