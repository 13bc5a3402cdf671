"""Golden results: ``fmu_src/golden/<Model>_ref.csv``, each FMU's DefaultExperiment.

As the Modelica Reference-FMUs do, every model ships the result of its DefaultExperiment
(start values, inputs held at their starts, the experiment's step), computed without any
FMU: by the sampled scheme the FMUs implement, in Python (:mod:`vsa_embody.model.equations`,
:mod:`vsa_embody.designs.plant_equations`), for the three co-simulation blocks; by the
scipy reference (:func:`vsa_embody.simulate.reference.simulate`) for EmbodiedActuator,
whose law lives inside its integrator.  Rows every :data:`OUTPUT_INTERVAL` seconds, every
output of the contract.  Which scheme makes a model's file, and from which Python sources,
is its contract's ``[build] golden`` (a key of :data:`MAKERS`) and ``golden_sources``.

``fmu_src/golden/digests.json`` records what each file was made from (the contract's
experiment, names and starts, and the Python sources of its equations); :func:`stale_golden`
lists the files whose inputs changed and ``vsa-embody build-fmus`` rewrites them
(:func:`write_golden`).
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from .. import defaults as D
from .._paths import source_root
from ..contract import ModelContract, build_fault, contract, model_names
from ..errors import ProblemError

#: Time between two rows of a golden file [s].
OUTPUT_INTERVAL = 0.1
#: Relative agreement |a - b| / (1 + |b|) of an FMU's run of its DefaultExperiment with its
#: golden file, by the contract's ``[build] golden`` scheme: the sampled schemes repeat the
#: FMU's own arithmetic; the one-block loop is checked against scipy.
TOLERANCES = {"embodied": 1e-8, "joints": 1e-8}
SAMPLED_TOLERANCE = 1e-9
#: Schemes whose golden run leaves the inputs unset: the controller alone advances its own
#: prediction of the plant from its start state, which no input file can stand for (an
#: input set at every step, even to its start value, replaces that prediction).  The other
#: schemes hold the inputs at their start values, as an input file of them does.
INPUTS_UNSET = {"controller"}
#: Version of the generator; bump it when the way a file is computed changes.
GENERATOR_VERSION = 2


def tolerance(model: str) -> float:
    """The agreement an FMU of ``model`` reaches with its golden file (:data:`TOLERANCES`)."""
    return TOLERANCES.get(contract(model).build.golden, SAMPLED_TOLERANCE)


def golden_dir(root: str | Path | None = None) -> Path:
    """``fmu_src/golden`` of the source checkout."""
    return Path(root or source_root()) / "fmu_src" / "golden"


def _grid(c: ModelContract, until: float | None) -> tuple[float, int, int]:
    """(step, number of steps, steps per row) of the DefaultExperiment up to ``until``."""
    stop = c.stop_time if until is None else min(until, c.stop_time)
    n = int(round((stop - c.start_time) / c.step_size))
    every = max(1, int(round(OUTPUT_INTERVAL / c.step_size)))
    return c.step_size, n, every


def _actuator(c: ModelContract, until: float | None) -> np.ndarray:
    from ..model import equations as eq
    s = c.starts()
    h, n, every = _grid(c, until)
    x = [s["position_start"], s["velocity_start"], s["equilibrium_start"], s["stiffness_start"]]
    u1, u2 = s["equilibrium_rate"], s["stiffness_rate"]
    rows = []
    for i in range(n + 1):
        if i % every == 0:
            rows.append([c.start_time + i * h, *x, eq.spring_force(x[0], x[2], x[3])])
        if i < n:
            x = list(eq.actuator_step(s["mass"], *x, u1, u2, h, s["max_step"])[:4])
    return np.array(rows)


def _controller(c: ModelContract, until: float | None) -> np.ndarray:
    from ..model import equations as eq
    s = c.starts()
    h, n, every = _grid(c, until)
    coeffs = [s[f"c{i}"] for i in range(D.N_COEFFICIENTS)]
    w = (s["W11"], s["W12"], s["W22"])
    weights = (s["weight_equilibrium"], s["weight_stiffness"], s["weight_control"])
    x = (s["position"], s["velocity"], s["equilibrium"], s["stiffness"])
    integrals, last = [0.0, 0.0, 0.0], 0.0
    rows = []
    for i in range(n + 1):
        hold = last if s["hold_compensation"] else 0.0
        u = eq.held_control(s["mass"], coeffs, *w, s["lambda"], bool(s["fixed_stiffness"]),
                            hold, *x)
        if i % every == 0:
            rows.append([c.start_time + i * h, *u,
                         eq.manifold_residual(s["mass"], coeffs, x[0], x[1], x[2], x[3]),
                         sum(a * b for a, b in zip(weights, integrals, strict=True)),
                         *integrals])
        if i < n:
            step_cost = eq.held_cost_integrals(*w, s["equilibrium_start"],
                                               s["stiffness_start"], x[2], x[3], *u, h)
            integrals = [a + b for a, b in zip(integrals, step_cost, strict=True)]
            last = h
            # run alone, nobody sets its inputs: the controller advances its own estimate
            # of the plant by one RK4 step of eq. 10 with u held (its Jacobi prediction)
            x = tuple(eq.actuator_step(s["mass"], *x, *u, h, h)[:4])
    return np.array(rows)


def physical_start(c: ModelContract) -> tuple[tuple, float, float, list[float]]:
    """(plant parameters, u1, u2, initial plant state) of the PhysicalActuator contract's
    start values: what its golden run and its Model Exchange reference start from."""
    from ..designs import plant_equations as pe
    s = c.starts()
    params = pe.power_law_parameters(s["mass"], s["spring_constant"], s["spring_exponent"],
                                     (s["motor1_inertia"], s["motor2_inertia"]),
                                     s["bandwidth"], s["damping"],
                                     bool(s["spring_feedforward"]))
    u1, u2 = s["equilibrium_rate"], s["stiffness_rate"]
    y0 = pe.power_law_initial_state(params, s["position_start"], s["velocity_start"],
                                    s["equilibrium_start"], s["stiffness_start"], u1, u2)
    return params, u1, u2, list(y0)


def physical_row(params, t: float, y, work, u1: float, u2: float) -> list[float]:
    """PhysicalActuator's golden row at time t: the plant state y (8 values), its motor
    work and the outputs they give, in the order of the golden file's columns."""
    from ..designs import plant_equations as pe
    rb, k, force, tau1, tau2, power = pe.power_law_outputs(params, y, u1, u2)
    return [t, y[0], y[1], rb, k, force, y[2], y[3], y[4], y[5], tau1, tau2, power, work[0],
            work[1], y[6], y[7]]


