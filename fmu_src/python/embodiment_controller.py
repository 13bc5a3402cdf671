"""EmbodimentController: the nominal control of eq. 14 as an FMI 2.0 co-simulation FMU.

Inputs are the actuator's state x = (x1, x2, x3, x4); outputs the control
u = (dr̄/dt, dk/dt) of ``equations.control_law`` (nominal or fixed stiffness), the
manifold residual h and the running cost J of eq. 13 with its three terms.

Right under any master ordering (docs/math.md, "Any master ordering"): u is computed from
the controller's estimate of the plant state at its own time, the inputs when they were
set since the latest ``do_step`` (Gauss-Seidel), else the prediction from the state of the
latest step with the control held over it, one RK4 step of eq. 10 (Jacobi: the outputs
are read before the inputs of the same communication point are set).  With
``hold_compensation`` (default) u is ``equations.held_control`` at that estimate.
``do_step(t, h)`` advances the cost integrals by their exact integrals over the step along
the prediction from the estimate with u held (``equations.held_cost_integrals``: x3 and x4
are linear in time then), which makes J second order in h.

Tolerant inputs: any value may be set at any time; a degenerate state (non-finite,
stiffness <= 0, x3 = x1, singular A W^-1 A^T) makes ``do_step`` return False (fmi2Discard)
with a message naming the value and the time, and the outputs stay finite (u = 0).  A
degenerate state before the first step (a master that zeroes every connector) is replaced
by the start values, with a warning.  ``lambda`` and the three cost weights must be finite
and >= 0 (:data:`NON_NEGATIVE`): a set that breaks the rule is logged, the stored value is
kept and the instance latches (the native twin answers fmi2Error; a pythonfmu 0.7 setter
can only answer fmi2OK).  The law carries the periodic null-space input of the Problem 1
controller, u = u0 + n v(t), v the Fourier series of ``v_period`` and the coefficients
``v_a0`` ... ``v_b<K>`` (``equations.held_control_with_null_input``; all 0 by default: v = 0),
and the restore strategy's ``restore_gain`` and ``restore_energy`` (:attr:`_c`; gain 0 by
default: phi itself).
With ``v_motion_phase`` (default) v is taken at the motion's phase t - lag, the lag of the
estimate's (x1, x2) behind the desired motion integrated from the start values with each
step (``equations.desired_step``, ``equations.motion_lag``).
The C twin is fmu_src/native/EmbodimentController.
"""

import math
import os

import vsa_fmu_common as common
from pythonfmu.enums import Fmi2Status

_HERE = os.path.dirname(os.path.abspath(__file__))
N_COEFFICIENTS = 8
_COEFFICIENT_NAMES = tuple(f"c{i}" for i in range(N_COEFFICIENTS))
#: The velocity terms c<i>_<j> of x1^i x2^j, by row i (the native twin's c0_1 ... c3_3).
_VELOCITY_NAMES = tuple(tuple(f"c{i}_{j}" for j in range(1, 4)) for i in range(4))
_STATE_NAMES = ("position", "velocity", "equilibrium", "stiffness")
#: Parameters that must be finite and >= 0 (the native twin applies the same rule).
NON_NEGATIVE = ("lambda", "weight_equilibrium", "weight_stiffness", "weight_control",
                "v_period", "hold_start", "restore_gain")
#: The control of a degenerate state.
_NO_CONTROL = (0.0, 0.0)
#: The sub-steps of at most this many seconds in which the desired motion advances (the
#: native twin's DESIRED_MAX_STEP).
DESIRED_MAX_STEP = 1e-3


