"""Simulators of the closed loop, all on :mod:`vsa_embody.model`.

- :mod:`.reference`: one ``solve_ivp`` run (the independent cross-check of every FMU).
- :mod:`.batch`: many candidates in one integrator (the scan).
- :mod:`.sampled`: the sample-and-hold scheme a co-simulation master realises.
- :mod:`.physical`: the physical plant (motors, servo, springs) under the controller.
"""
