"""The registry of settings: every default and option of vsa_embody, once.

Each :class:`Setting` has its default, type, accepted range, unit and help text.  The
library's functions take ``None`` for "the registry's default" and resolve it with
:func:`get` when they are called (as fmpy's ``simulate_fmu`` takes the DefaultExperiment);
the CLI's options (:func:`add_option`), the scenario file's keys and their checks
(:mod:`vsa_embody.app.scenario`), the sweep's axes (:mod:`vsa_embody.app.sweep.spec`) and
docs/options.md (:func:`options_markdown`) are generated from it.

Names without a dot are scenario keys (a TOML scenario file's keys and the long CLI flags,
``x1_0`` for ``--x1-0``); dotted names (``reference.rtol``, ``verify.tolerance``,
``limits.max_horizon``) are library defaults that no scenario sets.

The module imports nothing of vsa_embody but :mod:`vsa_embody.errors`, so every layer can
read it.  The defaults are the paper's Duffing case (Section 6, Table 1).
"""

from __future__ import annotations

import argparse
import warnings
from dataclasses import dataclass, field

from .errors import ProblemError


class DeprecatedNameWarning(DeprecationWarning):
    """A deprecated word of a setting was given (e.g. engine ``native``); the setting's
    current word runs.  The CLI prints it as a one-line warning on stderr."""


#: Kinds of value a setting holds.
KINDS = ("float", "int", "str", "bool", "floats", "table")


@dataclass(frozen=True)
class Setting:
    """One setting of the registry.

    Attributes:
        name: scenario key (no dot) or library default (dotted).
        default: the value used when none is given (None: none; ``default_text`` says what
            happens then).
        kind: one of :data:`KINDS`; ``floats`` is a list of numbers, ``table`` a TOML table.
        help: what it is, one phrase.
        unit: the SI unit, "" for a pure number.
        low, high: the accepted range; None: unbounded on that side.  ``high`` is
            inclusive, ``low`` too for integers and where ``low_inclusive``, else a
            float must be above it (``mass`` > 0).
        choices: the accepted words of a ``str`` setting.
        size: how many numbers a ``floats`` setting takes (None: any).
        nested: a ``floats`` setting whose entries may also be lists of numbers (a table's
            rows; scenario files only, the CLI takes a flat list).
        group: where docs/options.md and the CLI list it.
        layered: scenario keys only: whether the scenario layers fill in ``default``
            (True), or leave it None so the library's default applies where the setting
            matters (False, e.g. ``step`` only for the fmu engine).
        axis: ``problem``, ``plant`` or ``list``: a sweep may vary it (``list``: its
            entries, ``NAME.INDEX``); None: not a sweep axis.
        default_text: what a None default means, for the help.
        aliases: deprecated words of a ``str`` setting and the word each stands for.
        cli: extra keyword arguments of ``argparse.add_argument`` (nargs, metavar, ...;
            ``choices=True``: argparse checks the word against ``choices``).
    """

    name: str
    default: object
    kind: str
    help: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    low_inclusive: bool = False
    choices: tuple[str, ...] = ()
    size: int | None = None
    nested: bool = False
    group: str = "problem"
    layered: bool = True
    axis: str | None = None
    default_text: str = ""
    aliases: dict = field(default_factory=dict)
    cli: dict = field(default_factory=dict)

    @property
    def scenario(self) -> bool:
        """Whether this is a key of scenario files (and a CLI flag)."""
        return "." not in self.name

    @property
    def flag(self) -> str:
        """The long CLI flag of a scenario key, ``--x1-0`` for ``x1_0``."""
        return "--" + self.name.rsplit(".", 1)[-1].replace("_", "-")

    def default_label(self) -> str:
        """The default as the help and the docs print it."""
        if self.default is None:
            return self.default_text or "none"
        return format_value(self.default)

    def range_label(self) -> str:
        """The accepted range as docs/options.md prints it."""
        if self.choices:
            return ", ".join(self.choices)
        if self.low is None and self.high is None:
            return ""
        lo = "-inf" if self.low is None else format_value(self.low)
        hi = "inf" if self.high is None else format_value(self.high)
        closed = self.low is not None and (self.low_inclusive or self.kind == "int")
        return f"{'[' if closed else '('}{lo}, {hi}{']' if self.high is not None else ')'}"


