"""Scenarios: the settings of a run from defaults, a TOML file and flags.

A scenario file is flat TOML whose keys are the long CLI flags with ``_`` for
``-``, e.g.::

    motion = "duffing"
    alpha = 1.0
    beta = -2.0
    gamma = 3.0
    x1_0 = -2.0
    metric = [1.0, 0.0, 4.0]
    cost = "reported"
    method = "linesearch"

Precedence: built-in defaults < scenario file < command-line flags.  The keys, their
defaults and their checks come from the settings registry (:mod:`vsa_embody.settings`,
listed in docs/options.md); so do the problem and engine flags this module adds to a
command (:func:`add_problem_options`) and layers (:func:`settings_from_args`).
"""

from __future__ import annotations

import math
import os
import stat
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from .. import defaults as D
from .. import settings as S
from ..errors import ProblemError

if TYPE_CHECKING:  # imported where used: the CLI starts without numpy (SIGINT, speed)
    from ..model.problem import Motion, Problem

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

#: Every scenario key with its default (None: not set, the library default applies), from
#: the registry (:mod:`vsa_embody.settings`).
DEFAULTS: dict[str, object] = {s.name: (S.default(s.name) if s.layered else None)
                               for s in S.scenario_settings()}


def read_bounded(path: str | Path, what: str = "scenario file",
                 limit: int = D.MAX_SCENARIO_BYTES) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes.

    Devices, FIFOs and folders are refused and the read is capped, so input that
    never ends (``/dev/zero``, a stalled pipe) cannot hang the run.
    """
    p = Path(path)
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK)
    except FileNotFoundError:
        raise ProblemError(f"{what} {str(p)!r} not found") from None
    except OSError as exc:
        raise ProblemError(f"cannot read {what} {str(p)!r}: {exc.strerror}") from None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            raise ProblemError(f"{what} {str(p)!r} is not a regular file")
        with os.fdopen(fd, "rb", closefd=False) as fh:
            data = fh.read(limit + 1)
    except OSError as exc:
        raise ProblemError(f"cannot read {what} {str(p)!r}: {exc.strerror}") from None
    finally:
        os.close(fd)
    if len(data) > limit:
        raise ProblemError(f"{what} {str(p)!r} is larger than {limit} bytes")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ProblemError(f"{what} {str(p)!r} is not UTF-8 text ({exc.reason} at byte "
                           f"{exc.start})") from None


def read_toml(path: str | Path, what: str = "scenario file") -> dict:
    """The table of a TOML file read by :func:`read_bounded`; malformed or too deeply
    nested TOML is a one-line ProblemError naming the file."""
    text = read_bounded(path, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError(f"malformed TOML in {str(path)!r}: {exc}") from None
    except RecursionError:
        raise ProblemError(f"TOML in {str(path)!r} is nested too deeply") from None


def load_scenario(path: str | Path) -> dict[str, object]:
    """Read a TOML scenario file, checking every key and type."""
    return check_settings(read_toml(path), where=f"scenario {Path(path).name}")


def check_settings(data: dict, where: str = "settings") -> dict[str, object]:
    """Validate the types of a dictionary of settings (unknown keys are errors)."""
    out: dict[str, object] = {}
    for key, value in data.items():
        if key not in DEFAULTS:
            raise ProblemError(f"unknown key {key!r} in {where}; known keys: "
                               f"{', '.join(sorted(DEFAULTS))}")
        out[key] = S.check_value(key, value, where)
    return out


#: Motion parameters and the motions that use each.
_MOTION_PARAMETERS = {"omega": ("harmonic", "vanderpol", "rayleigh"),
                      "mu": ("vanderpol", "rayleigh"), "alpha": ("duffing",),
                      "beta": ("duffing",), "gamma": ("duffing",)}


def check_consistent(given: dict[str, object]) -> None:
    """Settings that contradict each other, or that the motion ignores, are errors.

    ``given`` holds only the settings a user set (scenario and flags together).
    """
    motion = given.get("motion")
    if given.get("coefficients") is not None and motion not in (None, "polynomial"):
        raise ProblemError(f"coefficients define a polynomial motion; they contradict "
                           f"motion {motion!r}")
    effective = "polynomial" if given.get("coefficients") is not None else (motion or
                                                                             DEFAULTS["motion"])
    for key, owners in _MOTION_PARAMETERS.items():
        if given.get(key) is not None and effective not in owners:
            raise ProblemError(f"{key} is a parameter of motion "
                               f"{' and '.join(repr(o) for o in owners)}, not of the "
                               f"{effective!r} motion of this run")


def merge_settings(*layers: dict[str, object]) -> dict[str, object]:
    """Defaults overlaid by each layer in turn (None values in a layer are skipped)."""
    merged = dict(DEFAULTS)
    for layer in layers:
        merged.update({k: v for k, v in layer.items() if v is not None})
    merged["metric_given"] = any(layer.get("metric") is not None for layer in layers)
    return merged


def motion_from_settings(s: dict[str, object]) -> Motion:
    """The desired motion a set of settings names."""
    from ..model.problem import Motion
    if s.get("coefficients") is not None:
        return Motion.polynomial(s["coefficients"])  # type: ignore[arg-type]
    name = s["motion"]
    if name == "harmonic":
        return Motion.harmonic(s["omega"])  # type: ignore[arg-type]
    if name == "duffing":
        return Motion.duffing(s["alpha"], s["beta"], s["gamma"])  # type: ignore[arg-type]
    if name in ("vanderpol", "rayleigh"):
        return Motion.named(str(name), mu=s["mu"], omega=s["omega"])  # type: ignore[arg-type]
    if name == "polynomial":
        raise ProblemError("motion 'polynomial' needs coefficients (--coefficients c0 c1 ...)")
    return Motion.named(str(name))  # raises with the list of known names


def physical_plant(s: dict[str, object]) -> bool:
    """Whether the settings drive our PhysicalActuator FMU (``--plant physical``)."""
    return s.get("plant") == "physical"


def metric_from_settings(s: dict[str, object]) -> tuple[float, ...]:
    """W: the design's pseudo mass matrix (eq. 9) when a design is named, else ``metric``."""
    if s.get("design") is None and physical_plant(s) and not s.get("metric_given"):
        s = {**s, "design": "antagonistic-quadratic"}  # the physical plant's default design
    if s.get("design") is None:
        if s.get("design_params"):
            raise ProblemError("design parameters given without a design (--design NAME)")
        return tuple(s["metric"])  # type: ignore[arg-type]
    if s.get("metric_given"):
        raise ProblemError("give either --metric or --design, not both: the design's "
                           "pseudo mass matrix is the metric")
    from ..designs import metric_from_design
    return metric_from_design(str(s["design"]), **dict(s.get("design_params") or {}))


