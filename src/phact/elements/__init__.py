"""The actuator's physical elements, one module each beside its equations.

Each element is the law of one part of the thesis's bond graph (Figs. 3-10, 3-11): the
servo-orifices (``orifice``), the air chambers (``chamber``) and their air spring
(``air_spring``), the hydraulic damper (``damper``), Coulomb friction (``friction``) and the
servovalve spool (``spool``), with the first-order lag (``lag``) that the spool, the signal
path's filters and amplifier, the lead-lag and the damper's drive each follow. They are
functions of numbers: compiled kernels the state equations use, and the closed forms (chamber
volumes, eq. 5.3, eq. 5.6, the null pressure of p. 52) that the parameter records, the model
and the analyses above all call. They import nothing of phact but its errors and checks.
"""