def format_value(value: object) -> str:
    """A default as text: numbers in ``%g``, lists space-separated, booleans lower case."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return " ".join(format_value(v) for v in value)
    return str(value)


# -- caps on input: larger values are rejected up front, since they make the integrators
#    crawl or overflow instead of answering -------------------------------------------------
_MAX_HORIZON = 1e5
_MAX_STABILISATION = 1e4
_MAX_N_OUT = 10_000_000
_MAX_GRID_POINTS = 1_000_000
_SUBSTEPS = 1e8

_L = "limits"
_ENG = "engine"
_OPT = "optimizer"
_RUN = "run"
_TOL = "tolerances"
_JOINTS = "joints"

_REGISTRY: tuple[Setting, ...] = (
    # -- the problem: desired motion, actuator, initial state, metric, horizon, cost ------
    Setting("motion", "duffing", "str", "desired motion",
            choices=("harmonic", "duffing", "vanderpol", "rayleigh", "polynomial")),
    Setting("omega", 1.0, "float", "angular frequency of the harmonic, vanderpol and "
            "rayleigh motions", "rad/s", axis="problem"),
    Setting("mu", 1.0, "float", "vanderpol: phi = mu (1 - x1^2) x2 - omega^2 x1; rayleigh: "
            "phi = mu (x2 - x2^3/3) - omega^2 x1", "1/s", low=0.0, axis="problem"),
    Setting("alpha", 1.0, "float", "Duffing alpha",
            axis="problem"),
    Setting("beta", -2.0, "float", "Duffing beta", axis="problem"),
    Setting("gamma", 3.0, "float", "Duffing gamma", axis="problem"),
    Setting("coefficients", None, "floats",
            "polynomial phi(x1) = c0 + c1 x1 + c2 x1^2 + ... (lowest power first); in a "
            "scenario file also the table c[i][j] of x1^i x2^j, phi(x1, x2) = "
            "sum c[i][j] x1^i x2^j, as a list of rows [[c00, c01, ...], [c10, ...], ...]",
            axis="list", nested=True, cli={"nargs": "+", "metavar": "C"}),
    Setting("mass", 1.0, "float", "output inertia m", "kg", low=0.0, axis="problem"),
    Setting("x1_0", -2.0, "float", "initial position x1°", "m", axis="problem"),
    Setting("x2_0", 0.0, "float", "initial velocity x2°", "m/s", axis="problem"),
    Setting("metric", [1.0, 0.0, 4.0], "floats", "control metric W: W11 W22 or W11 W12 W22",
            axis="list", cli={"nargs": "+", "metavar": "W"}),
    Setting("design", None, "str", "take W from a concrete design's pseudo mass matrix "
            "(eq. 9), e.g. antagonistic-quadratic; see `vsa-embody design`",
            group="problem", layered=False, default_text="W from metric"),
    Setting("design_params", None, "table", "design parameters, e.g. motor_inertia=0.5 "
            "spring_constant=0.125", group="problem", layered=False,
            cli={"flag": "--design-param", "nargs": "+", "metavar": "KEY=VALUE"}),
    Setting("horizon", 100.0, "float", "cost horizon T", "s", low=0.0, high=_MAX_HORIZON,
            axis="problem"),
    Setting("cost", "reported", "str", "cost reading", choices=("reported", "eq13")),
    Setting("weights", None, "floats", "explicit cost weights of (x3-x3°)^2, (x4-x4°)^2, "
            "u'Wu", size=3, default_text="from cost",
            cli={"nargs": 3, "metavar": ("W_EQ", "W_K", "W_U")}),
    Setting("fixed_stiffness", False, "bool", "the comparison case u2 = 0",
            cli={"action": "store_const", "const": True}),
    Setting("stabilisation", 0.0, "float", "gain lambda >= 0 with dh/dt = -lambda h "
            "(0 = paper's law)", "1/s", low=0.0, high=_MAX_STABILISATION, low_inclusive=True,
            axis="problem", cli={"metavar": "LAMBDA"}),
    # -- the engine of cost evaluations and runs -------------------------------------------
    Setting("engine", None, "str", "simulation engine for cost evaluations",
            choices=("reference", "batch", "compiled", "fmu"), group=_ENG, layered=False,
            aliases={"native": "compiled"}, cli={"choices": True},
            default_text="compiled where `vsa-embody build-fmus` built it, else reference; "
            "scan: batch"),
    Setting("rtol", None, "float", "relative tolerance of the integrator", low=0.0,
            group=_ENG, layered=False, default_text="the engine's, e.g. reference.rtol"),
    Setting("atol", None, "float", "absolute tolerance of the integrator", low=0.0,
            group=_ENG, layered=False, default_text="the engine's, e.g. reference.atol"),
    Setting("step", 1e-3, "float", "fmu engine: communication step", "s", low=0.0,
            group=_ENG, layered=False),
    Setting("fmus", "native", "str", "fmu engine: native (our C FMUs) or python (pythonfmu)",
            choices=("native", "python"), group=_ENG, layered=False, cli={"choices": True}),
    Setting("plant", None, "str", "fmu engine: plant FMU to drive instead of our "
            "VsaActuator; 'physical' for our PhysicalActuator", group=_ENG, layered=False,
            default_text="our VsaActuator", cli={"metavar": "FMU"}),
    Setting("controller", None, "str", "fmu engine: controller FMU", group=_ENG,
            layered=False, default_text="our EmbodimentController", cli={"metavar": "FMU"}),
    Setting("map", None, "table", "fmu engine: connect plant variables named differently, "
            "e.g. q=position", group=_ENG, layered=False,
            cli={"nargs": "+", "metavar": "PLANT_VAR=OURS"}),
    Setting("models_dir", None, "str", "fmu engine: folder with native/ and python/ FMUs",
            group=_ENG, layered=False,
            default_text="$VSA_EMBODY_MODELS or the project's models/",
            cli={"metavar": "DIR"}),
    Setting("max_step", 1e-3, "float", "fmu engine: the plant's largest internal RK4 "
            "sub-step", "s", low=0.0, group=_ENG, layered=False),
    Setting("cosim.isolation", "auto", "str", "fmu engine: which FMUs run in a child "
            "process: auto (those not byte for byte ours), always, never",
            choices=("auto", "always", "never"), group=_ENG),
    Setting("bandwidth", 300.0, "float", "--plant physical: motor servo bandwidth", "rad/s",
            low=0.0, group=_ENG, layered=False, axis="plant"),
    Setting("damping", 1.0, "float", "--plant physical: servo damping ratio", low=0.0,
            group=_ENG, layered=False, axis="plant"),
    # -- the optimisers of x3° -------------------------------------------------------------
    Setting("method", "linesearch", "str", "optimiser: linesearch (paper), scan (brute "
            "force), minimize (Brent)", choices=("linesearch", "scan", "minimize"),
            group=_OPT, cli={"choices": True}),
    Setting("x3_init", None, "float", "line search start", "m", group=_OPT,
            default_text="time average of the desired motion"),
    Setting("eps1", 0.2, "float", "line search initial step", "m", low=0.0, group=_OPT),
    Setting("delta", 0.005, "float", "line search threshold on J", low=0.0, group=_OPT),
    Setting("max_iter", 100, "int", "line search steps", low=1, high=1_000_000, group=_OPT),
    Setting("bounds", None, "floats", "x3° interval for scan/minimize", "m", size=2,
            group=_OPT, default_text="range of the motion",
            cli={"nargs": 2, "metavar": ("LO", "HI")}),
    Setting("points", 201, "int", "scan grid points per level", low=3,
            high=_MAX_GRID_POINTS, group=_OPT),
    Setting("refine", 2, "int", "scan refinement levels", low=0, high=50, group=_OPT),
    Setting("grid_points", 21, "int", "minimize bracketing grid", low=3,
            high=_MAX_GRID_POINTS, group=_OPT),
    Setting("xatol", 1e-6, "float", "minimize tolerance on x3°", "m", low=0.0, group=_OPT),
    # -- one simulation ----------------------------------------------------------------------
    Setting("x3_0", None, "float", "initial equilibrium x3°", "m", group=_RUN,
            default_text="time average of the desired motion"),
    Setting("x4_0", None, "float", "initial stiffness x4°", "N/m", group=_RUN,
            default_text="from the manifold"),
    Setting("n_out", 2001, "int", "output points", low=2, high=_MAX_N_OUT, group=_RUN),
    Setting("strategy", None, "str", "simulate --disturbance: what the actuator does after "
            "the disturbance (docs/disturbance.md)",
            choices=("paper", "reembody", "restore", "limitcycle"),
            group=_RUN, layered=False, cli={"choices": True},
            default_text="the paper's law, checked against the EmbodiedActuator FMU"),
    Setting("restore_rate", 1.0, "float", "strategy restore: e-folds of the energy error per "
            "period of the desired motion (gain kappa = rate / the orbit's integral of x2^2); "
            "limitcycle: of a perturbation of the cycle",
            low=0.0, high=20.0, group=_RUN, layered=False),
    Setting("reembody_rate", 5.0, "float", "strategy reembody: rate of the null-space move "
            "onto the new embodiment's stiffness", "1/s", low=0.0, high=1000.0, group=_RUN,
            layered=False),
    Setting("x4_min", 0.01, "float", "lower bound on the stiffness x4 in Problem 1", "N/m",
            low=0.0, group=_RUN, layered=False),
    # -- the engines' tolerances -------------------------------------------------------------
    Setting("joints", None, "int", "n-joint scenario files: the number of joints n; then "
            "alpha, beta, gamma, x1_0, x2_0 (and x3_0) take n values, metric is 2n x 2n",
            low=1, high=8, group=_JOINTS, layered=False),
    Setting("mass_matrix", None, "floats", "n-joint scenario files: the SPD mass matrix M, "
            "n rows of n numbers", "kg", group=_JOINTS, layered=False),
    Setting("coupling", 0.0, "float", "n-joint scenario files: coupled-duffing spring "
            "kappa between neighbouring joints", group=_JOINTS, layered=False),
    Setting("reference.rtol", 1e-10, "float", "reference engine (scipy DOP853): relative "
            "tolerance", low=0.0, group=_TOL),
    Setting("reference.atol", 1e-12, "float", "reference engine: absolute tolerance",
            low=0.0, group=_TOL),
    Setting("batch.rtol", 1e-9, "float", "batch engine: relative tolerance", low=0.0,
            group=_TOL),
    Setting("batch.atol", 1e-12, "float", "batch engine: absolute tolerance", low=0.0,
            group=_TOL),
    Setting("compiled.rtol", 1e-10, "float", "compiled engine: relative tolerance "
            "(the reference's integrator in C)", low=0.0, group=_TOL),
    Setting("compiled.atol", 1e-12, "float", "compiled engine: absolute tolerance",
            low=0.0, group=_TOL),
    Setting("compiled.max_steps", 10_000_000, "int", "compiled engine: most integrator "
            "steps per run", low=1, group=_TOL),
    Setting("physical.rtol", 1e-9, "float", "physical plant's reference run: relative "
            "tolerance", low=0.0, group=_TOL),
    Setting("physical.atol", 1e-10, "float", "physical plant's reference run: absolute "
            "tolerance", low=0.0, group=_TOL),
    Setting("disturbance.rtol", 1e-11, "float", "disturbed reference run: relative "
            "tolerance", low=0.0, group=_TOL),
    Setting("disturbance.atol", 1e-13, "float", "disturbed reference run: absolute "
            "tolerance", low=0.0, group=_TOL),
    Setting("disturbance.step", 0.01, "float", "disturbed FMU run: communication step",
            "s", low=0.0, group=_TOL),
    Setting("disturbance.agreement", 1e-6, "float", "simulate --disturbance: largest "
            "state difference of the reference and the FMU run accepted as agreement",
            low=0.0, group=_TOL),
    Setting("motion.rtol", 1e-12, "float", "dense desired motion of Problem 1: relative "
            "tolerance", low=0.0, group=_TOL),
    Setting("motion.atol", 1e-12, "float", "dense desired motion of Problem 1: absolute "
            "tolerance", low=0.0, group=_TOL),
    Setting("problem1.mesh_rtol", 1e-6, "float", "Problem 1 collocation: relative change "
            "of J that ends the mesh refinement", low=0.0, group=_TOL),
    Setting("problem1.mesh_atol", 1e-12, "float", "Problem 1 collocation: absolute change "
            "of J that ends the mesh refinement", low=0.0, group=_TOL),
    Setting("problem1.xatol", 1e-8, "float", "Problem 1 pointwise bound: tolerance on x3°",
            "m", low=0.0, group=_TOL),
    Setting("verify.steps", [1e-3], "floats", "verify: communication steps", "s",
            group=_TOL, cli={"nargs": "+", "metavar": "H"}),
    Setting("verify.n_points", 101, "int", "verify: output points of the reference (the "
            "co-simulations record at the same times)", low=2, group=_TOL),
    Setting("verify.tolerance", 2e-3, "float", "verify: largest |J - J_ref| / J_ref",
            low=0.0, group=_TOL),
    Setting("verify.trajectory_tolerance", 1e-2, "float", "verify: largest trajectory "
            "deviation, per state relative to its largest magnitude", low=0.0, group=_TOL),
    # -- limits of accepted input and of one run -------------------------------------------
    Setting("limits.max_horizon", _MAX_HORIZON, "float", "longest horizon T", "s", group=_L),
    Setting("limits.max_stabilisation", _MAX_STABILISATION, "float", "largest "
            "stabilisation gain lambda", "1/s", group=_L),
    Setting("limits.max_metric_condition", 1e8, "float", "largest condition number of W",
            group=_L),
    Setting("limits.max_cosim_steps", 100_000_000, "int", "most communication steps of "
            "one co-simulation", group=_L),
    Setting("limits.min_cosim_steps", 10, "int", "fewest communication steps per horizon "
            "(a step >= T would measure nothing)", group=_L),
    Setting("limits.max_substeps", _SUBSTEPS, "float", "most RK4 sub-steps one plant step "
            "takes (VSA_MAX_SUBSTEPS in C)", group=_L),
    Setting("limits.reference_max_rhs", 20_000_000, "int", "reference engine: most "
            "right-hand-side evaluations per run", group=_L),
    Setting("limits.reference_max_seconds", 600.0, "float", "reference engine: most wall "
            "seconds per run", "s", group=_L),
    Setting("limits.max_scenario_bytes", 1 << 20, "int", "largest scenario file read",
            "B", group=_L),
    Setting("limits.max_archive_bytes", 256 << 20, "int", "largest total uncompressed size "
            "of an SSP or FMU archive, from its central directory", "B", group=_L),
    Setting("limits.max_archive_entries", 10_000, "int", "most entries of an SSP or FMU "
            "archive", group=_L),
    Setting("limits.max_archive_ratio", 200.0, "float", "largest compression ratio of an "
            "archive entry above 1 MiB (uncompressed / compressed size)", group=_L),
    Setting("limits.max_n_out", _MAX_N_OUT, "int", "most output points", group=_L),
    Setting("limits.max_grid_points", _MAX_GRID_POINTS, "int", "most grid points of an "
            "optimiser", group=_L),
    Setting("limits.max_sweep_points", 100_000, "int", "most grid points of a sweep (the "
            "product of its axes' lengths, checked before any axis is built)", group=_L),
    Setting("limits.max_start_ratio", 1e8, "float", "farthest start x3° (and line search "
            "step eps1) from x1°, in units of max(1 m, |x1°|)", group=_L),
    Setting("limits.plant_call_seconds", 60.0, "float", "most wall seconds one FMI call of a "
            "third-party FMU (run in a child process) may take", "s", group=_L),
    Setting("limits.fmu_log_messages", 1000, "int", "most log messages kept per FMU: the "
            "first half and the most recent half, with one entry counting those dropped "
            "between", low=2, group=_L),
    Setting("limits.fmu_log_bytes", 1 << 20, "int", "most bytes of log text kept per FMU "
            "(split as limits.fmu_log_messages; a longer message is cut to half of it)", "B",
            low=1024, group=_L),
    Setting("limits.max_workers", 256, "int", "most worker processes of a sweep's local "
            "cluster", group=_L),
    Setting("limits.scheduler_timeout", 10.0, "float", "sweep: most wall seconds to connect "
            "to a Dask scheduler and finish its handshake", "s", group=_L),
    Setting("limits.progress_seconds", 2.0, "float", "simulate's progress: wall seconds "
            "between lines (one per tenth of the horizon at most)", "s", group=_L),
    Setting("limits.progress_stall_seconds", 30.0, "float", "simulate's progress: a line "
            "every this many seconds while the simulated time stands still", "s", group=_L),
)

#: Every setting by name, in the registry's order.
REGISTRY: dict[str, Setting] = {s.name: s for s in _REGISTRY}
#: The groups in the order docs/options.md lists them, with their titles.
GROUPS = {"problem": "Problem (the paper's Duffing case, Table 1)",
          _ENG: "Engine", _OPT: "Optimiser", _RUN: "Run", _TOL: "Engine tolerances",
          _L: "Limits", _JOINTS: "n joints (scenario files with `joints = n`)"}


def setting(name: str) -> Setting:
    """The registry's entry ``name``; an unknown name is a ProblemError listing the known."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise ProblemError(f"unknown setting {name!r}; known: {', '.join(REGISTRY)}") from None


