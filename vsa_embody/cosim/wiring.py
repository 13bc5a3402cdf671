"""How the master connects the plant and the controller: names, the plant map, start values.

Every name list comes from the contract (``fmu_src/contract/*.toml``, read by
:func:`vsa_embody.contract.contract`): the plant's parameters, inputs and outputs, the
controller's outputs, which of them are the controls u the plant takes and which are the
reports (cost and its terms) the master reads.  A plant named differently is connected by a
map ``{plant variable: our name}`` (:func:`parse_variable_map`, :func:`resolve_plant_map`).
A :class:`~vsa_embody.model.problem.Problem` and an initial state become the start values
of both FMUs (:func:`plant_start_values`, :func:`controller_start_values`).
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable, Mapping

from ..contract import contract
from ..errors import ProblemError
from ..fmus import CONTROLLER, PLANT
from ..model.problem import Motion, Problem
from .instance import variable_listing

_PLANT_CONTRACT = contract(PLANT)
_CONTROLLER_CONTRACT = contract(CONTROLLER)
#: Plant variables used when present: the RK4 sub-step and the spring force.
PLANT_OPTIONAL = ("max_step", "force")
#: Our names of the plant's variables (VsaActuator), required ones in value-reference order.
PLANT_PARAMETERS = tuple(n for n in _PLANT_CONTRACT.names("parameter")
                         if n not in PLANT_OPTIONAL)
PLANT_INPUTS = _PLANT_CONTRACT.names("input")
PLANT_OUTPUTS = tuple(n for n in _PLANT_CONTRACT.names("output") if n not in PLANT_OPTIONAL)
PLANT_VARIABLES = PLANT_PARAMETERS + PLANT_INPUTS + PLANT_OUTPUTS + PLANT_OPTIONAL
_PLANT_CAUSALITY = {n: _PLANT_CONTRACT.variable(n).causality for n in PLANT_VARIABLES}

#: The controller's outputs (EmbodimentController).
CONTROLLER_OUTPUTS = _CONTROLLER_CONTRACT.names("output")
#: The controller's outputs the plant takes as its inputs: the controls u, in the plant's order.
CONTROLS = tuple(n for n in PLANT_INPUTS if n in CONTROLLER_OUTPUTS)
#: The controller's other outputs, which the master reads and records (the cost among them).
REPORTS = tuple(n for n in CONTROLLER_OUTPUTS if n not in CONTROLS)
#: The report that is J, and the reports that are its unweighted terms (I_eq, I_k, I_u).
COST = "cost"
COST_TERMS = ("cost_equilibrium", "cost_stiffness", "cost_control")
if CONTROLS != PLANT_INPUTS or not {COST, *COST_TERMS} <= set(REPORTS):
    raise ProblemError(f"the {CONTROLLER} contract must output the {PLANT} inputs "
                       f"({', '.join(PLANT_INPUTS)}) and {COST}, {', '.join(COST_TERMS)}; "
                       f"it outputs {', '.join(CONTROLLER_OUTPUTS)}")
#: Number of polynomial coefficients c0, c1, ... the controller takes.
N_COEFFICIENTS = sum(1 for n in _CONTROLLER_CONTRACT.names("parameter")
                     if n[0] == "c" and n[1:].isdigit())
#: The controller's velocity terms of phi: (name, i, j) of c<i>_<j>, the coefficient of
#: x1^i x2^j (j >= 1; c<i> is the coefficient of x1^i alone).
VELOCITY_TERMS = tuple((n, int(m.group(1)), int(m.group(2)))
                       for n in _CONTROLLER_CONTRACT.names("parameter")
                       if (m := re.fullmatch(r"c(\d+)_(\d+)", n)))
#: Controller parameters the master leaves at their start (not part of a Problem).
CONTROLLER_OWN = ("hold_compensation",)
#: The controller's parameters the master sets from a problem.
CONTROLLER_PARAMETERS = tuple(n for n in _CONTROLLER_CONTRACT.names("parameter")
                              if n not in CONTROLLER_OWN)
#: Columns of a recorded co-simulation, time first.
COLUMNS = ("time",) + PLANT_OUTPUTS + ("force",) + CONTROLS + REPORTS


# --- variable maps -------------------------------------------------------------------------

def parse_variable_map(items: Iterable[str]) -> dict[str, str]:
    """``["plant_var=our_name", ...]`` (the CLI's ``--map``) to ``{plant_var: our_name}``."""
    result: dict[str, str] = {}
    for item in items:
        plant_var, sep, ours = str(item).partition("=")
        plant_var, ours = plant_var.strip(), ours.strip()
        if not sep or not plant_var or not ours:
            raise ProblemError(f"variable map entry {item!r} must read plant_variable=our_name")
        if plant_var in result:
            raise ProblemError(f"variable map names plant variable {plant_var!r} twice")
        result[plant_var] = ours
    return result


def resolve_plant_map(variables: Mapping[str, object], variable_map: Mapping[str, str] | None,
                      fmu: str | os.PathLike = "plant") -> dict[str, str]:
    """``{our name: plant variable}`` for a plant with ``variables`` (name -> fmpy variable).

    Entries of ``variable_map`` ({plant variable: our name}) come first; every other of our
    names that the plant has under the same name maps to itself.  Raises ProblemError
    naming the variable and listing the plant's variables when a mapped plant variable does
    not exist, an our-name is unknown or used twice, a required variable is missing, or a
    variable has the wrong type or causality.
    """
    ours: dict[str, str] = {}
    for plant_var, our in dict(variable_map or {}).items():
        if our not in PLANT_VARIABLES:
            raise ProblemError(f"variable map {plant_var}={our}: {our!r} is not one of our "
                               f"plant variables ({', '.join(PLANT_VARIABLES)})")
        if plant_var not in variables:
            raise ProblemError(f"variable map {plant_var}={our}: the plant FMU {fmu} has no "
                               f"variable {plant_var!r}; its variables are: "
                               f"{variable_listing(variables)}")
        if our in ours:
            raise ProblemError(f"variable map gives {our!r} twice ({ours[our]!r} and "
                               f"{plant_var!r})")
        ours[our] = plant_var
    taken = set(ours.values())
    for our in PLANT_VARIABLES:
        if our not in ours and our in variables and our not in taken:
            ours[our] = our
    for our in PLANT_VARIABLES:
        if our not in ours:
            if our in PLANT_OPTIONAL:
                continue
            raise ProblemError(f"the plant FMU {fmu} has no variable for {our!r}: map one "
                               f"with {{'<plant variable>': '{our}'}} (CLI: --map "
                               f"<plant variable>={our}); its variables are: "
                               f"{variable_listing(variables)}")
        v = variables[ours[our]]
        if v.type != "Real":
            raise ProblemError(f"plant variable {ours[our]!r} (for {our!r}) is {v.type}, "
                               f"expected Real")
        if v.causality != _PLANT_CAUSALITY[our]:
            raise ProblemError(f"plant variable {ours[our]!r} (for {our!r}) has causality "
                               f"{v.causality}, expected {_PLANT_CAUSALITY[our]}")
    return ours


# --- start values from a problem -----------------------------------------------------------

def plant_start_values(problem: Problem, x0: tuple[float, ...]) -> dict[str, float]:
    """Our plant parameters for a problem and initial state x0 = (x1°, x2°, x3°, x4°)."""
    return dict(zip(PLANT_PARAMETERS, (problem.mass, *x0), strict=True))


def phi_parameters(motion: Motion) -> dict[str, float]:
    """The controller's parameters c<i> and c<i>_<j> of a desired motion's phi; a ProblemError
    names a nonzero coefficient the FMUs have no parameter for."""
    table = motion.table
    names = {(i, 0): f"c{i}" for i in range(N_COEFFICIENTS)}
    names.update({(i, j): n for n, i, j in VELOCITY_TERMS})
    values = dict.fromkeys(names.values(), 0.0)
    for i, row in enumerate(table):
        for j, cij in enumerate(row):
            if cij == 0.0:
                continue
            if (i, j) not in names:
                raise ProblemError(
                    f"the controller FMU has no parameter for the coefficient {cij:g} of "
                    f"x1^{i} x2^{j} in phi: it takes c0..c{N_COEFFICIENTS - 1} and the "
                    f"velocity terms {', '.join(n for n, _, _ in VELOCITY_TERMS)}")
            values[names[i, j]] = cij
    return values


def motion_from_parameters(value: Callable[[str], float]) -> Motion:
    """The polynomial motion of the controller's parameters c<i>, c<i>_<j>, each read by
    ``value(name)`` (flat when every velocity term is 0)."""
    c = [value(f"c{i}") for i in range(N_COEFFICIENTS)]
    velocity = {(i, j): value(n) for n, i, j in VELOCITY_TERMS}
    if not any(velocity.values()):
        return Motion.polynomial(c)
    width = 1 + max(j for _, j in velocity)
    return Motion.polynomial([[ci] + [velocity.get((i, j), 0.0) for j in range(1, width)]
                              for i, ci in enumerate(c)])


def controller_start_values(problem: Problem, x0: tuple[float, ...], step: float = 0.0,
                            restore: tuple[float, float] = (0.0, 0.0)) -> dict[str, float]:
    """The controller's parameters and inputs for a problem and initial state x0, in the
    contract's order; the periodic null-space input is off (``v_period`` and its
    coefficients 0: the paper's law; ``v_motion_phase`` at its default, true),
    ``hold_start`` is the master's communication ``step`` (0: none announced), so that the
    first step's hold is compensated as the later ones are, and ``restore`` = (``restore_gain``
    κ, ``restore_energy`` E_d) of the restore strategy (κ = 0: the law of phi itself;
    ``strategies.fmu_law``)."""
    w = problem.weights
    values: dict[str, float] = {"mass": problem.mass}
    values.update(phi_parameters(problem.motion))
    values.update(W11=problem.metric[0], W12=problem.metric[1], W22=problem.metric[2])
    values["lambda"] = problem.stabilisation
    values["fixed_stiffness"] = problem.fixed_stiffness
    values.update(weight_equilibrium=w[0], weight_stiffness=w[1], weight_control=w[2],
                  equilibrium_start=x0[2], stiffness_start=x0[3], position_start=x0[0],
                  velocity_start=x0[1], hold_start=float(step),
                  restore_gain=float(restore[0]), restore_energy=float(restore[1]))
    values.update(zip(PLANT_OUTPUTS, x0, strict=True))
    values.update((n, 0.0) for n in CONTROLLER_PARAMETERS if n.startswith("v_"))
    values["v_motion_phase"] = True  # v, when given, at the motion's phase (the default)
    return {name: values[name] for name in (*CONTROLLER_PARAMETERS, *PLANT_OUTPUTS)}
