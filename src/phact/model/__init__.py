"""The thesis's fifth-order non-linear actuator model (eqs. 3.18-3.27), one element per module."""