def default(name: str):
    """The registry's default of ``name`` (lists are copies)."""
    value = setting(name).default
    return list(value) if isinstance(value, list) else value


def get(name: str, value=None):
    """``value``, or the registry's default of ``name`` where ``value`` is None."""
    return default(name) if value is None else value


def canonical(name: str, value):
    """``value`` of setting ``name`` with a deprecated word replaced by its current one,
    warning :class:`DeprecatedNameWarning` once per call where it was replaced."""
    aliases = setting(name).aliases
    if isinstance(value, str) and value in aliases:
        warnings.warn(f"{name} {value!r} is deprecated; use {aliases[value]!r}",
                      DeprecatedNameWarning, stacklevel=3)
        return aliases[value]
    return value


def scenario_settings() -> list[Setting]:
    """The scenario keys, in the registry's order."""
    return [s for s in _REGISTRY if s.scenario]


def axes(kind: str) -> tuple[str, ...]:
    """The settings a sweep axis of ``kind`` (``problem``, ``plant``, ``list``) may vary."""
    return tuple(s.name for s in _REGISTRY if s.axis == kind)


_ARG_TYPES = {"float": float, "int": int, "str": str, "floats": float}


def option_help(s: Setting, text: str | None = None, show_default: bool = True) -> str:
    """The help of a CLI option: ``text`` (default: the setting's help), the unit in
    brackets, then the default in parentheses."""
    out = s.help if text is None else text
    if s.unit and s.kind != "bool":
        out += f" [{s.unit}]"
    if s.choices and text is None and not s.cli.get("choices"):
        out += f": {', '.join(s.choices)}"
    if show_default and s.kind != "bool" and (s.default is not None or s.default_text):
        label = s.default_label()
        out += f" ({label})" if s.default is not None else f" (default: {label})"
    return out.replace("%", "%%")


