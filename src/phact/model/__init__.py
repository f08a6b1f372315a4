"""The actuator model: the state equations assembled from the elements, and the linear model.

``actuator`` (eqs. 3.18-3.27, the parameter record packed for the compiled code),
``timescales`` (the default integration step), ``linear`` (eqs. 4.3-4.5 and B.1 as
python-control systems) and ``feedback_loops`` (the three loops of eq. B.1). The elements
themselves are in :mod:`phact.elements`.
"""
