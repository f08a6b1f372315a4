"""The thesis's experiments as functions: parameters in, simulated runs and metrics out."""

from phact.experiments.base import Metric, Reproduction

__all__ = ["Metric", "Reproduction"]
