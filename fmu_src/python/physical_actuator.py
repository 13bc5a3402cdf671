"""PhysicalActuator: the antagonistic VSA as a multibody plant, an FMI 2.0 co-simulation FMU.

The output mass m hangs between two springs of force law f = a s^p pulled by two motors of
inertias m1, m2.  A PD servo with spring-load feed-forward (gains from ``bandwidth`` and
``damping``: K_p,i = m_i omega^2, K_d,i = 2 zeta m_i omega) drives each motor to
q_d = S^-1(r̄_d, k_d), where the demand (r̄_d, k_d) integrates the same two rate inputs as
``VsaActuator``.  Outputs are ``VsaActuator``'s (the equilibrium and stiffness are those of
the actual motor positions, S(q)) plus the motors' positions, velocities, torques, their
mechanical power and work, so this FMU replaces ``VsaActuator`` in any co-simulation.

Plant state y = (r, v, q1, q2, q1', q2', r̄_d, k_d) and the two motor-work integrals.
``do_step`` integrates them with the inputs held by ``substep_count(h, max_step)`` equal RK4
sub-steps (ceil(h / max_step), at most ``MAX_SUBSTEPS``; the rule of ``equations.py``).
The equations are ``plant_equations`` (``vsa_embody/designs/plant_equations.py``, packed into
the FMU's resources); variables, units and errors follow ``fmu_src/INTERFACE.md``.

The motors start at S^-1(x3°, x4°) moving at the reference velocity of the inputs held at
the end of initialisation (no servo error), so a master that sets the first control in
initialisation mode starts the plant exactly as the scipy reference
(``vsa_embody.designs.simulate_physical``) does.

Errors are logged through the FMI logger with value and time; ``do_step`` then returns
False (fmi2Discard in pythonfmu) and keeps failing until the FMU is reset or an earlier
FMU state is restored.
"""

import os

import vsa_fmu_common as common

_HERE = os.path.dirname(os.path.abspath(__file__))
_NAN = float("nan")

