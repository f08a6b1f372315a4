"""phact: model, simulate and design the impedance control of pneumatic/hydraulic actuators."""

__version__ = "0.1.0"