def add_option(group, name: str, *, flag: str | None = None, dest: str | None = None,
               with_default: bool = False, help: str | None = None, **overrides):
    """Add the CLI option of setting ``name`` to an argparse parser or group.

    The flag, type, nargs, choices and help (with unit and default) come from the
    registry.  ``with_default``: argparse fills in the registry's default (for commands
    without scenario layers); otherwise an absent flag is None and the scenario layers
    (:mod:`vsa_embody.app.scenario`) supply it.
    """
    s = setting(name)
    kwargs = dict(s.cli)
    flag = kwargs.pop("flag", None) or flag or s.flag
    kwargs["dest"] = dest or s.name.rsplit(".", 1)[-1]
    if s.kind != "bool" and "type" not in overrides:
        kwargs.setdefault("type", _ARG_TYPES.get(s.kind, str))
    if s.kind == "table":
        kwargs.pop("type", None)
    if kwargs.pop("choices", False):  # argparse checks the word (else the library does)
        kwargs["choices"] = (*s.choices, *s.aliases)
        if s.aliases:
            kwargs.setdefault("metavar", "{" + ",".join(s.choices) + "}")
    if with_default:
        kwargs["default"] = default(name)
    kwargs["help"] = option_help(s, help)
    kwargs.update(overrides)
    return group.add_argument(flag, **kwargs)


