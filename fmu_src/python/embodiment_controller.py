"""EmbodimentController: the nominal control of eq. 14 as an FMI 2.0 co-simulation FMU.

Inputs are the actuator's state x = (x1, x2, x3, x4); outputs the control
u = (dr̄/dt, dk/dt) of ``equations.control_law`` (nominal or fixed stiffness), the
manifold residual h and the running cost J of eq. 13 with its three terms.  With
``hold_compensation`` (default) u is ``equations.held_control``: the law at the state
predicted half a communication step ahead (the size of the latest ``do_step``).  u and h are
functions of the current inputs (direct feedthrough); ``do_step(t, h)`` advances the cost
integrals by the left rectangle rule I += h term(x(t), u(t)), consistent with the
zero-order hold of u.  Variables, units and errors follow ``fmu_src/INTERFACE.md``.

Errors are logged through the FMI logger with value and time; ``do_step`` then returns
False (fmi2Discard in pythonfmu).  While the inputs are invalid the outputs read NaN.
"""

import math
import os

import vsa_fmu_common as common
from pythonfmu import Fmi2Slave

_HERE = os.path.dirname(os.path.abspath(__file__))
_NAN = float("nan")
N_COEFFICIENTS = 8

class EmbodimentController(Fmi2Slave):
    """u = -W^-1 A^T (A W^-1 A^T)^-1 (L_f h + lambda h) (eq. 14, v = 0) and the cost J."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._eq = common.load_resource_module("equations", self.resources, _HERE)
        self._contract = common.load_contract(self.resources, _HERE)
        variables = self._contract["variables"]
        parameters = [v for v in variables if v["causality"] == "parameter"]
        self._values = {v["name"]: v["start"] for v in parameters}
        accessors = {v["name"]: (self._getter(v["name"]), self._setter(v["name"]))
                     for v in parameters}
        accessors.update({
            "equilibrium_rate": (lambda: self._control()[0], None),
            "stiffness_rate": (lambda: self._control()[1], None),
            "residual": (self._residual, None),
            "cost": (self._cost, None),
            "cost_equilibrium": (lambda: self._integrals[0], None),
            "cost_stiffness": (lambda: self._integrals[1], None),
            "cost_control": (lambda: self._integrals[2], None),
        })
        common.declare_variables(self, self._contract, accessors)
        self._last_step = 0.0
        self._integrals = [0.0, 0.0, 0.0]
        self._error = ""
        self._start_time = 0.0
        self._cache_key = None
        self._cache_u = (_NAN, _NAN)
        self._coefficient_cache = None
        common.fast_real_access(self)

    def _getter(self, name):
        return lambda: self._values[name]

    def _setter(self, name):
        def set_(value):
            self._values[name] = value
            self._cache_key = None
            self._coefficient_cache = None
        return set_

    # -- the law ---------------------------------------------------------------------
    def _inputs(self):
        return self.position, self.velocity, self.equilibrium, self.stiffness

    def _invalid_inputs(self):
        """Why the current inputs admit no control (None if they do)."""
        x = self._inputs()
        if x[3] > 0.0 and math.isfinite(x[0] + x[1] + x[2] + x[3]):
            return None
        bad = common.first_non_finite(dict(zip(("position", "velocity", "equilibrium",
                                                "stiffness"), x, strict=True)))
        if bad is not None:
            return f"input {bad[0]} = {bad[1]} is not finite"
        if not x[3] > 0.0:
            return (f"input stiffness x4 = {x[3]:.6g} <= 0: the actuator model is valid "
                    f"only while x4 > 0")
        return None

    @property
    def _c(self):
        """Coefficients of phi, trailing zeros dropped (Horner is exact either way)."""
        if self._coefficient_cache is None:
            c = [self._values[f"c{i}"] for i in range(N_COEFFICIENTS)]
            while len(c) > 1 and c[-1] == 0.0:
                c.pop()
            self._coefficient_cache = tuple(c)
        return self._coefficient_cache

    def _control(self):
        """u = (u1, u2) at the current inputs (NaN while they are invalid)."""
        x = self._inputs()
        key = (*x, self._last_step)
        if key == self._cache_key:
            return self._cache_u
        if self._invalid_inputs() is not None:
            u = (_NAN, _NAN)
        else:
            v = self._values
            hold = self._last_step if v["hold_compensation"] else 0.0
            u = self._eq.held_control(v["mass"], self._c, v["W11"], v["W12"], v["W22"],
                                      v["lambda"], bool(v["fixed_stiffness"]), hold, *x)
        self._cache_key, self._cache_u = key, u
        return u

    def _residual(self):
        x1, _, x3, x4 = self._inputs()
        return self._eq.manifold_residual(self._values["mass"], self._c, x1, x3, x4)

    def _cost(self):
        v, i = self._values, self._integrals
        return (v["weight_equilibrium"] * i[0] + v["weight_stiffness"] * i[1]
                + v["weight_control"] * i[2])

    # -- FMI -------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start_time = float(start_time)

    def exit_initialization_mode(self):
        t, v = self._start_time, self._values
        bad = common.first_non_finite(v)
        if bad is not None:
            common.fail(self, f"parameter {bad[0]} = {bad[1]} is not finite "
                              f"(initialisation at t = {t} s)")
        elif v["mass"] <= 0.0:
            common.fail(self, f"parameter mass = {v['mass']} must be > 0 "
                              f"(initialisation at t = {t} s)")
        elif (v["W11"] <= 0.0 or v["W22"] <= 0.0
              or v["W11"] * v["W22"] - v["W12"] * v["W12"] <= 0.0):
            common.fail(self, f"metric W = [[{v['W11']}, {v['W12']}], [{v['W12']}, "
                              f"{v['W22']}]] is not positive definite "
                              f"(initialisation at t = {t} s)")
        elif v["equilibrium_start"] == self.position:
            common.fail(self, f"equilibrium_start x3° = {v['equilibrium_start']} equals the "
                              f"position input x1° = {self.position}: the manifold stiffness "
                              f"m phi(x1)/(x3 - x1) is undefined (initialisation at t = {t} s)")
        self._cache_key = None
        self._integrals = [0.0, 0.0, 0.0]
        self._last_step = 0.0

    def do_step(self, current_time, step_size):
        if self._error:
            return common.fail(self, f"{self._error}; cannot step at t = {current_time} s "
                                     f"before a reset")
        why = self._invalid_inputs()
        if why is not None:
            return common.fail(self, f"{why} at t = {current_time} s")
        if not (math.isfinite(step_size) and step_size >= 0.0):
            return common.fail(self, f"communication step {step_size} is not a finite "
                                     f"number >= 0 at t = {current_time} s")
        v = self._values
        x1, x2, x3, x4 = self._inputs()
        u1, u2 = self._control()
        terms = self._eq.cost_terms(v["W11"], v["W12"], v["W22"], v["equilibrium_start"],
                                    v["stiffness_start"], x3, x4, u1, u2)
        self._integrals = [i + step_size * term
                           for i, term in zip(self._integrals, terms, strict=True)]
        self._last_step = float(step_size)
        return True

    # -- FMU state -------------------------------------------------------------------
    def _get_fmu_state(self):
        state = super()._get_fmu_state()
        state["_integrals"] = list(self._integrals)
        state["_last_step"] = self._last_step
        state["_error"] = self._error
        state["_start_time"] = self._start_time
        return state

    def _set_fmu_state(self, state):
        super()._set_fmu_state(state)
        self._integrals = list(self._integrals)
        self._cache_key = None
        self._coefficient_cache = None