def problem_from_settings(s: dict[str, object]) -> Problem:
    """Build and validate the :class:`Problem` of a set of settings."""
    from ..model.problem import Problem
    cost = s["weights"] if s.get("weights") is not None else s["cost"]
    return Problem(
        motion=motion_from_settings(s), mass=s["mass"], x1_0=s["x1_0"], x2_0=s["x2_0"],
        metric=metric_from_settings(s), horizon=s["horizon"], cost=cost,  # type: ignore[arg-type]
        fixed_stiffness=bool(s["fixed_stiffness"]), stabilisation=s["stabilisation"])


#: Settings that only the fmu engine takes, and the CosimRunner option each becomes.
FMU_OPTIONS = {"step": "step", "plant": "plant", "controller": "controller",
               "map": "variable_map", "fmus": "fmus", "models_dir": "models_dir",
               "max_step": "max_step"}


def _flags(keys: list[str]) -> str:
    return ", ".join("--" + k.replace("_", "-") for k in keys)


def engine_options(s: dict[str, object]) -> dict[str, object]:
    """Keyword options for the simulation engine (only those that were set).

    The fmu engine takes :data:`FMU_OPTIONS`; the integrating engines take rtol and
    atol.  An option of the other kind is an error, not silently dropped.
    """
    fmu = s.get("engine") == "fmu"
    _check_steps(s)
    given_fmu = [k for k in (*FMU_OPTIONS, "bandwidth", "damping") if s.get(k) is not None]
    given_tol = [k for k in ("rtol", "atol") if s.get(k) is not None]
    if fmu and given_tol:
        raise ProblemError(f"{_flags(given_tol)} set the integrating engines' tolerances, not "
                           f"--engine fmu's (its accuracy is set by --step)")
    if not fmu and given_fmu:
        raise ProblemError(f"{_flags(given_fmu)} {'needs' if len(given_fmu) == 1 else 'need'} "
                           f"--engine fmu")
    if fmu:
        opts = {FMU_OPTIONS[k]: s[k] for k in given_fmu if k in FMU_OPTIONS}
        if physical_plant(s):
            opts.update(physical_plant_options(s))
        elif s.get("bandwidth") is not None or s.get("damping") is not None:
            raise ProblemError("--bandwidth and --damping set the servo of --plant physical")
        return opts
    return {k: s[k] for k in given_tol}


def _check_steps(s: dict[str, object]) -> None:
    """The fmu engine's step must fit the horizon; max_step must be a positive number."""
    horizon = s.get("horizon")
    for key in ("step", "max_step"):
        value = s.get(key)
        if value is None:
            continue
        if not (isinstance(value, float) and math.isfinite(value) and value > 0):
            raise ProblemError(f"{key} must be a finite number > 0, got {value!r}")
        if isinstance(horizon, float) and horizon > 0:
            steps = horizon / value
            if steps < D.MIN_COSIM_STEPS:
                raise ProblemError(f"{key} = {value:g} s leaves {steps:.3g} steps in the "
                                   f"horizon T = {horizon:g} s; at least "
                                   f"{D.MIN_COSIM_STEPS} are needed")
            if steps > D.MAX_COSIM_STEPS:
                raise ProblemError(f"{key} = {value:g} s needs {steps:.3g} steps over T = "
                                   f"{horizon:g} s, above the limit {D.MAX_COSIM_STEPS:g}")


