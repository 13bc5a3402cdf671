"""PhysicalActuator declares what its outputs' initial values depend on.

An initial unknown without a ``dependencies`` attribute depends on every known, the plant's
inputs included, which makes a host such as OMSimulator see an algebraic loop through the
controller in initialisation.  The contract lists the dependencies (``initial_depends``); the
built model descriptions, FMI 2 and FMI 3, carry them, and perturbing each known in
initialisation mode changes no output that does not list it.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from vsa_embody.contract import contract
from vsa_embody.cosim.instance import FmuInstance

MODEL = "PhysicalActuator"
INPUTS = {"equilibrium_rate", "stiffness_rate"}
#: The plant outputs the controller reads: their initial values must not take the inputs.
STATE = ("position", "velocity", "equilibrium", "stiffness")
#: Inputs held in initialisation, non-zero so that the motor velocities show them.
HELD = {"equilibrium_rate": 0.2, "stiffness_rate": 0.5}


def declared(build: str = "python"):
    """{output: the set of its initial dependencies} from the contract, with the Model
    Exchange derivatives of the native builds."""
    c = contract(MODEL)
    derivatives = c.derivatives() if build != "python" else ()
    return {v.name: set(v.initial_depends) for v in c.variables + derivatives
            if v.causality in ("output", "local")}


@pytest.mark.parametrize("build", ["native", "native3", "python"])
def test_every_initial_unknown_lists_its_dependencies(models, build):
    path = models / build / f"{MODEL}.fmu"
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    listed = {u.variable.name: {d.name for d in u.dependencies} for u in md.initialUnknowns}
    assert listed == declared(build)
    # fmpy reads a missing attribute as an empty list: check the XML has it on each one
    root = ET.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
    tag = "Unknown" if md.fmiVersion == "2.0" else "InitialUnknown"
    where = "ModelStructure/InitialUnknowns/" if md.fmiVersion == "2.0" else "ModelStructure/"
    unknowns = root.findall(where + tag)
    assert len(unknowns) == len(listed)
    assert all("dependencies" in u.attrib for u in unknowns)
    for name in STATE:
        assert not listed[name] & INPUTS, name


@pytest.mark.parametrize("build", ["native", "python"])
def test_no_output_changes_with_a_known_it_does_not_list(models, build):
    """Perturb each parameter and input in initialisation mode: every output that
    changes lists it; the inputs move exactly the outputs that list them."""
    c = contract(MODEL)
    outputs = [v.name for v in c.variables if v.causality == "output"]
    knowns = [v for v in c.variables if v.causality in ("parameter", "input")]
    slave = FmuInstance(models / build / f"{MODEL}.fmu", "plant")
    fmu = slave.fmu
    vr = {n: v.valueReference for n, v in slave.variables.items()}

    def initial_outputs(name=None):
        fmu.reset()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr[n] for n in HELD], list(HELD.values()))
        if name is not None:
            known = next(v for v in knowns if v.name == name)
            if known.type == "Boolean":
                fmu.setBoolean([vr[name]], [not fmu.getBoolean([vr[name]])[0]])
            else:
                fmu.setReal([vr[name]], [1.25 * fmu.getReal([vr[name]])[0] + 0.1])
        return fmu.getReal([vr[n] for n in outputs])

    base = initial_outputs()
    assert all(math.isfinite(x) for x in base)
    moved = {name: set() for name in outputs}
    for known in knowns:
        for name, before, after in zip(outputs, base, initial_outputs(known.name),
                                       strict=True):
            if before != after:
                moved[name].add(known.name)
    listed = declared()
    for name in outputs:
        assert moved[name] <= listed[name], (name, moved[name] - listed[name])
        assert moved[name] & INPUTS == listed[name] & INPUTS, name
    assert moved["motor1_velocity"] >= INPUTS and moved["motor_power"] >= INPUTS
    slave.close()