def held_inputs(c: ModelContract) -> tuple[list[str], np.ndarray] | None:
    """(names, rows) of the model's inputs held at their starts (rows at the start and the
    stop time); None for a model without inputs."""
    inputs = [v for v in c.variables if v.causality == "input"]
    if not inputs:
        return None
    values = [float(v.start) for v in inputs]
    return (["time", *(v.name for v in inputs)],
            np.array([[c.start_time, *values], [c.stop_time, *values]]))


def _physical(c: ModelContract, until: float | None) -> np.ndarray:
    from ..designs import plant_equations as pe
    s = c.starts()
    h, n, every = _grid(c, until)
    params, u1, u2, y = physical_start(c)
    work = (0.0, 0.0)
    rows = []
    for i in range(n + 1):
        if i % every == 0:
            rows.append(physical_row(params, c.start_time + i * h, y, work, u1, u2))
        if i < n:
            y, work, _, status = pe.power_law_step(params, y, work, u1, u2, h, s["max_step"])
            if status != pe.OK:
                raise RuntimeError(f"PhysicalActuator golden run left the domain at step {i}")
    return np.array(rows)


def _embodied(c: ModelContract, until: float | None) -> np.ndarray:
    from ..model import equations as eq
    from ..model.problem import Motion, Problem
    from ..simulate.reference import simulate
    s = c.starts()
    coeffs = [s[f"c{i}"] for i in range(D.N_COEFFICIENTS)]
    stop = c.stop_time if until is None else min(until, c.stop_time)
    w = (s["W11"], s["W12"], s["W22"])
    problem = Problem(Motion.polynomial(coeffs), mass=s["mass"], x1_0=s["position_start"],
                      x2_0=s["velocity_start"], metric=w, horizon=stop,
                      cost=(s["weight_equilibrium"], s["weight_stiffness"],
                            s["weight_control"]),
                      stabilisation=s["stabilisation"])
    rows_n = int(round(stop / OUTPUT_INTERVAL)) + 1
    r = simulate(problem, s["equilibrium_start"], s["stiffness_start"] or None,
                 n_out=rows_n, rtol=1e-12, atol=1e-14)
    x, u, terms = r.x, r.u, r.cost_terms
    return np.column_stack([r.t, *x, eq.spring_force(x[0], x[2], x[3]), *u,
                            eq.control_norm2(*w, u[0], u[1]), r.h,
                            terms.T @ np.asarray(problem.weights), *terms])


def _joints(c: ModelContract, until: float | None) -> np.ndarray:
    """EmbodiedJoints at its structural parameters' starts, by the n-joint scipy reference
    (:func:`vsa_embody.simulate.joints.simulate_joints`); columns as its FMI 2 scalars."""
    from ..model import joint_equations as jeq
    from ..model.joints import JointsMotion, JointsProblem
    from ..simulate.joints import simulate_joints
    s = c.starts()
    n = len(s["alpha"])
    M = np.reshape(s["mass_matrix"], (n, n)).tolist()
    W = np.reshape(s["metric"], (2 * n, 2 * n)).tolist()
    stop = c.stop_time if until is None else min(until, c.stop_time)
    problem = JointsProblem(JointsMotion.coupled_duffing(s["alpha"], s["beta"], s["gamma"],
                                                         s["coupling"]),
                            M, s["position_start"], s["velocity_start"], W, horizon=stop,
                            cost=(s["weight_equilibrium"], s["weight_stiffness"],
                                  s["weight_control"]),
                            stabilisation=s["stabilisation"])
    rows_n = int(round(stop / OUTPUT_INTERVAL)) + 1
    r = simulate_joints(problem, s["equilibrium_start"], n_out=rows_n, rtol=1e-12,
                        atol=1e-14)
    power = jeq.control_norm2(W, list(r.u))
    return np.column_stack([r.t, *r.x1, *r.x2, *r.x3, *r.x4, *r.u[0::2], *r.u[1::2], power,
                            *r.h, r.cost_terms.T @ np.asarray(problem.weights),
                            *r.cost_terms])


