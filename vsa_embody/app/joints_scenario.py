"""n-joint scenario files (``joints = n``): their keys, checks, and the commands' runners.

An n-joint scenario is flat TOML like a one-joint one, with per-joint lists and matrices::

    joints = 2
    mass_matrix = [[1.2, 0.3], [0.3, 0.8]]
    motion = "coupled-duffing"
    alpha = [1.0, 0.8]
    beta = [-2.0, -1.5]
    gamma = [3.0, 2.0]
    coupling = 0.5
    x1_0 = [-2.0, -1.8]
    x2_0 = [0.0, 0.0]
    metric = [[1, 0.2, 0, 0], [0.2, 4, 0, 0], [0, 0, 1.5, 0], [0, 0, 0, 3]]
    horizon = 30.0
    cost = "reported"

Each entry of a per-joint list is checked as the registry's scalar setting of that name
(:mod:`vsa_embody.settings`); matrices are checked by :class:`JointsProblem`.  The problem
lives in the file: ``optimize``, ``simulate`` and ``sweep`` take it from ``--scenario`` (or a
sweep spec's ``scenario``) and refuse one-joint problem flags beside it.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from .. import settings as S
from ..errors import ProblemError
from .scenario import read_toml

#: The motions of n-joint scenarios.
JOINT_MOTIONS = ("coupled-duffing",)
#: Keys given one value per joint, and their defaults (the registry's scalar default for each).
PER_JOINT = ("alpha", "beta", "gamma", "x1_0", "x2_0", "x3_0")
#: Scalar keys an n-joint scenario may set (checked as the registry's settings).
SCALARS = ("joints", "coupling", "horizon", "cost", "stabilisation", "engine", "grid_points",
           "n_out", "xatol")
#: Every key of an n-joint scenario.
KEYS = ("motion", "mass_matrix", "metric", "weights", *PER_JOINT, *SCALARS)


def is_joints_scenario(path: str | None) -> bool:
    """Whether ``path`` (a scenario file, or None) sets ``joints``."""
    return bool(path) and "joints" in read_toml(path)


def _matrix(data: dict, key: str, n: int, where: str) -> list:
    value = data.get(key)
    if value is None:
        raise ProblemError(f"{key} is missing in {where}: an n-joint scenario needs the "
                           f"{n} x {n} matrix" if key == "mass_matrix" else
                           f"{key} is missing in {where}")
    if (not isinstance(value, list) or not all(isinstance(r, list) for r in value)
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                       for r in value for v in r)):
        raise ProblemError(f"{key} in {where} must be a list of rows of numbers, got {value!r}")
    return [[float(v) for v in r] for r in value]


def load_joints_scenario(path: str) -> dict:
    """The checked settings of an n-joint scenario file (per-joint values as lists)."""
    return joints_settings(read_toml(path), f"scenario {Path(path).name}")


def joints_settings(data: dict, where: str) -> dict:
    """The checked settings of an n-joint scenario given as a table (a file's, or a sweep
    spec's [base]); errors name ``where``."""
    unknown = sorted(set(data) - set(KEYS))
    if unknown:
        raise ProblemError(f"unknown key {unknown[0]!r} in n-joint {where}; known keys: "
                           f"{', '.join(sorted(KEYS))}")
    s: dict = {k: S.check_value(k, data[k], where) for k in SCALARS if k in data}
    n = s["joints"]
    s["motion"] = data.get("motion", "coupled-duffing")
    if s["motion"] not in JOINT_MOTIONS:
        raise ProblemError(f"motion {s['motion']!r} in {where} is not an n-joint motion; "
                           f"choose one of {', '.join(JOINT_MOTIONS)}")
    for key in PER_JOINT:
        value = data.get(key)
        if value is None:
            default = S.default(key)
            s[key] = None if default is None else [default] * n
            continue
        if not isinstance(value, list) or len(value) != n:
            raise ProblemError(f"{key} in {where} needs a list of {n} values (one per joint), "
                               f"got {value!r}")
        s[key] = [S.check_value(key, v, f"{where} ({key}[{i}])") for i, v in enumerate(value)]
    s["mass_matrix"] = _matrix(data, "mass_matrix", n, where)
    s["metric"] = _matrix(data, "metric", 2 * n, where)
    if "weights" in data:
        s["weights"] = S.check_value("weights", data["weights"], where)
    for key in ("horizon", "cost", "stabilisation", "coupling"):
        s.setdefault(key, S.default(key))
    return s


def joints_problem(s: dict):
    """The :class:`JointsProblem` of checked n-joint settings."""
    from ..model.joints import JointsMotion, JointsProblem
    motion = JointsMotion.coupled_duffing(s["alpha"], s["beta"], s["gamma"], s["coupling"])
    return JointsProblem(motion, s["mass_matrix"], s["x1_0"], s["x2_0"], s["metric"],
                         horizon=s["horizon"], cost=s.get("weights") or s["cost"],
                         stabilisation=s["stabilisation"])


def refuse_flags(args: argparse.Namespace, keys) -> None:
    """A problem flag beside an n-joint scenario is an error (the file holds the problem)."""
    given = sorted(k for k in keys if getattr(args, k, None) is not None)
    if given:
        raise ProblemError(f"--{given[0].replace('_', '-')} is not taken with an n-joint "
                           f"scenario ({args.scenario}); set it in the file")


def joints_engine(s: dict) -> str | None:
    """The settings' engine, refused unless it runs n joints (compiled, reference)."""
    engine = s.get("engine")
    if engine not in (None, "compiled", "reference"):
        raise ProblemError(f"engine {engine!r} does not run n joints; choose compiled or "
                           f"reference")
    return engine


def optimize_result(s: dict) -> dict:
    """The joint optimum of an n-joint scenario as a JSON-ready dictionary."""
    from ..search.joints import optimize_joints
    problem = joints_problem(s)
    t0 = time.perf_counter()
    opt = optimize_joints(problem, grid_points=s.get("grid_points"),
                          xatol=s.get("xatol", 1e-6), engine=joints_engine(s))
    return {"joints": problem.n, "x3_0": opt.x3_0, "x4_0": opt.x4_0, "J": opt.J,
            "method": "scan+nelder-mead", "engine": opt.engine, "cost": problem.cost_label,
            "weights": list(problem.weights), "box": opt.box, "grid_points": opt.grid_points,
            "starts": opt.starts, "agree": opt.agree, "spread": opt.spread,
            "evaluations": opt.evaluations, "seconds": time.perf_counter() - t0}


def run_optimize(args: argparse.Namespace, keys) -> int:
    """``optimize --scenario FILE`` with an n-joint FILE."""
    from .io import to_json, write_json
    refuse_flags(args, keys)
    d = optimize_result(load_joints_scenario(args.scenario))
    if args.out:
        write_json(args.out, d)
    if args.json:
        print(to_json(d, indent=None))
    else:
        print(f"joints      {d['joints']}\nmethod      {d['method']} (engine {d['engine']})\n"
              f"cost        {d['cost']} weights {d['weights']}\n"
              f"x3_0        {d['x3_0']}\nx4_0        {d['x4_0']}\nJ           {d['J']:.9g}\n"
              f"simulations {d['evaluations']}\n"
              f"starts      {d['agree']} of {len(d['starts'])} agree within "
              f"{d['spread']:.2g}")
    return 0


def run_simulate(args: argparse.Namespace, keys) -> int:
    """``simulate --scenario FILE --csv OUT`` with an n-joint FILE: the reference run from
    the file's x3_0 (else the joint optimum)."""
    from ..simulate.joints import simulate_joints
    from .io import write_csv
    refuse_flags(args, keys)   # keys leaves out n_out, which the run takes
    s = load_joints_scenario(args.scenario)
    problem = joints_problem(s)
    x3_0 = s["x3_0"] if s.get("x3_0") is not None else optimize_result(s)["x3_0"]
    n_out = args.n_out if getattr(args, "n_out", None) is not None else s.get("n_out")
    res = simulate_joints(problem, x3_0, n_out=n_out)
    write_csv(args.csv, res.columns())
    print(f"x3_0 = {list(res.x3_0)}, x4_0 = {[float(f'{v:.9g}') for v in res.x4_0]}, "
          f"J ({problem.cost_label}) = {res.J:.9g}; wrote {args.csv}")
    return 0