def check_value(name: str, value, where: str = "settings"):
    """``value`` checked against setting ``name``'s kind, size and range (the scenario
    file's checks); returns it normalised (ints of a float setting become floats).
    Raises a one-line ProblemError naming the key and the value."""
    s = setting(name)
    key = s.name
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if s.kind == "float":
        if not number:
            raise ProblemError(f"{key} in {where} must be a number, got {value!r}")
        try:
            return float(value)
        except OverflowError:
            raise ProblemError(f"{key} in {where} overflows a float: {value!r}") from None
    if s.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ProblemError(f"{key} in {where} must be an integer, got {value!r}")
        if not s.low <= value <= s.high:  # type: ignore[operator]
            raise ProblemError(f"{key} in {where} must be in [{s.low}, {s.high}], got {value}")
        return value
    if s.kind == "floats" and s.nested and isinstance(value, list) and any(
            isinstance(v, list) for v in value):
        return _check_rows(key, value, where)
    if s.kind == "floats":
        if not isinstance(value, list) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            what = "numbers or of rows of numbers" if s.nested else "numbers"
            raise ProblemError(f"{key} in {where} must be a list of {what}, got {value!r}")
        if s.size is not None and len(value) != s.size:
            raise ProblemError(f"{key} in {where} needs {s.size} numbers, got {len(value)}")
        try:
            return [float(v) for v in value]
        except OverflowError:
            raise ProblemError(f"{key} in {where} has a number that overflows a "
                               f"float") from None
    if s.kind == "bool":
        if not isinstance(value, bool):
            raise ProblemError(f"{key} in {where} must be true or false, got {value!r}")
        return value
    if s.kind == "table":
        kind = str if key == "map" else (int, float)
        if not isinstance(value, dict) or not all(
                isinstance(k, str) and isinstance(v, kind) and not isinstance(v, bool)
                for k, v in value.items()):
            what = "names" if kind is str else "numbers"
            raise ProblemError(f"{key} in {where} must be a table of {what}, got {value!r}")
        return value
    if not isinstance(value, str):
        raise ProblemError(f"{key} in {where} must be a string, got {value!r}")
    return canonical(key, value)


