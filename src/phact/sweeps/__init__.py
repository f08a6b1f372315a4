"""Sweeps: one scenario run many times with some of its values varied, a row of figures each.

``sweep(scenario, {"supply_pressure": "uniform(90 psi, 110 psi)"}, n=1000, seed=1)`` returns
a DataFrame: the swept values in SI, then each run's figures of merit (final values, peaks,
settling time) and its status. ``phact sweep`` is the same from the command line. The modules:
``spec`` (the SPEC grammar), ``targets`` (what a NAME sets), ``plan`` (the values of every
run), ``build`` (a run from its values, as the scenario reads it), ``runs`` (the batch),
``output`` (CSV and Parquet, the summary of the outcome).
"""

from .runs import sweep, sweep_plan

__all__ = ["sweep", "sweep_plan"]
