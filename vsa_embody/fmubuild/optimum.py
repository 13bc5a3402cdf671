"""The paper's line-search optimum, which every FMU and SSP starts from by default.

The FMUs' DefaultExperiment and start values are the paper's case at its optimum, so that
running any of them unconfigured shows the case the README's numbers describe.  That
optimum is a computation, not a constant: the line search of Section 5
(:func:`vsa_embody.search.methods.linesearch`, the registry's ``eps1``, ``delta``,
``max_iter``) on the paper's Duffing case (:func:`paper_problem`) with the reference
engine (scipy, the registry's ``reference.rtol``/``reference.atol``).  Its result is
stored in ``vsa_embody/optimum.json`` (package data, read by
:func:`vsa_embody.defaults.fmu_equilibrium_start`, whence
:func:`vsa_embody.contract.fmu_starts`) together with everything it was computed from
(:func:`optimum_inputs`); :func:`stale` says when those changed, and
:func:`write_optimum` (run first by :func:`vsa_embody.fmubuild.generate.write_generated`,
so by ``vsa-embody build-fmus``) computes it again.  A test runs the line search again
(compiled engine) and finds the stored x3°.
"""

from __future__ import annotations

import json
from pathlib import Path

from .. import defaults as D
from ..model.problem import Motion, Problem
from ..settings import default

#: The engine the stored optimum is computed with (needs no build).
ENGINE = "reference"


def optimum_path() -> Path:
    """``vsa_embody/optimum.json``."""
    return D.OPTIMUM_FILE


def paper_problem() -> Problem:
    """The paper's Duffing case of Table 1 (variable stiffness, reported cost), from the
    registry's defaults."""
    return Problem(Motion.duffing())


def optimum_inputs() -> dict:
    """Everything the stored optimum is computed from: the problem's numbers, the line
    search's settings and the engine's tolerances (JSON-ready, compared as they are)."""
    p = paper_problem()
    return {"problem": {"coefficients": [float(c) for c in p.motion.coefficients],
                        "mass": p.mass, "x1_0": p.x1_0, "x2_0": p.x2_0,
                        "metric": [float(w) for w in p.metric], "horizon": p.horizon,
                        "weights": [float(w) for w in p.weights],
                        "stabilisation": p.stabilisation,
                        "fixed_stiffness": bool(p.fixed_stiffness),
                        # every field, so one added to Problem later makes the file stale
                        "definition": repr(p)},
            "method": "linesearch",
            "settings": {k: default(k) for k in ("eps1", "delta", "max_iter")},
            "engine": ENGINE,
            "tolerances": {k: default(f"{ENGINE}.{k}") for k in ("rtol", "atol")}}


def stored() -> dict:
    """The stored record ({} if the file is missing or unreadable)."""
    try:
        return json.loads(optimum_path().read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def stale() -> bool:
    """Whether the stored optimum is missing or was computed from other inputs."""
    record = stored()
    return record.get("inputs") != json.loads(json.dumps(optimum_inputs())) or \
        "x3_0" not in record


def compute() -> dict:
    """Run the line search; the record :func:`write_optimum` stores."""
    from ..search.methods import linesearch
    result = linesearch(paper_problem(), engine=ENGINE)
    if not result.success:
        raise RuntimeError(f"the paper's line search did not converge: {result.message}")
    return {"generated": "by `vsa-embody build-fmus` (vsa_embody.fmubuild.optimum): the "
                         "paper's line-search optimum; do not edit",
            "x3_0": result.x3_0, "x4_0": result.x4_0, "J": result.J,
            "evaluations": result.evaluations, "inputs": optimum_inputs()}


def write_optimum(force: bool = False) -> Path | None:
    """Compute and store the optimum if it is stale (always with ``force``); returns the
    file if it was written.  The contracts read in this process are dropped, so they are
    read again with the new start values."""
    if not (force or stale()):
        return None
    from ..atomic import write_text
    from ..contract import clear_contract_cache
    path = write_text(optimum_path(), json.dumps(compute(), indent=1) + "\n")
    clear_contract_cache()
    return path