class PhysicalActuator(common.GuardedSlave):
    """Output mass, antagonistic power-law springs, two servo-driven motors (see module)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._pe, self._contract = common.load_model(self, "plant_equations", _HERE)
        self._parameters = common.variable_names(self._contract, "parameter", "Real")
        outputs = common.variable_names(self._contract, "output")
        self._n_outputs = len(outputs)
        self.declare_variables(self._contract, {
            name: (self._output_getter(i), None) for i, name in enumerate(outputs)})
        self._y = None          # plant state after initialisation; None before
        self._work = (0.0, 0.0)
        self._error = ""        # message of the failure that stops stepping
        self._start_time = 0.0
        self._cache_key = None
        self._cache = ()
        self._params_cache = None
        self.guard_variables()

    # -- parameters and state ----------------------------------------------------------
    def _params(self):
        """The plant's ``power_law_parameters``, made again only when a parameter changed
        (compared by value; a Real zero, whose sign ``==`` does not see, is never reused)."""
        key = (self.mass, self.spring_constant, self.spring_exponent, self.motor1_inertia,
               self.motor2_inertia, self.bandwidth, self.damping, self.spring_feedforward,
               self.exponential_springs)
        cached = self._params_cache
        if cached is not None and cached[0] == key and 0.0 not in key[:7]:
            return cached[1]
        params = self._pe.power_law_parameters(
            self.mass, self.spring_constant, self.spring_exponent,
            (self.motor1_inertia, self.motor2_inertia), self.bandwidth, self.damping,
            bool(self.spring_feedforward), self._law())
        self._params_cache = (key, params)
        return params

    def _law(self) -> int:
        """The spring law: ``LAW_SINH`` with ``exponential_springs``, else ``LAW_POWER``."""
        return self._pe.LAW_SINH if self.exponential_springs else self._pe.LAW_POWER

    def _invalid_parameters(self):
        """Why the parameters define no plant (None if they do)."""
        values = {name: getattr(self, name) for name in self._parameters}
        bad = common.first_non_finite(values)
        if bad is not None:
            return f"parameter {bad[0]} = {bad[1]} is not finite"
        for name in ("mass", "max_step", "spring_constant", "motor1_inertia",
                     "motor2_inertia", "bandwidth", "damping"):
            if not values[name] > 0.0:
                return f"parameter {name} = {values[name]} must be > 0"
        if self.exponential_springs:
            if not self.spring_exponent > 0.0:
                return (f"parameter spring_exponent = {self.spring_exponent} must be > 0 "
                        f"(the rate of the exponential springs)")
            kmin = self._pe.law_min_stiffness(self._law(), self.spring_constant,
                                              self.spring_exponent)
            if not self.stiffness_start > kmin:
                return (f"parameter stiffness_start = {self.stiffness_start} must be > "
                        f"{kmin:.6g}, the least stiffness of the exponential springs")
            return None
        if not self.spring_exponent > 1.0:
            return (f"parameter spring_exponent = {self.spring_exponent} must be > 1 "
                    f"(p = 1 has a constant stiffness)")
        if not self.stiffness_start > 0.0:
            return (f"parameter stiffness_start = {self.stiffness_start} must be > 0: the "
                    f"actuator is valid only while x4 > 0")
        return None

    def _initial_state(self):
        """y0 from the start values and the current inputs (None if they define none)."""
        if self._invalid_parameters() is not None:
            return None
        u1, u2 = self.equilibrium_rate, self.stiffness_rate
        if common.first_non_finite({"u1": u1, "u2": u2}) is not None:
            return None
        return self._pe.power_law_initial_state(
            self._params(), self.position_start, self.velocity_start, self.equilibrium_start,
            self.stiffness_start, u1, u2)

    # -- outputs ---------------------------------------------------------------------
    def _outputs(self):
        """All output values in value-reference order (NaN where the state defines none)."""
        y = self._y if self._y is not None else self._initial_state()
        u1, u2 = self.equilibrium_rate, self.stiffness_rate
        key = (None if y is None else tuple(y), self._work, u1, u2, self._y is None)
        if key == self._cache_key:
            return self._cache
        if y is None:
            values = (_NAN,) * self._n_outputs
        else:
            try:
                rb, k, force, tau1, tau2, power = self._pe.power_law_outputs(
                    self._params(), y, u1, u2)
            except (self._pe.DomainError, ZeroDivisionError, OverflowError, ValueError):
                rb = k = force = tau1 = tau2 = power = _NAN
            values = (y[0], y[1], rb, k, force, y[2], y[3], y[4], y[5], tau1, tau2, power,
                      self._work[0], self._work[1], y[6], y[7])
        self._cache_key, self._cache = key, values
        return values

    #: The outputs in value-reference order, for the glue's after-step probe.
    _output_values = _outputs

    def _output_getter(self, i):
        return lambda: self._outputs()[i]

    # -- FMI -------------------------------------------------------------------------
    def setup(self, start_time, stop_time=None, tolerance=None):
        self._start_time = float(start_time)

    def exit_initialisation(self):
        t = self._start_time
        why = self._invalid_parameters()
        self._work = (0.0, 0.0)
        self._cache_key = None
        if why is not None:
            common.fail(self, f"{why} (initialisation at t = {t} s)")
            self._y = (_NAN,) * 8
            return
        y = self._initial_state()
        if y is None:
            common.fail(self, f"inputs equilibrium_rate = {self.equilibrium_rate}, "
                              f"stiffness_rate = {self.stiffness_rate} are not finite "
                              f"(initialisation at t = {t} s)")
            self._y = (_NAN,) * 8
            return
        self._y = tuple(float(v) for v in y)

    def step(self, current_time, step_size):
        return common.plant_step(self, current_time, step_size, self._advance,
                                 self._pe)

    def _advance(self, current_time, step_size, u1, u2):
        """The plant over [t, t + h] with u held; False (logged) where it leaves its domain."""
        pe = self._pe
        y, work, elapsed, status = pe.power_law_step(self._params(), self._y, self._work,
                                                     u1, u2, step_size, self.max_step)
        self._y, self._work = tuple(y), tuple(work)
        if status == pe.OK:
            return True
        t = current_time + elapsed
        if status == pe.DEMAND_STIFFNESS:
            return common.fail(
                self, f"stiffness demand k_d = {y[7]:.6g} at t = {t:.9g} s reaches <= 0 "
                      f"within the next RK4 sub-step (stiffness_rate = {u2:.6g}): "
                      f"S^-1(r̄_d, k_d) is undefined, the stiffness must stay > 0 (Remark 1)")
        if status == pe.CONFIGURATION:
            return common.fail(
                self, f"motor positions q1 = {y[2]:.6g}, q2 = {y[3]:.6g} at t = {t:.9g} s "
                      f"reach q2 <= q1 within the next RK4 sub-step: no spring is elongated "
                      f"at the output, the stiffness k(q) falls to <= 0 (Remark 1)")
        return common.fail(self, f"the plant state becomes non-finite in the RK4 sub-step "
                                 f"after t = {t:.9g} s (last state y = "
                                 f"{', '.join(f'{v:.6g}' for v in y)})")

    # -- FMU state -------------------------------------------------------------------
    def save_state(self):
        return common.save_fields(super().save_state(), self,
                                  ("_y", "_work", "_error", "_start_time"))

    def restore_state(self, state):
        super().restore_state(state)
        if self._y is not None:
            self._y = tuple(self._y)
        self._work = tuple(self._work)
        self._cache_key = None
