"""Analyses of an actuator set: its elements' laws, its linear model, virtual tests of its model.

Three packages, each importing only those before it (and nothing above the analyses: no
experiment, report, reproduction or CLI):

- :mod:`phact.analysis.laws`: the closed forms of the air spring and the damper evaluated for
  a parameter set, with its defaults (the formulas themselves live in :mod:`phact.model`);
- :mod:`phact.analysis.linear`: linear analysis on the linear model (Chapter 4): linearizing a
  set, stability limits and loci, the impedance loop, reading and fitting frequency responses;
- :mod:`phact.analysis.testbench`: virtual tests on the non-linear model (frequency response,
  air stiffness, leakage, damping, impedance) and the measurements they read off a run, with
  the predictions of the laws and the linear model beside them.
"""