#: The schemes a contract's ``[build] golden`` names: the actuator of eq. 10 and the
#: controller alone (sampled, as the FMUs step), the physical plant, the one-block loop
#: (by the scipy reference) and the n-joint one (by the n-joint reference).
MAKERS = {"actuator": _actuator, "controller": _controller, "physical": _physical,
          "embodied": _embodied, "joints": _joints}


def golden_result(model: str, until: float | None = None) -> tuple[list[str], np.ndarray]:
    """(column names, rows) of ``model``'s DefaultExperiment (up to ``until`` seconds)."""
    c = contract(model)
    maker = MAKERS.get(c.build.golden)
    if maker is None:
        raise ProblemError(build_fault(c, "golden", f"{c.build.golden!r} is none of "
                                       f"{', '.join(MAKERS)}"))
    if any(v.dimensions for v in c.variables):  # arrays: their FMI 2 scalars' names
        from .generate import scalar_variables
        return (["time", *(v.name for v in scalar_variables(c)[0] if v.causality == "output")],
                maker(c, until))
    return ["time", *c.names("output")], maker(c, until)


def _numeric_contract(c: ModelContract) -> str:
    """The parts of a contract a golden result depends on: the experiment, and each
    variable's name, causality, variability, type and start.  Descriptions and units
    change no number, so editing them does not make the golden files stale."""
    return json.dumps([c.start_time, c.stop_time, c.step_size,
                       [[v.name, v.causality, v.variability, v.type, v.start]
                        for v in c.variables]])


def golden_digest(model: str) -> str:
    """What a golden file is made from: generator version, the contract's numbers and
    names (:func:`_numeric_contract`), equation sources."""
    c = contract(model)
    h = hashlib.sha256(f"{GENERATOR_VERSION}/{_numeric_contract(c)}".encode())
    package = Path(__file__).resolve().parents[1]
    for rel in c.build.golden_sources:
        if not (package / rel).is_file():
            raise ProblemError(build_fault(c, "golden_sources", f"{package / rel} does not "
                                           "exist"))
        h.update((package / rel).read_bytes())
    return h.hexdigest()


def to_csv(names: list[str], rows: np.ndarray) -> str:
    """The Reference-FMUs' layout: quoted header, then one row per line, full precision."""
    lines = [",".join(f'"{n}"' for n in names)]
    lines += [",".join(repr(float(v)) if math.isfinite(v) else "nan" for v in row)
              for row in rows]
    return "\n".join(lines) + "\n"


def parse_csv(text: str) -> tuple[list[str], np.ndarray]:
    """(names, rows) of a CSV in the layout of :func:`to_csv`."""
    lines = text.splitlines()
    names = [n.strip('"') for n in lines[0].split(",")]
    return names, np.array([[float(v) for v in line.split(",")] for line in lines[1:]])


def read_golden(model: str, root: str | Path | None = None) -> tuple[list[str], np.ndarray]:
    """(column names, rows) of the stored ``<Model>_ref.csv``."""
    return parse_csv((golden_dir(root) / f"{model}_ref.csv").read_text(encoding="utf-8"))


def _digests(root: str | Path | None) -> dict[str, str]:
    path = golden_dir(root) / "digests.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def stale_golden(root: str | Path | None = None) -> list[str]:
    """Models whose golden file is missing or was made from other inputs."""
    known = _digests(root)
    return [m for m in model_names(arrays=True)
            if not (golden_dir(root) / f"{m}_ref.csv").is_file()
            or known.get(m) != golden_digest(m)]


def golden_text(model: str, root: str | Path | None = None) -> str:
    """The text of ``model``'s golden file: the stored one if it is current, else computed
    now (a build from a tree whose golden files were not rewritten packs the right one)."""
    path = golden_dir(root) / f"{model}_ref.csv"
    if path.is_file() and _digests(root).get(model) == golden_digest(model):
        return path.read_text(encoding="utf-8")
    return to_csv(*golden_result(model))


def write_golden(root: str | Path | None = None, force: bool = False) -> list[Path]:
    """Regenerate the stale golden files (all with ``force``), atomically; return them."""
    from ..atomic import write_text
    root = Path(root or source_root())
    if not (root / "fmu_src" / "contract").is_dir():
        return []
    digests = _digests(root)
    written = []
    for model in (model_names(arrays=True) if force else stale_golden(root)):
        names, rows = golden_result(model)
        written.append(write_text(golden_dir(root) / f"{model}_ref.csv", to_csv(names, rows)))
        digests[model] = golden_digest(model)
    if written:
        write_text(golden_dir(root) / "digests.json",
                   json.dumps(dict(sorted(digests.items())), indent=1) + "\n")
    return written
