"""``vsa-embody design``: its flags and its runner: a design's description
(:mod:`vsa_embody.designs`) or, with ``--workflow``, :func:`.workflow.physical_workflow`."""

from __future__ import annotations

import argparse
import sys

from .. import settings as S
from ..errors import InfeasibleError
from .io import to_json
from .scenario import key_value


def create_command_parser(sub) -> None:
    p = sub.add_parser("design", help="a concrete actuator design: S, dS/dq, M~ and the W to use")
    p.add_argument("name", help="design name, e.g. antagonistic-quadratic, antagonistic-cubic")
    p.add_argument("--param", nargs="+", metavar="KEY=VALUE", type=key_value,
                   help="design parameters, e.g. motor_inertia=0.5 spring_constant=0.125")
    p.add_argument("--equilibrium", type=float, help="operating point r̄ [m]")
    p.add_argument("--stiffness", type=float, help="operating point k [N/m]")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    w = p.add_argument_group("workflow: W -> optimal embodiment -> physical plant FMU -> motor "
                             "work (paper's Duffing case)")
    w.add_argument("--workflow", action="store_true", help="run it")
    S.add_option(w, "horizon", with_default=True, help="T")
    S.add_option(w, "bandwidth", with_default=True, help="servo bandwidth")
    S.add_option(w, "damping", with_default=True, help="servo damping ratio")
    S.add_option(w, "step", with_default=True, help="communication step")
    S.add_option(w, "fmus", with_default=True, help="native (our C FMUs) or python (pythonfmu)")
    S.add_option(w, "models_dir", help="folder with native/ and python/ FMUs")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..designs import describe_design, format_design
    from ..designs.registry import check_finite_tree
    params = dict(args.param or [])
    if args.workflow:
        return _workflow(args, params)
    import numpy as np
    try:
        info = describe_design(args.name, equilibrium=args.equilibrium,
                               stiffness=args.stiffness, **params)
    except (np.linalg.LinAlgError, ArithmeticError) as exc:
        raise InfeasibleError(f"design {args.name!r} with {params or 'its defaults'} has no "
                              f"finite description: {exc}") from None
    check_finite_tree(info)
    print(to_json(info, indent=None) if args.json else format_design(info))
    return 0


def _workflow(args: argparse.Namespace, params: dict) -> int:
    from ..model.problem import Motion, Problem
    from .workflow import format_workflow_table, physical_workflow
    problem = Problem(Motion.duffing(), horizon=args.horizon)
    print(f"design {args.name}: W from the design, optimal x3° on the ideal model, then the "
          f"PhysicalActuator FMU for three cases ...", file=sys.stderr, flush=True)
    result = physical_workflow(args.name, params, problem, bandwidth=args.bandwidth,
                               damping=args.damping, fmus=args.fmus, step=args.step,
                               models_dir=args.models_dir)
    if args.json:
        print(to_json({"design": result.design.name, "parameters": result.design.parameters(),
                       "metric": list(result.metric), "rows": result.rows,
                       "bandwidth": result.bandwidth, "step": result.step,
                       "horizon": problem.horizon}, indent=None))
    else:
        print(format_workflow_table(result))
    return 0
