"""A third-party-style actuator FMU for the tests: eq. 10 under other variable names.

It has no ``max_step`` and no ``force`` (both optional for the master) and takes one RK4
step per communication step, which at h = 1e-3 s is exactly what VsaActuator does with its
default max_step, so the two must give the same co-simulation.
"""

import math
import os

import vsa_fmu_common as common
from pythonfmu import DefaultExperiment, Fmi2Slave

_HERE = os.path.dirname(os.path.abspath(__file__))
NAMES = {  # our name -> this FMU's name
    "mass": "m", "position_start": "q0", "velocity_start": "dq0",
    "equilibrium_start": "rbar0", "stiffness_start": "k0",
    "equilibrium_rate": "rbar_dot", "stiffness_rate": "k_dot",
    "position": "q", "velocity": "dq", "equilibrium": "rbar", "stiffness": "k",
}


class RenamedActuator(Fmi2Slave):
    """Eq. 10 with variables q, dq, rbar, k driven by rbar_dot, k_dot."""

    description = "test plant: the VSA of eq. 10 under other variable names"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=10.0, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._eq = common.load_resource_module("equations", self.resources, _HERE)
        for name, start in (("m", 1.0), ("q0", -2.0), ("dq0", 0.0), ("rbar0", -0.1),
                            ("k0", 3.684210526315789)):
            setattr(self, name, start)
            self.register_variable(common.parameter(name, f"initial value {name}"))
        for name in ("rbar_dot", "k_dot"):
            setattr(self, name, 0.0)
            self.register_variable(common.input_(name, f"input {name}"))
        self._x = [-2.0, 0.0, -0.1, 3.684210526315789]
        for i, name in enumerate(("q", "dq", "rbar", "k")):
            self.register_variable(common.output(name, f"state {name}",
                                                 (lambda i=i: self._x[i])))

    def to_xml(self, model_options=dict()):  # noqa: B006 (pythonfmu's signature)
        root = super().to_xml(model_options)
        return common.complete_model_description(root, self.vars.values(), {})

    def exit_initialization_mode(self):
        self._x = [self.q0, self.dq0, self.rbar0, self.k0]

    def do_step(self, current_time, step_size):
        self._x = list(self._eq.actuator_step(self.m, *self._x, self.rbar_dot, self.k_dot,
                                              step_size, step_size)[:4])
        if not self._x[3] > 0.0 or not math.isfinite(sum(self._x)):
            self.log(f"k = {self._x[3]} <= 0 at t = {current_time + step_size}",
                     common.Fmi2Status.error)
            return False
        return True
