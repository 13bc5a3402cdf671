"""``vsa-embody verify``: the check a user puts in their CI.

Co-simulates the controller FMU with our plant, or theirs (``--plant/--map``), under both
master orderings (Gauss-Seidel and Jacobi, :data:`vsa_embody.cosim.master.ORDERINGS`) at
each step given, and compares J and the trajectories with the scipy reference.  A case
passes when |J - J_ref| / J_ref and the largest trajectory deviation (per state, relative
to that state's largest magnitude in the reference) are within their tolerances; a
co-simulation that fails (diverges, an FMU error) is a failed case, not a crash.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from xml.etree.ElementTree import Element, SubElement, indent, tostring

import numpy as np

from ..cosim.master import ORDERINGS, cosimulate
from ..errors import InfeasibleError
from ..model.problem import Problem
from ..settings import get
from ..simulate.reference import simulate

STATES = ("position", "velocity", "equilibrium", "stiffness")
#: Reference output points (the co-simulations record at the same times; the registry's
#: ``verify.n_points``).
N_POINTS = get("verify.n_points")


@dataclass
class Case:
    """One co-simulation against the reference."""

    ordering: str
    step: float
    J: float                 # NaN when the run failed
    rel_J: float             # (J - J_ref) / J_ref, NaN when the run failed
    deviation: float         # largest relative trajectory deviation, NaN when failed
    wall_time: float
    failure: str             # "" when the case passed

    @property
    def passed(self) -> bool:
        return not self.failure


def _deviation(ref, result) -> float:
    """max over states of max_t |x_fmu - x_ref| / max_t |x_ref| at the reference times."""
    t = result["time"]
    worst = 0.0
    for i, name in enumerate(STATES):
        want = np.interp(t, ref.t, ref.x[i]) if len(t) != len(ref.t) else ref.x[i]
        scale = max(float(np.abs(ref.x[i]).max()), 1e-12)
        worst = max(worst, float(np.abs(result[name] - want).max()) / scale)
    return worst


def verify(problem: Problem, x3_0: float, steps: Iterable[float], *,
           orderings: Iterable[str] = ORDERINGS, tolerance: float | None = None,
           trajectory_tolerance: float | None = None,
           cosim_options: Mapping[str, object] | None = None) -> tuple[float, list[Case]]:
    """(J_ref, cases): every ordering at every step against the reference.

    ``tolerance``, ``trajectory_tolerance`` None: the registry's ``verify.tolerance`` and
    ``verify.trajectory_tolerance``.
    """
    tolerance = get("verify.tolerance", tolerance)
    trajectory_tolerance = get("verify.trajectory_tolerance", trajectory_tolerance)
    ref = simulate(problem, x3_0, n_out=N_POINTS)
    interval = problem.horizon / (N_POINTS - 1)
    cases = []
    for step in steps:
        for ordering in orderings:
            started = time.perf_counter()
            try:
                res = cosimulate(problem, x3_0, step=step, ordering=ordering,
                                 output_interval=interval, **dict(cosim_options or {}))
            except InfeasibleError as exc:
                cases.append(Case(ordering, step, math.nan, math.nan, math.nan,
                                  time.perf_counter() - started, str(exc)))
                continue
            rel = (res.J - ref.J) / ref.J
            dev = _deviation(ref, res.result)
            why = []
            if not abs(rel) <= tolerance:
                why.append(f"J = {res.J:.6f} is {rel:+.2e} off the reference {ref.J:.6f} "
                           f"(tolerance {tolerance:g})")
            if not dev <= trajectory_tolerance:
                why.append(f"trajectory deviation {dev:.2e} > {trajectory_tolerance:g}")
            cases.append(Case(ordering, step, res.J, rel, dev,
                              time.perf_counter() - started, "; ".join(why)))
    return ref.J, cases


def format_table(J_ref: float, cases: list[Case]) -> str:
    """The Markdown table ``verify`` prints."""
    lines = [f"reference J = {J_ref:.6f} (scipy DOP853)", "",
             "| ordering | step [s] | J | rel. error | trajectory dev. | time [s] | result |",
             "|---|---:|---:|---:|---:|---:|---|"]
    for c in cases:
        result = "pass" if c.passed else f"FAIL: {c.failure}"
        lines.append(f"| {c.ordering} | {c.step:g} | {c.J:.6f} | {c.rel_J:+.2e} | "
                     f"{c.deviation:.2e} | {c.wall_time:.2f} | {result} |")
    return "\n".join(lines)


def junit_xml(J_ref: float, cases: list[Case]) -> str:
    """JUnit XML of the cases (one testcase each), for CI systems."""
    failures = sum(not c.passed for c in cases)
    suite = Element("testsuite", {"name": "vsa-embody verify", "tests": str(len(cases)),
                                  "failures": str(failures), "errors": "0",
                                  "time": f"{sum(c.wall_time for c in cases):.3f}"})
    props = SubElement(suite, "properties")
    SubElement(props, "property", {"name": "reference_J", "value": repr(J_ref)})
    for c in cases:
        tc = SubElement(suite, "testcase", {"classname": f"verify.{c.ordering}",
                                            "name": f"step {c.step:g}",
                                            "time": f"{c.wall_time:.3f}"})
        SubElement(tc, "system-out").text = (f"J = {c.J!r}, rel. error = {c.rel_J!r}, "
                                             f"trajectory deviation = {c.deviation!r}")
        if not c.passed:
            SubElement(tc, "failure", {"message": c.failure})
    indent(suite)
    return tostring(suite, encoding="unicode", xml_declaration=True) + "\n"
