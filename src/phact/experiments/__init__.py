"""The thesis's experiments as functions: parameters in, simulated runs and metrics out."""

from phact.experiments.base import FigureData, Metric, Reproduction

__all__ = ["FigureData", "Metric", "Reproduction"]
