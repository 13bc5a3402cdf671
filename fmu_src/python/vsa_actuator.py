"""VsaActuator: the variable stiffness actuator of eq. 10 as an FMI 2.0 co-simulation FMU.

State x = (x1, x2, x3, x4) = (r, r', r̄, k); inputs u = (dr̄/dt, dk/dt) held over each
communication step, which ``do_step`` integrates by ``equations.substep_count(h, max_step)``
equal RK4 sub-steps (ceil(h / max_step), at most ``equations.MAX_SUBSTEPS``).
Variables (declared from the packed contract) and errors follow ``fmu_src/INTERFACE.md``.
The right-hand side is
``equations.actuator_rhs`` (``vsa_embody/model/equations.py``, packed into the FMU's resources).

Errors are logged through the FMI logger with value and time; ``do_step`` then returns
False (fmi2Discard in pythonfmu) and keeps failing until the FMU is reset or an earlier
FMU state is restored.
"""

import math
import os

import vsa_fmu_common as common

_HERE = os.path.dirname(os.path.abspath(__file__))
#: The state outputs, as a master reads them every step.
_STATE = ("position", "velocity", "equilibrium", "stiffness")

class VsaActuator(common.GuardedSlave):
    """Plant of eq. 10: x1' = x2, x2' = x4 (x3 - x1)/m, x3' = u1, x4' = u2."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._eq, self._contract = common.load_model(self, "equations", _HERE)
        outputs = {name: (self._output_getter(i), None)
                   for i, name in enumerate((*_STATE, "force"))}
        self.declare_variables(self._contract, outputs)
        self._parameters = common.variable_names(self._contract, "parameter")
        self._x = None          # state after initialisation; None before
        self._y = None          # outputs (x1, x2, x3, x4, force) of the state _x
        self._error = ""        # message of the failure that stops stepping
        self._start_time = 0.0
        self.guard_variables(
            get_blocks={_STATE: lambda: self._outputs()[:4]},
            set_blocks={("equilibrium_rate", "stiffness_rate"): self._set_rates})

    # -- outputs ---------------------------------------------------------------------
    def _set_state(self, x) -> None:
        """Take x = (x1, x2, x3, x4) as the state; its outputs follow when read."""
        self._x = list(x)
        self._y = None

    def _outputs(self):
        """(x1, x2, x3, x4, spring force) of the state, computed once per state; before
        exitInitializationMode those of the start values (not cached: they may change)."""
        y = self._y
        if y is None:
            x = self._x
            if x is None:
                x = [self.position_start, self.velocity_start, self.equilibrium_start,
                     self.stiffness_start]
            y = (*x, self._eq.spring_force(x[0], x[2], x[3]))
            if self._x is not None:
                self._y = y
        return y

    #: The outputs in value-reference order, for the glue's after-step probe.
    _output_values = _outputs

    def _output_getter(self, i):
        return lambda: self._outputs()[i]

    def _set_rates(self, values) -> None:
        """The two input setters at once, in order (a master sets them every step)."""
        self.equilibrium_rate = values[0]
        self.stiffness_rate = values[1]

    # -- FMI -------------------------------------------------------------------------
    def setup(self, start_time, stop_time=None, tolerance=None):
        self._start_time = float(start_time)

    def exit_initialisation(self):
        values = {name: getattr(self, name) for name in self._parameters}
        t = self._start_time
        bad = common.first_non_finite(values)
        if bad is not None:
            common.fail(self, f"parameter {bad[0]} = {bad[1]} is not finite "
                              f"(initialisation at t = {t} s)")
        elif self.mass <= 0.0:
            common.fail(self, f"parameter mass = {self.mass} must be > 0 "
                              f"(initialisation at t = {t} s)")
        elif self.max_step <= 0.0:
            common.fail(self, f"parameter max_step = {self.max_step} must be > 0 "
                              f"(initialisation at t = {t} s)")
        elif self.stiffness_start <= 0.0:
            common.fail(self, f"parameter stiffness_start = {self.stiffness_start} must be "
                              f"> 0: the model is valid only while x4 > 0 "
                              f"(initialisation at t = {t} s)")
        self._set_state([float(self.position_start), float(self.velocity_start),
                         float(self.equilibrium_start), float(self.stiffness_start)])

    def step(self, current_time, step_size):
        return common.plant_step(self, current_time, step_size, self._advance,
                                 self._eq)

    def _advance(self, current_time, step_size, u1, u2):
        """Eq. 10 over [t, t + h] with u held; False (logged) where x4 <= 0 or non-finite."""
        x1, x2, x3, x4, elapsed = self._eq.actuator_step(self.mass, *self._x, u1, u2,
                                                         step_size, self.max_step)
        x = [x1, x2, x3, x4]
        self._x, self._y = x, None  # the outputs follow when read
        if not (x4 > 0.0 and math.isfinite(x1 + x2 + x3 + x4)):
            t = current_time + elapsed
            bad = common.first_non_finite(dict(zip(("x1", "x2", "x3", "x4"), x, strict=True)))
            if bad is not None:
                return common.fail(self, f"state {bad[0]} = {bad[1]} is not finite at "
                                         f"t = {t:.9g} s")
            return common.fail(
                self, f"stiffness x4 = {x[3]:.6g} <= 0 at t = {t:.9g} s: the actuator "
                      f"model (eq. 10) is valid only while x4 > 0")
        return True

    # -- FMU state -------------------------------------------------------------------
    def save_state(self):
        return common.save_fields(super().save_state(), self,
                                  ("_x", "_error", "_start_time"))

    def restore_state(self, state):
        super().restore_state(state)
        if self._x is not None:
            self._x = list(self._x)
        self._y = None
