"""Measurements taken on simulated responses (time-response features, limit cycles)."""