class EmbodimentController(common.GuardedSlave):
    """u = -W^-1 A^T (A W^-1 A^T)^-1 (L_f h + lambda h) (eq. 14, v = 0) and the cost J."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._eq, self._contract = common.load_model(self, "equations", _HERE)
        variables = self._contract["variables"]
        parameters = [v for v in variables if v["causality"] == "parameter"]
        self._values = {v["name"]: v["start"] for v in parameters}
        #: names of the null-space input's coefficients a0, a1 ... aK, b1 ... bK
        self._v_names = tuple(v["name"] for v in parameters
                              if v.get("array") == "v_coefficients")
        self._x = [v["start"] for name in _STATE_NAMES for v in variables
                   if v["name"] == name]
        accessors = {v["name"]: (self._getter(v["name"]), self._setter(v["name"]))
                     for v in parameters}
        accessors.update({name: (self._input_getter(i), self._input_setter(i))
                          for i, name in enumerate(_STATE_NAMES)})
        accessors.update({
            "equilibrium_rate": (lambda: self._control()[0], None),
            "stiffness_rate": (lambda: self._control()[1], None),
            "residual": (self._residual, None),
            "cost": (self._cost, None),
            "cost_equilibrium": (lambda: self._integrals[0], None),
            "cost_stiffness": (lambda: self._integrals[1], None),
            "cost_control": (lambda: self._integrals[2], None),
        })
        self.declare_variables(self._contract, accessors)
        self._last_step = 0.0
        self._integrals = [0.0, 0.0, 0.0]
        self._estimate = list(self._x)
        self._fresh = True
        self._started = False
        self._warned = False
        self._error = ""
        self._start_time = 0.0
        self._time = 0.0
        self._current = self._at = self._law_arguments = self._phi_table = None
        self._v_on = False
        #: the desired motion (x1, x2) at the controller's time (v_motion_phase)
        self._desired = [0.0, 0.0]
        self.guard_variables(
            get_blocks={("equilibrium_rate", "stiffness_rate"): self._control},
            set_blocks={_STATE_NAMES: self._set_state_inputs})

    def _getter(self, name):
        return lambda: self._values[name]

    def _setter(self, name):
        def set_(value):
            if name in NON_NEGATIVE and not (math.isfinite(value) and value >= 0.0):
                # pythonfmu 0.7 cannot answer fmi2Error here: refused, logged, latched
                return common.refuse_set(self, f"fmi2SetReal: parameter {name} = {value} "
                                               f"must be a finite number >= 0; it stays "
                                               f"{self._values[name]}")
            self._values[name] = value
            self._forget(arguments=True)
        return set_

    def _input_getter(self, i):
        return lambda: self._x[i]

    def _input_setter(self, i):
        def set_(value):
            self._x[i] = float(value)
            self._fresh = True
            self._current = None
        return set_

    def _set_state_inputs(self, values) -> None:
        """The four input setters at once, in order (a master sets them every step)."""
        x = self._x
        x[0] = float(values[0])
        self._fresh = True
        self._current = None
        x[1] = float(values[1])
        x[2] = float(values[2])
        x[3] = float(values[3])

    # -- the law ---------------------------------------------------------------------
    #
    # The law and h are evaluated once per (state, parameters, hold), in an entry
    # [x, (why, u) or None, h or None] filled as the outputs are read.  Two references:
    # - _current: the entry of the current estimate; every change of an input, the
    #   estimate (do_step), initialisation or a restored FMU state drops it (_forget());
    # - _at: the entry of the latest state, kept across those changes and reused when the
    #   new estimate has the same values (the plant's state set as inputs is, bit for bit,
    #   the prediction of the latest step when the plant takes one RK4 step per
    #   communication step, as by default).
    # Both go with the parameters or the hold (_forget(arguments=True)).  Cached values
    # are those the uncached law gives: the same calls on the same arguments, only not
    # repeated for the finiteness probe, the reads and do_step.

    def _forget(self, arguments: bool = False) -> None:
        """Drop the current entry (with ``arguments`` every cached value)."""
        self._current = None
        if arguments:
            self._law_arguments = self._at = None

    def _arguments(self):
        """(m, c, W11, W12, W22, lambda, fixed_stiffness, hold) of ``held_control``."""
        if self._law_arguments is None:
            v = self._values
            hold = self._last_step if v["hold_compensation"] else 0.0
            self._phi_table = self._phi
            self._law_arguments = (v["mass"], self._c, v["W11"], v["W12"], v["W22"],
                                   v["lambda"], bool(v["fixed_stiffness"]), hold)
            self._v_on = self._v_active()
        return self._law_arguments

    @property
    def _v_coefficients(self):
        """(a0, a1 ... aK, b1 ... bK) of the null-space input v."""
        return tuple(self._values[name] for name in self._v_names)

    def _v_active(self):
        """True when some coefficient of v is not 0 (then the law depends on time)."""
        return any(value != 0.0 for value in self._v_coefficients)

    def _entry(self, x):
        """The cache entry of the state x: the latest one when x has its values (and no
        component is a zero, whose sign ``==`` does not see) at the same time, else a new
        one."""
        self._arguments()
        at, when = self._at, self._time if self._v_on else None
        if at is None or at[0] != x or 0.0 in x or at[3] != when:
            at = self._at = [x, None, None, when]
        return at

    def _law_of(self, entry):
        """(why, u) of a cache entry, evaluated the first time it is asked for."""
        if entry[1] is None:
            entry[1] = self._law_at(entry[0])
        return entry[1]

    def _law_at(self, x):
        """(why, u) at the state x, evaluated (:meth:`_law_of` caches it)."""
        bad = common.first_non_finite_of(_STATE_NAMES, x)
        if bad is not None:
            return f"{bad[0]} = {bad[1]} is not finite", _NO_CONTROL
        if not x[3] > 0.0:
            return (f"stiffness x4 = {x[3]:.6g} <= 0: the actuator model is valid only "
                    f"while x4 > 0 (Remark 1)"), _NO_CONTROL
        if x[2] == x[0]:
            return (f"equilibrium x3 = position x1 = {x[0]:.6g}: the spring exerts no force "
                    f"whatever its stiffness"), _NO_CONTROL
        args = self._arguments()
        if self._v_on:
            period, coef, t, hold = (self._values["v_period"], self._v_coefficients,
                                     self._time, args[-1])
            if self._values["v_motion_phase"]:  # v at the motion's phase t - lag
                t -= self._eq.motion_lag(self._phi_table, period, *self._desired, x[0], x[1])
            u = self._eq.held_control_with_null_input(
                *args, self._eq.fourier_series(period, coef, t),
                self._eq.fourier_series(period, coef, t + 0.5 * hold), *x)
        else:
            u = self._eq.held_control(*args, *x)
        if not (math.isfinite(u[0]) and math.isfinite(u[1])):
            return ("A W^-1 A^T is singular at x = ({:.6g}, {:.6g}, {:.6g}, {:.6g})"
                    .format(*x)), _NO_CONTROL
        return None, u

    def _now(self):
        """The cache entry of the current state estimate."""
        entry = self._current
        if entry is None:
            entry = self._current = self._entry(self._state())
        return entry

    def _control(self):
        """u = (u1, u2) at the current state estimate, as the two getters read it."""
        return self._law_of(self._now())[1]

    def _output_values(self):
        """The outputs in value-reference order, each as its getter reads it (the glue's
        after-step probe reads them at once)."""
        return (*self._control(), self._residual(), self._cost(), *self._integrals)

    def _state(self):
        """The estimate of the plant state at the controller's own time."""
        if not self._fresh:
            return self._estimate
        x = list(self._x)
        if not self._started:
            why = self._law_of(self._entry(x))[0]
            if why is not None:
                v = self._values
                x = [v["position_start"], v["velocity_start"], v["equilibrium_start"],
                     v["stiffness_start"]]
                if not self._warned:
                    self._warned = True
                    self.log(f"inputs at the start time t = {self._time} s: {why}; starting "
                             f"from the start values ({x[0]}, {x[1]}, {x[2]}, {x[3]}) "
                             f"instead", Fmi2Status.warning)
        return x

    @property
    def _c(self):
        """Coefficients of the law's phi: with ``restore_gain`` not 0 the restore strategy's
        energy-shaped phĩ (``equations.restore_coefficients`` of phi's, one row more), else
        phi's own (:attr:`_phi`)."""
        v = self._values
        table = self._phi
        if v["restore_gain"] != 0.0:
            return self._eq.restore_coefficients(table, v["restore_gain"], v["restore_energy"])
        return table

    @property
    def _phi(self):
        """Coefficients of the desired motion's phi, trailing zeros dropped (Horner is exact
        either way): flat (phi(x1)) while every velocity term is 0, else the table c[i][j]
        of x1^i x2^j.  v's phase follows this motion, also under restore."""
        v = self._values
        c = [v[name] for name in _COEFFICIENT_NAMES]
        velocity = [[v[name] for name in row] for row in _VELOCITY_NAMES]
        if any(value != 0.0 for row in velocity for value in row):
            table = tuple(tuple([ci] + (velocity[i] if i < len(velocity) else [0.0] * 3))
                          for i, ci in enumerate(c))
        else:
            while len(c) > 1 and c[-1] == 0.0:
                c.pop()
            table = tuple(c)
        return table

    def _residual(self):
        """h at the current state estimate (0 where it is not finite), cached with the law."""
        entry = self._now()
        if entry[2] is None:
            m, c = self._arguments()[:2]
            x1, x2, x3, x4 = entry[0]
            value = self._eq.manifold_residual(m, c, x1, x2, x3, x4)
            entry[2] = value if math.isfinite(value) else 0.0
        return entry[2]

    def _cost(self):
        v, i = self._values, self._integrals
        return (v["weight_equilibrium"] * i[0] + v["weight_stiffness"] * i[1]
                + v["weight_control"] * i[2])

    # -- FMI -------------------------------------------------------------------------
    def setup(self, start_time, stop_time=None, tolerance=None):
        self._start_time = float(start_time)
        self._time = self._start_time

    def exit_initialisation(self):
        t, v = self._start_time, self._values
        bad = common.first_non_finite(v)
        if bad is not None:
            common.fail(self, f"parameter {bad[0]} = {bad[1]} is not finite "
                              f"(initialisation at t = {t} s)")
        elif (name := next((n for n in NON_NEGATIVE if v[n] < 0.0), None)) is not None:
            common.fail(self, f"parameter {name} = {v[name]} must be >= 0 "
                              f"(initialisation at t = {t} s)")
        elif v["mass"] <= 0.0:
            common.fail(self, f"parameter mass = {v['mass']} must be > 0 "
                              f"(initialisation at t = {t} s)")
        elif (v["W11"] <= 0.0 or v["W22"] <= 0.0
              or v["W11"] * v["W22"] - v["W12"] * v["W12"] <= 0.0):
            common.fail(self, f"metric W = [[{v['W11']}, {v['W12']}], [{v['W12']}, "
                              f"{v['W22']}]] is not positive definite "
                              f"(initialisation at t = {t} s)")
        elif not v["stiffness_start"] > 0.0:
            common.fail(self, f"parameter stiffness_start = {v['stiffness_start']} must be "
                              f"> 0 (initialisation at t = {t} s)")
        elif v["equilibrium_start"] == v["position_start"]:
            common.fail(self, f"equilibrium_start x3° = {v['equilibrium_start']} equals "
                              f"position_start x1° = {v['position_start']}: the manifold "
                              f"stiffness m phi(x1)/(x3 - x1) is undefined (initialisation "
                              f"at t = {t} s)")
        elif self._v_active() and not v["v_period"] > 0.0:
            common.fail(self, f"a v coefficient is not 0 and needs v_period > 0, got "
                              f"v_period = {v['v_period']} (initialisation at t = {t} s)")
        elif self._v_active() and v["fixed_stiffness"]:
            common.fail(self, "fixed_stiffness leaves no null space for v (u2 = 0 fixes u1); "
                              f"set the v coefficients to 0 (initialisation at t = {t} s)")
        self._integrals = [0.0, 0.0, 0.0]
        self._last_step = float(v["hold_start"])  # the first step's hold, as announced
        self._fresh, self._started, self._warned = True, False, False
        self._desired = [float(v["position_start"]), float(v["velocity_start"])]
        self._forget(arguments=True)

    def step(self, current_time, step_size):
        if self._error:
            return common.fail(self, f"{self._error}; cannot step at t = {current_time} s "
                                     f"before a reset")
        if not (math.isfinite(step_size) and step_size >= 0.0):
            self.log(f"communication step {step_size} is not a finite number >= 0 at "
                     f"t = {current_time} s", Fmi2Status.error)
            return False
        entry = self._now()
        why, (u1, u2) = self._law_of(entry)
        if why is not None:
            kind = "input" if self._fresh else "predicted"
            self.log(f"{kind} state at t = {current_time:.10g}: {why}", Fmi2Status.error)
            return False
        x, m, v = entry[0], self._arguments()[0], self._values
        # the cost of the step along the prediction: exact for x3, x4 linear under u held
        step_cost = self._eq.held_cost_integrals(v["W11"], v["W12"], v["W22"],
                                                 v["equilibrium_start"], v["stiffness_start"],
                                                 x[2], x[3], u1, u2, step_size)
        self._integrals = [i + di
                           for i, di in zip(self._integrals, step_cost, strict=True)]
        # the prediction to t + h: one RK4 step of eq. 10 with u held
        self._estimate = list(self._eq.actuator_step(m, *x, u1, u2, step_size,
                                                     step_size)[:4])
        if v["v_motion_phase"] and self._v_active():  # only v's phase follows it
            n = self._eq.substep_count(float(step_size), DESIRED_MAX_STEP)
            self._arguments()
            self._desired = list(self._eq.desired_step(self._phi_table, *self._desired,
                                                       float(step_size), max(n, 1)))
        self._fresh, self._started = False, True
        self._time = float(current_time) + float(step_size)
        self._forget(arguments=self._last_step != float(step_size))  # a new hold
        self._last_step = float(step_size)
        return True

    # -- FMU state -------------------------------------------------------------------
    def save_state(self):
        state = common.save_fields(super().save_state(), self, (
            "_integrals", "_x", "_estimate", "_last_step", "_error", "_start_time",
            "_desired"))
        state["_flags"] = [self._fresh, self._started, self._warned, self._time]
        return state

    def restore_state(self, state):
        super().restore_state(state)
        self._integrals = list(self._integrals)
        self._x = list(self._x)
        self._estimate = list(self._estimate)
        self._desired = list(self._desired)
        self._fresh, self._started, self._warned, self._time = self._flags
        self._forget(arguments=True)