def physical_plant_options(s: dict[str, object]) -> dict[str, object]:
    """fmu-engine options that drive our PhysicalActuator FMU for the settings' design.

    The design (default ``antagonistic-quadratic`` with its defaults, W = diag(1, 4))
    sets the FMU's springs and motor inertias; ``bandwidth`` [rad/s] and ``damping``
    its servo; the motor work is recorded.
    """
    from ..designs import get_design
    from .workflow import physical_plant_options as options_for
    name = str(s.get("design") or "antagonistic-quadratic")
    design = get_design(name, **dict(s.get("design_params") or {}))  # type: ignore[arg-type]
    servo = {k: s[k] for k in ("bandwidth", "damping") if s.get(k) is not None}
    return options_for(design, fmus=str(S.get("fmus", s.get("fmus"))),
                       models_dir=s.get("models_dir"), **servo)  # type: ignore[arg-type]


def optimizer_options(s: dict[str, object]) -> dict[str, object]:
    """Keyword arguments of the optimizer the settings name."""
    method = s["method"]
    opts: dict[str, object] = engine_options(s)
    if s.get("engine") is not None:
        opts["engine"] = s["engine"]
    if method == "linesearch":
        opts.update(x3_init=s["x3_init"], eps1=s["eps1"], delta=s["delta"],
                    max_iter=s["max_iter"])
    elif method == "scan":
        opts.update(bounds=s["bounds"], points=s["points"], refine=s["refine"])
    elif method == "minimize":
        opts.update(bounds=s["bounds"], grid_points=s["grid_points"], xatol=s["xatol"])
    else:
        raise ProblemError(f"unknown method {method!r}; choose linesearch, scan or minimize")
    return opts


# -- the command line's layer: the problem and engine flags, and the layering -------------

#: The settings of every command that builds a problem: its flags and its engine's.
PROBLEM_KEYS = tuple(s.name for s in S.scenario_settings()
                     if s.group in ("problem", "engine"))


def key_value(text: str) -> tuple[str, float]:
    """argparse type of ``KEY=NUMBER`` (``--design-param``, ``design --param``)."""
    import argparse
    key, sep, value = text.partition("=")
    try:
        if not sep or not key:
            raise ValueError
        return key, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected KEY=NUMBER, got {text!r}") from None


def add_problem_options(p) -> None:
    """The flags of :data:`PROBLEM_KEYS` (and ``--scenario``), from the registry."""
    g = p.add_argument_group("problem (defaults: the paper's Duffing case, Table 1)")
    g.add_argument("--scenario", metavar="FILE", help="TOML scenario file (flags override it)")
    e = p.add_argument_group("engine")
    for name in PROBLEM_KEYS:
        group = g if S.setting(name).group == "problem" else e
        S.add_option(group, name, **({"type": key_value} if name == "design_params" else {}))


def settings_from_args(args, keys) -> dict[str, object]:
    """The merged settings of a command: defaults < ``--scenario`` file < flags.

    Scenario keys the command does not use are dropped with a one-line warning on stderr;
    a motion chosen by flag replaces the scenario's motion and its parameters.
    """
    file_layer = load_scenario(args.scenario) if getattr(args, "scenario", None) else {}
    unused = sorted(k for k in file_layer if k not in keys)
    if unused:
        print(f"{D.PROG}: warning: scenario {args.scenario}: {', '.join(unused)} "
              f"{'is' if len(unused) == 1 else 'are'} not used by {args.command}; ignored",
              file=sys.stderr)
        file_layer = {k: v for k, v in file_layer.items() if k in keys}
    given = {k: getattr(args, k) for k in keys if getattr(args, k, None) is not None}
    if "design_params" in given:  # KEY=VALUE pairs from argparse -> a table
        given["design_params"] = dict(given["design_params"])
    if "map" in given:  # PLANT_VAR=OURS strings -> {plant_var: ours}, checked
        from ..cosim.wiring import parse_variable_map
        given["map"] = parse_variable_map(given["map"])
    flag_layer = check_settings(given, where="flags")
    if flag_layer.get("motion") is not None or flag_layer.get("coefficients") is not None:
        motion_keys = ("motion", "coefficients", "omega", "mu", "alpha", "beta", "gamma")
        file_layer = {k: v for k, v in file_layer.items()
                      if k not in motion_keys or k in flag_layer}
    check_consistent({**file_layer, **flag_layer})
    if flag_layer.get("coefficients") is not None and flag_layer.get("motion") is None:
        flag_layer["motion"] = "polynomial"
    return merge_settings(file_layer, flag_layer)