def _check_rows(key: str, value: list, where: str) -> list:
    """A nested ``floats`` value: a list whose entries are numbers or non-empty lists of
    numbers, as floats (a number stands for a row of one entry)."""
    def number(v) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    for i, row in enumerate(value):
        if not (number(row) or (isinstance(row, list) and row and all(map(number, row)))):
            raise ProblemError(f"{key}[{i}] in {where} must be a number or a non-empty list "
                               f"of numbers, got {row!r}")
    try:
        return [[float(v) for v in row] if isinstance(row, list) else float(row)
                for row in value]
    except OverflowError:
        raise ProblemError(f"{key} in {where} has a number that overflows a float") from None


def options_markdown() -> str:
    """docs/options.md: every setting of the registry, by group, as Markdown tables."""
    lines = ["# Options", "",
             "<!-- generated by vsa_embody.settings.options_markdown(); do not edit: "
             "run `python -m vsa_embody.settings docs/options.md` -->", "",
             "Every default and option of vsa-embody, from its one registry "
             "(`vsa_embody/settings.py`).  A key without a dot is a key of scenario files "
             "(`--scenario FILE`, flat TOML) and the long CLI flag of the same name "
             "(`x1_0` is `--x1-0`); the library's functions take `None` for the default "
             "shown here.  Dotted keys are library defaults that no scenario sets.  "
             "Precedence: defaults < scenario file < command-line flags.", ""]
    for group, title in GROUPS.items():
        lines += [f"## {title}", "", "| key | type | default | unit | range | sweep axis "
                  "| meaning |", "|---|---|---|---|---|---|---|"]
        for s in _REGISTRY:
            if s.group != group:
                continue
            cells = [f"`{s.name}`", s.kind + (f"[{s.size}]" if s.size else ""),
                     s.default_label(), s.unit, s.range_label(), s.axis or "",
                     s.help + "".join(f" (`{old}`: deprecated name of `{new}`)"
                                      for old, new in s.aliases.items())]
            lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        lines.append("")
    return "\n".join(lines)


def _main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m vsa_embody.settings",
                                     description="write docs/options.md from the registry")
    parser.add_argument("out", help="the Markdown file to write")
    args = parser.parse_args(argv)
    with open(args.out, "w", encoding="utf-8") as fh:
        fh.write(options_markdown())
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
